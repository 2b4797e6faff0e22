"""Robot-feasible timing of a geometric path: time-optimal path parameterization (TOPP).

A bead on a wire (the paper's Table 1) arrives with speed; the robot must leave the start at
rest, stop at the goal and respect its tension and velocity bounds. Along a path p(s) with
arc length s, write b = ṡ² and a = s̈. Then

    ṗ = p' ṡ,   p̈ = p' a + p'' b,

and Eq. (2.1) asks for the net cable force w(a, b) = m (p' a + p'' b) − m g − f_d = W T with
T_min ≤ T ≤ T_max. With the tension family T = W⁺ w + λ n (see :mod:`samen_viz.tension`), the
bounds on T are feasible for some λ iff every lower bound on λ is below every upper bound:
twelve linear inequalities in (a, b), of which nearly always two can bind (one bound on a
each way; :func:`_binding_rows` keeps those that can). The velocity bound |p'_i| √b ≤ v_max
is linear in b. So at every grid point the admissible (a, b) form a convex polygon, and the
time ∫ ds/√b is convex in b (Verscheure et al. 2009).

The discretized problem — a piecewise constant in s on a grid (cosine-spaced, finer at the
ends), b_{k+1} = b_k + 2 Δs_k a_k, the constraints of interval k imposed at both of its ends,
b_0 = b_N = 0 — is solved to its global optimum by
reachability analysis (TOPP-RA, Pham & Pham 2018): a backward pass computes, at each grid
point, the interval of b from which the goal can still be reached at rest (an exact 2-D linear
program per point, solved by Fourier–Motzkin elimination); a forward pass then takes the
greatest admissible acceleration that stays in those intervals. Both passes' recursions are
solved for all stages at once where they can be (a cumulative sum and a reverse cumulative
minimum per guess of each stage's binding row, checked against all rows;
:mod:`~samen_viz.planning.reachability`), and stage by stage in Python floats where they
cannot (the forward pass where a velocity row binds). The tests cross-check it against a
CasADi/IPOPT solve of the same convex program, scipy's LP stage by stage, a 1-D bang-bang
solution, and the scans against the sequential passes.

A second pass then lets s̈ vary linearly in s along each interval, s̈ = a_k + c_k (s − s_k),
with the slopes c_k taken from the first pass (minmod of its neighbouring differences) and
the constraints imposed at both ends of every interval for that motion; the first pass's
timing is kept where the second is not faster (``refine=False`` keeps the first pass only).

Accuracy: the first pass converges at first order in the grid, from above (1.9e-3 slow on
long cycloids at 400 intervals); the constraints at both ends of each interval and the
velocity bound along it (Bernstein coefficients, :func:`interval_constraints`) keep every
sample feasible. With the second pass, the default 400 intervals are within 1e-4 of the
fine-grid limit (Richardson extrapolation of 3200 and 6400 first-pass intervals), and above
it: at most 5.6e-5 on the test paths (long and shallow cycloids across the paper frame;
4e-6 on the paper preset's cycloid, 5e-6 on the lines), 8.1e-5 on the cycloids and 8.8e-6
on the lines of 40 random moves in the paper frame (the first pass: 2.0e-3 and 2.3e-4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from samen_viz.config import RobotParams
from samen_viz.outcome import Code, Outcome
from samen_viz.planning.paths import GeometricPath, PathSamples
from samen_viz.planning.reachability import backward_pass, forward_pass
from samen_viz.robot import hold_tensions, required_cable_force, wrench_matrix
from samen_viz.tension import least_norm, null_vector, tension_interval
from samen_viz.trajectory import Trajectory, uniform_times
from samen_viz.validate import check_number

FloatArray = NDArray[np.float64]

DEFAULT_GRID = 400
"""Default number of intervals of the s grid (cosine-spaced)."""

_PAIRS = np.array([(i, j) for i in range(4) for j in range(4) if i != j]).T
"""The twelve ordered pairs (i, j), i ≠ j, of cables: the rows L_i ≤ U_j."""

EFFORT_NODES = 4
"""Gauss–Legendre nodes per s-grid segment of :func:`tension_effort` (the tensions are
smooth within a segment, but for the kink where the least-norm λ meets a bound)."""


@dataclass(frozen=True)
class RetimeResult(Outcome):
    """The time-optimal rest-to-rest timing of a path, or why there is none (``ok``: the path
    can be traversed from rest to rest within the bounds)."""

    code: Code
    """``Code.OK``, or why not (``OUT_OF_REACH``, ``NO_TIMING``)."""
    reason: str | None
    """Why not, in words; None when ok."""
    time: float | None
    """Minimum traversal time t_f [s]."""
    trajectory: Trajectory | None
    """The timed motion sampled on a uniform grid ending at t_f, with realizing tensions."""
    s: FloatArray
    """Arc-length grid [m]. Shape (N+1,)."""
    b: FloatArray | None
    """Squared path speed ṡ² at the grid points [m²/s²]. Shape (N+1,)."""
    acc: FloatArray | None
    """Path acceleration s̈ at the start of each interval [m/s²]. Shape (N,)."""
    t_grid: FloatArray | None
    """Time at each grid point [s]. Shape (N+1,)."""
    max_force_error: float = 0.0
    """Largest miss of the held tensions against the force the sampled motion needs [N]:
    nonzero only where a sample interval's mean force falls outside what the bounded cables
    can make. The tension bounds are imposed at both ends of each interval; between them a
    bound the second pass tracks closely curves by O(Δs²), so a held sample there misses by
    up to ~1e-5 of the weight on shallow cycloids (0.26 mN of the paper robot's 19.6 N;
    rounding level on the lines and for the first pass, whose s̈ is a constant below the
    bound at one end)."""
    effort: float | None = None
    """∫ Σ_i T_i² dt of the timed motion itself [N²·s]: the least-norm tensions of its
    piecewise linear s̈, integrated segment by segment of the s grid (Gauss–Legendre in
    time, :func:`tension_effort`), not on the 1 ms samples."""
    acc_slope: FloatArray | None = None
    """d s̈/ds along each interval [1/s²]: s̈ = acc_k + acc_slope_k (s − s_k) there (all zero
    when not refined). Shape (N,)."""

    def cost(self, eps: float, drum_radius: float) -> float | None:
        """J = t_f + ε² ∫ Σ (r_d T_i)² dt, Eq. (2.20), of the timed motion [s]."""
        if self.time is None or self.effort is None:
            return None
        return self.time + eps**2 * drum_radius**2 * self.effort


def path_grid(length: float, n_grid: int) -> FloatArray:
    """The s grid: cosine-spaced, finer where the motion starts and stops [m]. Shape (N+1,)."""
    return length * 0.5 * (1.0 - np.cos(np.pi * np.linspace(0.0, 1.0, n_grid + 1)))


def _stage_constraints(
    robot: RobotParams,
    path: GeometricPath,
    s: FloatArray,
    f_disturbance: FloatArray,
    t_min: float,
    t_max: float,
    ps: PathSamples | None = None,
) -> tuple[FloatArray, FloatArray, PathSamples]:
    """Linear constraints G [a, b] ≤ h of the tension bounds at every grid point (the path
    evaluated there: ``ps``, or evaluated here).

    Returns:
        G (N+1, 12, 2), h (N+1, 12) and the path at the grid points.
    """
    if ps is None:
        ps = path.evaluate(s)
    m = robot.mass
    W = wrench_matrix(robot, ps.p)  # (K, 3, 4)
    n = null_vector(W)  # (K, 4)
    f0 = required_cable_force(robot, np.zeros(3), f_disturbance)  # −m g − f_d
    rhs = np.stack([m * ps.dp, m * ps.ddp, np.broadcast_to(f0, ps.dp.shape)], axis=1)
    alpha, beta, gamma = np.moveaxis(least_norm(W[:, None], rhs), 1, 0)  # W⁺ of each
    pos = n > 0.0
    lower_c = np.where(pos, t_min, t_max)  # λ ≥ (lower_c − T_p)/n
    upper_c = np.where(pos, t_max, t_min)  # λ ≤ (upper_c − T_p)/n
    # L_i ≤ U_j for i ≠ j, with L_i = (lower_c_i − γ_i − α_i a − β_i b)/n_i, U_j likewise.
    ii, jj = _PAIRS
    an, bn = alpha / n, beta / n
    G = np.stack([an[:, jj] - an[:, ii], bn[:, jj] - bn[:, ii]], axis=-1)
    h = (upper_c[:, jj] - gamma[:, jj]) / n[:, jj] - (lower_c[:, ii] - gamma[:, ii]) / n[:, ii]
    return G, h, ps


def interval_constraints(
    robot: RobotParams, path: GeometricPath, s: FloatArray, f_disturbance: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """The constraints of every interval of the grid ``s``: G (N, R, 2) and h (N, R) of
    G_k [a_k, b_k] ≤ h_k, the bound b_max (N+1,) of b = ṡ² at the grid points, and the
    tension rows h at the grid points (N+1, 12) and the points (N+1, 3).

    Interval k keeps s̈ = a_k: the tension bounds hold at both of its ends, at (a_k, b_k) and
    at (a_k, b_k + 2 Δs_k a_k) — TOPP-RA's first-order interpolation scheme (of each point's
    twelve rows, those that can bind: :func:`_binding_rows`).

    The velocity bound holds all along each interval, not only at its ends: there ṡ² is
    linear in s, b(t) = (1 − t) b_k + t b_{k+1} for t = (s − s_k)/Δs_k, and the squared
    tangent q_i = p'_i² of either path is a quadratic in s (a constant on the line; on the
    cycloid p'_z = 1 − s/4r and p'_h² = 1 − p'_z²), q_i(t) = (1 − t) q_k + t q_{k+1} − μ t(1 − t)
    with μ = 2 (q_k + q_{k+1}) − 4 q(½). So v_i² = q_i b is a cubic in t, and it stays
    below v_max² where its four Bernstein coefficients do,

        b_k q_k,   (b_k (q_k + q_{k+1} − μ) + b_{k+1} q_k) / 3,
        (b_k q_{k+1} + b_{k+1} (q_k + q_{k+1} − μ)) / 3,   b_{k+1} q_{k+1},

    all linear in (a_k, b_k), and increasing in q_k, q_{k+1} and decreasing in μ: one set of
    rows with the largest q of the three axes at each end and the least μ holds for every
    axis. The first and last are b ≤ b_max = v_max² / max_i q_i at the grid points (the
    first the box of stage k, the last that of stage k + 1, and in the second pass of
    :func:`retime` a row of stage k too); the two inner ones are two more rows of each
    stage.
    Their margin below v_max is second order in Δs, where bounding b by the largest |p'_i|
    over each arc, at both of its ends, lost first order.
    """
    ds = np.diff(s)
    both = path.evaluate(np.concatenate([s, 0.5 * (s[:-1] + s[1:])]))  # points, midpoints
    m = len(s)
    ps = PathSamples(s=both.s[:m], p=both.p[:m], dp=both.dp[:m], ddp=both.ddp[:m])
    G_pt, h_pt, ps = _stage_constraints(
        robot, path, s, f_disturbance, robot.tension_min, robot.tension_max, ps
    )
    q = ps.dp**2
    q_half = both.dp[m:] ** 2
    mu = np.min(2.0 * (q[:-1] + q[1:]) - 4.0 * q_half, axis=1)
    q_top = np.max(q, axis=1)
    v2 = robot.v_max**2
    b_max = v2 / q_top
    q0, q1 = q_top[:-1], q_top[1:]
    G_v = np.stack(
        [
            np.stack([2.0 * ds * q0, 2.0 * q0 + q1 - mu], axis=-1),
            np.stack([2.0 * ds * (q0 + q1 - mu), q0 + 2.0 * q1 - mu], axis=-1),
            np.zeros((len(ds), 2)),  # the end's b ≤ b_max, for the second pass
        ],
        axis=1,
    )  # (N, 3, 2)
    h_v = np.stack([np.full(len(ds), 3.0 * v2)] * 2 + [np.ones(len(ds))], axis=1)
    G_pt, h_kept = _binding_rows(G_pt, h_pt, b_max)
    G_end = G_pt[1:].copy()
    G_end[..., 0] += 2.0 * ds[:, None] * G_end[..., 1]
    G = np.concatenate([G_pt[:-1], G_end, G_v], axis=1)  # (N, R, 2) for intervals 0 … N−1
    h = np.concatenate([h_kept[:-1], h_kept[1:], h_v], axis=1)
    return G, h, b_max, h_pt, ps.p


def _binding_rows(G: FloatArray, h: FloatArray, b_max: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The rows of each grid point's polygon {G [a, b] ≤ h, 0 ≤ b ≤ b_max} that can bind,
    moved to the front and padded with the empty row 0 ≤ 1: (K, R, 2) and (K, R) with R the
    most any point keeps (most points keep two of their twelve: one bound on a each way).

    A row with g_a > 0 bounds a from above by a line in b, one with g_a < 0 from below. Over
    0 ≤ b ≤ b_max a line that is no lower (no higher) than another at both ends is no lower
    (no higher) all along, so it is implied by it and dropped; each row is compared with the
    rows that are tightest at b = 0 and at b = b_max. The rows that bound b alone are kept.
    The polygon is the same set, with fewer rows.
    """
    ga, gb = G[..., 0], G[..., 1]
    flat = np.abs(ga) <= 1e-12 * np.abs(gb)
    up, dn = (ga > 0.0) & ~flat, (ga < 0.0) & ~flat
    top = np.where(np.isfinite(b_max), b_max, 0.0)[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        at_0 = h / ga  # the bound on a at b = 0 …
        at_top = (h - gb * top) / ga  # … and at b = b_max
    keep = flat | ~np.isfinite(b_max)[:, None]
    for side, sign in ((up, 1.0), (dn, -1.0)):
        v0 = np.where(side, sign * at_0, np.inf)  # the tighter, the lower
        v1 = np.where(side, sign * at_top, np.inf)
        rows = np.arange(v0.shape[1])[None, :]
        survive = side.copy()
        for best in (np.argmin(v0, axis=1), np.argmin(v1, axis=1)):
            b0 = np.take_along_axis(v0, best[:, None], axis=1)
            b1 = np.take_along_axis(v1, best[:, None], axis=1)
            survive &= (v0 < b0) | (v1 < b1) | (rows == best[:, None])
        keep |= survive
    count = keep.sum(axis=1)
    width = max(int(count.max()), 1)
    order = np.argsort(~keep, axis=1, kind="stable")[:, :width]
    G_kept = np.take_along_axis(G, order[..., None], axis=1)
    h_kept = np.take_along_axis(h, order, axis=1)
    pad = np.arange(width)[None, :] >= count[:, None]
    G_kept[pad] = 0.0
    h_kept[pad] = 1.0
    return G_kept, h_kept


VELOCITY_ROWS = 3
"""The last rows of each stage of :func:`interval_constraints`: the velocity bound's."""


def _slopes(s: FloatArray, acc: FloatArray) -> FloatArray:
    """d s̈/ds on each interval from a first pass's piecewise constant s̈ [1/s²]: the minmod
    of the slopes to its neighbours' midpoints (zero at a switch between accelerating and
    braking, and on the first and last interval, which start or end at rest). Shape (N,)."""
    mid = 0.5 * (s[:-1] + s[1:])
    slope = np.diff(acc) / np.diff(mid)
    left, right = slope[:-1], slope[1:]
    c = np.zeros(len(acc))
    c[1:-1] = np.where(left * right > 0.0, np.sign(left) * np.minimum(abs(left), abs(right)), 0.0)
    return c


def _sloped(
    G: FloatArray, h: FloatArray, b_max: FloatArray, ds: FloatArray, c: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The stage constraints when s̈ = a_k + c_k (s − s_k) along interval k: the rows G, h,
    the stages' box on b_k, and the shift e_k = c_k Δs_k² of b_{k+1} = b_k + 2 Δs_k a_k + e_k.

    The tension rows at the end see (a_k + c_k Δs_k, b_{k+1}): their h drops by
    c_k Δs_k (g_a + Δs_k g_b) (g the point's own row). The velocity rows are written for
    b_k and b_{k+1} (coefficients β_0, β_1); b_{k+1} carries e_k, and where c_k < 0, b rises
    above its chord by at most |e_k|/4 inside the interval, so the chord is raised by that:
    at the ends too, b_k + |e_k|/4 ≤ b_max,k (the box) and b_{k+1} + |e_k|/4 ≤ b_max,k+1
    (the last velocity row, empty until here).
    """
    w = (G.shape[1] - VELOCITY_ROWS) // 2
    h = h.copy()
    g_end = G[:, w : 2 * w]
    h[:, w : 2 * w] -= (c * ds)[:, None] * (g_end[..., 0] - ds[:, None] * g_end[..., 1])
    e = c * ds**2
    bump = np.maximum(-e, 0.0) / 4.0
    g_v = G[:, 2 * w : 2 * w + 2]
    beta1 = g_v[..., 0] / (2.0 * ds[:, None])
    beta0 = g_v[..., 1] - beta1
    h[:, 2 * w : 2 * w + 2] -= beta1 * e[:, None] + (beta0 + beta1) * bump[:, None]
    raised = bump > 0.0
    if np.any(raised):
        G = G.copy()
        G[raised, -1] = np.stack([2.0 * ds[raised], np.ones(int(raised.sum()))], axis=-1)
        h[raised, -1] = b_max[1:][raised] - e[raised] - bump[raised]
    box = b_max.copy()
    box[:-1] -= bump
    return G, h, box, e


def _durations(ds: FloatArray, b: FloatArray, acc: FloatArray, c: FloatArray) -> FloatArray:
    """Time of each interval, where σ̈ = a_k + c_k σ from ṡ = √b_k to √b_{k+1} [s].

    Newton's method on σ(τ) = Δs_k from the slower end (time reversed when that is the
    goal's: then σ̈ = −(a_k + c_k Δs_k) + c_k σ), so the far end moves: from the time at
    constant s̈, 2 Δs/(√b_k + √b_{k+1}), which it is when c_k = 0."""
    sqrt_b = np.sqrt(b)
    tau = 2.0 * ds / (sqrt_b[:-1] + sqrt_b[1:])
    if not np.any(c):
        return tau
    fwd = b[:-1] <= b[1:]
    v0 = np.where(fwd, sqrt_b[:-1], sqrt_b[1:])
    a0 = np.where(fwd, acc, -(acc + c * ds))
    for _ in range(3):
        sig, sd = _swing(v0, a0, c, tau)
        tau = tau - (sig - ds) / sd
    return tau


def _swing(
    v0: FloatArray, a0: FloatArray, c: FloatArray, tau: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """σ and σ̇ a time τ after σ = 0 with σ̇ = v0 under σ̈ = a0 + c σ:
    σ = v0 τ S(cτ²) + a0 τ² C(cτ²), σ̇ = v0 (1 + cτ² C) + a0 τ S, with S(z) = sinh(√z)/√z and
    C(z) = (cosh(√z) − 1)/z (their series for small z; sin and cos for z < 0)."""
    z = c * tau**2
    small = np.abs(z) < 1e-2
    zs = np.where(small, 0.0, z)
    r = np.sqrt(np.abs(zs))
    with np.errstate(divide="ignore", invalid="ignore"):
        s_big = np.where(zs > 0.0, np.sinh(r), np.sin(r)) / r
        c_big = np.where(zs > 0.0, np.cosh(r) - 1.0, 1.0 - np.cos(r)) / np.abs(zs)
    s_ser = 1.0 + z / 6.0 * (1.0 + z / 20.0 * (1.0 + z / 42.0 * (1.0 + z / 72.0)))
    c_ser = 0.5 * (1.0 + z / 12.0 * (1.0 + z / 30.0 * (1.0 + z / 56.0 * (1.0 + z / 90.0))))
    S = np.where(small, s_ser, s_big)
    C = np.where(small, c_ser, c_big)
    return v0 * tau * S + a0 * tau**2 * C, v0 * (1.0 + z * C) + a0 * tau * S


def retime(
    robot: RobotParams,
    path: GeometricPath,
    n_grid: int = DEFAULT_GRID,
    dt: float = 1e-3,
    f_disturbance: ArrayLike = (0.0, 0.0, 0.0),
    name: str = "",
    refine: bool = True,
) -> RetimeResult:
    """Minimum-time rest-to-rest timing of ``path`` within the robot's bounds.

    Args:
        robot: the robot, with its tension bounds and velocity bound.
        path: the geometric path, parameterized by arc length.
        n_grid: number of intervals of the (cosine-spaced) s grid (≥ 10).
        dt: step of the output trajectory's time grid [s].
        f_disturbance: a constant external force the plan accounts for [N].
        name: the trajectory's name.
        refine: time it a second time with s̈ linear in s along each interval, its slope
            taken from the first timing (second order in the grid); False keeps the first,
            piecewise constant s̈ (first order).

    Returns:
        The timing and the timed trajectory, or a result that is not ``ok``, with the code
        and the reason.
    """
    check_number("n_grid", n_grid, 10, math.inf, integer=True, param="n_grid")
    length = path.length
    check_number("path length", length, 0.0, math.inf, "m", lo_open=True)
    f_d = np.asarray(f_disturbance, dtype=float)
    s = path_grid(length, n_grid)
    ds = np.diff(s)
    t_min, t_max = robot.tension_min, robot.tension_max
    G, h, b_max, h_pt, points = interval_constraints(robot, path, s, f_d)

    def unavailable(code: Code, reason: str) -> RetimeResult:
        return RetimeResult(code, reason, None, None, s, None, None, None)

    cannot_hold = np.any(h_pt < -1e-9 * (1.0 + np.abs(h_pt)), axis=-1)
    if np.any(cannot_hold):
        k = int(np.argmax(cannot_hold))
        x, y, z = points[k]
        return unavailable(
            Code.OUT_OF_REACH,
            f"the path passes through ({x:.4g}, {y:.4g}, {z:.4g}) m, {s[k]:.4g} m along it, "
            f"where the robot cannot hang within its tensions [{t_min:g}, {t_max:g}] N",
        )

    # Backward pass: controllable intervals K_k = [lo_k, hi_k] of b.
    lo, hi, failed = backward_pass(G, h, b_max, ds)
    if failed >= 0:
        return unavailable(
            Code.NO_TIMING,
            f"no timing within the bounds: {s[failed]:.4g} m along the path the robot can no "
            "longer come to rest at the goal",
        )
    if lo[0] > 1e-9:
        return unavailable(
            Code.NO_TIMING, "no timing within the bounds can leave the start from rest"
        )

    # Forward pass: greatest admissible acceleration that stays controllable.
    b, acc = forward_pass(G, h, lo, hi, ds)
    c = np.zeros(len(ds))
    dt_k = _durations(ds, b, acc, c)
    if refine:
        b, acc, c, dt_k = _refined(G, h, b_max, ds, s, b, acc, dt_k, hi)

    sqrt_b = np.sqrt(b)
    t_grid = np.concatenate([[0.0], np.cumsum(dt_k)])
    traj, force_err, effort = _export(robot, path, s, sqrt_b, acc, c, t_grid, dt, f_d, name)
    return RetimeResult(
        code=Code.OK,
        reason=None,
        time=float(t_grid[-1]),
        trajectory=traj,
        s=s,
        b=b,
        acc=acc,
        t_grid=t_grid,
        max_force_error=force_err,
        effort=effort,
        acc_slope=c,
    )


def _refined(
    G: FloatArray,
    h: FloatArray,
    b_max: FloatArray,
    ds: FloatArray,
    s: FloatArray,
    b: FloatArray,
    acc: FloatArray,
    dt_k: FloatArray,
    hi: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The second pass: s̈ = a_k + c_k (s − s_k) with c_k from the first pass's s̈
    (:func:`_slopes`), the constraints at both ends of each interval for it
    (:func:`_sloped`), and both passes again (the first pass's ``hi`` and ``b`` their
    guesses). The first pass's timing is kept where the
    second finds none, would have ṡ² dip below zero inside an interval, or is not faster."""
    c = _slopes(s, acc)
    G, h2, box, e = _sloped(G, h, b_max, ds, c)
    lo2, hi2, failed = backward_pass(G, h2, box, ds, e, guess=hi)
    if failed >= 0 or lo2[0] > 1e-9:
        return b, acc, np.zeros(len(ds)), dt_k
    b2, acc2 = forward_pass(G, h2, lo2, hi2, ds, e, guess=b)
    # ṡ² = b_k + 2 a σ + c σ² is least inside the interval where c > 0 and −a/c is in it
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = -acc2 / c
        dip = (c > 0.0) & (vertex > 0.0) & (vertex < ds) & (b2[:-1] - acc2**2 / c < 0.0)
    if np.any(dip) or np.any(b2 < 0.0):
        return b, acc, np.zeros(len(ds)), dt_k
    dt2 = _durations(ds, b2, acc2, c)
    if not np.all(np.isfinite(dt2)) or np.sum(dt2) >= np.sum(dt_k):
        return b, acc, np.zeros(len(ds)), dt_k
    return b2, acc2, c, dt2


def tension_effort(
    robot: RobotParams,
    path: GeometricPath,
    s_grid: FloatArray,
    sqrt_b: FloatArray,
    acc: FloatArray,
    t_grid: FloatArray,
    f_d: FloatArray,
    acc_slope: FloatArray | None = None,
) -> float:
    """∫ Σ_i T_i² dt of a piecewise-linear-s̈ timing, segment by segment [N²·s].

    Each segment k of the s grid lasts Δt_k with s̈ = a_k + c_k (s − s_k) (c = ``acc_slope``,
    zero if None: then s(τ) = s_k + ṡ_k τ + a_k τ²/2); its
    least-norm tensions (those the exported samples hold, before their averaging) are
    integrated by Gauss–Legendre in τ on [0, Δt_k]. The nodes sit at fixed fractions of each
    segment, so a robot scaled in length and speed gives the same tensions at the same
    fractions: J scales exactly (the 1 ms samples of :func:`_export` would not).
    """
    c = np.zeros(len(acc)) if acc_slope is None else acc_slope
    s, sd, sdd = _effort_nodes(s_grid, sqrt_b, acc, c, t_grid)
    return _effort_at(robot, path.evaluate(s), sd, sdd, t_grid, f_d)


_GAUSS = np.polynomial.legendre.leggauss(EFFORT_NODES)
"""Nodes and weights of :data:`EFFORT_NODES`-point Gauss–Legendre on [−1, 1] (made once:
NumPy solves an eigenproblem for them on every call)."""


def _effort_nodes(
    s_grid: FloatArray, sqrt_b: FloatArray, acc: FloatArray, c: FloatArray, t_grid: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """s, ṡ and s̈ at the Gauss–Legendre nodes of every segment (segment after segment)."""
    x, _ = _GAUSS
    tau = 0.5 * np.diff(t_grid)[:, None] * (x[None, :] + 1.0)  # (N, Q)
    k = np.repeat(np.arange(len(acc)), len(x))
    return _in_segment(s_grid, sqrt_b, acc, c, k, tau.ravel())


def _effort_at(
    robot: RobotParams,
    ps: PathSamples,
    sd: FloatArray,
    sdd: FloatArray,
    t_grid: FloatArray,
    f_d: FloatArray,
) -> float:
    """The Gauss–Legendre sum of :func:`tension_effort` from the path at its nodes."""
    _, w = _GAUSS
    dt_k = np.diff(t_grid)
    a = ps.dp * sdd[:, None] + ps.ddp * (sd**2)[:, None]
    f = required_cable_force(robot, a, f_d)
    # The least-norm λ of each node, clipped into its interval (an interval empty by a
    # rounding-level miss between grid points gives its nearest end, not a search of the
    # nearest force: distribute_tensions's tensions where the request is feasible).
    t_min, t_max = robot.tension_min, robot.tension_max
    iv = tension_interval(wrench_matrix(robot, ps.p), f, t_min, t_max)
    lam = np.clip(0.0, iv.lam_lo, np.maximum(iv.lam_lo, iv.lam_hi))
    tensions = np.clip(iv.particular + lam[..., None] * iv.null, t_min, t_max)
    sq = np.sum(tensions**2, axis=-1).reshape(len(dt_k), len(w))
    return float(np.sum(0.5 * dt_k * (sq @ w)))


def _in_segment(
    s_grid: FloatArray,
    sqrt_b: FloatArray,
    acc: FloatArray,
    c: FloatArray,
    k: NDArray[np.int_],
    tau: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Arc length, path speed and path acceleration τ into segment k of a
    piecewise-linear-s̈ timing, s̈ = a_k + c_k σ with σ = s − s_k (:func:`_swing`; with
    c_k = 0, s = s_k + ṡ_k τ + a_k τ²/2): s at most the segment's end, ṡ at least 0."""
    sig, sd = _swing(sqrt_b[k], acc[k], c[k], tau)
    sig = np.clip(sig, 0.0, s_grid[k + 1] - s_grid[k])
    return s_grid[k] + sig, np.maximum(sd, 0.0), acc[k] + c[k] * sig


def _sample_states(
    s_grid: FloatArray,
    sqrt_b: FloatArray,
    acc: FloatArray,
    c: FloatArray,
    t_grid: FloatArray,
    dt: float,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The uniform times and s, ṡ, s̈ there (the last at the goal, at rest)."""
    t = uniform_times(float(t_grid[-1]), dt)
    k = np.clip(np.searchsorted(t_grid, t, side="right") - 1, 0, len(acc) - 1)
    s, sd, sdd = _in_segment(s_grid, sqrt_b, acc, c, k, t - t_grid[k])
    s[-1], sd[-1] = s_grid[-1], 0.0
    return t, s, sd, sdd


def _sample_at(
    robot: RobotParams,
    ps: PathSamples,
    t: FloatArray,
    sd: FloatArray,
    sdd: FloatArray,
    f_d: FloatArray,
    name: str,
) -> tuple[Trajectory, float]:
    """The trajectory from the path at the sample times, with its held tensions."""
    v = ps.dp * sd[:, None]
    a = ps.dp * sdd[:, None] + ps.ddp * (sd**2)[:, None]
    sol = hold_tensions(robot, t, ps.p, v, f_d)
    traj = Trajectory(t=t, p=ps.p, v=v, a=a, tensions=sol.tensions, name=name)
    return traj, float(np.max(sol.force_error))


def _export(
    robot: RobotParams,
    path: GeometricPath,
    s_grid: FloatArray,
    sqrt_b: FloatArray,
    acc: FloatArray,
    c: FloatArray,
    t_grid: FloatArray,
    dt: float,
    f_d: FloatArray,
    name: str,
) -> tuple[Trajectory, float, float]:
    """The exact motion of the piecewise-linear-s̈ timing at uniform times, with its held
    tensions (:func:`~samen_viz.robot.hold_tensions`), and its :func:`tension_effort`, the
    path evaluated once at the samples and the effort's nodes: the trajectory, its largest
    force miss, the effort."""
    t, s, sd, sdd = _sample_states(s_grid, sqrt_b, acc, c, t_grid, dt)
    s_e, sd_e, sdd_e = _effort_nodes(s_grid, sqrt_b, acc, c, t_grid)
    both = path.evaluate(np.concatenate([s, s_e]))
    m = len(s)

    def part(sl: slice) -> PathSamples:
        return PathSamples(s=both.s[sl], p=both.p[sl], dp=both.dp[sl], ddp=both.ddp[sl])

    traj, force_err = _sample_at(robot, part(slice(0, m)), t, sd, sdd, f_d, name)
    effort = _effort_at(robot, part(slice(m, None)), sd_e, sdd_e, t_grid, f_d)
    return traj, force_err, effort
