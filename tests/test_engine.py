"""The app's engine without viser: what each change recomputes, and what it reuses."""

from __future__ import annotations

import numpy as np
import pytest

from samen_viz.app.engine import REMEMBER, Engine
from samen_viz.app.worker import Superseded
from samen_viz.config import preset
from samen_viz.control import PID
from samen_viz.study.case import Case


def test_each_change_recomputes_only_what_it_moves() -> None:
    """First: everything. ε: the optimal plan and tracking, the timed classic paths kept.
    Gains: tracking alone, the plan kept. Goal: everything again."""
    engine, case = Engine(), Case()
    first = engine.compute(case)
    assert set(first.compute_ms) == {"classic", "optimal", "polish", "theorem2", "track"}
    assert first.generation == 1
    eps = engine.compute(case.replace(scenario=case.scenario.replace(eps=0.1)))
    assert set(eps.compute_ms) == {"optimal", "polish", "theorem2", "track"}
    assert eps.plan.paths["linear"].trajectory is first.plan.paths["linear"].trajectory
    assert eps.plan.paths["optimal"].time > first.plan.paths["optimal"].time
    gains = engine.compute(eps.case.replace(pid=PID(kp=3000.0)))
    assert set(gains.compute_ms) == {"track"} and gains.plan is eps.plan
    moved = engine.compute(
        gains.case.replace(scenario=gains.case.scenario.replace(goal=(5.3, 5.8, -0.55)))
    )
    assert set(moved.compute_ms) == {"classic", "optimal", "polish", "theorem2", "track"}
    assert moved.generation == 4


def test_going_back_to_a_recent_case_reuses_its_results() -> None:
    """Another robot's case and back (a switch in the Robot tab and back): the first case's
    classic paths, plan and tracking come back as they were, nothing recomputed; a case
    pushed out by :data:`REMEMBER` newer ones is computed again."""
    engine, case = Engine(), Case()
    first = engine.compute(case)
    other = engine.compute(Case(preset("lab")))
    assert set(other.compute_ms) == {"classic", "optimal", "polish", "theorem2", "track"}
    back = engine.compute(case)
    assert back.compute_ms == {} and back.generation == 3
    assert back.plan is first.plan and back.track is first.track
    goal = case.scenario.goal
    for i in range(REMEMBER):  # gains only would keep the plan: move the goal
        moved = case.scenario.replace(goal=(goal[0] + 0.01 * (i + 1), *goal[1:]))
        engine.compute(case.replace(scenario=moved))
    again = engine.compute(case)
    assert set(again.compute_ms) == {"classic", "optimal", "polish", "theorem2", "track"}
    assert again.plan.optimal.time == pytest.approx(first.plan.optimal.time, rel=1e-6)


def test_a_snapshot_knows_its_race() -> None:
    """Its trajectories are the plan's; one lap is the longest plus the settle time."""
    snap = Engine().compute(Case())
    longest = max(t.duration for t in snap.trajectories.values())
    assert snap.duration == longest + snap.case.sim.settle
    assert snap.run("optimal", "smc") is snap.track.run("optimal", "smc")


def test_the_plan_is_handed_on_before_the_checks_and_a_superseded_case_is_not_finished(
    paper_plan,
) -> None:
    """``on_plan`` gets the plan (Table 1's numbers, no Theorem 2 yet) before the slow
    stages; a superseded computation stops there, and the next call finishes from the kept
    plan. The staged answer is the one-stage ``plan_case`` answer."""
    engine, case = Engine(), Case()
    seen = []
    with pytest.raises(Superseded):
        engine.compute(
            case, on_plan=lambda c, p, ms: seen.append((c, p, ms)), superseded=lambda: True
        )
    ((c, plan, ms),) = seen
    assert c is case and plan.theorem2 is None and set(ms) == {"classic", "optimal"}
    assert plan.optimal.time == pytest.approx(paper_plan.optimal.time, rel=1e-6)
    snap = engine.compute(case.replace(pid=PID(kp=3000.0)))  # a newer request: gains only
    # the plan was kept, its 1 ms motion polished and its checks done
    assert set(snap.compute_ms) == {"polish", "theorem2", "track"}
    kept, polished = plan.paths["optimal"], snap.plan.paths["optimal"]
    assert kept.optimal.solution is polished.optimal.solution  # the same solve
    assert not kept.optimal.polished and polished.optimal.polished
    # Table 1 went out right: t_f is the solve's, J the same to 1e-11
    assert polished.time == kept.time and polished.cost == pytest.approx(kept.cost, rel=1e-11)
    assert polished.trajectory.p == pytest.approx(paper_plan.optimal.trajectory.p, abs=1e-9)
    fit, ref = snap.plan.theorem2.fit, paper_plan.theorem2.fit
    assert fit.r == pytest.approx(ref.r, rel=1e-6) and fit.max == pytest.approx(ref.max, rel=1e-5)
    d, d_ref = snap.plan.theorem2.comparison.distance, paper_plan.theorem2.comparison.distance
    assert np.allclose(d, d_ref, atol=1e-6)


def test_a_motion_the_polish_cannot_mend_is_tried_once(monkeypatch) -> None:
    """When the polish finds no polished motion, the plan keeps the Hermite motion (its t_f
    and J as planned) and a later change that keeps the plan (gains) does not try again."""
    import samen_viz.planning.optimal as optimal
    from samen_viz.planning.polish import PolishError

    calls = []

    def failing(*args, **kwargs):
        calls.append(args)
        raise PolishError("no motion within the bounds near the planner's")

    monkeypatch.setattr(optimal, "polish", failing)
    engine, case = Engine(), Case()
    first = engine.compute(case)
    opt = first.plan.optimal
    assert len(calls) == 1 and opt.polish_tried and not opt.polished
    assert first.plan.paths["optimal"].trajectory is opt.trajectory
    again = engine.compute(case.replace(pid=PID(kp=3000.0)))
    assert len(calls) == 1 and set(again.compute_ms) == {"track"}


def test_a_goal_change_times_the_classic_paths_beside_the_warm_solve() -> None:
    """A new goal: the classic paths, timed on the engine's second thread while the optimal
    path re-solves warm, are those ``plan_classic`` gives (to the bit), and the warm plan
    is the one a cold solve of the same case finds (J to 1e-6)."""
    from samen_viz.study.plan import plan_case, plan_classic

    engine, case = Engine(), Case()
    engine.compute(case)
    moved = case.replace(scenario=case.scenario.replace(goal=(6.01, 5.8, -0.55)))
    snap = engine.compute(moved)
    assert {"classic", "optimal"} <= set(snap.compute_ms)
    alone = plan_classic(moved.scenario)
    for name, path in alone.paths.items():
        got = snap.plan.paths[name]
        assert got.time == path.time and got.effort == path.effort
        assert np.array_equal(got.trajectory.p, path.trajectory.p)
    assert snap.plan.optimal.start_used == "warm"
    cold = plan_case(moved, theorem2=False)
    assert snap.plan.optimal.cost == pytest.approx(cold.optimal.cost, rel=1e-6)


def test_a_failure_beside_the_warm_solve_is_the_changes_error(monkeypatch) -> None:
    """The classic paths' error, raised on the second thread, is the compute's error; the
    engine keeps its last good results (the same goal then plans as if nothing happened)."""
    import samen_viz.app.engine as engine_module
    from samen_viz.errors import SamenVizError

    engine, case = Engine(), Case()
    first = engine.compute(case)
    real = engine_module.plan_classic

    def failing(scenario):
        raise SamenVizError("no classic paths today")

    monkeypatch.setattr(engine_module, "plan_classic", failing)
    moved = case.replace(scenario=case.scenario.replace(goal=(6.01, 5.8, -0.55)))
    with pytest.raises(SamenVizError, match="no classic paths today"):
        engine.compute(moved)
    assert engine.compute(case).plan is first.plan
    monkeypatch.setattr(engine_module, "plan_classic", real)
    assert engine.compute(moved).plan.paths["linear"].ok


def _shot(case: Case, via_point=(5.1, 5.9, -0.3), passes: bool = True) -> Case:
    from samen_viz.config import Waypoint

    return case.replace(scenario=case.scenario.replace(via=(Waypoint(via_point, passes),)))


def test_a_shot_is_planned_whole_and_checked_segment_by_segment() -> None:
    """A shot's snapshot: the optimal path is the shot planner's (a ShotPlan through every
    point, its J no worse than the classic shots'), each segment has its Theorem 2 check,
    nothing is polished, and the six runs track the whole shot."""
    from samen_viz.planning.shot import ShotPlan

    engine, case = Engine(), _shot(Case())
    snap = engine.compute(case)
    assert set(snap.compute_ms) == {"classic", "optimal", "theorem2", "track"}
    opt = snap.plan.optimal
    assert isinstance(opt, ShotPlan) and len(opt.arrivals) == 3
    traj = snap.plan.paths["optimal"].trajectory
    idx = np.searchsorted(traj.t, opt.arrivals)
    np.testing.assert_allclose(traj.p[idx], case.scenario.points_world, atol=1e-9)
    for name in ("brachistochrone", "linear"):
        classic = snap.plan.paths[name]
        assert classic.ok and classic.shot is not None
        assert opt.cost <= classic.cost
    assert len(snap.plan.segment_checks) == 2 and all(snap.plan.segment_checks)
    assert len(snap.track.results) == 6
    longest = max(t.duration for t in snap.trajectories.values())
    assert snap.duration == longest + snap.case.sim.settle
    again = engine.compute(case.replace(pid=PID(kp=3000.0)))  # gains: the plan kept
    assert set(again.compute_ms) == {"track"} and again.plan is snap.plan


def test_moving_an_inner_point_re_plans_warm_to_a_cold_plans_j() -> None:
    """Point 2 moved 1 cm: the classic paths are timed again and the optimal shot re-solves
    warm from the last answer, to the J a cold plan of the same shot finds (1e-6)."""
    from samen_viz.study.plan import forget_warm_starts, plan_case

    engine = Engine()
    engine.compute(_shot(Case()))
    moved = _shot(Case(), (5.11, 5.9, -0.3))
    snap = engine.compute(moved)
    assert {"classic", "optimal"} <= set(snap.compute_ms)
    assert snap.plan.optimal.start_used == "warm"
    forget_warm_starts()
    cold = plan_case(moved, theorem2=False)
    assert cold.optimal.start_used != "warm"
    assert snap.plan.optimal.cost == pytest.approx(cold.optimal.cost, rel=1e-6)


def test_the_goal_added_as_a_pass_starts_from_the_stops_answer() -> None:
    """The Shot list's "add" (the goal made a pass, a new goal beyond): the run of passes
    starts from its two moves' answers and wins from there, at the J that cold solves from
    the classic paths alone find (1e-6)."""
    from samen_viz.planning.shot import MultiPhasePlanner, ShotSeed

    engine, case = Engine(), Case()
    engine.compute(case)
    shot = case.replace(
        scenario=case.scenario.with_points(
            [case.scenario.start, case.scenario.goal, (5.4, 5.6, -1.05)], [False, True, False]
        )
    )
    snap = engine.compute(shot)
    assert snap.plan.optimal.start_used == "stops"
    sc = shot.scenario
    seeds = {
        name: ShotSeed(p.trajectory, p.shot.arrivals)
        for name, p in snap.plan.paths.items()
        if name != "optimal" and p.trajectory is not None
    }
    alone = MultiPhasePlanner(sc.robot, 3, sc.nodes).plan(sc.points, sc.passes, sc.eps, seeds)
    assert alone.start_used in seeds
    assert snap.plan.optimal.cost == pytest.approx(alone.cost, rel=1e-6)
