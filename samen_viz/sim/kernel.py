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
:mod:`samen_viz.cables`); the nearest-force search of step 2, most of the step's arithmetic,
sits behind a branch and runs only on infeasible samples. The step is chained over a chunk of
steps (``mapaccum``) and compiled to native code by :mod:`samen_viz.native` when a C compiler
is on the PATH (about 1.5 s the first time; later processes load it from the user's private
cache); without one it runs in CasADi's virtual machine, several times slower. Runs map over
one call a chunk (:func:`mapped_kernel`), fed NumPy arrays without conversion
(:class:`ColumnCall`). Gains, masses and disturbances are run-time inputs: changing them
never recompiles.
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Sequence
from functools import lru_cache

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from samen_viz import cables
from samen_viz.config import RobotParams
from samen_viz.control import CONTROLLERS
from samen_viz.control.base import N_GAINS, STATE_SIZE, LawInputs
from samen_viz.errors import InvalidParameterError
from samen_viz.native import NativeFunction, compiler_available, native

FloatArray = NDArray[np.float64]

CHUNK = 100
"""Control steps per call of the compiled kernel."""


def _det3(a: ca.SX, b: ca.SX, c: ca.SX) -> ca.SX:
    return ca.dot(a, ca.cross(b, c))


def feasible_tensions(
    cols: list[ca.SX], f: ca.SX, t_min: float, t_max: float
) -> tuple[ca.SX, ca.SX]:
    """The exact tension distribution of :mod:`samen_viz.tension` in CasADi symbols, for a
    request the cables can meet: the minimum-norm solution T_p = Wᵀ(W Wᵀ)⁻¹ f moved along the
    null vector n of W into [T_min, T_max]. Returns those tensions and a 0/1 flag that is 1
    when they exist (the request is feasible)."""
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
    return t_ok, feasible


def nearest_tensions(
    cols: list[ca.SX], f: ca.SX, t_min: float, t_max: float, fallback: ca.SX
) -> ca.SX:
    """Tensions in [T_min, T_max] whose force is nearest to an infeasible request, in CasADi
    symbols: the best of every face, edge and vertex candidate of the zonotope, as in
    :func:`samen_viz.tension.nearest_tensions`; ``fallback`` where no candidate has a finite
    distance (a non-finite request). (4,)"""
    W = ca.horzcat(*cols)
    best_d, best_t = ca.inf, fallback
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
    return best_t


def symbolic_distribution(
    cols: list[ca.SX], f: ca.SX, t_min: float, t_max: float
) -> tuple[ca.SX, ca.SX, ca.SX]:
    """The tension distribution of :mod:`samen_viz.tension` in CasADi symbols, in one
    expression (both branches evaluated; the kernel branches instead, see :func:`_build_step`).

    Returns the tensions (:func:`feasible_tensions` when the request is feasible, else
    :func:`nearest_tensions`: the nearest achievable force), a 0/1 flag that is 1 when the
    request was infeasible, and the shortfall ‖W T − f‖ between the force delivered and the
    one requested [N].
    """
    t_ok, feasible = feasible_tensions(cols, f, t_min, t_max)
    T = ca.if_else(feasible, t_ok, nearest_tensions(cols, f, t_min, t_max, t_ok))
    return T, 1 - feasible, ca.norm_2(ca.horzcat(*cols) @ T - f)


N_PARAMS = 1 + N_GAINS + 2 + 3 + 3 + 2
"""[controller index, gains…, mass_model, mass_true, wind (3), gust (3), gust start, length]."""


def _build_step(robot: RobotParams, dt: float, substeps: int) -> ca.Function:
    """One control period as a CasADi MX function of three SX pieces: the control law and the
    feasible tension distribution at the measured position (``request``), the nearest
    achievable force when the request is infeasible (``nearest``), and the plant (``plant``).
    ``nearest`` — three quarters of the step's arithmetic — runs only on infeasible samples
    (a short-circuiting switch); the results equal those of the one-expression form
    (:func:`symbolic_distribution`), which evaluates both branches."""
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
    t_min, t_max = robot.tension_min, robot.tension_max

    # 1. the controller's request and its exact distribution, at the measured position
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
    force, z_law = ca.DM.zeros(3), z
    for index, cls in enumerate(CONTROLLERS.values()):
        out = cls().law(inputs)
        force = ca.if_else(which == index, out.force, force)
        z_law = ca.if_else(which == index, out.z_next, z_law)
    cols = cables.unit_vectors(robot, p_meas)
    t_ok, feasible = feasible_tensions(cols, force, t_min, t_max)
    request = ca.Function(
        "request", [x, z, ref, noise, par], [ca.horzcat(*cols), force, z_law, t_ok, feasible]
    )

    # 2. the nearest achievable force, only when the request is infeasible
    W_s, f_s, t_s = ca.SX.sym("W", 3, 4), ca.SX.sym("f", 3), ca.SX.sym("t_ok", 4)
    cols_s = [W_s[:, i] for i in range(4)]
    met = ca.Function("met", [W_s, f_s, t_s], [t_s])
    nearest = ca.Function(
        "nearest", [W_s, f_s, t_s], [nearest_tensions(cols_s, f_s, t_min, t_max, t_s)]
    )
    distribute = ca.Function.if_else("distribute", met, nearest)

    # 3. the plant: m_true p̈ = W(p) T + m_true g + f_d(t), Eq. (2.1), RK4 substeps
    T_s, feas_s, z_law_s = ca.SX.sym("T", 4), ca.SX.sym("feasible"), ca.SX.sym("z_law", STATE_SIZE)
    z_next = ca.if_else(1 - feas_s, z, z_law_s)  # conditional integration (anti-windup)

    def f_dist(time: ca.SX) -> ca.SX:
        phase = (time - g_start) / g_len
        inside = ca.logic_and(phase >= 0, phase <= 1)
        return wind + ca.if_else(inside, 0.5 * (1 - ca.cos(2 * math.pi * phase)), 0) * gust

    def rhs(state: ca.SX, time: ca.SX) -> ca.SX:
        acc = cables.acceleration(robot, state[:3], T_s, f_dist(time), m_true)
        return ca.vertcat(state[3:], acc)

    h = dt / substeps
    xn, tn = x, t
    for _ in range(substeps):
        k1 = rhs(xn, tn)
        k2 = rhs(xn + h / 2 * k1, tn + h / 2)
        k3 = rhs(xn + h / 2 * k2, tn + h / 2)
        k4 = rhs(xn + h * k3, tn + h)
        xn, tn = xn + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), tn + h
    plant = ca.Function(
        "plant",
        [x, z, z_law_s, T_s, feas_s, W_s, f_s, t, par],
        [xn, z_next, ca.norm_2(W_s @ T_s - f_s)],
    )

    xm, zm = ca.MX.sym("x", 6), ca.MX.sym("z", STATE_SIZE)
    refm, noisem = ca.MX.sym("ref", 9), ca.MX.sym("noise", 3)
    tm, parm = ca.MX.sym("t"), ca.MX.sym("par", N_PARAMS)
    W, f, zl, tk, feas = request(xm, zm, refm, noisem, parm)
    T = distribute(feas, W, f, tk)
    xn_m, zn_m, short = plant(xm, zm, zl, T, feas, W, f, tm, parm)
    return ca.Function(
        "step",
        [xm, zm, refm, noisem, tm, parm],
        [xn_m, zn_m, T, short],
        ["x", "z", "ref", "noise", "t", "par"],
        ["x_next", "z_next", "T", "shortfall"],
    )


def _build_chunk(robot: RobotParams, dt: float, substeps: int) -> ca.Function:
    """CHUNK steps chained (``mapaccum``), with the state after the last one as the first
    outputs, so that chunks chain in turn (see :func:`mapped_kernel`)."""
    step = _build_step(robot, dt, substeps)
    acc = step.mapaccum("steps", CHUNK, 2, {})
    ins = [ca.MX.sym(n, *step.size_in(i)) for i, n in enumerate(step.name_in())]
    ins[2:] = [ca.MX.sym(n, step.size1_in(i + 2), CHUNK) for i, n in enumerate(step.name_in()[2:])]
    xs, zs, Ts, shorts = acc(*ins)
    return ca.Function(
        "chunk",
        ins,
        [xs[:, -1], zs[:, -1], xs, Ts, shorts],
        step.name_in(),
        ["x_last", "z_last", "x_next", "T", "shortfall"],
    )


@lru_cache(maxsize=8)
def compiled_step(
    robot: RobotParams, rate_hz: float, substeps: int, jit: bool | None = None
) -> NativeFunction:
    """CHUNK closed-loop steps for a robot and clocks (:func:`_build_chunk`), as native code
    (see :mod:`samen_viz.native`: compiled in a private folder, cached on disk, loaded by the
    next process), built once per process. ``jit=False`` keeps CasADi's virtual machine."""
    chunk = _build_chunk(robot, 1.0 / rate_hz, substeps)
    if jit is False:
        return NativeFunction(chunk, "vm", 0.0, None, "compilation turned off")
    built = native(chunk, flags=("-O1",))
    if built.source == "vm" and built.reason and compiler_available():
        warnings.warn(
            f"compiling the simulation kernel failed ({built.reason}); using CasADi's "
            "virtual machine (several times slower)",
            RuntimeWarning,
            stacklevel=2,
        )
    return built


def kernel(
    robot: RobotParams, rate_hz: float, substeps: int, jit: bool | None = None
) -> ca.Function:
    """The compiled chunk (CHUNK steps a call) for a robot and clocks."""
    return compiled_step(robot, rate_hz, substeps, jit).function


class ColumnCall:
    """A CasADi function evaluated on NumPy arrays without converting them to and from
    CasADi matrices (for large inputs the conversions cost more than the kernel): input i is
    the function's dense (rows, cols) input in column-major order, a C array of cols × rows
    values (any shape); output i comes back as a (cols, rows) C array — the transpose of
    CasADi's matrix. The layout is read once (each query of a CasADi function costs
    microseconds); a call makes its own buffer, so calls from several threads do not mix.

    Raises:
        InvalidParameterError: (construction) for a function with a sparse input or output.
    """

    def __init__(self, fn: ca.Function) -> None:
        sides = (("input", fn.n_in(), fn.sparsity_in), ("output", fn.n_out(), fn.sparsity_out))
        for kind, n, sparsity in sides:
            for i in range(n):
                if not sparsity(i).is_dense():
                    raise InvalidParameterError(f"{kind} {i} of {fn.name()} is sparse")
        self.function = fn
        """The CasADi function."""
        self._name = fn.name()
        self._in = [(fn.name_in(i), fn.size1_in(i), fn.size2_in(i)) for i in range(fn.n_in())]
        self._out = [(fn.size2_out(i), fn.size1_out(i)) for i in range(fn.n_out())]

    def __call__(self, inputs: Sequence[np.ndarray]) -> list[FloatArray]:
        """The outputs for ``inputs``, as described above.

        Raises:
            InvalidParameterError: for a wrong number of inputs or an input of the wrong size.
        """
        if len(inputs) != len(self._in):
            raise InvalidParameterError(
                f"{self._name} takes {len(self._in)} inputs, got {len(inputs)}"
            )
        buf, evaluate = self.function.buffer()
        kept = []
        for i, (a, (name, rows, cols)) in enumerate(zip(inputs, self._in, strict=True)):
            arr = np.ascontiguousarray(a, dtype=np.float64)
            if arr.size != rows * cols:
                raise InvalidParameterError(
                    f"input {name!r} of {self._name} needs {rows * cols} values "
                    f"({rows} × {cols}), got {arr.size}"
                )
            buf.set_arg(i, memoryview(arr))
            kept.append(arr)  # alive until the call is done
        outs = [np.empty(shape) for shape in self._out]
        for i, o in enumerate(outs):
            buf.set_res(i, memoryview(o))
        evaluate()
        return outs


def call_columns(fn: ca.Function, inputs: Sequence[np.ndarray]) -> list[FloatArray]:
    """``fn`` evaluated on NumPy arrays in its column-major layout (:class:`ColumnCall`).

    Raises:
        InvalidParameterError: for a sparse input or output, a wrong number of inputs or an
            input of the wrong size.
    """
    return ColumnCall(fn)(inputs)


@lru_cache(maxsize=32)
def mapped_kernel(
    robot: RobotParams, rate_hz: float, substeps: int, n_runs: int, jit: bool | None = None
) -> ColumnCall:
    """The compiled chunk for ``n_runs`` independent runs in one call (``map``; built in
    about a millisecond, once per run count), called on NumPy arrays (:class:`ColumnCall`):
    inputs x (6, n_runs) and z (STATE_SIZE, n_runs), run j's per-step inputs in columns
    j·CHUNK … (j+1)·CHUNK − 1; outputs each run's last state (6, n_runs) and (STATE_SIZE,
    n_runs), then the states after every step (6, n_runs·CHUNK), the tensions (4,
    n_runs·CHUNK) and the shortfalls (1, n_runs·CHUNK) in the same layout. (Chaining the
    chunks in CasADi too, ``mapaccum``, would cost 1–25 ms to build for each horizon length:
    the chunks are chained by the caller.)"""
    return ColumnCall(kernel(robot, rate_hz, substeps, jit).map(n_runs))
