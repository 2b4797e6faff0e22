"""Running the closed loop: a controller tracking a planned trajectory on a plant that differs
from the controller's model, all runs at once through the compiled kernel, and their errors,
Eq. (3.1)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from samen_viz.config import RobotParams
from samen_viz.control import CONTROLLERS
from samen_viz.control.base import STATE_SIZE, Controller
from samen_viz.errors import InvalidParameterError
from samen_viz.params import Param, check_params
from samen_viz.sim.kernel import CHUNK, mapped_kernel
from samen_viz.sim.metrics import TrackingMetrics, tracking_metrics
from samen_viz.sim.plant import MAX_FORCE, MAX_TIME, PlantParams
from samen_viz.trajectory import Trajectory

FloatArray = NDArray[np.float64]

MIN_RATE, MAX_RATE = 100.0, 10_000.0
"""Control rates accepted [Hz]: below 100 Hz the default gains are unstable, above 10 kHz a
run takes seconds."""


@dataclass(frozen=True)
class SimSettings:
    """The simulation's clocks."""

    rate_hz: float = Param(
        "rate_hz", "control rate", "Hz", MIN_RATE, MAX_RATE, 1000.0, "control rate",
        title="control rate",
    ).field()  # fmt: skip
    """Control rate [Hz]."""
    settle: float = Param(
        "settle", "settle time", "s", 0.0, MAX_TIME, 0.2, "goal hold after the end",
        title="settle time",
    ).field()  # fmt: skip
    """How long the goal is held after the reference ends [s]."""
    substeps: int = Param(
        "substeps", "substeps", "", 1, 20, 2, "RK4 steps of the plant per control period",
        integer=True,
    ).field()  # fmt: skip
    """RK4 steps of the plant per control period."""
    saturation_tol: float = Param(
        "saturation_tol", "saturation tolerance", "N", 0.0, MAX_FORCE, 0.1,
        "force shortfall counted as saturation",
    ).field()  # fmt: skip
    """A sample counts as saturated where the cables deliver a force farther than this from the
    controller's request [N] (0.1 N: 0.5 % of the 2 kg camera's weight; it moves the camera
    0.05 mm/s in a 1 ms period). Requests infeasible by less are rounding, not saturation."""

    def __post_init__(self) -> None:
        check_params(self)  # every value against its Param's range

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return 1.0 / self.rate_hz


@dataclass(frozen=True)
class Run:
    """One closed-loop run to simulate."""

    path: str
    """Name of the reference (``"optimal"``, ``"brachistochrone"``, ``"linear"``)."""
    reference: Trajectory
    """The planned trajectory to track."""
    controller: Controller
    """The tracking controller."""


@dataclass(frozen=True)
class SimResult:
    """One simulated run, sampled at the control instants."""

    path: str
    """The reference's name."""
    controller: str
    """The controller's name."""
    t: FloatArray
    """Control sample times, 0 to t_f + settle [s]. Shape (K,)."""
    p: FloatArray
    """True positions at the samples [m]. Shape (K, 3)."""
    v: FloatArray
    """True velocities [m/s]. Shape (K, 3)."""
    p_ref: FloatArray
    """Reference positions [m]. Shape (K, 3)."""
    v_ref: FloatArray
    """Reference velocities [m/s]. Shape (K, 3)."""
    tensions: FloatArray
    """Tensions applied over [t_k, t_k + dt) [N]. Shape (K, 4)."""
    shortfall: FloatArray
    """‖delivered − requested‖ net cable force at sample k [N]. Shape (K,)."""
    saturated: NDArray[np.bool_]
    """Whether sample k's shortfall exceeds ``SimSettings.saturation_tol``. Shape (K,)."""
    metrics: TrackingMetrics
    """SSE, MAE and the other figures of (3.1)."""

    @property
    def error(self) -> FloatArray:
        """e_k = ‖p_k − p_ref,k‖, Eq. (3.1) [m]. Shape (K,)."""
        return np.linalg.norm(self.p - self.p_ref, axis=1)


def reference_samples(reference: Trajectory, t: FloatArray, dt: float) -> FloatArray:
    """p_ref, v_ref at the samples and the mean reference acceleration over each period,
    (v_ref(t_k + dt) − v_ref(t_k))/dt — what a force held for the period must produce.
    The goal is held after the reference ends. Shape (K, 9).

    The splines are :meth:`Trajectory.interpolate`'s (cubic Hermite on (p, v) and on (v, a)),
    built as one six-column spline: the same numbers, half the cost."""
    from scipy.interpolate import CubicHermiteSpline  # scipy loads slowly: when needed

    k, r = len(t), reference
    tq = np.clip(np.concatenate([t, t + dt]), r.t[0], r.t[-1])
    pv = CubicHermiteSpline(r.t, np.hstack([r.p, r.v]), np.hstack([r.v, r.a]), axis=0)(tq)
    a_ff = (pv[k:, 3:] - pv[:k, 3:]) / dt
    return np.hstack([pv[:k], a_ff])


def simulate(
    robot: RobotParams,
    runs: Sequence[Run],
    plant: PlantParams | None = None,
    settings: SimSettings | None = None,
) -> list[SimResult]:
    """Simulate every run in closed loop, all at once, and measure its tracking error.

    Args:
        robot: the robot of the controller's model (the plant's mass differs by
            ``plant.mass_error``).
        runs: what to track with which controller.
        plant: disturbances and model error (default: wind, gust, +10 % mass, no noise).
        settings: control rate, settle time, plant substeps.
    """
    plant = plant or PlantParams()
    settings = settings or SimSettings()
    if not runs:
        return []
    names = list(CONTROLLERS)
    for r in runs:
        if r.controller.name not in names:
            raise InvalidParameterError(
                f"unknown controller {r.controller.name!r}; known: {', '.join(names)}"
            )
    n, dt = len(runs), settings.dt
    n_steps = [
        math.floor((r.reference.duration + settings.settle) / dt * (1 + 1e-12)) + 1 for r in runs
    ]
    n_chunks = -(-max(n_steps) // CHUNK)
    k_all = n_chunks * CHUNK  # every run padded to the longest; the padding is dropped
    t = np.arange(k_all) * dt
    sampled: dict[int, FloatArray] = {}  # one sampling per reference, shared by its runs
    for r in runs:
        if id(r.reference) not in sampled:
            sampled[id(r.reference)] = reference_samples(r.reference, t, dt)
    refs = np.stack([sampled[id(r.reference)] for r in runs])  # (n, K, 9)
    m_model = robot.mass
    m_true = robot.mass * (1.0 + plant.mass_error)
    params = np.stack(
        [
            np.concatenate(
                [
                    [names.index(r.controller.name)],
                    r.controller.gain_vector(),
                    [m_model, m_true],
                    plant.wind,
                    plant.gust,
                    [plant.gust_start, plant.gust_duration],
                ]
            )
            for r in runs
        ]
    )
    if plant.noise_std == 0.0:
        noise = np.zeros((n, k_all, 3))  # what std × N(0, 1) is, without drawing it
    else:  # one draw for the n runs: the same numbers as n draws in turn
        rng = np.random.default_rng(plant.seed)
        noise = plant.noise_std * rng.standard_normal((n, k_all, 3))

    x0 = np.concatenate([refs[:, 0, :3], np.zeros((n, 3))], axis=1)  # (n, 6)
    fn = mapped_kernel(robot, settings.rate_hz, settings.substeps, n)

    # CasADi's matrices are column-major: a (rows, n·CHUNK) input is an (n·CHUNK, rows) C
    # array; laid out chunk by chunk, each chunk's inputs are one contiguous block
    def by_chunk(a: FloatArray) -> FloatArray:  # (n, K, w) → (n_chunks, n·CHUNK, w)
        w = a.shape[-1]
        return np.ascontiguousarray(a.reshape(n, n_chunks, CHUNK, w).swapaxes(0, 1)).reshape(
            n_chunks, n * CHUNK, w
        )

    ref_c, noise_c = by_chunk(refs), by_chunk(noise)
    t_c = by_chunk(np.broadcast_to(t[None, :, None], (n, k_all, 1)))
    par = np.repeat(params, CHUNK, axis=0)  # the same in every chunk
    x, z = x0, np.zeros((n, STATE_SIZE))
    chunks = []
    for c in range(n_chunks):
        x, z, *outs = fn([x, z, ref_c[c], noise_c[c], t_c[c], par])
        chunks.append(outs)

    def by_run(parts: list[FloatArray], w: int) -> FloatArray:  # → (n, K, w)
        return np.stack(parts).reshape(n_chunks, n, CHUNK, w).swapaxes(0, 1).reshape(n, k_all, w)

    x_after = by_run([o[0] for o in chunks], 6)  # the state after each step
    T_all = by_run([o[1] for o in chunks], 4)
    short_all = by_run([o[2] for o in chunks], 1)[:, :, 0]

    results = []
    for j, r in enumerate(runs):
        k = n_steps[j]
        states = np.concatenate([x0[j][None, :], x_after[j, : k - 1]])
        tensions = T_all[j, :k]
        shortfall = short_all[j, :k]
        saturated = shortfall > settings.saturation_tol
        res_p, res_v = states[:, :3], states[:, 3:]
        p_ref, v_ref = refs[j, :k, :3], refs[j, :k, 3:6]
        err = np.linalg.norm(res_p - p_ref, axis=1)
        results.append(
            SimResult(
                path=r.path,
                controller=r.controller.name,
                t=t[:k],
                p=res_p,
                v=res_v,
                p_ref=p_ref,
                v_ref=v_ref,
                tensions=tensions,
                shortfall=shortfall,
                saturated=saturated,
                metrics=tracking_metrics(err, tensions, saturated),
            )
        )
    return results
