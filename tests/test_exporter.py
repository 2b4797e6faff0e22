"""The exporter room as a unit: the real panel, scene, cameras and race on a real viser
server, one real snapshot, fake browsers whose ``get_render`` returns a NumPy image."""

from __future__ import annotations

import json
import math
import threading

import numpy as np
import pytest

pytest.importorskip("viser")

from embedded import starting_camera
from fakes import FakeClient, build_page, compute_snapshot, small_case, viser_server

import samen_viz.app.notices as notices
from samen_viz.app.cameras import Cameras
from samen_viz.app.export import ExportBudget, png_size
from samen_viz.app.exporter import SHOT_PX, SHOT_SIZES, Exporter
from samen_viz.app.probe import Probe
from samen_viz.app.race import Race
from samen_viz.app.scene import LINE_PX
from samen_viz.app.view import View
from samen_viz.errors import InvalidParameterError

WAIT_S = 30.0
"""Longest wait for another thread (it only bounds a hang) [s]."""


@pytest.fixture(scope="module")
def snap():
    """One real snapshot of the paper preset on 10 nodes."""
    return compute_snapshot()


@pytest.fixture
def rooms(snap, tmp_path):
    """An exporter with its rooms on a fresh server, writing under ``tmp_path/exports``."""
    latest = {"snap": snap}
    with viser_server() as server:
        page = build_page(server, small_case())
        cameras = Cameras(server, small_case(), lambda: latest["snap"])
        race = Race(server, page.scene, page.panel, lambda: latest["snap"], Probe(), False)
        exporter = Exporter(
            server, page.panel, page.scene, cameras, race, lambda: latest["snap"],
            tmp_path / "exports",
        )  # fmt: skip
        yield exporter, page, latest
        cameras.stop()


@pytest.fixture
def exporter(rooms) -> Exporter:
    return rooms[0]


def _files(exporter: Exporter, ext: str) -> list:
    return sorted(exporter.exports.glob(f"*.{ext}")) if exporter.exports.exists() else []


def _small(exporter: Exporter) -> None:
    """Ask for small pictures (160 × 90 px) where their size is not the point: quick to encode."""
    panel = exporter.panel
    panel.shot_size.value = "custom"
    panel.shot_width.value, panel.shot_height.value = 160.0, 90.0


def _same(a: object, b: object) -> bool:
    """Equal as JSON values: mappings by key, sequences item by item, NaN equal to NaN."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple, np.ndarray)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, (float, int)) and math.isnan(a):
        return math.isnan(b)
    return a == b


# --- picture sizes ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("canvas", "expected"),
    [((1000, 600), (2000, 1200)), ((3000, 1000), (4096, 1365)), ((0, 0), (2560, 1440))],
)
def test_as_on_screen_is_twice_the_canvas_within_the_largest(exporter, canvas, expected) -> None:
    """ "As on screen ×2" is twice the browser's canvas, scaled down to fit 4096 px, and
    twice 1280 × 720 for a canvas not reported yet."""
    exporter.panel.shot_size.value = "as on screen ×2"
    assert exporter.shot_size(FakeClient(1, *canvas)) == expected


def test_as_on_screen_is_twice_the_canvas_not_the_fewer_pixels_drawn(exporter) -> None:
    """A 452 × 720 canvas that viser draws at 339 × 540 while frames are slow: "as on screen
    ×2" is 904 × 1440, rendered at that size, and the notification says so (issue 19)."""
    import asyncio

    client = FakeClient(1, 452, 720)
    exporter._cameras._on_connect(client)
    client.camera.image_width, client.camera.image_height = 339, 540
    for callback in client.camera.callbacks:
        asyncio.run(callback(client.camera))
    exporter.panel.shot_size.value = "as on screen ×2"
    assert exporter.shot_size(client) == (904, 1440)
    exporter.screenshot(client)
    assert client.renders == [(1440, 904)]
    (path,) = _files(exporter, "png")
    assert png_size(path.read_bytes()) == (904, 1440)
    assert client.notifications[-1].body == f"{path.resolve()} (904 × 1440 px)"


@pytest.mark.parametrize("choice", sorted(SHOT_SIZES))
def test_a_fixed_size_ignores_the_canvas(exporter, choice) -> None:
    """A fixed menu size is that size whatever the browser's canvas."""
    exporter.panel.shot_size.value = choice
    assert exporter.shot_size(FakeClient(1, 333, 999)) == SHOT_SIZES[choice]
    assert SHOT_SIZES == {"1280 × 720": (1280, 720), "1920 × 1080": (1920, 1080)}


def test_a_choice_no_menu_has_is_as_on_screen(exporter) -> None:
    """A menu value no option has (a browser can send anything) is taken as "as on screen"."""
    exporter.panel.shot_size.value = "8K please"
    assert exporter.shot_size(FakeClient(1, 800, 500)) == (1600, 1000)


@pytest.mark.parametrize(("w", "h"), [(64.0, 4096.0), (300.0, 200.0), (4096.0, 64.0)])
def test_a_custom_size_within_the_limits_is_taken(exporter, w, h) -> None:
    """Custom sides of 64–4096 whole pixels are taken, as whole numbers."""
    exporter.panel.shot_size.value = "custom"
    exporter.panel.shot_width.value, exporter.panel.shot_height.value = w, h
    size = exporter.shot_size(FakeClient(1))
    assert size == (int(w), int(h)) and all(type(s) is int for s in size)
    assert SHOT_PX == (64, 4096)


@pytest.mark.parametrize(
    ("w", "h", "words"),
    [
        (63.0, 720.0, "width must be from 64 to 4096 px, got 63 px"),
        (1280.0, 4097.0, "height must be from 64 to 4096 px, got 4097 px"),
        (100.5, 720.0, "width must be an integer, got 100.5 px"),
        (math.nan, 720.0, "width must be a finite number, got nan"),
        (1280.0, math.inf, "height must be a finite number, got inf"),
    ],
)
def test_a_custom_size_outside_the_limits_is_refused(exporter, w, h, words) -> None:
    """A custom side out of range, fractional, NaN or infinite is refused,
    naming the side, the limits and the value."""
    exporter.panel.shot_size.value = "custom"
    exporter.panel.shot_width.value, exporter.panel.shot_height.value = w, h
    with pytest.raises(InvalidParameterError) as err:
        exporter.shot_size(FakeClient(1))
    assert str(err.value) == words


def test_a_refused_size_tells_the_browser_and_renders_nothing(exporter) -> None:
    """A screenshot at a refused custom size: the browser is told why, nothing is rendered,
    nothing written."""
    exporter.panel.shot_size.value = "custom"
    exporter.panel.shot_width.value = math.nan
    client = FakeClient(1)
    exporter.screenshot(client)
    assert client.titles() == ["Screenshot refused"]
    assert client.notifications[0].body == "width must be a finite number, got nan"
    assert client.renders == [] and _files(exporter, "png") == []


# --- screenshots -----------------------------------------------------------------------------


def test_a_screenshot_is_a_png_of_the_requested_size(exporter) -> None:
    """A 1920 × 1080 screenshot: the browser is asked for that render, and a PNG of that size
    is written under the exports folder and sent to the browser."""
    exporter.panel.shot_size.value = "1920 × 1080"
    client = FakeClient(1, 1280, 720)
    exporter.screenshot(client)
    assert client.renders == [(1080, 1920)]
    (path,) = _files(exporter, "png")
    data = path.read_bytes()
    assert png_size(data) == (1920, 1080)
    assert client.downloads == [(path.name, data)]
    assert client.titles() == [f"Saved {path.name}"]


def test_a_transparent_screenshot_keeps_the_renders_alpha(exporter) -> None:
    """With a transparent background and no caption, the PNG's pixels are the render's."""
    from PIL import Image

    rng = np.random.default_rng(0)
    image = rng.integers(0, 256, size=(96, 128, 4), dtype=np.uint8)
    panel = exporter.panel
    panel.shot_size.value = "custom"
    panel.shot_width.value, panel.shot_height.value = 128.0, 96.0
    panel.background.value, panel.caption.value = "transparent", False
    client = FakeClient(1, render=lambda h, w: image)
    exporter.screenshot(client)
    (path,) = _files(exporter, "png")
    with Image.open(path) as img:
        np.testing.assert_array_equal(np.asarray(img.convert("RGBA")), image)


def test_the_gizmo_is_hidden_and_lines_widened_only_while_rendering(exporter) -> None:
    """While the browser renders, the gizmo is hidden and lines are as many times wider as
    the picture has more rows than the canvas; afterwards both are back."""
    scene = exporter.scene
    seen: dict[str, object] = {}

    def render(h: int, w: int) -> np.ndarray:
        seen["gizmos"] = [g.visible for g in scene.gizmos.values()]
        seen["cables"] = scene.cables.thickness
        return np.zeros((h, w, 4), dtype=np.uint8)

    exporter.panel.shot_size.value = "as on screen ×2"
    exporter.screenshot(FakeClient(1, 640, 480, render=render))
    assert seen["gizmos"] == [False, False, False]  # start, goal, a shot's inner point
    assert seen["cables"] == pytest.approx(2 * LINE_PX["cables"])
    assert scene.gizmos["goal"].visible and not scene.gizmos["start"].visible
    assert scene.cables.thickness == pytest.approx(LINE_PX["cables"])


def test_a_failed_render_is_told_and_leaves_the_exporter_free(exporter) -> None:
    """A render that fails (a closed tab, a timeout): the browser is told why, the gizmo
    comes back, nothing is written, and the next screenshot is made."""

    def fail(h: int, w: int) -> np.ndarray:
        raise TimeoutError("the browser sent no frame")

    _small(exporter)
    client = FakeClient(1, render=fail)
    exporter.screenshot(client)
    assert client.titles() == ["Screenshot failed"]
    assert client.notifications[0].body == "the browser sent no frame"
    assert exporter.scene.gizmos["goal"].visible and _files(exporter, "png") == []
    exporter.screenshot(other := FakeClient(2))
    assert len(_files(exporter, "png")) == 1 and other.titles()[0].startswith("Saved")


def test_one_export_at_a_time(exporter) -> None:
    """While one browser's screenshot is being rendered, another's is refused with the
    reason; the first then completes."""
    rendering, finish = threading.Event(), threading.Event()

    def slow(h: int, w: int) -> np.ndarray:
        rendering.set()
        assert finish.wait(WAIT_S)
        return np.zeros((h, w, 4), dtype=np.uint8)

    _small(exporter)
    first, second = FakeClient(1, render=slow), FakeClient(2)
    worker = threading.Thread(target=exporter.screenshot, args=(first,))
    worker.start()
    try:
        assert rendering.wait(WAIT_S)
        exporter.screenshot(second)
        exporter.recording(second)
    finally:
        finish.set()
        worker.join(WAIT_S)
    assert second.titles() == ["Screenshot refused", "Recording refused"]
    assert {n.body for n in second.notifications} == {"another export is being made"}
    assert second.renders == [] and first.titles()[0].startswith("Saved")


# --- results ---------------------------------------------------------------------------------


def test_results_are_the_snapshots_numbers_as_json(exporter, snap) -> None:
    """The results file, written under the exports folder and sent to the browser, holds
    the snapshot's plan and tracking, number for number."""
    client = FakeClient(1)
    exporter.results(client)
    (path,) = _files(exporter, "json")
    data = path.read_bytes()
    assert client.downloads == [(path.name, data)]
    doc = json.loads(data)
    assert _same(doc["plan"], snap.plan.to_dict(snap.case))  # its scenario block: the case's file
    assert _same(doc["track"], snap.track.to_dict())
    optimal = snap.trajectories["optimal"]  # and against the trajectory itself
    np.testing.assert_array_equal(np.asarray(doc["plan"]["optimal"]["p_m"]), optimal.p)
    assert doc["plan"]["optimal"]["time_s"] == pytest.approx(optimal.duration, abs=1e-9)


def test_results_before_any_snapshot_send_nothing(rooms) -> None:
    """With nothing planned yet there are no results: nothing written, nothing sent."""
    exporter, _, latest = rooms
    latest["snap"] = None
    client = FakeClient(1)
    exporter.results(client)
    assert client.downloads == [] and _files(exporter, "json") == []


def test_a_second_export_too_soon_is_refused_by_the_budget(exporter) -> None:
    """The budget allows one export per interval (2 s by default): a second one within it is
    refused with the budget's words, and nothing more is written."""
    assert exporter.budget.min_interval_s == 2.0
    exporter.budget = ExportBudget(min_interval_s=3600.0)  # "too soon" whatever the machine
    _small(exporter)
    client = FakeClient(1)
    exporter.results(client)
    exporter.results(client)
    exporter.screenshot(client)
    assert client.titles()[1:] == ["Export refused", "Screenshot refused"]
    for note in client.notifications[1:]:
        assert note.body.startswith("one export every 3600 s: try again in")
    assert len(_files(exporter, "json")) == 1 and _files(exporter, "png") == []


def test_exports_beyond_the_byte_budget_are_refused(exporter) -> None:
    """An export that would take the server past its byte budget is refused with its words."""
    exporter.budget = ExportBudget(max_total_bytes=1000)
    client = FakeClient(1)
    exporter.results(client)
    assert client.titles() == ["Export refused"]
    assert "restart it to export more" in client.notifications[0].body
    assert _files(exporter, "json") == []


# --- recordings ------------------------------------------------------------------------------


def test_a_recording_starts_from_the_given_view(exporter) -> None:
    """The offline page's camera starts where it was told: eye, target, up and fov."""
    view = View((6.5, 3.5, 1.0), (5.2, 5.8, -0.4), 0.9, (0.0, 0.0, 1.0))
    html = exporter.record_html(fps=10.0, view=view)
    cam = starting_camera(html)
    np.testing.assert_allclose(cam["eye"], view.eye)
    np.testing.assert_allclose(cam["target"], view.target)
    np.testing.assert_allclose(cam["up"], view.up)
    assert cam["fov"] == pytest.approx(view.fov)


def test_a_recording_without_a_view_starts_from_the_default_view(exporter) -> None:
    """With no view given, the page starts from the camera room's default view."""
    cam = starting_camera(exporter.record_html(fps=10.0))
    np.testing.assert_allclose(cam["eye"], exporter._cameras.default_view.eye)


def test_the_recording_button_records_from_the_browsers_camera(exporter) -> None:
    """ "Recording (HTML)": one lap seen from the browser's own camera, with the legend,
    written under exports and sent to that browser; the gizmo is back afterwards."""
    client = FakeClient(1)
    client.camera.position = np.array([7.0, 2.0, 0.5])
    client.camera.look_at = np.array([5.0, 6.0, -0.5])
    exporter.recording(client)
    (path,) = _files(exporter, "html")
    html = path.read_text()
    assert client.downloads == [(path.name, html.encode())]
    cam = starting_camera(html)
    np.testing.assert_allclose(cam["eye"], (7.0, 2.0, 0.5))
    np.testing.assert_allclose(cam["target"], (5.0, 6.0, -0.5))
    assert 'id="samen-legend"' in html and "one lap of the race" in html
    assert exporter.scene.gizmos["goal"].visible


def test_no_recording_before_any_snapshot(rooms) -> None:
    """With nothing planned yet, ``record_html`` has no page to make."""
    exporter, _, latest = rooms
    latest["snap"] = None
    assert exporter.record_html() is None


def test_notifications_go_through_the_notices_module(exporter, monkeypatch) -> None:
    """The exporter tells browsers through ``notices.notify`` (one place, a closing browser
    harmless): a saved export is announced there with the file's path."""
    said: list[tuple[int, str, str]] = []
    monkeypatch.setattr(
        notices, "notify", lambda c, title, body, **kw: said.append((c.client_id, title, body))
    )
    exporter.results(FakeClient(5))
    (path,) = _files(exporter, "json")
    assert said == [(5, f"Saved {path.name}", str(path.resolve()))]
