"""The Atlas tab's points: how big they are drawn (a few pixels in the whole-frame view the
atlas is shown in), the larger invisible balls that take the clicks, and the one a click's ray
picks. NumPy (and SciPy's KD-tree) only, no viser: the tab draws what this decides.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from samen_viz.app.view import View

FloatArray = NDArray[np.float64]

POINT_PX = 3.5
"""An atlas point's drawn radius in the whole-frame view of a :data:`SIZED_FOR` canvas [px]
(at the frame's centre; nearer points are drawn larger, as viser sizes points in metres)."""

SIZED_FOR = (800, 720)
"""The canvas the points are sized for [px]: the 3-D view between the panels of a
1280 × 720 window."""

MAX_SHARE = 0.3
"""A point's radius is at most this share of the points' median spacing (a dense atlas's
points stay apart)."""

CLICK_RADII = 2.0
"""The invisible ball that takes a point's clicks, in drawn radii (at most half the spacing):
a 7 px dot is hard to hit."""

PICK_REACH = 2.5
"""How far from a point's centre a click's ray may pass and still pick it, in click radii."""


def metres_per_px(view: View, height: int) -> float:
    """The size of a pixel at the target of ``view`` in a picture ``height`` px high [m]."""
    distance = float(np.linalg.norm(np.subtract(view.eye, view.target)))
    return distance * math.tan(0.5 * view.fov) / (0.5 * height)


def spacing(points: FloatArray) -> float:
    """The points' median distance to their nearest neighbour [m] (inf for fewer than two)."""
    if len(points) < 2:
        return math.inf
    from scipy.spatial import cKDTree

    dist, _ = cKDTree(points).query(points, k=2)
    return float(np.median(dist[:, 1]))


def point_radius(points: FloatArray, m_per_px: float) -> float:
    """The drawn radius of the atlas's points [m]: :data:`POINT_PX` pixels of ``m_per_px``
    metres (the whole-frame view's), at most :data:`MAX_SHARE` of their spacing."""
    return float(min(POINT_PX * m_per_px, MAX_SHARE * spacing(points)))


def click_radius(points: FloatArray, radius: float) -> float:
    """The radius of the invisible balls that take the clicks [m]: :data:`CLICK_RADII`
    drawn radii, at most half the points' spacing (so that neighbours' balls do not overlap)."""
    return float(min(CLICK_RADII * radius, 0.5 * spacing(points)))


def pick(
    points: FloatArray,
    origin: FloatArray,
    direction: FloatArray,
    radius: float,
    allowed: NDArray[np.bool_] | None = None,
) -> int | None:
    """The point a click's ray picks: the first ball of ``radius`` it passes through, else
    the nearest to the ray within :data:`PICK_REACH` radii, in front of the camera; only
    among the ``allowed`` points (default: all); None if none."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    rel = points - np.asarray(origin, dtype=float)
    along = rel @ d
    off = np.linalg.norm(rel - along[:, None] * d, axis=1)
    ok = (along > 0.0) & (off <= PICK_REACH * radius)
    if allowed is not None:
        ok &= allowed
    if not np.any(ok):
        return None
    hit = ok & (off <= radius)
    pool = np.flatnonzero(hit if np.any(hit) else ok)
    key = along[pool] if np.any(hit) else off[pool]
    return int(pool[np.argmin(key)])


__all__ = [
    "CLICK_RADII",
    "MAX_SHARE",
    "PICK_REACH",
    "POINT_PX",
    "SIZED_FOR",
    "click_radius",
    "metres_per_px",
    "pick",
    "point_radius",
    "spacing",
]
