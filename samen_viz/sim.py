"""Closed-loop simulation: a controller tracking a planned trajectory on a plant that differs
from the controller's model, Eqs. (2.1) and (3.1).

Each control period (default 1 ms, zero-order hold):

1. the controller measures the position (with optional Gaussian noise; the velocity comes
   noise-free from the winch encoders) and asks for a net cable force;
2. the tension distribution turns the request into tensions within [T_min, T_max] at the
   *measured* position; when no such tensions exist, the nearest achievable force is applied
   and the sample counts as saturated;
3. the plant integrates the true dynamics m_true p̈ = W(p) T + m_true g + f_d(t) with RK4
   substeps, f_d being a steady wind plus a gust.

Speed. One step — controller, exact tension distribution with its nearest-force fallback,
RK4 — is built once in CasADi symbols for every registered controller, chained over a chunk of
steps (``mapaccum``) and mapped over the runs, then compiled to native code when a C compiler
is on the PATH (about 1.5 s the first time; later processes load it from the user's private
cache, :mod:`samen_viz.native`); without one it runs in CasADi's virtual machine, several
times slower. Gains, masses and disturbances are run-time inputs: changing
them never recompiles.
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from samen_viz.config import RobotParams
from samen_viz.control import CONTROLLERS
from samen_viz.control.base import N_GAINS, STATE_SIZE, Controller, LawInputs
from samen_viz.errors import InvalidParameterError
from samen_viz.metrics import TrackingMetrics, tracking_metrics
from samen_viz.native import NativeFunction, compiler_available, native
from samen_viz.trajectory import Trajectory
from samen_viz.validate import check_number, check_vector

FloatArray = NDArray[np.float64]

CHUNK = 100
"""Control steps per call of the compiled kernel."""

MIN_RATE, MAX_RATE = 100.0, 10_000.0
"""Control rates accepted [Hz]: below 100 Hz the default gains are unstable, above 10 kHz a
run takes seconds."""

MAX_TIME = 10.0
"""Longest settle time, and latest gust start and duration [s]."""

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


@dataclass(frozen=True)
class SimSettings:
    """The simulation's clocks."""

    rate_hz: float = 1000.0
    """Control rate [Hz]."""
    settle: float = 0.2
    """How long the goal is held after the reference ends [s]."""
    substeps: int = 2
    """RK4 steps of the plant per control period."""
    saturation_tol: float = 0.1
    """A sample counts as saturated where the cables deliver a force farther than this from the
    controller's request [N] (0.1 N: 0.5 % of the 2 kg camera's weight; it moves the camera
    0.05 mm/s in a 1 ms period). Requests infeasible by less are rounding, not saturation."""

    def __post_init__(self) -> None:
        check_number("control rate", self.rate_hz, MIN_RATE, MAX_RATE, "Hz")
        check_number("settle time", self.settle, 0.0, MAX_TIME, "s")
        check_number("substeps", self.substeps, 1, 20, integer=True)
        check_number("saturation_tol", self.saturation_tol, 0.0, MAX_FORCE, "N")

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


# --------------------------------------------------------------------------------------------
# the symbolic step
# --------------------------------------------------------------------------------------------


def _wrench(robot: RobotParams, p: ca.SX) -> list[ca.SX]:
    cols = []
    for anchor in robot.anchors_world:
        d = ca.DM(anchor) - p
        cols.append(d / ca.norm_2(d))
    return cols


def _det3(a: ca.SX, b: ca.SX, c: ca.SX) -> ca.SX:
    return ca.dot(a, ca.cross(b, c))


def symbolic_distribution(
    cols: list[ca.SX], f: ca.SX, t_min: float, t_max: float
) -> tuple[ca.SX, ca.SX, ca.SX]:
    """The tension distribution of :mod:`samen_viz.tension` in CasADi symbols.

    Returns the tensions, a 0/1 flag that is 1 when the request was infeasible (the
    tensions then produce the nearest achievable force: the best of every face, edge and
    vertex candidate of the zonotope, as in :func:`samen_viz.tension.nearest_tensions`), and
    the shortfall ‖W T − f‖ between the force delivered and the one requested [N].
    """
    W = ca.horzcat(*cols)
    n = ca.vertcat(
        _det3(cols[1], cols[2], cols[3]),
        -_det3(cols[0], cols[2], cols[3]),
        _det3(cols[0], cols[1], cols[3]),
        -_det3(cols[0], cols[1], cols[2]),
    )
    n = n / ca.norm_2(n)
    tp = W.T @ (ca.inv(W @ W.T) @ f)
    lo, hi = -ca.inf, ca.inf
    for i in range(4):
        b1, b2 = (t_min - tp[i]) / n[i], (t_max - tp[i]) / n[i]
        lo, hi = ca.fmax(lo, ca.fmin(b1, b2)), ca.fmin(hi, ca.fmax(b1, b2))
    feasible = lo <= hi + 1e-9 * max(abs(t_max), 1.0)
    t_ok = ca.fmin(ca.fmax(tp + ca.fmin(ca.fmax(0.0, lo), ca.fmax(lo, hi)) * n, t_min), t_max)

    best_d, best_t = ca.inf, t_ok
    for k in (0, 1, 2):
        for free in itertools.combinations(range(4), k):
            fixed = [i for i in range(4) if i not in free]
            for bits in itertools.product((t_min, t_max), repeat=len(fixed)):
                T: list[ca.SX | float] = [0.0] * 4
                for i, b in zip(fixed, bits, strict=True):
                    T[i] = b
                r = f - sum(cols[i] * T[i] for i in fixed)
                valid: ca.SX | int = 1
                if k == 1:
                    (j,) = free
                    T[j] = ca.dot(cols[j], r)  # unit columns: the 1-D least squares
                    valid = ca.logic_and(T[j] >= t_min, T[j] <= t_max)
                elif k == 2:
                    i1, i2 = free
                    c12 = ca.dot(cols[i1], cols[i2])
                    r1, r2 = ca.dot(cols[i1], r), ca.dot(cols[i2], r)
                    det = 1.0 - c12 * c12
                    T[i1], T[i2] = (r1 - c12 * r2) / det, (r2 - c12 * r1) / det
                    valid = ca.logic_and(
                        ca.logic_and(T[i1] >= t_min, T[i1] <= t_max),
                        ca.logic_and(T[i2] >= t_min, T[i2] <= t_max),
                    )
                cand = ca.vertcat(*T)
                d = ca.if_else(valid, ca.sumsqr(W @ cand - f), ca.inf)
                better = d < best_d
                best_t, best_d = ca.if_else(better, cand, best_t), ca.if_else(better, d, best_d)
    T = ca.if_else(feasible, t_ok, best_t)
    return T, 1 - feasible, ca.norm_2(W @ T - f)


N_PARAMS = 1 + N_GAINS + 2 + 3 + 3 + 2
"""[controller index, gains…, mass_model, mass_true, wind (3), gust (3), gust start, length]."""


def _build_step(robot: RobotParams, dt: float, substeps: int) -> ca.Function:
    x = ca.SX.sym("x", 6)
    z = ca.SX.sym("z", STATE_SIZE)
    ref = ca.SX.sym("ref", 9)  # p_ref, v_ref, a_ff
    noise = ca.SX.sym("noise", 3)
    t = ca.SX.sym("t")
    par = ca.SX.sym("par", N_PARAMS)
    which, gains = par[0], par[1 : 1 + N_GAINS]
    m_model, m_true = par[1 + N_GAINS], par[2 + N_GAINS]
    wind, gust = par[3 + N_GAINS : 6 + N_GAINS], par[6 + N_GAINS : 9 + N_GAINS]
    g_start, g_len = par[9 + N_GAINS], par[10 + N_GAINS]
    g = ca.DM(robot.gravity_world)

    p_meas = x[:3] + noise
    inputs = LawInputs(
        e=ref[:3] - p_meas,
        de=ref[3:6] - x[3:],
        z=z,
        feedforward=m_model * (ref[6:9] - g),
        mass_model=m_model,  # type: ignore[arg-type]
        gains=gains,
        dt=dt,
    )
    force, z_next = ca.DM.zeros(3), z
    for index, cls in enumerate(CONTROLLERS.values()):
        out = cls().law(inputs)
        force = ca.if_else(which == index, out.force, force)
        z_next = ca.if_else(which == index, out.z_next, z_next)

    T, infeasible, shortfall = symbolic_distribution(
        _wrench(robot, p_meas), force, robot.tension_min, robot.tension_max
    )
    z_next = ca.if_else(infeasible, z, z_next)  # conditional integration (anti-windup)

    def f_dist(time: ca.SX) -> ca.SX:
        phase = (time - g_start) / g_len
        inside = ca.logic_and(phase >= 0, phase <= 1)
        return wind + ca.if_else(inside, 0.5 * (1 - ca.cos(2 * math.pi * phase)), 0) * gust

    def rhs(state: ca.SX, time: ca.SX) -> ca.SX:
        acc = (ca.horzcat(*_wrench(robot, state[:3])) @ T + f_dist(time)) / m_true + g
        return ca.vertcat(state[3:], acc)

    h = dt / substeps
    xn, tn = x, t
    for _ in range(substeps):
        k1 = rhs(xn, tn)
        k2 = rhs(xn + h / 2 * k1, tn + h / 2)
        k3 = rhs(xn + h / 2 * k2, tn + h / 2)
        k4 = rhs(xn + h * k3, tn + h)
        xn, tn = xn + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), tn + h
    return ca.Function(
        "step",
        [x, z, ref, noise, t, par],
        [xn, z_next, T, shortfall],
        ["x", "z", "ref", "noise", "t", "par"],
        ["x_next", "z_next", "T", "shortfall"],
    )


@lru_cache(maxsize=8)
def compiled_step(
    robot: RobotParams, rate_hz: float, substeps: int, jit: bool | None = None
) -> NativeFunction:
    """One closed-loop step for a robot and clocks, as native code (see :mod:`samen_viz.native`:
    compiled in a private folder, cached on disk, loaded by the next process), built once per
    process. ``jit=False`` keeps CasADi's virtual machine."""
    step = _build_step(robot, 1.0 / rate_hz, substeps)
    if jit is False:
        return NativeFunction(step, "vm", 0.0, None, "compilation turned off")
    built = native(step, flags=("-O1",))
    if built.source == "vm" and built.reason and compiler_available():
        warnings.warn(
            f"compiling the simulation kernel failed ({built.reason}); using CasADi's "
            "virtual machine (several times slower)",
            RuntimeWarning,
            stacklevel=2,
        )
    return built


@lru_cache(maxsize=8)
def kernel(robot: RobotParams, rate_hz: float, substeps: int, jit: bool | None = None):
    """The chunked closed-loop kernel (CHUNK steps a call) for a robot and clocks."""
    return compiled_step(robot, rate_hz, substeps, jit).function.mapaccum("chunk", CHUNK, 2, {})


# --------------------------------------------------------------------------------------------
# running it
# --------------------------------------------------------------------------------------------


def reference_samples(reference: Trajectory, t: FloatArray, dt: float) -> FloatArray:
    """p_ref, v_ref at the samples and the mean reference acceleration over each period,
    (v_ref(t_k + dt) − v_ref(t_k))/dt — what a force held for the period must produce.
    The goal is held after the reference ends. Shape (K, 9)."""
    k = len(t)
    both = reference.interpolate(np.minimum(np.concatenate([t, t + dt]), reference.t[-1]))
    a_ff = (both.v[k:] - both.v[:k]) / dt
    return np.hstack([both.p[:k], both.v[:k], a_ff])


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
    dt = settings.dt
    n_steps = [
        math.floor((r.reference.duration + settings.settle) / dt * (1 + 1e-12)) + 1 for r in runs
    ]
    k_max = max(n_steps)
    n_chunks = -(-k_max // CHUNK)
    k_all = n_chunks * CHUNK
    t = np.arange(k_all) * dt
    refs = [reference_samples(r.reference, t, dt) for r in runs]
    m_model = robot.mass
    m_true = robot.mass * (1.0 + plant.mass_error)
    params = []
    for r in runs:
        if r.controller.name not in names:
            raise InvalidParameterError(
                f"unknown controller {r.controller.name!r}; known: {', '.join(names)}"
            )
        params.append(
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
        )
    rng = np.random.default_rng(plant.seed)
    noise = [plant.noise_std * rng.standard_normal((k_all, 3)) for _ in runs]

    n = len(runs)
    fn = kernel(robot, settings.rate_hz, settings.substeps).map(n)
    x = np.stack([np.concatenate([ref[0, :3], np.zeros(3)]) for ref in refs], axis=1)
    z = np.zeros((STATE_SIZE, n))
    xs, Ts, shorts = [], [], []
    for c in range(n_chunks):
        sl = slice(c * CHUNK, (c + 1) * CHUNK)
        out = fn(
            x,
            z,
            np.hstack([ref[sl].T for ref in refs]),
            np.hstack([w[sl].T for w in noise]),
            np.tile(t[sl], n)[None, :],
            np.hstack([np.tile(p[:, None], (1, CHUNK)) for p in params]),
        )
        x_chunk = np.asarray(out[0]).reshape(6, n, CHUNK)
        xs.append(x_chunk)
        Ts.append(np.asarray(out[2]).reshape(4, n, CHUNK))
        shorts.append(np.asarray(out[3]).reshape(n, CHUNK))
        x, z = x_chunk[:, :, -1], np.asarray(out[1]).reshape(STATE_SIZE, n, CHUNK)[:, :, -1]
    x_after = np.concatenate(xs, axis=2)  # state after each step
    T_all = np.concatenate(Ts, axis=2)
    short_all = np.concatenate(shorts, axis=1)

    results = []
    for j, r in enumerate(runs):
        k = n_steps[j]
        x0 = np.concatenate([refs[j][0, :3], np.zeros(3)])
        states = np.concatenate([x0[:, None], x_after[:, j, : k - 1]], axis=1).T
        tensions = T_all[:, j, :k].T
        shortfall = short_all[j, :k]
        saturated = shortfall > settings.saturation_tol
        res_p, res_v = states[:, :3], states[:, 3:]
        p_ref, v_ref = refs[j][:k, :3], refs[j][:k, 3:6]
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
