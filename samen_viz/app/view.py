"""Where the camera looks: a view that shows the motion, and the pinhole projection to check
what it shows. No viser here.

The three paths of a move are close together — for the paper preset the optimal path stays
within 7.5 mm of the straight line over a 0.5 m drop — so the default view is chosen, among
views roughly perpendicular to the vertical plane through start and goal and from a little to
well above, as the one that draws them furthest apart at the screenshot's size, with the motion
filling most of the frame. :func:`project` is the camera model of three.js (viser's renderer):
a pinhole with a vertical field of view.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from samen_viz.config import RobotParams

FloatArray = NDArray[np.float64]

FOV = math.radians(20.0)
"""Vertical field of view of the app's camera [rad]: narrow, so the camera stands back from a
half-metre move (at 30° it came within 0.3 m of the start and drew it three times the goal's
size)."""

FILL = 0.7
"""Share of the frame's width or height the motion fills: the rest is a margin of 15 % a
side, which holds the endpoint gizmo's arrows (a tenth of the frame's height, as
``scene.size_for`` scales it) clear of the canvas's edges and the panels beside them."""

MIN_EXTENT = 0.15
"""The least size the view frames round a move [m]: a shorter move (a goal 3 cm above the
start) is framed as if it spanned this much, so that its markers, sized to match
(``scene.marker_scale``), do not fill the view."""

MIN_SEPARATION_PX = 20.0
"""How far apart (at their widest) the default view must draw the optimal path and each of
the other two, in a 1280 × 720 picture [px]."""

SEPARATION_GOAL_PX = 1.2 * MIN_SEPARATION_PX
"""What the view search aims for: the required separation with a fifth to spare, for a
browser canvas a few pixels off the picture size and a plan re-solved from another start."""

ELEVATIONS = tuple(math.radians(e) for e in (15, 25, 35, 45, 50, 55))
"""Candidate view elevations above the horizontal [rad], lowest (most side-on) first."""

AZIMUTHS = tuple(math.radians(a) for a in (0, 15, -15, 30, -30, 40, -40))
"""Candidate turns away from the plane's normal [rad], most perpendicular first."""


@dataclass(frozen=True)
class View:
    """A camera pose: where it is, what it looks at, its vertical field of view."""

    eye: tuple[float, float, float]
    """Camera position [m]."""
    target: tuple[float, float, float]
    """The point looked at [m]."""
    fov: float = FOV
    """Vertical field of view [rad]."""
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    """World up."""


def project(points: FloatArray, view: View, width: int, height: int) -> FloatArray:
    """Pixel coordinates (x right, y down) of world points seen by ``view`` in a picture of
    ``width`` × ``height`` px. Shape (K, 2); points behind the camera give NaN."""
    eye, target = np.asarray(view.eye, float), np.asarray(view.target, float)
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, np.asarray(view.up, float))
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    d = np.asarray(points, float) - eye
    x, y, z = d @ right, d @ up, d @ forward
    f = 0.5 * height / math.tan(0.5 * view.fov)
    with np.errstate(divide="ignore", invalid="ignore"):
        px = np.stack([0.5 * width + f * x / z, 0.5 * height - f * y / z], axis=-1)
    px[z <= 0] = np.nan
    return px


def separation(a: FloatArray, b: FloatArray) -> float:
    """How far apart two drawn curves are at their widest: the largest distance from a point
    of ``a`` to the polyline ``b`` [px] (a directed Hausdorff distance)."""
    seg0, seg1 = b[:-1], b[1:]
    ab = seg1 - seg0
    t = np.einsum("ksd,sd->ks", a[:, None, :] - seg0[None], ab) / np.maximum(
        np.sum(ab * ab, axis=1), 1e-300
    )
    nearest = seg0[None] + np.clip(t, 0.0, 1.0)[..., None] * ab[None]
    return float(np.max(np.min(np.linalg.norm(a[:, None, :] - nearest, axis=2), axis=1)))


def _plane_axes(start: FloatArray, goal: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Horizontal unit vector along the chord, and the plane's horizontal normal."""
    chord = np.asarray(goal, float) - np.asarray(start, float)
    chord[2] = 0.0
    length = float(np.linalg.norm(chord))
    e_h = chord / length if length > 1e-9 else np.array([1.0, 0.0, 0.0])
    return e_h, np.array([-e_h[1], e_h[0], 0.0])


_GRID = 24
"""Distances tried at once per refinement of :func:`_least_distances`."""


def _least_distances(
    x: FloatArray,
    y: FloatArray,
    w: FloatArray,
    f: float,
    width: int,
    height: int,
    lo: FloatArray,
    hi: FloatArray,
) -> FloatArray:
    """For each view (rows of x, y, w: the points in its camera axes), the least camera
    distance d in (lo, hi] at which the points fill at most ``FILL`` of the picture, to 1e-10
    relative. The drawn extent shrinks as d grows, so each round tries ``_GRID`` distances
    spaced evenly in log d at once and keeps the bracket where it crosses."""
    lo, hi = lo.astype(float).copy(), hi.astype(float).copy()
    rows = np.arange(len(lo))
    while np.any(hi / lo > 1.0 + 1e-10):
        t = np.linspace(0.0, 1.0, _GRID)
        d = np.exp(np.log(lo)[:, None] + t[None] * np.log(hi / lo)[:, None])  # (V, G)
        d[:, -1] = hi  # the bracket's end exactly (it fits)
        depth = d[:, :, None] - w[:, None, :]  # (V, G, K)
        u, v = f * x[:, None, :] / depth, f * y[:, None, :] / depth
        fits = np.maximum(np.ptp(u, axis=2) / width, np.ptp(v, axis=2) / height) <= FILL
        fits[:, -1] = True
        k = np.argmax(fits, axis=1)
        done = k == 0
        k = np.maximum(k, 1)
        lo, hi = np.where(done, d[:, 0], d[rows, k - 1]), d[rows, k]
        hi = np.where(done, d[:, 0], hi)
    return hi


def _fitted_many(
    points: FloatArray,
    target: FloatArray,
    directions: FloatArray,
    width: int,
    height: int,
    fov: float,
) -> list[View]:
    """For each of ``directions`` (V, 3; from the target to the eye) the view that centres
    the points and has them fill ``FILL`` of the frame, all views at once. In camera axes a
    point at offset o from the target has depth d − o·direction at distance d, so its pixel is
    an explicit function of d: search it (:func:`_least_distances`), centre the drawn extent
    by moving across the view, and again (the move changes the perspective a little)."""
    dirs = np.asarray(directions, float)
    right = np.cross(-dirs, np.array([0.0, 0.0, 1.0]))
    right /= np.linalg.norm(right, axis=1, keepdims=True)
    up = np.cross(right, -dirs)
    f = 0.5 * height / math.tan(0.5 * fov)
    centre = np.tile(np.asarray(target, float), (len(dirs), 1))
    far = max(1e3, 20.0 * float(np.max(np.ptp(points, axis=0))))
    for _ in range(4):
        o = points[None] - centre[:, None, :]  # (V, K, 3)
        x = np.einsum("vkd,vd->vk", o, right)
        y = np.einsum("vkd,vd->vk", o, up)
        w = np.einsum("vkd,vd->vk", o, dirs)
        # 1 km, as it always was, unless the points span over 50 m (the paper: 12 m at most)
        lo = np.max(w, axis=1) + 1e-3
        hi = _least_distances(x, y, w, f, width, height, lo, np.full(len(dirs), far))
        u, v = f * x / (hi[:, None] - w), f * y / (hi[:, None] - w)
        du, dv = 0.5 * (u.max(axis=1) + u.min(axis=1)), 0.5 * (v.max(axis=1) + v.min(axis=1))
        centre = centre + (du[:, None] * right + dv[:, None] * up) * (hi / f)[:, None]
    eyes = centre + hi[:, None] * dirs
    return [View(tuple(e), tuple(c), fov) for e, c in zip(eyes, centre, strict=True)]


def _fitted(
    points: FloatArray,
    target: FloatArray,
    direction: FloatArray,
    width: int,
    height: int,
    fov: float,
) -> View:
    """:func:`_fitted_many` for one direction."""
    return _fitted_many(points, target, np.asarray(direction, float)[None], width, height, fov)[0]


def frame_motion(
    paths: dict[str, FloatArray],
    start: Sequence[float],
    goal: Sequence[float],
    robot: RobotParams,
    width: int = 1280,
    height: int = 720,
) -> View:
    """The default view of a move: roughly perpendicular to the vertical plane through start
    and goal, from above, the motion filling most of the frame, looking from the side of the
    plane away from the frame's centre (so the frame is the backdrop). Among the candidate
    views the most side-on one that draws the optimal path ``SEPARATION_GOAL_PX`` from each of
    the others is taken, else the one that draws them furthest apart.

    Args:
        paths: points of each path (``"optimal"``, …) [m]; any may be missing.
        start, goal: the move's ends [m].
        robot: the robot (its frame's centre).
        width, height: the picture the separation is judged in [px].
    """
    start_w, goal_w = np.asarray(start, float), np.asarray(goal, float)
    decimated = {k: p[:: max(1, len(p) // 100)] for k, p in paths.items()}
    pts = np.vstack([start_w, goal_w, *decimated.values()])
    target = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    if float(np.linalg.norm(np.ptp(pts, axis=0))) < MIN_EXTENT:  # tiny: framed as MIN_EXTENT
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        pts = np.vstack([pts, target + 0.5 * MIN_EXTENT / math.sqrt(3.0) * corners])
    e_h, normal = _plane_axes(start_w, goal_w)
    centre = 0.5 * (robot.box_min + robot.box_max)
    if np.dot(centre - target, normal) > 0:  # look towards the frame's centre
        normal = -normal
    others = [k for k in decimated if k != "optimal"]
    directions = np.array(
        [
            math.cos(elevation) * (math.cos(azimuth) * normal + math.sin(azimuth) * e_h)
            + np.array([0.0, 0.0, math.sin(elevation)])
            for elevation in ELEVATIONS
            for azimuth in AZIMUTHS
        ]
    )
    if "optimal" not in decimated or not others:
        return _fitted(pts, target, directions[0], width, height, FOV)
    views = _fitted_many(pts, target, directions, width, height, FOV)
    best: tuple[float, View] | None = None
    for view in views:  # in order: the most side-on view that draws them apart
        drawn = {k: project(p, view, width, height) for k, p in decimated.items()}
        apart = min(separation(drawn["optimal"], drawn[k]) for k in others)
        if apart >= SEPARATION_GOAL_PX:
            return view
        if best is None or apart > best[0]:
            best = (apart, view)
    assert best is not None
    return best[1]


def whole_robot(robot: RobotParams, width: int = 1280, height: int = 720) -> View:
    """The whole frame, from a corner and above: its box up to the highest anchor."""
    lo, hi = robot.box_min, robot.box_max.copy()
    hi[2] = float(robot.anchors_world[:, 2].max())
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    target = 0.5 * (lo + hi)
    direction = np.array([0.55, -0.75, 0.45])
    return _fitted(corners, target, direction / np.linalg.norm(direction), width, height, FOV)


__all__ = [
    "FOV",
    "MIN_SEPARATION_PX",
    "SEPARATION_GOAL_PX",
    "View",
    "frame_motion",
    "project",
    "separation",
    "whole_robot",
]
