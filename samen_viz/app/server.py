"""The samen_viz app: a viser server whose rooms each do one job; this module composes them.

The rooms, each a small class with its own module:

* :mod:`~samen_viz.app.fields` — the field desk: every change to an input, by one rule;
* :mod:`~samen_viz.app.desk` — the desk's thread, its outlet into the page, vetted values;
* :mod:`~samen_viz.app.worker` — one worker that computes the newest request alone;
* :mod:`~samen_viz.app.publisher` — what the worker computed goes to the page, in two stages;
* :mod:`~samen_viz.app.cameras` — each browser's camera, framed for its canvas;
* :mod:`~samen_viz.app.race` — the 60 fps race and its playback controls;
* :mod:`~samen_viz.app.exporter` — screenshots, results and recordings;
* :mod:`~samen_viz.app.robot_tab` — the Robot tab: a preset, the robot's values, a scenario
  file; the switch itself is :meth:`SamenApp.set_case`;
* :mod:`~samen_viz.app.warmup` — the planner's derivatives compiled after the first result;
* :mod:`~samen_viz.app.internals` — every use of viser's internals.

Serving the app to people (the loopback warning, Ctrl-C and SIGTERM) is
:mod:`~samen_viz.app.serving`'s; the address is checked first (:mod:`~samen_viz.app.listen`).

Threads. viser runs GUI callbacks on its thread pool or event loop; they only queue the
change for the desk's thread, which applies changes one by one in arrival order and hands
accepted cases to the worker. Bad input never reaches the worker's result: the browser gets
the reason beside the field, and the last good snapshot stays on screen.
"""

from __future__ import annotations

import contextlib
import io
import logging
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import viser
from numpy.typing import ArrayLike, NDArray

from samen_viz.app import notices
from samen_viz.app.atlas_view import AtlasView
from samen_viz.app.cameras import Cameras
from samen_viz.app.desk import PageDesk
from samen_viz.app.engine import Engine, Snapshot
from samen_viz.app.export import EXPORTS
from samen_viz.app.exporter import Exporter
from samen_viz.app.fields import QUIET_S
from samen_viz.app.inputs import ROBOT_FIELDS, VIA, Form, format_point, ranged_fields
from samen_viz.app.listen import Listening, start_server
from samen_viz.app.panel import Panel
from samen_viz.app.probe import Probe
from samen_viz.app.publisher import Published, Publisher
from samen_viz.app.race import Race
from samen_viz.app.robot_tab import RobotTab
from samen_viz.app.scene import SceneView
from samen_viz.app.warmup import Warmup
from samen_viz.app.worker import LatestWorker
from samen_viz.errors import SamenVizError
from samen_viz.study.case import Case

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]


class SamenApp:
    """The app; ``SamenApp(port=0)`` in tests, :func:`~samen_viz.app.serving.serve` for people."""

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 8080,
        case: Case | None = None,
        exports: Path = EXPORTS,
        animate: bool = True,
        quiet_s: float = QUIET_S,
        compile_nlp: bool = False,
        atlas: Path | None = None,
        clock: Callable[[], float] = time.monotonic,
        listening: Listening | None = None,
    ) -> None:
        """Start the server, build the rooms, and plan the first case.

        Args:
            host: interface to bind (loopback unless told otherwise).
            port: TCP port; 0 takes a free one.
            case: the first case (default: the paper preset, default gains).
            exports: where files are written.
            animate: run the 60 fps race (tests may turn it off).
            quiet_s: how long a field must rest before its refusal is shown beside it [s].
            compile_nlp: once the first result is out, compile the planner's Jacobian and
                Hessian to native code on a thread of its own (``app.warmup``).
            atlas: an atlas folder to show in the Atlas tab from the start.
            clock: the field desk's clock [s] (monotonic).
            listening: viser's server already started on ``host``:``port``
                (:func:`~samen_viz.app.listen.start_server`: ``serve`` starts it before this
                module loads); None: started here.
        """
        base = case or Case()
        listening = listening or start_server(host, port)
        self.server = listening.server
        self.origin_checked = listening.origin_checked
        """Whether websocket upgrades from foreign origins are refused (see app.origin)."""
        if not self.origin_checked:
            log.warning("viser started its server another way: the origin check is not active")
        self.engine = Engine(cached_derivatives=compile_nlp)
        self.probe = Probe()
        """What the app measures of itself, for the bench (``samen_viz.app.probe``)."""
        self.published = Published()

        robot = base.scenario.robot
        fields = {**ROBOT_FIELDS, **ranged_fields(robot)}
        self.form = Form(fields, base, fields_of=ranged_fields)
        # the scene's and the panel's callbacks reach the desk, made once both exist
        self.scene = SceneView(self.server, robot, lambda *a: self.fields.on_marker(*a))
        self.panel = Panel(
            self.server,
            base,
            fields,
            lambda *a: self.fields.on_field(*a),
            lambda *a: self.fields.on_axis(*a),
        )
        self.robot_tab = RobotTab(  # before the desk: its fields are the panel's
            self.server,
            self.panel,
            base,
            self.set_case,
            lambda: self.form.case,
            lambda *args: self.exporter.save(*args),  # the exporter is made after the desk
            self._notify_one,
        )
        self.fields = PageDesk(
            self.server,
            self.panel,
            self.scene,
            self.form,
            lambda case: self.worker.submit(case),
            self.published.news,
            clock,
            quiet_s,
        )
        self.desk = self.fields.desk
        """The field desk's rule (``app.fields.FieldDesk``)."""
        latest = lambda: self.published.snapshot  # noqa: E731
        self.cameras = Cameras(self.server, base, latest)
        self.race = Race(self.server, self.scene, self.panel, latest, self.probe, animate)
        self.exporter = Exporter(
            self.server, self.panel, self.scene, self.cameras, self.race, latest, exports
        )
        self.warmup = Warmup(compile_nlp)
        self.publisher = Publisher(
            self.server,
            self.panel,
            self.scene,
            self.race,
            self.cameras,
            self.published,
            self.probe,
            pending=lambda: self.worker.pending(),
            started_from=lambda: self.worker.started_from,
            on_first=self.warmup.start,
            remember=self.desk.remember,
            dragging=lambda: self.fields.dragging,
            notify=lambda *args, **kwargs: self.notify(*args, **kwargs),
            plan_refused=self.fields.plan_refused,
            on_robot=self._show_robot,
            on_move=lambda snap: self.atlas.set_move(
                [t.p for t in snap.trajectories.values() if t is not None]
            ),
        )
        self._wire_panel()
        self.atlas = AtlasView(
            self.server,
            self.panel.tabs,
            robot,
            exports,
            lambda: self.form.case,
            self._on_atlas_pick,
            self._notify_one,
            preload=atlas,
            on_shown=lambda: [
                self.cameras.show_robot(c) for c in self.server.get_clients().values()
            ],
        )
        sc = base.scenario
        self.scene.set_endpoints(sc.start_world, sc.goal_world, via=sc.via)

        self.worker: LatestWorker[Case, Snapshot] = LatestWorker(
            lambda case: self.engine.compute(case, self.publisher.plan, self.worker.pending),
            self.publisher.snapshot,
            self.publisher.refuse,
            self.publisher.busy,
        )
        self.request()

    def _wire_panel(self) -> None:
        """The Move and View tabs' buttons (the other rooms wire their own)."""
        p = self.panel
        p.reset.on_click(lambda _e: self.reset())
        p.gizmo.on_click(lambda _e: self.scene.show_gizmo(_gizmo(p.gizmo.value)))
        p.frame_motion.on_click(lambda e: self.cameras.frame(e.client))
        p.frame_robot.on_click(lambda e: self.cameras.show_robot(e.client))
        for name, button in p.put_back.items():
            button.on_click(lambda _e, name=name: self.put_back(name))

    # --- public -------------------------------------------------------------------------------

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return self.server.get_port()

    @property
    def url(self) -> str:
        """Where to point a browser."""
        host = self.server.get_host()
        return f"http://{'127.0.0.1' if host in ('0.0.0.0', '') else host}:{self.port}"

    @property
    def snapshot(self) -> Snapshot | None:
        """The last published snapshot."""
        return self.published.snapshot

    @property
    def exports(self) -> Path:
        """Where exports are written."""
        return self.exporter.exports

    @exports.setter
    def exports(self, folder: Path) -> None:
        self.exporter.exports = folder

    @property
    def errors(self) -> list[str]:
        """Messages of refused changes, newest last (``FieldDesk.errors``: one log)."""
        return self.desk.errors

    @property
    def field_updates(self) -> int:
        """How many changes have come to the field desk (browsers, gizmos, code)."""
        return self.fields.changes

    @property
    def compiled(self) -> threading.Event:
        """Set once the planner's derivatives are compiled (or could not be)."""
        return self.warmup.done

    @property
    def compile_note(self) -> str | None:
        """How the compile went, in words (None before it ends)."""
        return self.warmup.note

    def request(self) -> None:
        """Queue a computation of the accepted values."""
        with self.form.lock:
            self.worker.submit(self.form.case)

    def wait_for(self, generation: int, timeout: float = 60.0) -> Snapshot | None:
        """Block until a snapshot of at least ``generation`` is published (or time runs out)."""

        def arrived() -> bool:
            snap = self.published.snapshot
            return snap is not None and snap.generation >= generation

        self.published.wait_until(arrived, timeout)
        return self.published.snapshot

    def wait_until(self, predicate: Callable[[], bool], timeout: float = 60.0) -> bool:
        """Block until ``predicate()`` holds — checked whenever a snapshot is published or a
        change applied or refused — or ``timeout`` seconds pass; returns whether it holds."""
        return self.published.wait_until(predicate, timeout)

    def settle(self, timeout: float = 60.0) -> bool:
        """Block until no change, computation, framing or refusal to show is pending."""
        deadline = time.monotonic() + timeout

        def left() -> float:
            return max(0.0, deadline - time.monotonic())

        while True:
            if not self.published.wait_until(self.fields.idle, left()):
                return False
            if not (self.worker.wait_idle(left()) and self.cameras.wait_idle(left())):
                return False
            if self.fields.idle() and self.worker.wait_idle(0.0) and self.cameras.wait_idle(0.0):
                return True

    @property
    def base(self) -> Case:
        """The case Reset goes back to: the first, or the last one switched to
        (:meth:`set_case`)."""
        return self.desk.base

    def reset(self) -> None:
        """Every field back to the base case (the preset, default gains), planned."""
        self.fields.reset(self.base)

    def set_case(self, case: Case, client: viser.ClientHandle | None = None) -> bool:
        """Switch to ``case`` whole, robot included (the Robot tab's preset, a scenario file).

        Checked first: its start and goal must be inside its robot's box as the fields take
        them (a Case is valid by construction otherwise). Then, in order with the field
        changes queued before it, every field shows the case's value (their ranges its
        robot's box), every refusal is cleared and it is planned; the old robot and its
        tables stay on screen, the status saying "Switching to …", until its first snapshot
        draws the new robot's frame together with its tables (``Publisher.snapshot``).

        Returns:
            Whether it was taken; False, with a notification (to ``client``, or every
            browser) saying why, when it is refused — then nothing changes.
        """
        try:
            self.form.check_case(case)
        except SamenVizError as exc:
            message = f"cannot switch to this case: {exc}"
            self.desk.remember(message)
            self._notify_one(client, "Cannot switch the robot", message, "red")
            return False
        self.publisher.announce_switch(case)
        self.robot_tab.show_case(case)
        self.fields.set_case(case)
        return True

    def put_back(self, name: str) -> None:
        """Field ``name`` shows its accepted value again (its put-back button)."""
        self.fields.put_back(name)

    def set_move(self, start: ArrayLike, goal: ArrayLike) -> bool:
        """Plan the move from ``start`` to ``goal`` (both fields at once, rounded to 1 mm as
        a gizmo's are; a shot's inner points cleared); False, with a notification, when it
        is refused."""
        try:
            self.fields.propose_many({"start": start, "goal": goal, VIA: ()})
        except SamenVizError as exc:
            self.desk.remember(str(exc))
            self.notify("Cannot plan this", str(exc), color="red")
            return False
        return True

    def toggle_play(self) -> None:
        """Play or pause the race."""
        self.race.toggle_play()

    def notify(self, title: str, body: str, color: str | None = None) -> None:
        """Show a notification in every connected browser."""
        notices.notify_all(self.server, title, body, color=color)

    def stop(self) -> None:
        """Stop every room's thread and the server."""
        self.fields.stop()
        self.race.stop()
        self.warmup.stop()
        self.atlas.stop()
        self.worker.stop()
        self.cameras.stop()
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()

    # --- what the rooms answer, for tests and the bench ----------------------------------

    def view_of(self, client_id: int):
        """The view the app last gave a browser (None before it has given one)."""
        return self.cameras.view_of(client_id)

    def camera_moved(self, client_id: int) -> bool:
        """Whether a browser's user has moved its camera since the app last set it."""
        return self.cameras.moved(client_id)

    def render_picture(self, client, width: int, height: int, pixel_scale: float | None = None):
        """The client's view as the picture to keep (``Exporter.render_picture``)."""
        return self.exporter.render_picture(client, width, height, pixel_scale)

    def record_html(self, fps: float = 30.0, view=None) -> str | None:
        """One lap of the race as an offline page (``Exporter.record_html``)."""
        return self.exporter.record_html(fps, view)

    def _on_atlas_pick(
        self,
        start: FloatArray,
        goal: FloatArray,
        index: int,
        client: viser.ClientHandle | None,
    ) -> None:
        """An atlas point was clicked: its move is planned, and framed for the browser that
        clicked it (every browser when none did) once it is published; at once when the move
        is the one shown already."""
        clients = list(self.server.get_clients().values()) if client is None else [client]
        for c in clients:
            self.cameras.follow_next_move(c)
        if self.set_move(start, goal):
            snap, sc = self.snapshot, self.form.case.scenario
            if snap is not None and (snap.case.scenario.start, snap.case.scenario.goal) == (
                sc.start,
                sc.goal,
            ):
                for c in clients:
                    self.cameras.frame(c)
            self.notify(
                "A move from the atlas",
                f"point {index}: from {format_point(np.round(start, 3))} to "
                f"{format_point(np.round(goal, 3))} m",
            )

    def _show_robot(self, case: Case) -> None:
        """Another robot's first snapshot is being published (inside its ``atomic()``): the
        rooms that show a robot show this one."""
        robot = case.scenario.robot
        self.scene.set_robot_model(robot)
        self.panel.show_ranges(ranged_fields(robot))
        self.cameras.set_robot(robot)
        self.atlas.set_robot(robot)

    def _notify_one(
        self, client: viser.ClientHandle | None, title: str, body: str, color: str | None
    ) -> None:
        """A notification to one browser (None: every browser)."""
        if client is not None:
            notices.notify(client, title, body, color=color)
        else:
            self.notify(title, body, color=color)


def _gizmo(choice: object) -> str | None:
    return choice if choice in ("start", "goal") else None
