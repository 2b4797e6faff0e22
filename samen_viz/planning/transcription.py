"""Direct transcription of a free-final-time optimal control problem for a point mass.

The machinery under the optimal planner (and, in the tests, under the bead-on-a-wire check):
a point mass ``p̈ = a(p, u)`` with controls ``u`` held constant over each of N equal intervals
(zero-order hold, as a digital drive applies them), final time t_f free, cost

    J = t_f + ε² Σ_k h · effort(u_k),      h = t_f / N.

Why this transcription. The end effector is a point mass whose acceleration depends on
position only through the cable directions, which turn slowly (cables are metres long and an
interval moves the camera by millimetres), so with u held the acceleration a(t) along an
interval is smooth and nearly quadratic in time. Simpson's rule integrates it exactly then:

    v_{k+1} = v_k + h (a_0 + 4 a_m + a_1) / 6,
    p_{k+1} = p_k + h v_k + h² (a_0 + 2 a_m) / 6,

with a_0, a_m, a_1 = a(·, u_k) at p_k, at the cubic-Hermite midpoint
p_m = (p_k + p_{k+1})/2 − h (v_{k+1} − v_k)/8, and at p_{k+1}. Three evaluations of a(p, u)
per interval and no nested integrator keep the exact Hessian cheap: a multiple-shooting RK4
transcription of the same problem gave the same cost at several times the solve time, and the
one-point (midpoint) rule, half as costly again, left the ε = 0 plan 2 mm/s short of rest when
its tensions were replayed (hard braking turns the cables fastest), where this rule leaves
0.3 mm/s. The nodes, with their velocities, define the motion between them by cubic Hermite
interpolation.

Between the nodes, too. The bounds on position (the frame's box) and on each velocity
component hold at the nodes as bounds on the variables; between them the motion is the cubic
Hermite curve, whose Bézier control points are p_k, p_k + h v_k/3, p_{k+1} − h v_{k+1}/3,
p_{k+1}, and whose velocity is the quadratic with Bézier coefficients v_k,
3 (p_{k+1} − p_k)/h − v_k − v_{k+1}, v_{k+1}. A Bézier curve lies in the convex hull of its
control points, so keeping the two inner position points in the box and the middle velocity
coefficient within ±v_max (nine inequalities per interval) keeps every point of the
interpolated motion within the bounds — not only the nodes. The inner points are held
``HULL_MARGIN`` (relative) inside the bounds to absorb the solver's constraint tolerance —
but the two that coincide with the start and the goal (at rest there), which may lie on a
face of the box.

CasADi is used here only; solutions leave as NumPy.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from samen_viz.errors import InvalidParameterError
from samen_viz.native import (
    CachedFunction,
    NativeFunction,
    cache_function,
    cached_function,
    cached_native,
    native,
    stops,
)
from samen_viz.outcome import Code, Outcome
from samen_viz.validate import check_number

FloatArray = NDArray[np.float64]

AccelFn = Callable[[ca.SX, ca.SX], ca.SX]
"""a(p, u): acceleration [m/s²] of the point mass at p (3,) under controls u (n_u,)."""

_DERIVATIVES = ("grad_f", "jac_g", "hess_l")
"""The NLP's derivative functions CasADi builds for IPOPT (``nlp_grad_f``, …)."""

_IPOPT_COLD = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.tol": 1e-8,
    "ipopt.max_iter": 1000,
    "print_time": False,
}
# A warm start from a nearby solution: start the barrier small and keep the previous
# multipliers, so IPOPT does not walk back to the centre of the feasible region. The barrier
# starts at 1e-9: a goal moved 1 cm then converges in the Newton steps themselves, where 1e-8
# took two more iterations to bring the barrier down. The tolerance is 1e-7 on the KKT error,
# the constraints kept to 1e-8: the first Newton step from a secant-predicted start
# (:meth:`PointMassOCP.solve`) leaves a dual infeasibility of 2–5e-8, and J then agrees with
# a 1e-8 solve to ~3e-8 relative (the planner promises 1e-6). The fixed variables (start and
# goal) are equality constraints: their multipliers then come from the KKT system, not from a
# gradient evaluated at every iteration, and at ε = 0 IPOPT needs 2 iterations instead of 5.
# No gradient scaling: the problem is well scaled (seconds, metres, newtons × r_d), and
# scaling from the warm point cost an iteration at ε = 0. MUMPS without its scaling passes and
# with QAMD ordering: the KKT matrix is banded and well scaled; the scalings were a third of
# the analysis.
_IPOPT_WARM = {
    **_IPOPT_COLD,
    "ipopt.max_iter": 200,
    "ipopt.tol": 1e-7,
    "ipopt.constr_viol_tol": 1e-8,
    "ipopt.warm_start_init_point": "yes",
    "ipopt.mu_init": 1e-9,
    "ipopt.mu_strategy": "monotone",
    "ipopt.fixed_variable_treatment": "make_constraint",
    "ipopt.nlp_scaling_method": "none",
    "ipopt.mumps_scaling": 0,
    "ipopt.mumps_permuting_scaling": 0,
    "ipopt.mumps_pivot_order": 6,
    "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_bound_frac": 1e-9,
    "ipopt.warm_start_slack_bound_push": 1e-9,
    "ipopt.warm_start_slack_bound_frac": 1e-9,
    "ipopt.warm_start_mult_bound_push": 1e-9,
}


HULL_MARGIN = 1e-7
"""How far inside its bounds the interpolant's inner control points are kept, relative to the
bound's scale (v_max; the box's largest side): above the solver's constraint tolerance, far
below anything physical."""


@dataclass(frozen=True)
class Bounds:
    """Bounds of the decision vector and of the constraints."""

    lbx: FloatArray
    """Lower bounds of w. Shape (n_w,)."""
    ubx: FloatArray
    """Upper bounds of w. Shape (n_w,)."""
    lbg: FloatArray
    """Lower bounds of g (0 for the dynamics). Shape (n_g,)."""
    ubg: FloatArray
    """Upper bounds of g. Shape (n_g,)."""


@dataclass(frozen=True)
class OCPGuess:
    """An initial guess on the transcription's grid."""

    t_f: float
    """Final time [s]."""
    p: FloatArray
    """Node positions [m]. Shape (N+1, 3)."""
    v: FloatArray
    """Node velocities [m/s]. Shape (N+1, 3)."""
    u: FloatArray
    """Interval controls. Shape (N, n_u)."""


@dataclass(frozen=True)
class OCPSolution(Outcome):
    """One solve of the transcription (``ok``: the solver reports a (locally) optimal,
    feasible point)."""

    code: Code
    """``Code.OK``, or ``SOLVER_FAILED`` (``status`` says why)."""
    status: str
    """The solver's return status."""
    iterations: int
    """Solver iterations."""
    solve_ms: float
    """Wall time of the solve [ms]."""
    cost: float
    """Objective J at the solution."""
    t_f: float
    """Final time [s]."""
    p: FloatArray
    """Node positions [m]. Shape (N+1, 3)."""
    v: FloatArray
    """Node velocities [m/s]. Shape (N+1, 3)."""
    u: FloatArray
    """Interval controls. Shape (N, n_u)."""
    max_violation: float
    """Largest constraint violation at the solution: dynamics residual, or how far the
    interpolant's control points leave their bounds."""
    raw: tuple[FloatArray, FloatArray, FloatArray]
    """Primal point and bound/constraint multipliers, for warm starts."""
    lam_state: FloatArray
    """Multipliers of the node state bounds (box, speed); nonzero where a bound is active
    (at the first and last node they are those of the rest conditions). Shape (N+1, 6)."""
    lam_hull: FloatArray
    """Multipliers of the interpolant's hull constraints (speed, then the two inner position
    points); nonzero where one is active. Shape (N, 9)."""

    @property
    def t(self) -> FloatArray:
        """Node times [s]. Shape (N+1,)."""
        return np.linspace(0.0, self.t_f, len(self.p))


def simpson_intervals(
    accel: AccelFn,
    X: list[ca.SX],
    U: list[ca.SX],
    h: ca.SX,
    effort: Callable[[ca.SX], ca.SX] | None = None,
    path_equalities: Callable[[ca.SX, ca.SX, ca.SX], ca.SX] | None = None,
) -> tuple[list[ca.SX], list[ca.SX], ca.SX | float]:
    """The constraints of consecutive intervals of one step ``h`` (see the module's
    docstring): each interval's Simpson defects (velocity, then position; then its path
    equalities, if any) and its nine hull rows (the velocity's middle Bézier coefficient, the
    two inner position points), and the sum of effort(u_k) over the intervals (0 without
    ``effort``). ``X`` holds the len(U) + 1 node states (p, v), ``U`` the held controls.

    Returns:
        The defects, the hull rows (each a list of SX columns, in interval order) and the
        effort sum.
    """
    g, hull, effort_sum = [], [], 0
    for k in range(len(U)):
        p0, v0, p1, v1 = X[k][:3], X[k][3:], X[k + 1][:3], X[k + 1][3:]
        # --- dynamics: Simpson's rule with the control held, exact for a quadratic force ----
        p_mid = 0.5 * (p0 + p1) - h * (v1 - v0) / 8.0
        a0, am, a1 = accel(p0, U[k]), accel(p_mid, U[k]), accel(p1, U[k])
        g.append(v1 - v0 - h * (a0 + 4.0 * am + a1) / 6.0)
        g.append(p1 - p0 - h * v0 - h * h * (a0 + 2.0 * am) / 6.0)
        if path_equalities is not None:
            g.append(path_equalities(p_mid, 0.5 * (v0 + v1), U[k]))
        if effort is not None:
            effort_sum = effort_sum + effort(U[k])
        # --- the interpolant between the nodes: Bézier hull within the bounds --------------
        hull += [3.0 * (p1 - p0) / h - v0 - v1, p0 + h * v0 / 3.0, p1 - h * v1 / 3.0]
    return g, hull, effort_sum


class PointMassOCP:
    """Free-final-time, minimum J OCP of a point mass, built once and re-solved.

    Decision variables are ordered stage-wise, [x_0, u_0, x_1, u_1, …, x_N, t_f], with
    x = (p, v). Start and goal states are imposed through equal lower and upper bounds, so a new
    start, goal, velocity bound or control bound needs no rebuild; ε is an NLP parameter.
    """

    def __init__(
        self,
        accel: AccelFn,
        n_u: int,
        nodes: int,
        effort: Callable[[ca.SX], ca.SX] | None = None,
        path_equalities: Callable[[ca.SX, ca.SX, ca.SX], ca.SX] | None = None,
        cached_derivatives: bool = False,
    ) -> None:
        """Build the NLP.

        Args:
            accel: a(p, u), the acceleration under controls u.
            n_u: number of controls.
            nodes: number of intervals N (≥ 2).
            effort: effort(u) per unit time, weighted by ε²; None for pure minimum time.
            path_equalities: g(p_mid, v_mid, u) = 0 imposed on every interval, if any.
            cached_derivatives: when :meth:`compile_derivatives` cached this NLP's compiled
                Jacobian and Hessian before, load them and give them to both solvers, so
                that CasADi does not derive them (most of the build); else build as usual.
                Either way, when the private cache holds this NLP's CSE'd Jacobian and
                Hessian (:meth:`build_cse_derivatives`) and no compiled ones are loaded,
                both solvers get those instead of CasADi deriving its own: they compute
                the same bits, a quarter faster, and load in about the time deriving takes.
        """
        check_number("nodes", nodes, 2, math.inf, integer=True, param="nodes")
        self.nodes = nodes
        self.n_u = n_u
        t0 = time.perf_counter()
        w, eps, cost, g_all = self._transcribe(accel, effort, path_equalities)
        self.n_g = int(g_all.shape[0])
        self.n_eq = self.n_g - 9 * nodes
        nlp = {"x": w, "p": eps, "f": cost, "g": g_all}
        self._nlp = nlp
        self._nlp_fn = ca.Function("ocp_nlp", [nlp["x"], eps], [cost, g_all])
        self._serialized: str | None = None
        loaded = self._cached() if cached_derivatives else None
        self.native_derivatives = loaded is not None
        """Whether the solvers use the compiled Jacobian and Hessian (:meth:`compile_derivatives`,
        or loaded from the cache at build)."""
        self._cse = self._cached_cse() if loaded is None else None
        self.cse_derivatives = self._cse is not None
        """Whether the warm solver's Jacobian and Hessian in CasADi's VM are the CSE'd ones
        (:meth:`build_cse_derivatives`, or loaded from the cache at build: then the cold
        solver's too); while ``native_derivatives``, the compiled ones are used instead."""
        given = loaded or (None if self._cse is None else _functions(self._cse))
        if given is None:
            self._cold = ca.nlpsol("ocp_cold", "ipopt", nlp, _IPOPT_COLD)
            self._warm = self._warm_solver("ocp_warm", {})
        else:
            tag = "native" if loaded is not None else "cse"
            fns = {"jac_g": given["jac_g"], "hess_lag": given["hess_l"]}
            self._cold = ca.nlpsol(f"ocp_cold_{tag}", "ipopt", nlp, {**_IPOPT_COLD, **fns})
            self._warm = self._warm_solver(f"ocp_warm_{tag}", given)
        self._loaded = loaded
        self._g_bounds: tuple[FloatArray, FloatArray, ca.DM, ca.DM] | None = None
        self.build_ms = 1e3 * (time.perf_counter() - t0)

        # index helpers into w
        stride = 6 + n_u
        self.n_w = stride * nodes + 6 + 1
        base = np.arange(nodes + 1) * stride
        self._ix = base[:, None] + np.arange(6)  # (N+1, 6)
        self._iu = base[:-1, None] + 6 + np.arange(n_u)  # (N, n_u)
        self._itf = self.n_w - 1

    def _transcribe(
        self,
        accel: AccelFn,
        effort: Callable[[ca.SX], ca.SX] | None,
        path_equalities: Callable[[ca.SX, ca.SX, ca.SX], ca.SX] | None,
    ) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
        """The NLP's symbols: the decision vector w, the parameter ε, the cost J, Eq. (2.20),
        and the constraints g (the defects, then the hull rows, :func:`simpson_intervals`).
        A subclass with other phases (:class:`~samen_viz.planning.multiphase.MultiPhaseOCP`)
        makes its own and keeps the solvers, their derivatives and their cache."""
        nodes = self.nodes
        X = [ca.SX.sym(f"x{k}", 6) for k in range(nodes + 1)]
        U = [ca.SX.sym(f"u{k}", self.n_u) for k in range(nodes)]
        t_f = ca.SX.sym("t_f")
        eps = ca.SX.sym("eps")
        h = t_f / nodes
        g, hull, effort_sum = simpson_intervals(accel, X, U, h, effort, path_equalities)
        # --- objective: time plus weighted effort, Eq. (2.20) -------------------------------
        cost = t_f + eps**2 * h * effort_sum
        w = []
        for k in range(nodes):
            w += [X[k], U[k]]
        w += [X[nodes], t_f]
        return ca.vertcat(*w), eps, cost, ca.vertcat(*g, *hull)

    def compile_derivatives(self, flags: tuple[str, ...] = ("-O1",)) -> dict[str, NativeFunction]:
        """Compile the NLP's constraint Jacobian and Lagrangian Hessian to native code and let
        warm solves use them (most of a warm solve's time is spent evaluating the Hessian in
        CasADi's virtual machine). The first time this takes a minute or more of compiling;
        then the libraries load from the private cache (:mod:`samen_viz.native`) in under a
        second, found by this NLP (whichever functions they were compiled from). Before a
        compile, the warm solver gets the CSE'd derivatives for its VM
        (:meth:`build_cse_derivatives`: seconds the first time, then from the cache), which
        it keeps when either cannot be compiled (the Hessian is not tried when the Jacobian
        failed).

        Safe to call from another thread: the warm solver is replaced in one assignment, and a
        solve already running finishes with the one it started with.

        Returns:
            Each function's :class:`~samen_viz.native.NativeFunction` (its source and time).
        """
        if self._loaded is not None:  # loaded from the cache at build: nothing to derive
            return {n: NativeFunction(f, "cache", 0.0, None) for n, f in self._loaded.items()}
        since = stops()  # an app stopped during the seconds before a compile starts none
        t0 = time.perf_counter()
        found = self._cached(flags)  # compiled before from this NLP (from whichever functions)
        if found is not None:
            self._warm = self._warm_solver("ocp_warm_native", found)
            self.native_derivatives = True
            ms = 1e3 * (time.perf_counter() - t0) / len(found)
            return {n: NativeFunction(f, "cache", ms, None) for n, f in found.items()}
        # the CSE'd ones first (seconds; a minute or more of compiling follows): the warm
        # solves use them meanwhile, and for good when the compile fails
        self.build_cse_derivatives()
        built: dict[str, NativeFunction] = {}
        for name in ("jac_g", "hess_l"):
            fn = self._cold.get_function(f"nlp_{name}")
            built[name] = native(fn, flags, origin=self._origin(), since=since)
            if built[name].source == "vm":  # failed or stopped: the rest is not worth it
                return built
        compiled = {name: b.function for name, b in built.items()}
        self._warm = self._warm_solver("ocp_warm_native", compiled)
        self.native_derivatives = True
        return built

    def _origin(self) -> str:
        """The NLP as CasADi serializes it: what its compiled and CSE'd derivatives are
        cached under (made when first asked for: 20 ms at 60 nodes, 3 % of a build, which a
        planner need not spend when the cache holds nothing of its :meth:`_label`)."""
        if self._serialized is None:
            self._serialized = self._nlp_fn.serialize()
        return self._serialized

    def _label(self) -> str:
        """The NLP's sizes, which its CSE'd derivatives' cache entries are labelled with: a
        planner looks its own up (and serializes its NLP for the key) only when the cache
        holds some of the same sizes."""
        return f"{self._nlp['x'].shape[0]}w{self.n_g}g"

    def _cached(self, flags: tuple[str, ...] = ("-O1",)) -> dict[str, ca.Function] | None:
        """This NLP's compiled Jacobian and Hessian from the private cache, or None."""
        loaded = {}
        for name in ("jac_g", "hess_l"):
            fn = cached_native(self._origin(), f"nlp_{name}", flags)
            if fn is None:
                return None
            loaded[name] = fn
        return loaded

    def build_cse_derivatives(self) -> dict[str, CachedFunction]:
        """Give the warm solver the NLP's constraint Jacobian and Lagrangian Hessian rebuilt
        with CasADi's common-subexpression elimination, for its VM: from the private cache
        (0.4 s at 60 nodes), else built now (≈ 3 s at 60 nodes, most of it the
        Hessian's elimination) and cached, so that later planners of this NLP load them at
        build (``__init__``). They compute the same bits as CasADi's own, with the same
        sparsity, in a quarter fewer instructions (at 60 nodes 88k against 118k for the
        Jacobian, 206k against 277k for the Hessian): a warm re-plan evaluates the Hessian
        once and the Jacobian twice. The cold solver keeps its functions (replacing it
        would cost another solver build); with compiled derivatives in use, the warm solver
        keeps those. :meth:`compile_derivatives` calls this before it compiles.

        Safe to call from another thread, as :meth:`compile_derivatives` is.

        Returns:
            Each function's :class:`~samen_viz.native.CachedFunction` (its source and time);
            the same again on a later call.
        """
        if self._cse is not None:
            return self._cse
        built: dict[str, CachedFunction] = {}
        for name in ("jac_g", "hess_l"):
            t0 = time.perf_counter()
            found = self._load_cse(name)
            if found is None:
                fn = _with_cse(self._cold.get_function(f"nlp_{name}"))
                kept = cache_function(self._origin(), fn, self._label()) is not None
                found = CachedFunction(fn, "built", 1e3 * (time.perf_counter() - t0), kept)
            built[name] = found
        if not self.native_derivatives:
            self._warm = self._warm_solver("ocp_warm_cse", _functions(built))
        self._cse = built
        self.cse_derivatives = True
        return built

    def _cached_cse(self) -> dict[str, CachedFunction] | None:
        """This NLP's CSE'd Jacobian and Hessian from the private cache, or None."""
        loaded = {}
        for name in ("jac_g", "hess_l"):
            found = self._load_cse(name)
            if found is None:
                return None
            loaded[name] = found
        return loaded

    def _load_cse(self, name: str) -> CachedFunction | None:
        """The CSE'd ``nlp_<name>`` of this NLP from the private cache, if it is there and
        takes and gives what CasADi's own would (the NLP's inputs — x, p, and for the
        Hessian λ_f, λ_g — and its outputs' shapes: a check of shape, not of content, which
        the cache has checked against its hash)."""
        t0 = time.perf_counter()
        fn = cached_function(self._origin, f"nlp_{name}", self._label())
        n_w, n_g = int(self._nlp["x"].shape[0]), self.n_g
        shapes = {
            "jac_g": ([(n_w, 1), (1, 1)], [(n_g, 1), (n_g, n_w)]),
            "hess_l": ([(n_w, 1), (1, 1), (1, 1), (n_g, 1)], [(n_w, n_w)]),
        }
        if fn is None or shapes[name] != (
            [fn.size_in(i) for i in range(fn.n_in())],
            [fn.size_out(i) for i in range(fn.n_out())],
        ):
            return None
        return CachedFunction(fn, "cache", 1e3 * (time.perf_counter() - t0), True)

    def _warm_solver(
        self,
        name: str,
        derivatives: dict[str, ca.Function],
        options: dict[str, Any] = _IPOPT_WARM,
    ) -> ca.Function:
        """IPOPT with the warm-start ``options``. It differs from the cold solver only in
        those: it takes the cold one's derivative functions (building them again would double
        the build time) but for those given in ``derivatives`` (compiled ones), by name."""
        fns = {
            d: derivatives[d] if d in derivatives else self._cold.get_function(f"nlp_{d}")
            for d in _DERIVATIVES
        }
        fns["hess_lag"] = fns.pop("hess_l")  # the option's name for nlp_hess_l
        return ca.nlpsol(name, "ipopt", self._nlp, {**options, **fns})

    def nlp_function(self, name: str) -> ca.Function:
        """One of the NLP's functions as CasADi builds them for the solver (``nlp_f``,
        ``nlp_g``, ``nlp_grad_f``, ``nlp_jac_g``, …): the same problem for another solver."""
        return self._cold.get_function(name)

    def pack(self, guess: OCPGuess) -> FloatArray:
        """The decision vector of a guess."""
        w = np.empty(self.n_w)
        w[self._ix] = np.hstack([guess.p, guess.v])
        w[self._iu] = guess.u
        w[self._itf] = guess.t_f
        return w

    def bounds(
        self,
        start: ArrayLike,
        goal: ArrayLike,
        box_lo: ArrayLike,
        box_hi: ArrayLike,
        v_max: float,
        u_lo: ArrayLike,
        u_hi: ArrayLike,
        t_f_range: tuple[float, float] = (1e-5, 60.0),
        goal_velocity_free: bool = False,
    ) -> Bounds:
        """Rest at start (and goal), the box and |v_i| ≤ v_max at the nodes and between them,
        the control range."""
        box_lo, box_hi = np.asarray(box_lo, float), np.asarray(box_hi, float)
        lbx, ubx, hull_lo, hull_hi = self._box_bounds(box_lo, box_hi, v_max, u_lo, u_hi)
        rest_start = np.concatenate([np.asarray(start, float), np.zeros(3)])
        lbx[self._ix[0]] = ubx[self._ix[0]] = rest_start
        lbx[self._ix[-1][:3]] = ubx[self._ix[-1][:3]] = np.asarray(goal, float)
        if not goal_velocity_free:
            lbx[self._ix[-1][3:]] = ubx[self._ix[-1][3:]] = 0.0
        lbx[self._itf], ubx[self._itf] = t_f_range
        # the first interval's first inner point is the start (v = 0 there), the last one's
        # second is the goal: exactly on a face of the box they may be, no margin for them
        hull_lo[0, 3:6], hull_hi[0, 3:6] = box_lo, box_hi
        hull_lo[-1, 6:9], hull_hi[-1, 6:9] = box_lo, box_hi
        return self._with_hull(lbx, ubx, hull_lo, hull_hi)

    def _box_bounds(
        self,
        box_lo: FloatArray,
        box_hi: FloatArray,
        v_max: float,
        u_lo: ArrayLike,
        u_hi: ArrayLike,
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """The bounds every node, control and interval has: the box and |v_i| ≤ v_max at the
        nodes, the control range, and the interpolant's inner control points kept
        ``HULL_MARGIN`` inside the box and the speed bound — (lbx, ubx, hull_lo, hull_hi), the
        hull's one row per interval; the caller fixes the points and the times."""
        lbx = np.empty(self.n_w)
        ubx = np.empty(self.n_w)
        lbx[self._ix] = np.concatenate([box_lo, np.full(3, -v_max)])
        ubx[self._ix] = np.concatenate([box_hi, np.full(3, v_max)])
        lbx[self._iu] = np.asarray(u_lo, float)
        ubx[self._iu] = np.asarray(u_hi, float)
        dv, dp = HULL_MARGIN * v_max, HULL_MARGIN * float(np.max(box_hi - box_lo))
        hull_lo = np.tile(
            np.concatenate([np.full(3, -v_max + dv), box_lo + dp, box_lo + dp]), (self.nodes, 1)
        )
        hull_hi = np.tile(
            np.concatenate([np.full(3, v_max - dv), box_hi - dp, box_hi - dp]), (self.nodes, 1)
        )
        return lbx, ubx, hull_lo, hull_hi

    def _with_hull(
        self, lbx: FloatArray, ubx: FloatArray, hull_lo: FloatArray, hull_hi: FloatArray
    ) -> Bounds:
        """The NLP's bounds: the variables', the defects at zero, the hull rows."""
        lbg = np.concatenate([np.zeros(self.n_eq), hull_lo.ravel()])
        ubg = np.concatenate([np.zeros(self.n_eq), hull_hi.ravel()])
        return Bounds(lbx, ubx, lbg, ubg)

    def solve(
        self,
        bounds: Bounds,
        eps: float,
        guess: OCPGuess | None = None,
        warm: OCPSolution | None = None,
        secant: tuple[OCPSolution, float] | None = None,
    ) -> OCPSolution:
        """Solve from a guess (cold) or from a previous solution and its multipliers (warm).

        Args:
            bounds: the NLP's bounds.
            eps: the effort weight ε.
            guess: a cold start.
            warm: a previous solution to start from, multipliers included.
            secant: with ``warm``, an earlier solution ``a`` and a step ``s``: start from
                warm + s (warm − a), primal and dual, instead of from ``warm`` — the secant
                predictor along a straight path of the problem's data (a goal dragged at a
                steady pace: a 1 cm step then starts O(1e-4) from the answer instead of
                O(1e-2), and IPOPT needs one Newton step instead of two). The point is clipped
                to the bounds; a multiplier that would change sign is set to 0.

        Raises:
            InvalidParameterError: for neither a guess nor a warm start, or a secant step
                that is not finite and in (0, 2].
        """
        lbx, ubx = bounds.lbx, bounds.ubx
        if warm is not None:
            w0, lam_x, lam_g = warm.raw
            if secant is not None:
                w0, lam_x, lam_g = _secant_start(warm.raw, secant, lbx, ubx)
            solver = self._warm
            args = {"x0": w0, "lam_x0": lam_x, "lam_g0": lam_g}
        elif guess is not None:
            solver = self._cold
            args = {"x0": np.clip(self.pack(guess), lbx, ubx)}
        else:
            raise InvalidParameterError("solve needs a guess or a warm start")
        return self._solve_with(solver, bounds, eps, args)

    def _solve_with(
        self, solver: ca.Function, bounds: Bounds, eps: float, args: dict[str, FloatArray]
    ) -> OCPSolution:
        """One IPOPT run of ``solver`` from ``args`` (``x0``, and the multipliers of a warm
        start), and its solution."""
        lbx, ubx = bounds.lbx, bounds.ubx
        lbg, ubg = self._constraint_bounds(bounds)
        t0 = time.perf_counter()
        try:
            out = solver(p=eps, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, **args)
        except RuntimeError as exc:  # a NaN in a function evaluation, for instance
            return _failed(self, f"solver error: {exc}", 1e3 * (time.perf_counter() - t0))
        solve_ms = 1e3 * (time.perf_counter() - t0)
        stats = solver.stats()
        w = np.asarray(out["x"]).ravel()
        g_val = np.asarray(out["g"]).ravel()  # g at w, as the solver evaluated it last
        viol = float(np.max(np.maximum(bounds.lbg - g_val, g_val - bounds.ubg)))
        # the fixed variables (rest at the start and goal) exactly at their values: the warm
        # solver keeps them as constraints, met to ~1e-26
        fixed = lbx == ubx
        xs = np.where(fixed, lbx, w)[self._ix]
        lam_x, lam_g = np.asarray(out["lam_x"]).ravel(), np.asarray(out["lam_g"]).ravel()
        return OCPSolution(
            code=Code.OK if stats["success"] else Code.SOLVER_FAILED,
            status=str(stats["return_status"]),
            iterations=int(stats["iter_count"]),
            solve_ms=solve_ms,
            cost=float(out["f"]),
            t_f=float(w[self._itf]),
            p=xs[:, :3],
            v=xs[:, 3:],
            # IPOPT relaxes bounds by ~1e-8 relative: put the controls back within theirs
            u=np.clip(w[self._iu], lbx[self._iu], ubx[self._iu]),
            max_violation=viol,
            raw=(w, lam_x, lam_g),
            lam_state=lam_x[self._ix],
            lam_hull=lam_g[self.n_eq :].reshape(self.nodes, 9),
        )

    def _constraint_bounds(self, bounds: Bounds) -> tuple[ca.DM, ca.DM]:
        """lbg and ubg as CasADi matrices, converted once while they stay the same (they depend
        on the box and the speed bound only; a NumPy array costs ~70 ns an entry to convert
        on every call)."""
        cached = self._g_bounds
        if cached is None or not (
            np.array_equal(cached[0], bounds.lbg) and np.array_equal(cached[1], bounds.ubg)
        ):
            lbg, ubg = bounds.lbg.copy(), bounds.ubg.copy()
            cached = self._g_bounds = (lbg, ubg, ca.DM(lbg), ca.DM(ubg))
        return cached[2], cached[3]


def _with_cse(fn: ca.Function) -> ca.Function:
    """``fn`` (an SX function) rebuilt with CasADi's common-subexpression elimination: the
    same name, inputs, outputs and sparsity, each repeated operation on the same operands done
    once, so the same bits out in fewer VM instructions."""
    ins = fn.sx_in()
    return ca.Function(fn.name(), ins, fn.call(ins), fn.name_in(), fn.name_out(), {"cse": True})


def _functions(cached: dict[str, CachedFunction]) -> dict[str, ca.Function]:
    return {name: c.function for name, c in cached.items()}


def _secant_start(
    last: tuple[FloatArray, FloatArray, FloatArray],
    secant: tuple[OCPSolution, float],
    lbx: FloatArray,
    ubx: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The secant predictor's primal-dual start (see :meth:`PointMassOCP.solve`)."""
    earlier, step = secant
    if not (math.isfinite(step) and 0.0 < step <= 2.0):
        raise InvalidParameterError(f"secant step must be in (0, 2], got {step!r}")
    (w1, x1, g1), (w0, x0, g0) = last, earlier.raw
    w = np.clip(w1 + step * (w1 - w0), lbx, ubx)
    lam_x, lam_g = x1 + step * (x1 - x0), g1 + step * (g1 - g0)
    # a multiplier's sign says which bound is active: never let the prediction flip it
    return w, np.where(lam_x * x1 > 0.0, lam_x, 0.0), np.where(lam_g * g1 > 0.0, lam_g, 0.0)


def _failed(ocp: PointMassOCP, status: str, solve_ms: float) -> OCPSolution:
    n = ocp.nodes
    nan3 = np.full((n + 1, 3), np.nan)
    return OCPSolution(
        code=Code.SOLVER_FAILED,
        status=status,
        iterations=0,
        solve_ms=solve_ms,
        cost=np.inf,
        t_f=np.nan,
        p=nan3,
        v=nan3.copy(),
        u=np.full((n, ocp.n_u), np.nan),
        max_violation=np.inf,
        raw=(np.zeros(ocp.n_w), np.zeros(ocp.n_w), np.zeros(ocp.n_g)),
        lam_state=np.zeros((n + 1, 6)),
        lam_hull=np.zeros((n, 9)),
    )
