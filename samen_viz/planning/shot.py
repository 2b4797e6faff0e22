"""The optimal shot: the least-J motion through an ordered list of points (issue 21).

A shot is K = 2 … 20 points p_0 … p_{K−1}, visited in order. At each inner point the shot
either *stops* (arrives at rest) or *passes* (flies through at whatever velocity is best);
it always stops at its ends. The planner minimizes the move's J of Eq. (2.20),
J = t_f + ε² ∫ Σ τ_i² dt, over the whole shot, subject to the dynamics (2.1), the tension,
speed and box bounds of (2.21), at every point of the motion: one OCP over all phases
(:class:`~samen_viz.planning.multiphase.MultiPhaseOCP`). It separates at the stops, where
the state is fixed, so :class:`ShotPlanner` solves it part by part — each run of passes
between two stops one multi-phase NLP (:class:`MultiPhasePlanner`), each part of two points a
move (:class:`~samen_viz.planning.optimal.OptimalPlanner`) — searched as a move is
(:class:`~samen_viz.planning.optimal.PlanSearch`: warm from the last answer with the secant
predictor; a run of passes then from its moves' answer; cold from each seed, continuation
from ε = 0.05 at small ε, never worse than the best seed). A shot of two points *is* a move,
planned by :class:`~samen_viz.planning.optimal.OptimalPlanner` bit for bit.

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
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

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
from samen_viz.planning.shot_classic import shot_brachistochrone, shot_linear
from samen_viz.planning.transcription import Bounds, OCPSolution
from samen_viz.recent import Recent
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

    def part(self, a: int, b: int) -> ShotSeed:
        """The motion from point ``a`` to point ``b``, its times from 0 (its last sample
        holds the end point; its J is that of the phases ``a`` to ``b − 1``)."""
        t0 = self.arrivals[a]
        tr = self.trajectory.between(t0, self.arrivals[b], restart=True)
        return ShotSeed(tr, tuple(t - t0 for t in self.arrivals[a : b + 1]))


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


MIXED_START = "mixed"
"""A shot's :attr:`ShotPlan.start_used` when its parts won from different starts (each
part's attempts name theirs)."""

STOPS_START = "stops"
"""The name of the start from the answer of the same points all stops (each move planned on
its own): :meth:`MultiPhasePlanner.plan`."""

WARM_REACH = 1.0
"""How far [m] each point of a part of a shot may be from those of a planner's last answer
for :class:`ShotPlanner` to warm-start that part from it (a point dragged or nudged); a part
farther from every remembered one is solved cold, from its seeds."""


class ShotPlanner:
    """The optimal shot's planner for one robot, number of points and grid.

    **The whole shot's OCP separates at its stops.** At a stop the state is fixed (the point,
    at rest), so nothing couples the motion before it to the motion after: the least-J shot is
    the least-J motion of each *part* — the points from one stop to the next, passes between
    them — one after the other, and its J is theirs summed. The planner solves it that way:
    a part of two points is a move (:class:`~samen_viz.planning.optimal.OptimalPlanner`, its
    NLP shared by all the shot's moves), a part with passes is one multi-phase NLP over its
    points (:class:`MultiPhasePlanner`, one NLP per size, shared). Solving the parts apart is
    exact, and it is what makes the solve converge: IPOPT on a block-diagonal NLP takes one
    step length and one barrier for all blocks, and the six-point shot of five moves stopping
    everywhere took 815 iterations cold from its own optimum, where each move takes 26–30.

    A part with passes starts from the moves of its points (each from rest to rest, as a
    stop would make it: feasible for the passes too, multipliers and all), by
    :meth:`~samen_viz.planning.multiphase.MultiPhaseOCP.solve_from_rest`, before its seeds.

    **Memory.** Each part remembers its answer: a part planned before (the same points, stops
    and ε) is that answer again with no solve, so editing one point re-plans only the parts
    it belongs to; a part whose points moved a little (:data:`WARM_REACH`) is warm-started from
    the nearest answer of its size. A shot of two points is a move, planned by
    :class:`~samen_viz.planning.optimal.OptimalPlanner` bit for bit.
    """

    def __init__(
        self,
        robot: RobotParams,
        n_points: int,
        nodes: int = DEFAULT_NODES,
        cached_derivatives: bool = False,
        like: ShotPlanner | None = None,
        move: OptimalPlanner | None = None,
    ) -> None:
        """Build the move's NLP (the multi-phase NLPs are built when a part with passes
        first needs one: a few seconds for 5 points of 60), or share ``like``'s.

        Args:
            robot: the robot.
            n_points: K, from 2 to 20.
            nodes: intervals per phase (the Scenario's range, 10 to 240).
            cached_derivatives: load the NLPs' compiled Jacobian and Hessian from the private
                cache when they are there (:meth:`compile_derivatives` put them there).
            like: a planner of shots of another number of points, same robot and grid, whose
                NLPs, parts' planners and remembered parts this one shares (a point added
                to a shot keeps every part it does not touch).
            move: a move planner of the same robot and grid whose NLP the moves share (its
                warm-start memory stays its own); else one is built.

        Raises:
            InvalidParameterError: for n_points or nodes out of range, or a ``like`` of
                another robot or grid.
        """
        check_number("n_points", n_points, 2, MAX_POINTS, integer=True, param="n_points")
        param(Scenario, "nodes").check(nodes)
        self.robot = robot
        self.n_points = int(n_points)
        self.nodes = int(nodes)
        self.cached_derivatives = cached_derivatives
        if like is not None:
            if (like.robot, like.nodes, like.cached_derivatives) != (
                robot,
                self.nodes,
                cached_derivatives,
            ):
                raise InvalidParameterError(
                    "a shot planner shares its parts only with one of the same robot, grid "
                    "and derivatives"
                )
            self.move, self._pools, self._parts = like.move, like._pools, like._parts
            return
        if move is not None and (move.robot, move.nodes) != (robot, self.nodes):
            raise InvalidParameterError("a shared move planner must be of the same robot and grid")
        self.move = (
            OptimalPlanner(robot, self.nodes, cached_derivatives)
            if move is None
            else OptimalPlanner(robot, self.nodes, ocp=move.ocp)
        )
        """The move's planner: the whole plan for a shot of two points; the first of the
        moves' planners otherwise (they share its NLP)."""
        self._pools: dict[int, list[OptimalPlanner | MultiPhasePlanner]] = {2: [self.move]}
        """The planners of the parts of each size, each with its last answer."""
        self._parts: Recent[tuple[bytes, bytes, float], ShotPlan] = Recent(4 * MAX_POINTS)
        """The parts planned lately, by points, stops and ε."""

    @property
    def planners(self) -> tuple[OptimalPlanner | MultiPhasePlanner, ...]:
        """The planners of the parts built so far (the move's first)."""
        return tuple(p for pool in self._pools.values() for p in pool)

    @property
    def build_ms(self) -> float:
        """Wall time of the NLP builds so far [ms]."""
        return sum(p.ocp.build_ms for p in self._shared())

    def _shared(self) -> list[OptimalPlanner | MultiPhasePlanner]:
        """One planner of each NLP built."""
        return [pool[0] for pool in self._pools.values() if pool]

    @property
    def native_derivatives(self) -> bool:
        """Whether the warm solves of every NLP built so far use compiled derivatives."""
        return all(p.ocp.native_derivatives for p in self._shared())

    def compile_derivatives(self, flags: tuple[str, ...] = ("-O1",)) -> dict[str, NativeFunction]:
        """Compile the Jacobian and Hessian of the move's NLP and of the whole shot's
        multi-phase NLP (all points passes: built now if not yet), and of every other NLP
        built so far, for the warm solves (see
        :meth:`~samen_viz.planning.transcription.PointMassOCP.compile_derivatives`).

        Returns:
            Each function's :class:`~samen_viz.native.NativeFunction`, by ``<K> points:
            <name>`` (``2 points`` the move's).
        """
        if self.n_points > 2:
            self._pool_planner(self.n_points)
        built = {}
        for planner in self._shared():
            for name, fn in planner.ocp.compile_derivatives(flags).items():
                built[f"{getattr(planner, 'n_points', 2)} points: {name}"] = fn
        return built

    def forget(self) -> None:
        """Drop the warm-start memory and the remembered parts (the next plan solves
        cold)."""
        for planner in self.planners:
            planner.forget()
        self._parts.clear()

    def plan(
        self,
        points: ArrayLike,
        passes: ArrayLike,
        eps: float,
        seeds: Mapping[str, ShotSeed],
        warm: bool = True,
        seed_costs: Mapping[str, float] | None = None,
    ) -> ShotPlan:
        """The least-J motion through ``points``, stopping where ``passes`` is False: each
        part between two stops planned on its own (see the class's docstring), from the
        seeds' motions over it, never worse than the best of them there; the parts joined.

        Args:
            points: the points [m], in order (validated by the caller: in the workspace,
                consecutive ones apart). Shape (K, 3).
            passes: whether the shot passes through each point; the first and last are
                stops (False). Shape (K,).
            eps: effort weight ε ≥ 0 [1/(N·m)].
            seeds: feasible timed shots through the points to start from and to beat (by
                name), each reaching the points at its arrivals, at rest at the stops.
            warm: use the remembered parts and warm starts; False solves every part cold.
            seed_costs: the seeds' J at ``eps`` when the caller has them already (used for a
                shot of two points; a longer one's parts are costed part by part).

        Raises:
            InvalidParameterError: for ε < 0 or non-finite, points or passes of the wrong
                shape, a pass at an end, or a seed that misses a point or a stop.
            SolverError: when no solve succeeds for a part and there is no seed to fall
                back on.
        """
        param(Scenario, "eps").check(eps)
        pts, pas = _checked(self.n_points, points, passes, seeds)
        if self.n_points == 2:
            return _planned_move(self.move, pts, eps, seeds, warm, seed_costs)
        used: set[int] = set()
        stops = np.flatnonzero(~pas)
        parts = []
        for a, b in itertools.pairwise(stops):
            part_seeds = {name: s.part(a, b) for name, s in seeds.items()}
            plan = self._plan_part(pts[a : b + 1], pas[a : b + 1], eps, part_seeds, warm, used)
            parts.append((f"points {a}–{b}: ", plan))
        return _joined(parts, pts, pas, eps, self.robot.drum_radius)

    def _plan_part(
        self,
        points: FloatArray,
        passes: NDArray[np.bool_],
        eps: float,
        seeds: Mapping[str, ShotSeed],
        warm: bool,
        used: set[int],
    ) -> ShotPlan:
        """One part of a shot (a move, or a run of passes between two stops): remembered,
        or planned by the nearest of its size's planners (``used``: those that planned a
        part of this shot already, by id, which are not taken again)."""
        key = (points.tobytes(), passes.tobytes(), float(eps))
        kept = self._parts.get(key) if warm else None
        if kept is not None:
            return replace(kept, attempts=(), solve_ms=0.0, iterations=0)
        m = len(points)
        planner, near = self._nearest(m, points, used)
        if isinstance(planner, OptimalPlanner):
            plan = _planned_move(planner, points, eps, seeds, warm and near)
        else:
            moves: list[ShotPlan] = []
            plan = planner.plan(
                points,
                passes,
                eps,
                seeds,
                warm and near,
                rest=lambda: self._moves_of(points, eps, warm, used, moves),
            )
            if moves:  # the solves of the stops' answer are this part's too
                tried = [
                    replace(a, start=f"the stops' move {j}–{j + 1}: {a.start}")
                    for j, move in enumerate(moves)
                    for a in move.attempts
                ]
                plan = replace(
                    plan,
                    attempts=(*tried, *plan.attempts),
                    solve_ms=plan.solve_ms + sum(a.solve_ms for a in tried),
                )
        self._parts.put(key, plan)
        return plan

    def _moves_of(
        self, points: FloatArray, eps: float, warm: bool, used: set[int], plans: list[ShotPlan]
    ) -> list[OCPSolution] | None:
        """The solutions of the moves between consecutive ``points`` (each from rest to rest,
        seeded by its brachistochrone and straight line; their plans appended to ``plans``),
        or None when one of them has no solution (its seed won)."""
        out = []
        for a, b in itertools.pairwise(points):
            pair = np.array([a, b])
            seeds = {}
            for solve in (shot_brachistochrone, shot_linear):
                path = solve(self.robot, pair, (False, False))
                if path.ok and path.trajectory is not None:
                    seeds[path.name] = ShotSeed(path.trajectory, (0.0, path.trajectory.duration))
            plan = self._plan_part(pair, np.zeros(2, bool), eps, seeds, warm, used)
            plans.append(plan)
            if not isinstance(plan.solution, OCPSolution):
                return None
            out.append(plan.solution)
        return out

    def _nearest(
        self, m: int, points: FloatArray, used: set[int]
    ) -> tuple[OptimalPlanner | MultiPhasePlanner, bool]:
        """A planner for a part of ``m`` points, and whether its last answer is near enough
        to start from (:data:`WARM_REACH`): the nearest one not ``used``, else a new one
        sharing its size's NLP (built now for the first part of that size with passes)."""
        pool = self._pools.setdefault(m, [])
        free = [p for p in pool if id(p) not in used]
        known = [p for p in free if p._last_data is not None]
        reach = [float(np.max(np.abs(p._last_data[: 3 * m] - points.ravel()))) for p in known]
        fresh = [p for p in free if p._last_data is None]
        if known and min(reach) <= WARM_REACH:
            planner, near = known[int(np.argmin(reach))], True
        elif fresh:
            planner, near = fresh[0], False
        elif len(pool) < MAX_POINTS:
            planner, near = self._pool_planner(m, new=True), False
        else:  # as many as a shot has parts: the nearest, solved cold
            planner, near = known[int(np.argmin(reach))], False
        used.add(id(planner))
        return planner, near

    def _pool_planner(self, m: int, new: bool = False) -> OptimalPlanner | MultiPhasePlanner:
        """The first planner of parts of ``m`` points (built now if there is none), or with
        ``new`` one more, sharing its NLP."""
        pool = self._pools.setdefault(m, [])
        if pool and not new:
            return pool[0]
        if m == 2:
            planner: OptimalPlanner | MultiPhasePlanner = OptimalPlanner(
                self.robot, self.nodes, ocp=self.move.ocp
            )
        elif pool:
            first = pool[0]
            assert isinstance(first, MultiPhasePlanner)
            planner = MultiPhasePlanner(self.robot, m, self.nodes, ocp=first.ocp)
        else:
            planner = MultiPhasePlanner(self.robot, m, self.nodes, self.cached_derivatives)
        pool.append(planner)
        return planner


def _checked(
    k: int, points: ArrayLike, passes: ArrayLike, seeds: Mapping[str, ShotSeed]
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """The points and passes of a shot of ``k`` points as arrays, checked, with every seed
    against them."""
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


def _joined(
    parts: Sequence[tuple[str, ShotPlan]],
    points: FloatArray,
    passes: NDArray[np.bool_],
    eps: float,
    drum_radius: float,
) -> ShotPlan:
    """The shot of its parts' plans one after the other (each from a stop to the next): the
    motions joined at the stops, the phases', nodes' and attempts' lists end to end (each
    attempt's start prefixed with its part's ``label``)."""
    if len(parts) == 1:  # a shot with no inner stop: its one part, planned for its points
        return parts[0][1]
    plans = [plan for _, plan in parts]
    shot = concatenate([p.trajectory for p in plans], name="optimal")
    starts = shot.arrivals[:-1]
    arrivals = [0.0]
    for t0, plan in zip(starts, plans, strict=True):
        arrivals += [t0 + a for a in plan.arrivals[1:]]
    starts_used = {p.start_used for p in plans}
    statuses = {p.status for p in plans}
    costs = [p.nlp_cost for p in plans]
    return ShotPlan(
        time=shot.trajectory.duration,
        cost=trajectory_cost(shot.trajectory, eps, drum_radius),
        eps=eps,
        start_used=starts_used.pop() if len(starts_used) == 1 else MIXED_START,
        trajectory=shot.trajectory,
        points=points,
        passes=tuple(bool(b) for b in passes),
        arrivals=tuple(arrivals),
        phase_times=tuple(t for p in plans for t in p.phase_times),
        phase_costs=tuple(c for p in plans for c in p.phase_costs),
        node_t=tuple(t0 + t for t0, p in zip(starts, plans, strict=True) for t in p.node_t),
        node_p=tuple(x for p in plans for x in p.node_p),
        node_v=tuple(x for p in plans for x in p.node_v),
        node_tensions=tuple(x for p in plans for x in p.node_tensions),
        status=statuses.pop() if len(statuses) == 1 else ", ".join(sorted(statuses)),
        iterations=sum(p.iterations for p in plans),
        solve_ms=sum(p.solve_ms for p in plans),
        attempts=tuple(replace(a, start=label + a.start) for label, p in parts for a in p.attempts),
        nlp_cost=None if None in costs else float(sum(costs)),  # type: ignore[arg-type]
    )


class MultiPhasePlanner(WarmPlanner):
    """One multi-phase NLP over a shot of K ≥ 3 points, any of them stops or passes
    (:class:`~samen_viz.planning.multiphase.MultiPhaseOCP`), re-solved as a move's is, with one
    more start: the answer of the same points all stops (``rest`` in :meth:`plan`).
    :class:`ShotPlanner` gives it the runs of passes between two stops."""

    def __init__(
        self,
        robot: RobotParams,
        n_points: int,
        nodes: int = DEFAULT_NODES,
        cached_derivatives: bool = False,
        ocp: MultiPhaseOCP | None = None,
    ) -> None:
        """Build the NLP: K − 1 phases of ``nodes`` intervals each (the build grows with
        them: a few seconds for 5 points of 60), or share ``ocp``, another planner's of the
        same robot and sizes (each planner keeps its own warm-start memory).

        Raises:
            InvalidParameterError: for n_points or nodes out of range, or an ``ocp`` of
                other sizes.
        """
        check_number("n_points", n_points, 3, MAX_POINTS, integer=True, param="n_points")
        param(Scenario, "nodes").check(nodes)
        super().__init__()
        self.robot = robot
        self.n_points = int(n_points)
        self.nodes = int(nodes)
        self._points = np.zeros((self.n_points, 3))
        self._passes = np.zeros(self.n_points, bool)
        """The shot being planned (what its plans are made of)."""
        if ocp is not None:
            if (ocp.phases, ocp.nodes_per_phase) != (self.n_points - 1, self.nodes):
                raise InvalidParameterError(
                    f"a shared NLP must have {self.n_points - 1} phases of {self.nodes} "
                    f"intervals, not {ocp.phases} of {ocp.nodes_per_phase}"
                )
            self.ocp: MultiPhaseOCP = ocp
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

    def bounds(self, points: ArrayLike, passes: ArrayLike) -> Bounds:
        """The NLP's bounds for a shot: the points fixed, at rest at the stops; the box, the
        speed bound and the tension bounds at the nodes and between them
        (:meth:`~samen_viz.planning.multiphase.MultiPhaseOCP.bounds`)."""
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
        rest: Callable[[], Sequence[OCPSolution] | None] | None = None,
    ) -> ShotPlan:
        """The least-J motion through ``points``, stopping where ``passes`` is False, by the
        search of a move (:class:`~samen_viz.planning.optimal.PlanSearch`): warm from the last
        answer; when that does not beat every seed, from the stops' answer (``rest``, if
        given, when the shot passes somewhere); when that does not either, cold from each
        seed; never worse than the best seed.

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
            rest: the solutions of the K − 1 moves between consecutive points, each from
                rest to rest on this grid, when asked (None when one has none):
                :meth:`~samen_viz.planning.multiphase.MultiPhaseOCP.solve_from_rest`.

        Raises:
            InvalidParameterError: for ε < 0 or non-finite, points or passes of the wrong
                shape, a pass at an end, or a seed that misses a point or a stop.
            SolverError: when no solve succeeds and there is no seed to fall back on.
        """
        param(Scenario, "eps").check(eps)
        pts, pas = _checked(self.n_points, points, passes, seeds)
        self._points, self._passes = pts, pas
        data = np.concatenate([pts.ravel(), pas.astype(float), [eps]])
        bounds = self.bounds(pts, pas)
        search = self._begin_search(bounds, eps, data, warm)

        def from_stops() -> tuple[str, OCPSolution] | None:
            moves = rest() if rest is not None and pas.any() else None
            if moves is None:
                return None
            return STOPS_START, self.ocp.solve_from_rest(bounds, eps, moves, pas)

        return search.finish(seeds, seed_costs, fallback=from_stops)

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


def _planned_move(
    planner: OptimalPlanner,
    points: FloatArray,
    eps: float,
    seeds: Mapping[str, ShotSeed],
    warm: bool,
    seed_costs: Mapping[str, float] | None = None,
) -> ShotPlan:
    """A shot of two points planned as the move it is, by ``planner``
    (:meth:`~samen_viz.planning.optimal.OptimalPlanner.plan`, the seeds' motions its seeds)."""
    move_seeds = {name: s.trajectory for name, s in seeds.items()}
    plan = planner.plan(points[0], points[1], eps, move_seeds, warm, seed_costs)
    return _from_move(plan, points, planner.robot.drum_radius)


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
