"""The optimal plan's exported 1 ms motion, made exactly what its held tensions produce.

Why. The transcription (:mod:`~samen_viz.planning.transcription`) holds each tension over a
node interval of h = t_f/N (5 ms on the paper preset) and integrates the dynamics with
Simpson's rule. Its node states are therefore right to O(h⁴), and the cubic Hermite curve
through them has a *linear* acceleration per node interval where the held tension gives a
nearly constant one that turns with the cables. Sampled at 1 ms, that curve asks, per 1 ms
interval, for a force up to ~2 N away from what any held tension within [T_min, T_max] can
make when the tensions sit on their bounds (ε = 0: bang-bang, all four at T_max while braking),
and ~2 mN away at ε > 0 (tensions on T_min). Averaging the node tensions onto the 1 ms grid
does not help either: an interval that straddles a node mixes two tensions under two cable
directions.

What. :func:`polish` takes the plan onto the 1 ms grid itself: one held tension per 1 ms
interval, Simpson's rule per 1 ms interval (the transcription's rule, Eq. (2.1)–(2.2), now with
h = 1 ms, whose own error is ~1e-10 of the force), rest at the start and at the goal, and every
sample within its bounds (tensions, speed, box). Of the motions so constrained it finds the one
closest to the planner's (its tensions averaged onto the 1 ms grid, its final time), by
sequential quadratic programming: each step solves the linearised constraints exactly (one
sparse KKT system) with a primal active set on the bounds. The planner's answer is within a few
millinewtons of such a motion, so the steps are tiny: the final time moves by nanoseconds and J
by far less than 1e-6 relative.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from samen_viz import cables
from samen_viz.config import RobotParams
from samen_viz.robot import static_tensions
from samen_viz.trajectory import Trajectory, uniform_times

FloatArray = NDArray[np.float64]

RESIDUAL_TOL_N = 1e-8
"""Largest dynamics residual of a polished 1 ms interval, as a force [N]: m |Δv residual|/Δt
and 2 m |Δp residual|/Δt² (what the interval's motion asks for beyond its held tension), above
what rounding the positions leaves (``ROUNDING_ULPS`` of the largest coordinate, as a force)."""

ROUNDING_ULPS = 4.0
"""Units in the last place of a position that the residual is allowed on top (2 m/Δt² times
4 ulp of 12 m is 4e-8 N on the paper preset)."""

COST_TOL = 1e-12
"""Largest relative miss of J from the planner's, when it is kept."""

MAX_STEPS = 12
"""Most SQP steps (two or three are usual)."""

MAX_ACTIVE_ROUNDS = 60
"""Most active-set rounds per step."""


class PolishError(RuntimeError):
    """No motion on the 1 ms grid within the bounds was found near the planner's."""


@dataclass(frozen=True)
class Polished:
    """The 1 ms motion and how it was found."""

    trajectory: Trajectory
    """Positions, velocities, accelerations a(p_k, T_k) and held tensions on the 1 ms grid."""
    residual_N: float
    """Largest dynamics residual of an interval, as a force [N] (≤ ``RESIDUAL_TOL_N`` and
    rounding)."""
    steps: int
    """SQP steps taken."""
    t_f_shift: float
    """How far the final time moved from the planner's [s]."""
    max_tension_change: float
    """Largest change of a held tension from the planner's averaged one [N]."""


@lru_cache(maxsize=8)
def _interval_functions(robot: RobotParams) -> tuple[ca.Function, ca.Function]:
    """Simpson's rule on one interval, r(x0, x1, T, h) (6,), and its Jacobian (6, 17)."""
    accel = cables.acceleration_function(robot)
    x0, x1 = ca.SX.sym("x0", 6), ca.SX.sym("x1", 6)
    T, h = ca.SX.sym("T", 4), ca.SX.sym("h")
    p0, v0, p1, v1 = x0[:3], x0[3:], x1[:3], x1[3:]
    p_mid = 0.5 * (p0 + p1) - h * (v1 - v0) / 8.0
    a0, am, a1 = accel(p0, T), accel(p_mid, T), accel(p1, T)
    r = ca.vertcat(
        v1 - v0 - h * (a0 + 4.0 * am + a1) / 6.0,
        p1 - p0 - h * v0 - h * h * (a0 + 2.0 * am) / 6.0,
    )
    args = ca.vertcat(x0, x1, T, h)
    res = ca.Function("simpson_residual", [x0, x1, T, h], [r])
    jac = ca.Function("simpson_jacobian", [x0, x1, T, h], [ca.jacobian(r, args)])
    return res, jac


def average_tensions(t_nodes: FloatArray, tensions: FloatArray, tq: FloatArray) -> FloatArray:
    """The node-held tensions averaged over each interval of ``tq`` [N]. Shape (len(tq)−1, 4).

    ∫ T dt is piecewise linear in t: its differences give each interval's mean tension.
    """
    h = np.diff(t_nodes)
    integral = np.vstack([np.zeros((1, 4)), np.cumsum(tensions * h[:, None], axis=0)])
    at_q = np.stack([np.interp(tq, t_nodes, integral[:, j]) for j in range(4)], axis=1)
    return np.diff(at_q, axis=0) / np.diff(tq)[:, None]


def polish(
    robot: RobotParams,
    t_nodes: FloatArray,
    p_nodes: FloatArray,
    v_nodes: FloatArray,
    tensions: FloatArray,
    eps: float,
    dt: float = 1e-3,
    keep_cost: bool = True,
) -> Polished:
    """The motion on a uniform ``dt`` grid that its held tensions produce, nearest the plan.

    Args:
        robot: the robot.
        t_nodes: the planner's node times [s]. Shape (N+1,).
        p_nodes: node positions [m]. Shape (N+1, 3).
        v_nodes: node velocities [m/s]. Shape (N+1, 3).
        tensions: tensions held over each node interval [N]. Shape (N, 4).
        eps: the effort weight ε of J, Eq. (2.20) [1/(N·m)].
        dt: the output grid's step [s].
        keep_cost: also keep J of the 1 ms motion (its held tensions) at the planner's own,
            J of the averaged tensions on the 1 ms grid (:func:`cost_on_grid`).

    Raises:
        PolishError: when no such motion is found within ``MAX_STEPS`` steps.
    """
    from scipy.interpolate import CubicHermiteSpline  # scipy loads slowly: when needed

    t_f0 = float(t_nodes[-1])
    tq = uniform_times(t_f0, dt)
    M = len(tq) - 1
    spline = CubicHermiteSpline(t_nodes, p_nodes, v_nodes, axis=0)
    X0 = np.hstack([spline(tq), spline(tq, 1)])
    X0[0] = np.concatenate([p_nodes[0], v_nodes[0]])
    X0[-1] = np.concatenate([p_nodes[-1], v_nodes[-1]])
    T0 = average_tensions(t_nodes, tensions, tq)
    nx, nt = 6 * (M + 1), 4 * M
    n = nx + nt + 1
    z0 = np.concatenate([X0.ravel(), T0.ravel(), [t_f0]])

    # --- bounds: rest at both ends, the box and speed at every sample, the tension range ---
    lo, hi = np.empty(n), np.empty(n)
    xl = np.concatenate([robot.box_min, np.full(3, -robot.v_max)])
    xh = np.concatenate([robot.box_max, np.full(3, robot.v_max)])
    lo[:nx], hi[:nx] = np.tile(xl, M + 1), np.tile(xh, M + 1)
    lo[:6], hi[:6] = X0[0], X0[0]
    lo[nx - 6 : nx], hi[nx - 6 : nx] = X0[-1], X0[-1]
    lo[nx : nx + nt], hi[nx : nx + nt] = robot.tension_min, robot.tension_max
    t_last = (M - 1) * dt  # the last interval is (0, dt]: the grid keeps its M intervals
    lo[-1], hi[-1] = t_last + 1e-3 * (t_f0 - t_last), t_last + dt
    z0 = np.clip(z0, lo, hi)
    fixed_eq = lo == hi

    # --- the objective: ½ Σ w_i (z_i − z0_i)², the tensions by their interval's length -----
    w = np.zeros(n)
    h_grid = np.diff(tq)
    w[nx : nx + nt] = np.repeat(h_grid / t_f0, 4) / robot.tension_max**2
    w[-1] = 1e6 / t_f0**2  # a nanosecond weighs as a 0.06 mN change held all along
    w[:nx] = 1e-12  # states follow the dynamics; a whisper keeps the KKT system regular

    # the KKT system interval by interval: x_j, T_j, then interval j's six rows; t_f last
    var_key = np.concatenate(
        [
            np.repeat(3.0 * np.arange(M + 1), 6),
            np.repeat(3.0 * np.arange(M) + 1.0, 4),
            [3.0 * M + 1],
        ]
    )
    con_key = np.repeat(3.0 * np.arange(M) + 2.0, 6)
    kkt_order = np.argsort(np.concatenate([var_key, con_key]), kind="stable")

    res_fn, jac_fn = _interval_functions(robot)
    res_map, jac_map = res_fn.map(M), jac_fn.map(M)
    m = robot.mass
    row_scale = np.concatenate([np.full(3, m), np.full(3, 2.0 * m / dt)]) / dt

    def unpack(z: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        X = z[:nx].reshape(M + 1, 6)
        T = z[nx : nx + nt].reshape(M, 4)
        h = np.full(M, dt)
        h[-1] = z[-1] - t_last
        return X, T, h

    # sparsity: interval j's residual depends on x_j, x_{j+1}, T_j (and t_f for the last)
    j_idx = np.arange(M)
    cols = np.concatenate(
        [
            (6 * j_idx)[:, None] + np.arange(12),
            (nx + 4 * j_idx)[:, None] + np.arange(4),
            np.full((M, 1), n - 1),
        ],
        axis=1,
    )  # (M, 17)

    c_eff = eps**2 * robot.drum_radius**2
    J_target = tq[-1] + c_eff * float(np.sum(h_grid * np.sum(T0**2, axis=1)))
    j_scale = 1.0 / J_target  # the cost row, relative

    def residuals(z: FloatArray) -> tuple[FloatArray, float]:
        """The dynamics rows [N] and J's relative miss (0 when J is not kept)."""
        X, T, h = unpack(z)
        r = np.asarray(res_map(X[:-1].T, X[1:].T, T.T, h[None, :])).T * row_scale
        if not keep_cost:
            return r.ravel(), 0.0
        cost = z[-1] + c_eff * float(np.sum(h * np.sum(T**2, axis=1)))
        return r.ravel(), j_scale * (cost - J_target)

    def jacobians(z: FloatArray) -> tuple[sp.csc_matrix, FloatArray | None]:
        """The dynamics rows' Jacobian and J's relative gradient (None when not kept)."""
        X, T, h = unpack(z)
        J = np.asarray(jac_map(X[:-1].T, X[1:].T, T.T, h[None, :]))
        J = J.reshape(6, M, 17).transpose(1, 0, 2)  # (M, 6, 17): interval j at 17 j
        J[:-1, :, 16] = 0.0  # only the last interval's length is t_f's
        J = J * row_scale[None, :, None]
        rows = (6 * j_idx)[:, None, None] + np.arange(6)[None, :, None]
        mat = sp.csc_matrix(
            (
                J.ravel(),
                (
                    np.broadcast_to(rows, J.shape).ravel(),
                    np.broadcast_to(cols[:, None, :], J.shape).ravel(),
                ),
            ),
            shape=(6 * M, n),
        )
        if not keep_cost:
            return mat, None
        grad = np.zeros(n)
        grad[nx : nx + nt] = (2.0 * c_eff * h[:, None] * T).ravel()
        grad[-1] = 1.0 + c_eff * float(np.sum(T[-1] ** 2))
        return mat, j_scale * grad

    scale_p = float(np.max(np.abs(np.concatenate([robot.box_min, robot.box_max]))))
    tol = RESIDUAL_TOL_N + 2.0 * m / dt**2 * ROUNDING_ULPS * np.spacing(scale_p)
    z = z0.copy()
    residual = np.inf
    active: tuple[NDArray[np.bool_], NDArray[np.bool_]] | None = None
    for step in range(MAX_STEPS + 1):
        c, c_cost = residuals(z)
        residual = float(np.max(np.abs(c)))
        cost_miss = abs(c_cost)
        if residual <= tol and cost_miss <= COST_TOL:
            break
        if step == MAX_STEPS:
            raise PolishError(
                f"the 1 ms motion did not converge: residual {residual:.3g} N (limit "
                f"{tol:.3g} N), J off by {cost_miss:.3g} relative, after {MAX_STEPS} steps"
            )
        J, grad = jacobians(z)
        border = (c_cost, grad) if grad is not None else None
        z, active = _qp_step(z, z0, w, c, J, border, (lo, hi, fixed_eq), kkt_order, active)
        z[fixed_eq] = lo[fixed_eq]  # rest at both ends exactly (the LU leaves 1e-26 m/s)

    X, T, _ = unpack(z)
    t = np.append(np.arange(M) * dt, z[-1])
    p, v = X[:, :3], X[:, 3:]
    a_fn = cables.acceleration_function(robot)
    T_acc = np.vstack([T, T[-1:]])
    a = np.asarray(a_fn.map(M + 1)(p.T, T_acc.T)).T
    held = np.vstack([T, static_tensions(robot, p[-1]).tensions[None, :]])
    traj = Trajectory(t=t, p=p, v=v, a=a, tensions=held, name="optimal")
    return Polished(
        trajectory=traj,
        residual_N=residual,
        steps=step,
        t_f_shift=float(z[-1] - t_f0),
        max_tension_change=float(np.max(np.abs(T - T0))),
    )


def _qp_step(
    z: FloatArray,
    z0: FloatArray,
    w: FloatArray,
    c: FloatArray,
    J: sp.csc_matrix,
    border: tuple[float, FloatArray] | None,
    bounds: tuple[FloatArray, FloatArray, NDArray[np.bool_]],
    order: NDArray[np.intp],
    active: tuple[NDArray[np.bool_], NDArray[np.bool_]] | None = None,
) -> tuple[FloatArray, tuple[NDArray[np.bool_], NDArray[np.bool_]]]:
    """One SQP step: min ½ Σ w (z + δ − z0)² s.t. c + J δ = 0 (and c_b + g·δ = 0, the
    ``border`` row), lo ≤ z + δ ≤ hi, by a primal active set (a variable leaving its bounds
    is held on it; one whose multiplier pulls it inside is let go).

    The KKT system [[diag w, Jᵀ], [J, 0]] is ordered by ``order`` (interval by interval: it
    is banded); a variable held on a bound has its stationarity row replaced by δ_i = its
    distance to the bound, so every round factors a matrix of the same pattern. The one dense
    row (J's) is solved by bordering. ``active`` is the previous step's active set (on its
    lower, upper bounds), where this one starts.

    Returns:
        The new point and its active set.
    """
    lo, hi, fixed_eq = bounds
    n, n_c = len(z), J.shape[0]
    # first guess: what lies within 1e-6 of its range from a bound (the planner's interior
    # point leaves its active tensions a fraction of a millinewton inside)
    near = 1e-6 * (hi - lo)
    at_lo = fixed_eq | (z <= lo + near)
    at_hi = ~fixed_eq & (z >= hi - near)
    if active is not None:
        at_lo, at_hi = at_lo | active[0], (at_hi | active[1]) & ~fixed_eq
    # a bound crossed by rounding only is clipped, not made active
    slack = 1e-13 * np.maximum(np.abs(lo), np.abs(hi))
    inv = np.empty_like(order)
    inv[order] = np.arange(len(order))
    K_top = sp.hstack([sp.diags(w), J.T], format="csr")
    K_bottom = sp.hstack([J, sp.csr_matrix((n_c, n_c))], format="csr")
    zn = z
    for _ in range(MAX_ACTIVE_ROUNDS):
        act = at_lo | at_hi
        free = ~act
        target = np.where(at_lo, lo, np.where(at_hi, hi, z))
        d_act = np.where(act, target - z, 0.0)
        top = sp.diags(free.astype(float)) @ K_top + sp.hstack(
            [sp.diags(act.astype(float)), sp.csr_matrix((n, n_c))]
        )
        K = sp.vstack([top, K_bottom], format="csr")[order][:, order].tocsc()
        lu = spla.splu(K, permc_spec="NATURAL")

        def solve(rhs: FloatArray, lu: spla.SuperLU = lu) -> FloatArray:
            return lu.solve(rhs[order])[inv]

        rhs = np.concatenate([np.where(act, d_act, -w * (z - z0)), -c])
        sol = solve(rhs)
        nu = 0.0
        if border is not None:  # the dense row g·δ = −c_b: one more solve, same factors
            c_b, g = border
            b = np.concatenate([np.where(act, 0.0, g), np.zeros(n_c)])
            y = solve(b)
            g_full = np.concatenate([g, np.zeros(n_c)])
            # NumPy's own sums, not BLAS's dot: a threaded BLAS sums in an order that
            # depends on its thread count, and an atlas's worker (one BLAS thread) must
            # give the bits the serial run gives
            nu = (np.sum(g_full * sol) + c_b) / np.sum(g_full * y)
            sol = sol - nu * y
        d, lam = sol[:n], sol[n:]
        zn = z + d
        # free variables out of their bounds: hold them on the bound
        viol_lo, viol_hi = free & (zn < lo - slack), free & (zn > hi + slack)
        # active ones whose multiplier points inside: let them go (stationarity:
        # w (zn − z0) + Jᵀ λ + ν g = μ, μ ≥ 0 on a lower bound, ≤ 0 on an upper one)
        mu = w * (zn - z0) + J.T @ lam
        if border is not None:
            mu = mu + nu * border[1]
        mu_tol = 1e-9 * float(np.max(np.abs(mu[act]), initial=0.0))
        release = (at_lo & ~fixed_eq & (mu < -mu_tol)) | (at_hi & (mu > mu_tol))
        if not (viol_lo.any() or viol_hi.any() or release.any()):
            break
        at_lo = (at_lo | viol_lo) & ~release
        at_hi = (at_hi | viol_hi) & ~release
    return np.clip(zn, lo, hi), (at_lo, at_hi)
