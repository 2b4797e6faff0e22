"""The optimal shot: two points are the move bit for bit, stops are the moves one by one,
passing saves time, the points are hit, every sample within its bounds, warm = cold."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from replay import replay

from samen_viz.config import preset
from samen_viz.errors import InvalidParameterError
from samen_viz.planning import transcription
from samen_viz.planning.multiphase import MultiPhaseOCP
from samen_viz.planning.optimal import OptimalPlanner, trajectory_cost
from samen_viz.planning.paths import LinePath
from samen_viz.planning.retime import retime
from samen_viz.planning.shot import (
    MultiPhasePlanner,
    ShotPlan,
    ShotPlanner,
    ShotSeed,
    concatenate,
)
from samen_viz.planning.transcription import PointMassOCP
from samen_viz.robot import BOUND_TOL, bound_excess
from samen_viz.trajectory import Trajectory

SC = preset("paper")
ROBOT = SC.robot
EPS = 0.05
NODES = 30
SHOT = np.array([(2.0, 2.0, -0.5), (5.0, 6.0, -1.5), (8.0, 10.0, -0.8)])
"""Across the frame and back up."""
LINE = np.array([(2.0, 6.0, -0.5), (5.0, 6.0, -1.5), (8.0, 6.0, -2.5)])
"""Down and across on one straight line: the middle point is its neighbours' midpoint."""


def _line(a: np.ndarray, b: np.ndarray) -> Trajectory:
    res = retime(ROBOT, LinePath(tuple(a), tuple(b)), name="linear")
    assert res.ok and res.trajectory is not None
    return res.trajectory


def _seed(points: np.ndarray) -> ShotSeed:
    """The straight lines between the points, each timed rest to rest, joined."""
    return concatenate([_line(a, b) for a, b in itertools.pairwise(points)])


@pytest.fixture(scope="module")
def three() -> ShotPlanner:
    return ShotPlanner(ROBOT, 3, NODES)


@pytest.fixture(scope="module")
def line_plans(three: ShotPlanner) -> dict[str, ShotPlan]:
    """The straight shot planned cold, stopping and passing at its middle point."""
    seeds = {"linear": _seed(LINE)}
    return {
        "stop": three.plan(LINE, [False, False, False], EPS, seeds, warm=False),
        "pass": three.plan(LINE, [False, True, False], EPS, seeds, warm=False),
    }


def test_two_points_are_the_move_bit_for_bit() -> None:
    """A shot of two points is OptimalPlanner's plan of the move, cold and then warm after a
    goal moved 1 cm: the same J, times and samples, to the bit."""
    start, goal = np.array(SC.start), np.array(SC.goal)
    shot, move = ShotPlanner(ROBOT, 2, 20), OptimalPlanner(ROBOT, 20)
    for g in (goal, np.add(goal, (0.01, 0.0, 0.0))):
        seed = _line(start, g)
        a = shot.plan([start, g], [False, False], EPS, {"linear": concatenate([seed])})
        b = move.plan(start, g, EPS, {"linear": seed})
        assert a.start_used == b.start_used
        assert (a.cost, a.time, a.phase_times, a.phase_costs) == (
            b.cost,
            b.time,
            (b.time,),
            (b.cost,),
        )
        for key in ("t", "p", "v", "a", "tensions"):
            assert np.array_equal(getattr(a.trajectory, key), getattr(b.trajectory, key))
    assert a.start_used == "warm"


def test_stopping_everywhere_is_the_moves_one_by_one(three: ShotPlanner) -> None:
    """A shot that stops at every point costs what its moves cost planned one by one from
    rest to rest at the same nodes, and each phase takes that move's time."""
    plan = three.plan(SHOT, [False] * 3, EPS, {"linear": _seed(SHOT)}, warm=False)
    move = OptimalPlanner(ROBOT, NODES)
    moves = [
        move.plan(a, b, EPS, {"linear": _line(a, b)}, warm=False)
        for a, b in itertools.pairwise(SHOT)
    ]
    assert plan.start_used == "linear"
    assert plan.cost == pytest.approx(sum(m.cost for m in moves), rel=1e-6)
    for j, m in enumerate(moves):
        assert plan.phase_times[j] == pytest.approx(m.time, rel=1e-6)
        assert plan.phase_costs[j] == pytest.approx(m.cost, rel=1e-6)
        assert plan.arrivals[j + 1] - plan.arrivals[j] == pytest.approx(m.time, rel=1e-6)


def test_passing_carries_speed_through_the_point(line_plans) -> None:
    """Passing the middle point of a straight shot is faster than stopping there (and no
    dearer): it flies through it, where the stopping shot is at rest."""
    stop, fly = line_plans["stop"], line_plans["pass"]
    assert fly.cost <= stop.cost
    assert fly.time < stop.time - 0.05
    middle = [np.searchsorted(p.trajectory.t, p.arrivals[1]) for p in (stop, fly)]
    assert np.linalg.norm(stop.trajectory.v[middle[0]]) == 0.0
    assert np.linalg.norm(fly.trajectory.v[middle[1]]) > 1.0


def test_a_pass_on_the_line_is_hit(line_plans) -> None:
    """The exported motion goes through the pass (not only its node): the sample at its
    arrival is the point, the motion's closest approach is within 1 mm, and the samples
    around it are a step of the speed bound away; so are the ends."""
    plan = line_plans["pass"]
    tr = plan.trajectory
    closest = np.min(np.linalg.norm(tr.p - LINE[1], axis=1))
    assert closest < 1e-3
    at = np.searchsorted(tr.t, plan.arrivals)
    assert np.array_equal(tr.t[at], plan.arrivals)
    assert np.array_equal(tr.p[at], LINE)
    step = np.linalg.norm(tr.p[at[1] + np.array([-1, 1])] - LINE[1], axis=1)
    assert np.all(step <= np.sqrt(3) * ROBOT.v_max * 1e-3 * (1 + 1e-9))


@pytest.mark.parametrize("kind", ["stop", "pass"])
def test_every_sample_in_bounds_and_replayed_to_rest(line_plans, kind) -> None:
    """Every exported 1 ms sample is within the speed, box and tension bounds, and replaying
    the held tensions follows the motion through the middle point (at rest there when the
    shot stops) to rest at the goal, within a move's tolerances."""
    plan = line_plans[kind]
    traj = plan.trajectory
    assert max(bound_excess(ROBOT, traj).values()) <= BOUND_TOL
    p, v = replay(ROBOT, traj)
    assert np.max(np.linalg.norm(p - traj.p, axis=1)) < 1e-4
    middle = np.searchsorted(traj.t, plan.arrivals[1])
    assert np.linalg.norm(p[middle] - LINE[1]) < 1e-4
    if kind == "stop":
        assert np.linalg.norm(v[middle]) < 1e-3
    assert np.linalg.norm(p[-1] - LINE[-1]) < 1e-4
    assert np.linalg.norm(v[-1]) < 1e-3


def test_phase_costs_sum_to_the_shot_s_j(line_plans) -> None:
    """Each phase's J_j is its time plus its effort; they sum to J of the exported samples."""
    for plan in line_plans.values():
        assert plan.cost == trajectory_cost(plan.trajectory, EPS, ROBOT.drum_radius)
        assert sum(plan.phase_costs) == pytest.approx(plan.cost, rel=1e-12)
        assert sum(plan.phase_times) == pytest.approx(plan.time, rel=1e-12)
        assert plan.cost <= plan.nlp_cost + 1e-12


def _multiphase(planner: ShotPlanner) -> MultiPhasePlanner:
    return next(p for p in planner.planners if isinstance(p, MultiPhasePlanner))


def test_a_warm_replan_after_a_point_moved_matches_a_cold_solve(monkeypatch) -> None:
    """A stop between a run of passes and a move, dragged 1 cm at a time: both parts re-plan
    warm (the run's secant-predicted after the first) and land where a cold solve of the
    same shot does."""
    planner = ShotPlanner(ROBOT, 4, 20)
    points = np.array([(2.0, 2.0, -0.5), (4.0, 5.0, -1.2), (6.0, 8.0, -1.5), (8.0, 10.0, -0.8)])
    passes = [False, True, False, False]
    planner.plan(points, passes, EPS, {"linear": _seed(points)}, warm=False)
    run = _multiphase(planner)
    secant: list[bool] = []
    solve = run.ocp.solve

    def spy(*args, **kwargs):
        secant.append(kwargs.get("secant") is not None)
        return solve(*args, **kwargs)

    monkeypatch.setattr(run.ocp, "solve", spy)
    moved = points.copy()
    for _ in range(3):
        moved[2, 0] += 0.01
        seeds = {"linear": _seed(moved)}
        warm = planner.plan(moved, passes, EPS, seeds, warm=True)
        assert warm.start_used == "warm"
        assert [a.start for a in warm.attempts] == ["points 0–2: warm", "points 2–3: warm"]
    assert secant == [False, True, True]
    planner.forget()
    cold = planner.plan(moved, passes, EPS, seeds, warm=True)
    assert "warm" not in {a.start.partition(": ")[2] for a in cold.attempts}
    assert warm.cost == pytest.approx(cold.cost, rel=1e-6)
    np.testing.assert_allclose(warm.phase_times, cold.phase_times, rtol=1e-4)


def test_editing_one_point_re_plans_only_its_parts() -> None:
    """Moving a pass re-plans the part it is in and keeps the other's answer as it was:
    no attempt for it, the same samples up to the stop between them (whose sample holds the
    next part's first tension)."""
    planner = ShotPlanner(ROBOT, 5, 20)
    points = np.array(
        [(2.0, 2.0, -0.5), (3.0, 4.0, -1.0), (4.0, 6.0, -1.2), (6.0, 8.0, -1.5), (8.0, 10.0, -0.8)]
    )
    passes = [False, True, False, True, False]
    first = planner.plan(points, passes, EPS, {"linear": _seed(points)}, warm=False)
    moved = points.copy()
    moved[3, 1] += 0.05
    again = planner.plan(moved, passes, EPS, {"linear": _seed(moved)})
    assert {a.start.partition(":")[0] for a in again.attempts} == {"points 2–4"}
    kept = slice(0, np.searchsorted(first.trajectory.t, first.arrivals[2]) + 1)
    for key in ("t", "p", "v", "tensions"):
        a, b = getattr(again.trajectory, key)[kept], getattr(first.trajectory, key)[kept]
        assert np.array_equal(a, b) if key != "tensions" else np.array_equal(a[:-1], b[:-1])
    assert again.phase_times[:2] == first.phase_times[:2]
    assert again.phase_times[2:] != first.phase_times[2:]


def test_the_shot_s_nlp_stopping_everywhere_has_the_moves_optimum() -> None:
    """The one multi-phase NLP over the whole shot, every point a stop (the planner solves
    such a shot move by move): solved cold from the straight lines, its J is the moves'
    summed, and started from the moves' own solutions and multipliers it is at its optimum
    in a step or two, J unchanged."""
    whole = MultiPhasePlanner(ROBOT, 3, NODES)
    stops = [False] * 3
    joint = whole.plan(SHOT, stops, EPS, {"linear": _seed(SHOT)}, warm=False)
    move = OptimalPlanner(ROBOT, NODES)
    moves = [
        move.plan(a, b, EPS, {"linear": _line(a, b)}, warm=False)
        for a, b in itertools.pairwise(SHOT)
    ]
    assert joint.start_used == "linear"
    assert joint.cost == pytest.approx(sum(m.cost for m in moves), rel=1e-6)
    bounds = whole.bounds(SHOT, stops)
    sol = whole.ocp.solve_from_rest(bounds, EPS, [m.solution for m in moves], stops)
    assert sol.ok and sol.iterations <= 2
    assert sol.cost == pytest.approx(sum(m.nlp_cost for m in moves), rel=1e-6)
    w0, _, _ = whole.ocp.rest_start([m.solution for m in moves], stops)
    f, g = (np.asarray(x).ravel() for x in whole.ocp._nlp_fn(w0, EPS))
    assert float(f[0]) == pytest.approx(sum(m.nlp_cost for m in moves), rel=1e-12)
    assert np.all(g >= bounds.lbg - 1e-9) and np.all(g <= bounds.ubg + 1e-9)


def test_a_run_of_passes_starts_from_the_stops_answer() -> None:
    """Four points down a line, both inner ones passes: the run's solve starts from the
    answer stopping at both (its moves planned first, their solves listed), converges in
    few iterations, and beats it by far."""
    points = np.array([(5.0 + 0.1 * i, 6.0 - 0.1 * i, -0.1 - 0.3 * i) for i in range(4)])
    planner = ShotPlanner(ROBOT, 4, 20)
    stop = planner.plan(points, [False] * 4, EPS, {"linear": _seed(points)}, warm=False)
    fly = planner.plan(points, [False, True, True, False], EPS, {"linear": _seed(points)})
    assert fly.start_used == "stops" and fly.iterations < 40
    assert [a.start for a in fly.attempts][-1] == "stops"
    assert all(a.start.startswith("the stops' move") for a in fly.attempts[:-1])
    assert fly.cost < 0.8 * stop.cost and fly.time < stop.time


def test_no_solve_beats_the_seed_then_the_seed_is_the_plan(monkeypatch) -> None:
    """When every solve fails the plan is the seed itself, its phases where it reaches the
    points."""

    def fail(ocp, *a, **k):
        return transcription._failed(ocp, "made to fail", 0.0)

    for cls, name in (
        (PointMassOCP, "solve"),
        (MultiPhaseOCP, "solve"),
        (MultiPhaseOCP, "solve_from_rest"),
    ):
        monkeypatch.setattr(cls, name, fail)
    planner = ShotPlanner(ROBOT, 3, 10)
    seed = _seed(SHOT)
    plan = planner.plan(SHOT, [False, True, False], EPS, {"linear": seed}, warm=False)
    assert plan.start_used == "seed:linear"
    for key in ("t", "p", "v", "tensions"):
        assert np.array_equal(getattr(plan.trajectory, key), getattr(seed.trajectory, key))
    assert plan.arrivals == seed.arrivals
    assert plan.cost == trajectory_cost(seed.trajectory, EPS, ROBOT.drum_radius)
    assert sum(plan.phase_costs) == pytest.approx(plan.cost, rel=1e-12)


def test_concatenate_joins_at_one_sample_and_adds_the_j() -> None:
    """Joined motions reach each point at a sample, and J is the sum of the parts'; a motion
    that does not start where the last one ended is refused."""
    parts = [_line(a, b) for a, b in itertools.pairwise(SHOT)]
    seed = concatenate(parts)
    assert seed.arrivals == (0.0, parts[0].duration, parts[0].duration + parts[1].duration)
    np.testing.assert_allclose(seed.trajectory.p[seed.indices], SHOT, rtol=0, atol=1e-12)
    joined = trajectory_cost(seed.trajectory, EPS, ROBOT.drum_radius)
    each = sum(trajectory_cost(p, EPS, ROBOT.drum_radius) for p in parts)
    assert joined == pytest.approx(each, rel=1e-12)
    with pytest.raises(InvalidParameterError, match="must start where"):
        concatenate(parts[::-1])


@pytest.mark.parametrize(
    "points, passes, match",
    [
        (SHOT, [True, False, False], "stops at its first and last"),
        (SHOT, [False, False, True], "stops at its first and last"),
        (SHOT[:2], [False, False], "shots have 3 points"),
        (SHOT, [False, False], "passes must have shape"),
    ],
)
def test_a_malformed_shot_is_refused(three, points, passes, match) -> None:
    """A pass at an end, or points and passes of another length, are typed errors."""
    with pytest.raises(InvalidParameterError, match=match):
        three.plan(points, passes, EPS, {})


def test_a_seed_that_does_not_stop_at_a_stop_is_refused(three, line_plans) -> None:
    """A seed must be feasible for the shot: one that flies through a stop is refused."""
    fly = line_plans["pass"]
    seed = ShotSeed(fly.trajectory, fly.arrivals)
    with pytest.raises(InvalidParameterError, match="at rest"):
        three.plan(LINE, [False] * 3, EPS, {"flying": seed})


@pytest.mark.slow
def test_compiled_derivatives_give_the_vm_s_warm_plans(tmp_path, monkeypatch) -> None:
    """The shot's NLP compiles and caches its Jacobian and Hessian as a move's does: a warm
    re-plan with them is the VM's (iterations, J), and another planner finds them in the
    cache."""
    from samen_viz import native

    if not native.compiler_available():
        pytest.skip("no C compiler")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    vm, compiled = ShotPlanner(ROBOT, 3, 10), ShotPlanner(ROBOT, 3, 10)
    built = compiled.compile_derivatives(("-O0",))
    assert {b.source for b in built.values()} == {"compiled"} and compiled.native_derivatives
    seeds = {"linear": _seed(SHOT)}
    for planner in (vm, compiled):
        planner.plan(SHOT, [False, True, False], EPS, seeds, warm=False)
    a = vm.plan(SHOT, [False, True, False], 0.06, seeds, warm=True)
    b = compiled.plan(SHOT, [False, True, False], 0.06, seeds, warm=True)
    assert a.start_used == b.start_used == "warm" and a.iterations == b.iterations
    assert b.cost == pytest.approx(a.cost, rel=1e-12)
    again = ShotPlanner(ROBOT, 3, 10).compile_derivatives(("-O0",))
    assert {b.source for b in again.values()} == {"cache"}
