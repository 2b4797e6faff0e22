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
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_bvp
from scipy.ndimage import uniform_filter1d

from samen_viz.config import Scenario
from samen_viz.errors import InvalidParameterError
from samen_viz.planning.fit import distance_to_polyline
from samen_viz.planning.optimal import OptimalPlan
from samen_viz.robot import wrench_matrix

FloatArray = NDArray[np.float64]

SEED_POINTS = 200
"""Mesh points of the initial guess."""


@dataclass(frozen=True)
class IndirectResult:
    """The boundary-value solution and how it compares with the direct plan."""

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

    def to_dict(self) -> dict:
        """The ``indirect`` object of ``samen-viz plan --indirect --json``."""
        return {
            "converged": self.converged,
            "message": self.message,
            "time_s": self.time,
            "cost": self.cost,
            "max_path_diff_m": self.max_path_diff,
            "time_rel_diff": self.time_rel_diff,
            "solve_ms": self.solve_ms,
            "hamiltonian_max": self.hamiltonian_max,
        }


def solve_indirect(scenario: Scenario, direct: OptimalPlan, tol: float = 1e-6) -> IndirectResult:
    """Solve the Pontryagin boundary value problem from the direct plan of ``scenario``.

    Raises:
        InvalidParameterError: for ε = 0 (the tensions of (2.25) are then not unique).
    """
    eps = scenario.eps
    if not eps > 0.0:
        raise InvalidParameterError(
            f"the indirect method needs eps > 0 (bang-bang tensions are not unique), got {eps!r}"
        )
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
        return IndirectResult(False, str(sol.message), None, None, None, None, solve_ms)

    t_f = float(sol.p[0])
    tau = np.linspace(0.0, 1.0, 4001)
    y = sol.sol(tau)
    T, _, _ = tensions(y[0:3], y[9:12])
    effort = np.sum((rd * T) ** 2, axis=0)
    cost = t_f * float(np.trapezoid(1.0 + eps**2 * effort, tau))
    path_diff = float(np.max(distance_to_polyline(direct.trajectory.p, y[0:3].T)))
    h_max = max(abs(hamiltonian(y[:, k])) for k in range(0, y.shape[1], 20))
    return IndirectResult(
        converged=True,
        message=str(sol.message),
        time=t_f,
        cost=cost,
        max_path_diff=path_diff,
        time_rel_diff=abs(direct.time / t_f - 1.0),
        solve_ms=solve_ms,
        hamiltonian_max=h_max,
    )


__all__ = ["IndirectResult", "solve_indirect"]
