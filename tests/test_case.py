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


SHOT = ((5.0, 6.0, -0.05), (5.1, 5.9, -0.3), (5.3, 5.7, -0.6), (5.2, 5.8, -0.55))


def _shot(*changes: tuple[int, tuple[float, float, float]], passes=None) -> Scenario:
    from samen_viz.config import preset

    points = list(SHOT)
    for i, p in changes:
        points[i] = p
    return preset().with_points(points, passes)


@pytest.mark.parametrize(
    ("changes", "error", "param", "match"),
    [
        (((2, (5.0, 6.0, -4.0)),), WorkspaceError, "stop_at",
         r"^point 3 of 4 \(5, 6, -4\) m: z = -4 m is below the floor at z = -3 m$"),
        (((1, (11.0, 6.0, -1.0)),), WorkspaceError, "via",
         r"^point 2 of 4 \(11, 6, -1\) m: x = 11 m is outside the frame, which spans 0 … 10 m$"),
        (((2, (0.05, 0.05, -2.9)),), WorkspaceError, "stop_at",
         r"^point 3 of 4 \(0\.05, 0\.05, -2\.9\) m is out of reach: the robot cannot hang"),
        (((0, (5.0, 6.0, 0.2)),), WorkspaceError, "start",
         r"^point 1 of 4 \(5, 6, 0\.2\) m: z = 0\.2 m is at or above the anchor plane"),
        (((3, (5.0, 6.0, float("nan"))),), WorkspaceError, "goal",
         r"^point 4 of 4 must be finite, got \(5, 6, nan\)$"),
        (((2, (5.1, 5.9, -0.3)),), InvalidParameterError, "stop_at",
         r"^point 3 of 4 \(5\.1, 5\.9, -0\.3\) m is 0 m from point 2 before it: consecutive "
         r"points must be at least 0\.001 m apart \(a segment of zero length\)$"),
        (((3, (5.3, 5.7, -0.6004)),), InvalidParameterError, "goal",
         r"^point 4 of 4 .* is 0\.0004 m from point 3 before it"),
    ],
)  # fmt: skip
def test_a_shots_bad_point_is_named_by_its_place_and_coordinates(
    changes, error: type, param: str, match: str
) -> None:
    """Each point of a shot is judged as a start or goal is; the error names it by its
    place in the shot and its coordinates, and carries what set it (start, a pass's via, a
    stop's stop_at, goal) for the command line's flag."""
    with pytest.raises(error, match=match) as info:
        validate_scenario(_shot(*changes, passes=[False, True, False, False]))
    assert info.value.param == param


def test_a_shot_of_too_many_points_is_refused() -> None:
    """Over MAX_SHOT_POINTS (a Scenario built in code; files and flags stop earlier)."""
    from samen_viz.config import Waypoint, preset

    via = tuple(Waypoint((5.0, 6.0, -0.1 - 0.1 * i)) for i in range(19))
    with pytest.raises(InvalidParameterError, match=r"at most 20 points .*, got 21"):
        validate_scenario(preset().replace(via=via))
    assert validate_scenario(preset().replace(via=via[:18])).is_shot


def test_a_loop_and_a_return_to_the_start_are_shots() -> None:
    """Only consecutive points must differ: a loop back to an earlier point is allowed, the
    goal at the start too; a move's start and goal still may not coincide."""
    from samen_viz.config import preset

    a, b, c = (5.0, 6.0, -0.5), (5.5, 6.0, -1.0), (5.0, 6.5, -1.0)
    assert validate_scenario(preset().with_points([a, b, c, b, a]))
    with pytest.raises(InvalidParameterError, match="start and goal must be at least"):
        validate_scenario(preset().with_points([a, a]))
