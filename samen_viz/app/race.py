"""The race: the three ghosts and the cabled camera moving at 60 frames a second.

:class:`Race` owns the animation thread and the playback controls (play/pause, speed, the time
scrubber). It draws from the published snapshot only; it rests while a change is computed
and a moment after (in software WebGL one frame costs 0.1–0.4 s and holds every change of
the page behind it), so the planner has the machine and the page draws the new tables first.
"""

from __future__ import annotations

import contextlib
import logging
import math
import threading
import time
from collections.abc import Callable, Iterator

import numpy as np
import viser

from samen_viz.app.engine import Snapshot
from samen_viz.app.panel import Panel
from samen_viz.app.probe import Probe
from samen_viz.app.scene import SceneView
from samen_viz.config import PATH_NAMES

log = logging.getLogger(__name__)

FPS = 60.0
"""Animation frame rate [1/s]."""

LAP_PAUSE = 0.6
"""Pause at the end of a lap of the race before it starts again [s]."""

REST_S = 1.0
"""How long the race waits, on its marks, after a new result before it restarts [s]: while a
user tunes, the machine plans instead of drawing race frames."""

PLOT_EVERY = 12
"""Frames between refreshes of the charts and the scrubber (5 Hz: each sends kilobytes)."""

SPEED_RANGE = (0.05, 2.0)
"""The speed slider's range [×]."""


class Race:
    """The ghosts' race and its controls."""

    def __init__(
        self,
        server: viser.ViserServer,
        scene: SceneView,
        panel: Panel,
        latest: Callable[[], Snapshot | None],
        probe: Probe,
        animate: bool = True,
    ) -> None:
        """Wire the playback controls; start the animation thread when ``animate``."""
        self.server, self.scene, self.panel = server, scene, panel
        self._latest = latest
        self._probe = probe
        self.t = 0.0
        """Race time [s]."""
        self.playing = True
        self._speed = 1.0  # the speed as last checked (see _on_speed)
        self._rests_until = 0.0  # monotonic time; no frames before
        self._recording = threading.Event()
        self._scrubbing = False  # the race's own write of the scrubber
        self._stop = threading.Event()
        panel.play.on_click(lambda _e: self.toggle_play())
        panel.time.on_update(self._on_scrub)
        panel.speed.on_update(self._on_speed)
        self._thread: threading.Thread | None = None
        if animate:
            self._thread = threading.Thread(target=self._animate, name="samen-race", daemon=True)
            self._thread.start()

    # --- control ------------------------------------------------------------------------------

    def toggle_play(self) -> None:
        """Play or pause the race."""
        self.playing = not self.playing
        self.panel.play.label = "Pause" if self.playing else "Play"

    def hold(self) -> None:
        """No frames until :meth:`on_marks` or :meth:`release` (a change is being computed)."""
        self._rests_until = math.inf

    def release(self) -> None:
        """Frames again at once (a change was refused: the last result stays)."""
        self._rests_until = 0.0

    def on_marks(self, snap: Snapshot) -> None:
        """A new result: draw it at time 0, and rest there ``REST_S`` before running."""
        self.draw(snap, 0.0)
        self.t = 0.0
        self._rests_until = time.monotonic() + REST_S

    @contextlib.contextmanager
    def paused(self) -> Iterator[None]:
        """No frames while a recording draws the race itself."""
        self._recording.set()
        try:
            yield
        finally:
            self._recording.clear()

    def stop(self) -> None:
        """End the animation thread."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)

    # --- drawing ------------------------------------------------------------------------------

    def draw(self, snap: Snapshot, t: float) -> None:
        """Put every moving thing where it is at race time ``t`` [s]."""
        with self.server.atomic():
            for name in PATH_NAMES:
                traj = snap.trajectories.get(name)
                if traj is not None:  # 1 ms samples: a lookup, not an interpolation, per frame
                    k = min(int(np.searchsorted(traj.t, t)), len(traj.t) - 1)
                    self.scene.set_ghost(name, traj.p[k])
            path, ctrl = self.panel.followed
            run = snap.run(path, ctrl)
            if run is None:  # the followed path has no trajectory: park at the start
                sc = snap.case.scenario
                self.scene.set_robot(sc.start_world, np.full(4, sc.robot.tension_min))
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
            self._probe.record("frame_ms", 1e3 * dt)
            snap = self._latest()
            if (
                snap is not None
                and not self._recording.is_set()
                and time.monotonic() >= self._rests_until
            ):
                try:  # never let a frame kill the animation
                    self._frame(snap, dt, frame % PLOT_EVERY == 0)
                except Exception:
                    log.debug("animation frame failed", exc_info=True)
            frame += 1
            self._stop.wait(max(0.0, period - (time.perf_counter() - now)))

    def _frame(self, snap: Snapshot, dt: float, plots: bool) -> None:
        if self.playing:
            self.t = math.fmod(self.t + dt * self._speed, snap.duration + LAP_PAUSE)
        t = min(self.t, snap.duration)
        self.draw(snap, t)
        if plots:
            self.panel.refresh_plots(snap, t)
            if self.playing:
                self._scrubbing = True
                try:
                    self.panel.time.value = round(t, 3)
                finally:
                    self._scrubbing = False

    # --- controls -----------------------------------------------------------------------------

    def _on_scrub(self, _event: viser.GuiEvent) -> None:
        if self._scrubbing:  # our own update from the animation thread
            return
        t = self.panel.time.value
        if not (isinstance(t, (int, float)) and math.isfinite(t)):
            self._scrubbing = True  # a NaN or infinite time: put the scrubber back
            try:
                self.panel.time.value = round(self.t, 3)
            finally:
                self._scrubbing = False
            return
        self.playing = False
        self.panel.play.label = "Play"
        self.t = float(np.clip(t, 0.0, self.panel.time.max))
        if self.t != t:  # past the lap (only a crafted message): the scrubber shows where it is
            self._scrubbing = True
            try:
                self.panel.time.value = round(self.t, 3)
            finally:
                self._scrubbing = False

    def _on_speed(self, _event: viser.GuiEvent) -> None:
        v = self.panel.speed.value
        lo, hi = SPEED_RANGE
        if isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi:
            self._speed = float(v)
        else:  # the animation keeps its own checked copy; the slider is put back
            self.panel.speed.value = self._speed


__all__ = ["FPS", "LAP_PAUSE", "REST_S", "Race"]
