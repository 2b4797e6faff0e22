"""The page at a laptop's 1280 × 720 window and at 1920 × 1080 (issue 19): the room the 3-D
view gets, where the move is drawn in it, the tables whole, and a gizmo drag that moves the
goal by the distance dragged. Headless Chromium driven by Playwright, as test_browser.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from pages import (
    BROWSER_MARKS,
    WINDOWS,
    canvas_box,
    canvas_view,
    drawn,
    drawn_share,
    only_client,
    open_page,
    robot_box,
    shows,
    unhidden,
)

from samen_viz.app.view import MIN_SEPARATION_PX, project, separation
from samen_viz.present import PATH_STYLES

pytestmark = BROWSER_MARKS

CANVAS_SHARE = 0.6
"""Least share of the window's width the 3-D canvas gets."""

END_MARGIN = 0.1
"""Least distance of start and goal from the canvas's edges, as a share of its size: room
for the goal's gizmo, clear of the panels."""

GIZMO_X_RGB = (255, 32, 96)
"""The colour of the gizmo's x arrow (viser's PivotControls: drei's default #ff2060)."""

GIZMO_HOVER_RGB = (229, 226, 127)
"""The colour of a gizmo's arrow under the mouse, as the canvas draws it (drei's #ffff40,
half transparent, in viser's lighting)."""


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    """One app for the module; every window size opens its own page on it."""
    from samen_viz.app.server import SamenApp

    app = SamenApp(port=0, exports=tmp_path_factory.mktemp("exports"), animate=False)
    assert app.wait_for(1, 120) is not None, app.errors
    yield app
    app.stop()


@pytest.fixture(scope="module", params=WINDOWS, ids=lambda w: f"{w[0]}x{w[1]}")
def window(request, browser, app):
    """A page of the window's size, the only one connected, showing the app's view."""
    w, h = request.param
    app.reset()
    assert app.settle(60)
    ctx, page = open_page(browser, app, (w, h), text="Table 2")
    assert len(app.server.get_clients()) == 1
    cid, client = only_client(app)
    assert app.wait_until(lambda: shows(app, cid, client), 30), "the page never took the view"
    yield page, (w, h)
    ctx.close()
    assert app.wait_until(lambda: not app.server.get_clients(), 30)


@pytest.fixture
def page(window, app):
    """The window's page, with the app reset and its view framed again."""
    page, _ = window
    app.reset()
    assert app.settle(60)
    cid, client = only_client(app)
    app.cameras.frame(client)
    assert app.wait_until(lambda: shows(app, cid, client), 30)
    return page


def test_the_3d_view_gets_the_room(window) -> None:
    """The canvas is at least 60 % of the window's width and its whole height."""
    page, (w, h) = window
    _, top, cw, ch = canvas_box(page)
    assert cw >= CANVAS_SHARE * w, (cw, w)
    assert top == 0 and ch == h


def test_start_and_goal_are_inside_the_canvas_with_a_margin(page, app) -> None:
    """Start and goal, projected through the browser's camera, are at least a tenth of the
    canvas from each of its edges (the goal's gizmo has room; no panel covers either)."""
    _, client = only_client(app)
    view, w, h = canvas_view(client, page)
    sc = app.snapshot.case.scenario
    ends = project(np.array([sc.start_world, sc.goal_world], float), view, w, h)
    size = np.array([w, h])
    assert np.all((ends >= END_MARGIN * size) & (ends <= (1 - END_MARGIN) * size)), ends


def test_the_three_paths_are_drawn_apart(page, app, capsys) -> None:
    """The optimal path is drawn at least 20 px from each of the other two at their widest
    — projected through the camera the browser reports — and the browser's canvas shows
    each path where the projection puts it (but where the robot, on its marks, hides it)."""
    _, client = only_client(app)
    view, w, h = canvas_view(client, page)
    snap = app.snapshot
    px = {n: project(t.p, view, w, h) for n, t in snap.trajectories.items() if t is not None}
    apart = {k: separation(px["optimal"], px[k]) for k in ("brachistochrone", "linear")}
    assert min(apart.values()) >= MIN_SEPARATION_PX, apart
    app.panel.time.value = 0.0
    app.race.draw(snap, 0.0)  # the race paused on its marks: the camera mesh at the start
    try:
        # the render's round trip comes after the race's positions on the same websocket, so
        # the canvas shows them by then, however slow the machine
        on_screen = np.asarray(client.get_render(height=h, width=w, transport_format="png"))
    finally:
        app.race.toggle_play()
    robot = robot_box(snap.case.scenario.start_world, view, w, h)
    for name, traj in snap.trajectories.items():
        style = PATH_STYLES[name]
        seen = unhidden(project(drawn(traj.p, style.dash), view, w, h), robot)
        assert drawn_share(on_screen, seen, style.rgb) > 0.75, name
    with capsys.disabled():
        words = ", ".join(f"{k} {v:.0f} px" for k, v in apart.items())
        print(f"\n[browser] {w} × {h} canvas: optimal path apart from {words}")


_CELLS_SEEN = """() => {
  const out = [];
  const view = {left: 0, top: 0, right: window.innerWidth, bottom: window.innerHeight};
  for (const table of document.querySelectorAll("table")) {
    if (!table.querySelector("[data-key]")) continue;
    let sp = table.parentElement;
    while (sp && !/(auto|scroll)/.test(getComputedStyle(sp).overflowY)) sp = sp.parentElement;
    const r = sp ? sp.getBoundingClientRect() : view;
    const inner = sp ? {
      left: r.left + sp.clientLeft, top: r.top + sp.clientTop,
      right: r.left + sp.clientLeft + sp.clientWidth,
      bottom: r.top + sp.clientTop + sp.clientHeight,
    } : view;
    for (const cell of table.querySelectorAll("[data-key]")) {
      const b = cell.getBoundingClientRect();
      const inside = b.left >= inner.left - 0.5 && b.right <= inner.right + 0.5
        && b.top >= inner.top - 0.5 && b.bottom <= inner.bottom + 0.5
        && b.left >= 0 && b.right <= view.right && b.top >= 0 && b.bottom <= view.bottom;
      out.push({text: cell.textContent, inside, box: [b.left, b.top, b.right, b.bottom],
                parent: [inner.left, inner.top, inner.right, inner.bottom]});
    }
  }
  return out;
}"""


def test_tables_1_and_2_show_whole(page) -> None:
    """Every cell of Table 1 and Table 2 lies inside the visible part of its scrolling panel
    and of the window: no row cut off, no digit under the scrollbar."""
    page.get_by_role("tab", name="Results").click()
    page.get_by_text("Table 2").first.wait_for(timeout=30_000)
    cells = page.evaluate(_CELLS_SEEN)
    assert len(cells) >= 4 * 4 + 7 * 6  # Table 1: 4 columns, 4 rows; Table 2: 6 and 7
    hidden = [c for c in cells if not c["inside"]]
    assert not hidden, hidden[:3]


def _arrow_pixels(img: np.ndarray, at: np.ndarray, along: np.ndarray) -> np.ndarray:
    """The pixels of the gizmo's x-arrow colour on the ray from ``at`` along ``along`` (a
    unit vector on screen): within 4 px of it, 12 px or more out [[x, y], ...]."""
    near = np.linalg.norm(img[..., :3].astype(float) - GIZMO_X_RGB, axis=-1) < 70
    ys, xs = np.nonzero(near)
    rel = np.stack([xs, ys], axis=1) - at
    out = rel @ along
    across = np.abs(rel @ np.array([-along[1], along[0]]))
    keep = (out >= 12) & (across <= 4)
    return np.stack([xs, ys], axis=1)[keep]


def test_a_gizmo_drag_moves_the_goal_by_the_distance_dragged(page, app) -> None:
    """Grab the goal gizmo's x arrow where the canvas draws it and drag the mouse 60 px
    along it: the goal's x changes by the distance those 60 px span at the goal (through the
    browser's camera), within 15 %, and its y and z stay."""
    _, client = only_client(app)
    view, w, h = canvas_view(client, page)
    goal = np.asarray(app.snapshot.case.scenario.goal_world, float)
    g, gx = project(np.array([goal, goal + np.array([0.01, 0.0, 0.0])]), view, w, h)
    along = (gx - g) / np.linalg.norm(gx - g)
    img = np.asarray(client.get_render(height=h, width=w, transport_format="png"))
    arrow = _arrow_pixels(img, g, along)
    assert len(arrow) > 10, "the gizmo's x arrow is not drawn beside the goal"
    grab = np.median(arrow, axis=0)
    left, top, _, _ = canvas_box(page)
    drag_px = 60.0
    to = grab + drag_px * along
    before = tuple(app.snapshot.case.scenario.goal)
    page.mouse.move(left + grab[0], top + grab[1])

    def hovered() -> bool:  # the arrow lights up once the page has taken the mouse
        img = np.asarray(client.get_render(height=h, width=w, transport_format="png"))
        x, y = round(grab[0]), round(grab[1])
        patch = img[y - 3 : y + 4, x - 3 : x + 4, :3].astype(float)
        return bool(np.min(np.linalg.norm(patch - GIZMO_HOVER_RGB, axis=-1)) < 40)

    assert app.wait_until(hovered, 30), "the x arrow never lit up under the mouse"
    page.mouse.down()
    page.mouse.move(left + to[0], top + to[1], steps=6)
    try:
        assert app.wait_until(lambda: app.form.value("goal") != before, 30), "nothing moved"
    finally:
        page.mouse.up()
    # the page handles the mouse before this render's request, and sends the gizmo's
    # positions on the same websocket before the render: all of them are in by its answer
    client.get_render(height=h, width=w, transport_format="png")
    assert app.settle(60)
    moved = np.subtract(app.form.value("goal"), before)
    # the world distance along x whose projection, from the grabbed point, spans the drag
    a = float((grab - g) @ along) / np.linalg.norm(gx - g) * 0.01  # grabbed: goal + a·x
    steps = np.linspace(0.0, 1.0, 20001)
    pts = goal + np.outer(a + steps, [1.0, 0.0, 0.0])
    spans = np.linalg.norm(project(pts, view, w, h) - project(pts[:1], view, w, h), axis=1)
    expected = float(np.interp(drag_px, spans, steps))
    assert moved[0] == pytest.approx(expected, rel=0.15, abs=1e-3), (moved, expected)
    assert np.all(np.abs(moved[1:]) <= 1e-3), moved
