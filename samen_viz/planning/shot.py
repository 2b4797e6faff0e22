"""The optimal shot: the least-J motion through an ordered list of points (issue 21).

A shot is K = 2 … 20 points p_0 … p_{K−1}, visited in order. At each inner point the shot
either *stops* (arrives at rest) or *passes* (flies through at whatever velocity is best);
it always stops at its ends. The planner minimizes the move's J of Eq. (2.20),
J = t_f + ε² ∫ Σ τ_i² dt, over the whole shot, subject to the dynamics (2.1), the tension,
speed and box bounds of (2.21), at every point of the motion: one NLP over all phases
(:class:`~samen_viz.planning.multiphase.MultiPhaseOCP`), searched as a move is
(:class:`~samen_viz.planning.optimal.PlanSearch`: warm from the last answer with the secant
predictor, cold from each seed, continuation from ε = 0.05 at small ε, never worse than the
best seed). A shot of two points *is* a move: :class:`ShotPlanner` then plans it with
:class:`~samen_viz.planning.optimal.OptimalPlanner`, bit for bit.

The exported motion. Each phase is sampled as a move is (:func:`nodes_to_trajectory`: the
Hermite curve through its nodes on a 1 ms grid *from the phase's own start*, its held
tensions averaged per sample interval), and the phases are joined end to start
(:func:`concatenate`). So every point is a sample, at the time the shot reaches it, and is the
point exactly; a phase's last interval is shorter than 1 ms as a move's is (the grid is 1 ms
within each phase, not over the whole shot). A shot that stops at every point is then its
moves one after another, each exported as the move would be, and each phase's J_j is exact
for its own samples. The alternative — one 1 ms grid over the shot, the points falling
between samples — would leave the points interpolated, and a held sample straddling a point
would mix two phases' tensions.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from samen_viz import cables
from samen_viz.config import RobotParams, Scenario
from samen_viz.errors import InvalidParameterError
from samen_viz.native import NativeFunction
from samen_viz.params import param
from samen_viz.planning.multiphase import (
    MultiPhaseGuess,
    MultiPhaseOCP,
    MultiPhaseSolution,
    node_times,
)
from samen_viz.planning.optimal import (
    DEFAULT_NODES,
    Attempt,
    OptimalPlan,
    OptimalPlanner,
    WarmPlanner,
    nodes_to_trajectory,
    robot_limits,
    trajectory_cost,
)
from samen_viz.planning.transcription import Bounds, OCPSolution
from samen_viz.trajectory import Trajectory
from samen_viz.validate import check_number

FloatArray = NDArray[np.float64]

MAX_POINTS = 20
"""The most points a shot may have (the least is 2: a move)."""

JOIN_TOL = 1e-6
"""How far [m, m/s] one trajectory's end may be from the next one's start for
:func:`concatenate`, and a seed from a point it must reach (or from rest at a stop): rounding,
not a gap."""


@dataclass(frozen=True)
class ShotSeed:
    """A feasible timed motion through a shot's points, and when it reaches each one: a start
    for :class:`ShotPlanner` and the J it must beat (the classic paths timed rest to rest,
    segment by segment, and joined: :func:`concatenate`)."""

    trajectory: Trajectory
    """The motion, with its held tensions."""
    arrivals: tuple[float, ...]
    """The time it reaches each point [s]: ``arrivals[0]`` its start, ``arrivals[-1]`` its
    end; each one of its sample times."""

    def __post_init__(self) -> None:
        arrivals = tuple(float(a) for a in self.arrivals)
        object.__setattr__(self, "arrivals", arrivals)
        t = self.trajectory.t
        a = np.asarray(arrivals)
        if (
            len(a) < 2
            or a[0] != t[0]
            or a[-1] != t[-1]
            or np.any(np.diff(a) <= 0.0)
            or not np.all(np.isin(a, t))
        ):
            raise InvalidParameterError(
                "a shot seed's arrivals must be at least two of its sample times, increasing, "
                f"the first and last its ends; got {arrivals}"
            )

    @property
    def indices(self) -> NDArray[np.intp]:
        """The sample at each arrival. Shape (K,)."""
        return np.searchsorted(self.trajectory.t, self.arrivals)


def concatenate(trajectories: Sequence[Trajectory], name: str | None = None) -> ShotSeed:
    """Timed motions joined one after the other, each starting where the last one ended.

    The joint is one sample, the next motion's first (a motion's last sample only holds its
    end point), so the tensions held over every interval are those of the motion it belongs
    to, and J (:func:`~samen_viz.planning.optimal.trajectory_cost`) is the sum of the motions'.

    Args:
        trajectories: the motions, in order (each from its own time 0 or any start).
        name: the joined trajectory's name; the first one's by default.

    Returns:
        The joined motion and the time it reaches each motion's start and the last one's end.

    Raises:
        InvalidParameterError: for no motion, or one that does not start where (and at the
            velocity) the one before it ends, to :data:`JOIN_TOL`.
    """
    if not trajectories:
        raise InvalidParameterError("concatenate needs at least one trajectory")
    for j in range(len(trajectories) - 1):
        a, b = trajectories[j], trajectories[j + 1]
        gap = float(np.linalg.norm(a.p[-1] - b.p[0]))
        jump = float(np.linalg.norm(a.v[-1] - b.v[0]))
        if gap > JOIN_TOL or jump > JOIN_TOL:
            raise InvalidParameterError(
                f"trajectory {j + 1} must start where trajectory {j} ends: {gap:.3g} m and "
                f"{jump:.3g} m/s apart"
            )
    last = len(trajectories) - 1
    starts = [0.0]
    parts: dict[str, list[FloatArray]] = {"t": [], "p": [], "v": [], "a": [], "tensions": []}
    for j, tr in enumerate(trajectories):
        keep = slice(None) if j == last else slice(0, -1)
        local = tr.t - tr.t[0]
        parts["t"].append(starts[j] + local[keep])
        for key in ("p", "v", "a", "tensions"):
            parts[key].append(getattr(tr, key)[keep])
        starts.append(starts[j] + local[-1])
    joined = Trajectory(
        **{key: np.concatenate(arrays) for key, arrays in parts.items()},
        name=trajectories[0].name if name is None else name,
    )
    return ShotSeed(joined, tuple(starts))


def phase_costs(seed: ShotSeed, eps: float, drum_radius: float) -> tuple[float, ...]:
    """J of each phase of a timed shot [s]: its duration plus ε² Σ Δt Σ_i (r_d T_i)² over the
    samples held within it — :func:`~samen_viz.planning.optimal.trajectory_cost` of its part
    of the samples, so they sum to the shot's J (to rounding). Shape (K − 1,)."""
    t, tensions = seed.trajectory.t, seed.trajectory.tensions
    dt = np.diff(t)
    out = []
    for b0, b1 in itertools.pairwise(seed.indices):
        effort = float(np.sum(dt[b0:b1] * np.sum((drum_radius * tensions[b0:b1]) ** 2, axis=1)))
        out.append(float(t[b1] - t[b0]) + eps**2 * effort)
    return tuple(out)


@dataclass(frozen=True)
class ShotPlan:
    """The optimal shot and how it was found."""

    time: float
    """Total time [s]: when the shot reaches its last point."""
    cost: float
    """J = t_f + ε² ∫ Σ τ_i² dt, Eq. (2.20), over the whole shot, of the exported trajectory
    (:func:`~samen_viz.planning.optimal.trajectory_cost` of its samples) [s]; when a seed won,
    the J it was given (``seed_costs``), as a move's plan does."""
    eps: float
    """The ε it was solved for."""
    start_used: str
    """Which start won (as :attr:`OptimalPlan.start_used`), ``"seed:<name>"`` for a seed."""
    trajectory: Trajectory
    """The motion, each phase on a 1 ms grid from its own start (see the module's
    docstring), with its zero-order-held tensions."""
    points: FloatArray
    """The points [m]. Shape (K, 3)."""
    passes: tuple[bool, ...]
    """Whether the shot passes (True) or stops (False) at each point. Shape (K,)."""
    arrivals: tuple[float, ...]
    """When it reaches each point [s]: sample times of ``trajectory``, 0 first, ``time``
    last. Shape (K,)."""
    phase_times: tuple[float, ...]
    """Duration T_j of each phase [s] (the NLP's; the arrivals' differences to rounding).
    Shape (K − 1,)."""
    phase_costs: tuple[float, ...]
    """J_j of each phase [s]: its time plus ε² r_d² ∫ Σ T² over it, of the exported samples
    (:func:`phase_costs`); they sum to the J of the samples. Shape (K − 1,)."""
    node_t: tuple[FloatArray, ...]
    """Each phase's node times from the shot's start [s]. Shapes (n + 1,)."""
    node_p: tuple[FloatArray, ...]
    """Each phase's node positions [m]. Shapes (n + 1, 3)."""
    node_v: tuple[FloatArray, ...]
    """Each phase's node velocities [m/s]. Shapes (n + 1, 3)."""
    node_tensions: tuple[FloatArray, ...]
    """Each phase's tensions held over its intervals [N]. Shapes (n, 4)."""
    status: str
    """Solver status of the winning solve (``"seed"`` for a returned seed)."""
    iterations: int
    """Iterations of the winning solve."""
    solve_ms: float
    """Total solve wall time over all attempts [ms]."""
    attempts: tuple[Attempt, ...] = ()
    """Every solve tried, in order."""
    solution: OCPSolution | None = None
    """The raw winning solution (for warm starts: a
    :class:`~samen_viz.planning.multiphase.MultiPhaseSolution`, a move's
    :class:`~samen_viz.planning.transcription.OCPSolution` for two points); None when a seed
    won."""
    nlp_cost: float | None = None
    """The NLP's own J at the answer; None when a seed won."""

    @property
    def stops(self) -> int:
        """How many points the shot stops at (its ends included)."""
        return sum(not p for p in self.passes)

    @property
    def speeds(self) -> tuple[float, ...]:
        """The speed at each point, at its arrival (each a sample) [m/s]: 0 at the stops."""
        at = np.searchsorted(self.trajectory.t, self.arrivals)
        return tuple(float(v) for v in np.linalg.norm(self.trajectory.v[at], axis=1))


class ShotPlanner(WarmPlanner):
    """The optimal shot's planner for one robot, number of points and grid, built once and
    re-solved (a shot of two points: :class:`OptimalPlanner`'s NLP and search)."""

    def __init__(
        self,
        robot: RobotParams,
        n_points: int,
        nodes: int = DEFAULT_NODES,
        cached_derivatives: bool = False,
    ) -> None:
        """Build the NLP: K − 1 phases of ``nodes`` intervals each (the build grows with
        them: a few seconds for 5 points of 60).

        Args:
            robot: the robot.
            n_points: K, from 2 to 20.
            nodes: intervals per phase (the Scenario's range, 10 to 240).
            cached_derivatives: load the NLP's compiled Jacobian and Hessian from the private
                cache when they are there (:meth:`compile_derivatives` put them there).

        Raises:
            InvalidParameterError: for n_points or nodes out of range.
        """
        check_number("n_points", n_points, 2, MAX_POINTS, integer=True, param="n_points")
        param(Scenario, "nodes").check(nodes)
        super().__init__()
        self.robot = robot
        self.n_points = int(n_points)
        self.nodes = int(nodes)
        self.move: OptimalPlanner | None = None
        """The move's planner, for a shot of two points (None otherwise)."""
        self._points = np.zeros((self.n_points, 3))
        self._passes = np.zeros(self.n_points, bool)
        """The shot being planned (what its plans are made of)."""
        if self.n_points == 2:
            self.move = OptimalPlanner(robot, self.nodes, cached_derivatives)
            self.ocp = self.move.ocp
            return
        accel = cables.acceleration_function(robot)
        r_d = robot.drum_radius
        self.ocp = MultiPhaseOCP(
            accel=lambda p, u: accel(p, u),
            n_u=4,
            phases=self.n_points - 1,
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
        """Whether warm solves use the compiled Jacobian and Hessian."""
        return self.ocp.native_derivatives

    def compile_derivatives(self, flags: tuple[str, ...] = ("-O1",)) -> dict[str, NativeFunction]:
        """Compile the NLP's Jacobian and Hessian for the warm solves (see
        :meth:`~samen_viz.planning.transcription.PointMassOCP.compile_derivatives`)."""
        return self.ocp.compile_derivatives(flags)

    def forget(self) -> None:
        """Drop the warm-start memory (the next plan solves cold)."""
        if self.move is not None:
            self.move.forget()
        super().forget()

    def bounds(self, points: ArrayLike, passes: ArrayLike) -> Bounds:
        """The NLP's bounds for a shot (three points or more): the points fixed, at rest at
        the stops; the box, the speed bound and the tension bounds at the nodes and between
        them (:meth:`~samen_viz.planning.multiphase.MultiPhaseOCP.bounds`)."""
        if not isinstance(self.ocp, MultiPhaseOCP):
            raise InvalidParameterError("a shot of two points is a move: OptimalPlanner.bounds")
        return self.ocp.bounds(points, passes, **robot_limits(self.robot))

    def guess_from(self, seed: ShotSeed) -> MultiPhaseGuess:
        """Sample a seed onto the grid, phase by phase (each phase's nodes equally spaced
        between its arrivals): node states, the held tension at each interval's middle."""
        arrivals = np.asarray(seed.arrivals)
        t = node_times(np.diff(arrivals), self.nodes)
        t[self.nodes :: self.nodes] = arrivals[1:]  # the boundaries: the seed's own samples
        at = seed.trajectory.interpolate(t)
        mid = seed.trajectory.interpolate(0.5 * (t[:-1] + t[1:]))
        return MultiPhaseGuess(durations=np.diff(arrivals), p=at.p, v=at.v, u=mid.tensions)

    def _seed_cost(self, seed: ShotSeed, eps: float) -> float:
        return trajectory_cost(seed.trajectory, eps, self.robot.drum_radius)

    def plan(
        self,
        points: ArrayLike,
        passes: ArrayLike,
        eps: float,
        seeds: Mapping[str, ShotSeed],
        warm: bool = True,
        seed_costs: Mapping[str, float] | None = None,
    ) -> ShotPlan:
        """The least-J motion through ``points``, stopping where ``passes`` is False.

        Args:
            points: the points [m], in order (validated by the caller: in the workspace,
                consecutive ones apart). Shape (K, 3).
            passes: whether the shot passes through each point; the first and last are
                stops (False). Shape (K,).
            eps: effort weight ε ≥ 0 [1/(N·m)].
            seeds: feasible timed shots through the points to start from and to beat (by
                name), each reaching the points at its arrivals, at rest at the stops.
            warm: try a warm start from the previous answer first.
            seed_costs: the seeds' J at ``eps`` when the caller has them already.

        Raises:
            InvalidParameterError: for ε < 0 or non-finite, points or passes of the wrong
                shape, a pass at an end, or a seed that misses a point or a stop.
            SolverError: when no solve succeeds and there is no seed to fall back on.
        """
        param(Scenario, "eps").check(eps)
        pts, pas = self._checked(points, passes, seeds)
        if self.move is not None:
            move_seeds = {name: s.trajectory for name, s in seeds.items()}
            plan = self.move.plan(pts[0], pts[1], eps, move_seeds, warm, seed_costs)
            return _from_move(plan, pts, self.robot.drum_radius)
        self._points, self._passes = pts, pas
        data = np.concatenate([pts.ravel(), pas.astype(float), [eps]])
        search = self._begin_search(self.bounds(pts, pas), eps, data, warm)
        return search.finish(seeds, seed_costs)

    def _checked(
        self, points: ArrayLike, passes: ArrayLike, seeds: Mapping[str, ShotSeed]
    ) -> tuple[FloatArray, NDArray[np.bool_]]:
        """The points and passes as arrays, checked, with every seed against them."""
        k = self.n_points
        pts = np.array(points, dtype=float)
        pas = np.array(passes, dtype=bool)
        if pts.shape != (k, 3) or not np.all(np.isfinite(pts)):
            raise InvalidParameterError(
                f"this planner's shots have {k} points: points must be finite, of shape "
                f"({k}, 3), got shape {pts.shape}"
            )
        if pas.shape != (k,):
            raise InvalidParameterError(f"passes must have shape ({k},), got {pas.shape}")
        if pas[0] or pas[-1]:
            raise InvalidParameterError("a shot stops at its first and last points")
        for name, seed in seeds.items():
            if len(seed.arrivals) != k:
                raise InvalidParameterError(
                    f"seed {name!r} reaches {len(seed.arrivals)} points, the shot has {k}"
                )
            at = seed.indices
            miss = np.linalg.norm(seed.trajectory.p[at] - pts, axis=1)
            speed = np.linalg.norm(seed.trajectory.v[at], axis=1)
            bad = (miss > JOIN_TOL) | (~pas & (speed > JOIN_TOL))
            if np.any(bad):
                j = int(np.argmax(bad))
                raise InvalidParameterError(
                    f"seed {name!r} must reach point {j} ({'passing' if pas[j] else 'at rest'}) "
                    f"at its arrival: it is {miss[j]:.3g} m from it at {speed[j]:.3g} m/s"
                )
        return pts, pas

    def _from_solution(
        self,
        sol: MultiPhaseSolution,
        eps: float,
        start_used: str,
        attempts: list[Attempt],
        total_ms: float,
    ) -> ShotPlan:
        n = self.nodes
        phases = []
        for j, T_j in enumerate(sol.durations):
            nodes, intervals = slice(j * n, (j + 1) * n + 1), slice(j * n, (j + 1) * n)
            t = np.linspace(0.0, T_j, n + 1)
            u = sol.u[intervals]
            phases.append(nodes_to_trajectory(self.robot, t, sol.p[nodes], sol.v[nodes], u))
        shot = concatenate(phases, name="optimal")
        node_t = sol.t
        r_d = self.robot.drum_radius
        return ShotPlan(
            time=shot.trajectory.duration,
            cost=trajectory_cost(shot.trajectory, eps, r_d),
            eps=eps,
            start_used=start_used,
            trajectory=shot.trajectory,
            points=self._points,
            passes=tuple(bool(b) for b in self._passes),
            arrivals=shot.arrivals,
            phase_times=tuple(float(d) for d in sol.durations),
            phase_costs=phase_costs(shot, eps, r_d),
            node_t=tuple(node_t[j * n : (j + 1) * n + 1] for j in range(sol.phases)),
            node_p=tuple(sol.p[j * n : (j + 1) * n + 1] for j in range(sol.phases)),
            node_v=tuple(sol.v[j * n : (j + 1) * n + 1] for j in range(sol.phases)),
            node_tensions=tuple(sol.u[j * n : (j + 1) * n] for j in range(sol.phases)),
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
        seed: ShotSeed,
        eps: float,
        cost: float,
        attempts: list[Attempt],
        total_ms: float,
    ) -> ShotPlan:
        tr, at = seed.trajectory, seed.indices
        spans = [slice(b0, b1 + 1) for b0, b1 in itertools.pairwise(at)]
        return ShotPlan(
            time=tr.duration,
            cost=cost,
            eps=eps,
            start_used=f"seed:{name}",
            trajectory=tr,
            points=self._points,
            passes=tuple(bool(b) for b in self._passes),
            arrivals=seed.arrivals,
            phase_times=tuple(float(d) for d in np.diff(seed.arrivals)),
            phase_costs=phase_costs(seed, eps, self.robot.drum_radius),
            node_t=tuple(tr.t[s] for s in spans),
            node_p=tuple(tr.p[s] for s in spans),
            node_v=tuple(tr.v[s] for s in spans),
            node_tensions=tuple(tr.tensions[s][:-1] for s in spans),
            status="seed",
            iterations=0,
            solve_ms=total_ms,
            attempts=tuple(attempts),
        )


def _from_move(plan: OptimalPlan, points: FloatArray, drum_radius: float) -> ShotPlan:
    """A move's plan as the shot of its two points (the same trajectory, time and J)."""
    seed = ShotSeed(plan.trajectory, (0.0, plan.trajectory.duration))
    return ShotPlan(
        time=plan.time,
        cost=plan.cost,
        eps=plan.eps,
        start_used=plan.start_used,
        trajectory=plan.trajectory,
        points=points,
        passes=(False, False),
        arrivals=seed.arrivals,
        phase_times=(plan.time,),
        phase_costs=(plan.cost,),
        node_t=(plan.node_t,),
        node_p=(plan.node_p,),
        node_v=(plan.node_v,),
        node_tensions=(plan.node_tensions,),
        status=plan.status,
        iterations=plan.iterations,
        solve_ms=plan.solve_ms,
        attempts=plan.attempts,
        solution=plan.solution,
        nlp_cost=plan.nlp_cost,
    )
