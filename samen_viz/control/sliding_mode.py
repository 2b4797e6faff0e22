"""Sliding-mode tracking with a boundary layer."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from samen_viz.control.base import LawInputs, LawOutputs, sat
from samen_viz.validate import check_number


@dataclass(frozen=True)
class SlidingMode:
    """F = m̂ (a_ref − g) + m̂ Λ ė + K sat(s/φ),  s = ė + Λ e, on each axis.

    The first two terms are the equivalent control of the model (they keep s constant when the
    model is right); the switching term drives s into the boundary layer |s| ≤ φ and holds it
    there against disturbances up to K. Inside the layer the error obeys ė = −Λ e + s, so it
    settles within |e| ≤ φ/Λ. sat() in place of sign() avoids chattering.
    """

    lam: float = 40.0
    """Sliding-surface slope Λ [1/s]."""
    k: float = 150.0
    """Switching gain K: the largest disturbance force it rejects [N]."""
    phi: float = 0.04
    """Boundary-layer width φ [m/s]."""
    name: str = "smc"

    def __post_init__(self) -> None:
        check_number("sliding-mode lambda", self.lam, 0.0, 1e4, "1/s")
        check_number("sliding-mode k", self.k, 0.0, 1e5, "N")
        check_number("sliding-mode phi", self.phi, 0.0, 100.0, "m/s", lo_open=True)

    def gain_vector(self) -> np.ndarray:
        """[Λ, K, φ, 0]."""
        return np.array([self.lam, self.k, self.phi, 0.0])

    def law(self, x: LawInputs) -> LawOutputs:
        """The sliding-mode law; it keeps no internal state."""
        lam, k, phi = x.gains[0], x.gains[1], x.gains[2]
        s = x.de + lam * x.e
        force = x.feedforward + x.mass_model * lam * x.de + k * sat(s / phi)
        return LawOutputs(force=force, z_next=x.z)

    def settings(self) -> dict[str, float]:
        """Gains with units."""
        return {"lambda_per_s": self.lam, "k_N": self.k, "phi_m_per_s": self.phi}
