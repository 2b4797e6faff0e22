"""The field desk: every change to an input goes through here, by one rule. No viser here.

A browser's change (a key typed into a point's field, a slider dragged, one coordinate of a
point swept on its slider), a gizmo's drag, an atlas click and Reset all end in
:class:`FieldDesk`. It asks the :class:`~samen_viz.app.inputs.Form`
whether the value is accepted; an accepted value is planned at once (``Outlet.submit``).

The rule for a refused value is the design, not a timer:

* **What a person typed stays in the field.** A number typed key by key passes through
  values nobody meant ("5.2, 5.8, -0" on the way to "-0.3"); they are never written over.
  The refusal is shown *beside* the field, in words with the limit, once the field has rested
  ``quiet_s`` (so a prefix does not flicker a message), with a button that puts the accepted
  value back.
* **A field is put back only** on an explicit action (that button, Reset) or when an
  accepted change from elsewhere (another browser, the gizmo, an atlas click) replaces it.
* **A value no person can type** (a slider sent a string or NaN, a text of more than
  :data:`MAX_TEXT` characters) is put back at once: nothing is being edited.

The desk is a pure state machine: its clock is injected and it has no thread or timer of its
own; the app calls :meth:`FieldDesk.poll` when :meth:`FieldDesk.next_due` says (tests call it
with a fake clock).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike

from samen_viz.app.inputs import AXES, VIA, Form, format_point, shown, values_of
from samen_viz.config import Waypoint
from samen_viz.errors import SamenVizError
from samen_viz.study.case import Case

QUIET_S = 1.0
"""How long a field must rest before its refusal is shown beside it [s]."""

MAX_ERRORS = 100
"""Refusal messages kept (``FieldDesk.errors``)."""

MAX_TEXT = 100
"""Longest text a point's field takes [characters] ("5.2, 5.8, -0.55" is 15)."""


class Outlet(Protocol):
    """Where the desk's decisions go: the app (viser), or a fake in the tests."""

    def submit(self, case: Case) -> None:
        """Plan ``case`` (the newest request wins)."""

    def write(self, name: str, shown: object) -> None:
        """Show ``shown`` in field ``name`` (the desk's own write: not a change)."""

    def note(self, name: str, text: str | None) -> None:
        """Show ``text`` beside field ``name`` with a put-back button (None: hide both)."""

    def refused(self, message: str, client: object | None) -> None:
        """Tell the browser that made a change (every browser for None) why it is refused."""

    def endpoints(
        self,
        start: tuple[float, ...],
        goal: tuple[float, ...],
        held: tuple[str, int] | None = None,
        via: tuple[Waypoint, ...] = (),
    ) -> None:
        """Move the start and goal markers, a shot's inner points' (``via``), and the point's
        sliders, to the accepted points; ``held`` (point, axis): the slider whose own change
        this is, left as it is."""


@dataclass
class _FieldState:
    """What the desk knows of one field."""

    refusal: str | None = None
    """Why the field shows a value that is not the accepted one (None: it shows that)."""
    changed_at: float = -math.inf
    """When a change last came to this field (the desk's clock) [s]."""
    client: object | None = None
    """The browser whose change was refused (None: the server's code)."""
    shown_at: float | None = None
    """When the refusal was shown beside the field (None: not yet)."""
    tell: bool = True
    """Whether showing it also notifies the browser (a failed plan has said so already)."""


class FieldDesk:
    """The accepted values of every field and the refusals beside them (thread-safe)."""

    def __init__(
        self,
        form: Form,
        outlet: Outlet,
        clock: Callable[[], float] = time.monotonic,
        quiet_s: float = QUIET_S,
    ) -> None:
        """Start with no refusal; ``clock`` gives seconds (monotonic); ``quiet_s`` [s];"""
        self.form = form
        self.base = form.case
        """The case Reset goes back to: the first, or the last one switched to whole."""
        self._out = outlet
        self._clock = clock
        self._quiet_s = quiet_s
        self._state = {name: _FieldState() for name in (*form.fields, VIA)}
        """Per field, and for the Shot list (:data:`~samen_viz.app.inputs.VIA`: a refused
        inner point is shown beside the list)."""
        self._lock = threading.RLock()
        self.changes = 0
        """How many changes have come to the desk (browsers, gizmos, code)."""
        self.errors: list[str] = []
        """Refusal messages, newest last (the last :data:`MAX_ERRORS`): the app's one log."""

    # --- changes --------------------------------------------------------------------------

    def change(self, name: str, value: object, client: object | None = None) -> None:
        """A field changed in a browser (``client``) or by the server's code (None)."""
        with self._lock:
            self.changes += 1
            state = self._state[name]
            state.changed_at = self._clock()
            field = self.form.fields[name]
            if field.is_point and isinstance(value, str):
                if len(value) > MAX_TEXT:
                    self._put_back_now(
                        name,
                        f"{name} takes at most {MAX_TEXT} characters, got {len(value)}",
                        client,
                    )
                    return
                value = value.strip()
            elif not field.is_point and not _is_number(value):
                # a slider cannot produce it: nothing is being edited, put it back at once
                self._put_back_now(
                    name, f"{name} must be a finite number, got {shown(value)}", client
                )
                return
            robot = self.form.case.scenario.robot
            try:
                case = self.form.propose(name, value)
            except SamenVizError as exc:
                self._refuse(name, str(exc), client)
                return
            self._accepted(name)
            if case is not None:
                self._out.submit(case)
            if field.is_point or self.form.case.scenario.robot != robot:
                self._endpoints()  # another robot: the point sliders' ranges follow its box

    def change_axis(
        self, name: str, axis: int, value: object, client: object | None = None
    ) -> None:
        """One coordinate of point ``name`` ("start", "goal" or a shot's inner point
        "point N") was moved on its slider to ``value`` [m] (``axis`` 0, 1, 2: x, y, z), in
        a browser (``client``) or by the server's code (None): the accepted point with that
        coordinate, taken to 1 mm.

        Accepted: planned, and written into the point's field (an inner point: the Shot
        list), its markers and its other sliders; the moved slider is left as the browser
        has it (a drag's later values are on their way: writing an older one would pull the
        thumb back under the hand). Refused: as a typed refusal — beside the point's field
        (the Shot list) once it has rested, when the sliders go back to the accepted point.
        A value no slider can send is put back at once.
        """
        field = _field_of(name)
        with self._lock:
            self.changes += 1
            state = self._state[field]
            state.changed_at = self._clock()
            if not _is_number(value):
                message = f"{name} {AXES[axis]} must be a finite number, got {shown(value)}"
                self._endpoints()  # the slider back; what is typed in the field stays
                self.remember(message)
                self._out.refused(message, client)
                return
            try:
                point = list(self.form.point(name))
                point[axis] = round(float(value), 3)
                case = self.form.propose_point(name, tuple(point))
            except SamenVizError as exc:
                self._refuse(field, str(exc), client)
                return
            if field == VIA:
                self._out.write(VIA, self.form.value(VIA))
            else:
                self._out.write(name, format_point(self.form.value(name)))
            self._accepted(field)
            if case is not None:
                self._out.submit(case)
            self._endpoints(held=(name, axis) if client is not None else None)

    def propose_point(self, name: str, position: ArrayLike) -> bool:
        """A gizmo dragged ``name`` ("start", "goal" or a shot's inner point "point N") to
        ``position`` [m], taken to 1 mm: planned and written into its field (the Shot list)
        if accepted; else refused beside the field (the list).

        Returns:
            Whether it was accepted.
        """
        point = tuple(float(x) for x in np.round(np.asarray(position, dtype=float), 3))
        field = _field_of(name)
        with self._lock:
            self.changes += 1
            self._state[field].changed_at = self._clock()
            try:
                case = self.form.propose_point(name, point)
            except SamenVizError as exc:
                self._refuse(field, str(exc), None, show_now=True)
                self._endpoints()  # the marker back where the accepted point is
                return False
            self._write(field)
            self._accepted(field)
            if case is not None:
                self._out.submit(case)
            return True

    def propose_many(self, values: Mapping[str, object]) -> Case | None:
        """Several fields at once, checked together (an atlas point's start and goal): all
        accepted and written, or none.

        Returns:
            The case submitted (None: nothing changed).

        Raises:
            SamenVizError: why they are refused; no field changes.
        """
        with self._lock:
            self.changes += 1
            case = self.form.propose_many(values)
            for name in values:
                self._write(name)
                self._accepted(name)
            if case is not None:
                self._out.submit(case)
            return case

    def edit_shot(self, action: str, selected: str, client: object | None = None) -> str:
        """A Shot list button (``action``, :data:`~samen_viz.app.inputs.SHOT_ACTIONS`) at
        point ``selected``, in a browser (``client``) or by the server's code (None):
        planned and shown (the list, the markers, the goal's field when the goal moved on)
        if the shot it makes is valid; else refused at once, in a notification naming the
        point — a click is no typing to wait for — and the shot stays as it was.

        Returns:
            The point selected afterwards (:meth:`~samen_viz.app.inputs.Form.edit_shot`;
            ``selected`` when refused).
        """
        with self._lock:
            self.changes += 1
            goal = self.form.value("goal")
            try:
                case, after = self.form.edit_shot(action, selected)
            except SamenVizError as exc:
                self.remember(str(exc))
                self._out.refused(str(exc), client)
                return selected
            if self.form.value("goal") != goal:
                self._out.write("goal", format_point(self.form.value("goal")))
                self._accepted("goal")
            self._write(VIA)
            self._accepted(VIA)
            if case is not None:
                self._out.submit(case)
            return after

    def put_back(self, name: str) -> None:
        """The explicit action: field ``name`` shows its accepted value again."""
        with self._lock:
            self._write(name)
            self._accepted(name)

    def reset(self, case: Case) -> None:
        """Every field to ``case`` (Reset), refusals cleared, and ``case`` planned."""
        with self._lock:
            self.form.reset(case)
            for name in self._state:
                self._write(name)
                self._accepted(name)
            self._out.submit(case)

    def set_case(self, case: Case) -> None:
        """Switch to ``case`` whole, robot included (a preset, a scenario file): it becomes
        the base Reset goes back to, every field shows its value, every refusal is cleared,
        and it is planned.

        Raises:
            SamenVizError: when a value is outside the range the case's own robot gives it
                (a start outside its box); nothing changes.
        """
        with self._lock:
            self.changes += 1
            self.form.check_case(case)
            self.form.set_case(case)
            self.base = case
            for name in self._state:
                self._write(name)
                self._accepted(name)
            self._out.submit(case)

    def plan_refused(self, refused: Case, good: Case, message: str) -> None:
        """The worker could not plan ``refused``: the fields it changed from ``good`` go back
        to their good values in the form (the typed text stays, with the reason beside it).
        A refused switch of the whole case (another robot, another base) puts ``good`` back
        whole."""
        with self._lock:
            if self.base == refused and refused != good:  # a switch (set_case) not planned
                self.form.set_case(good)
                self.base = good
                for name in self._state:
                    self._write(name)
                    self._accepted(name)
                self.remember(f"not switched: {message}")  # the worker's refusal has told them
                return
            bad, ok = values_of(refused), values_of(good)
            for name in ok:
                if bad[name] != ok[name] and self.form.revert(name, bad[name], ok[name]):
                    if name == VIA:  # no typing to keep: the list shows the good shot again
                        self._write(VIA)
                    self._refuse(name, f"not planned: {message}", None, tell=False)
            self._endpoints()

    # --- time -------------------------------------------------------------------------------

    def next_due(self) -> float | None:
        """When :meth:`poll` has a refusal to show (the desk's clock), or None."""
        with self._lock:
            due = [
                s.changed_at + self._quiet_s
                for s in self._state.values()
                if s.refusal is not None and s.shown_at is None
            ]
            return min(due) if due else None

    def poll(self) -> None:
        """Show beside its field every refusal whose field has rested ``quiet_s``."""
        with self._lock:
            now = self._clock()
            for name, state in self._state.items():
                if (
                    state.refusal is not None
                    and state.shown_at is None
                    and now >= state.changed_at + self._quiet_s
                ):
                    self._show(name, state)

    def refusal(self, name: str) -> str | None:
        """The refusal beside field ``name`` (None when it shows its accepted value)."""
        with self._lock:
            state = self._state[name]
            return state.refusal if state.shown_at is not None else None

    def idle(self) -> bool:
        """Whether no refusal waits to be shown."""
        return self.next_due() is None

    # --- inside -------------------------------------------------------------------------------

    def _refuse(
        self,
        name: str,
        message: str,
        client: object | None,
        *,
        show_now: bool = False,
        tell: bool = True,
    ) -> None:
        state = self._state[name]
        if state.shown_at is not None:  # an older refusal's note: it no longer says what is
            self._out.note(name, None)  # in the field (the new one shows once it rests)
        state.refusal, state.client = message, client
        state.shown_at, state.tell = None, tell
        if show_now:
            self._show(name, state)

    def _show(self, name: str, state: _FieldState) -> None:
        assert state.refusal is not None
        state.shown_at = self._clock()
        self.remember(state.refusal)
        good = self.form.value(name)
        if name == VIA:
            kept = "the shot as the list shows it"
        else:
            kept = format_point(good) if self.form.fields[name].is_point else f"{good:g}"
        self._out.note(name, f"{state.refusal} — the plan keeps {kept}")
        if name == VIA or self.form.fields[name].is_point:
            self._endpoints()  # a slider that moved to the refused value comes back now
        if state.tell:
            self._out.refused(state.refusal, state.client)

    def _put_back_now(self, name: str, message: str, client: object | None) -> None:
        self._write(name)
        self._accepted(name)
        self.remember(message)
        self._out.refused(message, client)

    def remember(self, message: str) -> None:
        """Log a refusal (the desk's, or the worker's: ``SamenApp`` logs here too)."""
        self.errors.append(message)
        del self.errors[:-MAX_ERRORS]

    def _accepted(self, name: str) -> None:
        state = self._state[name]
        was_shown = state.shown_at is not None
        state.refusal, state.client, state.shown_at = None, None, None
        if was_shown:
            self._out.note(name, None)

    def _write(self, name: str) -> None:
        value = self.form.value(name)
        point = name == VIA or self.form.fields[name].is_point
        self._out.write(name, format_point(value) if point and name != VIA else value)
        if point:
            self._endpoints()

    def _endpoints(self, held: tuple[str, int] | None = None) -> None:
        self._out.endpoints(
            self.form.value("start"), self.form.value("goal"), held, self.form.value(VIA)
        )


def _field_of(name: str) -> str:
    """The field a point's refusal is shown beside: its own (start, goal), or the Shot
    list's for an inner point."""
    return name if name in ("start", "goal") else VIA


def _is_number(value: object) -> bool:
    """A finite real number, not a bool (a browser may send anything)."""
    return (
        isinstance(value, (int, float))
        and not isinstance(value, bool)
        and math.isfinite(float(value))
    )


__all__ = ["MAX_ERRORS", "MAX_TEXT", "QUIET_S", "FieldDesk", "Outlet"]
