"""The app without a browser: a server on port 0 driven by setting GUI values from code."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("viser")

from samen_viz.app.export import decode_png_size, encode_png, export_path
from samen_viz.app.server import SamenApp
from samen_viz.app.worker import LatestWorker


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    a = SamenApp(port=0, exports=tmp_path_factory.mktemp("exports"), animate=False)
    assert a.wait_for(1, 120) is not None, a.errors
    yield a
    a.stop()


def _settle(app: SamenApp) -> None:
    assert app.worker.wait_idle(120)


def test_first_plan_fills_tables_and_scene(app: SamenApp) -> None:
    """Table 1, Table 2 and the Theorem 2 verdict are shown; the paths are drawn."""
    assert "Table 1" in app.panel.table1.content and "optimal" in app.panel.table1.content
    assert "Table 2" in app.panel.table2.content and "PID" in app.panel.table2.content
    assert "Theorem 2" in app.panel.theorem2.content
    snap = app.snapshot
    for name, traj in snap.trajectories.items():
        pts = np.asarray(app.scene.paths[name].points)
        np.testing.assert_allclose(pts[0, 0], traj.p[0], atol=1e-9)
        np.testing.assert_allclose(pts[-1, 1], traj.p[-1], atol=1e-9)
    assert app.port > 0 and app.url.startswith("http://127.0.0.1:")


def test_moving_eps_replans_and_updates_table_1(app: SamenApp) -> None:
    """Setting ε re-plans: a new snapshot for ε = 0.2 with its own optimal time."""
    before = app.snapshot
    app.panel.eps.value = 0.2
    _settle(app)
    snap = app.snapshot
    assert snap.generation > before.generation
    assert snap.settings.scenario.eps == 0.2 and "ε = 0.2" in app.panel.table1.content
    assert snap.plan.optimal.time > before.plan.optimal.time  # t_f grows with ε
    assert f"{snap.plan.optimal.time:.4f}" in app.panel.table1.content


def test_rapid_updates_end_with_the_last_value_and_few_solves(app: SamenApp) -> None:
    """50 quick slider moves: the last value is shown, and far fewer than 50 solves ran."""
    _settle(app)
    computed = app.worker.computed
    values = np.round(np.linspace(0.05, 0.3, 50), 3)
    for v in values:
        app.panel.eps.value = float(v)
    _settle(app)
    assert app.snapshot.settings.scenario.eps == values[-1]
    assert app.worker.computed - computed < 10


def test_bad_goal_notifies_and_keeps_the_last_good_result(app: SamenApp) -> None:
    """A goal above the anchor plane is refused; the last result and inputs stay."""
    _settle(app)
    good = app.snapshot
    app.panel.goal.value = (5.0, 6.0, 0.5)
    _settle(app)
    assert app.snapshot is good
    assert "goal z = 0.5 m is at or above the anchor plane" in app.errors[-1]
    assert tuple(app.panel.goal.value) == tuple(good.settings.scenario.goal)
    assert "refused:" in app.panel.status.content


def test_goal_above_start_plans_the_rest_and_says_why(app: SamenApp, monkeypatch) -> None:
    """No brachistochrone upwards: the optimal path and the line are still planned and shown,
    and a notification names the reason."""
    _settle(app)
    said = []
    monkeypatch.setattr(app, "notify", lambda title, body, color=None: said.append(body))
    app.panel.goal.value = (5.0, 6.5, -0.03)
    _settle(app)
    snap = app.snapshot
    assert snap.settings.scenario.goal == (5.0, 6.5, -0.03)
    assert not snap.plan.paths["brachistochrone"].available and snap.plan.optimal is not None
    assert any("above the start" in s for s in said)
    assert app.scene.paths["brachistochrone"].visible is False
    app.panel.goal.value = (5.2, 5.8, -0.55)
    _settle(app)


def test_gizmo_drag_moves_the_goal(app: SamenApp) -> None:
    """Dropping the goal gizmo somewhere new re-plans to that goal."""
    _settle(app)
    app._on_marker("goal", np.array([5.3, 5.7, -0.6]), True)
    _settle(app)
    assert app.snapshot.settings.scenario.goal == (5.3, 5.7, -0.6)
    np.testing.assert_allclose(app.snapshot.plan.optimal.trajectory.p[-1], (5.3, 5.7, -0.6))


def test_gains_only_retrack_without_replanning(app: SamenApp) -> None:
    """Moving Kp re-runs the tracking only; Table 2 changes, the plans are reused."""
    _settle(app)
    before = app.snapshot
    app.panel.kp.value = 2000.0
    _settle(app)
    snap = app.snapshot
    assert set(snap.compute_ms) == {"track"} and snap.plan is before.plan
    pid_before = before.run("linear", "pid").metrics.mae
    assert snap.run("linear", "pid").metrics.mae > pid_before  # softer gain, larger error


def test_recording_is_a_self_contained_page(app: SamenApp) -> None:
    """The race recording is an HTML page with the scene embedded."""
    html = app.record_html(fps=10.0)
    assert html.lstrip().lower().startswith("<!doctype html") or "<html" in html[:200].lower()
    assert "__VISER_EMBED_DATA__" in html and len(html) > 10_000


def test_results_export_names_and_png_encoding(tmp_path) -> None:
    """Exports get made-up timestamped names under their folder; PNGs decode to their size."""
    p1, p2 = export_path("results", "json", tmp_path), export_path("results", "json", tmp_path)
    assert p1.parent == tmp_path and p1.name.startswith("results-") and p1.suffix == ".json"
    p1.write_text(json.dumps({"x": 1}))
    assert export_path("results", "json", tmp_path) != p1
    assert p2.parent == tmp_path
    img = np.zeros((7, 5, 4), np.uint8)
    assert decode_png_size(encode_png(img)) == (5, 7)
    with pytest.raises(ValueError):
        export_path("../etc", "json", tmp_path)


def test_worker_keeps_only_the_newest_request() -> None:
    """While one request computes, later ones replace each other; the last is computed."""
    import threading
    import time

    seen, gate = [], threading.Event()

    def compute(x: int) -> int:
        if x == 0:
            gate.wait(5)
        return x

    w = LatestWorker(compute, lambda r, res, t: seen.append(res), lambda r, e: None)
    w.submit(0)
    time.sleep(0.1)
    for i in range(1, 20):
        w.submit(i)
    gate.set()
    assert w.wait_idle(10)
    w.stop()
    assert seen == [0, 19]
