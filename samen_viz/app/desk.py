"""The field desk in the page: browsers' changes, in the order they came, on one thread.

:class:`~samen_viz.app.fields.FieldDesk` is the rule and has no thread; :class:`PageDesk`
gives it one. viser calls the panel's and the gizmos' callbacks on its event loop, in message
order; they only queue the change here. The desk's thread applies changes one by one, each
with the value its message carried, and shows a refusal beside its field once the field has
rested. A browser's value is vetted before viser applies it (``app.internals``): a text is
stripped and capped, a slider takes only a number.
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
from samen_viz.app.inputs import Form
from samen_viz.app.internals import guard_gui_updates, input_uuid
from samen_viz.app.panel import Panel
from samen_viz.app.scene import SceneView
from samen_viz.errors import SamenVizError
from samen_viz.study.case import Case

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

MAX_TEXT_SENT = 1000
"""Longest text a browser's message may carry into a field before viser takes it
[characters]; the desk's own cap (``app.fields.MAX_TEXT``) is shorter and says so."""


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
        self._uuids = {input_uuid(h): name for name, h in panel.fields.items()}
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

    def on_marker(self, name: str, position: FloatArray, finished: bool) -> None:
        """A gizmo moved (on viser's event loop, in order): its point goes to the desk."""
        self.dragging = not finished
        self._queue.put(("point", name, position))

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
        """Start and goal at once (an atlas pick), rounded to 1 mm as a gizmo's are.

        Raises:
            SamenVizError: why they are refused; no field changes.
        """
        rounded = {
            name: tuple(float(x) for x in np.round(np.asarray(p, dtype=float), 3))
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
            "point": self.desk.propose_point,
            "put_back": self.desk.put_back,
            "reset": self.desk.reset,
            "plan_refused": self.desk.plan_refused,
            "case": self._set_case,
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
                self.desk.poll()
            except Exception:  # a bug: report it, keep serving
                log.exception("a field change failed")
            finally:
                self._queue.task_done()
                self._news()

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

    def endpoints(self, start: tuple[float, ...], goal: tuple[float, ...]) -> None:
        page = self._page
        page.scene.set_endpoints(np.asarray(start), np.asarray(goal), move_gizmos=not page.dragging)


def _is_plain_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


__all__ = ["MAX_TEXT_SENT", "PageDesk"]
