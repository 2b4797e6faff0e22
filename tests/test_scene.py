"""The scene's pure parts: dashed paths with a fixed segment count, and the cables' colours
on the shown run's tension range."""

from __future__ import annotations

import numpy as np

from samen_viz.app.scene import (
    CURVE_POINTS,
    LIMIT_COLOR,
    SLACK_COLOR,
    dash_intervals,
    dashed_segments,
    on_dashes,
    resample_polyline,
    tension_colors,
)
from samen_viz.present import PATH_STYLES, TRACKED_DASH
from samen_viz.present.tension_scale import tension_map, tension_scale
from samen_viz.present.vision import VISIONS, lab

_ARC = np.stack(
    [0.3 * np.cos(np.linspace(0, np.pi, 900)), np.linspace(0, 0.1, 900), np.zeros(900)], axis=1
)


def test_every_pattern_draws_the_same_number_of_segments() -> None:
    """Solid, dashed, dash-dot and dotted each fill the handle's CURVE_POINTS − 1 segments,
    starting at the path's start and ending at its end; solid is the evenly resampled line."""
    n = CURVE_POINTS - 1
    for dash in (*(s.dash for s in PATH_STYLES.values()), TRACKED_DASH):
        seg = dashed_segments(_ARC, dash, n)
        assert seg.shape == (n, 2, 3)
        np.testing.assert_allclose(seg[0, 0], _ARC[0], atol=1e-12)
        np.testing.assert_allclose(seg[-1, 1], _ARC[-1], atol=1e-12)
    pts = resample_polyline(_ARC, CURVE_POINTS)
    solid = dashed_segments(_ARC, (), n)
    np.testing.assert_allclose(solid, np.stack([pts[:-1], pts[1:]], axis=1), atol=1e-12)


def test_a_dashed_path_leaves_gaps_in_its_pattern() -> None:
    """The brachistochrone's dashes are 9 on, 5 off: the drawn share of the arc is 9/14 of it
    (but for the last gap, dropped), its segments lie only on the drawn stretches, and the
    line's points in the gaps are not 'on'."""
    dash = PATH_STYLES["brachistochrone"].dash
    on = dash_intervals(_ARC, dash, CURVE_POINTS - 1)
    length = on[:, 1] - on[:, 0]
    total = on[-1, 1]
    k = len(on)
    assert np.isclose(length.sum() / total, 9 * k / (14 * k - 5))
    assert np.all(on[1:, 0] > on[:-1, 1])  # gaps between
    mask = on_dashes(_ARC, dash, CURVE_POINTS - 1)
    assert 0.2 < mask.mean() < 9 / 14
    assert on_dashes(_ARC, (), CURVE_POINTS - 1).all()


def test_tension_colors_map_the_runs_range_to_the_maps_ends() -> None:
    """The run's least tension is the map's first colour, its greatest the last, beyond them
    the ends; the map's lightness falls all along, in every vision."""
    run = np.array([[12.0, 30.0, 55.0, 80.0], [15.0, 20.0, 60.0, 70.0]])
    scale = tension_scale(run, 1.0, 2000.0)
    assert (scale.lo, scale.hi) == (12.0, 80.0)
    colors = tension_colors(np.array([12.0, 80.0, 1.0, 2000.0]), scale.lo, scale.hi)
    assert (colors[0] == SLACK_COLOR).all() and (colors[1] == LIMIT_COLOR).all()
    assert (colors[2] == colors[0]).all() and (colors[3] == colors[1]).all()
    rgb = tension_map(np.linspace(0, 1, 41))
    for vision in VISIONS:
        lightness = [lab("#{:02x}{:02x}{:02x}".format(*c), vision)[0] for c in rgb]
        assert np.all(np.diff(lightness) < 0), vision


def test_the_scales_ticks_are_the_runs_least_middle_and_greatest() -> None:
    """Ticks at min, middle and max, to the digits the span needs; the robot's limits kept
    apart; no motion: the limits."""
    scale = tension_scale(np.array([12.34, 87.91]), 1.0, 2000.0)
    assert scale.ticks == (12.34, 0.5 * (12.34 + 87.91), 87.91)
    assert [scale.text(v) for v in scale.ticks] == ["12 N", "50 N", "88 N"]
    assert (scale.t_min, scale.t_max) == (1.0, 2000.0)
    assert tension_scale(np.array([3.21, 4.02]), 1, 2000).text(3.21) == "3.21 N"
    none = tension_scale(None, 1.0, 2000.0)
    assert (none.lo, none.hi) == (1.0, 2000.0)
