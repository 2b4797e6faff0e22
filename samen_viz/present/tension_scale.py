"""The cables' tension colours: a sequential map from light grey (the least tension of the
motion shown) to dark magenta (its greatest), and the scale's ticks. The map is used for
nothing else (the atlas colours points with viridis and a brown–white–teal diverging map), and
its lightness falls monotonically, so it reads in grey and in every colour vision."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

TENSION_MAP = ("#b4b4b4", "#c59cc0", "#b8679f", "#952f7d", "#6a0a5a")
"""Light grey → dark magenta, at five evenly spaced stops (the least tension first)."""


def _stops() -> NDArray[np.float64]:
    return np.array([[int(c[i : i + 2], 16) for i in (1, 3, 5)] for c in TENSION_MAP], float)


def tension_map(frac: ArrayLike) -> NDArray[np.uint8]:
    """RGB (N, 3) of fractions along the map (0 its first stop, 1 its last; clipped)."""
    stops = _stops()
    x = np.clip(np.atleast_1d(np.asarray(frac, dtype=float)), 0.0, 1.0) * (len(stops) - 1)
    i = np.minimum(np.floor(x).astype(int), len(stops) - 2)
    f = (x - i)[:, None]
    return np.round(stops[i] * (1.0 - f) + stops[i + 1] * f).astype(np.uint8)


@dataclass(frozen=True)
class TensionScale:
    """What the cables' colours span: the shown motion's tensions, and the robot's limits."""

    lo: float
    """The least tension of the motion shown (the map's first colour) [N]."""
    hi: float
    """Its greatest (the map's last colour) [N]."""
    t_min: float
    """The robot's least tension T_min [N]."""
    t_max: float
    """The robot's greatest tension T_max [N]."""

    @property
    def ticks(self) -> tuple[float, float, float]:
        """The labelled ticks: least, middle, greatest [N]."""
        return (self.lo, 0.5 * (self.lo + self.hi), self.hi)

    def text(self, value: float) -> str:
        """A tick as people read it: to the digits the span needs ("12.4 N", "860 N")."""
        span = max(self.hi - self.lo, 1e-9)
        decimals = max(0, 1 - math.floor(math.log10(span)))
        return f"{value:.{decimals}f} N"

    def colors(self, tensions: ArrayLike) -> NDArray[np.uint8]:
        """RGB (N, 3) of tensions: ``lo`` the map's first colour, ``hi`` its last, tensions
        beyond drawn at the ends."""
        t = np.asarray(tensions, dtype=float)
        return tension_map((t - self.lo) / max(self.hi - self.lo, 1e-12))


def tension_scale(tensions: ArrayLike | None, t_min: float, t_max: float) -> TensionScale:
    """The scale of a motion's tensions (any shape; all cables, all samples): from their least
    to their greatest — the robot's limits without a motion, or a 1 N span round a motion that
    holds one tension."""
    if tensions is None or np.size(tensions) == 0:
        return TensionScale(t_min, t_max, t_min, t_max)
    t = np.asarray(tensions, dtype=float)
    lo, hi = float(np.min(t)), float(np.max(t))
    if hi - lo < 1e-9:
        lo, hi = lo - 0.5, hi + 0.5
    return TensionScale(lo, hi, t_min, t_max)


__all__ = ["TENSION_MAP", "TensionScale", "tension_map", "tension_scale"]
