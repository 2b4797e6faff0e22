"""The optimal-control planner of the paper, Eqs. (2.20)–(2.25), solved directly.

Minimize J = t_f + ε² ∫ Σ τ_i² dt, τ_i = r_d T_i, Eq. (2.20), subject to the dynamics (2.1),
tension (torque) bounds, |v_i| ≤ v_max on each axis, rest at start and goal, t_f free. The
transcription is :class:`~samen_viz.planning.transcription.PointMassOCP` (controls: the four
tensions, held over each interval).

The problem is non-convex. The planner therefore

1. re-solves warm from its previous answer when it has one (a slider drag moves the goal by
   centimetres: a few interior-point iterations);
2. otherwise, or when the warm answer is not good enough, solves cold from each seed it is
   given — the robot-timed straight line and brachistochrone — and, at small ε, also by
   continuation from a solve at ε = 0.05 (the effort term makes the tensions unique and the
   problem better conditioned);
3. returns the feasible answer with the least J, and never one worse than the best seed: if no
   solve beats a seed's own J, that seed is returned, and ``start_used`` says so.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicHermiteSpline

from samen_viz import cables
from samen_viz.config import RobotParams, Scenario
from samen_viz.errors import InvalidParameterError, SolverError
from samen_viz.native import CachedFunction, NativeFunction
from samen_viz.params import param
from samen_viz.planning.polish import PolishError, polish
from samen_viz.planning.transcription import Bounds, OCPGuess, OCPSolution, PointMassOCP
from samen_viz.robot import BOUND_TOL, bound_excess, static_tensions
from samen_viz.trajectory import Trajectory, uniform_times

FloatArray = NDArray[np.float64]

DEFAULT_NODES = 60
"""Default number of transcription intervals."""


CONTINUATION_EPS = 0.05
"""ε of the first solve when continuing towards a smaller ε."""

FEAS_TOL = 1e-6
"""Largest constraint residual of an accepted solution."""

SECANT_MAX_STEP = 1.5
"""Longest step, relative to the last one, the secant predictor extrapolates over."""

SECANT_LINE_TOL = 1e-9
"""How far off the last step's line (relative to its length) the data may move for the
secant predictor to be used: only along it (a slider, a straight drag)."""


@dataclass(frozen=True)
class Attempt:
    """One solve the planner tried."""

    start: str
    """Where it started: ``"warm"``, a seed's name, or ``"<seed> via ε=0.05"``."""
    status: str
    """Solver status."""
    cost: float
    """J reached (inf when it failed)."""
    iterations: int
    """Solver iterations."""
    solve_ms: float
    """Wall time [ms]."""

    def to_dict(self) -> dict[str, object]:
        """One entry of ``solver.attempts`` in ``samen-viz plan --json``."""
        return {
            "start": self.start,
            "status": self.status,
            "cost": self.cost if math.isfinite(self.cost) else None,
            "iterations": self.iterations,
            "solve_ms": self.solve_ms,
        }


@dataclass(frozen=True)
class OptimalPlan:
    """The optimal trajectory and how it was found."""

    time: float
    """Final time t_f [s]."""
    cost: float
    """J = t_f + ε² ∫ Σ τ_i² dt, Eq. (2.20), of the exported trajectory (its 1 ms held
    tensions, :func:`trajectory_cost`) [s]."""
    eps: float
    """The ε it was solved for."""
    start_used: str
    """Which start won (see :class:`Attempt`), or ``"seed:<name>"`` when no solve beat it."""
    trajectory: Trajectory
    """The motion on a uniform 1 ms grid with its zero-order-held tensions."""
    node_t: FloatArray
    """Transcription node times [s]. Shape (N+1,)."""
    node_p: FloatArray
    """Node positions [m]. Shape (N+1, 3)."""
    node_v: FloatArray
    """Node velocities [m/s]. Shape (N+1, 3)."""
    node_tensions: FloatArray
    """Tensions held over each interval [N]. Shape (N, 4)."""
    status: str
    """Solver status of the winning solve (``"seed"`` for a returned seed)."""
    iterations: int
    """Iterations of the winning solve."""
    solve_ms: float
    """Total solve wall time over all attempts [ms]."""
    attempts: tuple[Attempt, ...] = field(default_factory=tuple)
    """Every solve tried, in order."""
    solution: OCPSolution | None = None
    """The raw winning solution (for warm starts); None when a seed won."""
    nlp_cost: float | None = None
    """The transcription's own J at the answer (held tensions on the node grid); None when a
    seed won. It differs from ``cost`` by the averaging of the held tensions onto the 1 ms
    grid (by convexity, ``cost`` ≤ ``nlp_cost``)."""
    polished: bool = False
    """Whether ``trajectory`` is the polished 1 ms motion (:func:`polish_plan`: what its held
    tensions make, every 1 ms interval within the bounds) rather than the Hermite curve
    through the nodes (:func:`nodes_to_trajectory`, as :meth:`OptimalPlanner.plan` returns
    it: the same t_f and J, the samples up to ~30 µm away)."""
    polish_tried: bool = False
    """Whether :func:`polish_plan` has run on it (it leaves a seed's own motion, and one it
    finds no polished motion for, as they are: not tried again)."""


def robot_limits(robot: RobotParams) -> dict[str, Any]:
    """The robot's bounds as the NLP's ``bounds`` takes them: its box [m], v_max [m/s] and
    the four tensions' range [N]."""
    return {
        "box_lo": robot.box_min,
        "box_hi": robot.box_max,
        "v_max": robot.v_max,
        "u_lo": np.full(4, robot.tension_min),
        "u_hi": np.full(4, robot.tension_max),
    }


def trajectory_cost(traj: Trajectory, eps: float, drum_radius: float) -> float:
    """J of Eq. (2.20) for a trajectory with zero-order-held tensions [s].

    The one quadrature of J used everywhere (CONVENTIONS.md): with samples t_0 … t_N and
    tension sample k held over [t_k, t_{k+1}),
    J = t_N + ε² Σ_{k<N} (t_{k+1} − t_k) Σ_i (r_d T_{k,i})²; the last sample (the goal held)
    adds nothing. It is exact for the held tensions.
    """
    dt = np.diff(traj.t)
    effort = float(np.sum(dt * np.sum((drum_radius * traj.tensions[:-1]) ** 2, axis=1)))
    return traj.duration + eps**2 * effort


class WarmPlanner:
    """What a planner that re-solves one NLP keeps between plans: its last answer, for the
    next warm start, and the one before it, for the secant predictor; and the warm solve a
    :class:`PlanSearch` begins with. A planner (:class:`OptimalPlanner`, the shot's
    :class:`~samen_viz.planning.shot.ShotPlanner`) gives it ``robot`` and ``ocp`` and makes
    the guesses and plans: :meth:`guess_from`, :meth:`_from_solution`, :meth:`_from_seed`."""

    robot: RobotParams
    ocp: PointMassOCP

    def __init__(self) -> None:
        self._last: OCPSolution | None = None
        self._last_data: FloatArray | None = None
        """The problem's data (start, goal, ε for a move) of ``_last``."""
        self._before_last: tuple[OCPSolution, FloatArray] | None = None
        """The answer ``_last`` was warm-started from, with its data: the secant predictor's
        other point (None when ``_last`` came from a cold start)."""

    def forget(self) -> None:
        """Drop the warm-start memory (the next plan solves cold)."""
        self._last = self._last_data = self._before_last = None

    def _secant(self, data: FloatArray) -> tuple[OCPSolution, float] | None:
        """The secant predictor's earlier point and step when the problem's data (start, goal,
        ε for a move) move on along the straight line of the last warm re-plan, at most 1.5
        times as far (a goal dragged at a steady pace, an ε slider stepped); None otherwise."""
        if self._before_last is None or self._last_data is None:
            return None
        earlier, earlier_data = self._before_last
        step_now, step_before = data - self._last_data, self._last_data - earlier_data
        norm2 = float(step_before @ step_before)
        if norm2 == 0.0:
            return None
        s = float(step_now @ step_before) / norm2
        off_line = float(np.linalg.norm(step_now - s * step_before))
        if not (0.0 < s <= SECANT_MAX_STEP) or off_line > SECANT_LINE_TOL * math.sqrt(norm2):
            return None
        return earlier, s

    def _remember(self, sol: OCPSolution, data: FloatArray, warm_from: bool) -> None:
        """Keep ``sol`` (for the data ``data``) for the next warm start; the one before it
        too when ``sol`` was warm-started from it (the two then lie on one branch of
        solutions, and the secant predictor may extrapolate between them)."""
        last = self._last
        if warm_from and last is not None and self._last_data is not None:
            self._before_last = (last, self._last_data)
        else:
            self._before_last = None
        self._last, self._last_data = sol, data

    def _begin_search(self, bounds: Bounds, eps: float, data: FloatArray, warm: bool) -> PlanSearch:
        """A search of the problem ``bounds`` at ``eps`` (its data ``data``), begun with the
        warm solve from the previous answer (with the secant predictor when the data move on
        along the last step's line): none when ``warm`` is False or there is no answer."""
        search = PlanSearch(self, bounds, float(eps), data)
        if warm and self._last is not None:
            secant = self._secant(data)
            if secant is not None:
                sol = self.ocp.solve(search.bounds, eps, warm=self._last, secant=secant)
                if search.feasible(sol):
                    search.secant_answer = sol  # kept, if it beats the seeds (finish)
                    return search
                # the prediction misled it: record that and start from the answer itself
                search.record("warm, secant predictor", sol)
            search.record("warm", self.ocp.solve(search.bounds, eps, warm=self._last))
        return search

    def guess_from(self, seed: Any) -> Any:
        """A seed sampled onto the NLP's grid (the guess ``ocp.solve`` takes)."""
        raise NotImplementedError

    def _seed_cost(self, seed: Any, eps: float) -> float:
        """A seed's J at ``eps`` (:func:`trajectory_cost` of its motion)."""
        return trajectory_cost(seed, eps, self.robot.drum_radius)

    def _from_solution(
        self,
        sol: OCPSolution,
        eps: float,
        start_used: str,
        attempts: list[Attempt],
        total_ms: float,
    ) -> Any:
        """The plan of a solve (its 1 ms trajectory, J of it, …)."""
        raise NotImplementedError

    def _from_seed(
        self,
        name: str,
        seed: Any,
        eps: float,
        cost: float,
        attempts: list[Attempt],
        total_ms: float,
    ) -> Any:
        """The plan that is the seed itself (no solve beat it)."""
        raise NotImplementedError


class OptimalPlanner(WarmPlanner):
    """The paper's optimal-control planner for one robot and grid, built once, re-solved."""

    def __init__(
        self,
        robot: RobotParams,
        nodes: int = DEFAULT_NODES,
        cached_derivatives: bool = False,
        ocp: PointMassOCP | None = None,
    ) -> None:
        """Build the NLP (a few hundred ms; less with ``cached_derivatives`` when the private
        cache has them: :class:`~samen_viz.planning.transcription.PointMassOCP`; its CSE'd
        derivatives are loaded when the cache has them, :meth:`build_cse_derivatives`), or
        share ``ocp``, another move planner's of the same robot and grid, with a warm-start
        memory of its own (the moves of a shot, each remembering its own answer).

        Raises:
            InvalidParameterError: for nodes outside the Scenario's range (10 to 240), or an
                ``ocp`` on another grid.
        """
        param(Scenario, "nodes").check(nodes)
        self.robot = robot
        self.nodes = int(nodes)
        super().__init__()
        if ocp is not None:
            if ocp.nodes != self.nodes:
                raise InvalidParameterError(
                    f"a shared NLP must have {self.nodes} intervals, not {ocp.nodes}"
                )
            self.ocp = ocp
            return
        accel = cables.acceleration_function(robot)
        r_d = robot.drum_radius
        self.ocp = PointMassOCP(
            accel=lambda p, u: accel(p, u),
            n_u=4,
            nodes=self.nodes,
            effort=lambda u: r_d**2 * ca.sumsqr(u),
            cached_derivatives=cached_derivatives,
        )

    @property
    def build_ms(self) -> float:
        """Wall time of the NLP build [ms]."""
        return self.ocp.build_ms

    @property
    def native_derivatives(self) -> bool:
        """Whether warm solves use the compiled Jacobian and Hessian
        (:meth:`compile_derivatives`)."""
        return self.ocp.native_derivatives

    @property
    def cse_derivatives(self) -> bool:
        """Whether warm solves in CasADi's VM use the CSE'd Jacobian and Hessian
        (:meth:`build_cse_derivatives`)."""
        return self.ocp.cse_derivatives

    def build_cse_derivatives(self) -> dict[str, CachedFunction]:
        """The NLP's Jacobian and Hessian with their common subexpressions eliminated, for the
        warm solves in CasADi's VM (the same bits, a quarter fewer instructions; ≈ 3 s the
        first time, then from the private cache); see
        :meth:`~samen_viz.planning.transcription.PointMassOCP.build_cse_derivatives`.

        Returns:
            Each function's :class:`~samen_viz.native.CachedFunction` (its source and time).
        """
        return self.ocp.build_cse_derivatives()

    def compile_derivatives(self, flags: tuple[str, ...] = ("-O1",)) -> dict[str, NativeFunction]:
        """Compile the NLP's Jacobian and Hessian for the warm solves (a minute or more the
        first time, then from the private cache); see
        :meth:`~samen_viz.planning.transcription.PointMassOCP.compile_derivatives`.

        Returns:
            Each function's :class:`~samen_viz.native.NativeFunction` (its source and time).
        """
        return self.ocp.compile_derivatives(flags)

    def solve_from(
        self, start: ArrayLike, goal: ArrayLike, eps: float, seed: Trajectory
    ) -> OCPSolution:
        """One cold solve of the NLP from ``seed`` sampled onto the grid, and nothing else: no
        warm start, no continuation, no fallback to the seed (what :meth:`plan` tries first
        for each seed; the bench times it, the SLSQP peer compares with it).

        Raises:
            InvalidParameterError: for ε < 0 or non-finite.
        """
        param(Scenario, "eps").check(eps)
        return self.ocp.solve(self.bounds(start, goal), eps, guess=self.guess_from(seed))

    def nlp_function(self, name: str) -> ca.Function:
        """One of the NLP's functions as IPOPT evaluates them (``nlp_f``, ``nlp_g``,
        ``nlp_grad_f``, ``nlp_jac_g``; arguments the decision vector and ε): the same problem
        for another solver."""
        return self.ocp.nlp_function(name)

    def decision_vector(self, guess: OCPGuess) -> FloatArray:
        """The NLP's decision vector of a guess on the grid. Shape (n_w,)."""
        return self.ocp.pack(guess)

    def bounds(self, start: ArrayLike, goal: ArrayLike) -> Bounds:
        """The NLP's bounds for a start and goal: rest at both, the box, the speed bound and
        the tension bounds, at the nodes and between them."""
        return self.ocp.bounds(start, goal, **robot_limits(self.robot))

    def guess_from(self, traj: Trajectory) -> OCPGuess:
        """Sample a timed trajectory onto the grid: node states, mean tension per interval."""
        n = self.nodes
        t = np.linspace(0.0, traj.duration, n + 1)
        at = traj.sample(t)
        mid = traj.sample(0.5 * (t[:-1] + t[1:]))
        return OCPGuess(t_f=traj.duration, p=at.p, v=at.v, u=mid.tensions)

    def plan(
        self,
        start: ArrayLike,
        goal: ArrayLike,
        eps: float,
        seeds: Mapping[str, Trajectory],
        warm: bool = True,
        seed_costs: Mapping[str, float] | None = None,
    ) -> OptimalPlan:
        """The least-J trajectory from rest at ``start`` to rest at ``goal``: :meth:`begin`
        (the warm solve), then :meth:`PlanSearch.finish` with the seeds.

        Args:
            start: start point [m] (validated by the caller).
            goal: goal point [m].
            eps: effort weight ε ≥ 0 [1/(N·m)].
            seeds: feasible timed trajectories to start from and to beat (by name).
            warm: try a warm start from the previous answer first.
            seed_costs: the seeds' J at ``eps`` when the caller has them already.

        Raises:
            InvalidParameterError: for ε < 0 or non-finite.
            SolverError: when no solve succeeds and there is no seed to fall back on.
        """
        return self.begin(start, goal, eps, warm).finish(seeds, seed_costs)

    def begin(self, start: ArrayLike, goal: ArrayLike, eps: float, warm: bool = True) -> PlanSearch:
        """The first part of :meth:`plan`, which needs no seeds: the warm solve from the
        previous answer (none when ``warm`` is False or there is none). The app runs it while
        another thread times the classic paths, the seeds :meth:`PlanSearch.finish` takes.

        Raises:
            InvalidParameterError: for ε < 0 or non-finite.
        """
        param(Scenario, "eps").check(eps)
        data = np.concatenate([np.asarray(start, float), np.asarray(goal, float), [eps]])
        return self._begin_search(self.bounds(start, goal), eps, data, warm)

    def _from_solution(
        self,
        sol: OCPSolution,
        eps: float,
        start_used: str,
        attempts: list[Attempt],
        total_ms: float,
    ) -> OptimalPlan:
        traj = nodes_to_trajectory(self.robot, sol.t, sol.p, sol.v, sol.u)  # see polish_plan
        return OptimalPlan(
            time=sol.t_f,
            cost=trajectory_cost(traj, eps, self.robot.drum_radius),
            eps=eps,
            start_used=start_used,
            trajectory=traj,
            node_t=sol.t,
            node_p=sol.p,
            node_v=sol.v,
            node_tensions=sol.u,
            status=sol.status,
            iterations=sol.iterations,
            solve_ms=total_ms,
            attempts=tuple(attempts),
            solution=sol,
            nlp_cost=sol.cost,
        )

    def _from_seed(
        self,
        name: str,
        traj: Trajectory,
        eps: float,
        cost: float,
        attempts: list[Attempt],
        total_ms: float,
    ) -> OptimalPlan:
        return OptimalPlan(
            time=traj.duration,
            cost=cost,
            eps=eps,
            start_used=f"seed:{name}",
            trajectory=traj,
            node_t=traj.t,
            node_p=traj.p,
            node_v=traj.v,
            node_tensions=traj.tensions[:-1],
            status="seed",
            iterations=0,
            solve_ms=total_ms,
            attempts=tuple(attempts),
        )


class PlanSearch:
    """One plan in the making (:meth:`OptimalPlanner.begin`, or a shot's
    :meth:`~samen_viz.planning.shot.ShotPlanner.plan`): the solves tried so far and the
    feasible answers among them; :meth:`finish` completes it with the seeds."""

    def __init__(self, planner: WarmPlanner, bounds: Bounds, eps: float, data: FloatArray):
        self.planner = planner
        self.bounds = bounds
        self.eps = eps
        self.data = data
        """(start, goal, ε): what the planner remembers its answer under."""
        self.attempts: list[Attempt] = []
        self.candidates: list[tuple[str, OCPSolution]] = []
        self.secant_answer: OCPSolution | None = None
        """A feasible warm answer from the secant predictor, not yet recorded: it is the
        ``"warm"`` answer if it beats the seeds, else the plain warm start is tried too."""

    def made_for(self, start: ArrayLike, goal: ArrayLike, eps: float) -> bool:
        """Whether this search is of that start, goal and ε."""
        data = np.concatenate([np.asarray(start, float), np.asarray(goal, float), [eps]])
        return bool(np.array_equal(data, self.data))

    @staticmethod
    def feasible(sol: OCPSolution) -> bool:
        """Whether a solve succeeded within the feasibility tolerance."""
        return sol.ok and sol.max_violation < FEAS_TOL

    def record(self, start_name: str, sol: OCPSolution) -> None:
        """Keep a solve among the attempts, and among the candidates when feasible."""
        self.attempts.append(
            Attempt(start_name, sol.status, sol.cost, sol.iterations, sol.solve_ms)
        )
        if self.feasible(sol):
            self.candidates.append((start_name, sol))

    def finish(
        self,
        seeds: Mapping[str, Any],
        seed_costs: Mapping[str, float] | None = None,
        fallback: Callable[[], tuple[str, OCPSolution] | None] | None = None,
    ) -> Any:
        """The plan: the warm answer if it beats every seed, else the ``fallback``'s solve
        (its start's name and solution; a shot's from its stops' answer) if that does, else
        the best of the solves from the seeds (and by continuation from ε = 0.05 at small
        ε), never one worse than the best seed (then that seed is returned). See
        :meth:`OptimalPlanner.plan`.

        The seeds and the plan are the planner's: timed trajectories and an
        :class:`OptimalPlan` for a move, :class:`~samen_viz.planning.shot.ShotSeed` and
        :class:`~samen_viz.planning.shot.ShotPlan` for a shot.

        Raises:
            SolverError: when no solve succeeds and there is no seed to fall back on.
        """
        planner, bounds, eps = self.planner, self.bounds, self.eps
        if seed_costs is None:
            seed_costs = {name: planner._seed_cost(seed, eps) for name, seed in seeds.items()}
        best_seed = min(seed_costs.values(), default=np.inf)
        if self.secant_answer is not None:
            sol, self.secant_answer = self.secant_answer, None
            if sol.cost <= best_seed:
                self.record("warm", sol)
            else:  # it lost to a seed: start from the last answer itself, as without it
                self.record("warm, secant predictor", sol)
                assert planner._last is not None
                self.record("warm", planner.ocp.solve(bounds, eps, warm=planner._last))
        candidates, attempts = self.candidates, self.attempts

        def beaten() -> bool:  # an answer so far beats every seed
            return any(sol.cost <= best_seed for _, sol in candidates)

        if fallback is not None and not beaten():
            tried = fallback()
            if tried is not None:
                self.record(*tried)
        # An answer so far is kept if it beats every seed; otherwise start over from the seeds.
        if not beaten():
            for name, seed in seeds.items():
                guess = planner.guess_from(seed)
                self.record(name, planner.ocp.solve(bounds, eps, guess=guess))
                if eps < CONTINUATION_EPS:
                    first = planner.ocp.solve(bounds, CONTINUATION_EPS, guess=guess)
                    attempts.append(
                        Attempt(
                            f"{name} at ε={CONTINUATION_EPS:g} (continuation start)",
                            first.status,
                            math.inf,
                            first.iterations,
                            first.solve_ms,
                        )
                    )
                    if first.ok:
                        self.record(
                            f"{name} via ε={CONTINUATION_EPS:g}",
                            planner.ocp.solve(bounds, eps, warm=first),
                        )

        total_ms = sum(a.solve_ms for a in attempts)
        # The least J of the motion handed out wins: the exported 1 ms trajectory, within the
        # bounds at every sample, against the seeds' own (CONVENTIONS.md: one quadrature).
        for name, sol in sorted(candidates, key=lambda c: c[1].cost):
            plan = planner._from_solution(sol, eps, name, attempts, total_ms)
            excess = bound_excess(planner.robot, plan.trajectory)
            if max(excess.values()) <= BOUND_TOL and plan.cost <= best_seed:
                planner._remember(sol, self.data, warm_from=name == "warm")
                return plan
        if not seeds:
            detail = "; ".join(f"{a.start}: {a.status}" for a in attempts) or "no start"
            raise SolverError(f"the optimal planner found no feasible answer ({detail})")
        name = min(seed_costs, key=seed_costs.__getitem__)
        return planner._from_seed(name, seeds[name], eps, seed_costs[name], attempts, total_ms)


def polish_plan(robot: RobotParams, plan: OptimalPlan) -> OptimalPlan:
    """The plan with its polished 1 ms motion (:func:`~samen_viz.planning.polish.polish`:
    the motion its held tensions produce, every 1 ms interval within the bounds, J kept);
    when a seed won (a classic path's timed motion is its own) or the polish finds no such
    motion, the motion as it was (``polished`` False); tried once (``polish_tried``)."""
    if plan.polish_tried:
        return plan
    if plan.solution is None:
        return replace(plan, polish_tried=True)
    try:
        traj = polish(
            robot, plan.node_t, plan.node_p, plan.node_v, plan.node_tensions, plan.eps
        ).trajectory
    except PolishError:
        return replace(plan, polish_tried=True)
    cost = trajectory_cost(traj, plan.eps, robot.drum_radius)
    # t_f moves by far less than a nanosecond: the trajectory's end is the plan's time
    return replace(
        plan, time=traj.duration, trajectory=traj, cost=cost, polished=True, polish_tried=True
    )


def nodes_to_trajectory(
    robot: RobotParams,
    t: FloatArray,
    p: FloatArray,
    v: FloatArray,
    tensions: FloatArray,
    dt: float = 1e-3,
) -> Trajectory:
    """The planned motion on a uniform grid, with the planner's own tensions.

    Positions between nodes follow the cubic Hermite curve through the node positions and
    velocities (velocities and accelerations are its derivatives). The tensions held over each
    fine interval are the planner's held tensions averaged over it (an interval that straddles
    a node mixes the two), so they stay within their bounds and replaying them reproduces the
    planner's dynamics; by convexity their effort never exceeds the planner's. The last sample
    holds the goal.
    """
    tq = uniform_times(float(t[-1]), dt)
    spline = CubicHermiteSpline(t, p, v, axis=0)
    pq, vq, aq = spline(tq), spline(tq, 1), spline(tq, 2)
    pq[-1], vq[-1] = p[-1], v[-1]
    # ∫ T dt is piecewise linear in t: its differences give each fine interval's mean tension
    h = np.diff(t)
    integral = np.vstack([np.zeros((1, 4)), np.cumsum(tensions * h[:, None], axis=0)])
    at_q = np.stack([np.interp(tq, t, integral[:, j]) for j in range(4)], axis=1)
    held = np.diff(at_q, axis=0) / np.diff(tq)[:, None]
    hold_goal = static_tensions(robot, p[-1]).tensions
    fine = np.vstack([held, hold_goal[None, :]])
    return Trajectory(t=tq, p=pq, v=vq, a=aq, tensions=fine, name="optimal")
