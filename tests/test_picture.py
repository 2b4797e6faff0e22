"""Pictures to keep: the render on white or transparent, and the caption drawn from the plan."""

from __future__ import annotations

import numpy as np
import pytest

from samen_viz.app.picture import (
    TRACKED_COLOR,
    add_caption,
    caption_lines,
    on_background,
    picture,
)
from samen_viz.present import PATH_STYLES


@pytest.fixture(scope="module")
def plan(paper_plan):
    return paper_plan


def _render(h: int = 90, w: int = 160) -> np.ndarray:
    """A render as viser gives it: RGBA, the background transparent, one half-opaque red
    square (an anti-aliased edge) and one opaque blue one."""
    img = np.zeros((h, w, 4), np.uint8)
    img[10:20, 10:20] = (255, 0, 0, 128)
    img[40:50, 100:110] = (0, 0, 255, 255)
    return img


def test_white_background_composites_the_render_over_white() -> None:
    """Transparent pixels become white, half-opaque red becomes pink (255, 127, 127), opaque
    blue stays blue; the picture is RGB."""
    img = np.asarray(on_background(_render(), "white"))
    assert img.shape == (90, 160, 3)
    assert (img[0, 0] == 255).all() and (img[80, 150] == 255).all()
    assert img[15, 15] == pytest.approx((255, 127, 127), abs=1)
    assert tuple(img[45, 105]) == (0, 0, 255)


def test_transparent_background_keeps_the_alpha() -> None:
    img = np.asarray(on_background(_render(), "transparent"))
    assert img.shape == (90, 160, 4)
    assert img[0, 0, 3] == 0 and img[15, 15, 3] == 128 and img[45, 105, 3] == 255


def test_an_unknown_background_is_refused() -> None:
    with pytest.raises(ValueError, match="background must be one of"):
        on_background(_render(), "black")


def test_caption_lines_say_each_path_time_and_cost_then_eps(plan) -> None:
    """One line per path with its robot time and J from the plan, the tracked run, ε."""
    lines = caption_lines(plan, "tracked by PID, error × 100")
    assert len(lines) == len(plan.paths) + 2
    for (color, text), (name, p) in zip(lines, plan.paths.items(), strict=False):
        assert color == PATH_STYLES[name].color
        assert text == f"{PATH_STYLES[name].label}: {p.time:.3f} s, J = {p.cost:.3f} s"
    assert lines[-2] == (TRACKED_COLOR, "tracked by PID, error × 100")
    assert lines[-1] == (None, f"ε = {plan.scenario.eps:g} 1/(N·m)")


def test_the_caption_is_drawn_in_the_top_left_corner_only(plan) -> None:
    """On an empty picture the caption box changes the top-left corner and nothing beyond
    its box; each path's colour appears in it (its swatch)."""
    base = on_background(np.zeros((720, 1280, 4), np.uint8), "white")
    out = np.asarray(add_caption(base, caption_lines(plan))).astype(int)
    changed = np.argwhere(np.any(out != 255, axis=2))
    assert len(changed) > 0
    (y0, x0), (y1, x1) = changed.min(axis=0), changed.max(axis=0)
    assert x0 < 30 and y0 < 30 and x1 < 1280 / 2 and y1 < 720 / 2
    for style in PATH_STYLES.values():
        near = np.min(np.linalg.norm(out[: y1 + 1, : x1 + 1] - style.rgb, axis=2))
        assert near < 10, style.label


@pytest.mark.parametrize("busy", ["top-left", "top-left and top-right"])
def test_the_caption_leaves_the_paths_it_would_hide(plan, busy) -> None:
    """Where a path runs through the top-left corner (the start, at some views), the caption
    goes to a corner with nothing in it, and every path pixel stays as it was."""
    render = np.zeros((720, 1280, 4), np.uint8)
    render[40:300, 40:60] = (*PATH_STYLES["optimal"].rgb, 255)  # a path down the left
    if "right" in busy:
        render[40:60, 700:1240] = (*PATH_STYLES["linear"].rgb, 255)  # one along the top
    base = on_background(render, "white")
    out = np.asarray(add_caption(base, caption_lines(plan))).astype(int)
    ink = np.any(np.asarray(base).astype(int) != 255, axis=2)
    changed = np.any(out != np.asarray(base).astype(int), axis=2)
    assert changed.any() and not (changed & ink).any()  # nothing drawn over the paths
    rows, cols = np.nonzero(changed)
    assert rows.min() > 360 if "right" in busy else cols.min() > 640  # an empty corner


def test_picture_without_caption_is_the_render_on_its_background(plan) -> None:
    render = _render()
    plain = np.asarray(picture(render, plan, "white", caption=False))
    assert (plain == np.asarray(on_background(render, "white"))).all()
    captioned = np.asarray(picture(render, plan, "white", caption=True))
    assert (captioned != plain).any()
