"""PID tracking with model feedforward and anti-windup."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from samen_viz.control.base import LawInputs, LawOutputs
from samen_viz.params import Param, check_params


@dataclass(frozen=True)
class PID:
    """F = m̂ (a_ref − g) + Kp e + Ki ∫e + Kd ė, on each axis.

    The defaults place the three closed-loop poles of m s³ + Kd s² + Kp s + Ki at −40 rad/s
    for the 2 kg camera (Kd = 3mω, Kp = 3mω², Ki = mω³): fast against a 0.3 s motion, slow
    against the 1 kHz control rate. Anti-windup: the integral term is clamped to ±i_limit
    and the integral is frozen on samples whose force request saturates.
    """

    kp: float = Param(
        "kp", "Kp", "N/m", 0.0, 1e7, 9600.0, "PID proportional gain", title="PID kp",
        step=100.0, ui_hi=30000.0,
    ).field()  # fmt: skip
    """Proportional gain [N/m]."""
    ki: float = Param(
        "ki", "Ki", "N/(m·s)", 0.0, 1e9, 128000.0, "PID integral gain", title="PID ki",
        step=1000.0, ui_hi=500000.0,
    ).field()  # fmt: skip
    """Integral gain [N/(m·s)]."""
    kd: float = Param(
        "kd", "Kd", "N·s/m", 0.0, 1e5, 240.0, "PID derivative gain", title="PID kd",
        step=5.0, ui_hi=1000.0,
    ).field()  # fmt: skip
    """Derivative gain [N·s/m]."""
    i_limit: float = Param(
        "i_limit", "integral limit", "N", 0.0, 1e5, 50.0,
        "largest force of the PID's integral term, per axis", title="PID i_limit",
    ).field()  # fmt: skip
    """Largest force the integral term may contribute on each axis [N]."""
    name: str = "pid"

    def __post_init__(self) -> None:
        check_params(self)  # every gain against its Param's range

    def gain_vector(self) -> np.ndarray:
        """[kp, ki, kd, i_limit]."""
        return np.array([self.kp, self.ki, self.kd, self.i_limit])

    def law(self, x: LawInputs) -> LawOutputs:
        """The PID law; z is the error integral [m·s]."""
        kp, ki, kd, i_limit = x.gains[0], x.gains[1], x.gains[2], x.gains[3]
        z_next = x.z + x.dt * x.e
        # clamp the integral so that |Ki ∫e| ≤ i_limit (no clamp when Ki = 0)
        bound = i_limit / ca.fmax(ki, 1e-12)
        z_next = ca.fmin(ca.fmax(z_next, -bound), bound)
        force = x.feedforward + kp * x.e + ki * z_next + kd * x.de
        return LawOutputs(force=force, z_next=z_next)

    def settings(self) -> dict[str, float]:
        """Gains with units."""
        return {
            "kp_N_per_m": self.kp,
            "ki_N_per_m_s": self.ki,
            "kd_N_s_per_m": self.kd,
            "i_limit_N": self.i_limit,
        }
