"""The point-mass transcription: exact where it must be, converging where it cannot be."""

from __future__ import annotations

import json
import math
import os

import casadi as ca
import numpy as np
import pytest

from samen_viz.bench.core import seeds_of
from samen_viz.config import GRAVITY, preset
from samen_viz.errors import InvalidParameterError
from samen_viz.planning import solve_cycloid
from samen_viz.planning.optimal import OptimalPlanner
from samen_viz.planning.transcription import OCPGuess, PointMassOCP

G = np.array([0.0, 0.0, -GRAVITY])


def _line_guess(start: np.ndarray, goal: np.ndarray, t_f: float, n: int, n_u: int) -> OCPGuess:
    s = np.linspace(0.0, 1.0, n + 1)
    return OCPGuess(
        t_f=t_f,
        p=start + np.outer(s, goal - start),
        v=np.outer(np.full(n + 1, 1.0 / t_f), goal - start),
        u=np.zeros((n, n_u)),
    )


def test_bang_bang_double_integrator_is_exact() -> None:
    """Rest to rest over D with |u| ≤ a: t* = 2 √(D/a); held controls switch at a node."""
    n, D, a_max = 20, 1.5, 2.0
    # full 3-D control (a control-free axis would make the defects redundant)
    ocp = PointMassOCP(accel=lambda p, u: u, n_u=3, nodes=n)
    start, goal = np.zeros(3), np.array([D, 0.0, 0.0])
    bounds = ocp.bounds(start, goal, [-5] * 3, [5] * 3, 10.0, [-a_max, -1, -1], [a_max, 1, 1])
    # a deliberately slow, smooth guess: v = 1.5 D/t_f · 4 s(1−s)
    t_f0 = 3.0
    s = np.linspace(0.0, 1.0, n + 1)
    p = np.outer(D * (3 * s**2 - 2 * s**3), [1.0, 0.0, 0.0])
    v = np.outer(D / t_f0 * 6 * s * (1 - s), [1.0, 0.0, 0.0])
    guess = OCPGuess(t_f=t_f0, p=p, v=v, u=np.zeros((n, 3)))
    sol = ocp.solve(bounds, 0.0, guess=guess)
    assert sol.ok, sol.status
    # exact up to the interior-point tolerance (IPOPT tol 1e-8 on the KKT conditions)
    assert sol.t_f == pytest.approx(2.0 * math.sqrt(D / a_max), rel=1e-7)
    np.testing.assert_allclose(sol.u[: n // 2, 0], a_max, rtol=1e-6)
    np.testing.assert_allclose(sol.u[n // 2 :, 0], -a_max, rtol=1e-6)


def _bead_time(n: int, start: np.ndarray, goal: np.ndarray) -> float:
    """Bead on a frictionless wire: p̈ = g + u with u ⟂ v (the wire does no work)."""
    ocp = PointMassOCP(
        accel=lambda p, u: ca.DM(G) + u,
        n_u=3,
        nodes=n,
        path_equalities=lambda p_mid, v_mid, u: ca.dot(u, v_mid),
    )
    bounds = ocp.bounds(
        start, goal, [-10] * 3, [10] * 3, 100.0, [-1e3] * 3, [1e3] * 3, goal_velocity_free=True
    )
    sol = ocp.solve(bounds, 0.0, guess=_line_guess(start, goal, 0.4, n, 3))
    assert sol.ok
    return sol.t_f


def test_bead_on_a_wire_converges_to_the_cycloid_time() -> None:
    """The planner's machinery on the bead problem: second order, and Richardson-extrapolated
    to the cycloid's √(r/g) θ_end within 1e-7."""
    start, goal = np.array([5.0, 6.0, -0.05]), np.array([5.2, 5.8, -0.55])
    exact = solve_cycloid(start, goal).bead_time
    t60, t120, t240 = (_bead_time(n, start, goal) for n in (60, 120, 240))
    assert t240 == pytest.approx(exact, rel=5e-6)
    assert 3.5 < (t60 - t120) / (t120 - t240) < 4.5  # second order
    assert (4 * t240 - t120) / 3 == pytest.approx(exact, rel=1e-7)


def test_solve_needs_a_start_point() -> None:
    """Neither a guess nor a warm start is a typed error; so is a grid of one interval."""
    ocp = PointMassOCP(accel=lambda p, u: u, n_u=3, nodes=4)
    b = ocp.bounds(np.zeros(3), np.ones(3), [-5] * 3, [5] * 3, 10.0, [-1] * 3, [1] * 3)
    with pytest.raises(InvalidParameterError, match="needs a guess"):
        ocp.solve(b, 0.0)
    with pytest.raises(InvalidParameterError, match="nodes must be at least 2, got 1"):
        PointMassOCP(accel=lambda p, u: u, n_u=3, nodes=1)


def test_secant_predicted_warm_solves_keep_the_bang_bang_time() -> None:
    """The double integrator's goal dragged 1 cm at a time: warm solves started by the secant
    predictor (from the last two answers) land on t* = 2 √(D/a) as a plain warm start does,
    in no more iterations; a step outside (0, 2] is a typed error."""
    n, a_max = 20, 2.0
    ocp = PointMassOCP(accel=lambda p, u: u, n_u=3, nodes=n)

    def bounds(d: float):
        goal = np.array([d, 0.0, 0.0])
        return ocp.bounds(
            np.zeros(3), goal, [-5] * 3, [5] * 3, 10.0, [-a_max, -1, -1], [a_max, 1, 1]
        )

    d0 = 1.5
    t0 = 2.0 * math.sqrt(d0 / a_max)
    s = np.linspace(0.0, 1.0, n + 1)
    guess = OCPGuess(
        t_f=1.5 * t0,
        p=np.outer(d0 * (3 * s**2 - 2 * s**3), [1.0, 0.0, 0.0]),
        v=np.outer(d0 / (1.5 * t0) * 6 * s * (1 - s), [1.0, 0.0, 0.0]),
        u=np.zeros((n, 3)),
    )
    before = ocp.solve(bounds(d0), 0.0, guess=guess)
    last = ocp.solve(bounds(d0 + 0.01), 0.0, warm=before)
    assert before.ok and last.ok
    for k in range(2, 6):
        d = d0 + 0.01 * k
        predicted = ocp.solve(bounds(d), 0.0, warm=last, secant=(before, 1.0))
        plain = ocp.solve(bounds(d), 0.0, warm=last)
        assert predicted.ok and plain.ok, (predicted.status, plain.status)
        exact = 2.0 * math.sqrt(d / a_max)
        assert predicted.t_f == pytest.approx(exact, rel=1e-6)
        assert predicted.cost == pytest.approx(plain.cost, rel=1e-6)
        assert predicted.max_violation < 1e-6
        assert predicted.iterations <= plain.iterations
        before, last = last, predicted
    with pytest.raises(InvalidParameterError, match=r"secant step must be in \(0, 2\], got 2.5"):
        ocp.solve(bounds(d0), 0.0, warm=last, secant=(before, 2.5))


# --- the CSE'd derivatives, kept in the private cache ----------------------------------------

SC = preset("paper").replace(nodes=10)


def _entry(private_env, name: str):
    """The cache file of this test's one NLP's CSE'd ``name`` (by its manifest)."""
    folder = private_env / "samen_viz"
    (manifest,) = (
        m for m in folder.glob("fn-*.json") if json.loads(m.read_text())["function"] == name
    )
    return manifest.with_suffix(".casadi.z")


def _random_inputs(planner: OptimalPlanner, fn: ca.Function, rng) -> list[np.ndarray]:
    """A point in the NLP's bounds (the paper preset's box, speeds, tensions; t_f in
    [0.5, 2] s), ε in [0, 0.1], multipliers normal: the inputs of nlp_jac_g or nlp_hess_l."""
    r = SC.robot
    t_lo, t_hi = np.full(4, r.tension_min), np.full(4, r.tension_max)
    b = planner.ocp.bounds(SC.start, SC.goal, r.box_min, r.box_max, r.v_max, t_lo, t_hi, (0.5, 2))
    x = rng.uniform(b.lbx, b.ubx)
    extra = [rng.normal(size=fn.size_in(i)) for i in range(2, fn.n_in())]
    return [x, np.array([rng.uniform(0.0, 0.1)]), *extra]


def test_cse_derivatives_compute_casadis_own_bits_and_load_from_the_cache(private_env):
    """Built once, the CSE'd Jacobian and Hessian are kept in the private cache; a later
    planner of the same NLP loads them into both solvers instead of deriving its own, and
    they give exactly CasADi's own outputs and sparsity at random points, in a fifth fewer
    instructions or better."""
    own = OptimalPlanner(SC.robot, 10)
    assert not own.cse_derivatives
    built = own.build_cse_derivatives()
    assert {(b.source, b.cached) for b in built.values()} == {("built", True)}
    assert own.cse_derivatives and own.build_cse_derivatives() is built
    loaded = OptimalPlanner(SC.robot, 10)
    assert loaded.cse_derivatives and not loaded.native_derivatives
    assert {b.source for b in loaded.build_cse_derivatives().values()} == {"cache"}
    other = OptimalPlanner(SC.robot, 12)  # nothing of its sizes kept: its NLP not serialized
    assert not other.cse_derivatives and other.ocp._serialized is None
    rng = np.random.default_rng(20)
    for name in ("nlp_jac_g", "nlp_hess_l"):
        theirs, ours = own.nlp_function(name), loaded.nlp_function(name)  # the cold solvers'
        assert ours.n_instructions() < 0.8 * theirs.n_instructions()
        assert [ours.sparsity_out(i) for i in range(ours.n_out())] == [
            theirs.sparsity_out(i) for i in range(theirs.n_out())
        ]
        for _ in range(5):
            args = _random_inputs(own, theirs, rng)
            for a, b in zip(theirs.call(args), ours.call(args), strict=True):
                a, b = np.asarray(a.nonzeros()), np.asarray(b.nonzeros())
                assert np.all(np.isfinite(a)) and np.array_equal(a, b)


def test_warm_replans_on_the_cse_derivatives_are_casadis(private_env) -> None:
    """The goal moved 1 cm at a time: warm re-plans with the CSE'd derivatives — given to
    the warm solver after the build, or loaded from the cache at build — reach CasADi's own
    J in as many iterations, through the same nodes."""
    seeds = seeds_of(SC)
    vm, switched = OptimalPlanner(SC.robot, 10), OptimalPlanner(SC.robot, 10)
    switched.build_cse_derivatives()
    loaded = OptimalPlanner(SC.robot, 10)
    assert not vm.cse_derivatives and switched.cse_derivatives and loaded.cse_derivatives
    planners = (vm, switched, loaded)
    for planner in planners:
        planner.plan(SC.start, SC.goal, SC.eps, seeds, warm=False)
    for k in range(1, 5):
        m = SC.replace(goal=(SC.goal[0] + 0.01 * k, *SC.goal[1:]))
        a, *others = (p.plan(m.start, m.goal, m.eps, seeds_of(m), warm=True) for p in planners)
        for b in others:
            assert a.start_used == b.start_used == "warm"
            assert b.iterations == a.iterations
            assert b.cost == pytest.approx(a.cost, rel=1e-12)
            assert np.allclose(b.node_p, a.node_p, rtol=0, atol=1e-12)


@pytest.mark.parametrize("tamper", ["a byte flipped", "writable by others"])
def test_a_tampered_cse_derivative_is_not_loaded(private_env, tamper: str) -> None:
    """The kept Hessian damaged, or made writable by others: a planner of the NLP derives
    CasADi's own instead (the entry is removed, never loaded), and building the CSE'd ones
    again loads the intact Jacobian and rebuilds only the Hessian."""
    OptimalPlanner(SC.robot, 10).build_cse_derivatives()
    hess = _entry(private_env, "nlp_hess_l")
    if tamper == "a byte flipped":
        data = bytearray(hess.read_bytes())
        data[len(data) // 2] ^= 0xFF
        hess.write_bytes(bytes(data))
    else:
        os.chmod(hess, 0o666)
    planner = OptimalPlanner(SC.robot, 10)
    assert not planner.cse_derivatives and not hess.exists()
    reference = OptimalPlanner(SC.robot, 10)  # nothing kept for the Hessian: CasADi's own
    assert not reference.cse_derivatives
    assert (
        planner.nlp_function("nlp_hess_l").n_instructions()
        == reference.nlp_function("nlp_hess_l").n_instructions()
    )
    again = planner.build_cse_derivatives()
    assert (again["jac_g"].source, again["hess_l"].source) == ("cache", "built")
    assert OptimalPlanner(SC.robot, 10).cse_derivatives
