"""PID tracking with model feedforward and anti-windup."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from samen_viz.control.base import LawInputs, LawOutputs
from samen_viz.validate import check_number


@dataclass(frozen=True)
class PID:
    """F = m̂ (a_ref − g) + Kp e + Ki ∫e + Kd ė, on each axis.

    The defaults place the three closed-loop poles of m s³ + Kd s² + Kp s + Ki at −40 rad/s
    for the 2 kg camera (Kd = 3mω, Kp = 3mω², Ki = mω³): fast against a 0.3 s motion, slow
    against the 1 kHz control rate. Anti-windup: the integral term is clamped to ±i_limit
    and the integral is frozen on samples whose force request saturates.
    """

    kp: float = 9600.0
    """Proportional gain [N/m]."""
    ki: float = 128000.0
    """Integral gain [N/(m·s)]."""
    kd: float = 240.0
    """Derivative gain [N·s/m]."""
    i_limit: float = 50.0
    """Largest force the integral term may contribute on each axis [N]."""
    name: str = "pid"

    def __post_init__(self) -> None:
        check_number("PID kp", self.kp, 0.0, 1e7, "N/m")
        check_number("PID ki", self.ki, 0.0, 1e9, "N/(m·s)")
        check_number("PID kd", self.kd, 0.0, 1e5, "N·s/m")
        check_number("PID i_limit", self.i_limit, 0.0, 1e5, "N")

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
