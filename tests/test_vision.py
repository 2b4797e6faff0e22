"""Colour-vision simulation (Machado et al. 2009) and CIE76 ΔE, and the palette they check:
every path colour, and both controllers', tell apart in every vision and on white."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from samen_viz.present import CONTROLLER_COLORS, PATH_STYLES, TRACKED_DASH
from samen_viz.present.styles import MIN_DELTA_E, MIN_DELTA_E_WHITE, css_dash_background
from samen_viz.present.vision import MACHADO, VISIONS, delta_e, lab, simulate


def test_machado_matrices_keep_greys_grey() -> None:
    """Each row of each matrix sums to 1 (to the published six digits), so white stays white
    and every grey stays itself."""
    for m in MACHADO.values():
        np.testing.assert_allclose(m.sum(axis=1), 1.0, atol=2e-6)
    for vision in VISIONS:
        np.testing.assert_allclose(lab("#ffffff", vision), (100.0, 0.0, 0.0), atol=1e-3)
        assert delta_e("#777777", "#777777", vision) == 0.0
        assert delta_e("#000000", "#ffffff", vision) == pytest.approx(100.0, abs=1e-3)


def test_lab_and_delta_e_match_published_values() -> None:
    """sRGB red and green in CIELAB (D65) as Lindbloom's calculator gives them, and their CIE76
    ΔE (170.6)."""
    np.testing.assert_allclose(lab("#ff0000"), (53.2408, 80.0925, 67.2032), atol=2e-3)
    np.testing.assert_allclose(lab("#00ff00"), (87.7347, -86.1827, 83.1793), atol=2e-3)
    assert delta_e("#ff0000", "#00ff00") == pytest.approx(170.565, abs=0.01)


def test_protanopia_merges_red_and_green() -> None:
    """The old optimal orange and brachistochrone green, 89 apart, become one olive (ΔE 13)
    for a protanope; blue and yellow stay apart."""
    assert delta_e("#e67e22", "#2ea043") == pytest.approx(88.9, abs=0.1)
    assert delta_e("#e67e22", "#2ea043", "protanopia") == pytest.approx(13.0, abs=0.1)
    assert delta_e("#0072b2", "#f0e442", "protanopia") > 100


def test_an_unknown_vision_is_refused() -> None:
    with pytest.raises(ValueError, match="vision must be one of"):
        simulate(np.ones(3), "monochromacy")


def test_path_and_controller_colours_survive_colour_blindness() -> None:
    """Every two path colours, and the two controllers', are at least 40 apart (CIE76) in
    normal vision and in simulated protanopia, deuteranopia and tritanopia; every path colour
    at least 30 from white."""
    pairs = list(itertools.combinations([s.color for s in PATH_STYLES.values()], 2))
    pairs.append(tuple(CONTROLLER_COLORS.values()))
    for vision in VISIONS:
        for a, b in pairs:
            assert delta_e(a, b, vision) >= MIN_DELTA_E, (a, b, vision)
        for s in PATH_STYLES.values():
            assert delta_e(s.color, "#ffffff", vision) >= MIN_DELTA_E_WHITE, (s.name, vision)


def test_the_paths_dash_patterns_differ_in_greyscale() -> None:
    """Where colour is gone, each path (and the tracked path) still has its own dash pattern:
    as on/off lengths, as matplotlib's linestyle and as the legend's CSS."""
    dashes = [s.dash for s in PATH_STYLES.values()] + [TRACKED_DASH]
    assert len(set(dashes)) == len(dashes)
    styles = [s.mpl_linestyle(2.0) for s in PATH_STYLES.values()]
    assert len({str(x) for x in styles}) == len(styles)
    assert PATH_STYLES["optimal"].mpl_linestyle(2.0) == "-"
    assert PATH_STYLES["brachistochrone"].mpl_linestyle(2.0) == (0.0, (9 * 0.375, 5 * 0.375))
    grey = "#444444"
    css = {css_dash_background(grey, d) for d in dashes}
    assert len(css) == len(dashes)
