"""The paper's solver route for comparison: the same direct transcription, solved by
scipy.optimize.minimize with SLSQP (the closest open analog of MATLAB's fmincon).

It reuses the planner's NLP — objective, constraints and their derivatives as CasADi
evaluates them — and differs only in the solver. SLSQP works with dense matrices: fine for a
few hundred variables, hopeless for more (at 60 nodes, 607 variables, it did not finish in
five minutes here), which is why the benchmark runs it on a coarser grid and says so.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.optimize import minimize

from samen_viz.outcome import Code, Outcome
from samen_viz.planning.optimal import OptimalPlanner
from samen_viz.trajectory import Trajectory


@dataclass(frozen=True)
class PeerResult(Outcome):
    """One SLSQP solve of the optimal-control NLP (``ok``: SLSQP's own verdict)."""

    code: Code
    """``Code.OK``, or ``SOLVER_FAILED`` (``message`` says why)."""
    message: str
    """SLSQP's message."""
    cost: float
    """J at its answer."""
    max_violation: float
    """Largest constraint violation at its answer."""
    iterations: int
    """SLSQP iterations."""
    solve_ms: float
    """Wall time [ms]."""


def solve_with_slsqp(
    planner: OptimalPlanner,
    start: np.ndarray,
    goal: np.ndarray,
    eps: float,
    seed: Trajectory,
    max_iter: int = 1000,
    time_cap_s: float | None = None,
    on_iteration: Callable[[int, float], None] | None = None,
) -> PeerResult:
    """Solve the planner's NLP from ``seed`` with SLSQP instead of IPOPT.

    ``time_cap_s`` stops it after that many seconds (its result then says so);
    ``on_iteration(k, seconds)`` is called after each iteration (a progress line)."""
    ocp = planner.ocp
    f_fn = ocp.nlp_function("nlp_f")
    g_fn = ocp.nlp_function("nlp_g")
    grad_fn = ocp.nlp_function("nlp_grad_f")
    jac_fn = ocp.nlp_function("nlp_jac_g")
    b = planner.bounds(start, goal)
    lbx, ubx = b.lbx, b.ubx
    w0 = np.clip(ocp.pack(planner.guess_from(seed)), lbx, ubx)
    eq = b.lbg == b.ubg

    def g(w: np.ndarray) -> np.ndarray:
        return np.asarray(g_fn(w, eps)).ravel()

    def jac(w: np.ndarray) -> np.ndarray:
        return np.asarray(ca.densify(jac_fn(w, eps)[1]))

    def violation(w: np.ndarray) -> float:
        gw = g(w)
        return float(np.max(np.maximum(b.lbg - gw, gw - b.ubg)))

    t0 = time.perf_counter()
    count = 0

    def step(_: object) -> None:
        nonlocal count
        count += 1
        elapsed = time.perf_counter() - t0
        if on_iteration is not None:
            on_iteration(count, elapsed)
        if time_cap_s is not None and elapsed > time_cap_s:
            raise StopIteration

    res = minimize(
        lambda w: float(f_fn(w, eps)),
        w0,
        jac=lambda w: np.asarray(grad_fn(w, eps)[1]).ravel(),
        bounds=list(zip(lbx, ubx, strict=True)),
        constraints=[
            {"type": "eq", "fun": lambda w: g(w)[eq], "jac": lambda w: jac(w)[eq]},
            # lbg ≤ g ≤ ubg as two one-sided constraints ≥ 0
            {"type": "ineq", "fun": lambda w: g(w)[~eq] - b.lbg[~eq], "jac": lambda w: jac(w)[~eq]},
            {
                "type": "ineq",
                "fun": lambda w: b.ubg[~eq] - g(w)[~eq],
                "jac": lambda w: -jac(w)[~eq],
            },
        ],
        method="SLSQP",
        options={"maxiter": max_iter, "ftol": 1e-10},
        callback=step,
    )
    solve_ms = 1e3 * (time.perf_counter() - t0)
    capped = time_cap_s is not None and 1e-3 * solve_ms > time_cap_s and not res.success
    return PeerResult(
        code=Code.OK if res.success else Code.SOLVER_FAILED,
        message=f"stopped at the {time_cap_s:g} s cap" if capped else str(res.message),
        cost=float(res.fun),
        max_violation=violation(res.x),
        iterations=int(res.nit),
        solve_ms=solve_ms,
    )
