"""The app without a browser: a server on port 0 driven by setting GUI values from code, or
by raw websocket clients speaking viser's protocol."""

from __future__ import annotations

import contextlib
import threading

import numpy as np
import pytest

pytest.importorskip("viser")

import samen_viz.app.notices as notices
import samen_viz.app.warmup as warmup
from samen_viz.app.export import ExportBudget
from samen_viz.app.server import SamenApp
from samen_viz.config import preset
from samen_viz.study.case import Case


@pytest.fixture
def app(running: SamenApp, tmp_path):
    """The module's app as a fresh one is: reset to its first case, no refusals remembered,
    an export folder and budget of the test's own (starting an app per test costs a second)."""
    if running.base != Case():  # a test switched the case: back to the first
        assert running.set_case(Case())
    running.reset()
    assert running.settle(120)
    running.errors.clear()
    running.exports = tmp_path / "exports"
    running.exporter.budget = ExportBudget()
    return running


@pytest.fixture
def notes(monkeypatch) -> list[tuple[str, str]]:
    """Every notification the app sends, as (title, body)."""
    said: list[tuple[str, str]] = []

    def record(client, title, body, color=None, auto_close=8.0):
        said.append((title, body))

    monkeypatch.setattr(notices, "notify", record)
    return said


def _settle(app: SamenApp) -> None:
    assert app.settle(120)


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
    assert app.origin_checked


def test_moving_eps_replans_and_updates_table_1(app: SamenApp) -> None:
    """Setting ε re-plans: a new snapshot for ε = 0.2 with its own optimal time."""
    before = app.snapshot
    app.panel.eps.value = 0.2
    _settle(app)
    snap = app.snapshot
    assert snap.generation > before.generation
    assert snap.case.scenario.eps == 0.2 and "ε = 0.2" in app.panel.table1.content
    assert snap.plan.optimal.time > before.plan.optimal.time  # t_f grows with ε
    assert f"{snap.plan.optimal.time:.4f}" in app.panel.table1.content


def test_rapid_updates_end_with_the_last_value_and_few_solves(app: SamenApp) -> None:
    """50 quick slider moves: the last value is shown, and far fewer than 50 solves ran."""
    computed = app.worker.computed
    values = np.round(np.linspace(0.05, 0.3, 50), 3)
    for v in values:
        app.panel.eps.value = float(v)
    _settle(app)
    assert app.snapshot.case.scenario.eps == values[-1]
    assert app.worker.computed - computed < 10


def test_an_invalid_goal_stays_as_typed_with_the_limit_beside_it(app: SamenApp, notes) -> None:
    """ε accepted, then a goal above the anchor plane: the goal field keeps what was typed,
    the limit shows beside it (and in a notification), ε keeps its accepted value, nothing
    re-plans; "Put back the planned value" writes the accepted goal back."""
    app.panel.eps.value = 0.1
    _settle(app)
    good = app.snapshot
    app.panel.goal.value = "5, 6, 0.5"
    _settle(app)
    assert app.snapshot is good
    assert "goal z must be from -3 to -0.001 m, got 0.5 m" in app.errors[-1]
    assert app.panel.goal.value == "5, 6, 0.5"
    assert "got 0.5 m" in app.panel.notes["goal"].content and app.panel.notes["goal"].visible
    assert app.panel.put_back["goal"].visible
    assert app.panel.eps.value == 0.1 and app.form.value("eps") == 0.1
    assert any("goal z must be" in body for _, body in notes) or not app.server.get_clients()
    assert "refused:" in app.panel.status.content
    app.put_back("goal")
    _settle(app)
    assert app.panel.goal.value == "5.2, 5.8, -0.55" and not app.panel.notes["goal"].visible


def test_a_goal_out_of_reach_is_refused_with_the_reason(app: SamenApp) -> None:
    """Inside the frame but where the robot cannot hang: the workspace check's message,
    beside the field, which keeps the text."""
    app.panel.goal.value = "0.05, 0.05, -2.9"
    _settle(app)
    assert "is out of reach" in app.errors[-1]
    assert "is out of reach" in app.panel.notes["goal"].content
    assert app.panel.goal.value == "0.05, 0.05, -2.9" and app.form.value("goal") == (
        5.2,
        5.8,
        -0.55,
    )


def test_typing_through_an_invalid_prefix_plans_what_was_typed(app: SamenApp) -> None:
    """Typing -0.3 passes through "5.2, 5.8, -" (not a number yet) and "-0" (z = 0, out of the
    workspace): -0.3 is planned, the field shows what was typed and no refusal stays beside
    it, whatever the pauses between the keys (the desk's own test varies them)."""
    for text in ("5.2, 5.8, ", "5.2, 5.8, -", "5.2, 5.8, -0", "5.2, 5.8, -0.", "5.2, 5.8, -0.3"):
        app.panel.goal.value = text
    _settle(app)
    assert app.snapshot.case.scenario.goal == (5.2, 5.8, -0.3)
    assert app.panel.goal.value == "5.2, 5.8, -0.3" and not app.panel.notes["goal"].visible


def test_goal_above_start_plans_the_rest_and_says_why(app: SamenApp, monkeypatch) -> None:
    """No brachistochrone upwards: the optimal path and the line are still planned and shown,
    and a notification names the reason."""
    said: list[str] = []
    monkeypatch.setattr(app, "notify", lambda title, body, color=None: said.append(body))
    app.panel.goal.value = "5, 6.5, -0.03"
    _settle(app)
    snap = app.snapshot
    assert snap.case.scenario.goal == (5.0, 6.5, -0.03)
    assert not snap.plan.paths["brachistochrone"].available and snap.plan.optimal is not None
    assert any("above the start" in s for s in said)
    assert app.scene.paths["brachistochrone"].visible is False


def test_gizmo_drag_moves_the_goal(app: SamenApp) -> None:
    """Dropping the goal gizmo somewhere new re-plans to that goal (rounded to 1 mm)."""
    app.fields.on_marker("goal", np.array([5.3004, 5.7, -0.6]), True)
    _settle(app)
    assert app.snapshot.case.scenario.goal == (5.3, 5.7, -0.6)
    np.testing.assert_allclose(app.snapshot.plan.optimal.trajectory.p[-1], (5.3, 5.7, -0.6))


def test_gains_only_retrack_without_replanning(app: SamenApp) -> None:
    """Moving Kp re-runs the tracking only; Table 2 changes, the plans are reused."""
    before = app.snapshot
    app.panel.kp.value = 2000.0
    _settle(app)
    snap = app.snapshot
    assert set(snap.compute_ms) == {"track"} and snap.plan is before.plan
    assert snap.run("linear", "pid").metrics.mae > before.run("linear", "pid").metrics.mae


@pytest.mark.parametrize("value", [float("nan"), float("inf")])
def test_a_gain_no_slider_can_send_is_put_back_at_once(app: SamenApp, value: float) -> None:
    """What only a crafted client can send — NaN, inf — is refused and the slider put back
    at once (nothing is being edited); the plan is not touched."""
    good = app.snapshot
    app.panel.kp.value = value
    _settle(app)
    assert app.snapshot is good and app.panel.kp.value == good.case.pid.kp
    assert "kp must be a finite number" in app.errors[-1]


@pytest.mark.parametrize("value", [1e9, -5.0])
def test_a_gain_beyond_the_slider_is_refused_beside_it(app: SamenApp, value: float) -> None:
    """A number beyond the slider's range: refused with the range beside the slider, the
    plan untouched, the accepted gain kept in the form."""
    good = app.snapshot
    app.panel.kp.value = value
    _settle(app)
    assert app.snapshot is good and app.form.value("kp") == good.case.pid.kp
    assert "kp must be from 0 to 30000 N/m" in app.errors[-1]
    assert "kp must be from 0 to 30000 N/m" in app.panel.notes["kp"].content


def test_a_non_finite_time_does_not_stop_the_race(app: SamenApp) -> None:
    """A NaN scrubber value is put back; the race time stays a number."""
    app.panel.time.value = float("nan")
    assert np.isfinite(app.race.t) and np.isfinite(app.panel.time.value)
    app.panel.time.value = 0.1
    assert app.race.t == pytest.approx(0.1)


def test_screenshot_sizes_are_checked_on_the_server(app: SamenApp, notes) -> None:
    """20000 px (the field allows 4096) or NaN: refused before anything is rendered."""

    class Client:
        def get_render(self, **kwargs):
            raise AssertionError("rendered a refused size")

    app.panel.shot_size.value = "custom"
    for width in (20000.0, float("nan"), 100.5):
        app.panel.shot_width.value = width
        app.exporter.screenshot(Client())
    assert [t for t, _ in notes] == ["Screenshot refused"] * 3
    assert "width must be from 64 to 4096 px, got 20000 px" in notes[0][1]


def test_exports_are_rate_limited_and_name_their_absolute_path(app: SamenApp, notes) -> None:
    """Two JSON exports in a row: the first is saved (its notification gives the absolute
    path), the second refused until the interval has passed; the saved one reads back as the
    case shown (a scenario file)."""
    sent = []

    class Client:
        def send_file_download(self, name, data, save_immediately=False):
            sent.append(name)

    app.exporter.results(Client())
    app.exporter.results(Client())
    saved = list(app.exports.glob("results-*.json"))
    assert len(saved) == 1 and sent == [saved[0].name]
    assert notes[0][1] == str(saved[0].resolve())
    assert notes[1][0] == "Export refused" and "one export every 2 s" in notes[1][1]
    # the Results JSON alone reproduces its numbers: its scenario block is the whole case
    from samen_viz.scenario_file import load_case

    assert load_case(saved[0]) == app.snapshot.case


def test_the_cable_commands_are_the_followed_paths_as_planned(app: SamenApp, notes) -> None:
    """The Cable commands (CSV) button sends and saves ``cables-<time>.csv``: the winch
    commands of the followed path, its lengths the distances from that path's planned
    positions to the anchors, one row per 1 ms sample."""
    import csv

    from samen_viz.winch import CSV_COLUMNS

    sent: list[tuple[str, bytes]] = []

    class Client:
        def send_file_download(self, name, data, save_immediately=False):
            sent.append((name, data))

    app.panel.path.value = "linear"
    try:
        app.exporter.cables(Client())
    finally:
        app.panel.path.value = "optimal"
    saved = list(app.exports.glob("cables-*.csv"))
    assert len(saved) == 1 and [name for name, _ in sent] == [saved[0].name]
    assert saved[0].read_bytes() == sent[0][1] and notes[0][1] == str(saved[0].resolve())
    rows = list(csv.reader(saved[0].read_text().splitlines()))
    assert tuple(rows[0]) == CSV_COLUMNS
    table = np.array(rows[1:], dtype=float)
    snap = app.snapshot
    assert snap is not None
    traj = snap.plan.paths["linear"].trajectory
    anchors = np.array(snap.plan.scenario.robot.anchors)
    lengths = np.linalg.norm(traj.p[:, None, :] - anchors[None], axis=2)
    np.testing.assert_allclose(table[:, 0], traj.t, rtol=1e-12, atol=0)
    np.testing.assert_allclose(table[:, 1:5], lengths, rtol=1e-12)


def test_recording_is_a_self_contained_page_seen_from_the_given_camera(app: SamenApp) -> None:
    """The race recording is an HTML page with the scene embedded; it starts from the camera
    it was given (the default view without one) and carries the legend with the paths'
    times."""
    from embedded import starting_camera

    from samen_viz.app.view import View

    html = app.record_html(fps=10.0)
    assert html.lstrip().lower().startswith("<!doctype html") or "<html" in html[:200].lower()
    assert "__VISER_EMBED_DATA__" in html and len(html) > 10_000
    default = app.cameras.motion_view(app.snapshot, 1280, 720)
    cam = starting_camera(html)
    assert np.allclose(cam["eye"], default.eye) and np.allclose(cam["target"], default.target)

    view = View((1.0, 2.0, 0.5), (5.0, 6.0, -0.3), 0.7)
    cam = starting_camera(app.record_html(fps=10.0, view=view))
    assert np.allclose(cam["eye"], view.eye) and np.allclose(cam["target"], view.target)
    assert cam["fov"] == pytest.approx(0.7)
    optimal = app.snapshot.plan.paths["optimal"]
    assert 'id="samen-legend"' in html and f"optimal: {optimal.time:.3f} s" in html


def test_two_clients_keep_every_accepted_change(app: SamenApp, notes) -> None:
    """Two browsers (raw websocket clients) interleave accepted and refused changes: the
    plan has the last accepted value of each field; a field whose last value was refused
    keeps it, with the reason beside it; NaN (which no slider sends) is put back."""
    from rawclient import RawClient, wait_for, wait_for_clients

    a, b = RawClient(app.port), RawClient(app.port)
    try:
        wait_for_clients(app.server, 2)
        p = app.panel
        steps = [
            (a, p.eps, 0.3),  # accepted
            (b, p.goal, "11, 5.8, -0.55"),  # refused: outside the frame
            (a, p.kp, 5000.0),  # accepted
            (b, p.goal, "5.3, 5.7, -0.6"),  # accepted
            (a, p.eps, float("nan")),  # refused
            (b, p.goal, "0.05, 0.05, -2.9"),  # refused: out of reach
            (a, p.k, 9000.0),  # refused: beyond the slider
            (b, p.wind, 4.0),  # accepted
        ]
        for client, handle, value in steps:
            arrived = app.field_updates
            client.set(handle, value)
            assert wait_for(lambda arrived=arrived: app.field_updates > arrived, 10)
            assert app.settle(60)
        # and a burst without waiting in between, on different fields
        arrived = app.field_updates
        a.set(p.kd, 300.0)
        b.set(p.mass_error, 0.2)
        a.set(p.phi, 0.0)  # refused: below the slider
        assert wait_for(lambda: app.field_updates >= arrived + 3, 10)
        assert app.settle(60)
    finally:
        a.close()
        b.close()
    expected = {"eps": 0.3, "kp": 5000.0, "goal": (5.3, 5.7, -0.6), "wind": 4.0, "kd": 300.0}
    expected |= {"mass_error": 0.2, "k": 150.0, "phi": 0.04}
    typed = {"goal": "0.05, 0.05, -2.9", "k": 9000.0, "phi": 0.0}  # refused, kept as typed
    for name, value in expected.items():
        assert app.form.value(name) == value, name
        assert app.panel.fields[name].value == typed.get(name, value), name
        assert app.panel.notes[name].visible == (name in typed), name
    s = app.snapshot.case
    assert (s.scenario.eps, s.scenario.goal) == (0.3, (5.3, 5.7, -0.6))
    assert (s.pid.kp, s.pid.kd, s.plant.wind[0]) == (5000.0, 300.0, 4.0)
    assert (s.plant.mass_error, s.smc.k, s.smc.phi) == (0.2, 150.0, 0.04)
    assert len(app.errors) == 5


def test_reset_puts_every_field_back_and_replans(app: SamenApp) -> None:
    """After changes to several fields, Reset shows and plans the first case again."""
    first = app.snapshot.case
    app.panel.eps.value = 0.3
    app.panel.kp.value = 4000.0
    app.panel.goal.value = "5.3, 5.7, -0.6"
    _settle(app)
    app.reset()
    _settle(app)
    assert app.snapshot.case == first
    assert app.panel.goal.value == "5.2, 5.8, -0.55" and app.panel.kp.value == first.pid.kp


def test_each_change_is_applied_with_its_own_value_in_order(app: SamenApp) -> None:
    """A sends kp = 1001 and B at once NaN: each message is applied with the value it carried,
    in order — A's 1001 is accepted, B's NaN refused and put back to 1001 (a callback that
    read the field later saw NaN twice and lost 1001)."""
    from rawclient import RawClient, wait_for, wait_for_clients

    a, b = RawClient(app.port), RawClient(app.port)
    try:
        wait_for_clients(app.server, 2)
        for trial in range(5):
            kp = 1001.0 + trial
            arrived = app.field_updates
            a.set(app.panel.kp, kp)
            b.set(app.panel.kp, float("nan"))
            assert wait_for(lambda arrived=arrived: app.field_updates >= arrived + 2, 10)
            assert app.settle(60)
            assert app.form.value("kp") == kp and app.panel.kp.value == kp, trial
            assert app.snapshot.case.pid.kp == kp
    finally:
        a.close()
        b.close()


@contextlib.contextmanager
def _viewed(app: SamenApp):
    """A raw client connected and given the app's view: yields (client, its id, its handle)."""
    from rawclient import RawClient, wait_for, wait_for_clients

    c = RawClient(app.port)
    try:
        wait_for_clients(app.server, 1)
        (cid, handle), *_ = app.server.get_clients().items()
        assert wait_for(lambda: app.view_of(cid) is not None, 10)
        yield c, cid, handle
    finally:
        c.close()


def test_the_view_is_framed_for_the_canvas_the_browser_has(app: SamenApp) -> None:
    """A browser whose canvas is not 1280 × 720 (a narrow window between the panels) gets the
    motion framed for its own canvas once it reports it, and again after a resize — the move
    inside the picture — but not once its user has moved the camera."""
    from rawclient import wait_for

    from samen_viz.app.view import project

    with _viewed(app) as (c, cid, handle):
        paths = np.vstack([t.p for t in app.snapshot.trajectories.values() if t is not None])
        for w, h in ((680, 950), (1600, 600)):
            wide = app.view_of(cid)
            c.camera(wide.eye, wide.target, width=w, height=h)
            assert wait_for(
                lambda w=w, h=h: app.view_of(cid) == app.cameras.motion_view(app.snapshot, w, h), 10
            )
            px = project(paths, app.view_of(cid), w, h)
            assert (px[:, 0] > 0).all() and (px[:, 0] < w).all()
            assert (px[:, 1] > 0).all() and (px[:, 1] < h).all()
        narrow = app.view_of(cid)
        assert (
            project(paths, app.cameras.motion_view(app.snapshot, 1280, 720), 680, 950)[:, 0].min()
            < 0
        )
        c.camera(narrow.eye, narrow.target, width=1600, height=600)  # the view arrived
        orbited = np.add(narrow.eye, (0.3, -0.2, 0.1))
        c.camera(orbited, narrow.target, width=1600, height=600)  # the user orbits
        assert wait_for(lambda: app.camera_moved(cid), 10)
        c.camera(orbited, narrow.target, width=900, height=700)  # then resizes the window
        assert wait_for(lambda: np.allclose(handle.camera.image_width, 900), 10)
        assert app.view_of(cid) == narrow  # the user's view stays


def test_a_view_still_being_made_when_the_user_orbits_is_dropped(app: SamenApp, monkeypatch):
    """Framing takes seconds on a busy machine: a re-frame for a resized canvas that is still
    being made when the user orbits is dropped, not put over the user's view (in CI such a
    late re-frame undid an orbit)."""
    from rawclient import wait_for

    with _viewed(app) as (c, cid, _handle):
        first = app.view_of(cid)
        c.camera(first.eye, first.target)  # the view arrived
        started, release, made = threading.Event(), threading.Event(), threading.Event()
        real_view, applied = app.cameras.motion_view, []

        def slow_view(snap, width, height):
            started.set()
            release.wait(10)
            try:
                return real_view(snap, width, height)
            finally:
                made.set()

        monkeypatch.setattr(app.cameras, "motion_view", slow_view)
        monkeypatch.setattr(app.cameras, "apply_view", lambda client, view: applied.append(view))
        c.camera(first.eye, first.target, width=680, height=950)  # a resize: a re-frame starts
        assert started.wait(10)
        orbited = np.add(first.eye, (0.3, -0.2, 0.1))
        c.camera(orbited, first.target, width=680, height=950)  # the user orbits meanwhile
        assert wait_for(lambda: app.camera_moved(cid), 10)
        release.set()
        assert made.wait(10)
        assert not wait_for(lambda: bool(applied), 1.0), "a late re-frame undid the orbit"
        assert app.view_of(cid) == first and app.camera_moved(cid)


def test_a_new_move_is_framed_unless_the_user_moved_the_camera(app: SamenApp, notes) -> None:
    """A browser gets the motion's view when it connects and on every new move; a pose it
    sent before the view arrived is not taken as its user's; once its user has moved the
    camera, a new move keeps the view and says so, and "Frame the motion" frames it."""
    from rawclient import FIRST_LOOK_AT, FIRST_POSITION, wait_for

    with _viewed(app) as (c, cid, handle):
        first = app.view_of(cid)
        assert first == app.cameras.motion_view(app.snapshot, 1280, 720)

        def report(position, look_at) -> None:
            c.camera(position, look_at)
            assert wait_for(lambda: np.allclose(handle.camera.position, position), 10)

        report(FIRST_POSITION, FIRST_LOOK_AT)  # sent before the view came: not moves
        report((3.0, 3.0, 3.0), (0.0, 0.0, 0.0))  # (a page's default camera on its way)
        report(first.eye, first.target)  # the view, as the browser shows it
        assert not app.camera_moved(cid)

        app.panel.goal.value = "5.3, 5.7, -0.6"
        _settle(app)
        second = app.view_of(cid)
        assert second == app.cameras.motion_view(app.snapshot, 1280, 720) and second != first
        assert not [n for n in notes if n[0] == "The move changed"]

        report(second.eye, second.target)
        orbited = np.add(second.eye, (0.3, -0.2, 0.1))
        report(orbited, second.target)  # the user orbits
        assert wait_for(lambda: app.camera_moved(cid), 10)
        app.panel.goal.value = "5.1, 5.9, -0.7"
        _settle(app)
        assert app.view_of(cid) == second  # the user's view is kept …
        assert [n for n in notes if n[0] == "The move changed"]  # … and the new one offered

        c.set(app.panel.frame_motion, True)  # the browser presses "Frame the motion"
        assert wait_for(lambda: app.view_of(cid) != second, 10)
        third = app.view_of(cid)
        assert third == app.cameras.motion_view(app.snapshot, 1280, 720) and third != second
        assert not app.camera_moved(cid)


def test_charts_send_a_few_hundred_samples_and_only_when_they_change(app: SamenApp) -> None:
    """The time charts get at most PLOT_POINTS samples of the followed runs (their values at
    those times, the peak kept to within a sample's change), and a refresh that changes
    nothing — a paused race — sends nothing."""
    from samen_viz.app.results import PLOT_POINTS

    snap = app.snapshot
    path, _ = app.panel.followed
    pid, smc = snap.run(path, "pid"), snap.run(path, "smc")
    app.panel.refresh_plots(snap, 0.1)
    t, e_pid, e_smc, mark = app.panel.error_plot.data
    assert len(pid.t) > PLOT_POINTS >= len(t) > PLOT_POINTS // 2
    idx = np.searchsorted(pid.t, t)
    np.testing.assert_array_equal(pid.t[idx], t)
    np.testing.assert_array_equal(e_pid, 1e3 * pid.error[idx])
    np.testing.assert_array_equal(e_smc, 1e3 * smc.error[idx])
    step = np.max(np.abs(np.diff(1e3 * pid.error)))
    assert np.max(e_pid) >= 1e3 * np.max(pid.error) - step
    assert mark.sum() == 1.0 and abs(t[np.argmax(mark)] - 0.1) <= np.max(np.diff(t))
    sent = app.panel.error_plot.data
    app.panel.refresh_plots(snap, 0.1)  # the same time: nothing to send
    assert app.panel.error_plot.data is sent
    app.panel.refresh_plots(snap, 0.2)
    assert app.panel.error_plot.data is not sent


def test_the_planner_is_compiled_after_the_first_result_off_the_worker(monkeypatch) -> None:
    """With compile_nlp (as ``samen-viz serve`` runs) the planner's derivatives are compiled
    once the first result is out, on a thread of its own — not the worker's, which serves
    changes meanwhile — and the app says how it went; a compile that fails leaves the VM."""
    from samen_viz.planning.transcription import PointMassOCP

    calls, gate = [], threading.Event()

    def compile_derivatives(ocp, flags=("-O1",)):
        calls.append((ocp.nodes, threading.current_thread().name))
        gate.wait(10)
        raise RuntimeError("cc: out of memory")

    monkeypatch.setattr(PointMassOCP, "compile_derivatives", compile_derivatives)
    monkeypatch.setattr(warmup, "COMPILE_AFTER_S", 0.2)
    app = SamenApp(port=0, animate=False, compile_nlp=True)
    try:
        first = app.wait_for(1, 120)
        assert first is not None
        from rawclient import wait_for

        assert wait_for(lambda: bool(calls), 10)
        assert calls[0] == (first.case.scenario.nodes, "samen-compile")
        app.panel.eps.value = 0.07  # the worker is not held up by the compile
        assert app.settle(60) and app.snapshot.case.scenario.eps == 0.07
        assert not app.compiled.is_set()
        gate.set()
        assert app.compiled.wait(10)
        assert "not compiled" in app.compile_note and "out of memory" in app.compile_note
    finally:
        gate.set()
        app.stop()


def test_a_change_that_fails_after_its_plan_puts_the_last_table_1_back(app, monkeypatch) -> None:
    """The plan stage shows a change's Table 1 before its tracking; when the tracking then
    fails, the refusal puts the last good Table 1 back and the form's ε (the page never keeps
    numbers of a case it does not show); the slider keeps 0.29 with the reason beside it."""
    import samen_viz.app.engine as engine_module
    from samen_viz.errors import SolverError

    real = engine_module.track_case

    def track(case, plan):
        if case.scenario.eps == 0.29:
            raise SolverError("the plant left the workspace")
        return real(case, plan)

    shown = []
    real_show = app.panel.show_plan
    monkeypatch.setattr(engine_module, "track_case", track)
    monkeypatch.setattr(
        app.panel, "show_plan", lambda c, p: (shown.append(c.scenario.eps), real_show(c, p))
    )
    app.panel.eps.value = 0.29  # a case this module's app has not computed (none is remembered)
    assert app.settle(60)
    assert 0.29 in shown  # the plan stage showed it …
    assert "ε = 0.05" in app.panel.table1.content  # … and the refusal put the last one back
    assert app.form.value("eps") == 0.05 and any("left the workspace" in e for e in app.errors)
    assert "not planned: the plant left the workspace" in app.panel.notes["eps"].content
    app.errors.clear()


def test_an_atlas_point_picked_becomes_the_move_planned(app: SamenApp, tiny_atlas) -> None:
    """The Atlas tab shows the atlas's six points; picking one plans its start and goal (the
    straight line's robot time is the atlas row's: it depends on neither ε nor the nodes);
    another colour column recolours the points."""
    from samen_viz.atlas.store import load_atlas
    from samen_viz.present import ATLAS_METRICS

    atlas = load_atlas(tiny_atlas)
    app.atlas.show(atlas)
    try:
        balls, dots, faded = app.atlas._points, app.atlas._vivid, app.atlas._faded
        assert balls is not None and len(balls.batched_positions) == 6
        assert dots is not None and faded is not None
        assert len(dots.points) == 6 and len(faded.points) == 0  # far from the move
        pid = ATLAS_METRICS["pid_mae"]
        assert pid.label not in app.atlas.colorbar.content
        before = np.array(dots.colors)
        app.atlas.metric.value = pid.label  # unlike the saving, not two values only here
        assert pid.label in app.atlas.colorbar.content
        dots = app.atlas._vivid  # made again
        assert not np.array_equal(np.array(dots.colors), before)
        goal = tuple(float(atlas.column(f"goal_{a}_m")[2]) for a in "xyz")
        app.atlas.pick_index(2)
        assert app.wait_until(
            lambda: app.snapshot is not None and app.snapshot.case.scenario.goal == goal, 60
        )
        _settle(app)
        linear = app.snapshot.plan.paths["linear"].time
        assert linear == pytest.approx(float(atlas.column("linear_time_s")[2]), rel=1e-9)
        assert app.form.value("goal") == goal
    finally:
        app.atlas.metric.value = next(iter(ATLAS_METRICS.values())).label
        app.atlas.show(None)
    assert app.atlas._points is None and app.atlas._vivid is None


def test_an_atlas_move_the_app_cannot_plan_is_refused_whole(app: SamenApp) -> None:
    """Start and goal are checked together: a pair closer than 1 mm changes neither."""
    start, goal = app.form.value("start"), app.form.value("goal")
    assert not app.set_move((5.0, 6.0, -1.0), (5.0, 6.0, -1.0004))
    assert (app.form.value("start"), app.form.value("goal")) == (start, goal)
    assert "at least 0.001 m apart" in app.errors[-1]
    app.errors.clear()


def test_the_atlas_tab_computes_a_coarse_atlas_and_shows_it(app: SamenApp, monkeypatch) -> None:
    """Compute: a Dask worker of its own computes the grid with the app's case into
    exports/atlases/ under a name the app makes, the progress moves to the end, and the tab
    shows the new atlas (two goals here; the tab offers 48 and more)."""
    import samen_viz.app.atlas_coarse as atlas_coarse
    import samen_viz.app.atlas_view as atlas_view

    monkeypatch.setattr(atlas_coarse, "COARSE_GRIDS", {"1 × 1 × 2": (1, 1, 2)})
    view, coarse = app.atlas, app.atlas.coarse
    monkeypatch.setattr(view, "_root", app.exports / atlas_view.ATLAS_DIR)
    seen: list[float] = []
    real = coarse.progress

    class Spy:
        def __setattr__(self, name, value):
            if name == "value":
                seen.append(value)
            setattr(real, name, value)

    monkeypatch.setattr(coarse, "progress", Spy())
    coarse.grid.value = "1 × 1 × 2"
    coarse._on_compute(type("Event", (), {"client": None})())
    try:
        coarse._computing.join(timeout=120)
        assert not coarse._computing.is_alive()
        out = coarse.computed
        assert out is not None and out.parent == app.exports / atlas_view.ATLAS_DIR
        assert out.name.startswith("coarse-1x1x2-")
        assert seen[0] == 0.0 and seen[-1] == 100.0
        assert view.atlas is not None and view.atlas.folder == out
        assert view.atlas.table.num_rows == 2 and all(view.atlas.table.column("ok").to_pylist())
        eps = view.atlas.record["inputs"]["case"]["scenario"]["eps"]
        assert eps == app.form.case.scenario.eps
    finally:
        view.show(None)


def test_a_switch_is_ordered_with_the_field_changes(app: SamenApp) -> None:
    """A field change queued before a switch of the whole case is applied before it (the
    switch writes every field: ε is the preset's); one queued after it applies to the new
    case."""
    traverse = Case(preset("traverse"))
    app.panel.eps.value = 0.2
    assert app.set_case(traverse)
    _settle(app)
    assert app.form.case == traverse and app.snapshot.case == traverse
    assert app.panel.eps.value == traverse.scenario.eps
    assert app.set_case(Case())
    app.panel.eps.value = 0.2
    _settle(app)
    assert app.snapshot.case.scenario.eps == 0.2 and app.snapshot.case.scenario.goal == (
        5.2,
        5.8,
        -0.55,
    )


def test_a_switch_clears_every_refusal(app: SamenApp) -> None:
    """A refused goal's note goes with a switch (every field shows the new case's value)."""
    app.panel.goal.value = "5, 6, 0.5"
    _settle(app)
    assert app.panel.notes["goal"].visible
    assert app.set_case(Case(preset("traverse")))
    _settle(app)
    assert not app.panel.notes["goal"].visible and app.panel.goal.value == "6.0, 7.0, -1.0"


def test_a_shot_is_planned_shown_and_exported_whole(app: SamenApp, notes) -> None:
    """A shot switched to (an uploaded scenario file through three points): Table 1 segment
    by segment with totals, Theorem 2 per segment, the Shot list and the markers show its
    points; the scenario download, the Results JSON and the cable CSV are the whole shot's;
    Reset goes back to the shot, and a Shot list button re-plans it."""
    import csv
    import io
    import json

    from samen_viz.scenario_file import load_case

    sc = preset().with_points([(5, 6, -0.05), (5.1, 5.9, -0.3), (5.2, 5.8, -0.55)], [0, 1, 0])
    shot = Case(sc)
    assert app.set_case(shot)
    _settle(app)
    snap = app.snapshot
    assert snap.case == shot and len(snap.plan.optimal.arrivals) == 3
    table = app.panel.table1.content
    assert table.count("1 → 2") == 3 and table.count("total") == 3 and "2 → 3" in table
    assert "Theorem 2, segment 1 → 2" in app.panel.theorem2.content
    assert "Theorem 2, segment 2 → 3" in app.panel.theorem2.content
    rows = [r.label for r in app.panel.shot_rows if r.visible]
    assert rows == [
        "1 · start · 5, 6, -0.05",
        "2 · pass · 5.1, 5.9, -0.3",
        "3 · goal · 5.2, 5.8, -0.55",
    ]
    assert app.scene.passes[0].visible and not app.scene.stops[0].visible
    np.testing.assert_allclose(app.scene.passes[0].position, (5.1, 5.9, -0.3))
    assert app.panel.distance_plot.visible  # segment 2 → 3 (the goal is edited) has one
    sent = []

    class Client:
        def send_file_download(self, name, data, save_immediately=False):
            sent.append((name, data))

    app.robot_tab.download_scenario(Client())
    app.exporter.budget = ExportBudget()
    app.exporter.results(Client())
    app.exporter.budget = ExportBudget()
    app.exporter.cables(Client())
    (toml, scenario), (json_name, results), (csv_name, cables) = sent
    assert toml.endswith(".toml") and json_name.endswith(".json") and csv_name.endswith(".csv")
    for name, data in ((toml, scenario), (json_name, results)):
        assert (app.exports / name).read_bytes() == data
        assert load_case(app.exports / name) == shot, name
    assert len(json.loads(results)["plan"]["paths"]["linear"]["segments"]) == 2
    assert len(json.loads(results)["plan"]["optimal"]["phase_times_s"]) == 2
    rows = list(csv.DictReader(io.StringIO(cables.decode())))
    assert len(rows) == len(snap.plan.paths["optimal"].trajectory.t)
    assert "__VISER_EMBED_DATA__" in app.record_html(fps=10.0)  # one lap of the whole shot
    app.reset()  # the base is the shot
    _settle(app)
    assert app.snapshot.case == shot
    app.fields.edit("point 2")
    app.fields.on_shot("toggle", None)
    _settle(app)
    assert app.snapshot.case.scenario.passes == (False, False, False)
    assert app.scene.stops[0].visible and not app.scene.passes[0].visible
    assert app.errors == []
