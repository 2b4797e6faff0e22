"""Theorem 2, checked: is the optimal path a brachistochrone?

The paper fits its optimal path by least squares to the cycloid family (2.26),

    x − x_a = r (θ − sin θ) + a,    y − y_a = r (1 − cos θ),

(x horizontal from the start towards the goal, y the depth below the start) and finds
r = 0.82 for its case. Two questions are kept apart here:

* :func:`fit_cycloid` — is the path *a* cycloid of that family at all? Fitted r and offset a,
  with the RMS and largest distance of the path from the fitted curve (out-of-plane motion
  counts as distance, since (2.26) lies in the vertical plane through start and goal).
* :func:`compare_with_brachistochrone` — is it *the* brachistochrone between the two points
  (the one curve Theorem 2 names)? The distance from every point of the path to that curve,
  the paper's Figure 4, and a verdict within a stated tolerance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares
from scipy.spatial import cKDTree

from samen_viz.outcome import Code, Outcome
from samen_viz.planning.brachistochrone import Cycloid
from samen_viz.trajectory import Trajectory

FloatArray = NDArray[np.float64]

TOLERANCE_FRACTION = 0.01
"""The verdict's tolerance as a fraction of the start–goal distance."""


@dataclass(frozen=True)
class CycloidFit(Outcome):
    """Least-squares fit of a path to the cycloids of Eq. (2.26) (``ok``: the fit converged;
    it cannot when the path climbs above its start, where no cycloid of the family goes)."""

    code: Code
    """``Code.OK``, or why not (``ABOVE_START``, ``TOO_FEW_POINTS``, ``SOLVER_FAILED``)."""
    reason: str | None
    """Why not, in words; None when ok."""
    r: float
    """Fitted rolling-circle radius [m]."""
    offset: float
    """Fitted horizontal offset a [m]."""
    rms: float
    """RMS of the true distance of the path's points from the fitted arch [m]."""
    max: float
    """Largest such distance [m]."""
    residuals: FloatArray
    """True distance of each point from the fitted arch (:func:`cycloid_distance`) [m].
    Shape (K,)."""


@dataclass(frozen=True)
class BrachistochroneComparison(Outcome):
    """How far a path strays from the brachistochrone between its endpoints (Figure 4)
    (``ok``: there is a brachistochrone to compare with)."""

    code: Code
    """``Code.OK``, or the brachistochrone's code when there is none."""
    reason: str | None
    """Why not, in words; None when ok."""
    t: FloatArray
    """Time of each compared point of the path [s] (its index when no times are given).
    Shape (K,)."""
    distance: FloatArray
    """Distance of each point of the path from the brachistochrone [m]. Shape (K,)."""
    max_distance: float
    """Largest distance [m] (nan when not ok)."""
    rms_distance: float
    """RMS distance [m] (nan when not ok)."""
    tolerance: float
    """Tolerance of the verdict: 1 % of the start–goal distance [m]."""
    is_brachistochrone: bool
    """Whether the path stays within ``tolerance`` of the brachistochrone everywhere."""


def plane_coordinates(points: ArrayLike, start: ArrayLike, goal: ArrayLike) -> FloatArray:
    """(ξ, η, ζ): horizontal distance towards the goal, depth below the start, and the
    out-of-plane offset of each point, in the vertical plane through start and goal [m].

    Shape (K, 3). When the goal is straight below the start the plane is taken through x.
    """
    pts = np.asarray(points, dtype=float)
    a = np.asarray(start, dtype=float)
    dxy = np.asarray(goal, dtype=float)[:2] - a[:2]
    d = float(np.hypot(*dxy))
    e_h = np.array([dxy[0] / d, dxy[1] / d, 0.0]) if d > 0.0 else np.array([1.0, 0.0, 0.0])
    e_n = np.array([-e_h[1], e_h[0], 0.0])
    rel = pts - a
    return np.stack([rel @ e_h, -rel[:, 2], rel @ e_n], axis=-1)


def _project(
    xi: FloatArray, eta: FloatArray, r: float, a: float, grid_points: int = 257
) -> FloatArray:
    """θ in [0, 2π] of the point of x = r(θ − sin θ) + a, y = r(1 − cos θ) nearest to each
    (ξ, η): the best of a grid, then safeguarded Newton steps on the squared distance, with
    the arch's two ends as candidates too. Shape (K,)."""
    grid = np.linspace(0.0, 2.0 * math.pi, grid_points)
    gx, gy = r * (grid - np.sin(grid)) + a, r * (1.0 - np.cos(grid))
    d2 = (xi[:, None] - gx[None, :]) ** 2 + (eta[:, None] - gy[None, :]) ** 2
    th = grid[np.argmin(d2, axis=1)]
    half = math.pi / (grid_points - 1)  # Newton stays within the best grid cell
    lo, hi = np.maximum(th - half, 0.0), np.minimum(th + half, 2.0 * math.pi)
    for _ in range(12):
        dx, dy = xi - (r * (th - np.sin(th)) + a), eta - r * (1.0 - np.cos(th))
        tx, ty = r * (1.0 - np.cos(th)), r * np.sin(th)  # dC/dθ
        sx, sy = r * np.sin(th), r * np.cos(th)  # d²C/dθ²
        grad = -(dx * tx + dy * ty)
        hess = tx * tx + ty * ty - (dx * sx + dy * sy)
        step = np.where(hess > 1e-300, grad / np.where(hess > 1e-300, hess, 1.0), 0.0)
        th = np.clip(th - step, lo, hi)
    return th


def cycloid_distance(
    points: ArrayLike, start: ArrayLike, goal: ArrayLike, r: float, a: float
) -> FloatArray:
    """Distance of each point from the arch x − x_a = r(θ − sin θ) + a, y − y_a = r(1 − cos θ),
    0 ≤ θ ≤ 2π, of Eq. (2.26) in the vertical plane through start and goal, out-of-plane
    offset included — exact to rounding (a fine grid, Newton, and the arch's ends) [m].
    Shape (K,)."""
    q = plane_coordinates(points, start, goal)
    xi, eta, zeta = q[:, 0], q[:, 1], q[:, 2]
    th = _project(xi, eta, r, a)
    d2 = (xi - r * (th - np.sin(th)) - a) ** 2 + (eta - r * (1.0 - np.cos(th))) ** 2
    for end in (0.0, 2.0 * math.pi):
        d2 = np.minimum(
            d2, (xi - r * (end - math.sin(end)) - a) ** 2 + (eta - r * (1 - math.cos(end))) ** 2
        )
    return np.sqrt(d2 + zeta**2)


def fit_cycloid(
    points: ArrayLike, start: ArrayLike, goal: ArrayLike, r0: float | None = None
) -> CycloidFit:
    """Fit the points to x − x_a = r(θ − sin θ) + a, y − y_a = r(1 − cos θ), Eq. (2.26).

    Orthogonal-distance least squares with the per-point angles θ_k projected out: for given
    (r, a) each θ_k is that of the nearest point of the curve, and scipy's least_squares fits
    the two parameters (log r, a) to those distances, with their exact Jacobian (the
    distance's derivative with θ_k held, exact because θ_k minimises it). It starts from
    radius ``r0`` (the brachistochrone's is the natural choice) and a = 0.

    Args:
        points: path points in the world frame [m]. Shape (K, 3), K ≥ 4.
        start: the path's start, (x_a, y_a) of (2.26) [m].
        goal: its goal, which fixes the vertical plane [m].
        r0: initial radius [m]; by default half the path's extent.
    """
    q = plane_coordinates(points, start, goal)
    xi, eta = q[:, 0], q[:, 1]
    k = len(xi)
    if k < 4:
        return _no_fit(Code.TOO_FEW_POINTS, f"{k} points are too few to fit r, a and a θ per point")
    rise = float(np.asarray(goal, dtype=float)[2] - np.asarray(start, dtype=float)[2])
    if rise > 0.0:
        return _no_fit(
            Code.ABOVE_START,
            f"the cycloids of (2.26) only descend from their cusp at the start, and the goal is "
            f"{rise:.4g} m above it",
        )
    if r0 is None or not (math.isfinite(r0) and r0 > 0.0):
        span = max(float(np.max(np.abs(xi))), float(np.max(eta)), 1e-6)
        r0 = span / 2.0

    memo: dict[str, FloatArray] = {}

    def parts(x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        if not np.array_equal(memo.get("x"), x):
            r, a = math.exp(x[0]), x[1]
            th = _project(xi, eta, r, a)
            dx, dy = xi - r * (th - np.sin(th)) - a, eta - r * (1.0 - np.cos(th))
            memo.update(x=x.copy(), th=th, dx=dx, dy=dy)
        return memo["th"], memo["dx"], memo["dy"], np.hypot(memo["dx"], memo["dy"])

    def residual(x: FloatArray) -> FloatArray:
        return parts(x)[3]  # each point's distance from the curve: the same sum of squares

    def jacobian(x: FloatArray) -> FloatArray:
        # the distance's derivative with θ_k held: exact, as θ_k minimises it (∂d/∂θ = 0)
        th, dx, dy, d = parts(x)
        r = math.exp(x[0])
        safe = np.where(d > 1e-300, d, 1.0)
        nx, ny = np.where(d > 1e-300, dx / safe, 0.0), np.where(d > 1e-300, dy / safe, 0.0)
        return np.stack([-(nx * r * (th - np.sin(th)) + ny * r * (1.0 - np.cos(th))), -nx], 1)

    try:
        span = max(float(np.ptp(xi)), float(np.ptp(eta)), 1e-6)
        lo = np.array([math.log(1e-3 * span), -10.0 * span])
        hi = np.array([math.log(1e4 * span), 10.0 * span])
        x0 = np.clip(np.array([math.log(r0), 0.0]), lo + 1e-9, hi - 1e-9)
        sol = least_squares(
            residual,
            x0,
            jac=jacobian,
            bounds=(lo, hi),
            xtol=1e-10,
            ftol=1e-12,
            gtol=1e-10,
            max_nfev=500,
        )
    except (np.linalg.LinAlgError, ValueError, OverflowError) as exc:
        return _no_fit(Code.SOLVER_FAILED, f"the least-squares fit failed ({exc})")
    if sol.status <= 0 or not np.all(np.isfinite(sol.x)):
        return _no_fit(
            Code.SOLVER_FAILED, f"the least-squares fit did not converge ({sol.message})"
        )
    r, a = float(math.exp(sol.x[0])), float(sol.x[1])
    if r <= 1.001 * math.exp(lo[0]):
        return _no_fit(
            Code.SOLVER_FAILED,
            f"the fit degenerated to r = {r:.3g} m, the smallest radius allowed",
        )
    dist = cycloid_distance(points, start, goal, r, a)  # the true distance, not the fit's
    return CycloidFit(
        code=Code.OK,
        reason=None,
        r=r,
        offset=a,
        rms=float(np.sqrt(np.mean(dist**2))),
        max=float(np.max(dist)),
        residuals=dist,
    )


def _no_fit(code: Code, reason: str) -> CycloidFit:
    return CycloidFit(code, reason, math.nan, math.nan, math.nan, math.nan, np.zeros(0))


def distance_to_polyline(points: ArrayLike, curve: ArrayLike) -> FloatArray:
    """Distance from each point to a densely sampled curve (a polyline) [m]. Shape (K,)."""
    pts = np.asarray(points, dtype=float)
    c = np.asarray(curve, dtype=float)
    _, i = cKDTree(c).query(pts)
    best = np.full(len(pts), np.inf)
    for j0 in (i - 1, i):  # the two segments at the nearest vertex
        j0 = np.clip(j0, 0, len(c) - 2)
        a, b = c[j0], c[j0 + 1]
        ab = b - a
        s = np.clip(
            np.sum((pts - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-300), 0.0, 1.0
        )
        best = np.minimum(best, np.linalg.norm(pts - (a + s[:, None] * ab), axis=1))
    return best


def compare_with_brachistochrone(
    points: ArrayLike,
    cycloid: Cycloid,
    start: ArrayLike,
    goal: ArrayLike,
    times: ArrayLike | None = None,
    samples: int = 4001,
) -> BrachistochroneComparison:
    """Pointwise distance of a path from the brachistochrone, and the Theorem 2 verdict.

    The verdict is only as fine as ``points``: pass the path densely sampled.
    """
    pts = np.asarray(points, dtype=float)
    t = np.arange(len(pts), dtype=float) if times is None else np.asarray(times, dtype=float)
    tol = TOLERANCE_FRACTION * float(np.linalg.norm(np.subtract(goal, start)))
    if not cycloid.ok or cycloid.path is None:
        nan = np.full(len(pts), np.nan)
        return BrachistochroneComparison(
            cycloid.code, cycloid.reason, t, nan, math.nan, math.nan, tol, False
        )
    curve = cycloid.path.evaluate(np.linspace(0.0, cycloid.path.length, samples)).p
    d = distance_to_polyline(pts, curve)
    dmax = float(np.max(d))
    return BrachistochroneComparison(
        code=Code.OK,
        reason=None,
        t=t,
        distance=d,
        max_distance=dmax,
        rms_distance=float(np.sqrt(np.mean(d**2))),
        tolerance=tol,
        is_brachistochrone=dmax <= tol,
    )


THEOREM2_SAMPLES = 1000
"""Points of the optimal path, uniform in time, compared with the brachistochrone."""


@dataclass(frozen=True)
class Theorem2:
    """The paper's Theorem 2 for one case: the optimal path against the cycloids."""

    fit: CycloidFit
    """Least-squares fit of the optimal path to the cycloids (2.26)."""
    comparison: BrachistochroneComparison
    """Pointwise distance of the optimal path from the brachistochrone (Figure 4)."""

    def to_dict(self) -> dict[str, Any]:
        """The ``fit`` object of ``samen-viz plan --json``."""
        c, f = self.comparison, self.fit
        return {
            "ok": f.ok,
            "code": str(f.code),
            "reason": f.reason,
            "r_m": _finite_or_none(f.r),
            "offset_m": _finite_or_none(f.offset),
            "rms_m": _finite_or_none(f.rms),
            "max_m": _finite_or_none(f.max),
            "is_brachistochrone": c.is_brachistochrone,
            "tolerance_m": c.tolerance,
            "max_distance_to_brachistochrone_m": _finite_or_none(c.max_distance),
            "rms_distance_to_brachistochrone_m": _finite_or_none(c.rms_distance),
        }


def _finite_or_none(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def check_theorem2(
    optimal: Trajectory, cycloid: Cycloid, start: ArrayLike, goal: ArrayLike
) -> Theorem2:
    """Fit the optimal path to the cycloids (2.26) and measure it against the brachistochrone.

    The fit uses the exported trajectory's own 1 ms samples, so that its RMS and largest
    distance can be recomputed from ``plan --json``; the comparison (Figure 4) a dense
    resampling uniform in time.
    """
    fit = fit_cycloid(optimal.p, start, goal, r0=cycloid.r)
    return Theorem2(fit=fit, comparison=compare_optimal(optimal, cycloid, start, goal))


def compare_optimal(
    optimal: Trajectory, cycloid: Cycloid, start: ArrayLike, goal: ArrayLike
) -> BrachistochroneComparison:
    """Figure 4 alone: the optimal path's distance from the brachistochrone, without the fit
    (the atlas needs only the verdict)."""
    t_cmp = np.linspace(0.0, optimal.duration, THEOREM2_SAMPLES)
    return compare_with_brachistochrone(optimal.sample(t_cmp).p, cycloid, start, goal, times=t_cmp)
