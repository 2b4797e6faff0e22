"""The paper's Theorem 2 for a plan in words: the verdict and the cycloid fit (2.26)."""

from __future__ import annotations

from typing import Any


def theorem2_verdict(plan: Any) -> str:
    """One sentence: does the optimal path of this plan stay within the tolerance of the
    brachistochrone (the paper's Theorem 2)?"""
    t2 = plan.theorem2
    if t2 is None:
        return "Theorem 2 (the optimal path is a brachistochrone): no optimal plan to check."
    return f"Theorem 2 (the optimal path is a brachistochrone): {_verdict(t2)}."


def segment_verdicts(plan: Any) -> list[str]:
    """A shot's Theorem 2, one sentence per segment: the optimal path between the segment's
    points against its brachistochrone (a segment without one says so)."""
    shot = plan.paths["brachistochrone"].shot
    out = []
    for seg, t2 in zip(shot.segments, plan.segment_checks, strict=True):
        where = f"segment {seg.index + 1} → {seg.index + 2}"
        if t2 is None:
            why = seg.reason if seg.reason else "a vertical drop, not a cycloid"
            out.append(f"Theorem 2, {where}: not checked — no cycloid ({why}).")
        else:
            out.append(f"Theorem 2, {where}: {_verdict(t2, 'distance between its points')}.")
    return out


def _verdict(t2: Any, distance: str = "start–goal distance") -> str:
    """Whether one optimal path stays within the tolerance of its brachistochrone, in words
    (the tolerance 1 % of ``distance``: the move's, or a shot's segment's)."""
    c = t2.comparison
    tol = f"tolerance {1e3 * c.tolerance:.1f} mm, 1 % of the {distance}"
    if not c.ok:
        verdict = f"cannot hold — there is no brachistochrone here ({c.reason})"
    elif c.is_brachistochrone:
        verdict = (
            f"holds — the optimal path stays within {1e3 * c.max_distance:.1f} mm of the "
            f"brachistochrone ({tol})"
        )
    else:
        verdict = (
            f"does not hold — the optimal path strays up to {1e3 * c.max_distance:.1f} mm "
            f"from the brachistochrone ({tol})"
        )
    return verdict


def cycloid_fit_text(plan: Any) -> str:
    """One sentence on the least-squares cycloid fit (2.26) of the optimal path."""
    t2 = plan.theorem2
    if t2 is None:
        return "Least-squares cycloid fit (2.26): no optimal plan."
    f = t2.fit
    if not f.ok:
        return f"Least-squares cycloid fit (2.26): no fit — {f.reason}."
    r = plan.cycloid.r
    ref = f"the brachistochrone has r = {r:.4f} m; " if r is not None else ""
    return (
        f"Least-squares cycloid fit (2.26): r = {f.r:.4f} m, offset a = {f.offset:.4f} m, RMS "
        f"{1e3 * f.rms:.1f} mm, max {1e3 * f.max:.1f} mm ({ref}the paper fits r = 0.82 m for "
        "its own case)."
    )


__all__ = ["cycloid_fit_text", "segment_verdicts", "theorem2_verdict"]
