"""Planning a whole scenario: validation and the planned paths."""

from __future__ import annotations

import math

import pytest

from samen_viz.config import Scenario
from samen_viz.errors import InvalidParameterError, WorkspaceError
from samen_viz.study import plan_scenario, validate_scenario


def test_paper_preset_plans_both_paths(scenario: Scenario) -> None:
    """Both paths are available; the cycloid beats the line as a bead, not as a robot."""
    plan = plan_scenario(scenario)
    b, line = plan.paths["brachistochrone"], plan.paths["linear"]
    assert b.available and line.available
    assert b.bead_time < line.bead_time  # the brachistochrone property
    # the robot can pull sideways and down-brake: it beats the bead on both paths
    assert b.robot_time < b.bead_time and line.robot_time < line.bead_time
    assert b.trajectory.duration == b.robot_time


def test_goal_above_start_keeps_the_line(scenario: Scenario) -> None:
    """No brachistochrone upwards, but the line still plans, with no bead time."""
    plan = plan_scenario(scenario.replace(goal=(5.0, 6.5, -0.03)))
    b, line = plan.paths["brachistochrone"], plan.paths["linear"]
    assert not b.available and "above the start" in b.reason
    assert line.available and line.bead_time is None and line.robot_time > 0


def test_vertical_drop_plans_with_infinite_radius(scenario: Scenario) -> None:
    """Straight below: r is reported as None, θ_end = 0, bead time √(2h/g)."""
    plan = plan_scenario(scenario.replace(goal=(5.0, 6.0, -1.05)))
    b = plan.paths["brachistochrone"]
    assert b.available and b.extras["r_m"] is None and b.extras["theta_end_rad"] == 0.0
    assert b.bead_time == pytest.approx(math.sqrt(2.0 / 9.81))
    assert b.robot_time == pytest.approx(plan.paths["linear"].robot_time, rel=1e-12)


@pytest.mark.parametrize(
    ("changes", "error", "match"),
    [
        ({"goal": (5.0, 6.0, -0.05)}, InvalidParameterError, "must be at least 0.001 m apart"),
        ({"eps": 101.0}, InvalidParameterError, r"eps must be from 0 to 100 1/\(N·m\), got 101"),
        ({"nodes": 5000}, InvalidParameterError, r"nodes must be from 10 to 240, got 5000"),
        ({"eps": -0.1}, InvalidParameterError, r"eps must be from 0 to 100 1/\(N·m\), got -0.1"),
        ({"eps": float("inf")}, InvalidParameterError, "eps must be a finite number"),
        ({"nodes": 5}, InvalidParameterError, r"nodes must be from 10 to 240, got 5"),
        ({"nodes": 12.5}, InvalidParameterError, "nodes must be an integer"),
        ({"start": (5.0, 6.0, 0.2)}, WorkspaceError, "start z = 0.2 m is at or above"),
        ({"goal": (5.0, 13.0, -1.0)}, WorkspaceError, "goal y = 13 m is outside the frame"),
        ({"goal": (0.05, 0.05, -2.9)}, WorkspaceError, "goal .* is out of reach"),
    ],
)
def test_bad_scenarios_are_typed_errors(
    scenario: Scenario, changes: dict, error: type, match: str
) -> None:
    """Each bad setting raises its typed error naming the value and the limit."""
    with pytest.raises(error, match=match):
        validate_scenario(scenario.replace(**changes))
