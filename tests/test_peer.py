"""The SLSQP peer solves the planner's own NLP: it lands near IPOPT's answer, feasibly."""

from __future__ import annotations

import pytest

from samen_viz.checks.peer import solve_with_slsqp
from samen_viz.config import preset
from samen_viz.planning.optimal import OptimalPlanner
from samen_viz.study.case import Case
from samen_viz.study.plan import plan_case


@pytest.mark.slow
def test_slsqp_reaches_the_ipopt_cost_on_a_coarse_grid() -> None:
    """At 10 nodes SLSQP ends feasible and within 2 % of IPOPT's J (never below it by more
    than the solvers' tolerances)."""
    sc = preset("paper").replace(nodes=10)
    seeds = {k: p.trajectory for k, p in plan_case(Case(sc), optimal=False).paths.items()}
    planner = OptimalPlanner(sc.robot, 10)
    ipopt = planner.ocp.solve(
        planner.bounds(sc.start, sc.goal), sc.eps, guess=planner.guess_from(seeds["linear"])
    )
    peer = solve_with_slsqp(planner, sc.start_world, sc.goal_world, sc.eps, seeds["linear"])
    assert ipopt.ok and peer.max_violation < 1e-5
    assert abs(peer.cost - ipopt.cost) / ipopt.cost < 0.02
    assert peer.cost >= ipopt.cost * (1 - 1e-6)
