"""Fake browsers and the real pieces the app's rooms are built from (tests only).

A :class:`FakeClient` stands in for a ``viser.ClientHandle``: an id, a camera with a pose and
a canvas, ``atomic()``, notifications, file downloads and ``get_render``. There is no
websocket and no Chromium; what the app does to a browser is recorded on the fake.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import viser

from samen_viz.app.inputs import TRACKING_FIELDS, scenario_fields
from samen_viz.app.panel import Panel
from samen_viz.app.scene import SceneView
from samen_viz.study.case import Case


class FakeCamera:
    """A browser's camera as viser's ``CameraHandle`` shows it: a pose, a canvas, and the
    callbacks registered with ``on_update``."""

    POSE = ("position", "look_at", "up_direction", "fov")

    def __init__(self, client: FakeClient, width: int, height: int) -> None:
        self.writes: list[tuple[str, int]] = []
        """Every pose attribute the app set, with the browser's ``atomic()`` depth then."""
        self.client = client
        self.position = np.array([1.0, 2.0, 3.0])
        self.look_at = np.array([0.0, 0.0, 0.0])
        self.up_direction = np.array([0.0, 0.0, 1.0])
        self.fov = 1.0
        self.image_width, self.image_height = width, height
        self.callbacks: list[Callable[[FakeCamera], Any]] = []

    def __setattr__(self, name: str, value: Any) -> None:
        if name in self.POSE and "callbacks" in self.__dict__:  # after __init__
            self.writes.append((name, self.client.atomic_depth))
        super().__setattr__(name, value)

    def on_update(self, callback: Callable[[FakeCamera], Any]) -> Callable[[FakeCamera], Any]:
        self.callbacks.append(callback)
        return callback

    def pose(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """(eye, target) as plain floats."""
        return tuple(map(float, self.position)), tuple(map(float, self.look_at))


@dataclass
class Notification:
    """One notification a browser was shown."""

    title: str
    body: str
    color: str | None = None
    auto_close_seconds: float | None = None


class FakeClient:
    """A browser with a canvas of ``width`` × ``height`` px (0 × 0: it has not said yet)."""

    def __init__(
        self,
        client_id: int,
        width: int = 1280,
        height: int = 720,
        render: Callable[[int, int], np.ndarray] | None = None,
    ) -> None:
        self.client_id = client_id
        self.camera = FakeCamera(self, width, height)
        self.notifications: list[Notification] = []
        self.downloads: list[tuple[str, bytes]] = []
        self.renders: list[tuple[int, int]] = []
        """Every (height, width) ``get_render`` was asked for."""
        self.atomic_depth = 0
        self._render = render or (lambda h, w: np.full((h, w, 4), 255, dtype=np.uint8))

    @contextlib.contextmanager
    def atomic(self) -> Iterator[None]:
        self.atomic_depth += 1
        try:
            yield
        finally:
            self.atomic_depth -= 1

    def add_notification(
        self,
        title: str,
        body: str,
        loading: bool = False,
        with_close_button: bool = True,
        auto_close_seconds: float | None = None,
        color: str | None = None,
    ) -> None:
        self.notifications.append(Notification(title, body, color, auto_close_seconds))

    def send_file_download(
        self, filename: str, content: bytes, chunk_size: int = 1024 * 1024, save_immediately=False
    ) -> None:
        self.downloads.append((filename, bytes(content)))

    def get_render(
        self, height: int, width: int, transport_format: str = "jpeg", timeout: float = 10.0
    ) -> np.ndarray:
        self.renders.append((height, width))
        return self._render(height, width)

    def titles(self) -> list[str]:
        """The titles of every notification shown, in order."""
        return [n.title for n in self.notifications]


def small_case() -> Case:
    """The paper preset planned on 10 nodes (a snapshot in a couple of seconds)."""
    case = Case()
    return case.replace(scenario=case.scenario.replace(nodes=10))


def compute_snapshot(case: Case | None = None):
    """One real snapshot of ``case`` (default: :func:`small_case`)."""
    from samen_viz.app.engine import Engine

    return Engine().compute(case or small_case())


@contextlib.contextmanager
def viser_server() -> Iterator[viser.ViserServer]:
    """A real viser server on a free loopback port, stopped afterwards (its banner hidden)."""
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        yield server
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


@dataclass
class Page:
    """The app's real panel and scene on a server. Their callbacks go through ``route``
    (``"field"``, ``"marker"``, ``"axis"``); by default they are recorded in ``fields_changed``,
    ``markers_moved`` and ``axes_moved``."""

    server: viser.ViserServer
    panel: Panel
    scene: SceneView
    route: dict[str, Callable[..., None]]
    fields_changed: list[tuple] = field(default_factory=list)
    markers_moved: list[tuple] = field(default_factory=list)
    axes_moved: list[tuple] = field(default_factory=list)


def build_page(server: viser.ViserServer, case: Case | None = None) -> Page:
    """The app's panel and scene for ``case`` (default: the paper preset) on ``server``."""
    case = case or Case()
    robot = case.scenario.robot
    fields = {**scenario_fields(robot), **TRACKING_FIELDS}
    route: dict[str, Callable[..., None]] = {}
    scene = SceneView(server, robot, lambda *a: route["marker"](*a))
    panel = Panel(server, case, fields, lambda *a: route["field"](*a), lambda *a: route["axis"](*a))
    page = Page(server, panel, scene, route)
    route["field"] = lambda *a: page.fields_changed.append(a)
    route["marker"] = lambda *a: page.markers_moved.append(a)
    route["axis"] = lambda *a: page.axes_moved.append(a)
    return page


def patch_clients(monkeypatch, server: viser.ViserServer, *clients: FakeClient) -> None:
    """Make ``server.get_clients()`` answer with the fake browsers (as connected ones)."""
    monkeypatch.setattr(server, "get_clients", lambda: {c.client_id: c for c in clients})


__all__ = [
    "FakeCamera",
    "FakeClient",
    "Notification",
    "Page",
    "build_page",
    "compute_snapshot",
    "patch_clients",
    "small_case",
    "viser_server",
]
