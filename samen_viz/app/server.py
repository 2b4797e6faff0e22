"""The samen_viz app: a viser server with the scene, the panel, one worker and the race.

Threads. viser runs GUI callbacks on its thread pool; they only read the panel and hand the
settings to the :class:`~samen_viz.app.worker.LatestWorker`, which computes the newest request
alone and then publishes the snapshot (scene, tables, plots) under a lock. An animation thread
moves the ghosts, the cabled camera and its cables at 60 frames a second from the published
snapshot. Bad input never reaches the worker's result: the clients get a notification and the
last good snapshot stays on screen.
"""

from __future__ import annotations

import contextlib
import io
import logging
import math
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import viser

from samen_viz.app.engine import PATH_NAMES, Engine, Settings, Snapshot
from samen_viz.app.export import EXPORTS, encode_png, results_json, write_bytes
from samen_viz.app.panel import Panel
from samen_viz.app.scene import SceneView
from samen_viz.app.worker import LatestWorker
from samen_viz.errors import SamenVizError

log = logging.getLogger(__name__)

FPS = 60.0
"""Animation frame rate [1/s]."""

LAP_PAUSE = 0.6
"""Pause at the end of a lap of the race before it starts again [s]."""


class SamenApp:
    """The app; ``SamenApp(port=0)`` in tests, :func:`serve` for people."""

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 8080,
        settings: Settings | None = None,
        exports: Path = EXPORTS,
        animate: bool = True,
    ) -> None:
        """Start the server, build the scene and the panel, and plan the first case.

        Args:
            host: interface to bind (loopback unless told otherwise).
            port: TCP port; 0 takes a free one.
            settings: the first settings (default: the paper preset, default gains).
            exports: where files are written.
            animate: run the 60 fps animation thread (tests may turn it off).
        """
        self.base = settings or Settings()
        self.exports = exports
        with contextlib.redirect_stdout(io.StringIO()):  # viser prints a banner regardless
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.engine = Engine()
        self._lock = threading.Lock()
        self._snapshot: Snapshot | None = None
        self.latencies_ms: list[float] = []
        """Per published snapshot: from the GUI change to scene and panel set [ms]."""
        self.frame_ms: list[float] = []
        """Wall time between animation frames, the last few hundred [ms]."""
        self.errors: list[str] = []
        """Messages of refused requests, newest last."""
        self._published = threading.Condition()
        self._anim_t = 0.0
        self._playing = True
        self._scrubbing = False
        self._paused_for_recording = threading.Event()
        self._stop = threading.Event()
        self._suppress = False

        robot = self.base.scenario.robot
        self.scene = SceneView(self.server, robot, self._on_marker)
        self.panel = Panel(self.server, self.base, self.request, self._on_view)
        self.panel.play.on_click(lambda _e: self.toggle_play())
        self.panel.time.on_update(self._on_scrub)
        self.panel.screenshot.on_click(self._on_screenshot)
        self.panel.export_json.on_click(self._on_export_json)
        self.panel.export_html.on_click(self._on_export_html)
        self._frame_camera(self.base)
        self.server.on_client_connect(self._on_connect)
        self.scene.set_endpoints(self.base.scenario.start_world, self.base.scenario.goal_world)

        self.worker: LatestWorker[Settings, Snapshot] = LatestWorker(
            self.engine.compute, self._publish, self._refuse, self._busy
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
        """Read the panel and queue a computation (or notify why the values are refused)."""
        if self._suppress:
            return
        try:
            settings = self.panel.read(self.base)
        except SamenVizError as exc:
            self._refuse(None, exc)
            return
        self.worker.submit(settings)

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

    def toggle_play(self) -> None:
        """Play or pause the race."""
        self._playing = not self._playing
        self.panel.play.label = "Pause" if self._playing else "Play"

    def stop(self) -> None:
        """Stop the animation, the worker and the server."""
        self._stop.set()
        if self._anim_thread is not None:
            self._anim_thread.join(timeout=5.0)
        self.worker.stop()
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()

    # --- worker callbacks (worker thread) --------------------------------------------------

    def _publish(self, settings: Settings, snap: Snapshot, submitted_at: float) -> None:
        sc = settings.scenario
        with self.server.atomic():
            self.scene.set_endpoints(sc.start_world, sc.goal_world, move_gizmos=not self._dragging)
            for name, traj in snap.trajectories.items():
                self.scene.set_path(name, None if traj is None else traj.p)
            self.panel.show(snap)
        with self._lock:
            self._snapshot = snap
            self._anim_t = 0.0
        latency = 1e3 * (time.perf_counter() - submitted_at)
        self.latencies_ms.append(latency)
        stages = ", ".join(f"{k} {v:.0f} ms" for k, v in snap.compute_ms.items())
        self.panel.set_busy(
            False,
            f"updated in {latency:.0f} ms ({stages}); solver: "
            f"{snap.plan.optimal.status if snap.plan.optimal else '—'}",
        )
        missing = [f"{name}: {p.reason}" for name, p in snap.plan.paths.items() if not p.available]
        if missing:  # the other paths are planned and shown; say what is not there
            self.notify("Not every path can be planned", "; ".join(missing), color="yellow")
        with self._published:
            self._published.notify_all()

    def _refuse(self, settings: Settings | None, exc: Exception) -> None:
        message = str(exc) if isinstance(exc, SamenVizError) else f"internal error: {exc!r}"
        self.errors.append(message)
        snap = self.snapshot
        kept = "the last good result stays on screen" if snap else "nothing planned yet"
        self.panel.set_busy(False, f"refused: {message} — {kept}")
        self.notify("Cannot plan this", message, color="red")
        if snap is not None:  # put the inputs back to the values on screen
            self._suppress = True
            try:
                self.panel.write(snap.settings)
                self.scene.set_endpoints(
                    snap.settings.scenario.start_world, snap.settings.scenario.goal_world
                )
            finally:
                self._suppress = False
        with self._published:
            self._published.notify_all()

    def _busy(self, busy: bool) -> None:
        if busy:
            self.panel.set_busy(True, "planning and simulating…")

    def notify(self, title: str, body: str, color: str | None = None) -> None:
        """Show a notification in every connected browser."""
        for client in list(self.server.get_clients().values()):
            try:
                client.add_notification(title, body, auto_close_seconds=8.0, color=color)
            except Exception:  # a browser closing mid-call harms nothing
                log.debug("notification to a closing client failed", exc_info=True)

    # --- GUI callbacks (viser's threads) ----------------------------------------------------

    _dragging = False

    def _on_marker(self, name: str, position: np.ndarray, finished: bool) -> None:
        self._dragging = not finished
        handle = self.panel.start if name == "start" else self.panel.goal
        handle.value = tuple(float(x) for x in np.round(position, 4))  # runs request()

    def _on_view(self) -> None:
        snap = self.snapshot
        if snap is not None:
            self.panel.refresh_plots(snap, self._anim_t)

    def _on_scrub(self, event: viser.GuiEvent) -> None:
        if self._scrubbing:  # our own update from the animation thread
            return
        self._playing = False
        self.panel.play.label = "Play"
        self._anim_t = float(self.panel.time.value)

    def _on_screenshot(self, event: viser.GuiEvent) -> None:
        client = event.client
        if client is None:
            return
        width, height = int(self.panel.shot_width.value), int(self.panel.shot_height.value)
        try:
            image = client.get_render(
                height=height, width=width, transport_format="png", timeout=30.0
            )
        except Exception as exc:  # no WebGL, a closed tab, a timeout
            client.add_notification(
                "Screenshot failed",
                str(exc) or type(exc).__name__,
                auto_close_seconds=8.0,
                color="red",
            )
            return
        data = encode_png(np.asarray(image, dtype=np.uint8))
        path = write_bytes("screenshot", "png", data, self.exports)
        client.send_file_download(path.name, data, save_immediately=True)
        client.add_notification("Screenshot saved", str(path), auto_close_seconds=5.0)

    def _on_export_json(self, event: viser.GuiEvent) -> None:
        snap = self.snapshot
        if snap is None or event.client is None:
            return
        data = results_json(snap.plan.to_dict(), snap.track.to_dict())
        path = write_bytes("results", "json", data, self.exports)
        event.client.send_file_download(path.name, data, save_immediately=True)
        event.client.add_notification("Results saved", str(path), auto_close_seconds=5.0)

    def _on_export_html(self, event: viser.GuiEvent) -> None:
        if event.client is None:
            return
        html = self.record_html()
        if html is None:
            return
        path = write_bytes("race", "html", html.encode(), self.exports)
        event.client.send_file_download(path.name, html.encode(), save_immediately=True)
        event.client.add_notification("Recording saved", str(path), auto_close_seconds=5.0)

    # --- the race -----------------------------------------------------------------------------

    def record_html(self, fps: float = 30.0) -> str | None:
        """One lap of the race as a self-contained HTML page that plays offline."""
        snap = self.snapshot
        if snap is None:
            return None
        self._paused_for_recording.set()
        try:
            serializer = self.server.get_scene_serializer()
            for t in np.arange(0.0, snap.duration + 1.0 / fps, 1.0 / fps):
                self._draw(snap, float(t))
                serializer.insert_sleep(1.0 / fps)
            return serializer.as_html()
        finally:
            self._paused_for_recording.clear()

    def _draw(self, snap: Snapshot, t: float) -> None:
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
                    snap.settings.scenario.start_world,
                    np.full(4, snap.settings.scenario.robot.tension_min),
                )
                return
            k = min(int(t * snap.settings.sim.rate_hz), len(run.t) - 1)
            self.scene.set_robot(run.p[k], run.tensions[k])

    def _animate(self) -> None:
        period = 1.0 / FPS
        frame = 0
        last = time.perf_counter()
        while not self._stop.is_set():
            now = time.perf_counter()
            dt, last = now - last, now
            self.frame_ms.append(1e3 * dt)
            del self.frame_ms[:-600]
            snap = self.snapshot
            if snap is not None and not self._paused_for_recording.is_set():
                if self._playing:
                    lap = snap.duration + LAP_PAUSE
                    self._anim_t = math.fmod(self._anim_t + dt * float(self.panel.speed.value), lap)
                t = min(self._anim_t, snap.duration)
                try:
                    self._draw(snap, t)
                    if frame % 6 == 0:  # plots and scrubber at 10 Hz
                        self.panel.refresh_plots(snap, t)
                        if self._playing:
                            self._scrubbing = True
                            self.panel.time.value = round(t, 3)
                            self._scrubbing = False
                except Exception:  # never let a frame kill the animation
                    log.debug("animation frame failed", exc_info=True)
            frame += 1
            time.sleep(max(0.0, period - (time.perf_counter() - now)))

    def _frame_camera(self, settings: Settings) -> None:
        """An initial view that frames the motion (small beside the 10 × 12 m frame)."""
        sc = settings.scenario
        a, b = sc.start_world, sc.goal_world
        centre = 0.5 * (a + b)
        size = max(float(np.linalg.norm(b - a)), 0.3)
        eye = tuple(centre + size * np.array([1.9, -2.6, 0.5]))
        self.server.initial_camera.up = (0.0, 0.0, 1.0)
        self.server.initial_camera.position = eye
        self.server.initial_camera.look_at = tuple(centre)
        self._view = (eye, tuple(centre))

    def _on_connect(self, client: viser.ClientHandle) -> None:
        """Point every new browser at the motion (some ignore the initial camera)."""
        eye, centre = self._view
        try:
            client.camera.up_direction = (0.0, 0.0, 1.0)
            client.camera.position = eye
            client.camera.look_at = centre
        except Exception:
            log.debug("could not set a new client's camera", exc_info=True)


def serve(
    host: str = "127.0.0.1", port: int = 8080, on_ready: Callable[[SamenApp], None] | None = None
) -> None:
    """Run the app until interrupted (Ctrl-C)."""
    app = SamenApp(host=host, port=port)
    print(f"samen_viz is running at {app.url} (Ctrl-C to stop)", flush=True)
    if on_ready is not None:
        on_ready(app)
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        app.stop()
