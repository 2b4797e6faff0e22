"""Tension distribution: equilibrium, bounds, least norm, and the nearest force."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import lsq_linear

from samen_viz.config import RobotParams
from samen_viz.errors import InvalidParameterError
from samen_viz.robot import required_cable_force, wrench_matrix
from samen_viz.tension import distribute_tensions, nearest_tensions, null_vector

ROBOT = RobotParams()
T_MIN, T_MAX = ROBOT.tension_min, ROBOT.tension_max

workspace_points = st.tuples(st.floats(0.2, 9.8), st.floats(0.2, 11.8), st.floats(-3.0, -0.02)).map(
    np.array
)
forces = st.tuples(*[st.floats(-3000.0, 3000.0)] * 3).map(np.array)
# the weight plus up to 150 N per axis: mostly feasible requests, as a controller makes them
near_weight = st.tuples(*[st.floats(-150.0, 150.0)] * 3).map(
    lambda d: np.array(d) + np.array([0.0, 0.0, 2.0 * 9.81])
)


def test_null_vector_spans_the_kernel() -> None:
    """W n = 0 and ‖n‖ = 1 at several points."""
    for p in ([5, 6, -0.05], [1, 1, -2.9], [9, 2, -1.0]):
        W = wrench_matrix(ROBOT, p)
        n = null_vector(W)
        np.testing.assert_allclose(W @ n, 0.0, atol=1e-14)
        assert np.linalg.norm(n) == pytest.approx(1.0)


@settings(max_examples=300, deadline=None)
@given(workspace_points, forces)
def test_feasible_requests_are_met_within_bounds(p: np.ndarray, f: np.ndarray) -> None:
    """Whenever a request is reported feasible, W T = f exactly and T is inside the bounds."""
    W = wrench_matrix(ROBOT, p)
    sol = distribute_tensions(W, f, T_MIN, T_MAX)
    assert np.all(sol.tensions >= T_MIN) and np.all(sol.tensions <= T_MAX)
    if sol.feasible:
        np.testing.assert_allclose(W @ sol.tensions, f, atol=1e-8 * (1 + np.abs(f).max()))
    else:
        # infeasible: no tensions in the box meet f, so bounded least squares leaves a residual
        ref = lsq_linear(W, f, bounds=(T_MIN, T_MAX), method="bvls", tol=1e-14)
        assert np.linalg.norm(W @ ref.x - f) > 1e-9
        assert sol.force_error == pytest.approx(np.linalg.norm(W @ ref.x - f), abs=1e-7)


@settings(max_examples=200, deadline=None)
@given(workspace_points)
def test_hanging_is_in_equilibrium(p: np.ndarray) -> None:
    """Holding the weight: where feasible the net acceleration is zero; where not, the box
    least-squares solver confirms that no tensions within the bounds hold it."""
    f = required_cable_force(ROBOT, np.zeros(3))
    W = wrench_matrix(ROBOT, p)
    sol = distribute_tensions(W, f, T_MIN, T_MAX)
    ref = lsq_linear(W, f, bounds=(T_MIN, T_MAX), method="bvls", tol=1e-14)
    ref_residual = np.linalg.norm(W @ ref.x - f)
    if sol.feasible:
        np.testing.assert_allclose(
            W @ sol.tensions + ROBOT.mass * ROBOT.gravity_world, 0.0, atol=1e-9
        )
        assert ref_residual < 1e-6
    else:
        assert ref_residual > 1e-9


_QP = ca.conic(
    "least_norm",
    "qrqp",
    {"h": ca.Sparsity.dense(4, 4), "a": ca.Sparsity.dense(3, 4)},
    {"print_iter": False, "print_header": False, "print_info": False},
)


@settings(max_examples=100, deadline=None)
@given(workspace_points, near_weight)
def test_least_norm_matches_a_qp_solver(p: np.ndarray, f: np.ndarray) -> None:
    """The closed-form answer is the QP min ‖T‖² s.t. W T = f, bounds (CasADi's qrqp)."""
    W = wrench_matrix(ROBOT, p)
    sol = distribute_tensions(W, f, T_MIN, T_MAX)
    if not sol.feasible:
        return
    ref = _QP(
        h=2 * np.eye(4),
        g=np.zeros(4),
        a=W,
        lba=f,
        uba=f,
        lbx=np.full(4, T_MIN),
        ubx=np.full(4, T_MAX),
    )
    assert _QP.stats()["success"]
    np.testing.assert_allclose(sol.tensions, np.asarray(ref["x"]).ravel(), rtol=1e-7, atol=1e-7)


def test_infeasible_requests_give_the_nearest_force() -> None:
    """Too much upward force near the anchor plane: the nearest achievable force is returned
    and agrees with bounded least squares."""
    p = np.array([5.0, 6.0, -0.01])
    W = wrench_matrix(ROBOT, p)
    f = required_cable_force(ROBOT, np.zeros(3))  # hang 2 kg: needs u_z too small here
    sol = distribute_tensions(W, f, T_MIN, T_MAX)
    assert not sol.feasible
    np.testing.assert_allclose(sol.tensions, T_MAX)  # everything it has, straight up
    ref = lsq_linear(W, f, bounds=(T_MIN, T_MAX), method="bvls", tol=1e-14)
    assert sol.force_error == pytest.approx(np.linalg.norm(W @ ref.x - f), rel=1e-9)


def test_nearest_force_batched_matches_bvls() -> None:
    """Batched exact projection equals scipy's BVLS on random infeasible requests."""
    rng = np.random.default_rng(7)
    p = rng.uniform([0.2, 0.2, -3.0], [9.8, 11.8, -0.02], size=(200, 3))
    f = rng.normal(size=(200, 3)) * 5000.0
    W = wrench_matrix(ROBOT, p)
    T = nearest_tensions(W, f, T_MIN, T_MAX)
    got = np.linalg.norm(np.einsum("bij,bj->bi", W, T) - f, axis=-1)
    for k in range(200):
        ref = lsq_linear(W[k], f[k], bounds=(T_MIN, T_MAX), method="bvls", tol=1e-14)
        if np.linalg.norm(W[k] @ ref.x - f[k]) > 1e-6:  # only the infeasible ones
            assert got[k] == pytest.approx(np.linalg.norm(W[k] @ ref.x - f[k]), rel=1e-9)


def test_bad_bounds_are_typed_errors() -> None:
    """t_max ≤ t_min is rejected."""
    W = wrench_matrix(ROBOT, [5, 6, -1])
    with pytest.raises(InvalidParameterError, match="t_max"):
        distribute_tensions(W, np.zeros(3), 10.0, 10.0)
