"""The capacity margin: its sign is static feasibility, and it is the radius of the largest ball
of extra force the cables can still make — checked against the tension distribution, an
independent exact method, along random directions and along the tightest facet."""

from __future__ import annotations

import numpy as np
import pytest

from samen_viz.config import RobotParams
from samen_viz.robot import is_statically_feasible, required_cable_force, wrench_matrix
from samen_viz.tension import distribute_tensions
from samen_viz.wrench import capacity_margin, facet_normals, force_margin

ROBOT = RobotParams()
T_MIN, T_MAX = ROBOT.tension_min, ROBOT.tension_max


def _points(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    p = rng.uniform(ROBOT.box_min, ROBOT.box_max, size=(n, 3))
    p[:, 2] = np.minimum(p[:, 2], -1e-3)
    return p


def _feasible(W: np.ndarray, f: np.ndarray) -> np.ndarray:
    return distribute_tensions(W, f, T_MIN, T_MAX).feasible


def _reach(W: np.ndarray, f0: np.ndarray, d: np.ndarray, hi: float = 1e4) -> np.ndarray:
    """How far the cables can push from f0 along each d: bisection on the tension
    distribution. W (..., 3, 4), d (..., 3)."""
    lo = np.zeros(d.shape[:-1])
    hi = np.full(d.shape[:-1], hi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        ok = _feasible(W, f0 + mid[..., None] * d)
        lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
    return lo


def test_the_sign_is_static_feasibility() -> None:
    """margin ≥ 0 exactly where the tension distribution finds tensions that hold the robot
    (both sides occur: the box's top corners are out of reach)."""
    p = _points(20000)
    margin = capacity_margin(ROBOT, p)
    feasible = is_statically_feasible(ROBOT, p)
    assert 0.5 < feasible.mean() < 1.0
    np.testing.assert_array_equal(margin >= 0.0, feasible)


def test_the_margin_is_the_radius_of_the_largest_ball_of_extra_force() -> None:
    """Along random directions the cables reach at least the margin; along the tightest facet's
    normal exactly the margin (to 1e-6 N)."""
    rng = np.random.default_rng(1)
    p = _points(400, seed=2)
    margin = capacity_margin(ROBOT, p)
    inside = np.flatnonzero(margin > 0.5)[:25]
    W = wrench_matrix(ROBOT, p[inside])  # (K, 3, 4)
    f0 = required_cable_force(ROBOT, np.zeros(3))
    d = rng.normal(size=(len(inside), 8, 3))
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    reach = _reach(W[:, None], f0, d)
    assert np.all(reach >= margin[inside, None] - 1e-6)
    c = facet_normals(W)  # (K, 12, 3)
    proj = np.einsum("kfi,kij->kfj", c, W)
    slack = np.sum(np.maximum(proj * T_MIN, proj * T_MAX), axis=-1) - c @ f0
    tight = c[np.arange(len(inside)), np.argmin(slack, axis=1)]
    # to the tension distribution's own feasibility tolerance (µN)
    np.testing.assert_allclose(_reach(W, f0, tight), margin[inside], atol=1e-5)


def test_an_unreachable_force_has_a_negative_margin_by_its_largest_violation() -> None:
    """A request beyond T_max in every cable: negative, and the more beyond, the more negative."""
    W = wrench_matrix(ROBOT, [5.0, 6.0, -1.0])
    up = np.array([0.0, 0.0, 1.0])
    m1 = force_margin(W, 1e5 * up, T_MIN, T_MAX)
    m2 = force_margin(W, 2e5 * up, T_MIN, T_MAX)
    assert m2 < m1 < 0.0
    c = facet_normals(W)
    proj = c @ W
    support = np.sum(np.maximum(proj * T_MIN, proj * T_MAX), axis=-1)
    worst = c[np.argmin(support - c @ (2e5 * up))]
    # the same facet binds both: violated by 1e5 N more along its normal's z component
    assert m1 - m2 == pytest.approx(1e5 * worst[2], rel=1e-9)


def test_facet_normals_are_unit_and_come_in_opposite_pairs() -> None:
    W = wrench_matrix(ROBOT, _points(5))
    c = facet_normals(W)
    assert c.shape == (5, 12, 3)
    np.testing.assert_allclose(np.linalg.norm(c, axis=-1), 1.0)
    np.testing.assert_array_equal(c[:, :6], -c[:, 6:])


@pytest.mark.parametrize("x", [10.01, 11.0, 1e6, 1e13, 1e15, 1e100])
def test_outside_the_box_the_margin_is_finite_and_negative(x: float) -> None:
    """Beyond the frame's side, near and far: the robot cannot hang there, and the margin says
    so with a finite negative number — never +inf, where the cables become parallel (x ≳ 1e14
    m) and A has no facet left."""
    m = float(capacity_margin(ROBOT, [x, 6.0, -1.0]))
    assert np.isfinite(m) and m < 0.0


def test_with_parallel_cables_the_margin_is_minus_the_distance_to_the_segment() -> None:
    """Four parallel cables make the segment {s u : 4 T_min ≤ s ≤ 4 T_max}: the margin is minus
    the exact distance to it, a point on it has margin 0."""
    u = np.array([1.0, 0.0, 0.0])
    W = np.repeat(u[:, None], 4, axis=1)
    up = np.array([0.0, 0.0, 3.0])
    on = 4 * T_MIN + 1.0
    assert force_margin(W, on * u, T_MIN, T_MAX) == pytest.approx(0.0, abs=1e-12)
    assert force_margin(W, on * u + up, T_MIN, T_MAX) == pytest.approx(-3.0)
    beyond = (4 * T_MAX + 4.0) * u
    assert force_margin(W, beyond + up, T_MIN, T_MAX) == pytest.approx(-5.0)
    assert np.isnan(force_margin(W, np.array([np.inf, 0.0, 0.0]), T_MIN, T_MAX))


def test_a_point_whose_geometry_overflows_has_no_margin() -> None:
    assert np.isnan(capacity_margin(ROBOT, [5.0, 6.0, -1e300]))
