"""The endpoint sliders in a real browser: headless Chromium (Debian's package) driven by
Playwright, on pages of 1280 × 720 and 1920 × 1080.

Skipped, with the reason, where Chromium or the playwright package is missing.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from pages import BROWSER_MARKS, WINDOWS, open_page

sync_api = pytest.importorskip("playwright.sync_api", reason="the playwright package is missing")
pytestmark = BROWSER_MARKS

GOAL = (5.2, 5.8, -0.55)
"""The paper preset's goal [m]."""


@pytest.fixture(scope="module", params=WINDOWS, ids=lambda w: f"{w[0]}x{w[1]}")
def shared(browser, tmp_path_factory, request):
    """One app (the refusal's quiet time short) and one page for the module; every test
    starts from the app's reset."""
    from samen_viz.app.server import SamenApp

    app = SamenApp(port=0, exports=tmp_path_factory.mktemp("exports"), animate=False, quiet_s=0.2)
    assert app.wait_for(1, 120) is not None, app.errors
    ctx, pg = open_page(browser, app, request.param)
    yield app, pg
    ctx.close()
    app.stop()


@pytest.fixture
def app(shared):
    app, _ = shared
    app.reset()
    assert app.settle(60)
    assert app.form.value("goal") == GOAL
    return app


@pytest.fixture
def page(shared, app):
    return shared[1]


def _goal_z_slider(page):
    """The thumb of the slider labelled "goal z [m]"."""
    sliders = page.get_by_role("slider")
    thumb = sliders.and_(
        page.locator("xpath=//*[text()='goal z [m]']/following::*[@role='slider'][1]")
    )
    thumb.wait_for(timeout=10_000)
    return thumb


def _value_now(thumb) -> float:
    return float(thumb.get_attribute("aria-valuenow"))


def _goal_field(page):
    return page.locator("xpath=//*[text()='goal x, y, z [m]']/following::input[1]")


def test_a_goal_z_slider_swept_with_the_keyboard_plans_each_step_it_rests_on(
    page, app, capsys
) -> None:
    """Arrow keys on the goal-z slider, three steps down and two up: each step is 1 mm, and
    once it rests the app publishes a plan whose goal is the slider's value, which the
    typed field in the page and the goal's gizmo show too."""
    thumb = _goal_z_slider(page)
    assert _value_now(thumb) == GOAL[2]
    errors = len(app.errors)
    thumb.focus()
    z = GOAL[2]
    took = []
    for key in ("ArrowDown",) * 3 + ("ArrowUp",) * 2:
        z = round(z + (0.001 if key == "ArrowUp" else -0.001), 3)
        t0 = time.perf_counter()
        thumb.press(key)
        page.wait_for_function(
            "([el, z]) => Number(el.getAttribute('aria-valuenow')) === z",
            arg=[thumb.element_handle(), z],
            timeout=10_000,
        )
        goal = (GOAL[0], GOAL[1], z)
        assert app.wait_until(lambda goal=goal: app.snapshot.case.scenario.goal == goal, 60), (
            goal,
            app.errors[-3:],
        )
        assert app.settle(60)
        took.append(time.perf_counter() - t0)
        snap = app.snapshot
        assert snap.plan.scenario.goal == goal == (GOAL[0], GOAL[1], _value_now(thumb))
        np.testing.assert_allclose(snap.trajectories["optimal"].p[-1], goal, atol=1e-6)
        assert app.panel.goal.value == f"5.2, 5.8, {z!r}"
        # the page shows it once the field's update has come (waited for, not assumed)
        sync_api.expect(_goal_field(page)).to_have_value(f"5.2, 5.8, {z!r}", timeout=30_000)
        np.testing.assert_allclose(app.scene.gizmos["goal"].position, goal)
    assert app.errors[errors:] == []
    with capsys.disabled():
        steps = ", ".join(f"{1e3 * t:.0f}" for t in took)
        print(f"\n[browser] goal z swept 5 × 1 mm, each planned and published after {steps} ms")


def test_a_goal_z_the_robot_cannot_reach_springs_back_with_the_reason(page, app) -> None:
    """End on the goal-z slider (z = -0.001 m: the cables too flat to hold the camera):
    nothing is planned, the reason shows beside the goal's field, and the slider comes back
    to the planned z."""
    thumb = _goal_z_slider(page)
    thumb.focus()
    generation = app.snapshot.generation
    thumb.press("End")
    page.get_by_text("is out of reach").first.wait_for(timeout=10_000)
    page.wait_for_function(
        "([el, z]) => Number(el.getAttribute('aria-valuenow')) === z",
        arg=[thumb.element_handle(), GOAL[2]],
        timeout=10_000,
    )
    assert app.settle(30)
    assert app.snapshot.generation == generation and app.form.value("goal") == GOAL
    assert _goal_field(page).input_value() == "5.2, 5.8, -0.55"
    assert "goal (5.2, 5.8, -0.001) m is out of reach" in app.errors[-1]
    assert app.panel.notes["goal"].visible
