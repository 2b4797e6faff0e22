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

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_bvp
from scipy.ndimage import uniform_filter1d

from samen_viz.config import Scenario
from samen_viz.planning.fit import distance_to_polyline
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
class IndirectResult:
    """The boundary-value solution and how it compares with the direct plan."""

    applicable: bool
    """Whether the indirect conditions describe this problem (ε > 0 and no state constraint
    active along the direct plan); when not, nothing was solved."""
    reason: str | None
    """Why not applicable; None when applicable."""
    converged: bool
    """Whether solve_bvp met its tolerance."""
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
        if not self.applicable:
            return f"Indirect (Pontryagin) cross-check: not applicable — {self.reason}."
        if not self.converged:
            return f"Indirect (Pontryagin, solve_bvp): did not converge — {self.message}."
        return (
            f"Indirect (Pontryagin, solve_bvp): t_f = {self.time:.6f} s, J = {self.cost:.6f}; "
            f"the direct plan's t_f differs by {self.time_rel_diff:.2e} (relative), its path by "
            f"at most {1e3 * self.max_path_diff:.3f} mm; solved in {self.solve_ms:.0f} ms."
        )

    def to_dict(self) -> dict:
        """The ``indirect`` object of ``samen-viz plan --indirect --json``."""
        return {
            "applicable": self.applicable,
            "reason": self.reason,
            "converged": self.converged,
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


def solve_indirect(scenario: Scenario, direct: OptimalPlan, tol: float = 1e-6) -> IndirectResult:
    """Solve the Pontryagin boundary value problem from the direct plan of ``scenario``, or
    say why it does not apply (:func:`not_applicable_reason`) without solving."""
    reason = not_applicable_reason(scenario, direct)
    if reason is not None:
        return IndirectResult(False, reason, False, "not solved", None, None, None, None, 0.0)
    eps = scenario.eps
    rb = scenario.robot
    m, rd, t_min, t_max = rb.mass, rb.drum_radius, rb.tension_min, rb.tension_max
    anchors, g = rb.anchors_world, rb.gravity_world
    c = 2.0 * m * eps**2 * rd**2

    def tensions(p: FloatArray, lv: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        d = anchors[:, :, None] - p[None, :, :]  # (4, 3, K)
        L = np.linalg.norm(d, axis=1)
        U = d / L[:, None, :]
        T = np.clip(-np.einsum("ijk,jk->ik", U, lv) / c, t_min, t_max)  # (2.25)
        return T, U, L

    def rhs(_tau: FloatArray, y: FloatArray, par: FloatArray) -> FloatArray:
        p, v, lp, lv = y[0:3], y[3:6], y[6:9], y[9:12]
        T, U, L = tensions(p, lv)
        acc = np.einsum("ijk,ik->jk", U, T) / m + g[:, None]
        proj = lv[None, :, :] - U * np.einsum("ijk,jk->ik", U, lv)[:, None, :]
        dlp = np.einsum("ik,ijk->jk", T / (m * L), proj)  # (2.23)
        return par[0] * np.vstack([v, acc, dlp, -lp])

    def hamiltonian(y: FloatArray) -> float:  # (2.22)
        p, v, lp, lv = y[0:3], y[3:6], y[6:9], y[9:12]
        T, U, _ = tensions(p[:, None], lv[:, None])
        acc = (np.einsum("ijk,ik->jk", U, T) / m + g[:, None])[:, 0]
        return float(1.0 + eps**2 * rd**2 * np.sum(T**2) + lp @ v + lv @ acc)

    start, goal = scenario.start_world, scenario.goal_world

    def bc(ya: FloatArray, yb: FloatArray, _par: FloatArray) -> FloatArray:
        return np.concatenate(
            [ya[0:3] - start, ya[3:6], yb[0:3] - goal, yb[3:6], [hamiltonian(yb)]]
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
    sol = solve_bvp(rhs, bc, tq / t_f0, y0, p=[t_f0], tol=tol, max_nodes=20000)
    solve_ms = 1e3 * (time.perf_counter() - t0)
    if not sol.success:
        return IndirectResult(True, None, False, str(sol.message), None, None, None, None, solve_ms)

    t_f = float(sol.p[0])
    tau = np.linspace(0.0, 1.0, 4001)
    y = sol.sol(tau)
    T, _, _ = tensions(y[0:3], y[9:12])
    effort = np.sum((rd * T) ** 2, axis=0)
    cost = t_f * float(np.trapezoid(1.0 + eps**2 * effort, tau))
    path_diff = float(np.max(distance_to_polyline(direct.trajectory.p, y[0:3].T)))
    h_max = max(abs(hamiltonian(y[:, k])) for k in range(0, y.shape[1], 20))
    return IndirectResult(
        applicable=True,
        reason=None,
        converged=True,
        message=str(sol.message),
        time=t_f,
        cost=cost,
        max_path_diff=path_diff,
        time_rel_diff=abs(direct.time / t_f - 1.0),
        solve_ms=solve_ms,
        hamiltonian_max=h_max,
    )


__all__ = ["IndirectResult", "not_applicable_reason", "solve_indirect"]
