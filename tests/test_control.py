"""The two control laws, evaluated symbol by symbol, and their settings checks."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from samen_viz.control import CONTROLLERS, PID, Controller, LawInputs, SlidingMode
from samen_viz.errors import InvalidParameterError


def _evaluate(ctrl: Controller, e, de, z, ff, mass: float = 2.0, dt: float = 1e-3):
    """Evaluate a symbolic law numerically."""
    syms = [ca.SX.sym(n, 3) for n in ("e", "de", "z", "ff")]
    gains = ca.SX.sym("g", 4)
    out = ctrl.law(LawInputs(*syms, mass_model=mass, gains=gains, dt=dt))
    fn = ca.Function("law", [*syms, gains], [out.force, out.z_next])
    force, z_next = fn(e, de, z, ff, ctrl.gain_vector())
    return np.asarray(force).ravel(), np.asarray(z_next).ravel()


def test_pid_law_by_hand() -> None:
    """F = ff + Kp e + Ki (z + dt e) + Kd ė, the integral advanced by forward Euler."""
    pid = PID(kp=100.0, ki=1000.0, kd=10.0, i_limit=1e5)
    e, de, z, ff = np.array([0.01, -0.02, 0.0]), np.array([0.1, 0.0, -0.3]), np.zeros(3), np.ones(3)
    force, z_next = _evaluate(pid, e, de, z, ff)
    np.testing.assert_allclose(z_next, 1e-3 * e)
    np.testing.assert_allclose(force, ff + 100 * e + 1000 * z_next + 10 * de)


def test_pid_integral_is_clamped() -> None:
    """|Ki ∫e| never exceeds i_limit (anti-windup)."""
    pid = PID(kp=0.0, ki=1000.0, kd=0.0, i_limit=5.0)
    force, z_next = _evaluate(pid, np.full(3, 1.0), np.zeros(3), np.full(3, 1.0), np.zeros(3))
    np.testing.assert_allclose(1000.0 * z_next, 5.0)
    np.testing.assert_allclose(force, 5.0)


def test_sliding_mode_law_inside_and_outside_the_layer() -> None:
    """Inside |s| < φ the switching term is K s/φ; outside it is ±K."""
    smc = SlidingMode(lam=10.0, k=50.0, phi=0.1)
    e, de, ff = np.array([0.001, 0.0, 0.0]), np.array([0.0, 0.02, 0.5]), np.zeros(3)
    s = de + 10.0 * e  # (0.01, 0.02, 0.5): the z axis is outside the layer
    force, _ = _evaluate(smc, e, de, np.zeros(3), ff)
    expected = 2.0 * 10.0 * de + 50.0 * np.clip(s / 0.1, -1, 1)
    np.testing.assert_allclose(force, expected)


def test_registry_holds_both_controllers() -> None:
    """Every registered class satisfies the protocol and is named as registered."""
    for name, cls in CONTROLLERS.items():
        ctrl = cls()
        assert isinstance(ctrl, Controller) and ctrl.name == name
        assert ctrl.gain_vector().shape == (4,)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: PID(kp=-1.0), r"PID kp must be from 0 to 1e\+07 N/m, got -1 N/m"),
        (lambda: PID(ki=float("inf")), "PID ki must be a finite number"),
        (lambda: PID(kd=1e308), "PID kd must be from 0 to 100000"),
        (lambda: SlidingMode(phi=0.0), r"phi must be above 0 and at most 100 m/s, got 0 m/s"),
        (lambda: SlidingMode(lam=-2.0), "lambda must be from 0 to 10000 1/s"),
        (lambda: SlidingMode(k=-5.0), "k must be from 0 to 100000 N"),
        (lambda: SlidingMode(k="7"), "k must be a number, got '7'"),
    ],
)
def test_bad_gains_are_typed_errors(make, match: str) -> None:
    """Negative gains, φ ≤ 0 and non-finite values raise InvalidParameterError."""
    with pytest.raises(InvalidParameterError, match=match):
        make()
