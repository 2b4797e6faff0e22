"""The closed-loop step, compiled: controller, exact tension distribution and plant in one
native function, Eqs. (2.1) and (3.1).

One control period (zero-order hold):

1. the controller measures the position (with optional Gaussian noise; the velocity comes
   noise-free from the winch encoders) and asks for a net cable force;
2. the tension distribution turns the request into tensions within [T_min, T_max] at the
   *measured* position; when no such tensions exist, the nearest achievable force is applied
   (the shortfall is an output: :mod:`samen_viz.sim.run` counts a sample as saturated by it);
3. the plant integrates the true dynamics m_true p̈ = W(p) T + m_true g + f_d(t) with RK4
   substeps, f_d being a steady wind plus a gust.

The step is built once in CasADi symbols for every registered controller (the cable model of
:mod:`samen_viz.cables`), chained over a chunk of steps (``mapaccum``), and compiled to native
code by :mod:`samen_viz.native` when a C compiler is on the PATH (about 1.5 s the first time;
later processes load it from the user's private cache); without one it runs in CasADi's
virtual machine, several times slower. Gains, masses and disturbances are run-time inputs:
changing them never recompiles.
"""

from __future__ import annotations

import itertools
import math
import warnings
from functools import lru_cache

import casadi as ca

from samen_viz import cables
from samen_viz.config import RobotParams
from samen_viz.control import CONTROLLERS
from samen_viz.control.base import N_GAINS, STATE_SIZE, LawInputs
from samen_viz.native import NativeFunction, compiler_available, native

CHUNK = 100
"""Control steps per call of the compiled kernel."""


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
        cables.unit_vectors(robot, p_meas), force, robot.tension_min, robot.tension_max
    )
    z_next = ca.if_else(infeasible, z, z_next)  # conditional integration (anti-windup)

    def f_dist(time: ca.SX) -> ca.SX:
        phase = (time - g_start) / g_len
        inside = ca.logic_and(phase >= 0, phase <= 1)
        return wind + ca.if_else(inside, 0.5 * (1 - ca.cos(2 * math.pi * phase)), 0) * gust

    def rhs(state: ca.SX, time: ca.SX) -> ca.SX:
        acc = cables.acceleration(robot, state[:3], T, f_dist(time), m_true)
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
