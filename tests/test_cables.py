"""The symbolic cable model equals the NumPy one, and its derivatives the finite differences."""

from __future__ import annotations

import casadi as ca
import numpy as np

from samen_viz import cables
from samen_viz.config import preset
from samen_viz.robot import acceleration, wrench_matrix

ROBOT = preset().robot
RNG = np.random.default_rng(11)
POINTS = RNG.uniform([0.5, 0.5, -2.9], [9.5, 11.5, -0.05], size=(50, 3))


def test_symbolic_wrench_and_acceleration_equal_numpy() -> None:
    """W(p) and p̈(p, T, f_d, m) agree with robot.py at 50 points, to rounding."""
    p, T, f, m = ca.SX.sym("p", 3), ca.SX.sym("T", 4), ca.SX.sym("f", 3), ca.SX.sym("m")
    W = ca.Function("W", [p], [cables.wrench(ROBOT, p)])
    a = ca.Function("a", [p, T, f, m], [cables.acceleration(ROBOT, p, T, f, m)])
    for q in POINTS:
        tensions, f_d, mass = RNG.uniform(1, 2000, 4), RNG.normal(size=3), RNG.uniform(1, 3)
        np.testing.assert_allclose(np.asarray(W(q)), wrench_matrix(ROBOT, q), atol=1e-14)
        np.testing.assert_allclose(
            np.asarray(a(q, tensions, f_d, mass)).ravel(),
            acceleration(ROBOT, q, tensions, f_d, mass=mass),
            rtol=1e-12,
        )


def test_acceleration_jacobian_equals_finite_differences() -> None:
    """∂p̈/∂p by automatic differentiation (what the planner and the indirect solver use)
    against central differences of the NumPy model."""
    p, T = ca.SX.sym("p", 3), ca.SX.sym("T", 4)
    acc = cables.acceleration(ROBOT, p, T)
    jac = ca.Function("J", [p, T], [ca.jacobian(acc, p)])
    h = 1e-6
    for q in POINTS[:10]:
        tensions = RNG.uniform(1, 2000, 4)
        fd = np.stack(
            [
                (
                    acceleration(ROBOT, q + h * e, tensions)
                    - acceleration(ROBOT, q - h * e, tensions)
                )
                / (2 * h)
                for e in np.eye(3)
            ],
            axis=1,
        )
        np.testing.assert_allclose(np.asarray(jac(q, tensions)), fd, rtol=1e-6, atol=1e-4)


def test_the_model_function_uses_the_model_mass() -> None:
    """acceleration_function(robot) is p̈ with the robot's own mass and no disturbance."""
    f = cables.acceleration_function(ROBOT)
    q, tensions = POINTS[0], np.full(4, 300.0)
    np.testing.assert_allclose(
        np.asarray(f(q, tensions)).ravel(), acceleration(ROBOT, q, tensions), rtol=1e-12
    )
