"""The field desk in the page: browsers' changes, in the order they came, on one thread.

:class:`~samen_viz.app.fields.FieldDesk` is the rule and has no thread; :class:`PageDesk`
gives it one. viser calls the panel's and the gizmos' callbacks on its event loop, in message
order; they only queue the change here. The desk's thread applies changes one by one, each
with the value its message carried, and shows a refusal beside its field once the field has
rested. A browser's value is vetted before viser applies it (``app.internals``): a text is
stripped and capped, a slider takes only a number.

The point sliders (x, y, z) move the point being edited: the endpoint the gizmo choice last
named, goal first, or the shot's point last picked in the Shot list (``editing``). A choice
is queued like a change, so a slider's move is applied to the point chosen before it, in
message order. Only the desk writes the sliders (:meth:`PageDesk.show_sliders`), their
range with their value. The Shot list's buttons (add the goal as a point, insert, remove,
up, down, stop or pass) are queued too and act on the point being edited
(``FieldDesk.edit_shot``); the point selected afterwards is edited next.
"""

from __future__ import annotations

import logging
import queue
import threading
from collections.abc import Callable
from typing import Any

import numpy as np
import viser
from numpy.typing import ArrayLike, NDArray

from samen_viz.app import notices
from samen_viz.app.fields import FieldDesk
from samen_viz.app.inputs import VIA, Form, point_place
from samen_viz.app.internals import guard_gui_updates, input_uuid
from samen_viz.app.panel import Panel
from samen_viz.app.scene import SceneView
from samen_viz.config import Waypoint
from samen_viz.errors import SamenVizError
from samen_viz.study.case import Case

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

MAX_TEXT_SENT = 1000
"""Longest text a browser's message may carry into a field before viser takes it
[characters]; the desk's own cap (``app.fields.MAX_TEXT``) is shorter and says so."""


_SLIDERS = ("point sliders",)
"""What the desk is writing while it writes the point sliders (no field has this name)."""


class PageDesk:
    """The desk's thread, its outlet into the page, and the vetting of browser values."""

    def __init__(
        self,
        server: viser.ViserServer,
        panel: Panel,
        scene: SceneView,
        form: Form,
        submit: Callable[[Case], None],
        news: Callable[[], None],
        clock: Callable[[], float],
        quiet_s: float,
    ) -> None:
        """Start the desk's thread; ``submit`` plans a case, ``news`` wakes the app's waiters
        after each change, ``clock`` and ``quiet_s`` are the desk's (``app.fields``)."""
        self.server, self.panel, self.scene = server, panel, scene
        self._submit, self._news, self._clock = submit, news, clock
        self.dragging = False
        """Whether a gizmo is being dragged (its gizmo is then not moved under the mouse)."""
        self._writing = threading.local()  # set while the desk writes a field
        self._queue: queue.Queue = queue.Queue()
        self._outlet = _PageOutlet(self)
        self.desk = FieldDesk(form, self._outlet, clock, quiet_s)
        self.editing = "goal"
        """The point the point sliders, the "point" gizmo and the Shot list's buttons act on
        ("start", "goal" or a shot's "point N"; set on the desk's thread)."""
        self._sliders = threading.Lock()  # the choice and the sliders' writes, together
        self._uuids = {input_uuid(h): name for name, h in panel.fields.items()}
        self._axes = {input_uuid(h): axis for axis, h in enumerate(panel.sliders)}
        panel.gizmo.on_click(self._choice_from_browser)
        panel.gizmo.on_click(self._choice_from_code)
        panel.on_shot(self.on_shot, self.edit)
        self.vetted = guard_gui_updates(server, self._vet)
        """Whether browser values are vetted before viser applies them."""
        self._thread = threading.Thread(target=self._run, name="samen-desk", daemon=True)
        self._thread.start()

    # --- from viser's threads and the worker's (never blocking) --------------------------------

    def on_field(self, name: str, value: object, client: viser.ClientHandle | None) -> None:
        """A field changed (a browser's message, in arrival order, or the server's code)."""
        if getattr(self._writing, "name", None) == name:
            return  # the desk's own write
        self._queue.put(("change", name, value, client))

    def on_axis(self, axis: int, value: object, client: viser.ClientHandle | None) -> None:
        """A point slider moved (0, 1, 2: x, y, z) in a browser or by the server's code."""
        if getattr(self._writing, "name", None) == _SLIDERS:
            return  # the desk's own write
        self._queue.put(("axis", axis, value, client))

    def edit(self, choice: object) -> None:
        """The point sliders move endpoint ``choice`` from now on ("start" or "goal"; any
        other choice, as "off", keeps the one they move)."""
        self._queue.put(("edit", choice))

    def on_marker(self, name: str, position: FloatArray, finished: bool) -> None:
        """A gizmo moved (on viser's event loop, in order): its point goes to the desk (the
        "point" gizmo's: the inner point being edited)."""
        self.dragging = not finished
        self._queue.put(("point", name, position))

    def on_shot(self, action: str, client: viser.ClientHandle | None) -> None:
        """A Shot list button (``inputs.SHOT_ACTIONS``) was pressed: it acts on the point
        being edited when its turn comes."""
        self._queue.put(("shot", action, client))

    def put_back(self, name: str) -> None:
        """Field ``name`` shows its accepted value again (its put-back button)."""
        self._queue.put(("put_back", name))

    def reset(self, case: Case) -> None:
        """Every field to ``case``, planned."""
        self._queue.put(("reset", case))

    def plan_refused(self, refused: Case, good: Case, message: str) -> None:
        """The worker could not plan ``refused``: its fields go back to ``good`` in the form."""
        self._queue.put(("plan_refused", refused, good, message))

    def set_case(self, case: Case) -> None:
        """Switch to ``case`` whole, robot included, in order with the field changes queued
        before it (``FieldDesk.set_case``: every field written, every refusal cleared)."""
        self._queue.put(("case", case))

    # --- synchronous ---------------------------------------------------------------------------

    def propose_many(self, values: dict[str, ArrayLike]) -> Case | None:
        """Start and goal at once (an atlas pick), rounded to 1 mm as a gizmo's are (and a
        shot's inner points, ``VIA``, as given).

        Raises:
            SamenVizError: why they are refused; no field changes.
        """
        rounded = {
            name: p if name == VIA else tuple(float(x) for x in np.round(np.asarray(p), 3))
            for name, p in values.items()
        }
        return self.desk.propose_many(rounded)

    def idle(self) -> bool:
        """Whether no change waits to be applied and no refusal to be shown."""
        return self._queue.unfinished_tasks == 0 and self.desk.idle()

    @property
    def changes(self) -> int:
        """How many changes have come to the desk."""
        return self.desk.changes

    def stop(self) -> None:
        """End the desk's thread."""
        self._queue.put(None)
        self._thread.join(timeout=5.0)

    # --- inside ---------------------------------------------------------------------------------

    def _vet(self, client_id: int, uuid: str, value: object) -> tuple[bool, object]:
        """A browser's value before viser applies it: a text stripped and capped, a slider
        only a number; anything else goes to the desk as it came, which says why."""
        axis = self._axes.get(uuid)
        if axis is not None:
            if _is_plain_number(value):
                return True, value
            self._queue.put(("axis", axis, value, self.server.get_clients().get(client_id)))
            return False, value
        name = self._uuids.get(uuid)
        if name is None:
            return True, value
        field = self.desk.form.fields[name]
        ok = isinstance(value, str) if field.is_point else _is_plain_number(value)
        if ok and isinstance(value, str):
            ok = len(value) <= MAX_TEXT_SENT
            value = value.strip() if ok else value
        if ok:
            return True, value
        self._queue.put(("change", name, value, self.server.get_clients().get(client_id)))
        return False, value

    def _run(self) -> None:
        handlers: dict[str, Callable[..., Any]] = {
            "change": self.desk.change,
            "point": self._marker,
            "shot": self._shot,
            "put_back": self.desk.put_back,
            "reset": self.desk.reset,
            "plan_refused": self.desk.plan_refused,
            "case": self._set_case,
            "axis": lambda axis, value, client: self.desk.change_axis(
                self.editing, axis, value, client
            ),
            "edit": self._edit,
        }
        while True:
            due = self.desk.next_due()
            timeout = None if due is None else max(0.0, due - self._clock())
            try:
                item = self._queue.get(timeout=timeout)
            except queue.Empty:
                self.desk.poll()
                self._news()
                continue
            try:
                if item is None:
                    return
                kind, *args = item
                handlers[kind](*args)
                self._keep_editing()
                self.desk.poll()
            except Exception:  # a bug: report it, keep serving
                log.exception("a field change failed")
            finally:
                self._queue.task_done()
                self._news()

    async def _choice_from_browser(self, event: viser.GuiEvent) -> None:
        if event.client is not None:  # on the event loop: in order with the sliders' moves
            self.edit(event.target.value)

    def _choice_from_code(self, event: viser.GuiEvent) -> None:
        if event.client is None:  # set by the server: synchronously, in its thread
            self.edit(event.target.value)

    def _edit(self, choice: object) -> None:
        """Edit point ``choice`` ("start", "goal", a shot's "point N") from now on: the
        sliders show it, the gizmo (unless "off") stands on it, the Shot list marks it; any
        other choice ("off") keeps the point being edited."""
        k = len(self.desk.form.case.scenario.points)
        try:
            point_place(str(choice), k)
        except SamenVizError:
            return
        if choice != self.editing:
            with self._sliders:
                self.editing = str(choice)
            self.show_sliders()
        self._show_editing()

    def _keep_editing(self) -> None:
        """The point being edited is still one of the accepted shot (a Reset, another
        browser's removal may have taken it away): else the goal is edited."""
        k = len(self.desk.form.case.scenario.points)
        try:
            point_place(self.editing, k)
        except SamenVizError:
            self._edit("goal")

    def _show_editing(self) -> None:
        """The gizmo (unless "off") and the Shot list on the point being edited."""
        name, scene = self.editing, self.scene
        inner = name not in ("start", "goal")
        scene.select_point(
            point_place(name, len(self.desk.form.case.scenario.points)) - 1 if inner else None,
            move_gizmo=not self.dragging,
        )
        if scene.active_gizmo is not None:
            scene.show_gizmo("point" if inner else name)
        self.panel.show_shot(self.desk.form.case.scenario, name)

    def _marker(self, name: str, position: FloatArray) -> None:
        """A gizmo's point: the start's, the goal's, or the inner point being edited."""
        if name == "point":
            if self.editing in ("start", "goal"):
                return  # a hidden gizmo's late message: no inner point is being edited
            name = self.editing
        self.desk.propose_point(name, position)

    def _shot(self, action: str, client: viser.ClientHandle | None) -> None:
        """A Shot list button: applied at the point being edited; the point it leaves
        selected is edited next."""
        after = self.desk.edit_shot(action, self.editing, client)
        self._keep_editing()
        self._edit(after)

    def show_sliders(self, held: tuple[str, int] | None = None) -> None:
        """The point sliders show the accepted point being edited, with its field's range;
        ``held`` (point, axis): a slider left as it is. On the desk's thread, or an atlas
        pick's (``propose_many``): one writer at a time, each with the latest choice."""
        form = self.desk.form
        was = getattr(self._writing, "name", None)
        with self._sliders:
            name = self.editing
            keep = held[1] if held is not None and held[0] == name else None
            self._writing.name = _SLIDERS  # the desk's writes are not changes
            try:
                with self.server.atomic():  # range and value in one frame
                    try:
                        point = form.point(name)
                    except SamenVizError:  # no longer a point of the shot: the goal's turn
                        name, point = "goal", form.point("goal")
                    field = form.fields[name if name in ("start", "goal") else "goal"]
                    self.panel.show_point_sliders(name, point, field, keep)
            finally:
                self._writing.name = was

    def _set_case(self, case: Case) -> None:
        try:
            self.desk.set_case(case)
        except SamenVizError as exc:  # checked when queued; a change since may refuse it
            self.desk.remember(str(exc))
            self._outlet.refused(str(exc), None)


class _PageOutlet:
    """The desk's decisions, carried out in the page (``app.fields.Outlet``)."""

    def __init__(self, page: PageDesk) -> None:
        self._page = page

    def submit(self, case: Case) -> None:
        self._page._submit(case)

    def write(self, name: str, shown: object) -> None:
        page = self._page
        if name == VIA:  # the Shot list: not an input
            page.panel.show_shot(page.desk.form.case.scenario, page.editing)
            return
        page._writing.name = name
        try:
            page.panel.fields[name].value = shown
        finally:
            page._writing.name = None

    def note(self, name: str, text: str | None) -> None:
        self._page.panel.show_note(name, text)

    def refused(self, message: str, client: object | None) -> None:
        page = self._page
        page.panel.set_busy(False, f"refused: {message} — the last good result stays on screen")
        targets = [client] if client is not None else list(page.server.get_clients().values())
        for c in targets:
            notices.notify(c, "Cannot plan this", message, color="red")  # type: ignore[arg-type]

    def endpoints(
        self,
        start: tuple[float, ...],
        goal: tuple[float, ...],
        held: tuple[str, int] | None = None,
        via: tuple[Waypoint, ...] = (),
    ) -> None:
        page = self._page
        page.scene.set_endpoints(
            np.asarray(start), np.asarray(goal), move_gizmos=not page.dragging, via=via
        )
        page.show_sliders(held)


def _is_plain_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


__all__ = ["MAX_TEXT_SENT", "PageDesk"]
