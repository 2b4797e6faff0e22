"""The Atlas tab's own logic: which point a click's ray picks, the points' size, their fade
near the move, the colour maps and their bars, finding atlases."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from samen_viz.app.atlas_fade import (
    HIDE_RADII,
    PALEST,
    REACH_MOVES,
    fade_near,
    faded_colors,
    move_distance,
)
from samen_viz.app.atlas_pick import (
    CLICK_RADII,
    MAX_SHARE,
    PICK_REACH,
    POINT_PX,
    click_radius,
    metres_per_px,
    pick,
    point_radius,
)
from samen_viz.app.atlas_view import find_atlases
from samen_viz.app.colormap import MISSING, colorbar_html, colors_for
from samen_viz.app.view import View
from samen_viz.atlas.colors import DIVERGING, SEQUENTIAL
from samen_viz.present import ATLAS_METRICS, PATH_STYLES, ColorScale, color_scale
from samen_viz.present.vision import delta_e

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


def test_points_are_a_few_pixels_of_the_whole_frame_view_and_apart_in_a_dense_atlas() -> None:
    """A point's radius is POINT_PX pixels of the view's size at its target, at most
    MAX_SHARE of the spacing; the click balls are CLICK_RADII radii, at most half the
    spacing."""
    grid = np.stack(np.meshgrid(np.arange(3.0), np.arange(3.0), [-1.0], indexing="ij"), -1)
    grid = grid.reshape(-1, 3)
    view = View((0.0, -30.0, 0.0), (0.0, 0.0, 0.0))
    m_px = metres_per_px(view, 720)
    assert m_px == pytest.approx(30.0 * math.tan(0.5 * view.fov) / 360.0)
    r = point_radius(grid * 2.0, m_px)
    assert r == pytest.approx(POINT_PX * m_px)  # 2 m apart: pixels decide
    assert click_radius(grid * 2.0, r) == pytest.approx(CLICK_RADII * r)
    assert point_radius(grid * 0.1, m_px) == pytest.approx(MAX_SHARE * 0.1)  # dense: spacing
    assert click_radius(grid * 0.1, MAX_SHARE * 0.1) == pytest.approx(0.05)


def test_a_click_never_picks_a_point_it_is_not_allowed() -> None:
    eye = np.array([1.0, 1.0, 5.0])
    down = np.array([0.0, 0.0, -1.0])
    assert pick(POINTS, eye, down, 0.1, allowed=np.array([False, True, True])) == 1
    assert pick(POINTS, eye, down, 0.1, allowed=np.array([False, False, True])) is None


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
    scale = ColorScale(-3.0, 3.0, diverging=True)
    c = colors_for(np.array([-3.0, 0.0, 3.0, 7.0, np.nan]), scale)
    np.testing.assert_array_equal(c[0], _rgb(DIVERGING[0]))
    np.testing.assert_array_equal(c[1], _rgb(DIVERGING[len(DIVERGING) // 2]))  # zero: white
    np.testing.assert_array_equal(c[2], _rgb(DIVERGING[-1]))
    np.testing.assert_array_equal(c[3], c[2])  # beyond the scale: its end
    np.testing.assert_array_equal(c[4], MISSING)
    seq = colors_for(np.array([1.0, 5.0]), ColorScale(1.0, 5.0, diverging=False))
    np.testing.assert_array_equal(seq, [_rgb(SEQUENTIAL[0]), _rgb(SEQUENTIAL[-1])])


def _rgb(color: str) -> list[int]:
    return [int(color[i : i + 2], 16) for i in (1, 3, 5)]


def test_a_one_signed_column_gets_a_sequential_map_over_its_own_range() -> None:
    """The capacity margin, all positive (as in the paper's atlas): viridis from its least to
    its greatest, no half of a bar for negative values it never has."""
    margin = ATLAS_METRICS["margin"]
    values = np.linspace(1.7, 19.4, 200)
    scale = color_scale(values, margin)
    assert not scale.diverging and scale.stops == SEQUENTIAL
    assert 1.7 < scale.lo < 2.2 and 18.9 < scale.hi < 19.4
    positions = scale.position(values)
    assert positions.min() == 0.0 and positions.max() == 1.0  # the whole bar is used


def test_diverging_only_around_a_meaningful_zero_crossed_by_the_values() -> None:
    """A saving with gains and losses: diverging, zero in the middle of the bar, each side to
    its own end; a column whose zero means nothing stays sequential however signed; a
    single loss among gains still gets the loss side."""
    saved = ATLAS_METRICS["saved_vs_linear"]
    values = np.append(np.linspace(-10.0, 15.0, 101), [1000.0, np.nan])
    scale = color_scale(values, saved)
    assert scale.diverging and scale.stops == DIVERGING
    assert -10.0 <= scale.lo < -9.0 and 14.0 < scale.hi < 15.0  # the bulk, not the outlier
    assert scale.above and scale.below  # -10 and 1000 lie beyond the percentiles
    np.testing.assert_allclose(scale.position([scale.lo, 0.0, scale.hi]), [0.0, 0.5, 1.0])
    assert scale.position(0.5 * scale.lo) == pytest.approx(0.25)
    assert not color_scale(values, ATLAS_METRICS["solver_ms"]).diverging
    one_loss = color_scale(np.append(np.linspace(1.0, 20.0, 100), -0.5), saved)
    assert one_loss.diverging and one_loss.lo == -0.5
    assert color_scale([2.0, 2.0], ATLAS_METRICS["optimal_time"]) == ColorScale(1.5, 2.5, False)


def test_the_colour_bar_ticks_its_ends_its_middle_and_zero() -> None:
    """Sequential: the ends and the middle (and zero when it lies inside); diverging: zero
    in the middle, and each side's middle; the bar's HTML puts each tick where its value
    falls."""
    seq = ColorScale(2.0, 18.0, diverging=False)
    assert seq.ticks == (2.0, 10.0, 18.0)
    assert ColorScale(-2.0, 6.0, diverging=False).ticks == (-2.0, 0.0, 2.0, 6.0)
    div = ColorScale(-10.0, 14.0, diverging=True)
    assert div.ticks == (-10.0, -5.0, 0.0, 7.0, 14.0)
    bar = colorbar_html(ATLAS_METRICS["saved_vs_linear"], div)
    for at, text in ((0.0, "-10.0"), (25.0, "-5.0"), (50.0, "0"), (75.0, "7.0"), (100.0, "14.0")):
        assert f"left:{at:.2f}%;top:5px" in bar and f">{text}</span>" in bar, text
    bar = colorbar_html(ATLAS_METRICS["margin"], ColorScale(2.0, 19.0, False, above=True))
    assert ">2.0</span>" in bar and ">10.5</span>" in bar and ">≥ 19.0</span>" in bar


def test_the_atlas_maps_stay_clear_of_the_paths_colours() -> None:
    """No colour of either atlas map is within ΔE 15 (CIE76) of a path's (the blue–red map
    it replaced had the brachistochrone's blue in it, ΔE 8)."""
    for stop in (*SEQUENTIAL, *DIVERGING):
        for style in PATH_STYLES.values():
            assert delta_e(stop, style.color) > 15.0, (stop, style.name)


# --- the fade near the move -------------------------------------------------------------------

MOVE = [np.array([[5.0, 6.0, -0.05], [5.1, 5.9, -0.3], [5.2, 5.8, -0.55]])]
"""A half-metre move (three samples of one path)."""


def test_points_fade_with_their_distance_to_the_move_and_the_nearest_are_hidden() -> None:
    """On the move: hidden; a little farther: faded, the nearer the paler; beyond the reach
    (REACH_MOVES × the move's size): as they are."""
    r = 0.05
    size = float(np.linalg.norm(MOVE[0][-1] - MOVE[0][0]))
    reach = REACH_MOVES * size
    off = np.array([0.0, 0.1, 0.3, 0.6, reach + 0.1])
    points = MOVE[0][1] + off[:, None] * np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    fade = fade_near(points, MOVE, r)
    np.testing.assert_array_equal(fade.hidden, off <= HIDE_RADII * r)
    assert fade.amount[1] > fade.amount[2] > fade.amount[3] > 0.0 == fade.amount[4]
    np.testing.assert_array_equal(fade.vivid, [False, False, False, False, True])
    pale = faded_colors(np.array([[0, 0, 0], [0, 0, 0]], np.uint8), np.array([1.0, 0.0]))
    np.testing.assert_array_equal(pale, [[round(255 * PALEST)] * 3, [0, 0, 0]])


def test_a_point_between_the_move_and_the_whole_frame_views_camera_is_hidden() -> None:
    """Far from the move but on a line of sight from it to the camera: hidden (it would be
    drawn over the move); behind the move on that line: only its distance counts."""
    r = 0.05
    eye = np.array([30.0, -40.0, 25.0])
    towards = (eye - MOVE[0][1]) / np.linalg.norm(eye - MOVE[0][1])
    points = np.array([MOVE[0][1] + 6.0 * towards, MOVE[0][1] - 6.0 * towards])
    assert fade_near(points, MOVE, r).hidden.tolist() == [False, False]
    assert fade_near(points, MOVE, r, [eye]).hidden.tolist() == [True, False]
    assert move_distance(points, MOVE, [eye])[1] == move_distance(points, MOVE)[1] > 5.9
    assert fade_near(points, [], r).amount.tolist() == [0.0, 0.0]  # no move: none faded
