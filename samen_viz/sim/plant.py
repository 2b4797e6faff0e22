"""How the simulated robot differs from the controller's model: its mass, a steady wind, a
gust and the position sensor's noise."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from samen_viz.validate import check_number, check_vector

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

    mass_error: float = 0.10
    """Relative error of the controller's mass: m_true = m (1 + mass_error) [-]."""
    wind: tuple[float, float, float] = (2.0, 0.0, 0.0)
    """Steady wind force on the end effector [N]."""
    gust: tuple[float, float, float] = (3.0, 0.0, 0.0)
    """Peak of the gust force, added to the wind [N]."""
    gust_start: float = 0.1
    """When the gust begins [s]."""
    gust_duration: float = 0.1
    """How long it blows, as a 1 − cos pulse [s]."""
    noise_std: float = 0.0
    """Standard deviation of the position measurement noise, per axis [m]."""
    seed: int = 0
    """Seed of the measurement noise."""

    def __post_init__(self) -> None:
        check_number("mass_error", self.mass_error, -1.0, MAX_MASS_ERROR, lo_open=True)
        check_number("gust_start", self.gust_start, 0.0, MAX_TIME, "s")
        check_number("gust_duration", self.gust_duration, 0.0, MAX_TIME, "s", lo_open=True)
        check_number("noise_std", self.noise_std, 0.0, MAX_NOISE, "m")
        check_number("seed", self.seed, 0, 2**63 - 1, integer=True)
        object.__setattr__(self, "wind", check_vector("wind", self.wind, MAX_FORCE, "N"))
        object.__setattr__(self, "gust", check_vector("gust", self.gust, MAX_FORCE, "N"))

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
