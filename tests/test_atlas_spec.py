"""The atlas's inputs: the grid of goals, the pairs file, the checks and the fingerprint."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from samen_viz.atlas.spec import MAX_POINTS, AtlasSpec, grid_goals, read_pairs
from samen_viz.config import RobotParams
from samen_viz.errors import InvalidParameterError
from samen_viz.study.case import Case

ROBOT = RobotParams()


def test_grid_goals_are_the_cell_centres_in_c_order() -> None:
    g = grid_goals(ROBOT, (2, 3, 4))
    assert g.shape == (24, 3)
    np.testing.assert_allclose(np.unique(g[:, 0]), [2.5, 7.5])
    np.testing.assert_allclose(np.unique(g[:, 1]), [2.0, 6.0, 10.0])
    np.testing.assert_allclose(np.unique(g[:, 2]), [-2.625, -1.875, -1.125, -0.375])
    # z fastest, x slowest
    np.testing.assert_allclose(g[:4, 2], [-2.625, -1.875, -1.125, -0.375])
    assert np.all(g[:12, 0] == 2.5)
    assert np.all(g[:, 2] < 0.0)


@pytest.mark.parametrize("shape", [(0, 1, 1), (1, 101, 1), (2, 2, 2.5)])
def test_a_grid_count_out_of_range_names_it(shape) -> None:
    with pytest.raises(InvalidParameterError, match="grid N"):
        grid_goals(ROBOT, shape)


def test_from_grid_starts_every_point_at_the_case_start() -> None:
    case = Case()
    spec = AtlasSpec.from_grid(case, (2, 2, 2), chunk=3)
    assert spec.n_points == 8 and spec.n_chunks == 3
    np.testing.assert_array_equal(spec.starts, np.tile(case.scenario.start_world, (8, 1)))
    assert [list(spec.chunk_indices(k)) for k in range(3)] == [[0, 1, 2], [3, 4, 5], [6, 7]]


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "pairs.csv"
    p.write_text(text, encoding="utf-8")
    return p


def test_read_pairs_takes_the_columns_in_any_order(tmp_path: Path) -> None:
    p = _write(
        tmp_path,
        "goal_x,goal_y,goal_z,start_x,start_y,start_z\n1,2,-1,5,6,-0.05\n3,4,-2,5,6,-0.5\n",
    )
    starts, goals = read_pairs(p)
    np.testing.assert_array_equal(starts, [[5, 6, -0.05], [5, 6, -0.5]])
    np.testing.assert_array_equal(goals, [[1, 2, -1], [3, 4, -2]])


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("start_x,start_y,start_z,goal_x,goal_y\n1,2,3,4,5\n", "lacks the column.*goal_z"),
        ("start_x,start_y,start_z,goal_x,goal_y,goal_z\n1,2,-1,4,5,nan\n", "line 2: goal_z"),
        ("start_x,start_y,start_z,goal_x,goal_y,goal_z\n1,2,-1,4,five,-1\n", "line 2: goal_y"),
        ("start_x,start_y,start_z,goal_x,goal_y,goal_z\n", "no pairs"),
    ],
)
def test_a_bad_pairs_file_is_refused_naming_the_line(tmp_path: Path, text, match) -> None:
    with pytest.raises(InvalidParameterError, match=match):
        read_pairs(_write(tmp_path, text))


def test_a_missing_pairs_file_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InvalidParameterError, match="cannot read the pairs file"):
        read_pairs(tmp_path / "none.csv")


def test_the_spec_checks_its_arrays_and_chunk() -> None:
    case = Case()
    one = np.array([[5.0, 6.0, -1.0]])
    with pytest.raises(InvalidParameterError, match="shape"):
        AtlasSpec(case, one, np.zeros((2, 3)))
    with pytest.raises(InvalidParameterError, match="finite"):
        AtlasSpec(case, one, np.array([[np.nan, 6.0, -1.0]]))
    with pytest.raises(InvalidParameterError, match="chunk"):
        AtlasSpec(case, one, one, chunk=0)
    with pytest.raises(
        InvalidParameterError, match=f"number of points must be from 1 to {MAX_POINTS}"
    ):
        AtlasSpec.from_grid(case, (100, 100, 11))


def test_the_fingerprint_follows_every_input() -> None:
    case = Case()
    a = AtlasSpec.from_grid(case, (2, 2, 2))
    assert a.fingerprint() == AtlasSpec.from_grid(Case(), (2, 2, 2)).fingerprint()
    others = [
        AtlasSpec.from_grid(case, (2, 2, 3)),
        AtlasSpec.from_grid(case, (2, 2, 2), chunk=3),
        AtlasSpec.from_grid(case.replace(scenario=case.scenario.replace(eps=0.1)), (2, 2, 2)),
        AtlasSpec.from_grid(case.replace(plant=case.plant.ideal()), (2, 2, 2)),
    ]
    assert len({a.fingerprint(), *(o.fingerprint() for o in others)}) == 5


def test_a_grid_atlas_does_not_depend_on_the_case_goal_and_says_what_differs() -> None:
    """The goals are the grid's: the case's goal (the app's current one) is not an input; a
    resume with another setting is told which."""
    case = Case()
    a = AtlasSpec.from_grid(case, (2, 2, 2))
    moved = case.replace(scenario=case.scenario.replace(goal=(8.5, 0.5, -2.75)))
    assert AtlasSpec.from_grid(moved, (2, 2, 2)).fingerprint() == a.fingerprint()
    other = AtlasSpec.from_grid(case.replace(scenario=case.scenario.replace(eps=0.1)), (2, 2, 2))
    assert other.difference(a.inputs()) == "scenario.eps: 0.1, the atlas has 0.05"
    assert AtlasSpec.from_grid(case, (2, 2, 3)).difference(a.inputs()).startswith("the points")
    assert AtlasSpec.from_grid(case, (2, 2, 2), chunk=3).difference(a.inputs()) == (
        "chunk: 3, the atlas has 8"
    )
    assert a.difference(a.inputs()) is None


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("start_x,start_y,start_z,goal_x,goal_y,goal_z\n1,2,-1,4,5\n", "line 2: goal_z is missing"),
        ("start_x,start_y,start_z,goal_x,goal_y,goal_z\n1,2,-1,4,5,-1,9\n", "7 values under"),
        ("start_x;start_y;start_z;goal_x;goal_y;goal_z\n1;2;-1;4;5;-1\n", "comma-separated"),
    ],
)
def test_short_long_and_semicolon_rows_are_named(tmp_path: Path, text, match) -> None:
    with pytest.raises(InvalidParameterError, match=match):
        read_pairs(_write(tmp_path, text))


def test_spaces_after_the_commas_are_read(tmp_path: Path) -> None:
    text = "start_x, start_y, start_z, goal_x, goal_y, goal_z\n5, 6, -0.05, 6, 7, -1\n"
    starts, goals = read_pairs(_write(tmp_path, text))
    np.testing.assert_array_equal(starts, [[5, 6, -0.05]])
    np.testing.assert_array_equal(goals, [[6, 7, -1]])


def test_an_atlas_of_another_robot_says_the_robot_first() -> None:
    """An atlas records its robot: a resume with a heavier camera (whose payload-scaled gains
    differ too) names the robot's mass first, then the rest, counted."""
    import dataclasses

    from samen_viz.study.case import case_for

    case = Case()
    a = AtlasSpec.from_grid(case, (2, 2, 2))
    heavy = case.scenario.replace(robot=dataclasses.replace(case.scenario.robot, mass=2.5))
    words = AtlasSpec.from_grid(case_for(heavy), (2, 2, 2)).difference(a.inputs())
    assert words.startswith("scenario.robot.mass: 2.5, the atlas has 2.0; ")
    assert words.endswith("more)") and "pid.kp: 12000.0, the atlas has 9600.0" not in words[:40]
