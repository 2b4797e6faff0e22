"""Geometric paths: arc-length parameterization, tangents and curvature by finite
differences, and the exact per-arc tangent bounds the timing relies on."""

from __future__ import annotations

import numpy as np
import pytest

from samen_viz.planning import CycloidPath, LinePath, solve_cycloid

START = (5.0, 6.0, -0.05)
CASES = {
    "paper": solve_cycloid(START, (5.2, 5.8, -0.55)).path,  # θ_end < π
    "past the bottom": solve_cycloid((2.0, 6.0, -0.1), (6.0, 6.5, -0.6)).path,  # θ_end > π
    "full arch": solve_cycloid((2.0, 6.0, -0.5), (6.0, 6.0, -0.5)).path,  # θ_end = 2π
    "line": LinePath(START, (7.0, 3.0, -1.5)),
}


@pytest.mark.parametrize("path", CASES.values(), ids=CASES.keys())
def test_arc_length_tangent_and_curvature_agree_with_finite_differences(path) -> None:
    """p'(s) is a unit vector equal to the central difference of p; p''(s) that of p'."""
    s = np.linspace(0.05, 0.95, 41) * path.length
    h = 1e-6 * path.length
    at, ahead, behind = path.evaluate(s), path.evaluate(s + h), path.evaluate(s - h)
    np.testing.assert_allclose(np.linalg.norm(at.dp, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose((ahead.p - behind.p) / (2 * h), at.dp, atol=1e-7)
    np.testing.assert_allclose((ahead.dp - behind.dp) / (2 * h), at.ddp, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("path", CASES.values(), ids=CASES.keys())
def test_max_abs_tangent_bounds_every_point_of_each_arc_tightly(path) -> None:
    """The per-arc bound is never below |p'_i| at 200 points inside the arc, and no more than
    the sampling step above their maximum (it is the exact maximum)."""
    edges = np.linspace(0.0, path.length, 9)
    bound = path.max_abs_tangent(edges[:-1], edges[1:])
    assert bound.shape == (8, 3)
    for k in range(8):
        inside = np.abs(path.evaluate(np.linspace(edges[k], edges[k + 1], 200)).dp)
        assert np.all(inside <= bound[k] + 1e-12)
        np.testing.assert_allclose(inside.max(axis=0), bound[k], atol=2e-3)


def test_the_cycloid_bound_catches_the_peak_inside_an_arc() -> None:
    """Across θ = π the horizontal tangent peaks at 1 inside the arc, above both its ends."""
    path = CASES["full arch"]
    assert isinstance(path, CycloidPath)
    mid = path.length / 2  # θ = π
    bound = path.max_abs_tangent([mid - 0.1], [mid + 0.1])[0]
    ends = np.abs(path.evaluate([mid - 0.1, mid + 0.1]).dp).max(axis=0)
    assert np.hypot(bound[0], bound[1]) == pytest.approx(1.0, abs=1e-12)
    assert np.hypot(ends[0], ends[1]) < 1.0 - 1e-4
