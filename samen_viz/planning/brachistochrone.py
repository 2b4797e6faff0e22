"""The brachistochrone between two points: the cycloid of Eqs. (2.3)–(2.19).

A bead released at rest at A slides without friction under gravity to B in the least time
along the cycloid (2.17) through A and B in their vertical plane,

    ξ = r (θ − sin θ),   η = r (1 − cos θ),   0 ≤ θ ≤ θ_end ≤ 2π,

with ξ the horizontal distance from A towards B and η the depth below A. Given the horizontal
distance d and the drop h of B, θ_end solves (θ − sin θ)/(1 − cos θ) = d/h (monotone on
(0, 2π)), then r = h/(1 − cos θ_end). Along it the bead's speed is √(2 g η), Eq. (2.4), and
the time (2.6) has the closed form t = √(r/g) θ_end.

Edge cases: B straight below A degenerates to the vertical drop, t = √(2h/g); B at A's height
gives θ_end = 2π; B above A has no brachistochrone (a bead released at rest cannot rise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from samen_viz.config import GRAVITY, RobotParams
from samen_viz.outcome import Code, Outcome
from samen_viz.planning.paths import CycloidPath, GeometricPath, LinePath, theta_minus_sin

_VERTICAL_RATIO = 1e-6
"""Below this d/h the cycloid is taken as the vertical drop: it then strays less than
1e-6 h sideways and its time differs from √(2h/g) by ~1e-12 relative."""


@dataclass(frozen=True)
class Cycloid(Outcome):
    """The brachistochrone from a start to a goal, or why there is none (``ok``: it exists
    and stays inside the frame)."""

    code: Code
    """``Code.OK``, or why there is none (``ABOVE_START``, ``TOO_CLOSE``, ``BELOW_FLOOR``)."""
    reason: str | None
    """Why there is none, in words; None when ok."""
    r: float | None
    """Rolling-circle radius [m]; None for the vertical drop (r → ∞) or when not ok."""
    theta_end: float | None
    """Rolling angle at the goal [rad]; 0 for the vertical drop."""
    bead_time: float | None
    """Time of a frictionless bead released at rest, √(r/g) θ_end [s]."""
    lowest_z: float | None
    """Lowest height the curve reaches [m] (below the goal when θ_end > π)."""
    path: GeometricPath | None
    """The curve, parameterized by arc length; a :class:`LinePath` for the vertical drop."""

    @property
    def vertical(self) -> bool:
        """Whether the brachistochrone degenerated to the vertical drop."""
        return self.ok and self.r is None


def cycloid_angle(ratio: float) -> float:
    """θ_end in (0, 2π) with (θ − sin θ)/(1 − cos θ) = ratio = d/h > 0, to ~1e-15 [rad]."""
    if not ratio > 0.0:
        raise ValueError(f"ratio d/h must be > 0, got {ratio!r}")

    def residual(th: float) -> float:
        return float(theta_minus_sin(th)) / (2.0 * math.sin(th / 2.0) ** 2) - ratio

    lo = min(1.5 * ratio, 0.5)
    hi = 2.0 * math.pi - min(1.0, math.sqrt(2.0 * math.pi / ratio))
    return float(brentq(residual, lo, hi, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500))


def solve_cycloid(
    start: ArrayLike, goal: ArrayLike, robot: RobotParams | None = None, g: float = GRAVITY
) -> Cycloid:
    """The brachistochrone from ``start`` to ``goal`` (z up), Eqs. (2.17)–(2.18).

    Args:
        start: start point, the bead released at rest there [m].
        goal: goal point [m].
        robot: if given, a curve that dips below its floor is not ok, with the depth.
        g: gravitational acceleration [m/s²].
    """
    a = np.asarray(start, dtype=float)
    b = np.asarray(goal, dtype=float)
    dxy = b[:2] - a[:2]
    d = float(np.hypot(*dxy))
    h = float(a[2] - b[2])
    if h < 0.0:
        return _unavailable(
            Code.ABOVE_START,
            f"the goal is {-h:.4g} m above the start; a brachistochrone starts at rest and "
            "only descends, so it needs the goal at or below the start",
        )
    if d == 0.0 and h == 0.0:
        return _unavailable(Code.TOO_CLOSE, "start and goal coincide")
    if d <= _VERTICAL_RATIO * h:
        return Cycloid(
            code=Code.OK,
            reason=None,
            r=None,
            theta_end=0.0,
            bead_time=math.sqrt(2.0 * h / g),
            lowest_z=float(b[2]),
            path=LinePath(tuple(a), tuple(b)),  # type: ignore[arg-type]
        )
    theta = 2.0 * math.pi if h == 0.0 else cycloid_angle(d / h)
    r = d / float(theta_minus_sin(theta)) if h == 0.0 else h / (2.0 * math.sin(theta / 2.0) ** 2)
    lowest_z = float(a[2] - (2.0 * r if theta >= math.pi else h))
    e_h = np.array([dxy[0] / d, dxy[1] / d, 0.0])
    if robot is not None and lowest_z < robot.floor_z:
        return _unavailable(
            Code.BELOW_FLOOR,
            f"the cycloid would dip to z = {lowest_z:.4g} m (a depth of {2.0 * r:.4g} m below "
            f"the start), {robot.floor_z - lowest_z:.4g} m below the floor at "
            f"z = {robot.floor_z:g} m",
            r=r,
            theta_end=theta,
            lowest_z=lowest_z,
        )
    return Cycloid(
        code=Code.OK,
        reason=None,
        r=r,
        theta_end=theta,
        bead_time=math.sqrt(r / g) * theta,
        lowest_z=lowest_z,
        path=CycloidPath(tuple(a), tuple(e_h), r, theta),  # type: ignore[arg-type]
    )


def _unavailable(
    code: Code,
    reason: str,
    r: float | None = None,
    theta_end: float | None = None,
    lowest_z: float | None = None,
) -> Cycloid:
    return Cycloid(
        code=code,
        reason=reason,
        r=r,
        theta_end=theta_end,
        bead_time=None,
        lowest_z=lowest_z,
        path=None,
    )
