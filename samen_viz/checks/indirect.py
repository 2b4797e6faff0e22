"""The paper's own route, Eqs. (2.21)–(2.25): Pontryagin's conditions as a boundary value
problem, solved with scipy's ``solve_bvp`` and seeded from the direct solution.

States x = (p, v), costates λ = (λ_p, λ_v), final time free. With time scaled to τ = t/t_f,

    H = 1 + ε² r_d² Σ T_i² + λ_p·v + λ_v·(W(p) T / m + g),                         (2.22)
    ∂H/∂T_i = 0  ⇒  T_i = clip(−λ_v·u_i / (2 m ε² r_d²), T_min, T_max),              (2.25)
    λ̇_p = −∂H/∂p = Σ_i T_i (I − u_i u_iᵀ) λ_v / (m L_i),   λ̇_v = −λ_p,             (2.23)

with x(0) = (start, 0), x(1) = (goal, 0) and H(t_f) = 0 (free final time). The clipped
tensions are the pointwise minimizers of H over the bounds (2.24); ε must be > 0 for them to
be unique. The seed: the direct plan's states, and λ_v from the optimality condition
λ_v·u_i = −2 m ε² r_d² T_i fitted on the cables that are not at a bound, λ_p = −λ̇_v.

Scope. These conditions know the tension bounds only, not the state constraints (the speed
bound on each axis, the frame's box): where one of those is active along the direct plan, the
boundary value problem is that of another problem, and its solution is no cross-check. The
cross-check is then reported as not applicable, with the reason, and not solved.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_bvp
from scipy.ndimage import uniform_filter1d

from samen_viz import cables
from samen_viz.checks.theorem2 import distance_to_polyline
from samen_viz.config import RobotParams, Scenario
from samen_viz.native import native
from samen_viz.outcome import Code, Outcome
from samen_viz.planning.optimal import OptimalPlan
from samen_viz.robot import wrench_matrix

FloatArray = NDArray[np.float64]

SEED_POINTS = 200
"""Mesh points of the initial guess."""


ACTIVE_MULTIPLIER = 1e-6
"""A state constraint of the direct NLP counts as active where its multiplier exceeds this
fraction of J (inactive ones sit near the interior-point barrier, ~1e-8 here; active ones at
1e-4 and above)."""

ACTIVE_TOL = 1e-3
"""Without multipliers (a timed path returned as the plan), a state constraint counts as
active where the plan comes within this fraction of it (of v_max; of the box's side)."""


@dataclass(frozen=True)
class IndirectResult(Outcome):
    """The boundary-value solution and how it compares with the direct plan (``ok``: it
    applies and solve_bvp met its tolerance)."""

    code: Code
    """``Code.OK``; ``NOT_APPLICABLE`` where the indirect conditions do not describe this
    problem (ε = 0, or a state constraint active along the direct plan: nothing was solved);
    ``SOLVER_FAILED`` where solve_bvp did not meet its tolerance."""
    reason: str | None
    """Why not, in words; None when ok."""
    message: str
    """solve_bvp's message."""
    time: float | None
    """Final time t_f [s]; None when not converged."""
    cost: float | None
    """J = ∫(1 + ε² Σ τ_i²) dt along the solution [s]."""
    max_path_diff: float | None
    """Largest distance of the direct plan's path from the indirect one [m]."""
    time_rel_diff: float | None
    """|t_f,direct / t_f,indirect − 1|."""
    solve_ms: float
    """Wall time of solve_bvp [ms]."""
    hamiltonian_max: float | None = None
    """Largest |H| along the solution: an autonomous problem with free final time keeps
    H ≡ 0 on its optimum, so this measures how optimal the solution is."""

    def summary(self) -> str:
        """The cross-check in one sentence."""
        if self.code == Code.NOT_APPLICABLE:
            return f"Indirect (Pontryagin) cross-check: not applicable — {self.reason}."
        if not self.ok:
            return f"Indirect (Pontryagin, solve_bvp): did not converge — {self.message}."
        return (
            f"Indirect (Pontryagin, solve_bvp): t_f = {self.time:.6f} s, J = {self.cost:.6f}; "
            f"the direct plan's t_f differs by {self.time_rel_diff:.2e} (relative), its path by "
            f"at most {1e3 * self.max_path_diff:.3f} mm; solved in {self.solve_ms:.0f} ms."
        )

    @property
    def applicable(self) -> bool:
        """Whether the indirect conditions describe this problem (it was solved)."""
        return self.code != Code.NOT_APPLICABLE

    @property
    def converged(self) -> bool:
        """Old name of :attr:`ok` (read-only)."""
        return self.ok

    def to_dict(self) -> dict:
        """The ``indirect`` object of ``samen-viz plan --indirect --json``."""
        return {
            "ok": self.ok,
            "code": str(self.code),
            "reason": self.reason,
            "message": self.message,
            "time_s": self.time,
            "cost": self.cost,
            "max_path_diff_m": self.max_path_diff,
            "time_rel_diff": self.time_rel_diff,
            "solve_ms": self.solve_ms,
            "hamiltonian_max": self.hamiltonian_max,
        }


def not_applicable_reason(scenario: Scenario, direct: OptimalPlan) -> str | None:
    """Why Pontryagin's conditions as posed here do not describe this plan, or None.

    They need ε > 0 (bang-bang tensions are not unique) and hold only where no state
    constraint — the speed bound on each axis, the frame's box — is active along the direct
    plan (its exported samples, away from the rest points themselves).
    """
    if not scenario.eps > 0.0:
        return f"ε = {scenario.eps:g}: bang-bang tensions are not unique (it needs ε > 0)"
    rb, traj = scenario.robot, direct.trajectory
    sol = direct.solution
    if sol is not None:  # the NLP's own word: multipliers of the interior state constraints
        scale = ACTIVE_MULTIPLIER * max(abs(direct.cost), 1.0)
        speed_on = np.any(np.abs(sol.lam_state[1:-1, 3:]) > scale, axis=1)
        speed_on = np.append(speed_on, False) | np.any(np.abs(sol.lam_hull[:, :3]) > scale, 1)
        box_on = np.any(np.abs(sol.lam_state[1:-1, :3]) > scale) or np.any(
            np.abs(sol.lam_hull[:, 3:]) > scale
        )
        t_speed = sol.t[:-1][speed_on]
    else:  # a timed path: how close it comes
        speed = np.abs(traj.v).max(axis=1)
        t_speed = traj.t[speed >= rb.v_max * (1.0 - ACTIVE_TOL)]
        lo, hi = rb.box_min, rb.box_max
        inside = np.min(np.minimum(traj.p - lo, hi - traj.p), axis=1)
        away = (np.linalg.norm(traj.p - scenario.start_world, axis=1) > 1e-3) & (
            np.linalg.norm(traj.p - scenario.goal_world, axis=1) > 1e-3
        )
        box_on = bool(np.any(away & (inside <= ACTIVE_TOL * float(np.max(hi - lo)))))
    unknown = "the indirect conditions here know only the tension bounds, so they would solve "
    if len(t_speed):
        return (
            f"the speed bound |v_i| ≤ {rb.v_max:g} m/s is active along the direct plan (from "
            f"t = {t_speed[0]:.3f} s to {t_speed[-1]:.3f} s); {unknown}another problem"
        )
    if box_on:
        return f"the frame's box is active along the direct plan; {unknown}another problem"
    return None


@dataclass(frozen=True)
class _Pontryagin:
    """Pontryagin's conditions (2.22)–(2.25) for one robot, compiled; every function takes
    y = (p, v, λ_p, λ_v) as a column, or many columns at once (an input of shape (12, m))."""

    rhs: ca.Function
    """(y, t_f, ε) → t_f (ṗ, v̇, λ̇_p, λ̇_v) in scaled time τ = t/t_f, (12, m)."""
    jac: ca.Function
    """(y, t_f, ε) → the nonzeros of ∂rhs/∂y, (nnz, m), and ∂rhs/∂t_f, (12, m)."""
    jac_rows: NDArray[np.int_]
    """Row of each nonzero of ∂rhs/∂y."""
    jac_cols: NDArray[np.int_]
    """Column of each nonzero."""
    H: ca.Function
    """(y, ε) → the Hamiltonian at the minimizing tensions, (1, m)."""
    T: ca.Function
    """(y, ε) → the minimizing tensions (2.25), (4, m)."""


@lru_cache(maxsize=4)
def _pontryagin(robot: RobotParams) -> _Pontryagin:
    """The conditions on the shared symbolic cable model (:mod:`samen_viz.cables`), with their
    Jacobian by automatic differentiation, compiled once (:mod:`samen_viz.native`)."""
    y, t_f, eps = ca.SX.sym("y", 12), ca.SX.sym("t_f"), ca.SX.sym("eps")
    p, v, lp, lv = y[0:3], y[3:6], y[6:9], y[9:12]
    T = ca.SX.sym("T", 4)
    w = eps**2 * robot.drum_radius**2
    H = 1.0 + w * ca.sumsqr(T) + ca.dot(lp, v) + ca.dot(lv, cables.acceleration(robot, p, T))
    # ∂H/∂T = 0 on each cable, clipped to the bounds: the pointwise minimizer, (2.24)–(2.25)
    T_free = -(cables.wrench(robot, p).T @ lv) / (2.0 * robot.mass * w)
    T_opt = ca.fmin(ca.fmax(T_free, robot.tension_min), robot.tension_max)
    # (2.23): λ̇_p = −∂H/∂p at the minimizing tensions (held: the envelope theorem), λ̇_v = −λ_p
    dlp = ca.substitute(-ca.jacobian(H, p).T, T, T_opt)
    rhs = t_f * ca.vertcat(v, cables.acceleration(robot, p, T_opt), dlp, -lp)
    J = ca.jacobian(rhs, y)
    rows, cols = J.sparsity().get_triplet()

    def compiled(name: str, inputs: list, outputs: list) -> ca.Function:
        return native(ca.Function(name, inputs, outputs)).function

    return _Pontryagin(
        rhs=compiled("pontryagin_rhs", [y, t_f, eps], [rhs]),
        jac=compiled(
            "pontryagin_jac", [y, t_f, eps], [ca.vertcat(*J.nonzeros()), ca.jacobian(rhs, t_f)]
        ),
        jac_rows=np.asarray(rows),
        jac_cols=np.asarray(cols),
        H=compiled("pontryagin_h", [y, eps], [ca.substitute(H, T, T_opt)]),
        T=compiled("pontryagin_t", [y, eps], [T_opt]),
    )


def solve_indirect(scenario: Scenario, direct: OptimalPlan, tol: float = 1e-6) -> IndirectResult:
    """Solve the Pontryagin boundary value problem from the direct plan of ``scenario``, or
    say why it does not apply (:func:`not_applicable_reason`) without solving."""
    reason = not_applicable_reason(scenario, direct)
    if reason is not None:
        return IndirectResult(
            Code.NOT_APPLICABLE, reason, "not solved", None, None, None, None, 0.0
        )
    eps = scenario.eps
    rb = scenario.robot
    t_min, t_max = rb.tension_min, rb.tension_max
    c = 2.0 * rb.mass * eps**2 * rb.drum_radius**2
    f = _pontryagin(rb)

    def rhs(_tau: FloatArray, y: FloatArray, par: FloatArray) -> FloatArray:
        return np.asarray(f.rhs(y, par[0], eps))

    def rhs_jac(_tau: FloatArray, y: FloatArray, par: FloatArray):
        nz, dp = f.jac(y, par[0], eps)
        dy = np.zeros((12, 12, y.shape[1]))
        dy[f.jac_rows, f.jac_cols, :] = np.asarray(nz).reshape(len(f.jac_rows), -1)
        return dy, np.asarray(dp)[:, None, :]

    def hamiltonian(y: FloatArray) -> FloatArray:  # (2.22), one value per column
        return np.asarray(f.H(y, eps)).ravel()

    start, goal = scenario.start_world, scenario.goal_world

    def bc(ya: FloatArray, yb: FloatArray, _par: FloatArray) -> FloatArray:
        return np.concatenate(
            [ya[0:3] - start, ya[3:6], yb[0:3] - goal, yb[3:6], hamiltonian(yb[:, None])]
        )

    # --- the seed -----------------------------------------------------------------------
    t_f0 = direct.time
    tq = np.linspace(0.0, t_f0, SEED_POINTS)
    state = direct.trajectory.interpolate(tq)
    held = direct.node_tensions[
        np.clip(
            (tq / t_f0 * len(direct.node_tensions)).astype(int), 0, len(direct.node_tensions) - 1
        )
    ]
    lv = np.zeros((3, SEED_POINTS))
    for k in range(SEED_POINTS):
        W = wrench_matrix(rb, state.p[k])
        free = (held[k] > t_min * 1.001) & (held[k] < t_max * 0.999)
        use = free if free.sum() >= 3 else np.ones(4, dtype=bool)
        lv[:, k] = np.linalg.lstsq(W[:, use].T, -c * held[k][use], rcond=None)[0]
    lv = uniform_filter1d(lv, 5, axis=1)
    lp = -np.gradient(lv, tq, axis=1)
    y0 = np.vstack([state.p.T, state.v.T, lp, lv])

    t0 = time.perf_counter()
    sol = solve_bvp(rhs, bc, tq / t_f0, y0, p=[t_f0], tol=tol, max_nodes=20000, fun_jac=rhs_jac)
    solve_ms = 1e3 * (time.perf_counter() - t0)
    if not sol.success:
        why = f"solve_bvp did not converge ({sol.message})"
        return IndirectResult(
            Code.SOLVER_FAILED, why, str(sol.message), None, None, None, None, solve_ms
        )

    t_f = float(sol.p[0])
    tau = np.linspace(0.0, 1.0, 4001)
    y = sol.sol(tau)
    effort = np.sum((rb.drum_radius * np.asarray(f.T(y, eps))) ** 2, axis=0)
    cost = t_f * float(np.trapezoid(1.0 + eps**2 * effort, tau))
    path_diff = float(np.max(distance_to_polyline(direct.trajectory.p, y[0:3].T)))
    h_max = float(np.max(np.abs(hamiltonian(y))))
    return IndirectResult(
        code=Code.OK,
        reason=None,
        message=str(sol.message),
        time=t_f,
        cost=cost,
        max_path_diff=path_diff,
        time_rel_diff=abs(direct.time / t_f - 1.0),
        solve_ms=solve_ms,
        hamiltonian_max=h_max,
    )


__all__ = ["IndirectResult", "not_applicable_reason", "solve_indirect"]
