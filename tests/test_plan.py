"""Planning a case: the three paths in one shape, in order, and their JSON."""

from __future__ import annotations

import math

import pytest

from samen_viz.config import PATH_NAMES, Scenario
from samen_viz.study.case import Case
from samen_viz.study.plan import PathResult, plan_case, plan_classic


def test_paper_preset_plans_both_paths(scenario: Scenario) -> None:
    """Both paths are available; the cycloid beats the line as a bead, not as a robot."""
    plan = plan_case(Case(scenario))
    b, line = plan.paths["brachistochrone"], plan.paths["linear"]
    assert b.ok and line.ok
    assert b.bead_time < line.bead_time  # the brachistochrone property
    # the robot can pull sideways and down-brake: it beats the bead on both paths
    assert b.time < b.bead_time and line.time < line.bead_time
    assert b.trajectory.duration == b.time


def test_goal_above_start_keeps_the_line(scenario: Scenario) -> None:
    """No brachistochrone upwards, but the line still plans, with no bead time."""
    plan = plan_case(Case(scenario.replace(goal=(5.0, 6.5, -0.03))))
    b, line = plan.paths["brachistochrone"], plan.paths["linear"]
    assert not b.ok and "above the start" in b.reason
    assert line.ok and line.bead_time is None and line.time > 0


def test_vertical_drop_plans_with_infinite_radius(scenario: Scenario) -> None:
    """Straight below: r is reported as None, θ_end = 0, bead time √(2h/g)."""
    plan = plan_case(Case(scenario.replace(goal=(5.0, 6.0, -1.05))))
    b = plan.paths["brachistochrone"]
    assert b.ok and b.cycloid.r is None and b.cycloid.theta_end == 0.0
    assert b.bead_time == pytest.approx(math.sqrt(2.0 / 9.81))
    assert b.time == pytest.approx(plan.paths["linear"].time, rel=1e-12)


def test_every_path_has_one_shape_in_one_order(scenario: Scenario) -> None:
    """optimal, brachistochrone, linear — each a PathResult whose time is its trajectory's
    duration; the optimal path's cost is J of its exported arrays at the case's ε, a classic
    path's J of its timed motion itself (its effort integrated over the timing's segments),
    which the held 1 ms samples average down a little (convexity)."""
    from samen_viz.planning.optimal import trajectory_cost

    plan = plan_case(Case(scenario))
    assert tuple(plan.paths) == PATH_NAMES
    eps, r_d = scenario.eps, scenario.robot.drum_radius
    for name, p in plan.paths.items():
        assert isinstance(p, PathResult) and p.name == name and p.ok
        assert p.time == pytest.approx(p.trajectory.duration, rel=1e-12)
        sampled = trajectory_cost(p.trajectory, eps, r_d)
        if name == "optimal":
            assert p.cost == sampled
        else:
            assert p.cost == p.time + eps**2 * r_d**2 * p.effort
            assert sampled <= p.cost <= sampled * (1 + 0.02)
    assert plan.optimal is plan.paths["optimal"].optimal and plan.paths["optimal"].bead_time is None


def test_classic_paths_are_reused_across_eps_with_their_cost_redone(scenario: Scenario) -> None:
    """The timed classic paths do not depend on ε: handed back in, they are not re-timed, and
    their J is that of the new ε."""
    first = plan_case(Case(scenario), optimal=False)
    classic = plan_classic(scenario)
    again = plan_case(Case(scenario.replace(eps=0.2)), optimal=False, classic=classic)
    line0, line1 = first.paths["linear"], again.paths["linear"]
    assert line1.trajectory is classic.paths["linear"].trajectory
    assert line1.cost > line0.cost  # the effort term grows with ε


def test_the_json_keeps_its_keys(scenario: Scenario) -> None:
    """paths.<classic>, optimal, solver and fit, as `plan --json` has always printed them."""
    d = plan_case(Case(scenario)).to_dict()
    assert set(d) == {"scenario", "paths", "optimal", "solver", "fit"}
    assert set(d["paths"]) == {"brachistochrone", "linear"}
    assert {"robot_time_s", "bead_time_s", "r_m", "theta_end_rad", "max_force_error_N"} <= set(
        d["paths"]["brachistochrone"]
    )
    assert {"time_s", "cost", "nlp_cost", "start_used", "t_s", "p_m"} <= set(d["optimal"])


def test_the_plan_key_follows_what_a_plan_depends_on(scenario: Scenario) -> None:
    """plan_key changes with the robot, start, goal, ε and nodes, and only the first three
    move the classic key; classic paths of another robot are not reused."""
    from dataclasses import replace as dc_replace

    from samen_viz.study.plan import plan_classic, plan_key

    base, classic = plan_key(scenario), plan_key(scenario, classic=True)
    assert plan_key(scenario.replace(eps=scenario.eps + 0.01)) != base
    assert plan_key(scenario.replace(nodes=scenario.nodes + 1)) != base
    assert plan_key(scenario.replace(eps=scenario.eps + 0.01), classic=True) == classic
    moved = scenario.replace(goal=(6.0, 6.0, -1.0))
    assert plan_key(moved) != base and plan_key(moved, classic=True) != classic
    heavier = scenario.replace(robot=dc_replace(scenario.robot, mass=2.5))
    assert plan_key(heavier, classic=True) != classic
    timed = plan_classic(scenario)
    assert timed.fits(scenario) and not timed.fits(heavier) and not timed.fits(moved)


def test_the_plan_key_of_a_shot_holds_its_points(scenario: Scenario) -> None:
    """A move's key is today's (robot, start, goal[, ε, nodes]); a shot's adds its inner
    points with their passes: another point, or a pass made a stop, is another plan."""
    from samen_viz.study.plan import plan_key

    sc = scenario
    today = (sc.robot, tuple(map(float, sc.start)), tuple(map(float, sc.goal)))
    assert plan_key(sc, classic=True) == today
    assert plan_key(sc) == (*today, float(sc.eps), int(sc.nodes))
    mid = (5.1, 5.9, -0.3)
    shot = sc.with_points([sc.start, mid, sc.goal], [False, True, False])
    keys = {
        plan_key(s, classic=c)
        for s in (sc, shot, sc.with_points([sc.start, mid, sc.goal]))
        for c in (True, False)
    }
    assert len(keys) == 6
    assert plan_key(shot, classic=True) == (*today, (((5.1, 5.9, -0.3), True),))


def test_check_nodes_agrees_with_an_independent_finer_solve() -> None:
    from samen_viz.config import preset as _preset
    from samen_viz.planning.optimal import OptimalPlanner
    from samen_viz.study.plan import check_nodes, plan_classic

    sc = _preset().replace(eps=0.1, nodes=30)
    case = Case(sc)
    est = check_nodes(case)
    assert (est.nodes, est.fine_nodes) == (30, 60)
    classic = plan_classic(sc)
    seeds = {n: p.trajectory for n, p in classic.paths.items() if p.trajectory is not None}
    fine = OptimalPlanner(sc.robot, 60).plan(sc.start, sc.goal, sc.eps, seeds, warm=False)
    assert est.fine_cost == pytest.approx(fine.cost, rel=1e-7)
    assert est.relative_error == pytest.approx((est.cost - fine.cost) / fine.cost, rel=1e-3)
    assert 1e-5 < est.relative_error < 1e-3  # 2.0e-4 measured: the 30-node grid's loss
    assert est.to_dict()["relative_error"] == est.relative_error


def test_check_nodes_refuses_the_finest_grid() -> None:
    from samen_viz.config import MAX_NODES
    from samen_viz.config import preset as _preset
    from samen_viz.errors import InvalidParameterError
    from samen_viz.study.plan import check_nodes

    with pytest.raises(InvalidParameterError, match=f"nodes = {MAX_NODES}") as err:
        check_nodes(Case(_preset().replace(nodes=MAX_NODES)))
    assert err.value.param == "nodes"
