"""One NLP through several points: the transcription of a shot, phase after phase.

A shot visits K points p_0 … p_{K−1} in order; the motion between two consecutive points is
a *phase*, so there are P = K − 1 of them, each with its own free duration T_j and the same
number n of intervals (h_j = T_j / n). The cost is that of a move, Eq. (2.20), over the whole
shot:

    J = Σ_j T_j + ε² Σ_j h_j Σ_k effort(u_k).

Every interval is transcribed exactly as a single move's
(:func:`~samen_viz.planning.transcription.simpson_intervals`: Simpson's defects of the
dynamics (2.1) with the tensions held, the Bézier hull of the Hermite interpolant within the
box and the speed bound), so a phase is a move of
:class:`~samen_viz.planning.transcription.PointMassOCP`; the phases share their boundary
node's variables, which makes position and velocity continuous through every point without a
constraint. Bounds (2.21) are the single move's at every node: the box, |v_i| ≤ v_max per
axis, T_min ≤ T ≤ T_max; the position at each point is fixed (equal lower and upper bounds),
its velocity fixed at 0 where the shot *stops* and free within the speed bound where it
*passes*. The points and the stop/pass choice are bounds and ε is a parameter, so none of them
needs a rebuild; only the number of points does.

The decision vector is stage-wise as the single move's, [x_0, u_0, …, x_{Pn}, T_0 … T_{P−1}],
so the KKT matrix stays banded but for the durations' columns; with one phase it is the
single move's. The class is a :class:`PointMassOCP` with another NLP: its solvers, their
compiled derivatives and their cache are the single move's code.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from samen_viz.errors import InvalidParameterError
from samen_viz.planning.transcription import (
    _DERIVATIVES,
    _IPOPT_WARM,
    HULL_MARGIN,
    AccelFn,
    Bounds,
    OCPSolution,
    PointMassOCP,
    simpson_intervals,
)
from samen_viz.validate import check_number

FloatArray = NDArray[np.float64]

_IPOPT_REST = {**_IPOPT_WARM, "ipopt.mu_strategy": "adaptive", "ipopt.mu_init": 1e-4}
"""IPOPT from the stops' answer (:meth:`MultiPhaseOCP.solve_from_rest`): the warm solver's
options, but the barrier adaptive from 1e-4. That answer is feasible for the passes but not
near their optimum (the velocity at a pass is 0 there, far from its best): the warm
solver's monotone barrier from 1e-9 then crawls (132–215 iterations on 4 and 6 points down a
line), the adaptive one takes 12–14."""


@dataclass(frozen=True)
class MultiPhaseGuess:
    """An initial guess on the shot's grid (phase after phase, boundary nodes shared)."""

    durations: FloatArray
    """Phase durations T_j [s]. Shape (P,)."""
    p: FloatArray
    """Node positions [m]. Shape (P n + 1, 3)."""
    v: FloatArray
    """Node velocities [m/s]. Shape (P n + 1, 3)."""
    u: FloatArray
    """Interval controls. Shape (P n, n_u)."""


@dataclass(frozen=True)
class MultiPhaseSolution(OCPSolution):
    """One solve of the shot's NLP: a :class:`OCPSolution` over all P n intervals (``t_f`` the
    total time), with each phase's duration."""

    durations: FloatArray
    """Phase durations T_j [s] (NaN when the solve failed). Shape (P,)."""

    @property
    def phases(self) -> int:
        """Number of phases P."""
        return len(self.durations)

    @property
    def t(self) -> FloatArray:
        """Node times from the shot's start [s]: each phase's n + 1 equally spaced nodes from
        its start, the boundary nodes once. Shape (P n + 1,)."""
        return node_times(self.durations, (len(self.p) - 1) // self.phases)


def node_times(durations: ArrayLike, nodes: int) -> FloatArray:
    """Node times [s] of phases of the given durations, ``nodes`` intervals each: phase j's
    from its start Σ_{i<j} T_i (a cumulative sum, so the boundaries are the same floats as
    the phases' own ends). Shape (P nodes + 1,)."""
    d = np.asarray(durations, float)
    starts = np.concatenate([[0.0], np.cumsum(d)])
    parts = [starts[j] + np.linspace(0.0, d[j], nodes + 1)[:-1] for j in range(len(d))]
    return np.concatenate([*parts, starts[-1:]])


class MultiPhaseOCP(PointMassOCP):
    """Free-duration, minimum J OCP of a point mass through P + 1 points, built once and
    re-solved (see the module's docstring).

    ``nodes`` is the total number of intervals P n (what the single move's code indexes by),
    ``nodes_per_phase`` is n.
    """

    def __init__(
        self,
        accel: AccelFn,
        n_u: int,
        phases: int,
        nodes: int,
        effort: Callable[[ca.SX], ca.SX] | None = None,
        cached_derivatives: bool = False,
    ) -> None:
        """Build the NLP.

        Args:
            accel: a(p, u), the acceleration under controls u.
            n_u: number of controls.
            phases: number of phases P (≥ 1): points − 1.
            nodes: intervals per phase n (≥ 2).
            effort: effort(u) per unit time, weighted by ε²; None for pure minimum time.
            cached_derivatives: load this NLP's compiled Jacobian and Hessian from the cache
                when they are there (:class:`PointMassOCP`).

        Raises:
            InvalidParameterError: for fewer than 1 phase or 2 intervals a phase.
        """
        check_number("phases", phases, 1, math.inf, integer=True, param="phases")
        check_number("nodes", nodes, 2, math.inf, integer=True, param="nodes")
        self.phases = int(phases)
        self.nodes_per_phase = int(nodes)
        super().__init__(
            accel, n_u, self.phases * self.nodes_per_phase, effort, None, cached_derivatives
        )
        # the single move's index helpers end in one t_f at _itf: the durations start there
        self._idur = self._itf + np.arange(self.phases)
        self.n_w = self._itf + self.phases
        self._inode = self.nodes_per_phase * np.arange(self.phases + 1)
        """The nodes at the points. Shape (P + 1,)."""
        self._rest: tuple[ca.Function, ca.Function] | None = None
        """The solver from the stops' answer, and the warm solver it took its derivatives
        from (:meth:`_rest_solver`)."""

    def _transcribe(
        self,
        accel: AccelFn,
        effort: Callable[[ca.SX], ca.SX] | None,
        path_equalities: Callable[[ca.SX, ca.SX, ca.SX], ca.SX] | None,
    ) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
        """The shot's symbols: each phase's intervals as a move's, boundary nodes shared,
        J = Σ_j (T_j + ε² h_j Σ_k effort(u_k)), Eq. (2.20) over the shot."""
        n, P = self.nodes_per_phase, self.phases
        m = n * P
        X = [ca.SX.sym(f"x{k}", 6) for k in range(m + 1)]
        U = [ca.SX.sym(f"u{k}", self.n_u) for k in range(m)]
        T = [ca.SX.sym(f"T{j}") for j in range(P)]
        eps = ca.SX.sym("eps")
        g: list[ca.SX] = []
        hull: list[ca.SX] = []
        cost = 0
        for j in range(P):
            h = T[j] / n
            phase = slice(j * n, (j + 1) * n + 1)
            g_j, hull_j, effort_j = simpson_intervals(
                accel, X[phase], U[j * n : (j + 1) * n], h, effort, path_equalities
            )
            g += g_j
            hull += hull_j
            cost = cost + T[j] + eps**2 * h * effort_j
        w = []
        for k in range(m):
            w += [X[k], U[k]]
        w += [X[m], *T]
        return ca.vertcat(*w), eps, cost, ca.vertcat(*g, *hull)

    def pack(self, guess: MultiPhaseGuess) -> FloatArray:  # type: ignore[override]
        """The decision vector of a guess."""
        w = np.empty(self.n_w)
        w[self._ix] = np.hstack([guess.p, guess.v])
        w[self._iu] = guess.u
        w[self._idur] = guess.durations
        return w

    def bounds(  # type: ignore[override]
        self,
        points: ArrayLike,
        passes: ArrayLike,
        box_lo: ArrayLike,
        box_hi: ArrayLike,
        v_max: float,
        u_lo: ArrayLike,
        u_hi: ArrayLike,
        duration_range: tuple[float, float] = (1e-5, 60.0),
    ) -> Bounds:
        """The points fixed, at rest where the shot stops; the box and |v_i| ≤ v_max at the
        nodes and between them, the control range, each duration within ``duration_range``.

        Where the shot stops, the inner control points next to the point are the point itself
        (v = 0 there) and are bounded by the box without margin, as a move's start and goal
        are; where it passes, they are kept ``HULL_MARGIN`` inside, but never so far that the
        point itself would be outside (a pass on a face of the box must then move along it).

        Raises:
            InvalidParameterError: for points not of shape (P + 1, 3), passes not of shape
                (P + 1,), or a pass at the first or last point.
        """
        pts = np.asarray(points, float)
        pas = np.asarray(passes, bool)
        k = self.phases + 1
        if pts.shape != (k, 3) or pas.shape != (k,):
            raise InvalidParameterError(
                f"a shot of {k} points needs points of shape ({k}, 3) and passes of shape "
                f"({k},), got {pts.shape} and {pas.shape}"
            )
        if pas[0] or pas[-1]:
            raise InvalidParameterError("a shot stops at its first and last points")
        box_lo, box_hi = np.asarray(box_lo, float), np.asarray(box_hi, float)
        lbx, ubx, hull_lo, hull_hi = self._box_bounds(box_lo, box_hi, v_max, u_lo, u_hi)
        lbx[self._idur], ubx[self._idur] = duration_range
        dp = HULL_MARGIN * float(np.max(box_hi - box_lo))  # the hull's margin in position
        for j, node in enumerate(self._inode):
            ix = self._ix[node]
            lbx[ix[:3]] = ubx[ix[:3]] = pts[j]
            if pas[j]:
                lo, hi = np.minimum(box_lo + dp, pts[j]), np.maximum(box_hi - dp, pts[j])
            else:
                lbx[ix[3:]] = ubx[ix[3:]] = 0.0
                lo, hi = box_lo, box_hi
            if j < self.phases:  # the first inner point of the interval leaving the point
                hull_lo[node, 3:6], hull_hi[node, 3:6] = lo, hi
            if j > 0:  # the second inner point of the interval arriving at it
                hull_lo[node - 1, 6:9], hull_hi[node - 1, 6:9] = lo, hi
        return self._with_hull(lbx, ubx, hull_lo, hull_hi)

    def rest_start(
        self, moves: Sequence[OCPSolution], passes: ArrayLike
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The primal-dual point of the shot stopping at every point, made of its moves'
        solutions: phase j is move j's solve (on the same n intervals), its nodes, controls,
        duration and multipliers; at each shared point the two moves' bound multipliers add,
        those of the velocity dropped where the shot passes (free there, no bound active).

        Raises:
            InvalidParameterError: for a number of moves other than P, or a move on
                another grid.
        """
        n, P = self.nodes_per_phase, self.phases
        stride = 6 + self.n_u
        if len(moves) != P:
            raise InvalidParameterError(f"a shot of {P} phases needs {P} moves, got {len(moves)}")
        w, lam_x, lam_g = np.zeros(self.n_w), np.zeros(self.n_w), np.zeros(self.n_g)
        n_def = self.n_eq // P  # one phase's defects; then its 9 n hull rows
        for j, move in enumerate(moves):
            wm, xm, gm = move.raw
            if wm.shape != (stride * n + 7,):
                raise InvalidParameterError(f"move {j} is not on this shot's {n} intervals")
            block = slice(j * n * stride, (j + 1) * n * stride + 6)  # its nodes, both ends
            w[block] = wm[: n * stride + 6]
            lam_x[block] += xm[: n * stride + 6]
            w[self._idur[j]], lam_x[self._idur[j]] = wm[-1], xm[-1]
            lam_g[j * n_def : (j + 1) * n_def] = gm[:n_def]
            lam_g[self.n_eq + j * 9 * n : self.n_eq + (j + 1) * 9 * n] = gm[n_def:]
        for j in np.flatnonzero(np.asarray(passes, bool)):
            lam_x[self._ix[self._inode[j]][3:]] = 0.0
        return w, lam_x, lam_g

    def solve_from_rest(
        self, bounds: Bounds, eps: float, moves: Sequence[OCPSolution], passes: ArrayLike
    ) -> MultiPhaseSolution:
        """Solve from the answer of the same points all stops (:meth:`rest_start`): feasible
        for any passes, and with the moves' multipliers, the start that makes a shot's solve
        converge as its moves do (a six-point shot down a line: 14 iterations, where a cold
        start from its classic paths took 927 and one from this same point with the cold
        options 73). ``passes`` as the bounds were made with.

        Raises:
            InvalidParameterError: as :meth:`rest_start`.
        """
        w0, lam_x, lam_g = self.rest_start(moves, passes)
        w0 = np.clip(w0, bounds.lbx, bounds.ubx)
        solver = self._rest_solver()
        sol = self._solve_with(solver, bounds, eps, {"x0": w0, "lam_x0": lam_x, "lam_g0": lam_g})
        return self._with_durations(sol)

    def _rest_solver(self) -> ca.Function:
        """IPOPT with :data:`_IPOPT_REST` and the warm solver's derivatives (compiled or CSE'd
        when it has them), built on first use and again when the warm solver is upgraded."""
        warm = self._warm
        if self._rest is None or self._rest[0] is not warm:
            fns = {d: warm.get_function(f"nlp_{d}") for d in _DERIVATIVES}
            self._rest = (warm, self._warm_solver("ocp_rest", fns, _IPOPT_REST))
        return self._rest[1]

    def _with_durations(self, sol: OCPSolution) -> MultiPhaseSolution:
        """A solve of this NLP with its phases' durations (NaN when it failed early)."""
        if math.isnan(sol.t_f):  # failed before a point came back
            durations = np.full(self.phases, np.nan)
        else:
            durations = sol.raw[0][self._idur].copy()
        values = {f.name: getattr(sol, f.name) for f in fields(sol)}
        values["t_f"] = float(np.sum(durations))
        return MultiPhaseSolution(**values, durations=durations)

    def solve(  # type: ignore[override]
        self,
        bounds: Bounds,
        eps: float,
        guess: MultiPhaseGuess | None = None,
        warm: OCPSolution | None = None,
        secant: tuple[OCPSolution, float] | None = None,
    ) -> MultiPhaseSolution:
        """Solve from a guess (cold) or from a previous solution and its multipliers (warm),
        with the secant predictor as a move's (:meth:`PointMassOCP.solve`).

        Raises:
            InvalidParameterError: for neither a guess nor a warm start, or a secant step
                that is not finite and in (0, 2].
        """
        sol = super().solve(bounds, eps, guess, warm, secant)  # type: ignore[arg-type]
        return self._with_durations(sol)
