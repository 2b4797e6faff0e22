"""Publishing: what the worker computed goes to the page, in two stages, and nothing else.

The worker calls :class:`Publisher` from its own thread. A change's plan goes out first:
Table 1 at once, in a message window of its own (the page applies a panel-only batch at once,
but holds one that also moves the 3-D scene until its next frame). Then the whole snapshot:
Theorem 2, Table 2, the charts, the paths, the tracked run, the race on its marks. A refused
change leaves the last good snapshot on screen. :class:`Published` holds the latest snapshot
and wakes whoever waits for one.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import viser

from samen_viz.app.cameras import Cameras
from samen_viz.app.engine import Snapshot
from samen_viz.app.internals import send_gui_first
from samen_viz.app.panel import Panel, legend_html, tracked_words
from samen_viz.app.probe import Probe
from samen_viz.app.race import Race
from samen_viz.app.scene import SceneView
from samen_viz.config import RobotParams
from samen_viz.errors import SamenVizError
from samen_viz.present.tension_scale import tension_scale
from samen_viz.study.case import Case
from samen_viz.study.plan import Plan
from samen_viz.trajectory import Trajectory


class Published:
    """The latest published snapshot, and a condition that wakes waiters on any news."""

    def __init__(self) -> None:
        self._snapshot: Snapshot | None = None
        self._cond = threading.Condition()

    @property
    def snapshot(self) -> Snapshot | None:
        """The last published snapshot (None before the first)."""
        with self._cond:
            return self._snapshot

    def set(self, snap: Snapshot) -> bool:
        """Publish ``snap``; returns whether it is the first."""
        with self._cond:
            first = self._snapshot is None
            self._snapshot = snap
            self._cond.notify_all()
            return first

    def news(self) -> None:
        """Wake the waiters (a refusal, a field applied, a refusal shown)."""
        with self._cond:
            self._cond.notify_all()

    def wait_until(self, predicate: Callable[[], bool], timeout: float) -> bool:
        """Block until ``predicate()`` holds — checked at every news — or ``timeout`` [s]."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while not predicate():
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._cond.wait(min(left, 0.1))
        return True


class Publisher:
    """The worker's callbacks: plan stage, whole snapshot, refusal, busy."""

    def __init__(
        self,
        server: viser.ViserServer,
        panel: Panel,
        scene: SceneView,
        race: Race,
        cameras: Cameras,
        published: Published,
        probe: Probe,
        *,
        pending: Callable[[], bool],
        started_from: Callable[[], float],
        on_first: Callable[[Case], None],
        remember: Callable[[str], None],
        dragging: Callable[[], bool],
        notify: Callable[..., None],
        plan_refused: Callable[[Case, Case, str], None],
        on_robot: Callable[[Case], None] | None = None,
        on_move: Callable[[Snapshot], None] | None = None,
    ) -> None:
        """Publish through these rooms; ``pending`` says whether a newer change waits,
        ``started_from`` when the change being computed was made (``perf_counter``),
        ``on_first`` runs after the first result, ``remember`` logs a refusal, ``dragging``
        says whether a gizmo is being dragged (its gizmo is then not moved), ``notify(title,
        body, color=)`` tells every browser, ``plan_refused(refused, good, message)`` hands a
        failed plan's fields to the field desk (``FieldDesk.plan_refused``), ``on_robot(case)``
        draws another case's robot in the rooms that show one (called inside the ``atomic()`` that
        publishes that robot's first snapshot), ``on_move(snap)`` shows a new move's paths in the
        rooms that draw near them (the atlas's points), in the ``atomic()`` that draws them."""
        self.server, self.panel, self.scene = server, panel, scene
        self._race, self._cameras = race, cameras
        self._published, self._probe = published, probe
        self._pending, self._started_from = pending, started_from
        self._on_first, self._remember, self._dragging = on_first, remember, dragging
        self._notify, self._plan_refused = notify, plan_refused
        self._on_robot = on_robot
        self._on_move = on_move
        self._switch: str | None = None  # the robot being switched to, in words
        self._sent_for: Case | None = None  # the case whose plan stage sent its Table 1
        for handle in (panel.path, panel.controller, panel.error_gain):
            handle.on_update(lambda _event: self.on_view())

    def plan(self, case: Case, plan: Plan, timings: dict[str, float]) -> None:
        """A change's plan, before its Theorem 2 fit and tracking: Table 1 at once; the paths
        only if a newer change is waiting (else they come with the whole snapshot a moment
        later: in software WebGL each 3-D frame costs 0.1–0.4 s, so one per change). Nothing
        to show when the plan did not change (gains, disturbances)."""
        shown = self._published.snapshot
        if not timings and shown is not None and shown.plan is plan:
            return  # the plan on show (gains, disturbances changed)
        if self.switching(case):  # not another robot's numbers beside this robot's frame
            self.panel.set_busy(True, f"**Switching to {robot_words(case)}**: planned; tracking…")
            send_gui_first(self.server)
            return
        self.panel.show_plan(case, plan)
        words = stage_words(plan, timings) or "remembered"
        self.panel.set_busy(True, f"**Planned** ({words}); fitting Theorem 2 and tracking…")
        send_gui_first(self.server)
        self._probe.record("plan_latencies_ms", 1e3 * (time.perf_counter() - self._started_from()))
        self._probe.sent(case.scenario.goal_world)
        self._sent_for = case
        if not self._pending():
            return
        with self.server.atomic():
            self._show_move(case, plan.trajectories())

    def snapshot(self, case: Case, snap: Snapshot, submitted_at: float) -> None:
        """The whole result of a change."""
        sc = case.scenario
        previous = self._published.snapshot
        moved = previous is None or previous.case.scenario.points != sc.points
        switching = self.switching(case)
        reframe = switching and _geometry(sc.robot) != _geometry(self.scene.robot)
        if not switching:
            self.panel.show(snap)
            send_gui_first(self.server)
        with self.server.atomic():
            if switching:  # the robot's model and its tables in one window
                if self._on_robot is not None:
                    self._on_robot(case)
                else:
                    self.scene.set_robot_model(sc.robot)
                self.panel.show(snap)
            self._show_move(case, snap.trajectories)
            if self._on_move is not None and (moved or switching):
                self._on_move(snap)
            self.show_tracked(snap)
            self._race.on_marks(snap)  # the race on its marks, until it restarts
        if self._sent_for is not case:
            self._probe.sent(sc.goal_world)  # its Table 1 went out only now
        first = self._published.set(snap)
        if first:
            self._on_first(case)
        latency = 1e3 * (time.perf_counter() - submitted_at)
        self._probe.record("latencies_ms", latency)
        self.panel.set_busy(False, status_words(snap, latency, first))
        if switching:
            self._switch = None
        if reframe:
            self._cameras.new_robot(snap)
        elif moved and not self._dragging():
            # not under a dragging mouse: the view would slide away from the gizmo it holds
            # (the drag's end plans once more, and that move is framed)
            self._cameras.new_move(snap)
        missing = [f"{name}: {p.reason}" for name, p in snap.plan.paths.items() if not p.available]
        if missing:  # the other paths are planned and shown; say what is not there
            self._notify("Not every path can be planned", "; ".join(missing), color="yellow")

    def announce_switch(self, case: Case) -> None:
        """A switch to ``case``'s robot was asked: the status says so until it is drawn (the
        old robot and its tables stay until then)."""
        if self.switching(case):
            self._switch = robot_words(case)
            self.panel.set_busy(True, f"**Switching to {self._switch}**…")

    def switching(self, case: Case) -> bool:
        """Whether ``case`` is of another robot than the one drawn."""
        return case.scenario.robot != self.scene.robot

    def refuse(self, case: Case, exc: Exception) -> None:
        """The worker could not compute ``case``: the last good result stays, and the fields
        it changed go back to their good values in the form (their text stays)."""
        message = str(exc) if isinstance(exc, SamenVizError) else f"internal error: {exc!r}"
        self._switch = None
        self._race.release()
        self._remember(message)
        snap = self._published.snapshot
        if snap is not None:  # the plan stage may have shown the refused case's Table 1
            self.panel.show_plan(snap.case, snap.plan)  # and paths: the good ones go back
            with self.server.atomic():
                self._show_move(snap.case, snap.trajectories)
                self.show_tracked(snap)
            self._plan_refused(case, snap.case, message)
        kept = "the last good result stays on screen" if snap else "nothing planned yet"
        self.panel.set_busy(False, f"refused: {message} — {kept}")
        self._notify("Cannot plan this", message, color="red")
        self._published.news()

    def busy(self, busy: bool) -> None:
        """Work started (True) or the queue emptied (False)."""
        if not busy:
            return
        # no race frames while a change is computed, and a moment after it: the page then has
        # no 3-D frame to draw before the new tables, and the solver has the machine
        self._race.hold()
        first = self._published.snapshot is None
        if self._switch is not None:
            self.panel.set_busy(True, f"**Switching to {self._switch}**: planning…")
            return
        self.panel.set_busy(
            True,
            "**Planning…** the first time the planner is built and the kernel loaded: a few seconds"
            if first
            else "**Planning and simulating…**",
        )

    def on_view(self) -> None:
        """Only what is shown changed (followed run, magnification)."""
        snap = self._published.snapshot
        if snap is not None:
            self.panel.refresh_plots(snap, self._race.t)
            self.show_tracked(snap)

    def show_tracked(self, snap: Snapshot) -> None:
        """The followed run as tracked, its error magnified (labelled with the factor), and
        the cables' colour scale over its tensions."""
        path, ctrl = self.panel.followed
        run = snap.run(path, ctrl)
        robot = snap.case.scenario.robot
        scale = tension_scale(
            None if run is None else run.tensions, robot.tension_min, robot.tension_max
        )
        self.scene.set_tension_scale(scale)  # the cables span the run the race shows
        if run is None:
            self.scene.set_tracked(None, None, self.panel.magnification)
            self.panel.legend.content = legend_html(scale)
        else:
            self.scene.set_tracked(run.p_ref, run.p, self.panel.magnification)
            self.panel.legend.content = legend_html(scale, tracked_words(self.panel))

    def _show_move(self, case: Case, trajectories: dict[str, Trajectory | None]) -> None:
        """The points (a shot's inner ones too) and the paths of a case in the scene."""
        sc = case.scenario
        self.scene.set_endpoints(
            sc.start_world, sc.goal_world, move_gizmos=not self._dragging(), via=sc.via
        )
        for name, traj in trajectories.items():
            self.scene.set_path(name, None if traj is None else traj.p)


def robot_words(case: Case) -> str:
    """The robot of a case in a few words: "the traverse preset's robot (10 × 12 m, 2 kg)"."""
    robot = case.scenario.robot
    lo, hi = robot.box_min, robot.box_max
    return (
        f"the {case.scenario.preset} robot ({hi[0] - lo[0]:g} × {hi[1] - lo[1]:g} × "
        f"{hi[2] - lo[2]:g} m, {robot.mass:g} kg)"
    )


def _geometry(robot: RobotParams) -> tuple:
    """What the view of a robot depends on: its anchors and floor."""
    return (robot.anchors, robot.floor_z)


def stage_words(plan: Plan, ms: dict[str, float]) -> str:
    """What the plan stage recomputed, and how long it took."""
    done = []
    if "classic" in ms:
        done.append(f"classic paths {ms['classic']:.0f} ms")
    if "optimal" in ms and plan.optimal is not None:
        done.append(f"optimal path {ms['optimal']:.0f} ms")
    return ", ".join(done)


def status_words(snap: Snapshot, latency_ms: float, first: bool = False) -> str:
    """What was recomputed and how long it took, in words a user reads (two lines of the
    panel at most: how the solver started is Table 1's caption)."""
    ms = snap.compute_ms
    done = [stage_words(snap.plan, ms)] if stage_words(snap.plan, ms) else []
    if "polish" in ms:
        done.append(f"1 ms motion {ms['polish']:.0f} ms")
    if "theorem2" in ms:
        done.append(f"Theorem 2 {ms['theorem2']:.0f} ms")
    if "track" in ms:
        done.append(f"{len(snap.track.results)} runs tracked {ms['track']:.0f} ms")
    what = ", ".join(done) or "remembered, nothing recomputed"
    if first:
        return f"Ready in {latency_ms / 1e3:.1f} s: {what}."
    return f"Updated {latency_ms:.0f} ms after the change: {what}."


__all__ = ["Published", "Publisher", "robot_words", "stage_words", "status_words"]
