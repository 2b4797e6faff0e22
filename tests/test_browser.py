"""The app in a real browser: headless Chromium (Debian's package) driven by Playwright.

Skipped, with the reason, where Chromium or the playwright package is missing.
"""

from __future__ import annotations

import re
import time

import numpy as np
import pytest
from pages import (
    BROWSER_MARKS,
    browser_view,
    canvas_box,
    canvas_view,
    drawn,
    drawn_share,
    only_client,
    open_page,
    png_pixels,
    robot_box,
    shows,
    unhidden,
)
from PIL import Image

from samen_viz.app.panel import RIGHT_WIDTH
from samen_viz.app.view import project, separation
from samen_viz.present import PATH_STYLES

pytestmark = BROWSER_MARKS


CANVAS = (1280, 720)
"""The 3-D view's size in the test page [px]: the issue's 1280 × 720 picture."""

WINDOW = (CANVAS[0] + RIGHT_WIDTH + 4, CANVAS[1])
"""The page size that leaves CANVAS beside the docked column (RIGHT_WIDTH and its 4 px
border). The laptop's windows are test_browser_layout.py's."""


@pytest.fixture(scope="module")
def shared(browser, tmp_path_factory):
    """One app and one page for the module (a page takes seconds to load in software WebGL);
    every test starts from the app's reset, so none sees another's changes."""
    from samen_viz.app.server import SamenApp

    app = SamenApp(port=0, exports=tmp_path_factory.mktemp("exports"), animate=False)
    assert app.wait_for(1, 120) is not None, app.errors
    ctx, pg = open_page(browser, app, WINDOW, accept_downloads=True)
    assert canvas_box(pg)[2:] == CANVAS, canvas_box(pg)
    yield app, pg
    ctx.close()
    app.stop()


@pytest.fixture
def app(shared):
    app, _ = shared
    app.reset()
    assert app.settle(60)
    errors = len(app.errors)
    yield app
    assert app.errors[errors:] == [], "a test left a refusal behind"


@pytest.fixture
def page(shared, app):
    """The module's page, showing the app's view (a test before may have moved the camera:
    the arrow keys that step a slider also turn viser's camera)."""
    cid, client = only_client(app)
    app.cameras.frame(client)
    assert app.wait_until(lambda: shows(app, cid, client), 30), "the page never took the view"
    return shared[1]


def test_page_loads_and_the_canvas_draws(page) -> None:
    """The 3-D canvas shows more than a flat background within the first seconds."""
    canvas = page.locator("canvas").first
    spread = 0.0
    for _ in range(60):  # software WebGL: wait for pixels, a screenshot a second at most
        spread = float(np.std(png_pixels(canvas.screenshot())[..., :3].astype(float)))
        if spread > 5.0:
            break
        page.wait_for_timeout(1000)
    assert spread > 5.0, "the canvas stayed blank"
    assert page.get_by_text("Table 1").count() > 0


def test_eps_slider_changes_table_1(page, app, capsys) -> None:
    """Arrow keys on the ε slider re-plan; Table 1 in the page shows the new ε and time."""
    slider = page.locator('[role="slider"][aria-valuemax="0.5"]').first
    assert app.settle(60)
    before = app.snapshot.plan.optimal.time
    slider.focus()
    t0 = time.perf_counter()
    for _ in range(4):
        slider.press("ArrowRight")
    page.wait_for_function("() => document.body.innerText.includes('ε = 0.07')", timeout=30_000)
    elapsed = time.perf_counter() - t0
    assert app.settle(60)
    assert app.snapshot.case.scenario.eps == pytest.approx(0.07)
    assert app.snapshot.plan.optimal.time != before
    text = page.inner_text("body")
    assert re.search(rf"{app.snapshot.plan.optimal.time:.4f}", text)
    with capsys.disabled():
        print(f"\n[browser] 4 ε steps → Table 1 updated in the page after {1e3 * elapsed:.0f} ms")


def test_typing_a_goal_key_by_key_plans_what_was_typed(page, app) -> None:
    """Replace the goal's z by typing -0.3 at a person's pace: what passes on the way
    ("5.2, 5.8, -", then z = 0) is not planned and never written back over the typing,
    however late the keys arrive (a busy machine); the plan uses -0.3, the field shows what
    was typed and no refusal stays beside it."""
    field = page.locator("xpath=//*[text()='goal x, y, z [m]']/following::input[1]")
    assert field.input_value() == "5.2, 5.8, -0.55"
    logged = len(app.errors)
    field.click()
    field.press("End")
    for _ in range(len("-0.55")):
        field.press("Backspace", delay=50)
    field.press_sequentially("-0.3", delay=150)
    assert app.wait_until(lambda: app.snapshot.case.scenario.goal == (5.2, 5.8, -0.3), 30)
    assert app.settle(30)
    assert field.input_value() == "5.2, 5.8, -0.3"
    assert app.panel.goal.value == "5.2, 5.8, -0.3" and not app.panel.notes["goal"].visible
    # a busy page can deliver a key a second late: the prefix then resting is refused beside
    # the field, as the rule says (and logged) — only a prefix of what was typed, never more
    on_the_way = [f"got '5.2, 5.8, {t}'" for t in ("", "-", "-0", "-0.")]
    on_the_way += ["got -0 m"]  # "-0": z = 0 is out of the robot's box
    on_the_way += ["got '5.2, 5.8,'"]  # "5.2, 5.8, " as the field is read (stripped)
    assert all(any(w in e for w in on_the_way) for e in app.errors[logged:]), app.errors[logged:]
    del app.errors[logged:]  # seen and checked: not left behind for the next test


# --- the view, the plots, the tables, the exports (issue 11) ---------------------------------


def test_a_new_goal_is_framed_in_the_page(page, app) -> None:
    """After a goal change the browser's camera moves to the new move's view, with start and
    goal well inside the canvas (not under a panel)."""
    cid, client = only_client(app)
    assert app.wait_until(lambda: shows(app, cid, client), 30)
    before = app.view_of(cid)
    app.panel.goal.value = "6.1, 6.9, -1.4"
    assert app.settle(60)
    assert app.view_of(cid) != before
    assert app.wait_until(lambda: shows(app, cid, client), 30), "the page kept the old view"
    view, w, h = canvas_view(client, page)
    sc = app.snapshot.case.scenario
    ends = project(np.array([sc.start, sc.goal], float), view, w, h)
    assert np.all((ends > 0.05 * np.array([w, h])) & (ends < 0.95 * np.array([w, h]))), ends


_CHART_DATA = """(title) => {
  const charts = Object.values(window.__viserTestpoints?.uplots ?? {});
  const c = charts.find(t => (t.chart.root.textContent || "").includes(title));
  return c ? c.chart.data.map(a => Array.from(a)) : null;
}"""


def _figure3_matches(page, snap) -> bool:
    from samen_viz.app.results import figure3_data

    data = page.evaluate(_CHART_DATA, "vertical plane (Fig. 3)")
    if data is None:
        return False
    xi, heights, _ = figure3_data(snap)
    return len(data[0]) == len(xi) and all(
        np.allclose(data[1 + i], h, atol=1e-6) for i, h in enumerate(heights)
    )


def test_figure3_and_the_magnified_error_follow_a_replan(page, app) -> None:
    """The Figure 3 chart holds the three paths of the current plan in their plane, and
    again after a re-plan; the tracked path is drawn with its error × the chosen factor
    (found in the browser's render where the magnified path projects), and the page says
    the factor."""
    cid, client = only_client(app)
    _tab(page, "Plots")  # a chart is drawn once its tab is open
    try:
        assert app.wait_until(lambda: _figure3_matches(page, app.snapshot), 30)
        app.panel.eps.value = 0.3
        app.panel.error_gain.value = "1000"
        assert app.settle(60)
        snap = app.snapshot
        assert app.wait_until(lambda: _figure3_matches(page, snap), 30), "Fig. 3 kept the old"
    finally:
        _tab(page, "Results")
    page.get_by_text("tracked by PID, error × 1000").first.wait_for(timeout=10_000)
    assert app.wait_until(lambda: shows(app, cid, client), 30)
    view, w, h = canvas_view(client, page)
    run = snap.run("optimal", "pid")
    magnified = run.p_ref + 1000.0 * (run.p - run.p_ref)
    plain = project(run.p, view, w, h)
    shown = project(magnified, view, w, h)
    assert separation(shown, plain) > 40.0  # the factor makes the error visible
    from samen_viz.app.scene import TRACKED_RGB
    from samen_viz.present import TRACKED_DASH

    render = np.asarray(client.get_render(height=h, width=w, transport_format="png"))
    dots = project(drawn(magnified, TRACKED_DASH), view, w, h)  # its dots, not their gaps
    assert drawn_share(render, dots, TRACKED_RGB) > 0.6


_CELL_GAPS = """() => {
  const out = [];
  for (const table of document.querySelectorAll("table")) {
    const rows = table.querySelectorAll("tr");
    if (!rows.length || !rows[0].querySelector("[data-key]")) continue;
    const box = table.parentElement.getBoundingClientRect();
    for (const row of rows) {
      const cells = Array.from(row.querySelectorAll("[data-key]"));
      const spans = cells.map(c => {
        const r = document.createRange();
        r.selectNodeContents(c);
        const b = r.getBoundingClientRect();
        return [b.left, b.right, c.scrollWidth - c.clientWidth];
      });
      for (let i = 0; i + 1 < spans.length; i++) {
        out.push({gap: spans[i + 1][0] - spans[i][1], text: row.textContent});
      }
      for (const s of spans) {
        out.push({overflow: s[2], beyond: s[1] - box.right, text: row.textContent});
      }
    }
  }
  return out;
}"""


def test_table_cells_do_not_run_together(page, app) -> None:
    """In Tables 1 and 2 as rendered, the text of neighbouring cells is at least 6 px apart,
    no cell clips its text and no text reaches past the panel's edge."""
    page.get_by_text("Table 2").first.wait_for(timeout=30_000)
    measured = page.evaluate(_CELL_GAPS)
    gaps = [m for m in measured if "gap" in m]
    assert len(gaps) >= 3 * 3 + 6 * 5  # Table 1: 4 columns; Table 2: 6 (header rows too)
    tight = [m for m in gaps if m["gap"] < 6.0]
    assert not tight, tight[:3]
    spill = [m for m in measured if "overflow" in m and (m["overflow"] > 0 or m["beyond"] > 0)]
    assert not spill, spill[:3]


_NO_NOTIFICATIONS = ".mantine-Notifications-root { display: none !important; }"


def _tab(page, name: str) -> None:
    page.get_by_role("tab", name=name).click()


def _download(page, button: str, timeout: float) -> bytes:
    """Press a View & export button and return the file the page downloads (then back to
    the Move tab)."""
    _tab(page, "View & export")
    try:
        with page.expect_download(timeout=1e3 * timeout) as info:
            page.get_by_role("button", name=button).click()
    finally:
        _tab(page, "Move")
    with open(info.value.path(), "rb") as fh:
        return fh.read()


def test_a_screenshot_is_framed_as_the_view_on_screen(page, app) -> None:
    """The Screenshot button saves (and downloads) the view as on screen at twice the
    canvas's pixels, on white: each path is drawn where the browser's camera projects it, in the
    picture (scaled to the canvas) as on the page's canvas."""
    app.panel.caption.value = False
    cid, client = only_client(app)
    assert app.wait_until(lambda: shows(app, cid, client), 30)
    app.panel.time.value = 0.0  # the race paused on its marks: the camera mesh at the start
    # the tracked path at its true error (× 1) rides inside the followed path's line instead
    # of crossing the paths (× 100): what is measured is where the paths are drawn
    app.panel.error_gain.value = "1"
    app.race.draw(app.snapshot, 0.0)
    try:
        # the render's round trip comes after the race's positions on the same websocket, so
        # the canvas shows them by then, however slow the machine
        data = _download(page, "Screenshot", 60.0)
        on_screen = png_pixels(  # the canvas as seen, without the notifications over it
            page.locator("canvas").first.screenshot(style=_NO_NOTIFICATIONS)
        )
    finally:
        app.panel.caption.value = True
        app.panel.error_gain.value = "100"
        app.race.toggle_play()
    saved = list(app.exports.glob("screenshot-*.png"))
    assert saved and saved[-1].read_bytes() == data
    shot = png_pixels(data)
    view, w, h = browser_view(client)
    # twice the canvas's own pixels, its CSS size here (the page's pixel ratio is 1), even
    # when viser reports fewer while it lowers the resolution of slow frames (issue 19)
    assert shot.shape[:2] == (2 * CANVAS[1], 2 * CANVAS[0])
    assert abs(w / h - CANVAS[0] / CANVAS[1]) < 0.01 and w <= CANVAS[0]
    assert (shot[..., 3] == 255).all() and (shot[0, 0, :3] >= 250).all()  # white, opaque
    assert on_screen.shape[:2] == (CANVAS[1], CANVAS[0])
    small = np.asarray(Image.fromarray(shot).resize(CANVAS, Image.BILINEAR))
    w, h = CANVAS  # the paths are projected into the canvas as seen
    robot = robot_box(app.snapshot.case.scenario.start_world, view, w, h)
    for name, traj in app.snapshot.trajectories.items():
        style = PATH_STYLES[name]  # where the camera puts the path's dashes
        px = unhidden(project(drawn(traj.p, style.dash), view, w, h), robot)
        rgb = style.rgb
        assert drawn_share(on_screen, px, rgb) > 0.75, name
        assert drawn_share(small, px, rgb) > 0.75, name


def test_a_recording_starts_from_the_camera_the_user_left(page, app) -> None:
    """Orbit the view with the mouse, then Recording (HTML): the page it downloads starts
    from the camera the browser had, not the default one, and carries the legend."""
    from embedded import starting_camera

    cid, client = only_client(app)
    assert app.wait_until(lambda: shows(app, cid, client), 30)
    box = page.locator("canvas").first.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + 150, y + 40, steps=4)
    page.mouse.up()
    assert app.wait_until(lambda: app.camera_moved(cid), 10), "the drag did not move the camera"
    page.wait_for_timeout(500)  # the camera comes to rest
    view, _, _ = browser_view(client)
    html = _download(page, "Recording (HTML)", 90.0).decode("utf-8")
    cam = starting_camera(html)
    assert np.allclose(cam["eye"], view.eye, atol=1e-3)
    assert np.allclose(cam["target"], view.target, atol=1e-3)
    assert not np.allclose(cam["eye"], app.view_of(cid).eye, atol=1e-2)
    assert 'id="samen-legend"' in html


def test_clicking_an_atlas_point_in_the_page_plans_its_move(page, app, tiny_atlas) -> None:
    """The Atlas tab's points are drawn in the frame; a click on one in the 3-D view (where
    the browser's camera projects it) makes its goal the app's and re-plans."""
    from samen_viz.atlas.store import load_atlas

    atlas = load_atlas(tiny_atlas)
    app.atlas.show(atlas)
    cid, client = only_client(app)
    try:
        _tab(page, "View & export")
        page.get_by_role("button", name="Show the whole robot").click()
        assert app.wait_until(lambda: shows(app, cid, client), 30)
        _tab(page, "Atlas")
        page.get_by_text(f"{tiny_atlas.name}: 6 points").wait_for(timeout=30_000)
        view, w, h = canvas_view(client, page)
        goals = app.atlas._goals
        px = project(goals, view, w, h)
        start_px = project(np.array([app.form.case.scenario.start_world]), view, w, h)[0]
        # away from the start's label and the software-WebGL notice at the canvas's top left
        free = (np.linalg.norm(px - start_px, axis=1) > 60) & ~((px[:, 0] < 320) & (px[:, 1] < 140))
        i = int(np.flatnonzero(free)[np.argmax(px[free, 1])])
        box = page.locator("canvas").first.bounding_box()
        page.mouse.click(box["x"] + px[i, 0], box["y"] + px[i, 1])
        goal = tuple(float(v) for v in goals[i])
        assert app.wait_until(lambda: app.form.value("goal") == goal, 30), (i, px[i])
        assert app.settle(60) and app.snapshot.case.scenario.goal == goal
    finally:
        app.atlas.show(None)
        _tab(page, "Move")


def test_the_robot_tab_switches_the_robot_in_the_page(page, app) -> None:
    """Choosing the lab preset in the Robot tab: the page's Table 1 shows the lab's plan and
    the robot's fields its values, and the page keeps drawing (the frame replaced)."""
    from samen_viz.config import preset
    from samen_viz.study.case import Case, case_for

    lab = case_for(preset("lab"))
    try:
        _tab(page, "Robot")
        page.get_by_role("combobox", name="preset").click()
        page.get_by_role("option", name="lab", exact=True).click()
        assert app.wait_until(lambda: app.snapshot.case == lab, 60), app.errors[-3:]
        assert app.settle(60)
        t_opt = app.snapshot.plan.paths["optimal"].time
        page.get_by_text(f"{t_opt:.4f}").first.wait_for(timeout=30_000)
        page.get_by_text("a lab bench").first.wait_for(timeout=10_000)
        cid, client = only_client(app)
        assert app.wait_until(lambda: shows(app, cid, client), 30), "not framed on the lab"
    finally:
        assert app.set_case(Case())
        assert app.wait_until(lambda: app.snapshot.case == Case(), 60)
        _tab(page, "Move")


def _text_pixels(img: np.ndarray, at: np.ndarray, half: tuple[int, int] = (14, 5)) -> int:
    """Dark grey pixels (a label's text, not a coloured line) in a box round ``at`` [px]."""
    x, y = np.round(at).astype(int)
    patch = img[y - half[1] : y + half[1] + 1, x - half[0] : x + half[0] + 1, :3].astype(int)
    grey = patch.max(axis=-1) - patch.min(axis=-1) < 30
    return int(np.sum(grey & (patch.max(axis=-1) < 140)))


def test_the_command_lines_screenshot_renders_the_default_view(tmp_path) -> None:
    """`samen-viz screenshot` (``app.browser.screenshot``) starts its own app and Chromium
    and writes what the Screenshot button renders, at the size asked for: the three paths in
    their colours, the start's and goal's labels where its camera puts them, no gizmo (the
    only green the scene has: its y arrow and planes) (issue 19)."""
    from samen_viz.app.browser import screenshot

    shot = screenshot(tmp_path / "shot.png", 640, 360)
    img = png_pixels(shot.path.read_bytes())
    assert img.shape[:2] == (360, 640)
    for name, style in PATH_STYLES.items():
        near = np.linalg.norm(img[..., :3].astype(float) - style.rgb, axis=-1) < 40
        assert near.sum() > 50, name  # the path's colour is drawn, not a blank canvas
    labels = project(np.array(list(shot.labels.values())), shot.view, 640, 360)
    inside = [
        (name, at)
        for name, at in zip(shot.labels, labels, strict=True)
        if 20 <= at[0] < 620 and 10 <= at[1] < 350
    ]  # the default view frames the points, not their labels: one may fall outside
    assert inside
    for name, at in inside:
        assert _text_pixels(img, at) >= 8, (name, at)
    rgb = img[..., :3].astype(int)
    green = (rgb[..., 1] > rgb[..., 0] + 60) & (rgb[..., 1] > rgb[..., 2] + 30)
    assert green.sum() == 0
