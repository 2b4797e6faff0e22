"""Planning a case: its three paths in one shape, and the Theorem 2 check of the optimal one.

Every path — the brachistochrone, the straight line, the optimal-control trajectory — is a
:class:`PathResult`: whether it exists and why not, its bead time where a bead can slide it,
its time (robot-feasible for a classic path, t_f for the optimal one), J of Eq. (2.20) of the
exported trajectory, the trajectory itself, and what is particular to it as typed fields (the
cycloid's geometry; the optimal planner's answer). A :class:`Plan` holds them in
:data:`~samen_viz.config.PATH_NAMES` order.

A shot (a scenario with inner points, issue 21) has its classic paths through every point
(:mod:`~samen_viz.planning.shot_classic`): each a :class:`PathResult` of the whole, its
segments in ``shot``; its optimal path is the multi-phase plan of the whole shot
(:class:`~samen_viz.planning.shot.ShotPlanner`, in ``optimal``), with one Theorem 2 check per
segment that has a brachistochrone (``Plan.segment_checks``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

from samen_viz.checks.theorem2 import Theorem2, check_theorem2
from samen_viz.config import MAX_NODES, MAX_SHOT_POINTS, PATH_NAMES, RobotParams, Scenario
from samen_viz.errors import InvalidParameterError
from samen_viz.outcome import Code, Outcome
from samen_viz.planning.brachistochrone import Cycloid, solve_cycloid
from samen_viz.planning.linear import line_bead_time
from samen_viz.planning.optimal import OptimalPlan, OptimalPlanner, PlanSearch, polish_plan
from samen_viz.planning.paths import LinePath
from samen_viz.planning.retime import DEFAULT_GRID, retime
from samen_viz.planning.shot import ShotPlan, ShotPlanner, ShotSeed
from samen_viz.planning.shot_classic import ShotPath, shot_brachistochrone, shot_linear
from samen_viz.scenario_file import case_to_dict, scenario_to_dict
from samen_viz.study.case import Case
from samen_viz.trajectory import Trajectory
from samen_viz.winch import WinchCommands, empty_cables_dict, winch_commands

_ARRAYS = ("t_s", "p_m", "v_mps", "tensions_N")


@dataclass(frozen=True)
class PathResult(Outcome):
    """One planned path: how fast the robot can go along it, at what cost, or why it cannot
    (``ok``: the path exists and the robot can traverse it within its bounds)."""

    name: str
    """One of :data:`~samen_viz.config.PATH_NAMES`."""
    code: Code
    """``Code.OK``, or why not: the cycloid's code (``ABOVE_START``, ``BELOW_FLOOR``, …) or
    the timing's (``OUT_OF_REACH``, ``NO_TIMING``)."""
    reason: str | None
    """Why not, in words; None when ok."""
    bead_time: float | None
    """Time of a frictionless bead released at rest under gravity [s]; None where no bead
    gets there (a goal above the start) and for the optimal path."""
    time: float | None
    """Rest-to-rest time within the robot's bounds [s]: the robot-feasible time of a classic
    path, the final time t_f of the optimal one."""
    cost: float | None
    """J = t_f + ε² ∫ Σ τ_i² dt, Eq. (2.20) [s]: of the optimal path's exported trajectory;
    of a classic path's timed motion itself (``effort``), exact for its piecewise motion."""
    trajectory: Trajectory | None
    """The timed motion on a uniform 1 ms grid, with its held tensions."""
    cycloid: Cycloid | None = None
    """The brachistochrone's geometry (radius, end angle), for the brachistochrone."""
    optimal: OptimalPlan | ShotPlan | None = None
    """The optimal planner's answer (how it was found), for the optimal path: a
    :class:`~samen_viz.planning.shot.ShotPlan` for a shot (its phases' times and J)."""
    max_force_error: float | None = None
    """Largest miss of the held tensions against the force the sampled motion needs [N], for
    a classic path."""
    effort: float | None = None
    """∫ Σ_i T_i² dt of a classic path's timed motion, integrated over its timing's own
    segments (:func:`~samen_viz.planning.retime.tension_effort`) [N²·s]: its J is
    t_f + ε² r_d² times this, exact for the piecewise motion, not the 1 ms samples' sum."""
    shot: ShotPath | None = None
    """A shot's classic path segment by segment (its legs, arrivals and per-segment times,
    efforts and cycloids), for a classic path of a shot; this result is its whole."""

    def to_dict(self) -> dict[str, Any]:
        """This path's object in ``samen-viz plan --json`` (``paths.<name>`` for a classic
        path, ``optimal`` for the optimal one)."""
        arrays = (
            {k: v for k, v in self.trajectory.to_dict().items() if k in _ARRAYS}
            if self.trajectory is not None
            else {k: [] for k in _ARRAYS}
        )
        if self.optimal is not None:
            opt = self.optimal
            return {
                "ok": True,
                "code": str(Code.OK),
                "time_s": opt.time,
                "cost": opt.cost,
                "nlp_cost": opt.nlp_cost,
                "start_used": opt.start_used,
                **(_phases_dict(opt) if isinstance(opt, ShotPlan) else {}),
                **arrays,
            }
        out: dict[str, Any] = {
            "ok": self.ok,
            "code": str(self.code),
            "reason": self.reason,
            "bead_time_s": self.bead_time,
            "robot_time_s": self.time,
            "cost": self.cost,
        }
        if self.cycloid is not None:
            out |= {"r_m": self.cycloid.r, "theta_end_rad": self.cycloid.theta_end}
        if self.max_force_error is not None:
            out["max_force_error_N"] = self.max_force_error
        return out | arrays

    def shot_dict(self, eps: float, drum_radius: float) -> dict[str, Any]:
        """A shot's path segment by segment (empty for a move): ``arrivals_s`` and
        ``speeds_mps`` at each point, and ``segments``, one row each — its points, ``ok``,
        ``code``, ``reason``, ``bead_time_s``, ``robot_time_s``, ``effort_N2s``, ``cost``
        (J_j at ``eps``), ``end_speed_mps`` and, for the brachistochrone, ``r_m`` and
        ``theta_end_rad`` (null for a vertical drop or no cycloid)."""
        sp = self.shot
        if sp is None:
            return {}
        rows = []
        for seg in sp.segments:
            row: dict[str, Any] = {
                "from_point": seg.index,
                "to_point": seg.index + 1,
                "start_m": list(seg.start),
                "goal_m": list(seg.goal),
                "ok": seg.ok,
                "code": str(seg.code),
                "reason": seg.reason,
                "bead_time_s": seg.bead_time,
                "robot_time_s": seg.time,
                "effort_N2s": seg.effort,
                "cost": seg.cost(eps, drum_radius),
                "end_speed_mps": seg.end_speed,
            }
            if seg.cycloid is not None:
                row |= {"r_m": seg.cycloid.r, "theta_end_rad": seg.cycloid.theta_end}
            rows.append(row)
        return {
            "arrivals_s": list(sp.arrivals) if sp.arrivals is not None else None,
            "speeds_mps": list(sp.speeds) if sp.speeds is not None else None,
            "segments": rows,
        }


def _phases_dict(opt: ShotPlan) -> dict[str, Any]:
    """A shot's optimal path phase by phase: when it reaches each point, its speed there, and
    each phase's time and J_j (``plan --json``)."""
    return {
        "arrivals_s": list(opt.arrivals),
        "speeds_mps": list(opt.speeds),
        "phase_times_s": list(opt.phase_times),
        "phase_costs": list(opt.phase_costs),
    }


@dataclass(frozen=True)
class Plan:
    """Every planned path of a case, and the Theorem 2 check."""

    scenario: Scenario
    """The scenario planned."""
    paths: dict[str, PathResult]
    """The paths by name, in :data:`PATH_NAMES` order (no ``"optimal"`` when not planned)."""
    theorem2: Theorem2 | None = None
    """Fit and comparison of the optimal path; None without it (and for a shot)."""
    segment_checks: tuple[Theorem2 | None, ...] = ()
    """A shot's Theorem 2 check segment by segment: the optimal path between two points
    against that segment's brachistochrone (None for a segment that has none); empty for a
    move, and until checked."""

    @property
    def cycloid(self) -> Cycloid:
        """The brachistochrone's geometry (or why there is none)."""
        return self.paths["brachistochrone"].cycloid  # type: ignore[return-value]

    @property
    def optimal(self) -> OptimalPlan | ShotPlan | None:
        """The optimal planner's answer; None when it was not asked for."""
        path = self.paths.get("optimal")
        return path.optimal if path is not None else None

    def trajectories(self) -> dict[str, Trajectory | None]:
        """The timed trajectory of every path, by name (None where a path has none)."""
        return {name: p.trajectory for name, p in self.paths.items()}

    def cables(self) -> dict[str, WinchCommands]:
        """The winch commands of every path that has a trajectory, by name, on its 1 ms
        grid (:func:`samen_viz.winch.winch_commands`)."""
        robot = self.scenario.robot
        return {
            name: winch_commands(robot, p.trajectory, name)
            for name, p in self.paths.items()
            if p.trajectory is not None
        }

    def _path_dict(self, name: str, cables: dict[str, WinchCommands]) -> dict[str, Any]:
        """A path's JSON object with its ``cables`` (empty lists where it has none) and, for
        a shot, its segments."""
        cab = cables.get(name)
        path, sc = self.paths[name], self.scenario
        return (
            path.to_dict()
            | path.shot_dict(sc.eps, sc.robot.drum_radius)
            | {"cables": cab.to_dict() if cab is not None else empty_cables_dict()}
        )

    def to_dict(self, case: Case | None = None) -> dict[str, Any]:
        """The JSON object of ``samen-viz plan --json``; its ``scenario`` block is the scenario
        file of ``case`` (:func:`~samen_viz.scenario_file.case_to_dict`, every key), or of
        this plan's scenario alone when no case is given (then it reads back with the default
        tracking settings).

        Raises:
            ValueError: for a case this plan is not a plan of (its block would lie).
        """
        sc = self.scenario
        cables = self.cables()
        if case is not None and plan_key(case.scenario) != plan_key(sc):
            raise ValueError("to_dict: the case's scenario is not the one this plan planned")
        out: dict[str, Any] = {
            "scenario": case_to_dict(case) if case is not None else scenario_to_dict(sc),
            "paths": {n: self._path_dict(n, cables) for n in self.paths if n != "optimal"},
        }
        opt = self.optimal
        if opt is not None:
            out["optimal"] = self._path_dict("optimal", cables)
            out["solver"] = {
                "status": opt.status,
                "iterations": opt.iterations,
                "solve_ms": opt.solve_ms,
                "attempts": [a.to_dict() for a in opt.attempts],
            }
        if self.theorem2 is not None:
            out["fit"] = self.theorem2.to_dict()
        if self.segment_checks:
            out["segment_fits"] = [
                c.to_dict() if c is not None else None for c in self.segment_checks
            ]
        return out


def plan_key(scenario: Scenario, *, classic: bool = False) -> tuple[Any, ...]:
    """What a plan of ``scenario`` depends on, as a cache key: the robot, start and goal —
    and a shot's inner points, each with whether it is passed — (all the classic paths depend
    on, ``classic``), and ε and the grid's nodes for the optimal one. Two scenarios with equal
    keys have the same plan; a move's key is the same as before shots existed."""
    key: tuple[Any, ...] = (
        scenario.robot,
        tuple(map(float, scenario.start)),
        tuple(map(float, scenario.goal)),
    )
    if scenario.via:  # a tuple of pairs, never a float: no move's key can equal it
        key = (*key, tuple((tuple(map(float, w.point)), bool(w.passes)) for w in scenario.via))
    return key if classic else (*key, float(scenario.eps), int(scenario.nodes))


@dataclass(frozen=True)
class ClassicPlan:
    """The brachistochrone and the straight line, timed. Their timing does not depend on ε,
    so a caller may keep them while ε changes (their J is recomputed per ε)."""

    start: tuple[float, float, float]
    """Where they start [m]."""
    goal: tuple[float, float, float]
    """Where they end [m]."""
    paths: dict[str, PathResult]
    """``"brachistochrone"`` and ``"linear"``."""
    key: tuple[Any, ...] = ()
    """``plan_key(scenario, classic=True)`` of the scenario they were timed for."""

    def fits(self, scenario: Scenario) -> bool:
        """Whether these are the classic paths of ``scenario`` (same robot, start and goal)."""
        return self.key == plan_key(scenario, classic=True)


def plan_shot_classic(scenario: Scenario, n_grid: int = DEFAULT_GRID) -> ClassicPlan:
    """A shot's brachistochrone and straight line through its points, each timed within the
    robot's bounds (:mod:`~samen_viz.planning.shot_classic`): a :class:`PathResult` of the
    whole (its ``shot`` the segments); for two points, the move's paths bit for bit."""
    points, passes, robot = scenario.points, scenario.passes, scenario.robot
    paths = {}
    for name, solve in (("brachistochrone", shot_brachistochrone), ("linear", shot_linear)):
        sp = solve(robot, points, passes, n_grid=n_grid)
        paths[name] = PathResult(
            name,
            sp.code,
            sp.reason,
            sp.bead_time,
            sp.time,
            None,
            sp.trajectory,
            max_force_error=sp.max_force_error,
            effort=sp.effort,
            shot=sp,
        )
    return ClassicPlan(
        tuple(scenario.start),  # type: ignore[arg-type]
        tuple(scenario.goal),  # type: ignore[arg-type]
        paths,
        plan_key(scenario, classic=True),
    )


@lru_cache(maxsize=8)
def get_planner(robot: RobotParams, nodes: int, cached_derivatives: bool = False) -> OptimalPlanner:
    """The optimal planner for a robot and grid, built once per process and reused (it keeps
    its last answer to warm-start the next; :func:`forget_warm_starts` drops them all).
    ``cached_derivatives``: its solvers use the compiled derivatives the private cache has
    (the app, which compiles them, asks for it), else CasADi's VM."""
    planner = OptimalPlanner(robot, nodes, cached_derivatives)
    _PLANNERS.append(planner)
    return planner


@lru_cache(maxsize=8)
def get_shot_planner(
    robot: RobotParams, n_points: int, nodes: int, cached_derivatives: bool = False
) -> ShotPlanner:
    """The planner of shots of ``n_points`` points for a robot and grid (``nodes`` per
    phase), built once per process and reused, as :func:`get_planner`; all numbers of points
    share their NLPs and remembered parts (:class:`~samen_viz.planning.shot.ShotPlanner`'s
    ``like``), so a point added keeps every part it does not touch."""
    first = _first_shot_planner(robot, nodes, cached_derivatives)
    if first.n_points == n_points:
        return first
    return ShotPlanner(robot, n_points, nodes, cached_derivatives, like=first)


@lru_cache(maxsize=8)
def _first_shot_planner(robot: RobotParams, nodes: int, cached_derivatives: bool) -> ShotPlanner:
    move = get_planner(robot, nodes, cached_derivatives)
    planner = ShotPlanner(robot, MAX_SHOT_POINTS, nodes, cached_derivatives, move=move)
    _PLANNERS.append(planner)
    return planner


_PLANNERS: list[OptimalPlanner | ShotPlanner] = []


def planners_built() -> int:
    """How many optimal planners this process has built (each is kept and reused)."""
    return len(_PLANNERS)


def forget_warm_starts() -> None:
    """Make every cached planner solve its next plan cold (tests start from the same state)."""
    for planner in _PLANNERS:
        planner.forget()


def plan_classic(scenario: Scenario, n_grid: int = DEFAULT_GRID) -> ClassicPlan:
    """Time the brachistochrone (Eqs. (2.3)–(2.19)) and the straight line of a (validated)
    scenario within the robot's bounds; J is left to :func:`plan_case` (it depends on ε).
    A shot's are timed through its points (:func:`plan_shot_classic`)."""
    if scenario.is_shot:
        return plan_shot_classic(scenario, n_grid)
    robot = scenario.robot
    cyc = solve_cycloid(scenario.start, scenario.goal, robot)
    if cyc.ok and cyc.path is not None:
        timed = retime(robot, cyc.path, n_grid=n_grid, name="brachistochrone")
        brachistochrone = PathResult(
            "brachistochrone",
            timed.code,
            timed.reason,
            cyc.bead_time,
            timed.time,
            None,
            timed.trajectory,
            cycloid=cyc,
            max_force_error=timed.max_force_error,
            effort=timed.effort,
        )
    else:
        brachistochrone = PathResult(
            "brachistochrone", cyc.code, cyc.reason, None, None, None, None, cycloid=cyc
        )
    timed = retime(robot, LinePath(scenario.start, scenario.goal), n_grid=n_grid, name="linear")
    linear = PathResult(
        "linear",
        timed.code,
        timed.reason,
        line_bead_time(scenario.start, scenario.goal),
        timed.time,
        None,
        timed.trajectory,
        max_force_error=timed.max_force_error,
        effort=timed.effort,
    )
    paths = {"brachistochrone": brachistochrone, "linear": linear}
    return ClassicPlan(
        tuple(scenario.start),  # type: ignore[arg-type]
        tuple(scenario.goal),  # type: ignore[arg-type]
        paths,
        plan_key(scenario, classic=True),
    )


def plan_case(
    case: Case,
    n_grid: int = DEFAULT_GRID,
    optimal: bool = True,
    planner: OptimalPlanner | ShotPlanner | None = None,
    warm: bool = False,
    classic: ClassicPlan | None = None,
    theorem2: bool = True,
    polish: bool = True,
    begun: PlanSearch | None = None,
) -> Plan:
    """Plan the three paths of a case and check Theorem 2.

    Args:
        case: the (validated) case; only its scenario matters here.
        n_grid: intervals of the timing grid of the classic paths.
        optimal: also solve the optimal-control problem (and the Theorem 2 check).
        planner: the optimal planner to use (default: one cached per robot and node count;
            for a shot, a :class:`~samen_viz.planning.shot.ShotPlanner` of its number of
            points, else one cached per robot, number of points and node count).
        warm: let the planner warm-start from its previous answer.
        classic: the classic paths of this start and goal, already timed (they are reused).
        theorem2: also fit the optimal path and compare it with the brachistochrone (the
            app leaves it for later, :class:`~samen_viz.app.engine.Engine`); it polishes
            the optimal path first.
        polish: give the optimal path its polished 1 ms motion (:func:`with_polish`; the app
            shows Table 1 before, its t_f and J are the same to 1e-11).
        begun: the optimal plan's warm solve, made already by ``planner.begin`` for this
            case (the app makes it while the classic paths are timed); it is finished here
            with the classic paths as seeds.

    Raises:
        SolverError: when the optimal planner finds no feasible answer and no seed exists.
    """
    sc = case.scenario
    if classic is None or not classic.fits(sc):
        classic = plan_classic(sc, n_grid)
    r_d = sc.robot.drum_radius
    paths = {
        name: replace(p, cost=p.time + sc.eps**2 * r_d**2 * p.effort)
        if p.trajectory is not None and p.time is not None and p.effort is not None
        else p
        for name, p in classic.paths.items()
    }
    if not optimal:
        return Plan(sc, paths)
    if sc.is_shot:
        return _plan_shot(sc, paths, planner, warm, theorem2)
    seeds = {n: p.trajectory for n, p in paths.items() if p.trajectory is not None}
    costs = {n: paths[n].cost for n in seeds}
    if begun is None:
        if not isinstance(planner, OptimalPlanner):
            planner = get_planner(sc.robot, sc.nodes)
        begun = planner.begin(sc.start, sc.goal, sc.eps, warm)
    elif not begun.made_for(sc.start, sc.goal, sc.eps):
        raise ValueError("plan_case: the begun plan is not one of this case's start, goal and ε")
    opt = begun.finish(seeds, costs)
    optimal_path = PathResult(
        "optimal", Code.OK, None, None, opt.time, opt.cost, opt.trajectory, optimal=opt
    )
    ordered = {name: {"optimal": optimal_path, **paths}[name] for name in PATH_NAMES}
    plan = Plan(sc, ordered)
    if theorem2:
        return with_theorem2(plan)
    return with_polish(plan) if polish else plan


def _plan_shot(
    sc: Scenario,
    paths: dict[str, PathResult],
    planner: OptimalPlanner | ShotPlanner | None,
    warm: bool,
    theorem2: bool,
) -> Plan:
    """A shot's optimal path from its classic paths as seeds (each timed through the points,
    at rest at the stops), ordered with them; its Theorem 2 checks per segment if asked."""
    shot_planner = (
        planner
        if isinstance(planner, ShotPlanner)
        else get_shot_planner(sc.robot, len(sc.points), sc.nodes)
    )
    seeds, costs = {}, {}
    for name, p in paths.items():
        if p.shot is not None and p.trajectory is not None and p.shot.arrivals is not None:
            seeds[name] = ShotSeed(p.trajectory, p.shot.arrivals)
            costs[name] = p.cost  # type: ignore[assignment]
    opt = shot_planner.plan(sc.points, sc.passes, sc.eps, seeds, warm=warm, seed_costs=costs)
    optimal_path = PathResult(
        "optimal", Code.OK, None, None, opt.time, opt.cost, opt.trajectory, optimal=opt
    )
    ordered = {name: {"optimal": optimal_path, **paths}[name] for name in PATH_NAMES}
    plan = Plan(sc, ordered)
    return with_theorem2(plan) if theorem2 else plan


def with_polish(plan: Plan) -> Plan:
    """The plan with the optimal path's polished 1 ms motion
    (:func:`~samen_viz.planning.optimal.polish_plan`): what its held tensions produce, every
    1 ms interval within the bounds. Unchanged when the polish was tried already or there is
    no optimal path."""
    path = plan.paths.get("optimal")
    if path is None or not isinstance(path.optimal, OptimalPlan) or path.optimal.polish_tried:
        return plan  # (a shot's phases are not polished: docs/limitations.md)
    opt = polish_plan(plan.scenario.robot, path.optimal)
    polished = replace(path, trajectory=opt.trajectory, cost=opt.cost, optimal=opt)
    return replace(plan, paths={**plan.paths, "optimal": polished})


@dataclass(frozen=True)
class NodeCheck:
    """The optimal J's discretisation error, estimated: the plan at N nodes and again at 2N
    (the error falls about fourfold per doubling, the tensions switching inside intervals:
    the N-node plan's own error is about 4/3 of the difference)."""

    nodes: int
    """N, the plan's nodes."""
    cost: float
    """J at N nodes, Eq. (2.20) [s]."""
    fine_nodes: int
    """The finer grid's nodes, 2N (at most ``MAX_NODES``)."""
    fine_cost: float
    """J at ``fine_nodes`` [s]."""

    @property
    def relative_error(self) -> float:
        """(J(N) − J(2N)) / J(2N): how much the N-node plan loses to its grid (≥ 0 when the
        finer solve found the same local optimum)."""
        return (self.cost - self.fine_cost) / self.fine_cost

    def to_dict(self) -> dict[str, Any]:
        """``discretisation`` of ``samen-viz plan --check-nodes --json``."""
        return {
            "nodes": self.nodes,
            "cost": self.cost,
            "fine_nodes": self.fine_nodes,
            "fine_cost": self.fine_cost,
            "relative_error": self.relative_error,
        }

    def summary(self) -> str:
        """One line for the text output."""
        return (
            f"discretisation: J = {self.cost:.9g} s at {self.nodes} nodes, "
            f"{self.fine_cost:.9g} s at {self.fine_nodes}: {self.relative_error:.2e} relative"
        )


def check_nodes(case: Case, plan: Plan | None = None) -> NodeCheck:
    """The plan's discretisation error: its optimal J and J solved again on twice the nodes
    (from the same seeds, cold).

    Args:
        case: the case planned.
        plan: its plan, when it has been made already (else it is made here).

    Raises:
        InvalidParameterError: for a case already at ``MAX_NODES`` (no finer grid), or a plan
            without an optimal path.
    """
    sc = case.scenario
    if sc.nodes >= MAX_NODES:
        raise InvalidParameterError(
            f"nodes = {sc.nodes} leaves no finer grid to check against (nodes ≤ {MAX_NODES})",
            param="nodes",
        )
    if plan is None:
        plan = plan_case(case, theorem2=False)
    if plan.optimal is None:
        raise InvalidParameterError("check_nodes needs a plan with its optimal path")
    fine_nodes = min(2 * sc.nodes, MAX_NODES)
    fine = plan_case(case.replace(scenario=sc.replace(nodes=fine_nodes)), theorem2=False)
    assert fine.optimal is not None
    return NodeCheck(sc.nodes, plan.optimal.cost, fine_nodes, fine.optimal.cost)


def with_theorem2(plan: Plan) -> Plan:
    """The plan with its Theorem 2 check: the optimal path's cycloid fit and its distance
    from the brachistochrone, on its polished motion (unchanged when it has one already, or
    no optimal path)."""
    if plan.theorem2 is not None or plan.segment_checks or plan.optimal is None:
        return plan
    if isinstance(plan.optimal, ShotPlan):
        return replace(plan, segment_checks=_segment_checks(plan))
    plan = with_polish(plan)
    opt = plan.optimal
    sc = plan.scenario
    check = check_theorem2(opt.trajectory, plan.cycloid, sc.start, sc.goal)
    return replace(plan, theorem2=check)


def _segment_checks(plan: Plan) -> tuple[Theorem2 | None, ...]:
    """Theorem 2 for each segment of a shot: the optimal motion between the segment's two
    points (from its arrival at the first, time from 0) against the segment's cycloid."""
    opt = plan.optimal
    assert isinstance(opt, ShotPlan)
    shot = plan.paths["brachistochrone"].shot
    checks: list[Theorem2 | None] = []
    for j, seg in enumerate(shot.segments if shot is not None else ()):
        cyc = seg.cycloid
        if cyc is None or not cyc.ok or cyc.r is None:  # no cycloid, or a vertical drop
            checks.append(None)
            continue
        part = opt.trajectory.between(opt.arrivals[j], opt.arrivals[j + 1], restart=True)
        checks.append(check_theorem2(part, cyc, seg.start, seg.goal))
    return tuple(checks)


__all__ = [
    "ClassicPlan",
    "NodeCheck",
    "PathResult",
    "Plan",
    "check_nodes",
    "forget_warm_starts",
    "get_planner",
    "get_shot_planner",
    "plan_case",
    "plan_classic",
    "plan_key",
    "plan_shot_classic",
    "planners_built",
    "with_polish",
    "with_theorem2",
]
