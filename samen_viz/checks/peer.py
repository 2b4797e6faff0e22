"""The paper's solver route for comparison: the same direct transcription, solved by
scipy.optimize.minimize with SLSQP (the closest open analog of MATLAB's fmincon).

It reuses the planner's NLP — objective, constraints and their derivatives as CasADi
evaluates them for IPOPT (:class:`PeerNLP`) — and differs only in the solver. SLSQP works with
dense matrices: fine for a few hundred variables, hopeless for more (at 60 nodes, 607
variables, it did not finish in five minutes here), which is why the benchmark runs it on a
coarser grid and says so.

How close SLSQP comes to IPOPT's answer is a property of scipy's SLSQP, not of this project:
``samen-viz bench --peer`` measures and prints it. What this module guarantees is that the
peer solves the planner's own NLP, and that its :class:`PeerResult` says honestly how it ended.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize

from samen_viz.outcome import Code, Outcome
from samen_viz.planning.optimal import FEAS_TOL, OptimalPlanner
from samen_viz.trajectory import Trajectory

FloatArray = NDArray[np.float64]

SLSQP_FTOL = 1e-10
"""SLSQP's ``ftol``: the precision goal of its objective (and its stopping test) [s]."""


@dataclass(frozen=True)
class PeerResult(Outcome):
    """One SLSQP solve of the optimal-control NLP."""

    code: Code
    """``Code.OK`` when SLSQP said it converged *and* its answer is feasible to
    :attr:`tolerance`; else ``SOLVER_FAILED`` (``message`` says why)."""
    message: str
    """SLSQP's own message, or why the answer is not accepted (time cap, infeasible)."""
    cost: float
    """The NLP's J at its answer [s]."""
    max_violation: float
    """Largest constraint violation at its answer (bounds of w and of g)."""
    tolerance: float
    """Largest violation of an accepted answer: the planner's own (:data:`FEAS_TOL`)."""
    iterations: int
    """SLSQP iterations."""
    solve_ms: float
    """Wall time [ms]."""
    x: FloatArray
    """Its answer, the NLP's decision vector. Shape (n_w,)."""


@dataclass(frozen=True)
class PeerNLP:
    """The planner's NLP for one start, goal and ε, as plain NumPy functions of the decision
    vector w (what SLSQP is given)."""

    planner: OptimalPlanner
    """Whose NLP it is."""
    eps: float
    """Effort weight ε [1/(N·m)]."""
    lbx: FloatArray
    """Lower bounds of w. Shape (n_w,)."""
    ubx: FloatArray
    """Upper bounds of w. Shape (n_w,)."""
    lbg: FloatArray
    """Lower bounds of g (equal to ``ubg`` for the dynamics). Shape (n_g,)."""
    ubg: FloatArray
    """Upper bounds of g. Shape (n_g,)."""

    @classmethod
    def of(cls, planner: OptimalPlanner, start: ArrayLike, goal: ArrayLike, eps: float) -> PeerNLP:
        """The NLP ``planner`` solves from rest at ``start`` [m] to rest at ``goal`` [m]."""
        b = planner.bounds(start, goal)
        return cls(planner, float(eps), b.lbx, b.ubx, b.lbg, b.ubg)

    def objective(self, w: FloatArray) -> float:
        """J(w) [s]."""
        return float(self.planner.nlp_function("nlp_f")(w, self.eps))

    def gradient(self, w: FloatArray) -> FloatArray:
        """∂J/∂w. Shape (n_w,)."""
        return np.asarray(self.planner.nlp_function("nlp_grad_f")(w, self.eps)[1]).ravel()

    def constraints(self, w: FloatArray) -> FloatArray:
        """g(w): dynamics residuals, then the interpolant's hull points. Shape (n_g,)."""
        return np.asarray(self.planner.nlp_function("nlp_g")(w, self.eps)).ravel()

    def jacobian(self, w: FloatArray) -> FloatArray:
        """∂g/∂w, dense. Shape (n_g, n_w)."""
        return np.asarray(ca.densify(self.planner.nlp_function("nlp_jac_g")(w, self.eps)[1]))

    def violation(self, w: FloatArray) -> float:
        """Largest violation of the bounds of g and of w at ``w`` (0 when feasible)."""
        g = self.constraints(w)
        return max(
            0.0,
            float(np.max(np.maximum(self.lbg - g, g - self.ubg))),
            float(np.max(np.maximum(self.lbx - w, w - self.ubx))),
        )


def solve_with_slsqp(
    planner: OptimalPlanner,
    start: ArrayLike,
    goal: ArrayLike,
    eps: float,
    seed: Trajectory,
    max_iter: int = 1000,
    time_cap_s: float | None = None,
    on_iteration: Callable[[int, float], None] | None = None,
) -> PeerResult:
    """Solve the planner's NLP from ``seed`` with SLSQP instead of IPOPT.

    ``time_cap_s`` stops it after that many seconds (its result then says so);
    ``on_iteration(k, seconds)`` is called after each iteration (a progress line)."""
    nlp = PeerNLP.of(planner, start, goal, eps)
    guess = planner.guess_from(seed)
    w0 = np.clip(planner.decision_vector(guess), nlp.lbx, nlp.ubx)
    eq = nlp.lbg == nlp.ubg
    lbg, ubg = nlp.lbg, nlp.ubg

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

    g, jac = nlp.constraints, nlp.jacobian
    res = minimize(
        nlp.objective,
        w0,
        jac=nlp.gradient,
        bounds=list(zip(nlp.lbx, nlp.ubx, strict=True)),
        constraints=[
            {"type": "eq", "fun": lambda w: g(w)[eq], "jac": lambda w: jac(w)[eq]},
            # lbg ≤ g ≤ ubg as two one-sided constraints ≥ 0
            {"type": "ineq", "fun": lambda w: g(w)[~eq] - lbg[~eq], "jac": lambda w: jac(w)[~eq]},
            {"type": "ineq", "fun": lambda w: ubg[~eq] - g(w)[~eq], "jac": lambda w: -jac(w)[~eq]},
        ],
        method="SLSQP",
        options={"maxiter": max_iter, "ftol": SLSQP_FTOL},
        callback=step,
    )
    solve_ms = 1e3 * (time.perf_counter() - t0)
    w = np.asarray(res.x, dtype=float)
    viol = nlp.violation(w)
    capped = time_cap_s is not None and 1e-3 * solve_ms > time_cap_s and not res.success
    message = str(res.message)
    if capped:
        message = f"stopped at the {time_cap_s:g} s cap"
    elif res.success and viol > FEAS_TOL:  # SLSQP's own test is looser than ours
        message = (
            f"{message}, but its largest constraint violation {viol:.1e} is above "
            f"{FEAS_TOL:g}: not accepted"
        )
    return PeerResult(
        code=Code.OK if bool(res.success) and viol <= FEAS_TOL else Code.SOLVER_FAILED,
        message=message,
        cost=nlp.objective(w),
        max_violation=viol,
        tolerance=FEAS_TOL,
        iterations=int(res.nit),
        solve_ms=solve_ms,
        x=w,
    )


__all__ = ["SLSQP_FTOL", "PeerNLP", "PeerResult", "solve_with_slsqp"]
