"""A case to compute, validated once before any work: the scenario's points and their
separation (ε, the grid and every other setting check themselves when built)."""

from __future__ import annotations

import numpy as np

from samen_viz.config import Scenario
from samen_viz.errors import InvalidParameterError
from samen_viz.robot import validate_point

MIN_SEPARATION = 1e-3
"""Shortest move planned [m]: below a millimetre the 1 ms output grid cannot resolve it."""


def validate_scenario(scenario: Scenario) -> Scenario:
    """Check the start and goal of ``scenario``; return it unchanged if both are valid.

    Raises:
        WorkspaceError: for a start or goal outside the workspace.
        InvalidParameterError: for endpoints closer than ``MIN_SEPARATION``.
    """
    robot = scenario.robot
    start = validate_point(robot, scenario.start, "start")
    goal = validate_point(robot, scenario.goal, "goal")
    gap = float(np.linalg.norm(goal - start))
    if gap < MIN_SEPARATION:
        raise InvalidParameterError(
            f"start and goal must be at least {MIN_SEPARATION:g} m apart, they are {gap:.3g} m "
            "apart"
        )
    return scenario


__all__ = ["MIN_SEPARATION", "validate_scenario"]
