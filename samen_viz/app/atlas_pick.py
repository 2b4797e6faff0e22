"""The Atlas tab's points as balls: their radius (a share of the points' spacing) and the one a
click's ray picks. NumPy (and SciPy's KD-tree) only, no viser: the tab draws what this decides.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

POINT_SIZE = (0.25, 0.04, 0.25)
"""An atlas point's ball: its radius is this share of the points' median spacing, within these
bounds [m] (0.125 m on a grid of 0.5 m spacing)."""

PICK_REACH = 2.5
"""How far from a point's centre a click's ray may pass and still pick it, in radii."""


def point_radius(points: FloatArray) -> float:
    """The radius of the atlas's balls: a share of the median distance between neighbours."""
    share, lo, hi = POINT_SIZE
    if len(points) < 2:
        return hi
    from scipy.spatial import cKDTree

    dist, _ = cKDTree(points).query(points, k=2)
    return float(np.clip(share * np.median(dist[:, 1]), lo, hi))


def pick(
    points: FloatArray, origin: FloatArray, direction: FloatArray, radius: float
) -> int | None:
    """The point a click's ray picks: the first ball of ``radius`` it passes through, else
    the nearest to the ray within :data:`PICK_REACH` radii, in front of the camera; None if
    none."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    rel = points - np.asarray(origin, dtype=float)
    along = rel @ d
    off = np.linalg.norm(rel - along[:, None] * d, axis=1)
    ok = (along > 0.0) & (off <= PICK_REACH * radius)
    if not np.any(ok):
        return None
    hit = ok & (off <= radius)
    pool = np.flatnonzero(hit if np.any(hit) else ok)
    key = along[pool] if np.any(hit) else off[pool]
    return int(pool[np.argmin(key)])


__all__ = ["PICK_REACH", "POINT_SIZE", "pick", "point_radius"]
