"""How much force the cables have to spare: the capacity margin of the available force set.

At a point p the bounded cables can make any net force of the *available force set*

    A(p) = {W(p) T : T_min ≤ T ≤ T_max},

a zonotope in ℝ³ (the sum of the four segments [T_min, T_max] u_i). To hang at rest the
cables must make f_0 = −m g − f_d (Eq. (2.1) with p̈ = 0). The **capacity margin** (Guay,
Cardou, Cruz-Ruiz and Caro, "Measuring how well a structure supports varying external
wrenches", 2014; also Ruiz et al., IEEE/ASME T-Mech 2017) is the signed distance from f_0 to
the boundary of A: positive inside, the radius of the largest ball of extra force — in any
direction — the cables can still add, [N].

The facets of A are found by the hyperplane shifting method (Bouchard, Moore and Gosselin,
"On the ability of a cable-driven robot to generate a prescribed set of wrenches", 2010;
Gouttefarde and Krut 2010): in ℝ³ each facet is spanned by two generators, so its normal is
c = ± u_i × u_j / ‖u_i × u_j‖ for a pair (i, j), and A's extent along c is its support

    h(c) = Σ_k max(c·u_k T_min, c·u_k T_max).

The margin is min over the twelve facets of h(c) − c·f_0. Outside A this is minus the largest
facet violation, a lower bound on the distance to A (the sign alone says whether the robot can
hang there). Exact, closed form, vectorized over points.

Where the cables are parallel — numerically, a point some 10¹⁴ m away, where every u_i × u_j
vanishes — A has no facet: it is a segment along the common direction, and the margin is
minus the exact distance from f_0 to that segment (never +∞: a set without interior leaves no
room for extra force). Where the geometry is not finite (a point ~10¹⁵⁴ m away overflows) the
margin is NaN: there is no number to give.
"""

from __future__ import annotations

import itertools
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from samen_viz.config import RobotParams
from samen_viz.errors import InvalidParameterError
from samen_viz.robot import cable_lengths, required_cable_force, wrench_matrix

FloatArray = NDArray[np.float64]


def facet_normals(W: ArrayLike) -> FloatArray:
    """Unit normals ±u_i × u_j of the facets of the zonotope spanned by W's columns.

    Args:
        W: wrench matrices, columns the cable unit vectors. Shape (..., 3, n).

    Returns:
        Normals, both signs of every pair (i < j). Shape (..., n(n−1), 3). A pair of parallel
        columns (no facet) has a zero normal, which spans no facet and constrains nothing.
    """
    W = np.asarray(W, dtype=float)
    n = W.shape[-1]
    pairs = list(itertools.combinations(range(n), 2))
    c = np.stack([np.cross(W[..., :, i], W[..., :, j]) for i, j in pairs], axis=-2)
    norm = np.linalg.norm(c, axis=-1, keepdims=True)
    c = np.where(norm > 1e-12, c / np.where(norm > 1e-12, norm, 1.0), 0.0)
    return np.concatenate([c, -c], axis=-2)


def force_margin(W: ArrayLike, force: ArrayLike, t_min: float, t_max: float) -> FloatArray:
    """Signed distance of a required net cable force from the boundary of {W T : T ∈ box} [N].

    Args:
        W: wrench matrices. Shape (..., 3, n).
        force: the net cable force to make [N]. Shape (..., 3).
        t_min, t_max: the tension bounds [N].

    Returns:
        The margin: > 0 inside (room for that much extra force in every direction), < 0 where
        the force cannot be made; finite, or NaN where W or the force is not. Shape (...).
    """
    W = np.asarray(W, dtype=float)
    f = np.asarray(force, dtype=float)
    c = facet_normals(W)  # (..., F, 3)
    proj = np.einsum("...fi,...ik->...fk", c, W)  # c·u_k, (..., F, n)
    support = np.sum(np.maximum(proj * t_min, proj * t_max), axis=-1)
    slack = support - np.einsum("...fi,...i->...f", c, f)
    degenerate = np.all(c == 0.0, axis=-1)  # (..., F)
    with np.errstate(invalid="ignore"):  # every facet degenerate: replaced just below
        margin = np.min(np.where(degenerate, np.inf, slack), axis=-1)
    no_facet = np.all(degenerate, axis=-1)
    if np.any(no_facet):
        margin = np.where(no_facet, _segment_margin(W, f, t_min, t_max), margin)
    finite = np.all(np.isfinite(W), axis=(-2, -1)) & np.all(np.isfinite(f), axis=-1)
    return np.where(finite, margin, np.nan)


def _segment_margin(W: FloatArray, f: FloatArray, t_min: float, t_max: float) -> FloatArray:
    """Minus the distance from ``f`` to {W T : T ∈ box} when W's columns are parallel: that
    set is the segment {s u : s_lo ≤ s ≤ s_hi} along u, the first column [N]. Shape (...)."""
    u = W[..., :, 0]
    sigma = np.sign(np.einsum("...i,...ik->...k", u, W))  # u_k = σ_k u
    s_lo = np.sum(np.minimum(sigma * t_min, sigma * t_max), axis=-1)
    s_hi = np.sum(np.maximum(sigma * t_min, sigma * t_max), axis=-1)
    s = np.clip(np.einsum("...i,...i->...", u, f), s_lo, s_hi)
    return -np.linalg.norm(f - s[..., None] * u, axis=-1)


def capacity_margin(
    robot: RobotParams, p: ArrayLike, f_disturbance: ArrayLike = (0.0, 0.0, 0.0)
) -> FloatArray:
    """The capacity margin of the robot hanging at rest at ``p`` [N]. Shape (...).

    Positive where the robot can hang within its tension bounds (then it is the largest extra
    force, in any direction, the cables can still add), negative where it cannot. It is a
    property of the cables alone: outside the frame's box it is still computed (finite; NaN
    where the geometry overflows), though the robot cannot be there (the atlas leaves it
    missing there, CONVENTIONS.md).
    """
    p = np.asarray(p, dtype=float)
    f0 = required_cable_force(robot, np.zeros_like(p), f_disturbance)
    with np.errstate(over="ignore", invalid="ignore"):
        lengths = cable_lengths(robot, p)  # inf where ‖a_i − p‖² overflows: u_i would be 0
        margin = force_margin(wrench_matrix(robot, p), f0, robot.tension_min, robot.tension_max)
    return np.where(np.all(np.isfinite(lengths), axis=-1), margin, np.nan)


HANG_GRID = 9
"""Cells a side of the grid on which :func:`check_can_hang` looks for a place to hang."""


@lru_cache(maxsize=64)
def best_hanging_point(robot: RobotParams) -> tuple[tuple[float, float, float], float]:
    """The cell centre of a ``HANG_GRID``³ grid over the frame's box (up to the highest point
    a start or goal may have) where the capacity margin is largest, and that margin [m, N]."""
    lo = robot.box_min
    hi = np.array([robot.box_max[0], robot.box_max[1], robot.z_max])
    axes = [lo[i] + (np.arange(HANG_GRID) + 0.5) * (hi[i] - lo[i]) / HANG_GRID for i in range(3)]
    points = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    margin = capacity_margin(robot, points)
    k = int(np.nanargmax(margin))
    return tuple(float(x) for x in points[k]), float(margin[k])


def check_can_hang(robot: RobotParams) -> None:
    """Refuse a robot that cannot hang its camera at rest anywhere in its frame.

    Raises:
        InvalidParameterError: naming torque_max (its tension T_max = τ_max / r_d), the mass
            and the best place found, with how far the cables fall short there.
    """
    where, margin = best_hanging_point(robot)
    if margin >= 0.0:
        return
    raise InvalidParameterError(
        f"torque_max = {robot.torque_max:g} N·m (a cable tension of at most "
        f"{robot.tension_max:g} N) cannot hold the {robot.mass:g} kg camera at rest anywhere "
        f"in the frame: at the best place found, ({', '.join(f'{x:.3g}' for x in where)}) m, "
        f"the cables fall {-margin:.3g} N short",
        param="torque_max",
    )


__all__ = [
    "HANG_GRID",
    "best_hanging_point",
    "capacity_margin",
    "check_can_hang",
    "facet_normals",
    "force_margin",
]
