"""How the simulated robot differs from the controller's model: its mass, a steady wind, a
gust and the position sensor's noise."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from samen_viz.params import Param, check_params

FloatArray = NDArray[np.float64]

MAX_TIME = 10.0
"""Latest gust start and longest gust [s]."""

MAX_FORCE = 1000.0
"""Largest wind or gust component [N] (the four cables make at most 8 kN together)."""

MAX_MASS_ERROR = 10.0
"""Largest relative plant mass error (the plant up to 11 times the model's mass) [-]."""

MAX_NOISE = 0.1
"""Largest position noise standard deviation [m]."""


@dataclass(frozen=True)
class PlantParams:
    """How the simulated robot differs from the controller's model."""

    mass_error: float = Param(
        "mass_error", "mass error", "", -1.0, MAX_MASS_ERROR, 0.10,
        "plant mass error, a fraction (m_true = m (1 + mass error))", lo_open=True,
        step=0.01, ui_lo=-0.5, ui_hi=0.5,
    ).field()  # fmt: skip
    """Relative error of the controller's mass: m_true = m (1 + mass_error) [-]."""
    wind: tuple[float, float, float] = Param(
        "wind", "wind +x", "N", -MAX_FORCE, MAX_FORCE, (2.0, 0.0, 0.0), "steady wind",
        vector=True, step=0.5, ui_lo=0.0, ui_hi=20.0,
    ).field()  # fmt: skip
    """Steady wind force on the end effector [N]."""
    gust: tuple[float, float, float] = Param(
        "gust", "gust +x", "N", -MAX_FORCE, MAX_FORCE, (3.0, 0.0, 0.0),
        "gust peak, added to the wind", vector=True, step=0.5, ui_lo=0.0, ui_hi=20.0,
    ).field()  # fmt: skip
    """Peak of the gust force, added to the wind [N]."""
    gust_start: float = Param(
        "gust_start", "gust start", "s", 0.0, MAX_TIME, 0.1, "when the gust begins"
    ).field()
    """When the gust begins [s]."""
    gust_duration: float = Param(
        "gust_duration", "gust duration", "s", 0.0, MAX_TIME, 0.1,
        "how long the gust blows", lo_open=True,
    ).field()  # fmt: skip
    """How long it blows, as a 1 − cos pulse [s]."""
    noise_std: float = Param(
        "noise_std", "noise σ", "m", 0.0, MAX_NOISE, 0.0, "position noise σ",
        step=0.0001, ui_hi=0.005,
    ).field()  # fmt: skip
    """Standard deviation of the position measurement noise, per axis [m]."""
    seed: int = Param("seed", "seed", "", 0, 2**63 - 1, 0, "noise seed", integer=True).field()
    """Seed of the measurement noise."""

    def __post_init__(self) -> None:
        check_params(self)  # every value against its Param's range

    @classmethod
    def ideal(cls) -> PlantParams:
        """No wind, no gust, no mass error, no noise: the plant is the model."""
        return cls(mass_error=0.0, wind=(0.0, 0.0, 0.0), gust=(0.0, 0.0, 0.0), noise_std=0.0)

    def disturbance(self, t: FloatArray) -> FloatArray:
        """f_d(t) = wind + gust · ½(1 − cos(2π (t − t_g)/D)) inside the gust [N]. (K, 3)."""
        t = np.asarray(t, dtype=float)
        phase = (t - self.gust_start) / self.gust_duration
        bump = np.where((phase >= 0) & (phase <= 1), 0.5 * (1 - np.cos(2 * np.pi * phase)), 0.0)
        return np.asarray(self.wind) + bump[..., None] * np.asarray(self.gust)
