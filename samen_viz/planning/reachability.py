"""The two passes of TOPP-RA (Pham & Pham 2018) over a grid of stages, for
:mod:`samen_viz.planning.retime`: the backward pass's controllable intervals of b = ṡ² from
the goal back to the start, and the forward pass's greatest admissible s̈ within them.

Stage k's admissible (a, b) are the rows G_k [a, b] ≤ h_k (tension pairs and velocity rows,
:func:`~samen_viz.planning.retime.interval_constraints`). Both recursions are solved for all
stages at once where they can be — a cumulative sum and a reverse cumulative minimum per
guess of each stage's binding row, checked against all rows (:func:`_min_scan`) — and stage
by stage in Python floats where they cannot (the forward pass where a velocity row binds).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def _stage_rows(mask: NDArray[np.bool_], *columns: FloatArray) -> tuple[list[float], ...]:
    """The rows of each stage that ``mask`` (N, R) keeps, for a loop over them in Python:
    each column's kept values stage after stage as one list, then where each stage starts
    (N+1 offsets: stage k is ``[start[k], start[k + 1])``)."""
    start = np.concatenate([[0], np.cumsum(mask.sum(axis=1))]).tolist()
    return (*(col[mask].tolist() for col in columns), start)


def _own_pairs(
    alpha: FloatArray, beta: FloatArray, up: NDArray[np.bool_], dn: NDArray[np.bool_]
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Fourier–Motzkin over the pairs (up i, dn j) of each stage's own rows, a ≤ α_i − β_i b
    and a ≥ α_j − β_j b: (β_i − β_j) b ≤ α_i − α_j. Returns each stage's upper and lower
    bound on b from them (N,), and whether a pair of parallel rows leaves no a at all (N,).

    Each stage's up rows and dn rows are packed apart, so the pairs are (N, U, D) with U and
    D the most of either a stage has."""

    def packed(side: NDArray[np.bool_]) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
        width = max(int(side.sum(axis=1).max()), 1)
        order = np.argsort(~side, axis=1, kind="stable")[:, :width]
        return (
            np.take_along_axis(alpha, order, 1),
            np.take_along_axis(beta, order, 1),
            np.take_along_axis(side, order, 1),
        )

    al_u, be_u, u = packed(up)
    al_d, be_d, d = packed(dn)
    pair = u[:, :, None] & d[:, None, :]
    with np.errstate(divide="ignore", invalid="ignore"):  # unpaired rows; masked out
        coef = be_u[:, :, None] - be_d[:, None, :]
        rhs = al_u[:, :, None] - al_d[:, None, :]
        bound = rhs / coef
    hi = np.min(np.where(pair & (coef > 0.0), bound, np.inf), axis=(1, 2))
    lo = np.max(np.where(pair & (coef < 0.0), bound, -np.inf), axis=(1, 2))
    with np.errstate(invalid="ignore"):
        scale = np.abs(al_u)[:, :, None] + np.abs(al_d)[:, None, :]
        crossed = pair & (coef == 0.0) & (rhs < -1e-12 * (1.0 + scale))
    return hi, lo, np.any(crossed, axis=(1, 2))


def _min_scan(T: FloatArray, P: FloatArray, Q: FloatArray, guess: FloatArray) -> FloatArray | None:
    """x_k = min(T_k, min_j (P_kj x_{k+1} + Q_kj)) for k = N−1 … 0 from x_N = 0, for all k at
    once (P > 0 where Q is finite), or None where the pieces do not settle.

    Taking at each stage the one piece j that is least at a guess of x_{k+1} (P_k = 1,
    Q_k = T_k where there is none, or where it has P ≤ 0 and T_k is less:
    min(T_k, x + T_k) = T_k for x ≥ 0), the recursion
    x_k = min(T_k, P_k x_{k+1} + Q_k) is, for u_k = x_k / D_k with D_k = 1 / (P_0 ⋯ P_{k−1}),
    u_k = min(T_k / D_k, u_{k+1} + Q_k / D_k): a cumulative sum and a reverse cumulative
    minimum. The pieces are taken again at the answer until they are the least everywhere
    (to 1e-10; two rounds, mostly)."""
    n = len(T)
    has = np.any(np.isfinite(Q), axis=1)
    rows = np.arange(n)
    for _ in range(6):
        with np.errstate(invalid="ignore"):
            val = P * guess[1:, None] + Q
        pick = np.argmin(val, axis=1)
        # a piece with P ≤ 0 (no scan) only where it is less than the constant
        live = has & ((P[rows, pick] > 0.0) | (val[rows, pick] < T))
        Pk = np.where(live, P[rows, pick], 1.0)
        Qk = np.where(live, Q[rows, pick], T)
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            D = np.concatenate([[1.0], np.cumprod(1.0 / Pk)])
            S = np.concatenate([[0.0], np.cumsum(Qk / D[:-1])])
            if not (np.all(np.isfinite(D)) and np.all(np.isfinite(S)) and np.all(Pk > 0.0)):
                return None
            y = np.minimum.accumulate(np.append(T / D[:-1] + S[:-1], S[-1])[::-1])[::-1]
            x = (y - S) * D
            x[-1] = 0.0
            direct = np.minimum(T, np.min(P * x[1:, None] + Q, axis=1))
        if np.all(np.abs(direct - x[:-1]) <= 1e-10 * (1.0 + np.abs(direct))):
            return np.append(direct, 0.0)
        guess = x
    return None


def _backward_scan(
    inv: FloatArray,
    e: FloatArray,
    hi_loc: FloatArray,
    lo_loc: FloatArray,
    pos_hi: NDArray[np.bool_],
    neg_hi: NDArray[np.bool_],
    pos_lo: NDArray[np.bool_],
    neg_lo: NDArray[np.bool_],
    a_hi: FloatArray,
    c_hi: FloatArray,
    a_lo: FloatArray,
    c_lo: FloatArray,
    guess: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray] | None:
    """The backward pass's recursion solved for all stages at once (:func:`_min_scan`), or
    None where that does not check out — then the sequential pass is run.

    Stage k's top is min(hi_loc, the rows paired with the strip's upper side, increasing in
    hi_{k+1}, and those paired with its lower side, decreasing in lo_{k+1}); its bottom is
    max(lo_loc, 0, rows decreasing in hi_{k+1}, rows increasing in lo_{k+1}). With lo fixed,
    hi is a min-recursion of increasing affine pieces in hi alone; with hi fixed, lo is a
    max-recursion in lo alone. Both are solved in turn from lo = 0 until lo no longer moves
    (lo = 0 throughout, mostly); then every stage's top and bottom are evaluated at the
    answer with all its rows, which must be the answer to 1e-10 and not cross.
    """
    n = len(inv)
    ei = e * inv
    with np.errstate(divide="ignore", invalid="ignore"):
        P_hi = np.where(pos_hi, inv[:, None] / c_hi, 0.0)
        Q_hi = np.where(pos_hi, -(ei[:, None] + a_hi) / c_hi, np.inf)
        # −lo_k = min(−L_k, min_j (P (−lo_{k+1}) + Q)): (a − x_lo)/c with c < 0 is
        # −inv/c · lo_{k+1} + (a + e inv)/c
        P_lo = np.where(neg_lo, -inv[:, None] / c_lo, 0.0)
        Q_lo = np.where(neg_lo, -(a_lo + ei[:, None]) / c_lo, np.inf)
    lo = np.zeros(n + 1)
    hi = guess
    for _ in range(4):
        x_lo = (lo[1:] - e) * inv
        with np.errstate(invalid="ignore"):
            T = np.minimum(
                hi_loc, np.min(np.where(pos_lo, (a_lo - x_lo[:, None]) / c_lo, np.inf), axis=1)
            )
        if not np.all(np.isfinite(T)):
            return None
        hi = _min_scan(T, P_hi, Q_hi, np.append(T, 0.0) if hi is None else hi)
        if hi is None:
            return None
        x_hi = (hi[1:] - e) * inv
        with np.errstate(invalid="ignore"):
            L = np.maximum(
                np.maximum(lo_loc, 0.0),
                np.max(np.where(neg_hi, (x_hi[:, None] - a_hi) / c_hi, -np.inf), axis=1),
            )
        with np.errstate(invalid="ignore"):
            bottom = np.maximum(
                L, np.max(np.where(neg_lo, (a_lo - x_lo[:, None]) / c_lo, -np.inf), axis=1)
            )
        if np.all(np.maximum(bottom, 0.0) == lo[:-1]):
            break  # lo is the recursion's already (lo = 0 throughout, mostly)
        neg = _min_scan(-L, P_lo, Q_lo, -lo)
        if neg is None:
            return None
        lo_new = np.maximum(-neg, 0.0)
        settled = np.all(np.abs(lo_new - lo) <= 1e-12 * (1.0 + np.abs(lo_new)))
        lo = lo_new
        if settled:
            break
    else:
        return None
    x_hi, x_lo = (hi[1:] - e) * inv, (lo[1:] - e) * inv
    with np.errstate(invalid="ignore"):
        top = np.minimum(
            np.minimum(hi_loc, np.min(np.where(pos_hi, (x_hi[:, None] - a_hi) / c_hi, np.inf), 1)),
            np.min(np.where(pos_lo, (a_lo - x_lo[:, None]) / c_lo, np.inf), axis=1),
        )
        bottom = np.maximum(
            np.maximum(lo_loc, np.max(np.where(neg_hi, (x_hi[:, None] - a_hi) / c_hi, -np.inf), 1)),
            np.max(np.where(neg_lo, (a_lo - x_lo[:, None]) / c_lo, -np.inf), axis=1),
        )
    if np.any(bottom > top + 1e-12 * (1.0 + np.abs(top))):
        return None  # a stage is empty: the sequential pass says where
    lo_k, hi_k = np.maximum(bottom, 0.0), np.maximum(top, bottom)
    tol = 1e-10 * (1.0 + np.abs(hi_k))
    if np.any(np.abs(hi_k - hi[:-1]) > tol) or np.any(np.abs(lo_k - lo[:-1]) > tol):
        return None
    return np.append(lo_k, 0.0), np.append(hi_k, 0.0)


def backward_pass(
    G: FloatArray,
    h: FloatArray,
    b_max: FloatArray,
    ds: FloatArray,
    shift: FloatArray | None = None,
    guess: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray, int]:
    """Controllable intervals [lo_k, hi_k] of b, from the goal (b_N = 0) back to the start.

    Each stage's set {(a, b) : G_k [a, b] ≤ h_k, 0 ≤ b ≤ b_max,k,
    lo_{k+1} ≤ b + 2 Δs_k a ≤ hi_{k+1}} is projected onto b exactly by Fourier–Motzkin
    elimination of a: every row with g_a > 0 bounds a from above by α_i − β_i b, every row
    with g_a < 0 from below by α_j − β_j b, and a exists iff each lower bound is below each
    upper bound, (β_i − β_j) b ≤ α_i − α_j — linear in b. The pairs among a stage's own rows
    are eliminated for all stages at once; only the pairs with the two rows that carry
    [lo_{k+1}, hi_{k+1}] are left to the sequential pass, and their signs are known ahead.

    With ``shift`` e_k (N,), the stage's end is b + 2 Δs_k a + e_k instead (the second
    pass of :func:`retime`, where s̈ varies linearly along each interval); ``guess`` is a
    guess of hi for :func:`_backward_scan` (the first pass's, for the second).

    Returns:
        lo, hi (N+1,), and the stage where the set became empty (−1 if none).
    """
    n = len(ds)
    shift_l = [0.0] * n if shift is None else shift.tolist()
    box_g = np.broadcast_to(np.array([[0.0, 1.0], [0.0, -1.0]]), (n, 2, 2))
    box_h = np.stack([b_max[:n], np.zeros(n)], axis=1)
    Gs = np.concatenate([G, box_g], axis=1)  # (N, R, 2)
    hs = np.concatenate([h, box_h], axis=1)  # (N, R)
    ga, gb = Gs[..., 0], Gs[..., 1]
    flat = np.abs(ga) <= 1e-12 * np.abs(gb)
    up, dn = (ga > 0.0) & ~flat, (ga < 0.0) & ~flat
    with np.errstate(divide="ignore", invalid="ignore"):
        alpha, beta = hs / ga, gb / ga
        direct = hs / gb
    lo_loc = np.max(np.where(flat & (gb < 0.0), direct, -np.inf), axis=1)
    hi_loc = np.min(np.where(flat & (gb > 0.0), direct, np.inf), axis=1)
    # The pairs of a stage's own rows bound b only where the rows leave no a at one of the
    # ends of [lo_loc, hi_loc] (the b the rows that bound b alone allow; b_max and 0 for the
    # box): the b where some a is admissible is an interval, and where it holds both ends,
    # the pairs cut nothing. So they are eliminated only where they may.
    with np.errstate(invalid="ignore"):
        need = np.zeros(n, dtype=bool)
        for end in (lo_loc, hi_loc):
            at = alpha - beta * end[:, None]
            a_top = np.min(np.where(up, at, np.inf), axis=1)
            a_bottom = np.max(np.where(dn, at, -np.inf), axis=1)
            need |= ~(a_bottom <= a_top)
    dead = np.zeros(n, dtype=bool)
    if np.any(need):
        hi_pair, lo_pair, dead[need] = _own_pairs(alpha[need], beta[need], up[need], dn[need])
        hi_loc[need] = np.minimum(hi_loc[need], hi_pair)
        lo_loc[need] = np.maximum(lo_loc[need], lo_pair)
    # pairs with the strip rows: a ≤ (hi − b)/(2Δs) against each dn row, and
    # a ≥ (lo − b)/(2Δs) against each up row
    inv = 1.0 / (2.0 * ds)
    with np.errstate(invalid="ignore"):
        c_hi = np.where(dn, inv[:, None] - beta, np.nan)
        c_lo = np.where(up, beta - inv[:, None], np.nan)
    pos_hi, neg_hi = c_hi > 0.0, c_hi < 0.0
    pos_lo, neg_lo = c_lo > 0.0, c_lo < 0.0
    a_hi = np.where(dn, alpha, 0.0)
    a_lo = np.where(up, alpha, 0.0)
    c_hi_safe = np.where(pos_hi | neg_hi, c_hi, 1.0)
    c_lo_safe = np.where(pos_lo | neg_lo, c_lo, 1.0)

    # The sequential pass in Python floats over each stage's own rows (a few numpy calls a
    # stage cost more than the arithmetic): the same expressions on the same doubles, so the
    # answer is a vectorized pass's to the bit (min and max are exact).
    e_arr = np.zeros(n) if shift is None else shift
    if not np.any(dead):
        scanned = _backward_scan(
            inv,
            e_arr,
            hi_loc,
            lo_loc,
            pos_hi,
            neg_hi,
            pos_lo,
            neg_lo,
            a_hi,
            c_hi_safe,
            a_lo,
            c_lo_safe,
            guess,
        )
        if scanned is not None:
            return scanned[0], scanned[1], -1
    top_hi, top_lo = _stage_rows(pos_hi, a_hi, c_hi_safe), _stage_rows(pos_lo, a_lo, c_lo_safe)
    bot_hi, bot_lo = _stage_rows(neg_hi, a_hi, c_hi_safe), _stage_rows(neg_lo, a_lo, c_lo_safe)
    inv_l, hi_loc_l, lo_loc_l = inv.tolist(), hi_loc.tolist(), lo_loc.tolist()
    dead_l = dead.tolist()
    lo_l = [0.0] * (n + 1)
    hi_l = [0.0] * (n + 1)
    for k in range(n - 1, -1, -1):
        if dead_l[k]:
            return np.array(lo_l), np.array(hi_l), k
        e = shift_l[k]
        x_hi, x_lo = (hi_l[k + 1] - e) * inv_l[k], (lo_l[k + 1] - e) * inv_l[k]
        top, bottom = hi_loc_l[k], lo_loc_l[k]
        a, c, start = top_hi
        for j in range(start[k], start[k + 1]):
            v = (x_hi - a[j]) / c[j]
            if v < top:
                top = v
        a, c, start = top_lo
        for j in range(start[k], start[k + 1]):
            v = (a[j] - x_lo) / c[j]
            if v < top:
                top = v
        a, c, start = bot_hi
        for j in range(start[k], start[k + 1]):
            v = (x_hi - a[j]) / c[j]
            if v > bottom:
                bottom = v
        a, c, start = bot_lo
        for j in range(start[k], start[k + 1]):
            v = (a[j] - x_lo) / c[j]
            if v > bottom:
                bottom = v
        if bottom > top + 1e-12 * (1.0 + abs(top)):
            return np.array(lo_l), np.array(hi_l), k
        lo_l[k], hi_l[k] = max(bottom, 0.0), max(top, bottom)
    return np.array(lo_l), np.array(hi_l), -1


def _forward_scan(
    ga: FloatArray,
    gb: FloatArray,
    h: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    ds: FloatArray,
    e: FloatArray,
    guess: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray] | None:
    """The forward pass for all stages at once, or None where it does not check out.

    Taking the greatest s̈, b_{k+1} = b_k + 2 Δs_k a_k + e_k is min(hi_{k+1},
    min_j (P_j b_k + Q_j)) over the rows bounding a from above, P_j = 1 − 2 Δs_k g_b/g_a and
    Q_j = 2 Δs_k h_j/g_a + e_k: a min-recursion, forward from b_0 = 0
    (:func:`_min_scan`, which needs the pieces taken to have P > 0: not so where the velocity
    rows bind). Then every stage's greatest and least s̈ are evaluated at the answer with all
    its rows, as the sequential pass does, which must give the answer back to 1e-10.
    """
    two = 2.0 * ds
    up, dn = ga > 0.0, ga < 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        P = np.where(up, 1.0 - two[:, None] * gb / ga, 0.0)
        Q = np.where(up, two[:, None] * h / ga + e[:, None], np.inf)
    T = hi[1:]
    start = np.zeros(len(ds) + 1) if guess is None else guess[::-1]  # else: at rest
    x = _min_scan(T[::-1], P[::-1], Q[::-1], start)
    if x is None:
        return None
    b = x[::-1]  # b_0 … b_N, b_0 = 0
    bk = b[:-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        lim = (h - gb * bk[:, None]) / ga
        upper = np.minimum((hi[1:] - e - bk) / two, np.min(np.where(up, lim, np.inf), axis=1))
        lower = np.maximum((lo[1:] - e - bk) / two, np.max(np.where(dn, lim, -np.inf), axis=1))
    a = np.where(upper >= lower, upper, lower)  # lower > upper only by rounding
    b_next = np.minimum(np.maximum(bk + two * a + e, lo[1:]), hi[1:])
    if np.any(np.abs(b_next - b[1:]) > 1e-10 * (1.0 + np.abs(b_next))):
        return None
    b = np.append(0.0, b_next)
    b[-1] = 0.0
    acc = (b[1:] - b[:-1] - e) / two
    return b, acc


def forward_pass(
    G: FloatArray,
    h: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    ds: FloatArray,
    shift: FloatArray | None = None,
    guess: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray]:
    """The greatest admissible s̈ of each interval that stays controllable, from rest at the
    start: b (N+1,) and a (N,). In Python floats over each stage's own rows, as the backward
    pass, where :func:`_forward_scan` does not check out."""
    n = len(ds)
    ga, gb = G[..., 0], G[..., 1]
    e = np.zeros(n) if shift is None else shift
    scanned = _forward_scan(ga, gb, h, lo, hi, ds, e, guess)
    if scanned is not None:
        return scanned
    up_h, up_gb, up_ga, up_start = _stage_rows(ga > 0.0, h, gb, ga)
    dn_h, dn_gb, dn_ga, dn_start = _stage_rows(ga < 0.0, h, gb, ga)
    ds_l, lo_l, hi_l = ds.tolist(), lo.tolist(), hi.tolist()
    shift_l = [0.0] * n if shift is None else shift.tolist()
    b = [0.0] * (n + 1)
    acc = [0.0] * n
    for k in range(n):
        bk, two_ds, e = b[k], 2.0 * ds_l[k], shift_l[k]
        upper = (hi_l[k + 1] - e - bk) / two_ds
        for j in range(up_start[k], up_start[k + 1]):
            v = (up_h[j] - up_gb[j] * bk) / up_ga[j]
            if v < upper:
                upper = v
        lower = (lo_l[k + 1] - e - bk) / two_ds
        for j in range(dn_start[k], dn_start[k + 1]):
            v = (dn_h[j] - dn_gb[j] * bk) / dn_ga[j]
            if v > lower:
                lower = v
        a_k = upper if upper >= lower else lower  # lower > upper only by rounding
        b[k + 1] = min(max(bk + two_ds * a_k + e, lo_l[k + 1]), hi_l[k + 1])
        acc[k] = (b[k + 1] - bk - e) / two_ds
    b[-1] = 0.0
    acc[-1] = (-b[-2] - shift_l[-1]) / (2.0 * ds_l[-1])
    return np.array(b), np.array(acc)


__all__ = ["backward_pass", "forward_pass"]
