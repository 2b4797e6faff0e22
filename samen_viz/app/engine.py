"""What the app computes for a case, with the caching that keeps it live.

No viser here: the engine takes a :class:`~samen_viz.study.case.Case` and returns a frozen
snapshot, so it is tested like the rest of the core. Caching follows what each input changes:
the classic paths depend on start and goal only; the optimal plan also on ε (and it re-solves
warm from the last answer); tracking on everything, and alone when only gains or disturbances
move.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import cached_property

from samen_viz.sim import SimResult
from samen_viz.study.case import Case
from samen_viz.study.plan import ClassicPlan, Plan, get_planner, plan_case, plan_classic
from samen_viz.study.track import TrackReport, track_case
from samen_viz.trajectory import Trajectory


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
    """Wall time of each stage that ran (``classic``, ``optimal``, ``track``) [ms]."""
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

    def __init__(self) -> None:
        self._classic: tuple[tuple, ClassicPlan] | None = None
        self._plan: tuple[tuple, Plan] | None = None
        self._generation = 0

    def compute(self, case: Case) -> Snapshot:
        """Plan and track ``case`` (valid by construction).

        Raises:
            SamenVizError: for a failed solve; the engine's caches keep the last good state.
        """
        sc = case.scenario
        timings: dict[str, float] = {}
        key_classic = (sc.robot, sc.start, sc.goal)
        if self._classic is None or self._classic[0] != key_classic:
            t0 = time.perf_counter()
            self._classic = (key_classic, plan_classic(sc))
            timings["classic"] = 1e3 * (time.perf_counter() - t0)
        classic = self._classic[1]
        key_plan = (*key_classic, sc.eps, sc.nodes)
        if self._plan is None or self._plan[0] != key_plan:
            t0 = time.perf_counter()
            planner = get_planner(sc.robot, sc.nodes)
            plan = plan_case(case, planner=planner, warm=True, classic=classic)
            timings["optimal"] = 1e3 * (time.perf_counter() - t0)
            self._plan = (key_plan, plan)
        plan = self._plan[1]
        t0 = time.perf_counter()
        track = track_case(case, plan)
        timings["track"] = 1e3 * (time.perf_counter() - t0)
        self._generation += 1
        return Snapshot(case, plan, track, timings, self._generation)
