"""The Atlas tab in real browser windows of 1280 × 720 and 1920 × 1080 (headless Chromium,
Playwright), with the paper preset's atlas (``assets/atlas-paper``, 720 goals): its points
do not cover the planned move in the whole-frame view it is shown in, a click frames the
clicked move, and the feasible workspace is seen.

The 3-D canvas is measured in the page (its ``<canvas>``'s box), not assumed: the panels
beside it may take any share of the window. Skipped, with the reason, where Chromium or the
playwright package is missing.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from pages import BROWSER_MARKS, WINDOWS, canvas_box, canvas_view, only_client, open_page, shows

from samen_viz.app.view import View, project

pytestmark = BROWSER_MARKS

ATLAS = Path(__file__).resolve().parents[1] / "assets" / "atlas-paper"
"""The paper preset's atlas, the one the issue's picture shows."""

LINE_HALF_PX = 1.75
"""Half the width of a path's line [px] (3.5 px: ``app/scene.py``)."""


@pytest.fixture(scope="module", params=WINDOWS, ids=lambda w: f"{w[0]}x{w[1]}")
def shared(browser, tmp_path_factory, request):
    """One app and one page for each window (a page takes seconds to load in
    software WebGL)."""
    from samen_viz.app.server import SamenApp

    app = SamenApp(port=0, exports=tmp_path_factory.mktemp("exports"), animate=False)
    assert app.wait_for(1, 120) is not None, app.errors
    ctx, pg = open_page(browser, app, request.param)
    yield app, pg
    ctx.close()
    app.stop()


@pytest.fixture
def app(shared):
    """The module's app at its reset, the paper atlas shown in the Atlas tab (which shows
    every browser the whole frame); hidden again after the test."""
    from samen_viz.atlas.store import load_atlas

    app, page = shared
    app.reset()
    assert app.settle(60)
    app.atlas.show(load_atlas(ATLAS))
    page.get_by_role("tab", name="Atlas").click()
    page.get_by_text("atlas-paper: 720 points").wait_for(timeout=30_000)
    errors = len(app.errors)
    yield app
    app.atlas.show_surface.value = False
    app.atlas.show(None)
    page.get_by_role("tab", name="Move").click()
    assert app.errors[errors:] == [], "a test left a refusal behind"


@pytest.fixture
def page(shared, app):
    return shared[1]


def _depth(points: np.ndarray, view: View) -> np.ndarray:
    eye = np.asarray(view.eye, float)
    forward = np.asarray(view.target, float) - eye
    return (np.asarray(points, float) - eye) @ (forward / np.linalg.norm(forward))


def _drawn_points(app, view: View, w: int, h: int):
    """The atlas's points as the page draws them — those as they are, then the faded ones,
    not the hidden: where they are [m], their centres [px], radii [px] (viser draws a point's
    radius at its size in metres, in perspective), depths [m] and colours."""
    from samen_viz.app.atlas_fade import FADED_SIZE

    atlas = app.atlas
    f = 0.5 * h / math.tan(0.5 * view.fov)
    out = []
    for handle, size in ((atlas._vivid, atlas.radius), (atlas._faded, FADED_SIZE * atlas.radius)):
        pts = np.asarray(handle.points, float)
        depth = _depth(pts, view)
        assert handle.point_size == pytest.approx(size)
        drawn = (pts, project(pts, view, w, h), f * size / depth, depth)
        out.append((*drawn, np.asarray(handle.colors)))
    return [np.concatenate(parts) for parts in zip(*out, strict=True)]


def test_the_atlas_points_do_not_cover_the_move_in_the_whole_frame_view(page, app, capsys):
    """In the whole-frame view the atlas is shown in, no drawn point's disc lies over a
    sample of the planned paths' lines in front of it (projected through the camera the
    browser reports, into the canvas measured in the page); and the points are where and as
    big as that projection says: in the browser's render, their colour at their centres."""
    cid, client = only_client(app)
    assert app.wait_until(lambda: shows(app, cid, client), 30), "not the whole frame"
    view, w, h = canvas_view(client, page)
    _, centres, radii, depths, colors = _drawn_points(app, view, w, h)
    assert len(centres) + int(app.atlas.fade.hidden.sum()) == 720
    covered = []
    for name, traj in app.snapshot.trajectories.items():
        px, depth = project(traj.p, view, w, h), _depth(traj.p, view)
        apart = np.linalg.norm(px[:, None, :] - centres[None], axis=2) - radii[None]
        over = (apart < LINE_HALF_PX) & (depths[None] < depth[:, None])
        covered += [(name, int(k)) for k in np.flatnonzero(over.any(axis=1))]
    assert not covered, f"{len(covered)} path samples under a point, e.g. {covered[:3]}"
    render = np.asarray(client.get_render(height=h, width=w, transport_format="png"))
    rgb = render[..., :3].astype(float)
    inside = np.all((centres > 4) & (centres < np.array([w, h]) - 4), axis=1)
    # in front of its neighbours: no other point's disc reaches its centre from nearer
    alone = np.ones(len(centres), dtype=bool)
    for i in np.flatnonzero(inside):
        d = np.linalg.norm(centres - centres[i], axis=1)
        alone[i] = not np.any((d < radii + 1.0) & (depths < depths[i]) & (d > 0))
    seen = [
        np.linalg.norm(rgb[int(y), int(x)] - colors[i]) < 40.0
        for i, (x, y) in enumerate(centres)
        if inside[i] and alone[i] and radii[i] >= 1.5
    ]
    assert len(seen) > 200 and np.mean(seen) > 0.8, (len(seen), np.mean(seen))
    with capsys.disabled():
        print(
            f"\n[browser] canvas {w} × {h}: points {radii.min():.1f}–"
            f"{radii.max():.1f} px, {int(app.atlas.fade.hidden.sum())} hidden and "
            f"{int(app.atlas.fade.faded.sum())} faded near the move, none over it"
        )


def test_clicking_a_point_frames_its_move(page, app) -> None:
    """A click on a point in the whole-frame view (where the browser's camera projects it)
    plans its move, and the browser's view then frames that move (the app's framing of it
    for this canvas), its start and goal well apart inside the canvas."""
    from samen_viz.app.cameras import canvas_size

    cid, client = only_client(app)
    assert app.wait_until(lambda: shows(app, cid, client), 30), "not the whole frame"
    whole = app.view_of(cid)
    view, w, h = canvas_view(client, page)
    left, top, _, _ = canvas_box(page)
    goals, centres, radii, _, _ = _drawn_points(app, view, w, h)
    # a point no other disc comes near on the screen, in the canvas's lower middle (away from
    # the start's label, the software-WebGL notice at the top left and the frame's corners)
    d = np.linalg.norm(centres[:, None] - centres[None], axis=2)
    np.fill_diagonal(d, np.inf)
    clear = np.all(d > radii[:, None] + radii[None] + 6.0, axis=1)
    middle = np.abs(centres[:, 0] - 0.5 * w) < 0.3 * w
    lower = (centres[:, 1] > 0.55 * h) & (centres[:, 1] < 0.9 * h)
    choice = np.flatnonzero(clear & middle & lower)
    assert len(choice), "no clear point to click"
    i = int(choice[np.argmax(radii[choice])])
    goal = tuple(float(v) for v in goals[i])
    page.mouse.click(left + centres[i, 0], top + centres[i, 1])
    assert app.wait_until(lambda: app.form.value("goal") == goal, 30), (i, centres[i])
    assert app.settle(60) and app.snapshot.case.scenario.goal == goal
    assert app.wait_until(lambda: app.view_of(cid) != whole and shows(app, cid, client), 30)
    framed = app.cameras.motion_view(app.snapshot, *canvas_size(client))
    given = app.view_of(cid)
    assert np.allclose(given.eye, framed.eye) and np.allclose(given.target, framed.target)
    assert not app.camera_moved(cid)
    view, w, h = canvas_view(client, page)
    sc = app.snapshot.case.scenario
    ends = project(np.array([sc.start_world, sc.goal_world]), view, w, h)
    assert np.all((ends > 0.05 * np.array([w, h])) & (ends < 0.95 * np.array([w, h]))), ends
    assert np.linalg.norm(ends[1] - ends[0]) > 0.3 * min(w, h)  # the move, not the frame


def _on_white(render: np.ndarray) -> np.ndarray:
    """A render's RGB over white (its background is transparent)."""
    a = render[..., 3:4].astype(float) / 255.0
    return render[..., :3].astype(float) * a + 255.0 * (1.0 - a)


def test_the_feasible_workspace_is_seen(page, app) -> None:
    """Showing the feasible workspace changes a tenth of the whole-frame view or more, and
    where it is drawn by a visible amount (ΔRGB over 30 at the median: no faint veil);
    hiding it gives the view back."""
    cid, client = only_client(app)
    assert app.wait_until(lambda: shows(app, cid, client), 30), "not the whole frame"
    _, w, h = canvas_view(client, page)
    before = _on_white(np.asarray(client.get_render(height=h, width=w, transport_format="png")))
    app.atlas.show_surface.value = True  # the render below is asked after the surface
    after = _on_white(np.asarray(client.get_render(height=h, width=w, transport_format="png")))
    change = np.linalg.norm(after - before, axis=-1)
    under = change > 3.0  # where the surface is drawn
    assert np.mean(under) > 0.1, np.mean(under)  # over the frame's box, not a corner of it
    assert np.median(change[under]) > 30.0, np.median(change[under])  # seen, no faint veil
    app.atlas.show_surface.value = False
    again = _on_white(np.asarray(client.get_render(height=h, width=w, transport_format="png")))
    back = np.linalg.norm(again - before, axis=-1)[under]  # (the drawing may shift by a
    assert np.median(back) < 5.0, np.median(back)  # fraction of a pixel between renders)
