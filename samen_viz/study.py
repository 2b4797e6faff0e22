"""One scenario end to end: validate it, plan the paths, time them for the robot."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from samen_viz.config import Scenario
from samen_viz.errors import InvalidParameterError
from samen_viz.planning.brachistochrone import solve_cycloid
from samen_viz.planning.linear import line_bead_time
from samen_viz.planning.paths import LinePath
from samen_viz.planning.retime import DEFAULT_GRID, retime
from samen_viz.robot import validate_point
from samen_viz.trajectory import Trajectory

MIN_NODES = 10
"""Fewest grid nodes the optimal planner accepts."""

MIN_SEPARATION = 1e-6
"""Start and goal closer than this are the same point [m]."""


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
    extras: dict[str, Any] = field(default_factory=dict)
    """Path-specific numbers (the cycloid's ``r_m``, ``theta_end_rad``)."""

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``samen-viz plan --json`` for this path."""
        out: dict[str, Any] = {
            "available": self.available,
            "reason": self.reason,
            "bead_time_s": self.bead_time,
            "robot_time_s": self.robot_time,
            **self.extras,
        }
        if self.trajectory is not None:
            d = self.trajectory.to_dict()
            out.update({k: d[k] for k in ("t_s", "p_m", "v_mps", "tensions_N")})
        else:
            out.update({"t_s": [], "p_m": [], "v_mps": [], "tensions_N": []})
        return out


@dataclass(frozen=True)
class Plan:
    """Every planned path of a scenario."""

    scenario: Scenario
    """The validated scenario."""
    paths: dict[str, PathPlan]
    """Plans by name: ``"brachistochrone"``, ``"linear"``."""

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``samen-viz plan --json``."""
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


def validate_scenario(scenario: Scenario) -> Scenario:
    """Check every setting of ``scenario``; return it unchanged if all are valid.

    Raises:
        WorkspaceError: for a start or goal outside the workspace.
        InvalidParameterError: for coinciding endpoints, ε < 0 or non-finite, nodes < 10.
    """
    robot = scenario.robot
    start = validate_point(robot, scenario.start, "start")
    goal = validate_point(robot, scenario.goal, "goal")
    gap = float(np.linalg.norm(goal - start))
    if gap < MIN_SEPARATION:
        raise InvalidParameterError(
            f"start and goal must differ by at least {MIN_SEPARATION:g} m, they are {gap:.3g} m "
            "apart"
        )
    if not (isinstance(scenario.eps, (int, float)) and math.isfinite(scenario.eps)):
        raise InvalidParameterError(f"eps must be a finite number, got {scenario.eps!r}")
    if scenario.eps < 0.0:
        raise InvalidParameterError(f"eps must be ≥ 0, got {scenario.eps!r}")
    if isinstance(scenario.nodes, bool) or not isinstance(scenario.nodes, (int, np.integer)):
        raise InvalidParameterError(f"nodes must be an integer, got {scenario.nodes!r}")
    if scenario.nodes < MIN_NODES:
        raise InvalidParameterError(f"nodes must be ≥ {MIN_NODES}, got {scenario.nodes!r}")
    return scenario


def plan_brachistochrone(scenario: Scenario, n_grid: int = DEFAULT_GRID) -> PathPlan:
    """The brachistochrone, Eqs. (2.3)–(2.19), with its bead time and robot timing."""
    cyc = solve_cycloid(scenario.start, scenario.goal, scenario.robot)
    extras = {"r_m": cyc.r, "theta_end_rad": cyc.theta_end}
    if not cyc.available or cyc.path is None:
        return PathPlan("brachistochrone", False, cyc.reason, None, None, None, extras)
    timed = retime(scenario.robot, cyc.path, n_grid=n_grid, name="brachistochrone")
    return PathPlan(
        "brachistochrone",
        timed.available,
        timed.reason,
        cyc.bead_time,
        timed.time,
        timed.trajectory,
        extras,
    )


def plan_linear(scenario: Scenario, n_grid: int = DEFAULT_GRID) -> PathPlan:
    """The straight line with its bead time (when the goal is lower) and robot timing."""
    path = LinePath(scenario.start, scenario.goal)
    timed = retime(scenario.robot, path, n_grid=n_grid, name="linear")
    return PathPlan(
        "linear",
        timed.available,
        timed.reason,
        line_bead_time(scenario.start, scenario.goal),
        timed.time,
        timed.trajectory,
    )


def plan_scenario(scenario: Scenario, n_grid: int = DEFAULT_GRID) -> Plan:
    """Validate ``scenario`` and plan its brachistochrone and straight line."""
    validate_scenario(scenario)
    return Plan(
        scenario=scenario,
        paths={
            "brachistochrone": plan_brachistochrone(scenario, n_grid),
            "linear": plan_linear(scenario, n_grid),
        },
    )
