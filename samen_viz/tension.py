"""Tension distribution for four cables and three translational degrees of freedom.

Given a wrench matrix ``W`` (3, 4) whose columns are the cable unit vectors, and a desired net
cable force ``f``, the tensions that produce it are

    T = W⁺ f + λ n,      λ ∈ ℝ,

with ``W⁺ = Wᵀ (W Wᵀ)⁻¹`` the pseudo-inverse and ``n`` the unit null vector of ``W``. The bounds
``T_min ≤ T ≤ T_max`` cut λ down to an interval ``[λ_lo, λ_hi]``: the request is feasible iff
the interval is not empty. Because ``W⁺ f ⟂ n``, ``‖T‖² = ‖W⁺ f‖² + λ²`` and the least-norm
feasible tensions take ``λ = clip(0, λ_lo, λ_hi)`` — an exact answer in closed form.

When the interval is empty, the force closest to ``f`` that the bounded cables can make lies
on the boundary of the zonotope ``{W T : T_min ≤ T ≤ T_max}``; it is found exactly by checking
every face, edge and vertex (at most two tensions strictly inside their bounds).

Everything is vectorized over leading dimensions.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from samen_viz.errors import InvalidParameterError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class TensionSolution:
    """Result of a tension distribution."""

    tensions: FloatArray
    """Cable tensions within the bounds [N]. Shape (..., 4)."""
    feasible: NDArray[np.bool_]
    """Whether the requested force is met exactly within the bounds. Shape (...)."""
    force: FloatArray
    """Net cable force the tensions produce, W T [N]; the nearest achievable one when the
    request is infeasible. Shape (..., 3)."""
    requested: FloatArray
    """The requested net cable force [N]. Shape (..., 3)."""

    @property
    def force_error(self) -> FloatArray:
        """Distance between the produced and the requested force [N]. Shape (...)."""
        return np.linalg.norm(self.force - self.requested, axis=-1)


@dataclass(frozen=True)
class TensionInterval:
    """The one-parameter family of tensions T = T_p + λ n that produce a force."""

    particular: FloatArray
    """Least-norm tensions W⁺ f, ignoring bounds [N]. Shape (..., 4)."""
    null: FloatArray
    """Unit null vector n of W. Shape (..., 4)."""
    lam_lo: FloatArray
    """Least λ that keeps every tension within its bounds [N]. Shape (...)."""
    lam_hi: FloatArray
    """Greatest such λ [N]; the request is feasible iff lam_lo ≤ lam_hi. Shape (...)."""


def null_vector(W: ArrayLike) -> FloatArray:
    """Unit null vector of a (3, 4) matrix, by signed 3×3 minors. Shape (..., 4).

    For rank-3 ``W``, ``n_i = (−1)^i det(W without column i)`` satisfies ``W n = 0`` (expand
    the determinant of ``W`` with one of its rows repeated).

    Raises:
        InvalidParameterError: if ``W`` does not have rank 3 (all cables in one plane).
    """
    W = np.asarray(W, dtype=float)
    if W.shape[-2:] != (3, 4):
        raise InvalidParameterError(f"wrench matrix must have shape (..., 3, 4), got {W.shape}")
    x0, x1, x2, x3 = (W[..., 0, i] for i in range(4))
    y0, y1, y2, y3 = (W[..., 1, i] for i in range(4))
    z0, z1, z2, z3 = (W[..., 2, i] for i in range(4))
    # det(W without column i) by cofactors along the z row, the 2×2 minors shared
    xy01, xy02, xy03 = x0 * y1 - x1 * y0, x0 * y2 - x2 * y0, x0 * y3 - x3 * y0
    xy12, xy13, xy23 = x1 * y2 - x2 * y1, x1 * y3 - x3 * y1, x2 * y3 - x3 * y2
    n = np.stack(
        [
            z1 * xy23 - z2 * xy13 + z3 * xy12,
            -(z0 * xy23 - z2 * xy03 + z3 * xy02),
            z0 * xy13 - z1 * xy03 + z3 * xy01,
            -(z0 * xy12 - z1 * xy02 + z2 * xy01),
        ],
        axis=-1,
    )
    norm = np.sqrt(np.sum(n * n, axis=-1, keepdims=True))
    if np.any(norm < 1e-12):
        raise InvalidParameterError("wrench matrix has rank < 3: the cables span no volume")
    return n / norm


def pseudo_inverse(W: ArrayLike) -> FloatArray:
    """Right pseudo-inverse W⁺ = Wᵀ (W Wᵀ)⁻¹ of a full-rank (3, 4) matrix. Shape (..., 4, 3)."""
    W = np.asarray(W, dtype=float)
    Wt = np.swapaxes(W, -1, -2)
    M = W @ Wt  # symmetric 3×3: its inverse is its adjugate (cross products of columns) / det
    m0, m1, m2 = M[..., :, 0], M[..., :, 1], M[..., :, 2]
    adj = np.stack([_cross(m1, m2), _cross(m2, m0), _cross(m0, m1)], axis=-2)
    det = np.sum(m0 * adj[..., 0, :], axis=-1)
    return Wt @ (adj / det[..., None, None])


def _cross(u: FloatArray, v: FloatArray) -> FloatArray:
    """u × v over the last axis (shape (..., 3)), faster than np.cross for small batches."""
    u0, u1, u2 = u[..., 0], u[..., 1], u[..., 2]
    v0, v1, v2 = v[..., 0], v[..., 1], v[..., 2]
    return np.stack([u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0], axis=-1)


def _triple(u: FloatArray, v: FloatArray, w: FloatArray) -> FloatArray:
    """det[u v w] = u · (v × w) over the last axis. Shape (...)."""
    return np.sum(u * _cross(v, w), axis=-1)


def least_norm(W: ArrayLike, f: ArrayLike) -> FloatArray:
    """W⁺ f = Wᵀ (W Wᵀ)⁻¹ f, the least-norm T with W T = f, in closed form (the symmetric
    3×3 W Wᵀ inverted by its adjugate). Shape (..., 4)."""
    W = np.asarray(W, dtype=float)
    f = np.asarray(f, dtype=float)
    x, y, z = W[..., 0, :], W[..., 1, :], W[..., 2, :]
    a, b, c = np.sum(x * x, axis=-1), np.sum(y * y, axis=-1), np.sum(z * z, axis=-1)
    d, e, g = np.sum(x * y, axis=-1), np.sum(x * z, axis=-1), np.sum(y * z, axis=-1)
    # M = [[a, d, e], [d, b, g], [e, g, c]]: its adjugate's entries
    A, B, C = b * c - g * g, a * c - e * e, a * b - d * d
    D, E, G = e * g - d * c, d * g - e * b, d * e - a * g
    det = a * A + d * D + e * E
    f0, f1, f2 = f[..., 0], f[..., 1], f[..., 2]
    u = (A * f0 + D * f1 + E * f2) / det
    v = (D * f0 + B * f1 + G * f2) / det
    w = (E * f0 + G * f1 + C * f2) / det
    return x * u[..., None] + y * v[..., None] + z * w[..., None]


def tension_interval(W: ArrayLike, f: ArrayLike, t_min: float, t_max: float) -> TensionInterval:
    """The interval of λ for which T = W⁺ f + λ n stays within [t_min, t_max]."""
    W = np.asarray(W, dtype=float)
    f = np.asarray(f, dtype=float)
    n = null_vector(W)
    tp = least_norm(W, f)
    # Rank 3 with four cables: with the end effector below every anchor, no three cables lie
    # in one plane, so every 3-subset spans space and no n_i is zero (at any anchor heights).
    # Guard anyway.
    safe = np.where(np.abs(n) < 1e-15, 1e-15, n)
    b1 = (t_min - tp) / safe
    b2 = (t_max - tp) / safe
    lo = np.max(np.minimum(b1, b2), axis=-1)
    hi = np.min(np.maximum(b1, b2), axis=-1)
    return TensionInterval(particular=tp, null=n, lam_lo=lo, lam_hi=hi)


def distribute_tensions(W: ArrayLike, f: ArrayLike, t_min: float, t_max: float) -> TensionSolution:
    """Least-norm tensions in [t_min, t_max] with W T = f, or the nearest achievable force.

    Args:
        W: wrench matrices, columns the cable unit vectors. Shape (..., 3, 4).
        f: requested net cable forces [N]. Shape (..., 3).
        t_min: least tension [N].
        t_max: greatest tension [N].

    Returns:
        The tensions, whether each request was met, and the force produced. Where a request is
        infeasible, the tensions produce the force in the achievable set nearest to it.
    """
    if not t_max > t_min:
        raise InvalidParameterError(f"t_max ({t_max!r} N) must exceed t_min ({t_min!r} N)")
    W = np.asarray(W, dtype=float)
    f = np.asarray(f, dtype=float)
    batch = np.broadcast_shapes(W.shape[:-2], f.shape[:-1])
    W = np.broadcast_to(W, (*batch, 3, 4))
    f = np.broadcast_to(f, (*batch, 3))
    iv = tension_interval(W, f, t_min, t_max)
    tol = 1e-9 * max(abs(t_max), 1.0)
    feasible = iv.lam_lo <= iv.lam_hi + tol
    lam = np.clip(0.0, iv.lam_lo, np.maximum(iv.lam_lo, iv.lam_hi))
    tensions = iv.particular + lam[..., None] * iv.null
    tensions = np.clip(tensions, t_min, t_max)  # only rounding-level moves where feasible
    if not np.all(feasible):
        bad = ~feasible
        tensions = tensions.copy()
        tensions[bad] = nearest_tensions(W[bad], f[bad], t_min, t_max)
    force = np.einsum("...ij,...j->...i", W, tensions)
    return TensionSolution(tensions=tensions, feasible=feasible, force=force, requested=f)


def _patterns(n_free: int) -> tuple[NDArray[np.int_], FloatArray]:
    """Free-column index sets and the 0/1 bound choices of the fixed columns."""
    free_sets, choices = [], []
    for free in itertools.combinations(range(4), n_free):
        fixed = [i for i in range(4) if i not in free]
        for bits in itertools.product((0.0, 1.0), repeat=len(fixed)):
            row = np.full(4, np.nan)
            row[fixed] = bits
            free_sets.append(free)
            choices.append(row)
    return np.array(free_sets, dtype=int).reshape(len(free_sets), n_free), np.array(choices)


_PATTERNS = {k: _patterns(k) for k in (0, 1, 2)}


def nearest_tensions(W: ArrayLike, f: ArrayLike, t_min: float, t_max: float) -> FloatArray:
    """Tensions in [t_min, t_max] whose force W T is nearest to f (exact). Shape (..., 4).

    Minimizes ‖W T − f‖ over the box. The optimum has at most two tensions strictly inside
    their bounds when f is not achievable (three free columns of a rank-3 W meet f exactly),
    so every candidate with 0, 1 or 2 free tensions is solved in closed form and the best one
    that respects the bounds is kept.
    """
    W = np.asarray(W, dtype=float)
    f = np.asarray(f, dtype=float)
    batch = f.shape[:-1]
    Wb = W.reshape(-1, 3, 4)
    fb = f.reshape(-1, 3)
    span = t_max - t_min
    best_T = np.empty((fb.shape[0], 4))
    best_d = np.full(fb.shape[0], np.inf)
    for k, (free, choice) in _PATTERNS.items():
        fixed_T = np.where(np.isnan(choice), 0.0, t_min + span * np.nan_to_num(choice))  # (P, 4)
        r = fb[:, None, :] - np.einsum("bij,pj->bpi", Wb, fixed_T)  # (B, P, 3)
        T = np.broadcast_to(fixed_T, (fb.shape[0], *fixed_T.shape)).copy()
        valid = np.ones(T.shape[:2], dtype=bool)
        if k > 0:
            G = np.moveaxis(Wb[:, :, free], 1, -1)  # (B, P, k, 3): rows are free columns of W
            M = G @ np.swapaxes(G, -1, -2)  # (B, P, k, k)
            rhs = np.einsum("bpki,bpi->bpk", G, r)
            x = _solve_small(M, rhs)
            valid = np.all((x >= t_min - 1e-9) & (x <= t_max + 1e-9), axis=-1)
            x = np.clip(x, t_min, t_max)
            np.put_along_axis(T, np.broadcast_to(free, x.shape), x, axis=-1)
        d = np.linalg.norm(np.einsum("bij,bpj->bpi", Wb, T) - fb[:, None, :], axis=-1)
        d = np.where(valid & np.isfinite(d), d, np.inf)
        i = np.argmin(d, axis=1)
        d_k = d[np.arange(d.shape[0]), i]
        better = d_k < best_d
        best_d = np.where(better, d_k, best_d)
        best_T[better] = T[np.arange(d.shape[0]), i][better]
    return best_T.reshape(*batch, 4)


def _solve_small(M: FloatArray, rhs: FloatArray) -> FloatArray:
    """Solve batched 1×1 or 2×2 systems in closed form; singular ones give inf."""
    with np.errstate(divide="ignore", invalid="ignore"):
        if M.shape[-1] == 1:
            return rhs / M[..., 0]
        a, b, c, d = M[..., 0, 0], M[..., 0, 1], M[..., 1, 0], M[..., 1, 1]
        det = a * d - b * c
        det = np.where(np.abs(det) < 1e-14, np.nan, det)
        x0 = (d * rhs[..., 0] - b * rhs[..., 1]) / det
        x1 = (a * rhs[..., 1] - c * rhs[..., 0]) / det
        return np.nan_to_num(np.stack([x0, x1], axis=-1), nan=np.inf)
