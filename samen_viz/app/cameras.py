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
from dataclasses import dataclass, field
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

RESHAPES = 3
"""How many times :meth:`Cameras.frame` frames a canvas again that changed shape meanwhile."""

ECHOES = 4
"""How many of the poses the app gave a browser are known as its echoes."""

LOWERED = (0.75, 0.875)
"""The fractions of a canvas's pixels viser draws while frames are slow: its renderer's pixel
ratio is the device's times 0.75 + 0.25 k, k stepping by 0.5 from 1 to 0 (viser 1.1.1's
``AdaptiveDprMonitor``); the camera reports the drawn size (``canvas.width``)."""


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
    canvas: tuple[int, int] | None = None
    """The canvas's own size (width, height) [px]: what it reports, but for viser's lowered
    resolution of slow frames (:func:`full_canvas`); None before it has said."""
    echoes: list[tuple[FloatArray, FloatArray]] = field(default_factory=list)
    """Poses (eye, target) the page was put at — its start-up camera and the app's last
    views (:data:`ECHOES`): one of them reported, however late, is an echo, not its user."""


def reported_size(client: viser.ClientHandle) -> tuple[int, int] | None:
    """The canvas size a browser last reported (None before it has said) [px]."""
    try:
        w, h = int(client.camera.image_width), int(client.camera.image_height)
    except Exception:
        return None
    return (w, h) if w > 16 and h > 16 else None


def canvas_size(client: viser.ClientHandle) -> tuple[int, int]:
    """A browser's canvas size as it reports it (1280 × 720 before it has said) [px]."""
    return reported_size(client) or DEFAULT_SIZE


def full_canvas(known: tuple[int, int] | None, reported: tuple[int, int]) -> tuple[int, int]:
    """A canvas's own size [px], from the one known before and the one it reports now.

    While frames are slow viser draws the canvas at a fraction of its pixels (:data:`LOWERED`)
    and reports that: a report of the known canvas's shape at one of those fractions (to a
    pixel: the browser rounds down) is the same canvas, lowered; any other is the canvas now
    (a resized window, or the resolution back up).
    """
    if known is not None:
        w, h = known
        for k in LOWERED:
            if abs(reported[0] - w * k) <= 1.0 and abs(reported[1] - h * k) <= 1.0:
                return known
    return reported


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
        self._default = frame_motion(
            {"chord": np.stack([sc.start_world, sc.goal_world])}, sc.start, sc.goal, sc.robot
        )
        self._default_for: Snapshot | None = None
        """The move ``_default`` is not yet made for (None: it is up to date)."""
        self._set_initial_camera(self._default)
        self._framer: LatestWorker[Snapshot, None] = LatestWorker(
            self._reframe, lambda snap, _, __: None, lambda snap, exc: None
        )
        server.on_client_connect(self._on_connect)
        server.on_client_disconnect(self._on_disconnect)

    # --- what tests and other rooms ask -------------------------------------------------------

    @property
    def default_view(self) -> View:
        """The latest move's view for a canvas of ``DEFAULT_SIZE`` (new browsers start from
        it, a recording without a view uses it): made when first asked for after a move,
        unless a browser of that size had it made already — framing a move costs a tenth of
        a second of the GIL that the next change's plan needs."""
        with self._lock:
            snap, view = self._default_for, self._default
        if snap is not None:
            view = self.motion_view(snap, *DEFAULT_SIZE)
            self._set_default(snap, view)
        return view

    def _set_default(self, snap: Snapshot, view: View) -> None:
        with self._lock:
            if self._default_for is not snap:  # a newer move came meanwhile
                return
            self._default, self._default_for = view, None
        self._set_initial_camera(view)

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

    def canvas_of(self, client: viser.ClientHandle) -> tuple[int, int]:
        """A browser's canvas at its own resolution [px] (:func:`full_canvas`; for a browser
        the room has not seen report, what it reports, 1280 × 720 before it has said)."""
        with self._lock:
            cam = self._clients.get(client.client_id)
            known = None if cam is None else cam.canvas
        now = reported_size(client)
        if now is None:
            return known or DEFAULT_SIZE
        return full_canvas(known, now)

    def showing(self, client: viser.ClientHandle) -> bool:
        """Whether a browser reports the view the app last gave it (to a thousandth of the
        viewing distance)."""
        view = self.view_of(client.client_id)
        try:
            pose = (np.array(client.camera.position), np.array(client.camera.look_at))
        except Exception:  # a browser closing
            return False
        return view is not None and _same_pose(pose, _pose(view))

    def framed(self, client: viser.ClientHandle) -> bool:
        """Whether a browser shows the view the app framed for the shape its canvas has (a new
        page's start-up framing is done)."""
        cam = self.state(client.client_id)
        with self._lock:
            framed_for = None if cam is None else cam.framed_for
        return (
            framed_for is not None
            and not _aspect_changed(canvas_size(client), framed_for)
            and self.showing(client)
        )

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
            cam.echoes = [*cam.echoes, _pose(view)][-ECHOES:]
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
        views = {} if views is None else views
        for _ in range(RESHAPES):
            size = canvas_size(client)
            with self._lock:
                cam.framed_for = size
            if size not in views:
                views[size] = self.motion_view(snap or self._latest(), *size)
            if not asked and cam.moved:
                return
            self.apply_view(client, views[size])
            # a canvas that changed shape while the view was being made (a new page docking
            # its panels) reported it before there was a view to compare it with: again
            if not _aspect_changed(canvas_size(client), size):
                return

    def hold_view(self, client: viser.ClientHandle, view: View) -> None:
        """Point a browser's camera at a view its user asked for: kept, as an orbit of theirs
        is (neither a new move nor a canvas of another shape frames it again)."""
        self.apply_view(client, view)
        cam = self.state(client.client_id)
        if cam is not None:
            with self._lock:
                cam.moved = True

    def show_robot(self, client: viser.ClientHandle | None) -> None:
        """Show a browser the whole frame (a view its user asked for: kept)."""
        if client is None:
            return
        with self._lock:
            robot = self._robot
        self.hold_view(client, whole_robot(robot, *canvas_size(client)))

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
        with self._lock:
            self._default_for = snap
        views: dict[tuple[int, int], View] = {}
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
        if DEFAULT_SIZE in views:  # made for a browser of that size: the default too
            self._set_default(snap, views[DEFAULT_SIZE])

    def _on_connect(self, client: viser.ClientHandle) -> None:
        """Frame the motion for every new browser (and follow its camera from then on)."""
        with self._lock:
            # viser counts a browser as connected after its first camera message: its canvas
            cam = self._clients.setdefault(client.client_id, ClientCamera())
            cam.canvas = reported_size(client)
            initial = self.server.initial_camera
            cam.echoes = [(np.array(initial.position), np.array(initial.look_at))]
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
        size = canvas_size(camera.client)
        now = reported_size(camera.client)
        if now is not None:
            with self._lock:
                cam.canvas = full_canvas(cam.canvas, now)
        pose = (np.array(camera.position), np.array(camera.look_at))
        at_view = _same_pose(pose, _pose(cam.view))
        # a pose the app put the page at before (its start-up camera, an earlier view) is the
        # page catching up, however late a busy machine delivers it: never its user's move
        echo = not at_view and any(_same_pose(pose, e) for e in cam.echoes)
        if (
            cam.framed_for is not None
            and _aspect_changed(size, cam.framed_for)
            and not cam.moved
            and (at_view or echo or cam.awaiting_until is not None)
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
        if echo:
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


__all__ = [
    "ECHO_WAIT",
    "LOWERED",
    "Cameras",
    "ClientCamera",
    "canvas_size",
    "client_view",
    "full_canvas",
    "reported_size",
]
