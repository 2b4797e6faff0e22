"""What the app computes for a case, with the caching that keeps it live.

No viser here: the engine takes a :class:`~samen_viz.study.case.Case` and returns a frozen
snapshot, so it is tested like the rest of the core. Caching follows what each input changes:
the classic paths depend on start and goal (a shot's: on all its points) only; the optimal
plan also on ε (and it re-solves warm from the last answer); tracking on everything, and
alone when only gains or disturbances move.

A shot (a case with inner points) is planned by :func:`~samen_viz.study.plan.plan_case`
with the shot planner of its number of points
(:func:`~samen_viz.study.plan.get_shot_planner`: its parts between stops each remembered and
warm-started, whatever the number of points, so an edit re-solves only the parts it touches),
after its classic paths (its seeds); its Theorem 2 stage checks each segment
(``Plan.segment_checks``), and its optimal phases are not polished (docs/limitations.md).

A change is computed in two stages, so that the page can show the new plan (Table 1, the
paths) before the slower checks are done: the plan, handed to ``on_plan`` as soon as it is
solved (Table 1's t_f and J are final then), then the optimal path's polished 1 ms motion
(:func:`~samen_viz.study.plan.with_polish`), the Theorem 2 fit and the tracking runs. A
caller whose user has already asked for something newer (``superseded``) stops after the
first stage: the snapshot of a case nobody looks at any more is never finished.

The engine remembers the last :data:`REMEMBER` results of each stage by what they depend on,
so that going back to a case shown a moment ago — another robot and back, Reset, an undone
drag — costs a look-up, not a solve.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import cached_property

from samen_viz.app.worker import Superseded
from samen_viz.config import Scenario
from samen_viz.planning.optimal import OptimalPlan
from samen_viz.recent import Recent
from samen_viz.sim import SimResult
from samen_viz.study.case import Case
from samen_viz.study.plan import (
    ClassicPlan,
    Plan,
    get_planner,
    get_shot_planner,
    plan_case,
    plan_classic,
    plan_key,
    with_polish,
    with_theorem2,
)
from samen_viz.study.track import TrackReport, track_case
from samen_viz.trajectory import Trajectory

REMEMBER = 8
"""How many results of each stage (classic paths, plans, tracking) the engine keeps."""


@dataclass(frozen=True)
class Snapshot:
    """One computed state of the app: plans, tracking and their timings."""

    case: Case
    """What it was computed for."""
    plan: Plan
    """The three paths and the Theorem 2 check."""
    track: TrackReport
    """Table 2: every (path, controller) run."""
    compute_ms: dict[str, float]
    """Wall time of each stage that ran (``classic``, ``optimal``, ``polish``, ``theorem2``,
    ``track``) [ms]."""
    generation: int
    """Counts snapshots, 1, 2, …"""

    @cached_property
    def trajectories(self) -> dict[str, Trajectory | None]:
        """The timed trajectories by path name (looked up every animation frame: cached)."""
        return self.plan.trajectories()

    def run(self, path: str, controller: str) -> SimResult | None:
        """The tracking run of a path by a controller, if that path was tracked."""
        return self.track.run(path, controller)

    @property
    def duration(self) -> float:
        """The longest reference plus the settle time: one lap of the race [s]."""
        lengths = [t.duration for t in self.trajectories.values() if t is not None]
        return max(lengths, default=0.0) + self.case.sim.settle


class Engine:
    """Turns cases into snapshots, reusing whatever the change left valid."""

    def __init__(self, cached_derivatives: bool = False) -> None:
        """``cached_derivatives``: the planners use the compiled derivatives the private cache
        has from the start (the served app, which compiles them: :mod:`~samen_viz.app.warmup`)."""
        self.cached_derivatives = cached_derivatives
        self._classic: Recent[tuple, ClassicPlan] = Recent(REMEMBER)
        self._plans: Recent[tuple, Plan] = Recent(REMEMBER)
        self._tracks: Recent[Case, TrackReport] = Recent(REMEMBER)
        self._generation = 0
        self._last_plan: Plan | None = None
        """The plan of the last case computed (a shot extending it starts from it)."""
        self._beside = ThreadPoolExecutor(1, thread_name_prefix="samen-classic")
        """Times the classic paths while this thread solves the optimal one warm (IPOPT lets
        the GIL go while it works: the two overlap)."""

    def compute(
        self,
        case: Case,
        on_plan: Callable[[Case, Plan, dict[str, float]], None] | None = None,
        superseded: Callable[[], bool] = lambda: False,
    ) -> Snapshot:
        """Plan and track ``case`` (valid by construction).

        Args:
            case: what to compute.
            on_plan: called with the case, its plan (no Theorem 2 check yet) and the stage
                timings so far, as soon as the plan is known — before the slower stages.
            superseded: asked after the plan; when it says True the rest is left undone.

        Raises:
            Superseded: when ``superseded()`` said so (the plan is kept for the next call).
            samen_viz.errors.SamenVizError: for a failed solve; the engine's caches keep the
                last good state.
        """
        sc = case.scenario
        timings: dict[str, float] = {}
        key_classic, key_plan = plan_key(sc, classic=True), plan_key(sc)
        classic, plan = self._classic.get(key_classic), self._plans.get(key_plan)
        if plan is None and sc.is_shot:
            plan = self._plan_shot(case, classic, timings)
            self._plans.put(key_plan, plan)
        if plan is None:
            planner = get_planner(sc.robot, sc.nodes, self.cached_derivatives)
            timing = self._beside.submit(self._timed_classic, sc) if classic is None else None
            t0 = time.perf_counter()
            try:  # a new start or goal: the classic paths are timed meanwhile
                begun = planner.begin(sc.start, sc.goal, sc.eps)
                solving = time.perf_counter() - t0
            finally:
                if timing is not None:
                    classic, timings["classic"] = timing.result()
                    self._classic.put(key_classic, classic)
            assert classic is not None
            t0 = time.perf_counter()
            plan = plan_case(case, classic=classic, theorem2=False, polish=False, begun=begun)
            # the optimal path's own work, without the wait for the classic paths
            timings["optimal"] = 1e3 * (solving + time.perf_counter() - t0)
            self._plans.put(key_plan, plan)
        self._last_plan = plan
        if on_plan is not None:
            on_plan(case, plan, dict(timings))
        if superseded():
            raise Superseded("a newer request is waiting")
        opt = plan.optimal
        if isinstance(opt, OptimalPlan) and not opt.polish_tried:  # (a shot's: not polished)
            t0 = time.perf_counter()
            plan = with_polish(plan)
            timings["polish"] = 1e3 * (time.perf_counter() - t0)
            self._plans.put(key_plan, plan)
        if plan.theorem2 is None and not plan.segment_checks and plan.optimal is not None:
            t0 = time.perf_counter()
            plan = with_theorem2(plan)
            timings["theorem2"] = 1e3 * (time.perf_counter() - t0)
            self._plans.put(key_plan, plan)
        track = self._tracks.get(case)
        if track is None:
            t0 = time.perf_counter()
            track = track_case(case, plan)
            timings["track"] = 1e3 * (time.perf_counter() - t0)
            self._tracks.put(case, track)
        self._generation += 1
        return Snapshot(case, plan, track, timings, self._generation)

    def _plan_shot(
        self, case: Case, classic: ClassicPlan | None, timings: dict[str, float]
    ) -> Plan:
        """A shot's plan: its classic paths (unless kept), then its optimal path by the shot
        planner of its number of points, warm from that planner's last answer and seeded by
        them; the stages' wall times go into ``timings``."""
        sc = case.scenario
        if classic is None:
            classic, timings["classic"] = self._timed_classic(sc)
            self._classic.put(plan_key(sc, classic=True), classic)
        planner = get_shot_planner(sc.robot, len(sc.points), sc.nodes, self.cached_derivatives)
        t0 = time.perf_counter()
        plan = plan_case(
            case, planner=planner, warm=True, classic=classic, theorem2=False, polish=False
        )
        timings["optimal"] = 1e3 * (time.perf_counter() - t0)
        return plan

    @staticmethod
    def _timed_classic(scenario: Scenario) -> tuple[ClassicPlan, float]:
        """The classic paths of ``scenario`` and their wall time [ms]."""
        t0 = time.perf_counter()
        classic = plan_classic(scenario)
        return classic, 1e3 * (time.perf_counter() - t0)
