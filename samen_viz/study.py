"""One scenario end to end: validate it, plan the three paths, time them, check Theorem 2,
and track them in closed loop."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Any

import numpy as np

from samen_viz.case import validate_scenario
from samen_viz.checks.theorem2 import (
    BrachistochroneComparison,
    CycloidFit,
    compare_with_brachistochrone,
    fit_cycloid,
)
from samen_viz.config import PATH_NAMES, RobotParams, Scenario
from samen_viz.control import PID, Controller, SlidingMode
from samen_viz.errors import InvalidParameterError
from samen_viz.planning.brachistochrone import Cycloid, solve_cycloid
from samen_viz.planning.linear import line_bead_time
from samen_viz.planning.optimal import (
    OptimalPlan,
    OptimalPlanner,
    trajectory_cost,
)
from samen_viz.planning.paths import LinePath
from samen_viz.planning.retime import DEFAULT_GRID, retime
from samen_viz.sim import PlantParams, Run, SimResult, SimSettings, simulate
from samen_viz.sim.kernel import kernel
from samen_viz.trajectory import Trajectory


@dataclass(frozen=True)
class PathPlan:
    """One planned path: its bead time, its robot-feasible timing, or why it has none."""

    name: str
    """``"brachistochrone"`` or ``"linear"``."""
    available: bool
    """Whether the path exists and the robot can traverse it within its bounds."""
    reason: str | None
    """Why not; None when available."""
    bead_time: float | None
    """Time of a frictionless bead released at rest under gravity [s]; None if undefined."""
    robot_time: float | None
    """Minimum rest-to-rest time within the robot's bounds [s]."""
    trajectory: Trajectory | None
    """The robot-feasible timed motion on a 1 ms grid, with its tensions."""
    cost: float | None = None
    """J of Eq. (2.20) of the timed motion at the scenario's ε [s]."""
    extras: dict[str, Any] = field(default_factory=dict)
    """Path-specific numbers (the cycloid's ``r_m``, ``theta_end_rad``)."""

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``samen-viz plan --json`` for this path."""
        out: dict[str, Any] = {
            "available": self.available,
            "reason": self.reason,
            "bead_time_s": self.bead_time,
            "robot_time_s": self.robot_time,
            "cost": self.cost,
            **self.extras,
        }
        if self.trajectory is not None:
            d = self.trajectory.to_dict()
            out.update({k: d[k] for k in ("t_s", "p_m", "v_mps", "tensions_N")})
        else:
            out.update({"t_s": [], "p_m": [], "v_mps": [], "tensions_N": []})
        return out


@dataclass(frozen=True)
class Theorem2:
    """The paper's Theorem 2 for this scenario: the optimal path against the cycloids."""

    fit: CycloidFit
    """Least-squares fit of the optimal path to the cycloids (2.26)."""
    comparison: BrachistochroneComparison
    """Pointwise distance of the optimal path from the brachistochrone (Figure 4)."""

    def to_dict(self) -> dict[str, Any]:
        """The ``fit`` object of ``samen-viz plan --json``."""
        c = self.comparison
        f = self.fit
        return {
            "available": f.available,
            "reason": f.reason,
            "r_m": _finite_or_none(f.r),
            "offset_m": _finite_or_none(f.offset),
            "rms_m": _finite_or_none(f.rms),
            "max_m": _finite_or_none(f.max),
            "is_brachistochrone": c.is_brachistochrone,
            "tolerance_m": c.tolerance,
            "max_distance_to_brachistochrone_m": _finite_or_none(c.max_distance),
            "rms_distance_to_brachistochrone_m": _finite_or_none(c.rms_distance),
        }


@dataclass(frozen=True)
class Plan:
    """Every planned path of a scenario, and the Theorem 2 check."""

    scenario: Scenario
    """The validated scenario."""
    paths: dict[str, PathPlan]
    """Timed classic paths by name: ``"brachistochrone"``, ``"linear"``."""
    cycloid: Cycloid
    """The brachistochrone's geometry (or why there is none)."""
    optimal: OptimalPlan | None = None
    """The optimal-control trajectory, Eqs. (2.20)–(2.25); None when not asked for."""
    theorem2: Theorem2 | None = None
    """Fit and comparison of the optimal path; None without the optimal plan."""

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``samen-viz plan --json``."""
        out = self._base_dict()
        if self.optimal is not None:
            opt = self.optimal
            traj = opt.trajectory.to_dict()
            out["optimal"] = {
                "available": True,
                "time_s": opt.time,
                "cost": opt.cost,
                "nlp_cost": opt.nlp_cost,
                "start_used": opt.start_used,
                **{k: traj[k] for k in ("t_s", "p_m", "v_mps", "tensions_N")},
            }
            out["solver"] = {
                "status": opt.status,
                "iterations": opt.iterations,
                "solve_ms": opt.solve_ms,
                "attempts": [
                    {
                        "start": a.start,
                        "status": a.status,
                        "cost": _finite_or_none(a.cost),
                        "iterations": a.iterations,
                        "solve_ms": a.solve_ms,
                    }
                    for a in opt.attempts
                ],
            }
        if self.theorem2 is not None:
            out["fit"] = self.theorem2.to_dict()
        return out

    def _base_dict(self) -> dict[str, Any]:
        sc, rb = self.scenario, self.scenario.robot
        return {
            "scenario": {
                "preset": sc.preset,
                "start_m": list(map(float, sc.start)),
                "goal_m": list(map(float, sc.goal)),
                "eps": float(sc.eps),
                "mass_kg": float(rb.mass),
                "tension_bounds_N": [rb.tension_min, rb.tension_max],
                "v_max_mps": float(rb.v_max),
            },
            "paths": {name: p.to_dict() for name, p in self.paths.items()},
        }


def _finite_or_none(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


@lru_cache(maxsize=8)
def get_planner(robot: RobotParams, nodes: int) -> OptimalPlanner:
    """The optimal planner for a robot and grid, built once per process and reused."""
    return OptimalPlanner(robot, nodes)


def _cost(scenario: Scenario, traj: Trajectory | None) -> float | None:
    if traj is None:
        return None
    return trajectory_cost(traj, scenario.eps, scenario.robot.drum_radius)


def plan_brachistochrone(
    scenario: Scenario, n_grid: int = DEFAULT_GRID, cycloid: Cycloid | None = None
) -> PathPlan:
    """The brachistochrone, Eqs. (2.3)–(2.19), with its bead time and robot timing."""
    cyc = cycloid or solve_cycloid(scenario.start, scenario.goal, scenario.robot)
    extras: dict[str, Any] = {"r_m": cyc.r, "theta_end_rad": cyc.theta_end}
    if not cyc.available or cyc.path is None:
        return PathPlan(
            name="brachistochrone",
            available=False,
            reason=cyc.reason,
            bead_time=None,
            robot_time=None,
            trajectory=None,
            cost=None,
            extras=extras,
        )
    timed = retime(scenario.robot, cyc.path, n_grid=n_grid, name="brachistochrone")
    extras["max_force_error_N"] = timed.max_force_error
    return PathPlan(
        name="brachistochrone",
        available=timed.available,
        reason=timed.reason,
        bead_time=cyc.bead_time,
        robot_time=timed.time,
        trajectory=timed.trajectory,
        cost=_cost(scenario, timed.trajectory),
        extras=extras,
    )


def plan_linear(scenario: Scenario, n_grid: int = DEFAULT_GRID) -> PathPlan:
    """The straight line with its bead time (when the goal is lower) and robot timing."""
    path = LinePath(scenario.start, scenario.goal)
    timed = retime(scenario.robot, path, n_grid=n_grid, name="linear")
    return PathPlan(
        name="linear",
        available=timed.available,
        reason=timed.reason,
        bead_time=line_bead_time(scenario.start, scenario.goal),
        robot_time=timed.time,
        trajectory=timed.trajectory,
        cost=_cost(scenario, timed.trajectory),
        extras={"max_force_error_N": timed.max_force_error},
    )


def plan_optimal(
    scenario: Scenario,
    paths: dict[str, PathPlan],
    planner: OptimalPlanner | None = None,
    warm: bool = False,
) -> OptimalPlan:
    """The optimal trajectory, seeded from (and never worse than) the timed paths."""
    planner = planner or get_planner(scenario.robot, scenario.nodes)
    seeds = {name: p.trajectory for name, p in paths.items() if p.trajectory is not None}
    return planner.plan(scenario.start, scenario.goal, scenario.eps, seeds, warm=warm)


THEOREM2_SAMPLES = 1000
"""Points of the optimal path, uniform in time, compared with the brachistochrone."""


def check_theorem2(scenario: Scenario, optimal: OptimalPlan, cycloid: Cycloid) -> Theorem2:
    """Fit the optimal path to the cycloids (2.26) and measure it against the brachistochrone.

    The fit uses the exported trajectory's own 1 ms samples, so that its RMS and largest
    distance can be recomputed from ``plan --json``; the comparison (Figure 4) a dense
    resampling uniform in time.
    """
    traj = optimal.trajectory
    fit = fit_cycloid(traj.p, scenario.start, scenario.goal, r0=cycloid.r)
    t_cmp = np.linspace(0.0, traj.duration, THEOREM2_SAMPLES)
    comparison = compare_with_brachistochrone(
        traj.sample(t_cmp).p, cycloid, scenario.start, scenario.goal, times=t_cmp
    )
    return Theorem2(fit=fit, comparison=comparison)


@dataclass(frozen=True)
class ClassicPlan:
    """The brachistochrone and the straight line with their timings (they do not depend on ε,
    so a caller may keep them while ε changes)."""

    cycloid: Cycloid
    """The brachistochrone's geometry (or why there is none)."""
    paths: dict[str, PathPlan]
    """``"brachistochrone"`` and ``"linear"``."""


def plan_classic(scenario: Scenario, n_grid: int = DEFAULT_GRID) -> ClassicPlan:
    """Validate the scenario and time its brachistochrone and straight line."""
    validate_scenario(scenario)
    cyc = solve_cycloid(scenario.start, scenario.goal, scenario.robot)
    return ClassicPlan(
        cyc,
        {
            "brachistochrone": plan_brachistochrone(scenario, n_grid, cyc),
            "linear": plan_linear(scenario, n_grid),
        },
    )


def plan_scenario(
    scenario: Scenario,
    n_grid: int = DEFAULT_GRID,
    optimal: bool = True,
    planner: OptimalPlanner | None = None,
    warm: bool = False,
    classic: ClassicPlan | None = None,
) -> Plan:
    """Validate ``scenario``, plan its three paths and check Theorem 2.

    Args:
        scenario: the case.
        n_grid: intervals of the timing grid of the classic paths.
        optimal: also solve the optimal-control problem (and the Theorem 2 check).
        planner: the optimal planner to use (default: one cached per robot and node count).
        warm: let the planner warm-start from its previous answer.
        classic: the classic paths of this start and goal, already timed (they are reused).

    Raises:
        WorkspaceError, InvalidParameterError: for a bad scenario.
        SolverError: when the optimal planner finds no feasible answer and no seed exists.
    """
    if classic is None:
        classic = plan_classic(scenario, n_grid)  # validates the scenario
    else:
        validate_scenario(scenario)
    cyc = classic.cycloid
    paths = {
        name: replace(p, cost=_cost(scenario, p.trajectory)) for name, p in classic.paths.items()
    }
    if not optimal:
        return Plan(scenario=scenario, paths=paths, cycloid=cyc)
    opt = plan_optimal(scenario, paths, planner, warm)
    return Plan(scenario, paths, cyc, opt, check_theorem2(scenario, opt, cyc))


TRACKED_PATHS = PATH_NAMES
"""The references tracked, in Table 2's order."""


@dataclass(frozen=True)
class TrackReport:
    """Every tracking run of a plan: Table 2 and its settings."""

    results: list[SimResult]
    """One result per (path, controller), paths in TRACKED_PATHS order."""
    skipped: dict[str, str]
    """Paths that could not be tracked, with the reason (no trajectory)."""
    settings: dict[str, Any]
    """Every gain and disturbance used, with units in the keys."""
    elapsed_ms: float
    """Wall time of the simulation [ms], without the one-time kernel build."""
    build_ms: float = 0.0
    """Wall time spent building (compiling) the simulation kernel in this call [ms]."""

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``samen-viz track --json``."""
        return {
            "runs": [
                {
                    "path": r.path,
                    "controller": r.controller,
                    **r.metrics.to_dict(),
                    "t_s": r.t.tolist(),
                    "error_m": r.error.tolist(),
                }
                for r in self.results
            ],
            "skipped": [{"path": k, "reason": v} for k, v in self.skipped.items()],
            "settings": self.settings,
            "elapsed_ms": self.elapsed_ms,
            "build_ms": self.build_ms,
        }


def references(plan: Plan) -> dict[str, Trajectory | None]:
    """The three timed trajectories of a plan, by name (None where a path has none)."""
    out: dict[str, Trajectory | None] = {
        "optimal": plan.optimal.trajectory if plan.optimal is not None else None
    }
    for name in ("brachistochrone", "linear"):
        out[name] = plan.paths[name].trajectory
    return out


def track_plan(
    plan: Plan,
    controllers: Sequence[Controller] = (PID(), SlidingMode()),
    plant: PlantParams | None = None,
    settings: SimSettings | None = None,
    paths: Sequence[str] = TRACKED_PATHS,
) -> TrackReport:
    """Track each planned trajectory with each controller in closed loop (Table 2).

    Raises:
        InvalidParameterError: for an unknown path name.
    """
    plant = plant or PlantParams()
    settings = settings or SimSettings()
    refs = references(plan)
    runs, skipped = [], {}
    for name in paths:
        if name not in refs:
            raise InvalidParameterError(f"unknown path {name!r}; known: {', '.join(TRACKED_PATHS)}")
        traj = refs[name]
        if traj is None:
            reason = plan.paths[name].reason if name in plan.paths else "not planned"
            skipped[name] = reason or "no trajectory"
            continue
        runs += [Run(name, traj, c) for c in controllers]
    t0 = time.perf_counter()
    kernel(plan.scenario.robot, settings.rate_hz, settings.substeps)  # compiled once a process
    build_ms = 1e3 * (time.perf_counter() - t0)
    t0 = time.perf_counter()
    results = simulate(plan.scenario.robot, runs, plant, settings)
    elapsed = 1e3 * (time.perf_counter() - t0)
    info: dict[str, Any] = {
        "rate_hz": settings.rate_hz,
        "settle_s": settings.settle,
        "plant_substeps": settings.substeps,
        "saturation_tol_N": settings.saturation_tol,
        "mass_error": plant.mass_error,
        "wind_N": list(plant.wind),
        "gust_peak_N": list(plant.gust),
        "gust_start_s": plant.gust_start,
        "gust_duration_s": plant.gust_duration,
        "noise_std_m": plant.noise_std,
        "noise_seed": plant.seed,
        "controllers": {c.name: c.settings() for c in controllers},
    }
    return TrackReport(
        results=results, skipped=skipped, settings=info, elapsed_ms=elapsed, build_ms=build_ms
    )
