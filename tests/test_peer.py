"""The SLSQP peer solves the planner's own NLP, and its result says honestly how SLSQP ended.

How close SLSQP comes to IPOPT is scipy's business: `samen-viz bench --peer` measures it.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import OptimizeResult

import samen_viz.checks.peer as peer_module
from samen_viz.checks.peer import PeerNLP, solve_with_slsqp
from samen_viz.config import preset
from samen_viz.planning.optimal import FEAS_TOL, OptimalPlanner
from samen_viz.planning.transcription import OCPGuess
from samen_viz.study.case import Case
from samen_viz.study.plan import plan_case

NODES = 10
SC = preset("paper").replace(nodes=NODES)


@pytest.fixture(scope="module")
def setup():
    """The 10-node planner, its NLP, the timed straight line and IPOPT's solution from it."""
    seed = plan_case(Case(SC), optimal=False).paths["linear"].trajectory
    planner = OptimalPlanner(SC.robot, NODES)
    ipopt = planner.solve_from(SC.start, SC.goal, SC.eps, seed)
    assert ipopt.success
    return planner, PeerNLP.of(planner, SC.start, SC.goal, SC.eps), seed, ipopt


def test_at_ipopts_solution_the_peer_sees_the_planners_objective_and_constraints(setup) -> None:
    """At IPOPT's answer the peer's J is the one IPOPT reported and its constraint violation
    the planner's, to round-off; and its J is Eq. (2.20) on the grid,
    t_f + ε² (t_f/N) Σ_k r_d² ‖T_k‖², of the answer's own time and tensions."""
    planner, nlp, _, ipopt = setup
    w = ipopt.raw[0]
    assert nlp.objective(w) == pytest.approx(ipopt.cost, rel=1e-12)
    g = nlp.constraints(w)
    g_violation = float(np.max(np.maximum(nlp.lbg - g, g - nlp.ubg)))
    assert g_violation == pytest.approx(ipopt.max_violation, rel=1e-9, abs=1e-15)
    # the answer re-packed from its fields (tensions put back within their bounds)
    packed = planner.decision_vector(OCPGuess(ipopt.t_f, ipopt.p, ipopt.v, ipopt.u))
    r_d = SC.robot.drum_radius
    effort = (ipopt.t_f / NODES) * np.sum((r_d * ipopt.u) ** 2)
    assert nlp.objective(packed) == pytest.approx(ipopt.t_f + SC.eps**2 * effort, rel=1e-12)


def test_the_peers_derivatives_are_those_of_its_functions(setup) -> None:
    """Central finite differences along random directions match the peer's gradient and
    constraint Jacobian (at a point off the solution, from the straight line)."""
    planner, nlp, seed, _ = setup
    rng = np.random.default_rng(7)
    w0 = np.clip(planner.decision_vector(planner.guess_from(seed)), nlp.lbx, nlp.ubx)
    w = w0 + 1e-3 * (1.0 + np.abs(w0)) * rng.standard_normal(w0.size)
    grad, jac = nlp.gradient(w), nlp.jacobian(w)
    assert grad.shape == w.shape and jac.shape == (nlp.lbg.size, w.size)
    h = 1e-6
    for _ in range(5):
        d = (1.0 + np.abs(w)) * rng.standard_normal(w.size)
        fd_f = (nlp.objective(w + h * d) - nlp.objective(w - h * d)) / (2 * h)
        fd_g = (nlp.constraints(w + h * d) - nlp.constraints(w - h * d)) / (2 * h)
        assert fd_f == pytest.approx(grad @ d, rel=1e-6)
        np.testing.assert_allclose(fd_g, jac @ d, rtol=1e-5, atol=1e-6 * np.max(np.abs(fd_g)))


@pytest.fixture
def slsqp_results(monkeypatch) -> list[OptimizeResult]:
    """Every result scipy's SLSQP hands back to the peer, as scipy made it."""
    seen: list[OptimizeResult] = []
    real = peer_module.minimize

    def minimize(*args, **kwargs):
        seen.append(real(*args, **kwargs))
        return seen[-1]

    monkeypatch.setattr(peer_module, "minimize", minimize)
    return seen


def test_when_slsqp_does_not_converge_the_peer_says_so_in_its_words(setup, slsqp_results) -> None:
    """Two iterations from the straight line: SLSQP reports failure, and so does the peer,
    with SLSQP's own message, iteration count and the violation of its answer."""
    planner, nlp, seed, _ = setup
    res = solve_with_slsqp(planner, SC.start, SC.goal, SC.eps, seed, max_iter=2)
    (scipy_res,) = slsqp_results
    assert not scipy_res.success
    assert not res.success and res.message == str(scipy_res.message)
    assert res.iterations == scipy_res.nit
    assert res.max_violation == nlp.violation(scipy_res.x)
    assert res.cost == nlp.objective(scipy_res.x)


def test_a_peer_success_is_feasible_to_its_tolerance(setup, slsqp_results) -> None:
    """From IPOPT's own answer, the peer succeeds exactly when SLSQP says it converged and
    its answer violates no constraint by more than the planner's tolerance."""
    planner, _, _, _ = setup
    optimal = plan_case(Case(SC)).optimal.trajectory
    res = solve_with_slsqp(planner, SC.start, SC.goal, SC.eps, optimal)
    (scipy_res,) = slsqp_results
    assert res.tolerance == FEAS_TOL
    assert res.success == (bool(scipy_res.success) and res.max_violation <= res.tolerance)
    assert not res.success or res.max_violation <= res.tolerance
    if scipy_res.success:
        assert res.message.startswith(str(scipy_res.message))


def test_a_claimed_success_at_an_infeasible_point_is_not_accepted(setup, monkeypatch) -> None:
    """When SLSQP claims success at a point that violates the constraints (a forged result),
    the peer reports failure, keeps SLSQP's message and says why; at IPOPT's feasible answer
    the same claim is accepted."""
    planner, nlp, seed, ipopt = setup
    infeasible = np.clip(planner.decision_vector(planner.guess_from(seed)), nlp.lbx, nlp.ubx)
    for x, accepted in ((infeasible, False), (ipopt.raw[0], True)):
        claim = OptimizeResult(x=x, success=True, message="Optimization terminated", nit=3)
        monkeypatch.setattr(peer_module, "minimize", lambda *a, claim=claim, **k: claim)
        res = solve_with_slsqp(planner, SC.start, SC.goal, SC.eps, seed)
        assert res.success is accepted
        assert res.message.startswith("Optimization terminated")
        assert ("not accepted" in res.message) is not accepted
        assert res.max_violation == nlp.violation(x)


def test_the_peer_comparison_stops_at_its_time_cap_and_says_so(setup) -> None:
    """SLSQP on the planner's NLP stops at the cap, reports it, and has moved its progress
    line (one call an iteration)."""
    planner, _, seed, _ = setup
    seen: list[int] = []
    res = solve_with_slsqp(
        planner,
        SC.start,
        SC.goal,
        SC.eps,
        seed,
        time_cap_s=0.0,
        on_iteration=lambda k, s: seen.append(k),
    )
    assert seen == [1] and res.iterations <= 2
    assert res.message == "stopped at the 0 s cap" and not res.success
