"""Geometric paths p(s) parameterized by arc length s ∈ [0, length].

A path gives, at any arc length, the point p(s) [m], the unit tangent p'(s) and the curvature
vector p''(s) [1/m]; the timing layer (:mod:`samen_viz.planning.retime`) needs nothing more.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PathSamples:
    """A path evaluated at some arc lengths."""

    s: FloatArray
    """Arc lengths [m]. Shape (K,)."""
    p: FloatArray
    """Points p(s) [m]. Shape (K, 3)."""
    dp: FloatArray
    """Tangents dp/ds (unit length) [-]. Shape (K, 3)."""
    ddp: FloatArray
    """Curvature vectors d²p/ds² [1/m]. Shape (K, 3)."""


@runtime_checkable
class GeometricPath(Protocol):
    """A curve from a start to a goal, parameterized by arc length."""

    @property
    def length(self) -> float:
        """Arc length from start to goal [m]."""
        ...

    def evaluate(self, s: ArrayLike) -> PathSamples:
        """Points, tangents and curvature vectors at arc lengths ``s`` in [0, length]."""
        ...

    def max_abs_tangent(self, s_lo: ArrayLike, s_hi: ArrayLike) -> FloatArray:
        """The largest |dp_i/ds| of each axis over each arc [s_lo_k, s_hi_k] (exact, not
        sampled: the speed bound must hold between grid points too). Shape (K, 3)."""
        ...


@dataclass(frozen=True)
class LinePath:
    """The straight segment from ``start`` to ``goal``."""

    start: tuple[float, float, float]
    """Start point [m]."""
    goal: tuple[float, float, float]
    """Goal point [m]."""

    @property
    def length(self) -> float:
        """Distance from start to goal [m]."""
        return float(np.linalg.norm(np.subtract(self.goal, self.start)))

    def evaluate(self, s: ArrayLike) -> PathSamples:
        """Points on the segment; the curvature is zero."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        start = np.asarray(self.start, dtype=float)
        e = (np.asarray(self.goal, dtype=float) - start) / self.length
        p = start + s[:, None] * e
        return PathSamples(s=s, p=p, dp=np.tile(e, (s.size, 1)), ddp=np.zeros_like(p))

    def max_abs_tangent(self, s_lo: ArrayLike, s_hi: ArrayLike) -> FloatArray:
        """The tangent is constant: |e_i| on every arc."""
        k = np.size(s_lo)
        e = np.subtract(self.goal, self.start) / self.length
        return np.tile(np.abs(e), (k, 1))


@dataclass(frozen=True)
class CycloidPath:
    """The cycloid of Eq. (2.17) in the vertical plane through start and goal.

    With θ the rolling angle, horizontal unit vector e_h from start towards goal and depth
    measured downwards,

        p(θ) = start + r (θ − sin θ) e_h − r (1 − cos θ) ẑ,   0 ≤ θ ≤ θ_end.

    Its arc length is s(θ) = 4 r (1 − cos(θ/2)) = 8 r sin²(θ/4), its unit tangent
    sin(θ/2) e_h − cos(θ/2) ẑ and its curvature vector
    (cos(θ/2) e_h + sin(θ/2) ẑ) / (4 r sin(θ/2)), which is singular at the cusp θ = 0; there
    the path is vertical and the rest condition b = ṡ² = 0 removes the curvature term, so the
    value 0 is returned.
    """

    start: tuple[float, float, float]
    """Start point, the cusp of the cycloid [m]."""
    e_h: tuple[float, float, float]
    """Horizontal unit vector from start towards goal."""
    r: float
    """Radius of the rolling circle [m]."""
    theta_end: float
    """Rolling angle at the goal [rad]."""

    @property
    def length(self) -> float:
        """Arc length from start to goal, 8 r sin²(θ_end/4) [m]."""
        return float(8.0 * self.r * np.sin(self.theta_end / 4.0) ** 2)

    def theta_of_s(self, s: ArrayLike) -> FloatArray:
        """Rolling angle θ at arc length s, the inverse of s(θ) [rad]."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        theta = 4.0 * np.arcsin(np.sqrt(s / (8.0 * self.r)).clip(0.0, 1.0))
        # arcsin is ill-conditioned near θ = 2π; the goal itself is known exactly.
        return np.where(s >= self.length, self.theta_end, theta)

    def point(self, theta: ArrayLike) -> FloatArray:
        """p(θ) of Eq. (2.17) [m]. Shape (K, 3)."""
        th = np.atleast_1d(np.asarray(theta, dtype=float))
        horiz = self.r * theta_minus_sin(th)
        depth = self.r * 2.0 * np.sin(th / 2.0) ** 2
        return (
            np.asarray(self.start)
            + horiz[:, None] * np.asarray(self.e_h)
            - depth[:, None] * np.array([0.0, 0.0, 1.0])
        )

    def evaluate(self, s: ArrayLike) -> PathSamples:
        """Points, unit tangents and curvature vectors at arc lengths ``s``."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        th = self.theta_of_s(s)
        e_h, z = np.asarray(self.e_h), np.array([0.0, 0.0, 1.0])
        half = th / 2.0
        dp = np.sin(half)[:, None] * e_h - np.cos(half)[:, None] * z
        with np.errstate(divide="ignore", invalid="ignore"):
            k = 1.0 / (4.0 * self.r * np.sin(half))
        k = np.where(np.isfinite(k), k, 0.0)
        ddp = k[:, None] * (np.cos(half)[:, None] * e_h + np.sin(half)[:, None] * z)
        return PathSamples(s=s, p=self.point(th), dp=dp, ddp=ddp)

    def max_abs_tangent(self, s_lo: ArrayLike, s_hi: ArrayLike) -> FloatArray:
        """The tangent is sin(θ/2) e_h − cos(θ/2) ẑ, θ increasing with s: sin(θ/2) rises to 1
        at θ = π and falls after, |cos(θ/2)| falls to 0 there and rises after, so each
        maximum is at an end of the arc, or 1 at θ = π for the horizontal part."""
        th_lo = self.theta_of_s(np.atleast_1d(s_lo))
        th_hi = self.theta_of_s(np.atleast_1d(s_hi))
        horiz = np.maximum(np.sin(th_lo / 2.0), np.sin(th_hi / 2.0))
        horiz = np.where((th_lo <= np.pi) & (np.pi <= th_hi), 1.0, horiz)
        vert = np.maximum(np.abs(np.cos(th_lo / 2.0)), np.abs(np.cos(th_hi / 2.0)))
        e_h = np.abs(np.asarray(self.e_h))
        return np.stack([horiz * e_h[0], horiz * e_h[1], vert], axis=-1)


def theta_minus_sin(theta: ArrayLike) -> FloatArray:
    """θ − sin θ without cancellation for small θ (a Taylor series below 0.5 rad)."""
    th = np.asarray(theta, dtype=float)
    small = np.abs(th) < 0.5
    t2 = th * th
    # θ³/6 − θ⁵/120 + θ⁷/5040 − …; 9 terms reach 1e-17 relative at θ = 0.5.
    series = np.zeros_like(th)
    term = th**3 / 6.0
    for k in range(9):
        series = series + term
        term = -term * t2 / ((2 * k + 4) * (2 * k + 5))
    return np.where(small, series, th - np.sin(th))
