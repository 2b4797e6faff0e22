"""The Atlas tab's points near the planned move: faded, so that the move reads among them.

A point is *near* the move by its distance to the move's paths, or — when it lies between
the move and the camera of the atlas's whole-frame view — by its distance to the lines of
sight from the move to that camera (points there are drawn over the move however far from it
they are). Points within :data:`HIDE_RADII` drawn radii of it are not drawn (they would cover
it in that view), nor clicked; out to the fade's reach the others are drawn smaller and paler,
the nearer the paler; beyond it, as they are. NumPy only, no viser.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

HIDE_RADII = 2.5
"""Points nearer the move (or its lines of sight) than this many drawn radii are not drawn: a
point's disc and half the move's line then clear each other in the whole-frame view."""

REACH_MOVES = 4.0
"""The fade reaches this many times the move's size (its bounding box's diagonal) from it..."""

REACH_RADII = (12.0, 40.0)
"""... but at least and at most this many drawn radii."""

PALEST = 0.8
"""How far towards white the colour of the nearest drawn point goes (0: as it is, 1: white)."""

FADED_SIZE = 0.5
"""A faded point's drawn radius, as a share of the others'."""

BACKGROUND = (255, 255, 255)
"""What a faded colour goes towards: the scene's white."""


@dataclass(frozen=True)
class Fade:
    """How faded each atlas point is."""

    amount: FloatArray
    """0 (as it is) to 1 (the palest, next to the hidden ones), per point. Shape (N,)."""
    hidden: NDArray[np.bool_]
    """Not drawn and not clicked (it would cover the move). Shape (N,)."""

    @property
    def vivid(self) -> NDArray[np.bool_]:
        """Drawn as they are."""
        return ~self.hidden & (self.amount <= 0.0)

    @property
    def faded(self) -> NDArray[np.bool_]:
        """Drawn smaller and paler."""
        return ~self.hidden & (self.amount > 0.0)

    @staticmethod
    def none(n: int) -> Fade:
        """No point faded (no move shown)."""
        return Fade(np.zeros(n), np.zeros(n, dtype=bool))


def _to_segments(points: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Each point's distance to the nearest of the segments a_k → b_k. Shapes (N, 3), (K, 3),
    (K, 3) → (N,)."""
    ab = b - a
    rel = points[:, None, :] - a[None]
    t = np.einsum("nkd,kd->nk", rel, ab) / np.maximum(np.sum(ab * ab, axis=1), 1e-300)
    nearest = a[None] + np.clip(t, 0.0, 1.0)[..., None] * ab[None]
    return np.min(np.linalg.norm(points[:, None, :] - nearest, axis=2), axis=1)


def move_distance(
    points: FloatArray, paths: Sequence[FloatArray], eyes: Sequence[Sequence[float]] = ()
) -> FloatArray:
    """Each point's distance to the move [m]: to the nearest of its paths' polylines, or to a
    line of sight from one of their samples to one of ``eyes`` if nearer. Shape (N,)."""
    pts = np.asarray(points, dtype=float)
    lines = [np.asarray(p, dtype=float) for p in paths if len(p)]
    if not lines or not len(pts):
        return np.full(len(pts), np.inf)
    lines = [p[:: max(1, len(p) // 100)] if len(p) > 200 else p for p in lines]
    a = np.vstack([p[:-1] if len(p) > 1 else p for p in lines])
    b = np.vstack([p[1:] if len(p) > 1 else p for p in lines])
    d = _to_segments(pts, a, b)
    samples = np.vstack(lines)
    for eye in eyes:
        d = np.minimum(d, _to_segments(pts, samples, np.broadcast_to(eye, samples.shape)))
    return d


def fade_near(
    points: FloatArray,
    paths: Sequence[FloatArray],
    radius: float,
    eyes: Sequence[Sequence[float]] = (),
) -> Fade:
    """How faded each point is near a move's ``paths`` (each (K, 3) [m]), for points drawn
    ``radius`` [m] and the whole-frame view's camera at each of ``eyes`` [m]."""
    pts = np.asarray(points, dtype=float)
    lines = [np.asarray(p, dtype=float) for p in paths if len(p)]
    if not lines:
        return Fade.none(len(pts))
    every = np.vstack(lines)
    size = float(np.linalg.norm(np.ptp(every, axis=0)))
    lo, hi = REACH_RADII
    reach = float(np.clip(REACH_MOVES * size, lo * radius, hi * radius))
    hide = HIDE_RADII * radius
    d = move_distance(pts, lines, eyes)
    amount = np.clip((reach - d) / (reach - hide), 0.0, 1.0)
    return Fade(amount, d <= hide)


def faded_colors(colors: NDArray[np.uint8], amount: FloatArray) -> NDArray[np.uint8]:
    """Colours taken towards :data:`BACKGROUND` by ``amount`` × :data:`PALEST`."""
    w = (PALEST * np.asarray(amount, dtype=float))[:, None]
    rgb = np.asarray(colors, dtype=float) * (1.0 - w) + np.asarray(BACKGROUND, float) * w
    return np.round(rgb).astype(np.uint8)


__all__ = [
    "BACKGROUND",
    "FADED_SIZE",
    "HIDE_RADII",
    "PALEST",
    "REACH_MOVES",
    "REACH_RADII",
    "Fade",
    "fade_near",
    "faded_colors",
    "move_distance",
]
