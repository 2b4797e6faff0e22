"""The camera room as a unit: a real viser server, fake browsers, one real snapshot."""

from __future__ import annotations

import asyncio

import numpy as np
import pytest

pytest.importorskip("viser")

from fakes import FakeClient, compute_snapshot, patch_clients, small_case, viser_server

import samen_viz.app.cameras as cameras_mod
import samen_viz.app.notices as notices
from samen_viz.app.cameras import DEFAULT_SIZE, Cameras, canvas_size, client_view, full_canvas
from samen_viz.app.view import View, whole_robot

WAIT_S = 30.0
"""Longest wait for the framing thread (it only bounds a hang) [s]."""


@pytest.fixture(scope="module")
def snap():
    """One real snapshot of the paper preset on 10 nodes."""
    return compute_snapshot()


_FRAMED: dict[tuple, View] = {}


@pytest.fixture(autouse=True)
def _frame_each_view_once(monkeypatch):
    """``frame_motion`` (tested in test_view.py) remembered by its inputs' values: it takes
    ~0.3 s a view here, and the room and the tests ask for the same few views many times."""
    real = cameras_mod.frame_motion

    def remembered(paths, start, goal, robot, width=1280, height=720):
        key = (
            tuple((name, np.asarray(p).tobytes()) for name, p in sorted(paths.items())),
            tuple(map(float, start)),
            tuple(map(float, goal)),
            width,
            height,
        )
        if key not in _FRAMED:
            _FRAMED[key] = real(paths, start, goal, robot, width, height)
        return _FRAMED[key]

    monkeypatch.setattr(cameras_mod, "frame_motion", remembered)


@pytest.fixture
def latest():
    """What the rooms see as the published snapshot (set ``latest["snap"]``)."""
    return {"snap": None}


@pytest.fixture
def cams(latest):
    """A camera room on a fresh server, its framing thread ended afterwards."""
    with viser_server() as server:
        c = Cameras(server, small_case(), lambda: latest["snap"])
        yield c
        c.stop()


@pytest.fixture
def notes(monkeypatch) -> list[tuple[int, str, str]]:
    """Every notification the camera room sends, as (client id, title, body)."""
    said: list[tuple[int, str, str]] = []

    def record(client, title, body, color=None, auto_close=8.0):
        said.append((client.client_id, title, body))

    monkeypatch.setattr(notices, "notify", record)
    return said


def _report(client: FakeClient, eye, target) -> None:
    """The browser reports its camera at (eye, target), through the callback the room
    registered when it connected (on an event loop, as viser calls it)."""
    client.camera.position = np.asarray(eye, float)
    client.camera.look_at = np.asarray(target, float)
    for callback in client.camera.callbacks:
        asyncio.run(callback(client.camera))


def _report_view(client: FakeClient, view: View) -> None:
    _report(client, view.eye, view.target)


def _far_from(view: View) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """A pose a user's orbit could leave: the eye a metre off the view's, same target."""
    return tuple(np.add(view.eye, (1.0, -1.0, 0.5))), view.target


def _close(a: View | None, b: View) -> bool:
    """Two views equal to float noise (eye, target, fov, up)."""
    return a is not None and all(
        np.allclose(getattr(a, k), getattr(b, k), atol=1e-9) for k in ("eye", "target", "fov", "up")
    )


def test_canvas_size_is_the_default_until_the_browser_says() -> None:
    """A browser that has not reported its canvas (0 × 0) is taken as 1280 × 720; one that has
    is taken at its word."""
    assert canvas_size(FakeClient(1, 0, 0)) == DEFAULT_SIZE == (1280, 720)
    assert canvas_size(FakeClient(2, 900, 1400)) == (900, 1400)


def test_a_new_browser_gets_the_motions_view_for_its_own_canvas(cams, latest, snap) -> None:
    """Two browsers with canvases of different shapes connect: each is given the motion's
    view framed for its own canvas, and its camera is put there."""
    latest["snap"] = snap
    wide, tall = FakeClient(1, 1600, 600), FakeClient(2, 600, 1000)
    for client in (wide, tall):
        cams._on_connect(client)
    for client, (w, h) in ((wide, (1600, 600)), (tall, (600, 1000))):
        expected = cams.motion_view(snap, w, h)
        assert _close(cams.view_of(client.client_id), expected)
        assert client.camera.pose() == (expected.eye, expected.target)
        assert client.camera.fov == expected.fov
        assert not cams.moved(client.client_id)
    assert not _close(cams.view_of(1), cams.view_of(2))  # the shape mattered


def test_a_canvas_that_changes_shape_while_its_view_is_made_is_framed_again(
    cams, latest, snap, monkeypatch
) -> None:
    """A new page docks its panels while the app makes its first view (a busy machine): the
    narrower canvas, reported before there was a view to compare it with, gets the view
    framed for it, not the one made for the window's first shape."""
    latest["snap"] = snap
    client = FakeClient(1, 1280, 720)
    made = cams.motion_view

    def docking(s, w, h):
        view = made(s, w, h)
        client.camera.image_width = 796  # the panels docked meanwhile
        return view

    monkeypatch.setattr(cams, "motion_view", docking)
    cams._on_connect(client)
    assert cams.framed(client)
    assert _close(cams.view_of(1), made(snap, 796, 720))


def _connected(cams, client) -> None:
    """``client`` connects (and is framed, as a browser is); what it was sent is forgotten."""
    cams._on_connect(client)
    client.camera.writes.clear()


def test_the_view_is_set_in_one_atomic_batch(cams, snap) -> None:
    """The room sets up, fov, position and look-at inside the browser's ``atomic()``."""
    client = FakeClient(1)
    _connected(cams, client)
    cams.apply_view(client, cams.motion_view(snap, 1280, 720))
    assert sorted(name for name, _ in client.camera.writes) == sorted(client.camera.POSE)
    assert all(depth == 1 for _, depth in client.camera.writes)


def test_apply_view_marks_the_camera_not_moved(cams, snap) -> None:
    """A browser the user had moved is pointed by the app: it counts as not moved, and its
    view is the one applied."""
    client = FakeClient(1)
    _connected(cams, client)
    cams.show_robot(client)
    assert cams.moved(1)
    view = cams.motion_view(snap, 1280, 720)
    cams.apply_view(client, view)
    assert not cams.moved(1) and _close(cams.view_of(1), view)


def test_poses_before_the_view_arrives_are_not_the_users(cams, latest, snap) -> None:
    """Within the echo window, a pose far from the app's view (the page's own start-up pose,
    sent before the view arrived) does not count as the user's move."""
    latest["snap"] = snap
    client = FakeClient(1)
    cams._on_connect(client)
    _report(client, *_far_from(cams.view_of(1)))
    assert not cams.moved(1)


def test_a_pose_away_from_the_view_after_its_echo_is_a_move(cams, latest, snap) -> None:
    """Once the browser has echoed the app's view, a pose far from it is the user's: moved."""
    latest["snap"] = snap
    client = FakeClient(1)
    cams._on_connect(client)
    view = cams.view_of(1)
    _report_view(client, view)  # the echo: the view arrived
    assert not cams.moved(1)
    _report(client, *_far_from(view))
    assert cams.moved(1)


def test_a_pose_away_from_the_view_after_the_echo_window_is_a_move(
    cams, latest, snap, monkeypatch
) -> None:
    """With the echo window already over (no echo came), a pose far from the view is the
    user's: moved."""
    monkeypatch.setattr(cameras_mod, "ECHO_WAIT", -1.0)
    latest["snap"] = snap
    client = FakeClient(1)
    cams._on_connect(client)
    _report(client, *_far_from(cams.view_of(1)))
    assert cams.moved(1)


def test_a_late_echo_of_a_pose_the_app_gave_is_not_a_move(cams, latest, snap, monkeypatch) -> None:
    """A busy machine delivers the page's start-up camera, or a view the app gave before the
    last, long after the echo window: neither is the user's move (the canvas of another
    shape is framed again, as for any echo); a pose the app never gave is."""
    monkeypatch.setattr(cameras_mod, "ECHO_WAIT", -1.0)
    latest["snap"] = snap
    client = FakeClient(1)
    start_up = (
        tuple(cams.server.initial_camera.position),
        tuple(cams.server.initial_camera.look_at),
    )
    cams._on_connect(client)
    first = cams.view_of(1)
    cams.apply_view(client, cams.motion_view(snap, 900, 700))
    _report(client, *start_up)
    _report_view(client, first)
    assert not cams.moved(1)
    _report(client, *_far_from(first))
    assert cams.moved(1)


def test_a_pose_within_a_thousandth_of_the_view_is_not_a_move(cams, latest, snap) -> None:
    """After the echo, a pose off the view by less than a thousandth of the viewing distance
    (float noise of the page's round trip) is still the app's view."""
    latest["snap"] = snap
    client = FakeClient(1)
    cams._on_connect(client)
    view = cams.view_of(1)
    _report_view(client, view)
    distance = float(np.linalg.norm(np.subtract(view.eye, view.target)))
    _report(client, np.add(view.eye, (0.0004 * distance, 0.0, 0.0)), view.target)
    assert not cams.moved(1)


def test_a_canvas_of_another_shape_is_framed_again(cams, latest, snap) -> None:
    """The page's first report says the canvas is tall, not the assumed 1280 × 720, while it
    still shows the app's view: the room frames the motion again for the tall canvas."""
    latest["snap"] = snap
    client = FakeClient(1, 0, 0)  # not said yet: framed for 1280 × 720
    cams._on_connect(client)
    assert _close(cams.view_of(1), cams.motion_view(snap, *DEFAULT_SIZE))
    client.camera.image_width, client.camera.image_height = 700, 1100
    _report_view(client, cams.view_of(1))
    assert _close(cams.view_of(1), cams.motion_view(snap, 700, 1100))
    assert not cams.moved(1)


@pytest.mark.parametrize(
    ("known", "reported", "expected"),
    [
        (None, (452, 720), (452, 720)),  # the first report is the canvas
        ((452, 720), (339, 540), (452, 720)),  # drawn at 0.75 while frames are slow
        ((1280, 720), (1120, 630), (1280, 720)),  # at 0.875
        ((452, 720), (452, 720), (452, 720)),  # back at its own resolution
        ((452, 720), (600, 720), (600, 720)),  # a resized window
        ((452, 720), (226, 360), (226, 360)),  # the same shape at half: resized, not lowered
        ((452, 720), (339, 600), (339, 600)),  # 0.75 wide only: another canvas
    ],
)
def test_full_canvas_sees_through_a_lowered_resolution(known, reported, expected) -> None:
    """A report at 0.75 or 0.875 of the known canvas (viser's slow-frame resolutions) is the
    same canvas; any other report is the canvas now."""
    assert full_canvas(known, reported) == expected


def test_a_browser_drawing_at_fewer_pixels_keeps_its_canvas(cams, latest, snap) -> None:
    """A browser that reports 452 × 720, then 339 × 540 as its frames slow down, has a
    452 × 720 canvas; once its window is resized to 600 × 720, that."""
    latest["snap"] = snap
    client = FakeClient(1, 452, 720)
    cams._on_connect(client)
    _report_view(client, cams.view_of(1))
    client.camera.image_width, client.camera.image_height = 339, 540
    _report_view(client, cams.view_of(1))
    assert canvas_size(client) == (339, 540) and cams.canvas_of(client) == (452, 720)
    client.camera.image_width = 600
    client.camera.image_height = 720
    _report_view(client, cams.view_of(1))
    assert cams.canvas_of(client) == (600, 720)


def test_showing_and_framed_follow_what_the_browser_reports(cams, latest, snap) -> None:
    """Once the browser reports the view the app framed for its canvas it shows it, framed;
    with a canvas of another shape it still shows it, not framed for it; at a pose away from
    it, neither."""
    latest["snap"] = snap
    client = FakeClient(1, 1280, 720)
    cams._on_connect(client)  # a fake camera takes the pose the app sets at once
    _report_view(client, cams.view_of(1))
    assert cams.showing(client) and cams.framed(client)
    client.camera.image_width, client.camera.image_height = 700, 1100
    assert cams.showing(client) and not cams.framed(client)
    client.camera.image_width, client.camera.image_height = 1280, 720
    client.camera.position = np.asarray(_far_from(cams.view_of(1))[0])
    assert not cams.showing(client) and not cams.framed(client)


def test_a_held_view_is_kept_when_the_canvas_changes_shape(cams, latest, snap) -> None:
    """``hold_view`` (the command line's screenshot: the view of the picture's canvas) is
    kept as a user's view: a report of another canvas shape does not frame it again."""
    latest["snap"] = snap
    client = FakeClient(1, 0, 0)
    cams._on_connect(client)
    wide = cams.motion_view(snap, 1280, 720)
    cams.hold_view(client, wide)
    client.camera.image_width, client.camera.image_height = 452, 577
    _report_view(client, wide)
    assert _close(cams.view_of(1), wide) and cams.moved(1) and cams.showing(client)


def test_new_move_reframes_unmoved_browsers_and_tells_moved_ones(
    cams, latest, snap, notes, monkeypatch
) -> None:
    """A new move is published: a browser whose user did not move the camera gets the new
    move's view for its canvas; one whose user did keeps its pose and is told how to frame."""
    still, moved = FakeClient(1, 1000, 800), FakeClient(2, 1280, 720)
    patch_clients(monkeypatch, cams.server, still, moved)
    for client in (still, moved):
        cams._on_connect(client)  # no snapshot yet: the default (chord) view
    assert _close(cams.view_of(1), cams.default_view)
    _report_view(moved, cams.view_of(2))
    _report(moved, *_far_from(cams.view_of(2)))
    kept = moved.camera.pose()
    assert cams.moved(2)

    latest["snap"] = snap
    cams.new_move(snap)
    assert cams.wait_idle(WAIT_S)
    expected = cams.motion_view(snap, 1000, 800)
    assert not _close(expected, cams.motion_view(None, 1000, 800))  # the view did change
    assert _close(cams.view_of(1), expected)
    assert still.camera.pose() == (expected.eye, expected.target)
    assert moved.camera.pose() == kept and cams.moved(2)
    assert [(cid, title) for cid, title, _ in notes] == [(2, "The move changed")]
    assert "Frame the motion" in notes[0][2]


def test_new_move_is_the_view_new_browsers_start_from(cams, snap) -> None:
    """After a new move is framed, the server's initial camera (what a page shows before
    the room frames it) is the new move's default view."""
    cams.new_move(snap)
    assert cams.wait_idle(WAIT_S)
    view = cams.motion_view(snap, *DEFAULT_SIZE)
    assert _close(cams.default_view, view)
    initial = cams.server.initial_camera
    np.testing.assert_allclose(initial.position, view.eye, atol=1e-6)
    np.testing.assert_allclose(initial.look_at, view.target, atol=1e-6)


def test_show_robot_keeps_the_view_as_the_users(cams, latest, snap, notes, monkeypatch) -> None:
    """ "Show the whole robot" frames the robot for the browser's canvas and counts as the
    user's choice: a new move does not take it away."""
    client = FakeClient(1, 1200, 900)
    _connected(cams, client)
    patch_clients(monkeypatch, cams.server, client)
    cams.show_robot(client)
    robot_view = whole_robot(small_case().scenario.robot, 1200, 900)
    assert _close(cams.view_of(1), robot_view) and cams.moved(1)
    latest["snap"] = snap
    cams.new_move(snap)
    assert cams.wait_idle(WAIT_S)
    assert _close(cams.view_of(1), robot_view)
    assert client.camera.pose() == (robot_view.eye, robot_view.target)
    assert [title for _, title, _ in notes] == ["The move changed"]


def test_frame_when_asked_overrides_a_moved_camera(cams, snap) -> None:
    """ "Frame the motion" (asked) points even a moved camera at the motion, for its canvas."""
    client = FakeClient(1, 800, 800)
    _connected(cams, client)
    cams.show_robot(client)
    cams.frame(client, snap)
    assert _close(cams.view_of(1), cams.motion_view(snap, 800, 800)) and not cams.moved(1)


def test_a_disconnected_browser_is_forgotten(cams, latest, snap) -> None:
    """A browser that leaves has its state dropped: no view, not moved."""
    latest["snap"] = snap
    client = FakeClient(7)
    cams._on_connect(client)
    cams.show_robot(client)
    assert cams.view_of(7) is not None and cams.moved(7)
    cams._on_disconnect(client)
    assert cams.view_of(7) is None and not cams.moved(7)


def test_a_pose_from_a_forgotten_browser_is_ignored(cams, latest, snap) -> None:
    """A camera report that arrives after its browser left creates no state."""
    latest["snap"] = snap
    client = FakeClient(7)
    cams._on_connect(client)
    cams._on_disconnect(client)
    _report(client, (9.0, 9.0, 9.0), (0.0, 0.0, 0.0))
    assert cams.view_of(7) is None and not cams.moved(7)


def test_a_browser_leaving_while_a_move_is_framed_is_forgotten(cams, snap, monkeypatch) -> None:
    """A browser leaves just after the framing thread listed the browsers to frame: once the
    framing is done, its state is gone (no view, not kept)."""
    client = FakeClient(9)
    cams._on_connect(client)

    def listed_then_gone():
        cams._on_disconnect(client)  # viser tells the room right after the list was taken
        return {client.client_id: client}

    monkeypatch.setattr(cams.server, "get_clients", listed_then_gone)
    cams.new_move(snap)
    assert cams.wait_idle(WAIT_S)
    assert cams.view_of(9) is None
    assert 9 not in cams._clients


def test_client_view_reads_the_browsers_camera() -> None:
    """``client_view`` is where the browser's camera is now: eye, target, fov and up."""
    client = FakeClient(1)
    client.camera.position, client.camera.look_at = np.array([4.0, 5.0, 6.0]), np.zeros(3)
    client.camera.fov, client.camera.up_direction = 0.7, np.array([0.0, 1.0, 0.0])
    assert client_view(client) == View((4.0, 5.0, 6.0), (0.0, 0.0, 0.0), 0.7, (0.0, 1.0, 0.0))


def test_another_robot_reframes_every_browser_and_shows_itself_whole(
    cams, snap, notes, monkeypatch
) -> None:
    """A snapshot of another robot: even a browser whose user moved the camera is framed on
    its move (the view it had looked at a frame that is gone), and "Show the whole robot"
    shows the new robot."""
    import dataclasses

    from samen_viz.config import RobotParams

    client = FakeClient(1, 1200, 900)
    _connected(cams, client)
    patch_clients(monkeypatch, cams.server, client)
    cams.show_robot(client)
    assert cams.moved(1)
    heavier = dataclasses.replace(RobotParams(), mass=3.0)
    other = dataclasses.replace(
        snap, case=snap.case.replace(scenario=snap.case.scenario.replace(robot=heavier))
    )
    cams.new_robot(other)
    assert cams.wait_idle(WAIT_S)
    assert _close(cams.view_of(1), cams.motion_view(other, 1200, 900)) and not cams.moved(1)
    assert notes == []
    wide = dataclasses.replace(
        RobotParams(), anchors=((0, 0, 0), (20, 0, 0), (20, 24, 0), (0, 24, 0)), floor_z=-6.0
    )
    cams.set_robot(wide)
    cams.show_robot(client)
    assert _close(cams.view_of(1), whole_robot(wide, 1200, 900))
