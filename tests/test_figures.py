"""Figure 3 and Figure 4 as data: end points in the plane, the common grid, the distance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from samen_viz.checks.theorem2 import compare_with_brachistochrone
from samen_viz.figures import figure3, figure4
from samen_viz.outcome import Code
from samen_viz.study.case import Case
from samen_viz.study.plan import plan_classic

SCENARIO = Case().scenario


@pytest.fixture(scope="module")
def classic():
    return plan_classic(SCENARIO)


def test_every_path_runs_from_the_start_to_the_goal_in_the_plane(classic) -> None:
    """Each path's first point is (0, 0) and its last the goal: (horizontal distance, height
    difference) of start and goal, to the sample."""
    start, goal = np.array(SCENARIO.start), np.array(SCENARIO.goal)
    expected = (float(np.hypot(*(goal - start)[:2])), float(goal[2] - start[2]))
    trajectories = {n: p.trajectory for n, p in classic.paths.items()}
    fig = figure3(trajectories, start, goal)
    assert list(fig.paths) == ["brachistochrone", "linear"]  # in PATH_NAMES order, no optimal
    assert fig.goal_m == pytest.approx(expected, abs=1e-12)
    for name, path in fig.paths.items():
        assert (path.along_m[0], path.height_m[0]) == pytest.approx((0.0, 0.0), abs=1e-12)
        assert (path.along_m[-1], path.height_m[-1]) == pytest.approx(expected, abs=1e-9)
        np.testing.assert_array_equal(path.t_s, trajectories[name].t)
    line = fig.paths["linear"]  # the straight line is straight in the plane too
    np.testing.assert_allclose(line.height_m, line.along_m * expected[1] / expected[0], atol=1e-9)


def test_the_chord_grid_spans_the_paths_and_keeps_their_ends(classic) -> None:
    """The common grid runs from 0 to the farthest reach; each height starts at 0 and ends at
    the goal's height."""
    trajectories = {n: p.trajectory for n, p in classic.paths.items()}
    fig = figure3(trajectories, SCENARIO.start, SCENARIO.goal)
    grid = fig.on_chord_grid(50)
    assert grid.along_m.shape == (50,) and grid.along_m[0] == 0.0
    assert grid.along_m[-1] == max(float(np.max(p.along_m)) for p in fig.paths.values())
    for h in grid.height_m.values():
        assert h[0] == pytest.approx(0.0, abs=1e-12)
        assert h[-1] == pytest.approx(fig.goal_m[1], abs=1e-6)


def test_figure4_of_the_brachistochrone_itself_is_zero(classic) -> None:
    """The brachistochrone compared with itself: distance ~0 at its own times, tolerance 1 %
    of the chord; no comparison, or no brachistochrone: not ok with the code."""
    b = classic.paths["brachistochrone"]
    traj = b.trajectory
    cmp = compare_with_brachistochrone(traj.p, b.cycloid, SCENARIO.start, SCENARIO.goal, traj.t)
    f4 = figure4(cmp)
    chord = math.dist(SCENARIO.start, SCENARIO.goal)
    assert f4.ok and f4.tolerance_m == pytest.approx(0.01 * chord)
    np.testing.assert_array_equal(f4.t_s, traj.t)
    assert float(np.max(f4.distance_m)) < 1e-5
    assert figure4(None).code == Code.NOT_APPLICABLE
    above = plan_classic(SCENARIO.replace(start=(5.0, 6.0, -1.5), goal=(5.5, 6.5, -0.6)))
    bad = above.paths["brachistochrone"].cycloid
    none = figure4(compare_with_brachistochrone(traj.p, bad, (5, 6, -1.5), (5.5, 6.5, -0.6)))
    assert not none.ok and none.code == Code.ABOVE_START and none.t_s.size == 0
