"""The cycloid (2.17): endpoints, its time against the quadrature of (2.6), edge cases, and
the calculus-of-variations result it rests on, re-derived as an optimal control problem."""

from __future__ import annotations

import math
from decimal import Decimal, localcontext

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from samen_viz.config import GRAVITY, RobotParams
from samen_viz.planning.brachistochrone import cycloid_angle, solve_cycloid
from samen_viz.planning.paths import CycloidPath, LinePath

G = GRAVITY
START = (5.0, 6.0, -0.05)
GOALS = [(5.2, 5.8, -0.55), (6.0, 6.0, -0.3), (5.0, 7.5, -0.2), (5.001, 6.0, -1.0)]


@pytest.mark.parametrize("goal", GOALS)
def test_cycloid_passes_through_both_endpoints(goal: tuple) -> None:
    """The solved r and θ_end put the curve's ends on start and goal to 1e-12 m."""
    c = solve_cycloid(START, goal)
    assert c.ok and isinstance(c.path, CycloidPath)
    ends = c.path.point([0.0, c.theta_end])
    np.testing.assert_allclose(ends[0], START, atol=1e-12)
    np.testing.assert_allclose(ends[1], goal, atol=1e-12)
    # r and θ_end themselves, checked in 40-digit arithmetic (no cancellation at small θ)
    d = math.hypot(goal[0] - START[0], goal[1] - START[1])
    h = START[2] - goal[2]
    th, r = Decimal(c.theta_end), Decimal(c.r)
    assert float(r * (th - _dsin(th))) == pytest.approx(d, rel=1e-12)
    assert float(r * (1 - _dcos(th))) == pytest.approx(h, rel=1e-12)


def _dsin(x: Decimal) -> Decimal:
    with localcontext() as ctx:
        ctx.prec = 40
        term, total, k = x, x, 1
        while abs(term) > Decimal(10) ** -45:
            term = -term * x * x / ((2 * k) * (2 * k + 1))
            total += term
            k += 1
        return total


def _dcos(x: Decimal) -> Decimal:
    with localcontext() as ctx:
        ctx.prec = 40
        term, total, k = Decimal(1), Decimal(1), 1
        while abs(term) > Decimal(10) ** -45:
            term = -term * x * x / ((2 * k - 1) * (2 * k))
            total += term
            k += 1
        return total


def test_angle_solves_the_ratio_across_its_range() -> None:
    """(θ − sin θ)/(1 − cos θ) = d/h from tiny to huge ratios."""
    for ratio in (1e-9, 1e-4, 0.1, 0.5657, 1.0, 10.0, 1e4):
        th = cycloid_angle(ratio)
        assert 0 < th < 2 * math.pi
        if th > 1e-3:
            assert (th - math.sin(th)) / (1 - math.cos(th)) == pytest.approx(ratio, rel=1e-12)
        else:  # series: θ/3 (1 + θ²/30)
            assert th / 3 * (1 + th * th / 30) == pytest.approx(ratio, rel=1e-10)


def _time_by_quadrature_of_2_6(c, d: float) -> float:
    """t = 1/√(2g) ∫_0^d √(1 + z'²)/√(z − z_A) dx, z measured downwards, Eq. (2.6).

    x = u³ removes the x^(−2/3) singularity at the cusp; z(x) and z'(x) come from inverting
    x(θ) of (2.17) pointwise, with z' = sin θ/(1 − cos θ), Eq. (2.12).
    """
    r, th_end = c.r, c.theta_end

    def theta_at(x: float) -> float:
        if x <= 0.0:
            return 0.0
        return brentq(lambda th: r * (th - math.sin(th)) - x, 0.0, th_end, xtol=1e-15)

    def integrand(u: float) -> float:
        x = u**3
        if x == 0.0:  # the finite limit u → 0
            return _limit_at_cusp(r)
        th = theta_at(x)
        depth = r * (1 - math.cos(th))
        slope = math.sin(th) / (1 - math.cos(th))
        return math.sqrt(1 + slope**2) / math.sqrt(depth) * 3 * u**2

    val, _ = quad(integrand, 0.0, d ** (1 / 3), epsabs=1e-13, epsrel=1e-12, limit=200)
    return val / math.sqrt(2 * G)


def _limit_at_cusp(r: float) -> float:
    # near the cusp the integrand is 1/(√(2r) sin²(θ/2)) · 3u² with θ³ ≈ 6u³/r
    return 3.0 * 4.0 / (math.sqrt(2.0 * r) * (6.0 / r) ** (2 / 3))


@pytest.mark.parametrize("goal", GOALS[:3])
def test_closed_form_time_equals_quadrature(goal: tuple) -> None:
    """√(r/g) θ_end equals the integral (2.6) along the curve."""
    c = solve_cycloid(START, goal)
    d = math.hypot(goal[0] - START[0], goal[1] - START[1])
    assert c.bead_time == pytest.approx(_time_by_quadrature_of_2_6(c, d), rel=1e-8)


def test_goal_straight_below_is_the_vertical_drop() -> None:
    """The cycloid degenerates to a free fall: t = √(2h/g)."""
    c = solve_cycloid(START, (5.0, 6.0, -1.05))
    assert c.ok and c.vertical and isinstance(c.path, LinePath)
    assert c.bead_time == pytest.approx(math.sqrt(2 * 1.0 / G), rel=1e-15)
    # and the limit from the side agrees
    near = solve_cycloid(START, (5.0 + 1e-7, 6.0, -1.05))
    assert near.bead_time == pytest.approx(c.bead_time, rel=1e-6)


def test_goal_at_the_same_height_needs_a_full_arch() -> None:
    """θ_end = 2π, r = d/(2π), t = 2π √(r/g), and the curve dips 2r."""
    c = solve_cycloid(START, (8.0, 6.0, -0.05), RobotParams())
    assert c.theta_end == 2 * math.pi
    assert c.r == pytest.approx(3.0 / (2 * math.pi), rel=1e-15)
    assert c.bead_time == pytest.approx(2 * math.pi * math.sqrt(c.r / G), rel=1e-15)
    assert c.lowest_z == pytest.approx(-0.05 - 2 * c.r)


def test_goal_above_start_is_unavailable_with_reason() -> None:
    """No brachistochrone climbs; the reason says by how much the goal is higher."""
    c = solve_cycloid(START, (5.0, 6.5, -0.03))
    assert not c.ok and c.bead_time is None and c.path is None
    assert c.code == "above_start" and "0.02 m above the start" in c.reason


def test_cycloid_below_the_floor_is_unavailable_with_its_depth() -> None:
    """A long shallow move would need a cycloid deeper than the 3 m pillars."""
    c = solve_cycloid((0.5, 6.0, -1.0), (9.5, 6.0, -1.2), RobotParams())
    assert not c.ok and c.code == "below_floor"
    assert "below the floor" in c.reason and "dip to z =" in c.reason
    assert c.lowest_z < -3.0


def _bead_ocp_time(d: float, h: float, n: int = 30, degree: int = 3) -> float:
    """Least time for a bead released at rest to reach (d, h) (depth h), gravity only.

    States: horizontal distance ξ, depth η, speed v; control: heading φ below the horizon.
    ξ̇ = v cos φ, η̇ = v sin φ, v̇ = g sin φ (the wire's normal force does no work). Free final
    time and speed. Radau collocation (degree 3) on a uniform grid.
    """
    tau = np.append(0.0, ca.collocation_points(degree, "radau"))
    C = np.zeros((degree + 1, degree + 1))
    for j in range(degree + 1):
        basis = np.poly1d([1.0])
        for r in range(degree + 1):
            if r != j:
                basis *= np.poly1d([1.0, -tau[r]]) / (tau[j] - tau[r])
        C[j] = np.polyder(basis)(tau)
    opti = ca.Opti()
    tf = opti.variable()
    X = opti.variable(3, n * degree + 1)
    U = opti.variable(1, n * degree)

    def f(x: ca.MX, u: ca.MX) -> ca.MX:
        return ca.vertcat(x[2] * ca.cos(u), x[2] * ca.sin(u), G * ca.sin(u))

    opti.subject_to(X[:, 0] == 0)
    for k in range(n):
        xs = [X[:, k * degree + j] for j in range(degree + 1)]
        for j in range(1, degree + 1):
            slope = sum(C[r, j] * xs[r] for r in range(degree + 1))
            opti.subject_to(slope == tf / n * f(xs[j], U[0, k * degree + j - 1]))
    opti.subject_to(X[0, -1] == d)
    opti.subject_to(X[1, -1] == h)
    opti.subject_to(tf >= 1e-3)
    opti.minimize(tf)
    slope_angle = math.atan2(h, d)
    t_line = math.sqrt(2 * (d * d + h * h) / (G * h))
    s = np.linspace(0.0, 1.0, n * degree + 1)
    opti.set_initial(tf, t_line)
    opti.set_initial(X, np.vstack([d * s**2, h * s**2, G * math.sin(slope_angle) * t_line * s]))
    opti.set_initial(U, slope_angle)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": 1e-12})
    return float(opti.solve().value(tf))


@pytest.mark.parametrize("goal", [(5.2, 5.8, -0.55), (6.0, 6.0, -0.25)])
def test_bead_optimal_control_reproduces_the_cycloid_time(goal: tuple) -> None:
    """Minimum time of a bead under gravity alone, solved directly, is the cycloid's time.

    This is the calculus-of-variations fact behind the paper's Theorem 2, checked where it
    must hold: frictionless, gravity only, free final speed. The second goal has θ_end > π.
    """
    c = solve_cycloid(START, goal)
    d = math.hypot(goal[0] - START[0], goal[1] - START[1])
    h = START[2] - goal[2]
    assert _bead_ocp_time(d, h) == pytest.approx(c.bead_time, rel=1e-6)
