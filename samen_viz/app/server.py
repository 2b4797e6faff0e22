"""The samen_viz app: a viser server with the scene, the panel, one worker and the race.

Threads. viser runs GUI callbacks on its thread pool; they only read the panel and hand the
case to the :class:`~samen_viz.app.worker.LatestWorker`, which computes the newest request
alone and then publishes the snapshot (scene, tables, plots) under a lock. An animation thread
moves the ghosts, the cabled camera and its cables at 60 frames a second from the published
snapshot. Bad input never reaches the worker's result: the clients get a notification and the
last good snapshot stays on screen.
"""

from __future__ import annotations

import asyncio
import contextlib
import errno
import io
import logging
import math
import queue
import signal
import socket
import sys
import threading
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np
import viser
from numpy.typing import ArrayLike, NDArray

from samen_viz.app.atlas_view import AtlasView
from samen_viz.app.engine import Engine, Snapshot
from samen_viz.app.export import EXPORTS, ExportBudget, results_json, write_bytes
from samen_viz.app.inputs import (
    TRACKING_FIELDS,
    Form,
    format_point,
    scenario_fields,
    values_of,
)
from samen_viz.app.origin import is_loopback, origin_check
from samen_viz.app.panel import Panel, legend_html
from samen_viz.app.picture import BACKGROUNDS, caption_lines, picture
from samen_viz.app.probe import Probe
from samen_viz.app.recording import record_camera, with_legend
from samen_viz.app.scene import SceneView
from samen_viz.app.view import View, frame_motion, whole_robot
from samen_viz.app.worker import LatestWorker
from samen_viz.config import PATH_NAMES
from samen_viz.errors import InvalidParameterError, SamenVizError
from samen_viz.native import stop_builds
from samen_viz.present import CONTROLLER_LABELS, start_words
from samen_viz.study.case import Case
from samen_viz.study.plan import Plan, get_planner
from samen_viz.trajectory import Trajectory
from samen_viz.validate import check_number

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

FPS = 60.0
"""Animation frame rate [1/s]."""

LAP_PAUSE = 0.6
"""Pause at the end of a lap of the race before it starts again [s]."""

RACE_REST_S = 1.0
"""How long the race waits, on its marks, after a new result before it restarts [s]: while a
user tunes, the machine plans instead of drawing race frames (in software WebGL one frame
takes 0.1–0.4 s and holds every change of the page behind it)."""

MAX_ERRORS = 100
"""Refusal messages kept (``SamenApp.errors``)."""

RENDER_TIMEOUT_S = 20.0
"""Longest wait for a browser to render a screenshot [s]."""

ECHO_WAIT = 2.0
"""How long after the app sets a browser's camera the poses it reports may still be ones it
sent before the view arrived [s]."""

COMPILE_AFTER_S = 5.0
"""How long after the first result the planner's derivatives are compiled or loaded [s]."""

GUI_WINDOW_S = 0.02
"""Longest wait for the panel's messages to leave before the scene's (viser sends a window of
messages every 1/60 s) [s]."""

QUIET_S = 1.0
"""How long a field must stay unchanged before an invalid value in it is refused and put back
(a person typing "-0.3" passes through "-0") [s]."""


class SamenApp:
    """The app; ``SamenApp(port=0)`` in tests, :func:`serve` for people."""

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
    ) -> None:
        """Start the server, build the scene and the panel, and plan the first case.

        Args:
            host: interface to bind (loopback unless told otherwise).
            port: TCP port; 0 takes a free one.
            case: the first case (default: the paper preset, default gains).
            exports: where files are written.
            animate: run the 60 fps animation thread (tests may turn it off).
            quiet_s: how long a field must rest before an invalid value in it is refused.
            compile_nlp: once the first result is out, compile the planner's Jacobian and
                Hessian to native code on a thread of its own (a minute or more the first
                time, then loaded from the private cache); warm re-plans use them from then
                on (:meth:`~samen_viz.planning.transcription.PointMassOCP.compile_derivatives`).
            atlas: an atlas folder to show in the Atlas tab from the start.
        """
        self.base = case or Case()
        self.exports = exports
        self.budget = ExportBudget()
        check_listen(host, port)  # viser would hang on an address it cannot bind
        with contextlib.redirect_stdout(io.StringIO()), origin_check(host) as check:
            # (viser prints a banner even with verbose=False)
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.origin_checked = check["installed"]
        """Whether websocket upgrades from foreign origins are refused (see app.origin)."""
        if not self.origin_checked:
            log.warning("viser started its server another way: the origin check is not active")
        self.engine = Engine()
        self._lock = threading.Lock()
        self._snapshot: Snapshot | None = None
        self.probe = Probe()
        """What the app measures of itself, for the bench (``samen_viz.app.probe``)."""
        self.errors: list[str] = []
        """Messages of refused requests, newest last (the last ``MAX_ERRORS``)."""
        self._published = threading.Condition()
        self._anim_t = 0.0
        self._playing = True
        self._scrubbing = False
        self._paused_for_recording = threading.Event()
        self._race_rests_until = 0.0  # monotonic time; no race frames before (see _busy)
        self._compile_nlp = compile_nlp
        self._compile_thread: threading.Thread | None = None
        self.compiled: threading.Event = threading.Event()
        """Set once the planner's derivatives are compiled (or could not be)."""
        self.compile_note: str | None = None
        """How the compile went, in words (None before it ends)."""
        self._stop = threading.Event()
        self._writing = threading.local()  # set while the server itself writes a field
        self._touched: dict[str, float] = {}  # field → when a browser last changed it
        self._last_value: dict[str, object] = {}  # field → the value of its last change
        self._fields: queue.Queue = queue.Queue()  # field changes, applied in order
        self._timers: dict[str, threading.Timer] = {}
        self._quiet_s = quiet_s
        self._speed = 1.0  # the race's speed, as last checked (see _on_speed)
        self._exporting = threading.Lock()  # one screenshot or recording at a time
        self.field_updates = 0
        """How many field changes have arrived (from browsers, gizmos or code)."""

        robot = self.base.scenario.robot
        fields = {**scenario_fields(robot), **TRACKING_FIELDS}
        self.form = Form(fields, self.base)
        self.scene = SceneView(self.server, robot, self._on_marker)
        self.panel = Panel(self.server, self.base, fields, self._on_field, self._on_view)
        self.panel.play.on_click(lambda _e: self.toggle_play())
        self.panel.reset.on_click(lambda _e: self.reset())
        self.panel.time.on_update(self._on_scrub)
        self.panel.speed.on_update(self._on_speed)
        self.panel.screenshot.on_click(self._on_screenshot)
        self.panel.export_json.on_click(self._on_export_json)
        self.panel.export_html.on_click(self._on_export_html)
        self.panel.gizmo.on_click(lambda _e: self.scene.show_gizmo(_gizmo(self.panel.gizmo.value)))
        self.panel.frame_motion.on_click(lambda e: self.frame(e.client))
        self.panel.frame_robot.on_click(lambda e: self._show_robot(e.client))
        self.atlas = AtlasView(
            self.server,
            self.panel.tabs,
            robot,
            exports,
            lambda: self.form.case,
            self._on_atlas_pick,
            lambda client, title, body, color: (
                _notify(client, title, body, color=color)
                if client is not None
                else self.notify(title, body, color=color)
            ),
            preload=atlas,
            on_shown=lambda: [self._show_robot(c) for c in self.server.get_clients().values()],
        )
        self._views: dict[int, View] = {}  # client → the view the app last gave it
        self._framed_for: dict[int, tuple[int, int]] = {}  # client → the canvas size it fits
        self._moved: dict[int, bool] = {}  # client → moved its camera since
        self._awaiting: dict[int, float] = {}  # client → until when the app's view is on its
        # way (poses reported before it arrives are not its user's)
        sc = self.base.scenario
        self._default_view = frame_motion(
            {"chord": np.stack([sc.start_world, sc.goal_world])}, sc.start, sc.goal, sc.robot
        )
        self._set_initial_camera(self._default_view)
        self.server.on_client_connect(self._on_connect)
        self.scene.set_endpoints(sc.start_world, sc.goal_world)

        self._field_thread = threading.Thread(
            target=self._apply_fields, name="samen-fields", daemon=True
        )
        self._field_thread.start()
        self.worker: LatestWorker[Case, Snapshot] = LatestWorker(
            lambda case: self.engine.compute(case, self._publish_plan, self.worker.pending),
            self._publish,
            self._refuse,
            self._busy,
        )
        # framing a new move takes ~0.15 s a view: on a thread of its own, newest move only,
        # so the worker goes straight on to the next change (a drag of the goal)
        self._framer: LatestWorker[Snapshot, None] = LatestWorker(
            self._reframe, lambda snap, _, __: None, lambda snap, exc: None
        )
        self._anim_thread: threading.Thread | None = None
        if animate:
            self._anim_thread = threading.Thread(
                target=self._animate, name="samen-anim", daemon=True
            )
            self._anim_thread.start()
        self.request()

    # --- public ---------------------------------------------------------------------------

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
        with self._lock:
            return self._snapshot

    def request(self) -> None:
        """Queue a computation of the accepted values."""
        with self.form.lock:
            self.worker.submit(self.form.case)

    def wait_for(self, generation: int, timeout: float = 60.0) -> Snapshot | None:
        """Block until a snapshot of at least ``generation`` is published (or time runs out)."""
        deadline = time.monotonic() + timeout
        with self._published:
            while True:
                snap = self.snapshot
                if snap is not None and snap.generation >= generation:
                    return snap
                left = deadline - time.monotonic()
                if left <= 0:
                    return snap
                self._published.wait(left)

    def wait_until(self, predicate: Callable[[], bool], timeout: float = 60.0) -> bool:
        """Block until ``predicate()`` holds — checked whenever a snapshot is published or a
        change refused — or ``timeout`` seconds pass; returns whether it holds."""
        deadline = time.monotonic() + timeout
        with self._published:
            while not predicate():
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._published.wait(min(left, 0.1))
        return True

    def settle(self, timeout: float = 60.0) -> bool:
        """Block until no computation and no deferred refusal is pending; False on timeout."""
        deadline = time.monotonic() + timeout
        while True:
            if not self.worker.wait_idle(max(0.0, deadline - time.monotonic())):
                return False
            if not self._framer.wait_idle(max(0.0, deadline - time.monotonic())):
                return False
            with self._published:
                if not self._timers and self._fields.unfinished_tasks == 0:
                    if self.worker.wait_idle(0.0) and self._framer.wait_idle(0.0):
                        return True
                    continue
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._published.wait(min(left, 0.05))

    def reset(self) -> None:
        """Every field back to the app's first case (the preset, default gains), planned."""
        with self.form.lock:
            self.form.reset(self.base)
            for name, value in values_of(self.base).items():
                self._cancel(name)
                self._write(name, value)
            self.worker.submit(self.form.case)

    def set_move(self, start: ArrayLike, goal: ArrayLike) -> bool:
        """Plan the move from ``start`` to ``goal`` (both fields at once, rounded to 1 mm as
        a gizmo's are); False, with a notification, when it is refused."""
        values = {
            "start": format_point(np.round(np.asarray(start, dtype=float), 3)),
            "goal": format_point(np.round(np.asarray(goal, dtype=float), 3)),
        }
        with self.form.lock:
            try:
                case = self.form.propose_many(values)
            except SamenVizError as exc:
                self._remember(str(exc))
                self.notify("Cannot plan this", str(exc), color="red")
                return False
            for name in values:
                self._cancel(name)
                self._write(name, self.form.value(name))
            if case is not None:
                self.worker.submit(case)
        return True

    def _on_atlas_pick(self, start: FloatArray, goal: FloatArray, index: int) -> None:
        if self.set_move(start, goal):
            self.notify(
                "A move from the atlas",
                f"point {index}: from {format_point(np.round(start, 3))} to "
                f"{format_point(np.round(goal, 3))} m",
            )

    def toggle_play(self) -> None:
        """Play or pause the race."""
        self._playing = not self._playing
        self.panel.play.label = "Pause" if self._playing else "Play"

    def stop(self) -> None:
        """Stop the animation, the field thread, the worker and the server."""
        self._stop.set()
        self._fields.put(None)
        self._field_thread.join(timeout=5.0)
        for name in list(self._timers):
            self._cancel(name)
        if self._anim_thread is not None:
            self._anim_thread.join(timeout=5.0)
        if self._compile_thread is not None and not self.compiled.is_set():
            stop_builds()  # a compile of the planner's derivatives dies with the app
            self._compile_thread.join(timeout=5.0)  # and cleans its build folder up
        self.atlas.stop()
        self.worker.stop()
        self._framer.stop()
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()

    # --- worker callbacks (worker thread) --------------------------------------------------

    def _compile(self, case: Case) -> None:
        """Compile the planner's derivatives (thread of its own; see ``compile_nlp``), once
        the page has had ``COMPILE_AFTER_S`` to show the first result (even a cache load takes
        a core for most of a second, which the page's start then misses)."""
        if self._stop.wait(COMPILE_AFTER_S):
            self.compile_note = "not compiled: the app stopped first"
            self.compiled.set()
            return
        sc = case.scenario
        try:
            built = get_planner(sc.robot, sc.nodes).ocp.compile_derivatives()
            self.compile_note = "; ".join(
                f"{name}: {b.source} ({b.build_ms / 1e3:.1f} s)"
                + (f", {b.reason}" if b.reason else "")
                for name, b in built.items()
            )
        except Exception as exc:  # the VM keeps working: say so, never fail the app
            self.compile_note = f"not compiled: {exc!r}"
        log.info("planner derivatives: %s", self.compile_note)
        self.compiled.set()

    def _publish_plan(self, case: Case, plan: Plan, timings: dict[str, float]) -> None:
        """A change's plan, before its Theorem 2 fit and tracking (worker thread): Table 1 at
        once; the paths only if a newer change is waiting (else they come with the whole
        snapshot a moment later: in software WebGL each 3-D frame costs 0.1–0.4 s, so one per
        change). Nothing to show when the plan did not change (gains, disturbances)."""
        if not timings:
            return
        self.panel.show_plan(case, plan)
        words = _stage_words(plan, timings)
        self.panel.set_busy(True, f"**Planned** ({words}); fitting Theorem 2 and tracking…")
        self._send_gui_first()
        self.probe.record(
            "plan_latencies_ms", 1e3 * (time.perf_counter() - self.worker.started_from)
        )
        if not self.worker.pending():
            return
        with self.server.atomic():
            self._show_move(case, plan.trajectories())

    def _show_move(self, case: Case, trajectories: dict[str, Trajectory | None]) -> None:
        """The endpoints and the paths of a case in the scene."""
        sc = case.scenario
        self.scene.set_endpoints(sc.start_world, sc.goal_world, move_gizmos=not self._dragging)
        for name, traj in trajectories.items():
            self.scene.set_path(name, None if traj is None else traj.p)

    def _send_gui_first(self) -> None:
        """Let the GUI messages written so far leave in a message window of their own.

        The page applies a batch that touches only the panel at once, but holds one that
        also changes the 3-D scene until its next frame — hundreds of ms in software WebGL.
        So tables go first, the scene after; waits at most ``GUI_WINDOW_S`` (viser's own
        window is 1/60 s)."""
        self.server.flush()
        buffer = getattr(getattr(self.server, "_websock_server", None), "_broadcast_buffer", None)
        deadline = time.monotonic() + GUI_WINDOW_S
        try:
            last = buffer.message_counter - 1  # type: ignore[union-attr]
            while time.monotonic() < deadline:
                if all(c >= last for c in list(buffer.generator_cursors.values())):  # type: ignore[union-attr]
                    return
                time.sleep(0.001)
        except AttributeError:  # another viser: wait one window
            time.sleep(max(0.0, deadline - time.monotonic()))

    def _publish(self, case: Case, snap: Snapshot, submitted_at: float) -> None:
        sc = case.scenario
        previous = self.snapshot
        moved = previous is None or (previous.case.scenario.start, previous.case.scenario.goal) != (
            sc.start,
            sc.goal,
        )
        self.panel.show(snap)
        self._send_gui_first()
        with self.server.atomic():
            self._show_move(case, snap.trajectories)
            self._show_tracked(snap)
            self.draw(snap, 0.0)  # the race on its marks, until it restarts
        with self._lock:
            first = self._snapshot is None
            self._snapshot = snap
            self._anim_t = 0.0
            self._race_rests_until = time.monotonic() + RACE_REST_S
        if first and self._compile_nlp:
            self._compile_thread = threading.Thread(
                target=self._compile, args=(case,), name="samen-compile", daemon=True
            )
            self._compile_thread.start()
        latency = 1e3 * (time.perf_counter() - submitted_at)
        self.probe.record("latencies_ms", latency)
        self.panel.set_busy(False, status_words(snap, latency))
        if moved:
            self._framer.submit(snap)
        missing = [f"{name}: {p.reason}" for name, p in snap.plan.paths.items() if not p.available]
        if missing:  # the other paths are planned and shown; say what is not there
            self.notify("Not every path can be planned", "; ".join(missing), color="yellow")
        with self._published:
            self._published.notify_all()

    def _refuse(self, case: Case, exc: Exception) -> None:
        """The worker could not compute ``case``: put back the fields it changed."""
        message = str(exc) if isinstance(exc, SamenVizError) else f"internal error: {exc!r}"
        self._race_rests_until = 0.0
        self._remember(message)
        snap = self.snapshot
        if snap is not None:  # the plan stage may have shown the refused case's Table 1
            self.panel.show_plan(snap.case, snap.plan)
        kept = "the last good result stays on screen" if snap else "nothing planned yet"
        self.panel.set_busy(False, f"refused: {message} — {kept}")
        self.notify("Cannot plan this", message, color="red")
        if snap is not None:
            good, bad = values_of(snap.case), values_of(case)
            for name in good:
                if bad[name] != good[name] and self.form.revert(name, bad[name], good[name]):
                    self._restore_when_quiet(name)
        with self._published:
            self._published.notify_all()

    def _busy(self, busy: bool) -> None:
        if busy:
            # the race sends no frames while a change is computed, and rests a moment after
            # it: the page then has no 3-D frame to draw before the new tables (see
            # _send_gui_first), and the solver has the machine to itself
            self._race_rests_until = math.inf
            first = self.snapshot is None
            self.panel.set_busy(
                True,
                "**Planning…** the first time the planner is built and the kernel loaded: a few "
                "seconds"
                if first
                else "**Planning and simulating…**",
            )

    def notify(self, title: str, body: str, color: str | None = None) -> None:
        """Show a notification in every connected browser."""
        for client in list(self.server.get_clients().values()):
            _notify(client, title, body, color=color)

    # --- GUI callbacks (viser's threads) ----------------------------------------------------

    _dragging = False

    def _on_field(self, name: str, value: object, client: viser.ClientHandle | None) -> None:
        """A field changed (a browser's message, in arrival order, or the server's code):
        queue it for the field thread, which applies changes one by one, in order, each with
        its own value (a callback that read the field later could see a newer value)."""
        if getattr(self._writing, "name", None) == name:
            return  # the server's own write
        self._fields.put((name, value, client))

    def _apply_fields(self) -> None:
        while True:
            item = self._fields.get()
            try:
                if item is None:
                    return
                self._apply_field(*item)
            except Exception:  # a bug: report it, keep serving
                log.exception("a field change failed")
            finally:
                self._fields.task_done()
                with self._published:
                    self._published.notify_all()

    def _apply_field(self, name: str, value: object, client: viser.ClientHandle | None) -> None:
        """Plan a change at once if valid; if not, wait for the typing to stop.

        A number typed key by key passes through values nobody meant ("-0" on the way to
        "-0.3"): a valid one is planned like a slider position, an invalid one is only refused
        — and the field put back — after ``QUIET_S`` without a change, and the server never
        writes into a field a browser changed less than ``QUIET_S`` ago.
        """
        with self.form.lock:
            self.field_updates += 1
            self._touched[name] = time.monotonic()
            self._last_value[name] = value
            try:
                case = self.form.propose(name, value)
            except SamenVizError as exc:
                self._after_quiet(name, partial(self._refuse_field, name, value, exc, client))
                return
            self._cancel(name)
            if case is not None:
                self.worker.submit(case)  # under the lock: requests leave in order

    def _refuse_field(self, name: str, value: object, exc: Exception, client) -> None:
        if not _same(self._last_value.get(name), value):
            return  # changed again since: that change decides
        message = str(exc)
        self._remember(message)
        self.panel.set_busy(False, f"refused: {message} — the last good result stays on screen")
        targets = [client] if client is not None else list(self.server.get_clients().values())
        for c in targets:
            _notify(c, "Cannot plan this", message, color="red")
        self._write(name, self.form.value(name))

    def _remember(self, message: str) -> None:
        self.errors.append(message)
        del self.errors[:-MAX_ERRORS]

    def _restore_when_quiet(self, name: str) -> None:
        self._after_quiet(name, lambda: self._write(name, self.form.value(name)))

    def _after_quiet(self, name: str, action: Callable[[], None]) -> None:
        """Run ``action`` once field ``name`` has not changed for ``QUIET_S``."""
        self._cancel(name)
        stamp = self._touched.get(name, 0.0)
        wait = max(0.0, stamp + self._quiet_s - time.monotonic())

        def fire() -> None:
            with self.form.lock:
                if self._timers.get(name) is not timer:
                    return  # cancelled or replaced
                try:
                    if self._touched.get(name, 0.0) == stamp and not self._stop.is_set():
                        action()
                finally:
                    del self._timers[name]
            with self._published:
                self._published.notify_all()

        timer = threading.Timer(wait, fire)
        timer.daemon = True
        self._timers[name] = timer
        timer.start()

    def _cancel(self, name: str) -> None:
        timer = self._timers.pop(name, None)
        if timer is not None:
            timer.cancel()

    def _write(self, name: str, value: object) -> None:
        """Put a value into a field (and move its marker) without treating it as a request."""
        self._writing.name = name
        try:
            shown = format_point(value) if self.form.fields[name].is_point else value
            self.panel.fields[name].value = shown
        finally:
            self._writing.name = None
        if name in ("start", "goal"):
            self.scene.set_endpoints(
                np.asarray(self.form.value("start")), np.asarray(self.form.value("goal"))
            )

    def _on_marker(self, name: str, position: np.ndarray, finished: bool) -> None:
        self._dragging = not finished
        # to 1 mm; setting the field runs _on_field
        self.panel.fields[name].value = format_point(np.round(position, 3))

    def _on_speed(self, event: viser.GuiEvent) -> None:
        v = self.panel.speed.value
        if isinstance(v, (int, float)) and math.isfinite(v) and 0.05 <= v <= 2.0:
            self._speed = float(v)
        else:  # the animation keeps its own checked copy; the slider is put back
            self.panel.speed.value = self._speed

    def _on_view(self) -> None:
        snap = self.snapshot
        if snap is not None:
            self.panel.refresh_plots(snap, self._anim_t)
            self._show_tracked(snap)

    def _show_tracked(self, snap: Snapshot) -> None:
        """The followed run as tracked, its error magnified (labelled with the factor)."""
        path, ctrl = self.panel.followed
        run = snap.run(path, ctrl)
        gain = self.panel.magnification
        robot = snap.case.scenario.robot
        if run is None:
            self.scene.set_tracked(None, None, gain)
            self.panel.legend.content = legend_html(robot.tension_min, robot.tension_max)
        else:
            self.scene.set_tracked(run.p_ref, run.p, gain)
            self.panel.legend.content = legend_html(
                robot.tension_min, robot.tension_max, self.tracked_words()
            )

    # --- the camera -------------------------------------------------------------------------

    def _camera_size(self, client: viser.ClientHandle) -> tuple[int, int]:
        """The client's canvas size (1280 × 720 before it has said)."""
        try:
            w, h = int(client.camera.image_width), int(client.camera.image_height)
        except Exception:
            w = h = 0
        return (w, h) if w > 16 and h > 16 else (1280, 720)

    def motion_view(self, snap: Snapshot | None, width: int, height: int) -> View:
        """The default view of a snapshot's move for a picture of ``width`` × ``height``."""
        if snap is None:
            return self._default_view
        sc = snap.case.scenario
        paths = {n: t.p for n, t in snap.trajectories.items() if t is not None}
        return frame_motion(paths, sc.start, sc.goal, sc.robot, width, height)

    def view_of(self, client_id: int) -> View | None:
        """The view the app last gave a browser (None before it has given one)."""
        return self._views.get(client_id)

    def camera_moved(self, client_id: int) -> bool:
        """Whether a browser's user has moved its camera since the app last set it."""
        return self._moved.get(client_id, False)

    def _set_initial_camera(self, view: View) -> None:
        cam = self.server.initial_camera
        cam.up, cam.fov = view.up, view.fov
        cam.position, cam.look_at = view.eye, view.target

    def apply_view(self, client: viser.ClientHandle, view: View) -> None:
        """Point a browser's camera (and remember that the app, not its user, moved it)."""
        cid = client.client_id
        self._views[cid] = view
        self._moved[cid] = False
        self._awaiting[cid] = time.monotonic() + ECHO_WAIT
        try:
            with client.atomic():
                client.camera.up_direction = view.up
                client.camera.fov = view.fov
                client.camera.position = view.eye
                client.camera.look_at = view.target
        except Exception:  # a browser closing harms nothing
            log.debug("could not set a client's camera", exc_info=True)

    def frame(self, client: viser.ClientHandle | None) -> None:
        """“Frame the motion”: give a browser the default view of the current move."""
        self._frame(client)

    def _frame(
        self,
        client: viser.ClientHandle | None,
        snap: Snapshot | None = None,
        views: dict[tuple[int, int], View] | None = None,
        *,
        asked: bool = True,
    ) -> None:
        """Give a browser the view of ``snap``'s move (default: the latest) for its canvas;
        ``views`` holds views already made, by canvas size (framing takes ~0.15 s, seconds on
        a busy machine). A view the user did not ask for (``asked=False``) is dropped if they
        moved the camera while it was being made."""
        if client is None:
            return
        cid = client.client_id
        size = self._camera_size(client)
        self._framed_for[cid] = size
        views = {} if views is None else views
        if size not in views:
            views[size] = self.motion_view(snap or self.snapshot, *size)
        if not asked and self._moved.get(cid, False):
            return
        self.apply_view(client, views[size])

    def _show_robot(self, client: viser.ClientHandle | None) -> None:
        if client is not None:
            view = whole_robot(self.base.scenario.robot, *self._camera_size(client))
            self.apply_view(client, view)
            self._moved[client.client_id] = True  # a view the user asked for: keep it

    def _reframe(self, snap: Snapshot) -> None:
        """A new move: frame it for every browser whose user has not moved the camera; tell
        the others how to."""
        self._default_view = self.motion_view(snap, 1280, 720)
        self._set_initial_camera(self._default_view)
        views = {(1280, 720): self._default_view}
        for client in list(self.server.get_clients().values()):
            if self._moved.get(client.client_id, False):
                _notify(
                    client,
                    "The move changed",
                    "Your view is kept: “Frame the motion” (View & export) shows the new move.",
                    auto_close=6.0,
                )
            else:
                self._frame(client, snap, views, asked=False)

    async def _on_camera(self, camera: viser.CameraHandle) -> None:
        """A browser's camera changed: by its user, unless it is where the app put it.

        On viser's event loop, so each call sees the pose its own message carried, in order.
        Until the browser reports the app's view (or ``ECHO_WAIT`` passes) what it reports was
        sent before the view arrived — the page's own start-up poses — not its user's."""
        cid = camera.client.client_id
        view = self._views.get(cid)
        if view is None:
            return
        pose = (np.array(camera.position), np.array(camera.look_at))
        at_view = _same_pose(pose, _pose(view))
        framed = self._framed_for.get(cid)
        size = self._camera_size(camera.client)
        if (
            framed is not None
            and _aspect_changed(size, framed)
            and not self._moved.get(cid, False)
            and (at_view or cid in self._awaiting)
        ):
            # the canvas is not the shape the view was framed for (the page's first report, or
            # a resized window) and still shows the app's view, not a drag: frame it again,
            # off the event loop (it takes ~0.1 s). Only the shape counts: viser lowers the
            # canvas's resolution when frames are slow (1280 × 720 reported as 1120 × 630)
            self._framed_for[cid] = size
            await asyncio.get_running_loop().run_in_executor(
                None, partial(self._frame, camera.client, asked=False)
            )
            return
        due = self._awaiting.get(cid)
        if due is not None:
            if at_view or time.monotonic() > due:
                self._awaiting.pop(cid, None)
            if at_view or time.monotonic() <= due:
                return
        if not at_view:
            self._moved[cid] = True

    def _on_scrub(self, event: viser.GuiEvent) -> None:
        if self._scrubbing:  # our own update from the animation thread
            return
        t = self.panel.time.value
        if not (isinstance(t, (int, float)) and math.isfinite(t)):
            self._scrubbing = True  # a NaN or infinite time: put the scrubber back
            self.panel.time.value = round(self._anim_t, 3)
            self._scrubbing = False
            return
        self._playing = False
        self.panel.play.label = "Play"
        self._anim_t = float(np.clip(t, 0.0, self.panel.time.max))

    def _shot_size(self, client: viser.ClientHandle) -> tuple[int, int]:
        """The picture size the panel asks for (checked: a browser can send anything)."""
        choice = self.panel.shot_size.value
        if choice == "1280 × 720":
            return 1280, 720
        if choice == "1920 × 1080":
            return 1920, 1080
        if choice == "custom":
            return (
                _pixels("width", self.panel.shot_width.value),
                _pixels("height", self.panel.shot_height.value),
            )
        w, h = self._camera_size(client)  # as on screen, at twice the pixels, within 4096
        k = min(2.0, 4096 / max(w, h))
        return _pixels("width", round(w * k)), _pixels("height", round(h * k))

    def render_picture(
        self, client: viser.ClientHandle, width: int, height: int, pixel_scale: float | None = None
    ):
        """The client's view, rendered at ``width`` × ``height`` with the gizmo hidden, as the
        picture to keep (background and caption as the panel says); lines ``pixel_scale``
        times as wide as on screen (by default the picture's height over the screen's: as
        wide as the user sees them).

        Raises:
            Exception: what the render raises (no WebGL, a closed tab, a timeout).
        """
        if pixel_scale is None:
            pixel_scale = height / self._camera_size(client)[1]
        show_again = self.scene.hide_for_export(pixel_scale)
        try:
            image = client.get_render(
                height=height, width=width, transport_format="png", timeout=RENDER_TIMEOUT_S
            )
        finally:
            show_again()
        snap = self.snapshot
        background = self.panel.background.value
        return picture(
            np.asarray(image, dtype=np.uint8),
            snap.plan if snap is not None else None,
            background if background in BACKGROUNDS else "white",
            bool(self.panel.caption.value),
            self.tracked_words(),
        )

    def tracked_words(self) -> str:
        """What the violet line is: "tracked by PID, error × 100"."""
        _, ctrl = self.panel.followed
        return f"tracked by {CONTROLLER_LABELS[ctrl]}, error × {self.panel.magnification:g}"

    def _on_screenshot(self, event: viser.GuiEvent) -> None:
        client = event.client
        if client is None:
            return
        try:
            width, height = self._shot_size(client)
            self.budget.check()
        except SamenVizError as exc:
            _notify(client, "Screenshot refused", str(exc), color="red")
            return
        # one render at a time: a render waits on the browser (up to RENDER_TIMEOUT_S), and a
        # flood of clicks would otherwise hold every one of viser's callback threads
        if not self._exporting.acquire(blocking=False):
            _notify(client, "Screenshot refused", "another export is being made", color="red")
            return
        try:
            img = self.render_picture(client, width, height)
        except Exception as exc:  # no WebGL, a closed tab, a timeout
            _notify(client, "Screenshot failed", str(exc) or type(exc).__name__, color="red")
            return
        finally:
            self._exporting.release()
        buf = io.BytesIO()
        img.save(buf, format="PNG")
        self._save(client, "screenshot", "png", buf.getvalue())

    def _on_export_json(self, event: viser.GuiEvent) -> None:
        snap = self.snapshot
        if snap is None or event.client is None:
            return
        self._save(
            event.client, "results", "json", results_json(snap.plan.to_dict(), snap.track.to_dict())
        )

    def _on_export_html(self, event: viser.GuiEvent) -> None:
        if event.client is None:
            return
        try:
            self.budget.check()
        except SamenVizError as exc:
            _notify(event.client, "Recording refused", str(exc), color="red")
            return
        if not self._exporting.acquire(blocking=False):
            _notify(event.client, "Recording refused", "another export is being made", color="red")
            return
        try:
            html = self.record_html(view=self._client_view(event.client))
        finally:
            self._exporting.release()
        if html is not None:
            self._save(event.client, "race", "html", html.encode())

    def _save(self, client, kind: str, ext: str, data: bytes) -> None:
        """Write an export under exports/ (within the budget) and send it to the browser."""
        try:
            self.budget.charge(len(data))
        except SamenVizError as exc:
            _notify(client, "Export refused", str(exc), color="red")
            return
        path = write_bytes(kind, ext, data, self.exports).resolve()
        client.send_file_download(path.name, data, save_immediately=True)
        _notify(client, f"Saved {path.name}", str(path), auto_close=10.0)

    # --- the race -----------------------------------------------------------------------------

    def _client_view(self, client: viser.ClientHandle) -> View:
        """Where a browser's camera is now."""
        cam = client.camera
        return View(
            tuple(map(float, cam.position)),
            tuple(map(float, cam.look_at)),
            float(cam.fov),
            tuple(map(float, cam.up_direction)),
        )

    def record_html(self, fps: float = 30.0, view: View | None = None) -> str | None:
        """One lap of the race as a self-contained HTML page that plays offline, seen from
        ``view`` (the default view when None), with the gizmo hidden and a legend."""
        snap = self.snapshot
        if snap is None:
            return None
        self._paused_for_recording.set()
        show_again = self.scene.hide_for_export()
        try:
            serializer = self.server.get_scene_serializer()
            record_camera(serializer, view or self._default_view)
            for t in np.arange(0.0, snap.duration + 1.0 / fps, 1.0 / fps):
                self.draw(snap, float(t))
                serializer.insert_sleep(1.0 / fps)
            return with_legend(serializer.as_html(), caption_lines(snap.plan, self.tracked_words()))
        finally:
            show_again()
            self._paused_for_recording.clear()

    def draw(self, snap: Snapshot, t: float) -> None:
        """Put every moving thing where it is at race time ``t``."""
        with self.server.atomic():
            for name in PATH_NAMES:
                traj = snap.trajectories.get(name)
                if traj is not None:  # 1 ms samples: a lookup, not an interpolation, per frame
                    k = min(int(np.searchsorted(traj.t, t)), len(traj.t) - 1)
                    self.scene.set_ghost(name, traj.p[k])
            path, ctrl = self.panel.followed
            run = snap.run(path, ctrl)
            if run is None:  # the followed path has no trajectory: park at the start
                self.scene.set_robot(
                    snap.case.scenario.start_world,
                    np.full(4, snap.case.scenario.robot.tension_min),
                )
                return
            k = min(int(t * snap.case.sim.rate_hz), len(run.t) - 1)
            self.scene.set_robot(run.p[k], run.tensions[k])

    def _animate(self) -> None:
        period = 1.0 / FPS
        frame = 0
        last = time.perf_counter()
        while not self._stop.is_set():
            now = time.perf_counter()
            dt, last = now - last, now
            self.probe.record("frame_ms", 1e3 * dt)
            snap = self.snapshot
            if (
                snap is not None
                and not self._paused_for_recording.is_set()
                and time.monotonic() >= self._race_rests_until
            ):
                try:  # never let a frame kill the animation
                    if self._playing:
                        lap = snap.duration + LAP_PAUSE
                        self._anim_t = math.fmod(self._anim_t + dt * self._speed, lap)
                    t = min(self._anim_t, snap.duration)
                    self.draw(snap, t)
                    if frame % 12 == 0:  # plots and scrubber at 5 Hz (each sends kilobytes)
                        self.panel.refresh_plots(snap, t)
                        if self._playing:
                            self._scrubbing = True
                            self.panel.time.value = round(t, 3)
                            self._scrubbing = False
                except Exception:
                    log.debug("animation frame failed", exc_info=True)
            frame += 1
            time.sleep(max(0.0, period - (time.perf_counter() - now)))

    def _on_connect(self, client: viser.ClientHandle) -> None:
        """Frame the motion for every new browser (and follow its camera from then on)."""
        client.camera.on_update(self._on_camera)
        self._frame(client, asked=False)


def _aspect_changed(a: tuple[int, int], b: tuple[int, int]) -> bool:
    """Whether two canvas sizes (width, height) differ in shape by more than 1 %."""
    return abs(a[0] / a[1] - b[0] / b[1]) > 0.01 * (b[0] / b[1])


def _pose(view: View) -> tuple[FloatArray, FloatArray]:
    return np.asarray(view.eye, float), np.asarray(view.target, float)


def _same_pose(a: tuple[FloatArray, FloatArray], b: tuple[FloatArray, FloatArray]) -> bool:
    """Camera poses (eye, target) equal to a thousandth of the viewing distance."""
    scale = max(float(np.linalg.norm(b[0] - b[1])), 1e-6)
    return bool(
        np.linalg.norm(a[0] - b[0]) <= 1e-3 * scale and np.linalg.norm(a[1] - b[1]) <= 1e-3 * scale
    )


def _notify(client, title: str, body: str, color: str | None = None, auto_close: float = 8.0):
    try:
        client.add_notification(title, body, auto_close_seconds=auto_close, color=color)
    except Exception:  # a browser closing mid-call harms nothing
        log.debug("notification to a closing client failed", exc_info=True)


def check_listen(host: str, port: int) -> None:
    """Refuse, before viser tries, an address this machine cannot listen on.

    Raises:
        InvalidParameterError: for a host that is not an address of this machine, or a port
            in use — naming them (viser itself would wait forever on the first and silently
            take the next port on the second).
    """
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        raise InvalidParameterError(f"cannot serve on host {host!r}: {exc}") from None
    family, kind, proto, _, address = infos[0]
    with socket.socket(family, kind, proto) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server will
        try:
            probe.bind(address)
        except OSError as exc:
            what = "is in use: choose another with --port" if exc.errno == errno.EADDRINUSE else ""
            raise InvalidParameterError(
                f"cannot serve on {host}:{port}: {what or exc.strerror or exc}"
            ) from None


def _gizmo(choice: object) -> str | None:
    return choice if choice in ("start", "goal") else None


def _stage_words(plan: Plan, ms: dict[str, float]) -> str:
    """What the plan stage recomputed, and how long it took."""
    done = []
    if "classic" in ms:
        done.append(f"classic paths {ms['classic']:.0f} ms")
    if "optimal" in ms and plan.optimal is not None:
        done.append(f"optimal path {ms['optimal']:.0f} ms")
    return ", ".join(done)


def status_words(snap: Snapshot, latency_ms: float) -> str:
    """What was recomputed and how long it took, in words a user reads."""
    done = []
    ms = snap.compute_ms
    if "classic" in ms:
        done.append(f"timed the brachistochrone and the straight line ({ms['classic']:.0f} ms)")
    if "optimal" in ms and snap.plan.optimal is not None:
        opt = snap.plan.optimal
        done.append(
            f"re-planned the optimal path ({ms['optimal']:.0f} ms; the solver "
            f"{start_words(opt.start_used)})"
        )
    if "theorem2" in ms:
        done.append(f"checked Theorem 2 ({ms['theorem2']:.0f} ms)")
    if "track" in ms:
        done.append(f"tracked the {len(snap.track.results)} runs ({ms['track']:.0f} ms)")
    what = "; ".join(done) or "nothing to recompute"
    return f"Updated {latency_ms:.0f} ms after the change: {what}."


def _same(a: object, b: object) -> bool:
    """Equal values, NaN included (a browser may send NaN; NaN != NaN)."""
    return a == b or repr(a) == repr(b)


def _pixels(name: str, value: object) -> int:
    """A screenshot size a browser sent, checked as the command line checks it."""
    v = check_number(name, value, 64, 4096, "px")
    if v != int(v):
        raise InvalidParameterError(f"{name} must be a whole number of px, got {v:g}")
    return int(v)


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def serve(
    host: str = "127.0.0.1",
    port: int = 8080,
    on_ready: Callable[[SamenApp], None] | None = None,
    atlas: Path | None = None,
) -> None:
    """Run the app until interrupted (Ctrl-C); ``atlas``: a folder to show in the Atlas tab."""
    app = SamenApp(host=host, port=port, compile_nlp=True, atlas=atlas)
    if not is_loopback(host):
        print(
            f"warning: serving on {host}, not only this machine: there is no authentication, "
            "so anyone who can reach this port can move the robot's plan and write exports "
            "on this machine",
            file=sys.stderr,
            flush=True,
        )
    print(f"samen_viz is running at {app.url} (Ctrl-C to stop)", flush=True)
    if on_ready is not None:
        on_ready(app)
    with contextlib.suppress(ValueError):  # a terminate ends it like Ctrl-C (main thread only)
        signal.signal(signal.SIGTERM, _interrupt)
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        app.stop()
