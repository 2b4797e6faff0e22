"""Cable kinematics, the Jacobian, the dynamics (2.1) and workspace checks."""

from __future__ import annotations

import numpy as np
import pytest

from samen_viz.config import RobotParams
from samen_viz.errors import WorkspaceError
from samen_viz.robot import (
    acceleration,
    cable_lengths,
    hold_tensions,
    in_box,
    is_statically_feasible,
    jacobian,
    required_cable_force,
    static_tensions,
    unit_vectors,
    validate_point,
    wrench_matrix,
)

POINTS = np.array([[5.0, 6.0, -0.05], [5.2, 5.8, -0.55], [1.0, 2.0, -2.5], [8.5, 10.0, -1.0]])


def test_jacobian_matches_finite_differences(robot: RobotParams) -> None:
    """J = ∂L/∂p agrees with central differences of the cable lengths."""
    h = 1e-6
    for p in POINTS:
        J = jacobian(robot, p)
        fd = np.stack(
            [
                (cable_lengths(robot, p + h * e) - cable_lengths(robot, p - h * e)) / (2 * h)
                for e in np.eye(3)
            ],
            axis=-1,
        )
        np.testing.assert_allclose(J, fd, atol=1e-9)


def test_lengths_are_distances_to_anchors(robot: RobotParams) -> None:
    """Cable 0 runs to the origin, cable 2 to (10, 12, 0)."""
    p = np.array([5.0, 6.0, -1.0])
    L = cable_lengths(robot, p)
    assert L[0] == pytest.approx(np.sqrt(25 + 36 + 1))
    assert L[2] == pytest.approx(np.sqrt(25 + 36 + 1))
    np.testing.assert_allclose(np.linalg.norm(unit_vectors(robot, p), axis=-1), 1.0)


def test_unit_vectors_point_up_to_the_anchors(robot: RobotParams) -> None:
    """Below the anchor plane every cable pulls upward: u_z > 0."""
    assert np.all(unit_vectors(robot, POINTS)[..., 2] > 0.0)


def test_dynamics_follow_eq_2_1(robot: RobotParams) -> None:
    """m p̈ = −Jᵀ T + m g + f_d, written out by hand for one point."""
    p = POINTS[1]
    T = np.array([10.0, 20.0, 30.0, 40.0])
    f_d = np.array([1.0, -2.0, 0.5])
    expected = (-jacobian(robot, p).T @ T + robot.mass * robot.gravity_world + f_d) / robot.mass
    np.testing.assert_allclose(acceleration(robot, p, T, f_d), expected, rtol=1e-14)
    # and the inverse: the force that produces an acceleration
    a = acceleration(robot, p, T, f_d)
    np.testing.assert_allclose(wrench_matrix(robot, p) @ T, required_cable_force(robot, a, f_d))


def test_static_tensions_balance_gravity(robot: RobotParams) -> None:
    """At the paper's start the hanging tensions are equal and hold the weight."""
    sol = static_tensions(robot, (5.0, 6.0, -0.05))
    assert bool(sol.feasible)
    np.testing.assert_allclose(sol.tensions, sol.tensions[0])  # symmetric point
    zero = acceleration(robot, (5.0, 6.0, -0.05), sol.tensions)
    np.testing.assert_allclose(zero, 0.0, atol=1e-12)


def test_feasibility_near_the_anchor_plane(robot: RobotParams) -> None:
    """Cables nearly horizontal at z → 0 cannot hold 2 kg within 2000 N."""
    # 4 T_max u_z must reach m g: u_z ≈ |z|/7.81 → |z| ≥ 19.62·7.81/8000 ≈ 0.019 m
    assert bool(is_statically_feasible(robot, (5.0, 6.0, -0.03)))
    assert not bool(is_statically_feasible(robot, (5.0, 6.0, -0.01)))


def test_a_face_of_the_box_cannot_be_held(robot: RobotParams) -> None:
    """On the x = 0 face two cables would need zero tension, below T_min = 1 N."""
    assert bool(in_box(robot, (0.0, 6.0, -1.0)))
    assert not bool(is_statically_feasible(robot, (0.0, 6.0, -1.0)))


@pytest.mark.parametrize(
    ("p", "match"),
    [
        ((11.0, 6.0, -1.0), r"x = 11 m is outside the frame, which spans 0 … 10 m"),
        ((5.0, -0.5, -1.0), r"y = -0.5 m is outside the frame, which spans 0 … 12 m"),
        ((5.0, 6.0, 0.0), r"z = 0 m is at or above the anchor plane"),
        ((5.0, 6.0, 0.5), r"z = 0.5 m is at or above the anchor plane"),
        ((5.0, 6.0, -3.5), r"z = -3.5 m is below the floor at z = -3 m"),
        ((5.0, 6.0, float("nan")), r"must be finite"),
        ((5.0, float("inf"), -1.0), r"must be finite"),
        ((5.0, 6.0, -0.01), r"cannot hang there with tensions in \[1, 2000\] N"),
        ((5.0, 6.0), r"three numbers"),
    ],
)
def test_validate_point_names_value_and_limit(robot: RobotParams, p: tuple, match: str) -> None:
    """Bad points raise WorkspaceError whose message names the value and the limit."""
    with pytest.raises(WorkspaceError, match=match):
        validate_point(robot, p, "goal")


def test_hold_tensions_reproduce_constant_acceleration(robot: RobotParams) -> None:
    """For a uniformly accelerated motion the held tensions give exactly that acceleration."""
    acc = np.array([0.3, -0.2, -1.0])
    t = np.linspace(0.0, 0.05, 51)
    p = POINTS[1] + 0.5 * acc * t[:, None] ** 2
    v = acc * t[:, None]
    sol = hold_tensions(robot, t, p, v)
    assert np.all(sol.feasible)
    t_mid = 0.5 * (t[:-1] + t[1:])
    mid = POINTS[1] + 0.5 * acc * t_mid[:, None] ** 2
    achieved = acceleration(robot, mid, sol.tensions[:-1])
    np.testing.assert_allclose(achieved, np.broadcast_to(acc, achieved.shape), atol=1e-9)
    np.testing.assert_allclose(acceleration(robot, p[-1], sol.tensions[-1]), 0.0, atol=1e-9)


def test_a_stadium_plan_hangs_at_rest_at_every_sample() -> None:
    """Anchors at four heights: at every sample of each of the stadium preset's timed paths
    the robot can hang at rest, with tensions in bounds and W T = −m g."""
    from samen_viz.config import preset
    from samen_viz.study.plan import plan_classic

    sc = preset("stadium")
    robot = sc.robot
    for path in plan_classic(sc).paths.values():
        p = path.trajectory.p
        sol = static_tensions(robot, p)
        assert np.all(sol.feasible)
        assert sol.tensions.min() >= robot.tension_min
        assert sol.tensions.max() <= robot.tension_max
        force = np.einsum("kij,kj->ki", wrench_matrix(robot, p), sol.tensions)
        weight = np.broadcast_to(-robot.mass * robot.gravity_world, force.shape)
        np.testing.assert_allclose(force, weight, rtol=0.0, atol=1e-9 * 196.2)


def test_points_above_the_lowest_anchor_are_refused_with_its_height() -> None:
    """With towers of different heights the box ends below the lowest anchor, and the
    message says so."""
    from samen_viz.config import preset

    robot = preset("stadium").robot
    validate_point(robot, (50.0, 35.0, -0.5), "goal")
    with pytest.raises(WorkspaceError, match=r"at or above the lowest anchor \(z = 0 m\)"):
        validate_point(robot, (50.0, 35.0, 2.0), "goal")
