"""The app in a real browser: headless Chromium (Debian's package) driven by Playwright.

Skipped, with the reason, where Chromium or the playwright package is missing.
"""

from __future__ import annotations

import io
import re
import shutil
import time

import numpy as np
import pytest
from PIL import Image

from samen_viz.app.browser import CHROMIUM_FLAGS

CHROMIUM = shutil.which("chromium")
sync_api = pytest.importorskip("playwright.sync_api", reason="the playwright package is missing")
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        CHROMIUM is None, reason="no chromium on the PATH (apt-get install -y chromium)"
    ),
]


def _png_pixels(data: bytes) -> np.ndarray:
    """Decode a PNG (Pillow, a test dependency)."""
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"))


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium for the module; every test opens its own page on its own app."""
    with sync_api.sync_playwright() as pw:
        b = pw.chromium.launch(
            executable_path=CHROMIUM,
            args=[f for f in CHROMIUM_FLAGS if not f.startswith("--headless")],
        )
        yield b
        b.close()


@pytest.fixture(scope="module")
def shared(browser, tmp_path_factory):
    """One app and one page for the module (a page takes seconds to load in software WebGL);
    every test starts from the app's reset, so none sees another's changes."""
    from samen_viz.app.server import SamenApp

    app = SamenApp(port=0, exports=tmp_path_factory.mktemp("exports"))
    assert app.wait_for(1, 120) is not None, app.errors
    ctx = browser.new_context(viewport={"width": 1280, "height": 800}, accept_downloads=True)
    pg = ctx.new_page()
    pg.goto(app.url)
    assert app.wait_until(lambda: bool(app.server.get_clients()), 90), "the page never connected"
    pg.get_by_text("Table 1").first.wait_for(timeout=60_000)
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
    return shared[1]


def test_page_loads_and_the_canvas_draws(page) -> None:
    """The 3-D canvas shows more than a flat background within the first seconds."""
    canvas = page.locator("canvas").first
    spread = 0.0
    for _ in range(60):  # software WebGL: wait for pixels, a screenshot a second at most
        spread = float(np.std(_png_pixels(canvas.screenshot())[..., :3].astype(float)))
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


def test_screenshot_button_downloads_a_png(page, app) -> None:
    """The Screenshot button renders the view, downloads a PNG and saves it under exports/."""
    with page.expect_download(timeout=60_000) as info:
        page.get_by_role("button", name="Screenshot").click()
    data = open(info.value.path(), "rb").read()
    img = _png_pixels(data)
    assert img.shape[:2] == (720, 1280)
    assert np.count_nonzero(img[..., 3]) > 0.01 * img[..., 3].size  # something was drawn
    saved = list(app.exports.glob("screenshot-*.png"))
    assert saved and saved[0].read_bytes() == data


def test_typing_a_goal_key_by_key_plans_what_was_typed(page, app) -> None:
    """Replace the goal's z by typing -0.3 at a person's pace: what passes on the way
    ("5.2, 5.8, -", then z = 0) is neither planned nor refused nor written back over the
    typing; the plan uses -0.3 and the field shows what was typed."""
    field = page.locator("xpath=//*[text()='goal x, y, z [m]']/following::input[1]")
    assert field.input_value() == "5.2, 5.8, -0.55"
    errors_before = len(app.errors)
    field.click()
    field.press("End")
    for _ in range(len("-0.55")):
        field.press("Backspace", delay=50)
    field.press_sequentially("-0.3", delay=150)
    assert app.wait_until(lambda: app.snapshot.case.scenario.goal == (5.2, 5.8, -0.3), 30)
    assert app.settle(30)
    assert field.input_value() == "5.2, 5.8, -0.3"
    assert len(app.errors) == errors_before, app.errors[errors_before:]
