"""The Atlas tab's own logic: which point a click's ray picks, the balls' size, finding atlases."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from samen_viz.app.atlas_pick import PICK_REACH, pick, point_radius
from samen_viz.app.atlas_view import find_atlases
from samen_viz.app.colormap import MISSING, colors_for
from samen_viz.present import limits

POINTS = np.array([[1.0, 1.0, -1.0], [1.0, 1.0, -2.0], [4.0, 1.0, -1.0]])


def test_a_ray_through_a_ball_picks_it_and_the_nearer_of_two() -> None:
    eye = np.array([1.0, 1.0, 5.0])
    # straight down through the first two balls: the nearer, at z = -1
    assert pick(POINTS, eye, np.array([0.0, 0.0, -1.0]), 0.1) == 0
    # from below, up through both: the one at z = -2
    assert pick(POINTS, np.array([1.0, 1.0, -9.0]), np.array([0.0, 0.0, 1.0]), 0.1) == 1
    to_third = POINTS[2] - eye
    assert pick(POINTS, eye, to_third, 0.1) == 2


def test_a_ray_that_misses_every_ball_picks_the_nearest_within_reach_or_none() -> None:
    eye = np.array([1.0, 1.0 + 1.5 * 0.1, 5.0])  # passes 1.5 radii beside the first two
    assert pick(POINTS, eye, np.array([0.0, 0.0, -1.0]), 0.1) == 0
    far = np.array([1.0, 1.0 + (PICK_REACH + 0.5) * 0.1, 5.0])
    assert pick(POINTS, far, np.array([0.0, 0.0, -1.0]), 0.1) is None
    assert pick(POINTS, np.array([1.0, 1.0, 5.0]), np.array([0.0, 0.0, 1.0]), 0.1) is None  # behind


def test_the_balls_are_a_quarter_of_the_spacing_within_bounds() -> None:
    grid = np.stack(np.meshgrid(np.arange(3.0), np.arange(3.0), [-1.0], indexing="ij"), -1)
    assert point_radius(grid.reshape(-1, 3) * 2.0) == pytest.approx(0.25)  # the upper bound
    assert point_radius(grid.reshape(-1, 3) * 0.5) == pytest.approx(0.125)
    assert point_radius(grid.reshape(-1, 3) * 0.01) == pytest.approx(0.04)


def test_find_atlases_lists_the_folders_with_a_record(tmp_path: Path) -> None:
    for name in ("b", "a"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "atlas.json").write_text(json.dumps({}))
    (tmp_path / "notes").mkdir()
    extra = tmp_path / "elsewhere"
    found = find_atlases(tmp_path, extra)
    assert list(found) == ["elsewhere (--atlas)", "a", "b"]
    assert found["a"] == tmp_path / "a"
    assert find_atlases(tmp_path / "none") == {}


def test_colours_run_from_the_first_stop_to_the_last_and_grey_for_missing() -> None:
    c = colors_for(np.array([-3.0, 0.0, 3.0, 7.0, np.nan]), -3.0, 3.0, diverging=True)
    np.testing.assert_array_equal(c[0], [0x21, 0x66, 0xAC])
    np.testing.assert_array_equal(c[1], [0xF7, 0xF7, 0xF7])
    np.testing.assert_array_equal(c[2], [0xB2, 0x18, 0x2B])
    np.testing.assert_array_equal(c[3], c[2])  # beyond the scale: its end
    np.testing.assert_array_equal(c[4], MISSING)


def test_the_scale_spans_the_bulk_of_the_values_not_an_outlier() -> None:
    values = np.append(np.linspace(-10.0, 10.0, 101), [1000.0, np.nan])
    lo, hi = limits(values, diverging=True)
    assert lo == -hi and 9.0 < hi < 11.0
    lo, hi = limits(np.linspace(0.0, 1.0, 101), diverging=False)
    assert (lo, hi) == pytest.approx((0.02, 0.98))
    assert limits([2.0, 2.0], diverging=False) == (1.5, 2.5)
