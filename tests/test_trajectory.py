"""The Trajectory result object: checks, the time grid and resampling."""

from __future__ import annotations

import numpy as np
import pytest

from samen_viz.errors import InvalidParameterError
from samen_viz.trajectory import Trajectory, uniform_times


def _cubic_motion(t: np.ndarray) -> Trajectory:
    """p = c t³ on each axis: exact for cubic Hermite interpolation."""
    c = np.array([1.0, -2.0, 0.5])
    return Trajectory(
        t=t,
        p=c * t[:, None] ** 3,
        v=3 * c * t[:, None] ** 2,
        a=6 * c * t[:, None],
        tensions=np.tile(np.arange(len(t))[:, None], (1, 4)).astype(float),
        name="cubic",
    )


def test_uniform_times_end_exactly_at_the_duration() -> None:
    """0, dt, 2 dt, … and the duration itself as the last sample."""
    t = uniform_times(0.0105, 1e-3)
    assert t[-1] == 0.0105 and len(t) == 12
    np.testing.assert_allclose(np.diff(t[:-1]), 1e-3)
    exact = uniform_times(0.01, 1e-3)
    assert len(exact) == 11 and exact[-1] == 0.01


def test_resampling_a_cubic_is_exact() -> None:
    """Hermite resampling of positions and velocities reproduces a cubic motion exactly."""
    traj = _cubic_motion(np.linspace(0.0, 1.0, 7))
    fine = traj.sample(np.linspace(0.0, 1.0, 101))
    ref = _cubic_motion(np.linspace(0.0, 1.0, 101))
    np.testing.assert_allclose(fine.p, ref.p, atol=1e-12)
    np.testing.assert_allclose(fine.v, ref.v, atol=1e-12)
    np.testing.assert_allclose(fine.a, ref.a, atol=1e-12)  # linear a is exact here too


def test_tensions_are_held_between_samples() -> None:
    """Zero-order hold: a time inside [t_k, t_{k+1}) gets sample k's tensions."""
    traj = _cubic_motion(np.linspace(0.0, 1.0, 5))
    held = traj.sample([0.0, 0.1, 0.2499, 0.25, 0.9, 1.0]).tensions[:, 0]
    assert held.tolist() == [0.0, 0.0, 0.0, 1.0, 3.0, 4.0]


def test_resample_keeps_duration_and_endpoints() -> None:
    """resample(dt) starts and ends where the trajectory does."""
    traj = _cubic_motion(np.linspace(0.0, 0.3337, 9))
    r = traj.resample(1e-3)
    assert r.t[-1] == traj.t[-1] and r.duration == pytest.approx(traj.duration)
    np.testing.assert_allclose(r.p[[0, -1]], traj.p[[0, -1]], atol=1e-15)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"p": np.zeros((4, 3))}, r"p must have shape \(5, 3\)"),
        ({"tensions": np.zeros((5, 3))}, r"tensions must have shape \(5, 4\)"),
        ({"t": np.array([0.0, 0.1, 0.1, 0.2, 0.3])}, "strictly increasing"),
    ],
)
def test_malformed_trajectories_are_rejected(change: dict, match: str) -> None:
    """Shapes and time order are checked at construction."""
    base = _cubic_motion(np.linspace(0.0, 1.0, 5))
    fields = {k: getattr(base, k) for k in ("t", "p", "v", "a", "tensions")} | change
    with pytest.raises(InvalidParameterError, match=match):
        Trajectory(**fields)


def test_motor_torques_scale_tensions_by_the_drum_radius() -> None:
    """τ_i = r_d T_i."""
    traj = _cubic_motion(np.linspace(0.0, 1.0, 5))
    np.testing.assert_allclose(traj.motor_torques(0.05), 0.05 * traj.tensions)
