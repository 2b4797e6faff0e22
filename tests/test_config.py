"""The paper preset's numbers and the parameter checks."""

from __future__ import annotations

import dataclasses

import pytest

from samen_viz.config import PRESETS, RobotParams, preset
from samen_viz.errors import InvalidParameterError


def test_paper_preset_numbers_are_exact() -> None:
    """The paper preset carries exactly the numbers of the project's definition."""
    sc = preset("paper")
    rb = sc.robot
    assert rb.anchors == ((0, 0, 0), (10, 0, 0), (10, 12, 0), (0, 12, 0))
    assert rb.mass == 2.0
    assert rb.drum_radius == 0.05
    assert (rb.torque_min, rb.torque_max) == (0.05, 100.0)
    assert (rb.tension_min, rb.tension_max) == (1.0, 2000.0)
    assert rb.v_max == 5.0
    assert rb.floor_z == -3.0
    assert sc.start == (5.0, 6.0, -0.05)
    assert sc.goal == (5.2, 5.8, -0.55)
    assert sc.eps == 0.05
    assert sc.preset == "paper"


def test_paper_is_the_default() -> None:
    """A default-constructed scenario is the paper preset."""
    assert preset() == PRESETS["paper"] == dataclasses.replace(PRESETS["paper"])


def test_box_spans_the_frame() -> None:
    """The workspace box is [0, 10] × [0, 12] × [−3, 0]."""
    rb = RobotParams()
    assert rb.box_min.tolist() == [0.0, 0.0, -3.0]
    assert rb.box_max.tolist() == [10.0, 12.0, 0.0]


def test_replace_returns_a_new_scenario() -> None:
    """replace() leaves the preset untouched."""
    sc = preset("paper")
    moved = sc.replace(goal=(5.0, 5.0, -1.0))
    assert moved.goal == (5.0, 5.0, -1.0)
    assert preset("paper").goal == (5.2, 5.8, -0.55)


def test_unknown_preset_is_a_typed_error() -> None:
    """An unknown preset name raises and lists the known ones."""
    with pytest.raises(InvalidParameterError, match=r"unknown preset 'nope'.*paper"):
        preset("nope")


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("mass", 0.0, "mass must be above 0, got 0"),
        ("mass", float("nan"), "mass must be a finite"),
        ("torque_max", 0.01, "torque_max .* must exceed torque_min"),
        ("floor_z", 1.0, r"floor_z must be below the lowest anchor \(z = 0 m\)"),
        ("floor_z", 0.0, r"floor_z must be below the lowest anchor \(z = 0 m\)"),
        ("anchors", ((1, 1, 0),) * 4, r"not all be at one point, got \(1, 1, 0\)"),
        ("anchors", ((0, 0, 0), (1, 0, 0), (2, 0, 0), (5, 0, 0)), r"one line, got \(0, 0, 0\)"),
        ("anchors", ((0, 0, 0), (0, 0, 1), (0, 0, 2), (0, 0, 3)), "one line"),
        ("anchors", ((0, 0, 0), (1, 0, 1), (2, 0, 0), (3, 0, 1)), "footprint"),
        ("anchors", ((0, 0, 0), (1, 0, 0), (1, 1, 0)), "four cables"),
    ],
)
def test_bad_robot_parameters_are_typed_errors(field: str, value: object, match: str) -> None:
    """Robot parameters out of range raise InvalidParameterError naming the value."""
    with pytest.raises(InvalidParameterError, match=match):
        RobotParams(**{field: value})


def test_every_preset_says_what_it_is_in_one_line() -> None:
    """`samen-viz presets` has a one-line description of each preset (add one with a preset)."""
    from samen_viz.config import PRESET_NOTES

    assert set(PRESET_NOTES) == set(PRESETS)
    for note in PRESET_NOTES.values():
        assert note and "\n" not in note and len(note) <= 100


def test_the_box_is_the_footprint_from_the_floor_to_below_the_lowest_anchor() -> None:
    """x, y span the anchors; z runs from the floor to the lowest anchor (excluded), and the
    highest start or goal is ANCHOR_CLEARANCE below it — for the paper, the box it always had
    ([0, 10] × [0, 12] × [−3, 0)) and the fields' z ≤ −0.001 m."""
    from samen_viz.config import ANCHOR_CLEARANCE

    paper = RobotParams()
    assert paper.box_min.tolist() == [0.0, 0.0, -3.0]
    assert paper.box_max.tolist() == [10.0, 12.0, 0.0]
    assert paper.top_z == 0.0 and paper.z_max == -0.001
    towers = RobotParams(anchors=((0, 0, 2), (10, 0, 4), (10, 12, 1.5), (0, 12, 3)), floor_z=-1.0)
    assert towers.box_min.tolist() == [0.0, 0.0, -1.0]
    assert towers.box_max.tolist() == [10.0, 12.0, 1.5]
    assert towers.z_max == 1.5 - ANCHOR_CLEARANCE


def test_a_floor_just_under_the_lowest_anchor_is_refused() -> None:
    """The floor must leave room under the lowest anchor (not the anchor plane z = 0)."""
    anchors = ((0, 0, 5), (10, 0, 8), (10, 12, 6), (0, 12, 7))
    assert RobotParams(anchors=anchors, floor_z=4.0).top_z == 5.0
    with pytest.raises(InvalidParameterError, match=r"lowest anchor \(z = 5 m\)"):
        RobotParams(anchors=anchors, floor_z=5.0)


@pytest.mark.parametrize("name", ["lab", "stadium"])
def test_every_preset_has_a_one_line_description(name: str) -> None:
    """Each preset is described in one line, and its robot is checked like any other."""
    from samen_viz.config import PRESET_NOTES, PRESETS

    assert set(PRESET_NOTES) == set(PRESETS)
    assert "\n" not in PRESET_NOTES[name]
    assert PRESETS[name].preset == name


def test_a_scenario_without_via_is_todays_move() -> None:
    """No inner points: the same scenario as before shots existed — equal, hashed alike —
    and its points are start and goal, both stops."""
    from samen_viz.config import Scenario

    sc = preset("paper")
    assert sc.via == () and not sc.is_shot
    assert sc == Scenario(via=()) and hash(sc) == hash(Scenario(via=[]))
    assert sc.points == (sc.start, sc.goal) and sc.passes == (False, False)
    assert sc.points_world.shape == (2, 3) and not sc.points_world.flags.writeable
    assert sc.with_points([sc.start, sc.goal]) == sc


def test_a_shot_has_its_points_and_passes_in_order() -> None:
    """with_points: the start, the inner points as Waypoints (pass or stop), the goal."""
    from samen_viz.config import Waypoint

    sc = preset().with_points([(5, 6, -0.05), (5, 6, -0.5), (6, 6, -1), (5, 5, -1)], [0, 1, 0, 0])
    assert sc.is_shot and sc.start == (5.0, 6.0, -0.05) and sc.goal == (5.0, 5.0, -1.0)
    assert sc.via == (Waypoint((5.0, 6.0, -0.5), True), Waypoint((6.0, 6.0, -1.0), False))
    assert sc.passes == (False, True, False, False)
    assert sc.points_world.tolist() == [[5, 6, -0.05], [5, 6, -0.5], [6, 6, -1], [5, 5, -1]]
    assert sc != preset() and sc == preset().replace(via=sc.via, start=sc.start, goal=sc.goal)


@pytest.mark.parametrize(
    ("points", "passes", "match"),
    [
        ([(5, 6, -1)], None, "a shot has 2 to 20 points .*, got 1"),
        ([(5, 6, -1)] * 21, None, "a shot has 2 to 20 points .*, got 21"),
        ([(5, 6, -1), (5, 6, -2)], [False], r"one entry per point \(2\), got 1"),
        ([(5, 6, -1), (5, 6, -2), (5, 6, -3)], [True, False, False], "point 1 of 3, the start"),
        ([(5, 6, -1), (5, 6, -2), (5, 6, -3)], [False, False, True], "point 3 of 3, the goal"),
        ([(5, 6, -1), (5, 6), (5, 6, -3)], None, "three numbers"),
    ],
)
def test_a_shot_that_cannot_be_is_a_typed_error(points, passes, match: str) -> None:
    """Too few or too many points, passes that do not fit, a pass at an end, a bad point."""
    with pytest.raises(InvalidParameterError, match=match):
        preset().with_points(points, passes)


def test_a_waypoint_is_a_point_and_a_flag() -> None:
    """A waypoint stores three floats and a bool; anything else is refused."""
    from samen_viz.config import MAX_SHOT_POINTS, Waypoint

    assert MAX_SHOT_POINTS == 20
    w = Waypoint([1, 2, 3], True)  # type: ignore[arg-type]
    assert w.point == (1.0, 2.0, 3.0) and w.passes is True and Waypoint((1, 2, 3)).passes is False
    with pytest.raises(InvalidParameterError, match=r"passes .* or stops"):
        Waypoint((1, 2, 3), "yes")  # type: ignore[arg-type]
    with pytest.raises(InvalidParameterError, match="must be Waypoints"):
        preset().replace(via=((1.0, 2.0, 3.0),))
