"""The indirect route: Pontryagin's boundary value problem agrees with the direct planner."""

from __future__ import annotations

import json

import pytest

from samen_viz.checks.indirect import solve_indirect
from samen_viz.cli import main
from samen_viz.config import preset
from samen_viz.study.case import Case
from samen_viz.study.plan import plan_case


@pytest.mark.slow
@pytest.mark.parametrize("eps", [0.02, 0.05, 0.3])
def test_indirect_agrees_with_direct(eps: float) -> None:
    """t_f within 1e-4, the path within 1 mm, H ≡ 0 along the solution, and no higher J.

    The direct plan uses 120 nodes here: at 60 its t_f is 1.7e-4 off at ε = 0.02 (it
    converges to the indirect value as the grid is refined).
    """
    sc = preset("paper").replace(eps=eps, nodes=120)
    direct = plan_case(Case(sc)).optimal
    res = solve_indirect(sc, direct)
    assert res.ok, res.message
    assert res.time_rel_diff < 1e-4
    assert res.max_path_diff < 1e-3
    assert res.hamiltonian_max < 1e-3
    assert res.cost <= direct.cost * (1 + 1e-5)


def test_eps_zero_is_not_applicable() -> None:
    """Bang-bang tensions are not unique: at ε = 0 nothing is solved, and the reason says so."""
    sc = preset("paper").replace(eps=0.0, nodes=20)  # the check comes before any use of the plan
    res = solve_indirect(sc, plan_case(Case(sc)).optimal)
    assert not res.applicable and "needs ε > 0" in res.reason
    assert not res.ok and res.time is None and res.solve_ms == 0.0


def test_an_active_speed_bound_makes_it_not_applicable() -> None:
    """The level move rides 5 m/s: solved anyway, the tension-only conditions gave J = 0.47 at
    13 m/s against the true 0.887. It is reported as not applicable, naming the bound."""
    sc = preset("paper").replace(start=(3.0, 6.0, -1.0), goal=(7.0, 6.0, -1.0))
    res = solve_indirect(sc, plan_case(Case(sc)).optimal)
    assert not res.applicable and "speed bound" in res.reason and res.cost is None


def test_plan_indirect_json(capsys) -> None:
    """`plan --indirect --json` adds the documented keys."""
    assert main(["plan", "--indirect", "--json"]) == 0
    ind = json.loads(capsys.readouterr().out)["indirect"]
    for key in ("ok", "code", "reason", "message", "time_s", "cost", "max_path_diff_m"):
        assert key in ind
    assert ind["ok"] is True and ind["code"] == "ok" and ind["reason"] is None
    assert ind["time_rel_diff"] < 1e-4
