"""The optimal-control planner: feasibility by re-simulation, never worse than the timed
paths, the ε trend, warm = cold, and its errors."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from replay import replay

from samen_viz.config import Scenario, preset
from samen_viz.errors import InvalidParameterError, SolverError
from samen_viz.planning.optimal import OptimalPlanner, trajectory_cost
from samen_viz.robot import bound_excess
from samen_viz.study.case import Case
from samen_viz.study.plan import get_planner, plan_case
from samen_viz.trajectory import Trajectory

SC = preset("paper")
ROBOT = SC.robot


def _seeds(sc: Scenario) -> dict[str, Trajectory]:
    plan = plan_case(Case(sc), optimal=False)
    return {k: p.trajectory for k, p in plan.paths.items() if p.trajectory is not None}


@pytest.fixture(scope="module")
def planner() -> OptimalPlanner:
    return get_planner(ROBOT, 60)


@pytest.fixture(scope="module")
def seeds() -> dict[str, Trajectory]:
    return _seeds(SC)


@pytest.mark.parametrize("eps", [0.0, 0.05])
def test_resimulated_with_own_tensions_reaches_goal_at_rest(planner, seeds, eps) -> None:
    """Integrating (2.1) with the plan's held 1 ms tensions follows it to rest at the goal,
    and every tension and velocity stays within its bound — bang-bang (ε = 0) included."""
    res = planner.plan(SC.start, SC.goal, eps, seeds, warm=False)
    traj = res.trajectory
    p, v = replay(ROBOT, traj)
    assert np.max(np.linalg.norm(p - traj.p, axis=1)) < 1e-4
    assert np.linalg.norm(p[-1] - np.array(SC.goal)) < 1e-4
    assert np.linalg.norm(v[-1]) < 1e-3
    assert traj.tensions.min() >= ROBOT.tension_min
    assert traj.tensions.max() <= ROBOT.tension_max
    assert np.abs(traj.v).max() <= ROBOT.v_max * (1 + 1e-9)


@pytest.mark.parametrize("eps", [0.0, 0.05, 0.2])
def test_cost_never_above_the_best_timed_path(planner, seeds, eps: float) -> None:
    """J(optimal) ≤ J of the timed line and of the timed brachistochrone, and the J reported
    is that of the arrays handed out: t_f + ε² Σ Δt Σ (r_d T)² over the held 1 ms samples."""
    res = planner.plan(SC.start, SC.goal, eps, seeds, warm=False)
    best = min(trajectory_cost(t, eps, ROBOT.drum_radius) for t in seeds.values())
    tr = res.trajectory
    from_arrays = tr.t[-1] + eps**2 * float(
        np.sum(np.diff(tr.t)[:, None] * (ROBOT.drum_radius * tr.tensions[:-1]) ** 2)
    )
    assert res.cost == pytest.approx(from_arrays, rel=1e-12)
    assert res.cost <= best + 1e-12
    assert res.cost <= res.nlp_cost + 1e-12  # averaged tensions cost no more (convexity)
    assert res.cost == pytest.approx(res.nlp_cost, rel=1e-3)


@pytest.mark.parametrize(
    "start, goal, eps, nodes",
    [
        ((3.59, 10.57, -2.35), (6.32, 4.28, -0.59), 0.0, 28),  # rode z = +2.7 mm before
        ((9.35, 0.53, -1.88), (1.03, 7.54, -2.81), 0.01, 20),  # reached 5.111 m/s before
        ((3.0, 6.0, -1.0), (7.0, 6.0, -1.0), 0.05, 60),  # the level move: speed bound active
    ],
)
def test_every_exported_sample_keeps_speed_box_and_tension_bounds(start, goal, eps, nodes):
    """Not only the nodes: the 1 ms samples between them stay within |v_i| ≤ v_max, the box
    and the tension bounds (to 1e-9 relative), and the speed bound is reached."""
    sc = SC.replace(start=start, goal=goal, eps=eps, nodes=nodes)
    res = get_planner(ROBOT, nodes).plan(start, goal, eps, _seeds(sc), warm=False)
    excess = bound_excess(ROBOT, res.trajectory)
    assert max(excess.values()) <= 1e-9, excess
    assert excess["speed"] > -1e-3 or res.start_used.startswith("seed:")


def test_a_coarse_grid_that_cannot_beat_the_seed_returns_the_seed(seeds) -> None:
    """With 12 intervals the held tensions are too coarse to beat the timed line at ε = 0:
    the planner says so and returns the seed instead of a worse answer."""
    coarse = OptimalPlanner(ROBOT, 12)
    res = coarse.plan(SC.start, SC.goal, 0.0, seeds, warm=False)
    line_time = seeds["linear"].duration
    assert all(a.cost > line_time for a in res.attempts)
    assert res.start_used == "seed:linear" and res.cost == pytest.approx(line_time)
    assert res.trajectory is seeds["linear"]


@pytest.mark.slow
def test_final_time_grows_with_eps_towards_the_least_effort_motion(planner, seeds) -> None:
    """t_f increases with ε and settles at large ε on a smooth, low-tension motion, where
    ε = 0 is bang-bang: tensions jumping across their whole range."""
    eps_values = [0.0, 0.05, 0.2, 2.0, 20.0]
    plans = [planner.plan(SC.start, SC.goal, e, seeds, warm=False) for e in eps_values]
    t_f = np.array([p.time for p in plans])
    assert np.all(np.diff(t_f) > 0.0)
    assert (t_f[-1] - t_f[-2]) / t_f[-1] < 1e-3  # converged: the least-effort motion
    np.testing.assert_allclose(plans[-1].node_p, plans[-2].node_p, atol=2e-3)
    span = ROBOT.tension_max - ROBOT.tension_min
    T = plans[-1].node_tensions
    assert T.max() < 0.1 * ROBOT.tension_max  # low effort
    assert np.abs(np.diff(T, axis=0)).max() < 0.01 * span  # smooth: no jumps
    T0 = plans[0].node_tensions
    assert T0.max() == pytest.approx(ROBOT.tension_max, rel=1e-4)  # bang-bang at ε = 0
    assert np.abs(np.diff(T0, axis=0)).max() > 0.5 * span


def test_warm_replan_matches_a_cold_solve(seeds) -> None:
    """After a 2 cm goal move, the warm re-plan lands where a cold solve does."""
    p = OptimalPlanner(ROBOT, 60)
    p.plan(SC.start, SC.goal, SC.eps, seeds, warm=False)
    moved = SC.replace(goal=(5.22, 5.79, -0.56))
    moved_seeds = _seeds(moved)
    warm = p.plan(moved.start, moved.goal, moved.eps, moved_seeds, warm=True)
    assert warm.start_used == "warm"
    p.forget()
    cold = p.plan(moved.start, moved.goal, moved.eps, moved_seeds, warm=True)
    assert cold.start_used != "warm"
    assert warm.cost == pytest.approx(cold.cost, rel=1e-6)
    assert warm.time == pytest.approx(cold.time, rel=1e-4)
    np.testing.assert_allclose(warm.node_p, cold.node_p, atol=2e-4)


def test_no_start_at_all_is_a_solver_error() -> None:
    """Without seeds or a previous answer there is nothing to solve from: SolverError."""
    with pytest.raises(SolverError, match="no feasible answer"):
        OptimalPlanner(ROBOT, 20).plan(SC.start, SC.goal, 0.05, {}, warm=False)


@pytest.mark.parametrize("eps", [-0.01, float("nan")])
def test_bad_eps_is_a_typed_error(planner, seeds, eps: float) -> None:
    """ε < 0 or non-finite is rejected before any solve."""
    with pytest.raises(InvalidParameterError, match=r"eps must be (from 0 to 100|a finite number)"):
        planner.plan(SC.start, SC.goal, eps, seeds)


@pytest.mark.parametrize("nodes", [5, 9, 10.5, 1001])
def test_bad_node_count_is_a_typed_error(nodes) -> None:
    """Fewer than 10 nodes (or not an integer) is rejected."""
    with pytest.raises(InvalidParameterError, match="nodes must be"):
        OptimalPlanner(ROBOT, nodes)


def test_eps_zero_escapes_the_straight_line_trap(planner) -> None:
    """A sideways-and-down move where IPOPT at ε = 0, started from the timed line, stalls at
    almost twice the line's own time: the planner must still find the fast motion."""
    sc = SC.replace(start=(2.12, 6.27, -1.87), goal=(4.93, 6.53, -2.24), eps=0.0)
    seeds = _seeds(sc)
    res = planner.plan(sc.start, sc.goal, 0.0, seeds, warm=False)
    assert res.cost < 0.9 * seeds["linear"].duration
    assert res.start_used != "seed:linear"


@pytest.mark.slow
def test_compiled_derivatives_give_the_vm_s_warm_plans(seeds, tmp_path, monkeypatch) -> None:
    """With its Jacobian and Hessian compiled (a private cache of the test's own), a planner
    re-plans warm exactly as one that evaluates them in CasADi's VM: the same iterations, J
    and nodes; a second planner then loads them from the cache instead of compiling."""
    from samen_viz import native

    if not native.compiler_available():
        pytest.skip("no C compiler")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    vm, compiled = OptimalPlanner(ROBOT, 10), OptimalPlanner(ROBOT, 10)
    built = compiled.compile_derivatives(("-O0",))
    assert {b.source for b in built.values()} == {"compiled"} and compiled.native_derivatives
    assert not vm.native_derivatives
    for planner in (vm, compiled):
        planner.plan(SC.start, SC.goal, 0.05, seeds, warm=False)
    for eps in (0.06, 0.08, 0.1):
        a = vm.plan(SC.start, SC.goal, eps, seeds, warm=True)
        b = compiled.plan(SC.start, SC.goal, eps, seeds, warm=True)
        assert a.start_used == b.start_used == "warm"
        assert a.iterations == b.iterations
        assert b.cost == pytest.approx(a.cost, rel=1e-12)
        assert np.allclose(b.trajectory.p, a.trajectory.p, rtol=0, atol=1e-12)
    again = OptimalPlanner(ROBOT, 10).compile_derivatives(("-O0",))
    assert {b.source for b in again.values()} == {"cache"}


@pytest.mark.slow
def test_a_planner_built_on_cached_derivatives_plans_as_the_vm(seeds, tmp_path, monkeypatch):
    """Once a planner's derivatives are compiled, a planner built with
    ``cached_derivatives`` loads them instead of deriving them and solves the cold plan as the
    VM does (iterations, J, nodes); on an empty cache it builds as usual."""
    from samen_viz import native

    if not native.compiler_available():
        pytest.skip("no C compiler")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    empty = OptimalPlanner(ROBOT, 10, cached_derivatives=True)
    assert not empty.native_derivatives
    assert {b.source for b in empty.compile_derivatives().values()} == {"compiled"}
    loaded, vm = OptimalPlanner(ROBOT, 10, cached_derivatives=True), OptimalPlanner(ROBOT, 10)
    assert loaded.native_derivatives and not vm.native_derivatives
    a = vm.plan(SC.start, SC.goal, 0.05, seeds, warm=False)
    b = loaded.plan(SC.start, SC.goal, 0.05, seeds, warm=False)
    assert a.iterations == b.iterations and b.cost == pytest.approx(a.cost, rel=1e-12)
    assert np.allclose(b.trajectory.p, a.trajectory.p, rtol=0, atol=1e-12)
    assert {b.source for b in loaded.compile_derivatives().values()} == {"cache"}


def test_one_cold_solve_is_the_plans_first_attempt_from_that_seed(seeds) -> None:
    """`solve_from` a seed is the solve `plan` tries first from it: the same status,
    iterations and J (the bench times one; the SLSQP peer starts where it starts)."""
    planner = OptimalPlanner(ROBOT, 10)
    sc = SC.replace(nodes=10)
    plan = planner.plan(sc.start, sc.goal, sc.eps, {"linear": seeds["linear"]}, warm=False)
    first = plan.attempts[0]
    sol = planner.solve_from(sc.start, sc.goal, sc.eps, seeds["linear"])
    assert first.start == "linear"
    assert (sol.status, sol.iterations) == (first.status, first.iterations)
    assert sol.cost == pytest.approx(first.cost, rel=1e-12)
    with pytest.raises(InvalidParameterError, match="eps"):
        planner.solve_from(sc.start, sc.goal, -1.0, seeds["linear"])


def test_stadium_plan_resimulates_to_rest_at_the_goal() -> None:
    """Towers of different heights (the stadium preset): the optimal plan replayed with its
    own held tensions follows it to rest at the goal, within the paper preset's tolerances."""
    sc = preset("stadium")
    robot = sc.robot
    traj = plan_case(Case(sc), theorem2=False).paths["optimal"].trajectory
    p, v = replay(robot, traj)
    assert np.max(np.linalg.norm(p - traj.p, axis=1)) < 1e-4
    assert np.linalg.norm(p[-1] - np.array(sc.goal)) < 1e-4
    assert np.linalg.norm(v[-1]) < 1e-3
    assert max(bound_excess(robot, traj).values()) <= 1e-9


_IPOPT_WARM_BEFORE = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.tol": 1e-8,
    "ipopt.max_iter": 200,
    "print_time": False,
    "ipopt.warm_start_init_point": "yes",
    "ipopt.mu_init": 1e-8,
    "ipopt.mu_strategy": "monotone",
    "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_bound_frac": 1e-9,
    "ipopt.warm_start_slack_bound_push": 1e-9,
    "ipopt.warm_start_slack_bound_frac": 1e-9,
    "ipopt.warm_start_mult_bound_push": 1e-9,
}
"""The warm-start options the planner used before its secant predictor (main 3ff8f68)."""


def _spy_secants(planner: OptimalPlanner, monkeypatch) -> list[bool]:
    """Record, for every solve the planner makes, whether it was secant-predicted."""
    used: list[bool] = []
    solve = planner.ocp.solve

    def spy(*args, **kwargs):
        used.append(kwargs.get("secant") is not None)
        return solve(*args, **kwargs)

    monkeypatch.setattr(planner.ocp, "solve", spy)
    return used


@pytest.mark.parametrize(
    "eps, steps",
    [
        (0.05, [("goal", 0.01 * k) for k in range(1, 5)]),  # a goal dragged 1 cm at a time
        (0.0, [("goal", 0.01 * k) for k in range(1, 5)]),  # bang-bang
        (0.05, [("eps", 0.01 * k) for k in range(1, 5)]),  # the ε slider stepped
    ],
)
def test_secant_replans_match_ipopt_from_the_previous_answer(eps, steps, monkeypatch) -> None:
    """Along a straight drag the warm re-plans after the first are secant-predicted; each
    one's J is, to 1e-6, that of IPOPT as the planner ran it before (tolerance 1e-8, barrier
    from 1e-8, default scaling and fixed variables) re-solving the moved problem from the
    previous answer, and every exported sample keeps its bounds. (A cold solve from the
    previous answer is no reference at ε = 0: its barrier starts at 0.1 and it ends 1e-6
    higher.)"""
    p = OptimalPlanner(ROBOT, 60)
    reference = ca.nlpsol("reference", "ipopt", p.ocp._nlp, _IPOPT_WARM_BEFORE)
    prev = p.plan(SC.start, SC.goal, eps, _seeds(SC), warm=False)
    used = _spy_secants(p, monkeypatch)
    for k, (what, delta) in enumerate(steps):
        if what == "goal":
            sc = SC.replace(goal=(SC.goal[0] + delta, *SC.goal[1:]), eps=eps)
        else:
            sc = SC.replace(eps=eps + delta)
        res = p.plan(sc.start, sc.goal, sc.eps, _seeds(sc), warm=True)
        assert res.start_used == "warm" and len(res.attempts) == 1
        assert used[-1] == (k > 0)
        b = p.bounds(sc.start, sc.goal)
        w0, lam_x, lam_g = prev.solution.raw
        ref = reference(
            x0=w0, lam_x0=lam_x, lam_g0=lam_g, p=sc.eps, lbx=b.lbx, ubx=b.ubx, lbg=b.lbg, ubg=b.ubg
        )
        assert reference.stats()["success"], reference.stats()["return_status"]
        assert res.nlp_cost == pytest.approx(float(ref["f"]), rel=1e-6)
        assert max(bound_excess(ROBOT, res.trajectory).values()) <= 1e-9
        prev = res


def test_a_failed_secant_start_falls_back_to_the_plain_warm_start(seeds, monkeypatch) -> None:
    """When the secant-predicted solve fails, the planner says so in its attempts and
    re-solves from the previous answer itself: the plan is that warm solve's."""
    from samen_viz.planning import transcription

    p = OptimalPlanner(ROBOT, 30)
    prev = p.plan(SC.start, SC.goal, SC.eps, seeds, warm=False).solution
    solve = p.ocp.solve

    def failing_secant(*args, **kwargs):
        if kwargs.get("secant") is not None:
            return transcription._failed(p.ocp, "made to fail", 0.0)
        return solve(*args, **kwargs)

    monkeypatch.setattr(p.ocp, "solve", failing_secant)
    for k in (1, 2, 3):
        sc = SC.replace(goal=(SC.goal[0] + 0.01 * k, *SC.goal[1:]))
        res = p.plan(sc.start, sc.goal, sc.eps, _seeds(sc), warm=True)
        plain = solve(p.bounds(sc.start, sc.goal), sc.eps, warm=prev)
        assert res.start_used == "warm"
        starts = [(a.start, a.status) for a in res.attempts]
        first = [] if k == 1 else [("warm, secant predictor", "made to fail")]
        assert starts == [*first, ("warm", plain.status)]
        assert res.nlp_cost == pytest.approx(plain.cost, rel=1e-12)
        prev = res.solution


def test_a_begun_plan_finishes_as_plan_does_and_only_for_its_own_case(seeds) -> None:
    """``begin`` (the warm solve, no seeds) then ``finish`` (the seeds) is ``plan``: the
    same start used and the same J; ``plan_case`` refuses a begun plan of another goal."""
    sc = preset("paper")
    one, two = OptimalPlanner(sc.robot, 30), OptimalPlanner(sc.robot, 30)
    for p in (one, two):
        p.plan(sc.start, sc.goal, sc.eps, seeds, warm=False)
    goal = (sc.goal[0] + 0.01, *sc.goal[1:])
    whole = one.plan(sc.start, goal, sc.eps, seeds)
    begun = two.begin(sc.start, goal, sc.eps)
    assert begun.made_for(sc.start, goal, sc.eps) and not begun.made_for(sc.start, sc.goal, 0.05)
    parts = begun.finish(seeds)
    assert parts.start_used == whole.start_used == "warm"
    assert parts.cost == whole.cost and parts.iterations == whole.iterations
    case = Case(sc.replace(nodes=30))
    with pytest.raises(ValueError, match="not one of this case"):
        plan_case(case, begun=two.begin(sc.start, goal, sc.eps), theorem2=False)
