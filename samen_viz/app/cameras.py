"""The camera room: each browser's view, framed for the canvas it really has.

One :class:`ClientCamera` a browser holds what the app knows of its camera (as viser's own
``CameraHandle`` is one object a client): the view the app last gave it, the canvas size that
view was framed for, whether its user has moved the camera since, and until when the poses it
reports may still be ones it sent before the app's view arrived. :class:`Cameras` frames every
new move on a thread of its own (framing takes ~0.15 s), so the planner goes straight on.
"""

from __future__ import annotations

import asyncio
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import numpy as np
import viser
from numpy.typing import NDArray

from samen_viz.app import notices
from samen_viz.app.engine import Snapshot
from samen_viz.app.view import View, frame_motion, whole_robot
from samen_viz.app.worker import LatestWorker
from samen_viz.config import RobotParams
from samen_viz.study.case import Case

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

ECHO_WAIT = 2.0
"""How long after the app sets a browser's camera the poses it reports may still be ones it
sent before the view arrived [s]."""

DEFAULT_SIZE = (1280, 720)
"""The canvas size assumed before a browser has said [px]."""


@dataclass
class ClientCamera:
    """What the app knows of one browser's camera."""

    view: View | None = None
    """The view the app last gave it (None before it has given one)."""
    framed_for: tuple[int, int] | None = None
    """The canvas size (width, height) that view was framed for [px]."""
    moved: bool = False
    """Whether its user has moved the camera since the app last set it."""
    awaiting_until: float | None = None
    """Until when (monotonic) poses it reports may predate the app's view [s]."""


def canvas_size(client: viser.ClientHandle) -> tuple[int, int]:
    """A browser's canvas size (1280 × 720 before it has said) [px]."""
    try:
        w, h = int(client.camera.image_width), int(client.camera.image_height)
    except Exception:
        w = h = 0
    return (w, h) if w > 16 and h > 16 else DEFAULT_SIZE


def client_view(client: viser.ClientHandle) -> View:
    """Where a browser's camera is now."""
    cam = client.camera
    return View(
        tuple(map(float, cam.position)),
        tuple(map(float, cam.look_at)),
        float(cam.fov),
        tuple(map(float, cam.up_direction)),
    )


class Cameras:
    """Every browser's camera: framing new moves, following its user's orbits."""

    def __init__(
        self,
        server: viser.ViserServer,
        case: Case,
        latest: Callable[[], Snapshot | None],
    ) -> None:
        """Frame ``case``'s move for new browsers; ``latest`` gives the published snapshot."""
        self.server = server
        self._robot: RobotParams = case.scenario.robot
        self._latest = latest
        self._lock = threading.RLock()
        self._clients: dict[int, ClientCamera] = {}
        sc = case.scenario
        self.default_view = frame_motion(
            {"chord": np.stack([sc.start_world, sc.goal_world])}, sc.start, sc.goal, sc.robot
        )
        self._set_initial_camera(self.default_view)
        self._framer: LatestWorker[Snapshot, None] = LatestWorker(
            self._reframe, lambda snap, _, __: None, lambda snap, exc: None
        )
        server.on_client_connect(self._on_connect)
        server.on_client_disconnect(self._on_disconnect)

    # --- what tests and other rooms ask -------------------------------------------------------

    def state(self, client_id: int) -> ClientCamera | None:
        """The camera state of a connected browser (None for one not connected, or gone)."""
        with self._lock:
            return self._clients.get(client_id)

    def view_of(self, client_id: int) -> View | None:
        """The view the app last gave a browser (None before it has given one)."""
        with self._lock:
            cam = self._clients.get(client_id)
            return None if cam is None else cam.view

    def moved(self, client_id: int) -> bool:
        """Whether a browser's user has moved its camera since the app last set it."""
        with self._lock:
            cam = self._clients.get(client_id)
            return cam is not None and cam.moved

    def motion_view(self, snap: Snapshot | None, width: int, height: int) -> View:
        """The default view of a snapshot's move for a canvas of ``width`` × ``height``."""
        if snap is None:
            return self.default_view
        sc = snap.case.scenario
        paths = {n: t.p for n, t in snap.trajectories.items() if t is not None}
        return frame_motion(paths, sc.start, sc.goal, sc.robot, width, height)

    # --- actions ------------------------------------------------------------------------------

    def apply_view(self, client: viser.ClientHandle, view: View) -> None:
        """Point a browser's camera (and remember that the app, not its user, moved it); a
        browser that has left is not brought back."""
        cam = self.state(client.client_id)
        if cam is None:
            return
        with self._lock:
            cam.view, cam.moved = view, False
            cam.awaiting_until = time.monotonic() + ECHO_WAIT
        try:
            with client.atomic():
                client.camera.up_direction = view.up
                client.camera.fov = view.fov
                client.camera.position = view.eye
                client.camera.look_at = view.target
        except Exception:  # a browser closing harms nothing
            log.debug("could not set a client's camera", exc_info=True)

    def frame(
        self,
        client: viser.ClientHandle | None,
        snap: Snapshot | None = None,
        views: dict[tuple[int, int], View] | None = None,
        *,
        asked: bool = True,
    ) -> None:
        """Give a browser the view of ``snap``'s move (default: the latest) for its canvas.

        ``views`` holds views already made, by canvas size. A view the user did not ask for
        (``asked=False``) is dropped if they moved the camera while it was being made."""
        cam = None if client is None else self.state(client.client_id)
        if client is None or cam is None:  # no browser, or one that has left
            return
        size = canvas_size(client)
        with self._lock:
            cam.framed_for = size
        views = {} if views is None else views
        if size not in views:
            views[size] = self.motion_view(snap or self._latest(), *size)
        if not asked and cam.moved:
            return
        self.apply_view(client, views[size])

    def show_robot(self, client: viser.ClientHandle | None) -> None:
        """Show a browser the whole frame (a view its user asked for: kept)."""
        if client is None:
            return
        with self._lock:
            robot = self._robot
        self.apply_view(client, whole_robot(robot, *canvas_size(client)))
        cam = self.state(client.client_id)
        if cam is not None:
            with self._lock:
                cam.moved = True

    def follow_next_move(self, client: viser.ClientHandle) -> None:
        """Frame the next move published for this browser, even if its user had moved the
        camera (an atlas point clicked in the whole-frame view: its move is what they want to
        see next)."""
        cam = self.state(client.client_id)
        if cam is not None:
            with self._lock:
                cam.moved = False

    def new_move(self, snap: Snapshot) -> None:
        """A new move was published: frame it (on the framing thread, newest move only)."""
        self._framer.submit(snap)

    def set_robot(self, robot: RobotParams) -> None:
        """Another robot is drawn: "Show the whole robot" shows it from now on."""
        with self._lock:
            self._robot = robot

    def new_robot(self, snap: Snapshot) -> None:
        """Another robot's first snapshot was published: every browser's view is framed again,
        even one its user had moved (that view looked at a frame that is gone)."""
        with self._lock:
            for cam in self._clients.values():
                cam.moved = False
        self.set_robot(snap.case.scenario.robot)
        self._framer.submit(snap)

    def wait_idle(self, timeout: float) -> bool:
        """Block until no framing is pending; False on timeout."""
        return self._framer.wait_idle(timeout)

    def stop(self) -> None:
        """End the framing thread."""
        self._framer.stop()

    # --- inside -------------------------------------------------------------------------------

    def _set_initial_camera(self, view: View) -> None:
        cam = self.server.initial_camera
        cam.up, cam.fov = view.up, view.fov
        cam.position, cam.look_at = view.eye, view.target

    def _reframe(self, snap: Snapshot) -> None:
        """Frame a new move for every browser whose user has not moved the camera; tell the
        others how to."""
        self.default_view = self.motion_view(snap, *DEFAULT_SIZE)
        self._set_initial_camera(self.default_view)
        views = {DEFAULT_SIZE: self.default_view}
        for client in list(self.server.get_clients().values()):
            if self.moved(client.client_id):
                notices.notify(
                    client,
                    "The move changed",
                    "Your view is kept: “Frame the motion” (View & export) shows the new move.",
                    auto_close=6.0,
                )
            else:
                self.frame(client, snap, views, asked=False)

    def _on_connect(self, client: viser.ClientHandle) -> None:
        """Frame the motion for every new browser (and follow its camera from then on)."""
        with self._lock:
            self._clients.setdefault(client.client_id, ClientCamera())
        client.camera.on_update(self._on_camera)
        self.frame(client, asked=False)

    def _on_disconnect(self, client: viser.ClientHandle) -> None:
        with self._lock:
            self._clients.pop(client.client_id, None)

    async def _on_camera(self, camera: viser.CameraHandle) -> None:
        """A browser's camera changed: by its user, unless it is where the app put it.

        On viser's event loop, so each call sees the pose its own message carried, in order.
        Until the browser reports the app's view (or ``ECHO_WAIT`` passes) what it reports was
        sent before the view arrived — the page's own start-up poses — not its user's."""
        cid = camera.client.client_id
        with self._lock:
            cam = self._clients.get(cid)
        if cam is None or cam.view is None:
            return
        pose = (np.array(camera.position), np.array(camera.look_at))
        at_view = _same_pose(pose, _pose(cam.view))
        size = canvas_size(camera.client)
        if (
            cam.framed_for is not None
            and _aspect_changed(size, cam.framed_for)
            and not cam.moved
            and (at_view or cam.awaiting_until is not None)
        ):
            # the canvas is not the shape the view was framed for (the page's first report, or
            # a resized window) and still shows the app's view, not a drag: frame it again,
            # off the event loop (it takes ~0.1 s). Only the shape counts: viser lowers the
            # canvas's resolution when frames are slow (1280 × 720 reported as 1120 × 630)
            cam.framed_for = size
            await asyncio.get_running_loop().run_in_executor(
                None, partial(self.frame, camera.client, asked=False)
            )
            return
        due = cam.awaiting_until
        if due is not None:
            if at_view or time.monotonic() > due:
                cam.awaiting_until = None
            if at_view or time.monotonic() <= due:
                return
        if not at_view:
            cam.moved = True


def _aspect_changed(a: tuple[int, int], b: tuple[int, int]) -> bool:
    """Whether two canvas sizes (width, height) differ in shape by more than 1 %."""
    return abs(a[0] / a[1] - b[0] / b[1]) > 0.01 * (b[0] / b[1])


def _pose(view: View) -> tuple[FloatArray, FloatArray]:
    return np.asarray(view.eye, float), np.asarray(view.target, float)


def _same_pose(a: tuple[FloatArray, FloatArray], b: tuple[FloatArray, FloatArray]) -> bool:
    """Camera poses (eye, target) equal to a thousandth of the viewing distance."""
    scale = max(float(np.linalg.norm(b[0] - b[1])), 1e-6)
    return bool(
        np.linalg.norm(a[0] - b[0]) <= 1e-3 * scale and np.linalg.norm(a[1] - b[1]) <= 1e-3 * scale
    )


__all__ = ["ECHO_WAIT", "Cameras", "ClientCamera", "canvas_size", "client_view"]
