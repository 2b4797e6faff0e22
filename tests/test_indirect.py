"""The indirect route: Pontryagin's boundary value problem agrees with the direct planner."""

from __future__ import annotations

import json

import pytest

from samen_viz.cli import main
from samen_viz.config import preset
from samen_viz.errors import InvalidParameterError
from samen_viz.planning.indirect import solve_indirect
from samen_viz.study import plan_scenario


@pytest.mark.parametrize("eps", [0.02, 0.05, 0.3])
def test_indirect_agrees_with_direct(eps: float) -> None:
    """t_f within 1e-4, the path within 1 mm, H ≡ 0 along the solution, and no higher J.

    The direct plan uses 120 nodes here: at 60 its t_f is 1.7e-4 off at ε = 0.02 (it
    converges to the indirect value as the grid is refined).
    """
    sc = preset("paper").replace(eps=eps, nodes=120)
    direct = plan_scenario(sc).optimal
    res = solve_indirect(sc, direct)
    assert res.converged, res.message
    assert res.time_rel_diff < 1e-4
    assert res.max_path_diff < 1e-3
    assert res.hamiltonian_max < 1e-3
    assert res.cost <= direct.cost * (1 + 1e-5)


def test_eps_zero_is_refused() -> None:
    """Bang-bang tensions are not unique: the indirect method needs ε > 0."""
    sc = preset("paper").replace(eps=0.0)
    with pytest.raises(InvalidParameterError, match="needs eps > 0"):
        solve_indirect(sc, plan_scenario(sc).optimal)


def test_plan_indirect_json(capsys) -> None:
    """`plan --indirect --json` adds the documented keys."""
    assert main(["plan", "--indirect", "--json"]) == 0
    ind = json.loads(capsys.readouterr().out)["indirect"]
    for key in ("converged", "time_s", "cost", "max_path_diff_m", "time_rel_diff"):
        assert key in ind
    assert ind["converged"] is True and ind["time_rel_diff"] < 1e-4
