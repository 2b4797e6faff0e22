"""The Shot list in a real browser (issue 21): headless Chromium driven by Playwright, as
test_browser.py — a point added from the page, Table 1 segment by segment, a row picked and
its point made a stop.
"""

from __future__ import annotations

import pytest
from pages import BROWSER_MARKS, open_page

pytestmark = BROWSER_MARKS

_SEGMENTS = """() => Array.from(document.querySelectorAll('td[data-key="segment"]'))
  .map(c => c.textContent)"""
"""The segment column of the page's Table 1, row by row."""

_OVERFLOW = """() => {
  const out = [];
  for (const cell of document.querySelectorAll("td[data-key], th[data-key]")) {
    let sp = cell.parentElement;
    while (sp && !/(auto|scroll)/.test(getComputedStyle(sp).overflowY)) sp = sp.parentElement;
    const right = sp ? sp.getBoundingClientRect().left + sp.clientLeft + sp.clientWidth
                     : window.innerWidth;
    const b = cell.getBoundingClientRect();
    if (b.right > right + 0.5 || b.right > window.innerWidth) out.push(cell.textContent);
  }
  return out;
}"""
"""The cells of the page's tables that reach past their scrolling panel's right edge."""


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    """One app for the module, not animated."""
    from samen_viz.app.server import SamenApp

    app = SamenApp(port=0, exports=tmp_path_factory.mktemp("exports"), animate=False)
    assert app.wait_for(1, 120) is not None, app.errors
    yield app
    app.stop()


def test_a_point_added_in_the_page_makes_table_1_per_segment(browser, app, tmp_path) -> None:
    """At 1280 × 720: the Shot list shows the move's two points; "Add the goal as a point"
    makes the goal a pass (the goal moves on) and Table 1 shows each path's two segments and
    its total, every cell inside the panel; picking row 2 edits that point (its gizmo on it),
    and "stop ⇄ pass" makes it a stop, planned."""
    ctx, page = open_page(browser, app, (1280, 720))
    try:
        page.get_by_role("button", name="1 · start · 5, 6, -0.05").wait_for(timeout=30_000)
        page.get_by_role("button", name="2 · goal · 5.2, 5.8, -0.55").wait_for(timeout=30_000)
        page.get_by_role("button", name="Add the goal as a point").click()
        row = page.get_by_role("button", name="2 · pass · 5.2, 5.8, -0.55")
        row.wait_for(timeout=60_000)
        page.get_by_role("button", name="3 · goal · 5.4, 5.6, -1.05").wait_for(timeout=30_000)
        page.wait_for_function("() => document.body.innerText.includes('2 → 3')", timeout=120_000)
        assert app.settle(120)
        assert app.snapshot.case.scenario.passes == (False, True, False)
        assert page.evaluate(_SEGMENTS) == ["1 → 2", "2 → 3", "total"] * 3
        assert page.evaluate(_OVERFLOW) == []
        page.screenshot(path=str(tmp_path / "shot.png"))
        row.click()
        assert app.wait_until(lambda: app.fields.editing == "point 2", 30)
        assert app.wait_until(lambda: app.scene.active_gizmo == "point", 30)
        page.get_by_role("button", name="stop ⇄ pass").click()
        page.get_by_role("button", name="2 · stop · 5.2, 5.8, -0.55").wait_for(timeout=60_000)
        assert app.settle(120)
        assert app.snapshot.case.scenario.passes == (False, False, False)
        assert app.errors == []
    finally:
        ctx.close()
