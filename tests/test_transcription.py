"""The point-mass transcription: exact where it must be, converging where it cannot be."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from samen_viz.config import GRAVITY
from samen_viz.errors import InvalidParameterError
from samen_viz.planning import solve_cycloid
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
