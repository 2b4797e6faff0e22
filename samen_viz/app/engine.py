"""What the app computes for a set of GUI values, with the caching that keeps it live.

No viser here: the engine takes frozen settings and returns a frozen snapshot, so it is tested
like the rest of the core. Caching follows what each input changes: the classic paths depend
on start and goal only; the optimal plan also on ε (and it re-solves warm from the last
answer); tracking on everything, and alone when only gains or disturbances move.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from samen_viz.config import Scenario, preset
from samen_viz.control import PID, SlidingMode
from samen_viz.sim import PlantParams, SimResult, SimSettings
from samen_viz.study import (
    ClassicPlan,
    Plan,
    TrackReport,
    get_planner,
    plan_classic,
    plan_scenario,
    references,
    track_plan,
)
from samen_viz.trajectory import Trajectory

FloatArray = NDArray[np.float64]

PATH_NAMES = ("optimal", "brachistochrone", "linear")
"""The three paths, in the legend's order."""


@dataclass(frozen=True)
class Settings:
    """Everything the GUI sets that changes a result."""

    scenario: Scenario = field(default_factory=lambda: preset("paper"))
    """Robot, start, goal, ε and grid."""
    pid: PID = field(default_factory=PID)
    """PID gains."""
    smc: SlidingMode = field(default_factory=SlidingMode)
    """Sliding-mode gains."""
    plant: PlantParams = field(default_factory=PlantParams)
    """Disturbances and model error of the simulated robot."""
    sim: SimSettings = field(default_factory=SimSettings)
    """Control rate and settle time."""


@dataclass(frozen=True)
class Snapshot:
    """One computed state of the app: plans, tracking and their timings."""

    settings: Settings
    """What it was computed for."""
    plan: Plan
    """The three paths, the optimal plan and the Theorem 2 check."""
    track: TrackReport
    """Table 2: every (path, controller) run."""
    compute_ms: dict[str, float]
    """Wall time of each stage that ran (``classic``, ``optimal``, ``track``) [ms]."""
    generation: int
    """Counts snapshots, 1, 2, …"""

    @cached_property
    def trajectories(self) -> dict[str, Trajectory | None]:
        """The timed trajectories by path name (looked up every animation frame: cached)."""
        return references(self.plan)

    def run(self, path: str, controller: str) -> SimResult | None:
        """The tracking run of a path by a controller, if that path was tracked."""
        for r in self.track.results:
            if r.path == path and r.controller == controller:
                return r
        return None

    @property
    def duration(self) -> float:
        """The longest reference plus the settle time: one lap of the race [s]."""
        lengths = [t.duration for t in self.trajectories.values() if t is not None]
        return max(lengths, default=0.0) + self.settings.sim.settle


class Engine:
    """Turns settings into snapshots, reusing whatever the change left valid."""

    def __init__(self) -> None:
        self._classic: tuple[tuple, ClassicPlan] | None = None
        self._plan: tuple[tuple, Plan] | None = None
        self._generation = 0

    def compute(self, s: Settings) -> Snapshot:
        """Plan and track for ``s``.

        Raises:
            SamenVizError: for invalid settings or a failed solve; the engine's caches keep
                the last good state.
        """
        sc = s.scenario
        timings: dict[str, float] = {}
        key_classic = (sc.robot, sc.start, sc.goal)
        if self._classic is None or self._classic[0] != key_classic:
            t0 = time.perf_counter()
            classic = plan_classic(sc)
            timings["classic"] = 1e3 * (time.perf_counter() - t0)
            self._classic = (key_classic, classic)
        classic = self._classic[1]
        key_plan = (*key_classic, sc.eps, sc.nodes)
        if self._plan is None or self._plan[0] != key_plan:
            t0 = time.perf_counter()
            planner = get_planner(sc.robot, sc.nodes)
            plan = plan_scenario(sc, planner=planner, warm=True, classic=classic)
            timings["optimal"] = 1e3 * (time.perf_counter() - t0)
            self._plan = (key_plan, plan)
        plan = self._plan[1]
        t0 = time.perf_counter()
        track = track_plan(plan, (s.pid, s.smc), s.plant, s.sim)
        timings["track"] = 1e3 * (time.perf_counter() - t0)
        self._generation += 1
        return Snapshot(s, plan, track, timings, self._generation)
