"""The case: every setting checked once, when it is built."""

from __future__ import annotations

import pytest

from samen_viz.config import Scenario
from samen_viz.control import PID
from samen_viz.errors import InvalidParameterError, WorkspaceError
from samen_viz.study.case import Case, validate_scenario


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


def test_a_case_is_checked_when_built(scenario: Scenario) -> None:
    """Building a Case checks its points; replacing a part checks again."""
    case = Case(scenario)
    assert case.controllers[0].name == "pid" and case.controllers[1].name == "smc"
    with pytest.raises(WorkspaceError, match=r"goal z = 0\.5 m is at or above"):
        case.replace(scenario=scenario.replace(goal=(5.0, 6.0, 0.5)))
    with pytest.raises(InvalidParameterError, match="PID kp must be"):
        case.replace(pid=PID(kp=-1.0))


def test_a_robot_that_can_hang_nowhere_is_refused_by_its_torque() -> None:
    """A torque_max too small to hold the camera anywhere in the frame: the case is refused
    naming torque_max and its tension, not "the start is out of reach"; one that holds it
    somewhere is judged by its points as before."""
    import dataclasses

    from samen_viz.config import RobotParams, preset
    from samen_viz.errors import InvalidParameterError, WorkspaceError
    from samen_viz.wrench import best_hanging_point, capacity_margin

    sc = preset("paper")
    weak = dataclasses.replace(RobotParams(), torque_max=0.06)  # at most 1.2 N a cable
    where, margin = best_hanging_point(weak)
    assert margin < 0 and capacity_margin(weak, where) == pytest.approx(margin)
    with pytest.raises(InvalidParameterError, match=r"torque_max = 0\.06 N·m .* at most 1\.2 N"):
        Case(sc.replace(robot=weak))
    enough = dataclasses.replace(RobotParams(), torque_max=2.0)  # 40 N: deep down only
    assert best_hanging_point(enough)[1] >= 0
    with pytest.raises(WorkspaceError, match="start"):
        Case(sc.replace(robot=enough))  # just below the anchor plane: out of reach
