"""The timed trajectory: the result every planner returns and every controller tracks."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from samen_viz.errors import InvalidParameterError
from samen_viz.validate import check_number

FloatArray = NDArray[np.float64]


def uniform_times(duration: float, dt: float) -> FloatArray:
    """A grid 0, dt, 2 dt, … below ``duration``, with ``duration`` itself as the last sample.

    The last interval is shorter than ``dt`` unless ``duration`` is a multiple of it.
    """
    check_number("time step", dt, 0.0, math.inf, "s", lo_open=True, param="dt")
    n = int(np.floor(duration / dt * (1.0 + 1e-12)))
    t = np.arange(n + 1) * dt
    if duration - t[-1] > 1e-9 * max(dt, 1.0):
        t = np.append(t, duration)
    else:
        t[-1] = duration
    return t


@dataclass(frozen=True)
class TrajectoryState:
    """A trajectory's state at some times, in any order (see :meth:`Trajectory.interpolate`)."""

    t: FloatArray
    """Times [s]. Shape (K,) or ()."""
    p: FloatArray
    """Positions [m]. Shape (K, 3)."""
    v: FloatArray
    """Velocities [m/s]. Shape (K, 3)."""
    a: FloatArray
    """Accelerations [m/s²]. Shape (K, 3)."""
    tensions: FloatArray
    """Held tensions [N]. Shape (K, 4)."""


@dataclass(frozen=True)
class Trajectory:
    """A timed motion of the end effector and the cable tensions that realize it.

    Samples need not be uniform in time. Resampling interpolates positions with cubic
    Hermite splines on (p, v), velocities with cubic Hermite splines on (v, a), accelerations
    linearly, and holds tensions (zero-order hold).
    """

    t: FloatArray
    """Sample times, strictly increasing, starting at 0 [s]. Shape (N,)."""
    p: FloatArray
    """End-effector positions in the world frame [m]. Shape (N, 3)."""
    v: FloatArray
    """Velocities [m/s]. Shape (N, 3)."""
    a: FloatArray
    """Accelerations [m/s²]. Shape (N, 3)."""
    tensions: FloatArray
    """Cable tensions, in cable order, positive pulling [N]. Shape (N, 4). Sample k is held
    over [t_k, t_{k+1}) (zero-order hold, as a digital drive applies it); the last sample
    holds the end point."""
    name: str = ""
    """Which path this is (``"linear"``, ``"brachistochrone"``, ``"optimal"``)."""

    def __post_init__(self) -> None:
        n = np.shape(self.t)[0] if np.ndim(self.t) == 1 else -1
        if n < 2:
            raise InvalidParameterError("a trajectory needs a 1-D time array of ≥ 2 samples")
        for field_name, width in (("p", 3), ("v", 3), ("a", 3), ("tensions", 4)):
            shape = np.shape(getattr(self, field_name))
            if shape != (n, width):
                raise InvalidParameterError(
                    f"trajectory {field_name} must have shape ({n}, {width}), got {shape}"
                )
        if np.any(np.diff(self.t) <= 0.0):
            raise InvalidParameterError("trajectory times must be strictly increasing")

    @property
    def duration(self) -> float:
        """Final time t_f [s]."""
        return float(self.t[-1] - self.t[0])

    def motor_torques(self, drum_radius: float) -> FloatArray:
        """Motor torques τ_i = r_d T_i [N·m]. Shape (N, 4)."""
        return drum_radius * self.tensions

    def interpolate(self, times: ArrayLike) -> TrajectoryState:
        """The state at any ``times`` (clamped to [t_0, t_f]: the ends are held)."""
        from scipy.interpolate import CubicHermiteSpline  # scipy loads slowly: when needed

        tq = np.clip(np.asarray(times, dtype=float), self.t[0], self.t[-1])
        k = np.clip(np.searchsorted(self.t, tq, side="right") - 1, 0, len(self.t) - 1)
        return TrajectoryState(
            t=tq,
            p=CubicHermiteSpline(self.t, self.p, self.v, axis=0)(tq),
            v=CubicHermiteSpline(self.t, self.v, self.a, axis=0)(tq),
            a=_interp_columns(np.atleast_1d(tq), self.t, self.a).reshape(*np.shape(tq), 3),
            tensions=self.tensions[k],
        )

    def sample(self, times: ArrayLike) -> Trajectory:
        """The trajectory at strictly increasing ``times`` within [t_0, t_f] (clamped)."""
        s = self.interpolate(times)
        return Trajectory(t=s.t, p=s.p, v=s.v, a=s.a, tensions=s.tensions, name=self.name)

    def between(self, t0: float, t1: float, restart: bool = False) -> Trajectory:
        """Its samples from t0 to t1, both sample times (a shot's segment between two
        arrivals); ``restart``: the times from 0."""
        a, b = np.searchsorted(self.t, [t0, t1])
        keep = slice(int(a), int(b) + 1)
        t = self.t[keep] - (self.t[a] if restart else 0.0)
        return Trajectory(
            t, self.p[keep], self.v[keep], self.a[keep], self.tensions[keep], self.name
        )

    def resample(self, dt: float = 1e-3) -> Trajectory:
        """The trajectory on a uniform grid of step ``dt`` ending at t_f (see uniform_times)."""
        return self.sample(self.t[0] + uniform_times(self.duration, dt))

    def to_dict(self) -> dict[str, list]:
        """Arrays as JSON-ready lists: ``t_s``, ``p_m``, ``v_mps``, ``a_mps2``, ``tensions_N``."""
        return {
            "t_s": self.t.tolist(),
            "p_m": self.p.tolist(),
            "v_mps": self.v.tolist(),
            "a_mps2": self.a.tolist(),
            "tensions_N": self.tensions.tolist(),
        }


def _interp_columns(tq: FloatArray, t: FloatArray, y: FloatArray) -> FloatArray:
    return np.stack([np.interp(tq, t, y[:, j]) for j in range(y.shape[1])], axis=-1)
