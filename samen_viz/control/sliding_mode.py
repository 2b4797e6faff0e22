"""Sliding-mode tracking with a boundary layer."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from samen_viz.control.base import LawInputs, LawOutputs, sat
from samen_viz.params import Param, check_params


@dataclass(frozen=True)
class SlidingMode:
    """F = m̂ (a_ref − g) + m̂ Λ ė + K sat(s/φ),  s = ė + Λ e, on each axis.

    The first two terms are the equivalent control of the model (they keep s constant when the
    model is right); the switching term drives s into the boundary layer |s| ≤ φ and holds it
    there against disturbances up to K. Inside the layer the error obeys ė = −Λ e + s, so it
    settles within |e| ≤ φ/Λ. sat() in place of sign() avoids chattering.
    """

    lam: float = Param(
        "lam", "Λ", "1/s", 0.0, 1e4, 40.0, "sliding-mode surface slope Λ",
        title="sliding-mode lambda", step=1.0, ui_hi=200.0,
    ).field()  # fmt: skip
    """Sliding-surface slope Λ [1/s]."""
    k: float = Param(
        "k", "K", "N", 0.0, 1e5, 150.0, "sliding-mode switching gain K",
        title="sliding-mode k", step=5.0, ui_hi=500.0,
    ).field()  # fmt: skip
    """Switching gain K: the largest disturbance force it rejects [N]."""
    phi: float = Param(
        "phi", "φ", "m/s", 0.0, 100.0, 0.04, "sliding-mode boundary layer φ",
        title="sliding-mode phi", lo_open=True, step=0.001, ui_lo=0.001, ui_hi=0.5,
    ).field()  # fmt: skip
    """Boundary-layer width φ [m/s]."""
    name: str = "smc"

    def __post_init__(self) -> None:
        check_params(self)  # every gain against its Param's range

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
