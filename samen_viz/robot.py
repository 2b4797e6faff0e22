"""Cable kinematics and dynamics of the suspended robot, Eqs. (2.1)–(2.2).

The end effector is a point mass at ``p`` hanging from straight massless cables. Cable i runs
from ``p`` to anchor ``a_i``; its unit vector ``u_i = (a_i − p)/L_i`` points from the end
effector to the anchor, so a tension ``T_i ≥ 0`` pulls the end effector along ``u_i``.

With cable lengths ``L(p)`` and their Jacobian ``J = ∂L/∂p`` (rows ``−u_iᵀ``), Eq. (2.1) with
M = m I, C = 0, G from gravity, Eq. (2.2), reads

    m p̈ = −Jᵀ T + m g + f_d,

where ``W = −Jᵀ = [u_1 … u_n]`` (3, n) is the wrench matrix: the net cable force is ``W T``.
All functions broadcast over leading dimensions of ``p``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from samen_viz.config import RobotParams
from samen_viz.errors import InvalidParameterError, WorkspaceError
from samen_viz.outcome import Code
from samen_viz.tension import TensionSolution, distribute_tensions
from samen_viz.trajectory import Trajectory

FloatArray = NDArray[np.float64]


def cable_vectors(robot: RobotParams, p: ArrayLike) -> FloatArray:
    """Vectors from the end effector to each anchor, a_i − p [m]. Shape (..., n, 3)."""
    p = np.asarray(p, dtype=float)
    return robot.anchors_world - p[..., None, :]


def cable_lengths(robot: RobotParams, p: ArrayLike) -> FloatArray:
    """Cable lengths L_i = ‖a_i − p‖ [m]. Shape (..., n)."""
    return np.linalg.norm(cable_vectors(robot, p), axis=-1)


def unit_vectors(robot: RobotParams, p: ArrayLike) -> FloatArray:
    """Unit vectors u_i from the end effector towards each anchor. Shape (..., n, 3)."""
    d = cable_vectors(robot, p)
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def jacobian(robot: RobotParams, p: ArrayLike) -> FloatArray:
    """Jacobian of the cable lengths, J = ∂L/∂p, rows −u_iᵀ, Eq. (2.1). Shape (..., n, 3)."""
    return -unit_vectors(robot, p)


def wrench_matrix(robot: RobotParams, p: ArrayLike) -> FloatArray:
    """W = −Jᵀ, whose columns are the u_i: the net cable force is W T. Shape (..., 3, n)."""
    return np.swapaxes(unit_vectors(robot, p), -1, -2)


def acceleration(
    robot: RobotParams,
    p: ArrayLike,
    tensions: ArrayLike,
    f_disturbance: ArrayLike = (0.0, 0.0, 0.0),
    mass: float | None = None,
) -> FloatArray:
    """End-effector acceleration p̈ = (−Jᵀ T + m g + f_d)/m, Eqs. (2.1)–(2.2) [m/s²].

    Args:
        robot: the robot.
        p: positions [m]. Shape (..., 3).
        tensions: cable tensions T [N]. Shape (..., n).
        f_disturbance: external force f_d on the end effector [N]. Shape (..., 3).
        mass: the mass to use [kg]; defaults to ``robot.mass`` (a plant may differ).

    Returns:
        Accelerations. Shape (..., 3).
    """
    m = robot.mass if mass is None else mass
    W = wrench_matrix(robot, p)
    force = np.einsum("...ij,...j->...i", W, np.asarray(tensions, dtype=float))
    return (force + np.asarray(f_disturbance, dtype=float)) / m + robot.gravity_world


def required_cable_force(
    robot: RobotParams,
    acc: ArrayLike,
    f_disturbance: ArrayLike = (0.0, 0.0, 0.0),
) -> FloatArray:
    """Net cable force W T that produces acceleration ``acc``: m p̈ − m g − f_d [N]."""
    acc = np.asarray(acc, dtype=float)
    return robot.mass * (acc - robot.gravity_world) - np.asarray(f_disturbance, dtype=float)


def static_tensions(
    robot: RobotParams,
    p: ArrayLike,
    f_disturbance: ArrayLike = (0.0, 0.0, 0.0),
) -> TensionSolution:
    """Least-norm tensions that hold the end effector at rest at ``p`` (p̈ = 0)."""
    p = np.asarray(p, dtype=float)
    f = required_cable_force(robot, np.zeros_like(p), f_disturbance)
    return distribute_tensions(wrench_matrix(robot, p), f, robot.tension_min, robot.tension_max)


def is_statically_feasible(robot: RobotParams, p: ArrayLike) -> NDArray[np.bool_]:
    """Whether the robot can hang at rest at ``p`` within its tension bounds. Shape (...)."""
    return static_tensions(robot, p).feasible


def in_box(robot: RobotParams, p: ArrayLike) -> NDArray[np.bool_]:
    """Whether ``p`` lies in the frame's box [x] × [y] × [floor, lowest anchor). Shape (...)."""
    p = np.asarray(p, dtype=float)
    lo, hi = robot.box_min, robot.box_max
    return (
        np.all(p >= lo, axis=-1) & np.all(p[..., :2] <= hi[:2], axis=-1) & (p[..., 2] < robot.top_z)
    )


def validate_point(robot: RobotParams, p: Sequence[float] | ArrayLike, name: str) -> FloatArray:
    """Check that ``p`` is a workspace point and return it as an array.

    Raises:
        WorkspaceError: if ``p`` is not three finite numbers, lies outside the frame's box, at
            or above the lowest anchor, below the floor, or where the robot cannot hang at rest
            within its tension bounds. The message names the value and the limit.
    """
    arr = np.asarray(p, dtype=float)
    if arr.shape != (3,):
        raise WorkspaceError(
            f"{name} must be three numbers (x, y, z) in m, got shape {arr.shape}",
            param=name,
            code=Code.INVALID,
        )
    if not np.all(np.isfinite(arr)):
        raise WorkspaceError(
            f"{name} must be finite, got {_fmt(arr)}", param=name, code=Code.INVALID
        )
    lo, hi = robot.box_min, robot.box_max
    for axis, label in enumerate("xy"):
        if not lo[axis] <= arr[axis] <= hi[axis]:
            raise WorkspaceError(
                f"{name} {label} = {arr[axis]:g} m is outside the frame, "
                f"which spans {lo[axis]:g} … {hi[axis]:g} m",
                param=name,
                code=Code.OUTSIDE_FRAME,
            )
    top = robot.top_z
    if arr[2] >= top:
        raise WorkspaceError(
            f"{name} z = {arr[2]:g} m is at or above {_anchor_level(robot)}; "
            f"the end effector hangs below it (z < {top:g})",
            param=name,
            code=Code.ABOVE_ANCHORS,
        )
    if arr[2] < robot.floor_z:
        raise WorkspaceError(
            f"{name} z = {arr[2]:g} m is below the floor at z = {robot.floor_z:g} m",
            param=name,
            code=Code.BELOW_FLOOR,
        )
    try:
        sol = static_tensions(robot, arr)
    except InvalidParameterError:  # the cables lie in one plane (z within rounding of 0)
        raise WorkspaceError(
            f"{name} z = {arr[2]:g} m is too close to {_anchor_level(robot)}: the cables are "
            f"flat there and cannot hold the weight within [{robot.tension_min:g}, "
            f"{robot.tension_max:g}] N",
            param=name,
            code=Code.ABOVE_ANCHORS,
        ) from None
    if not bool(sol.feasible):
        miss = float(sol.force_error)
        raise WorkspaceError(
            f"{name} {_fmt(arr)} m is out of reach: the robot cannot hang there with tensions in "
            f"[{robot.tension_min:g}, {robot.tension_max:g}] N (the nearest force it can make "
            f"misses the weight by {miss:.3g} N)",
            param=name,
            code=Code.OUT_OF_REACH,
        )
    return arr


BOUND_TOL = 1e-9
"""Relative excess over a bound that every exported sample stays within."""


def bound_excess(robot: RobotParams, traj: Trajectory) -> dict[str, float]:
    """How far a trajectory's samples leave the robot's bounds, relative; ≤ 0 when inside.

    ``speed``: the largest |v_i| over v_max, minus 1; ``box``: the largest distance outside
    the frame's box (or above the lowest anchor) over the box's largest side; ``tension``: the
    largest excess below T_min over T_min, or above T_max over T_max.
    """
    lo, hi = robot.box_min, robot.box_max
    outside = np.maximum(lo - traj.p, traj.p - hi)
    return {
        "speed": float(np.max(np.abs(traj.v))) / robot.v_max - 1.0,
        "box": float(np.max(outside)) / float(np.max(hi - lo)),
        "tension": max(
            float(np.max(robot.tension_min - traj.tensions)) / robot.tension_min,
            float(np.max(traj.tensions - robot.tension_max)) / robot.tension_max,
        ),
    }


def _anchor_level(robot: RobotParams) -> str:
    """The top of the box in words: "the anchor plane z = 0 m" when the anchors are level,
    else "the lowest anchor (z = 30 m)"."""
    a = robot.anchors_world
    if np.ptp(a[:, 2]) == 0.0:
        return f"the anchor plane z = {robot.top_z:g} m"
    return f"the lowest anchor (z = {robot.top_z:g} m)"


def _fmt(p: NDArray[np.float64]) -> str:
    return "(" + ", ".join(f"{x:g}" if math.isfinite(x) else str(x) for x in p) + ")"


def hold_tensions(
    robot: RobotParams,
    t: ArrayLike,
    p: ArrayLike,
    v: ArrayLike,
    f_disturbance: ArrayLike = (0.0, 0.0, 0.0),
) -> TensionSolution:
    """Zero-order-hold tensions that reproduce a sampled motion, Eq. (2.1).

    Tension sample k is held over [t_k, t_{k+1}), as a digital drive applies it. It is chosen
    so that the held force changes the velocity exactly as the motion does,
    ``W(p_mid) T_k = m (v_{k+1} − v_k)/Δt_k − m g − f_d``, with W taken at the interval's
    Hermite midpoint (second-order accurate). A bang-bang switch inside an interval is so
    averaged, which keeps the tensions inside their (convex) bounds. The last sample holds
    the end point at rest.

    Args:
        robot: the robot.
        t: sample times [s]. Shape (N,).
        p: positions [m]. Shape (N, 3).
        v: velocities [m/s]. Shape (N, 3).
        f_disturbance: external force the motion accounts for [N]. Shape (3,).

    Returns:
        Tensions of shape (N, 4) with their feasibility; ``force_error`` is nonzero only where
        an interval's mean force lies outside what the bounded cables can make.
    """
    t = np.asarray(t, dtype=float)
    p = np.asarray(p, dtype=float)
    v = np.asarray(v, dtype=float)
    dt = np.diff(t)[:, None]
    p_mid = 0.5 * (p[:-1] + p[1:]) + (v[:-1] - v[1:]) * dt / 8.0
    mean_acc = np.diff(v, axis=0) / dt
    f = required_cable_force(robot, np.concatenate([mean_acc, np.zeros((1, 3))]), f_disturbance)
    W = wrench_matrix(robot, np.concatenate([p_mid, p[-1:]]))
    return distribute_tensions(W, f, robot.tension_min, robot.tension_max)
