"""What an atlas run says before it computes: how long it will take (:func:`estimate_s`,
:func:`estimate_note`, plainly when more than an hour) and the chunk files a resume computes
again because they are damaged (:func:`damaged_note`)."""

from __future__ import annotations

POINT_S = 0.8
"""Wall time of a point on one worker at :data:`POINT_S_NODES` nodes, for the estimate a run
gives before it starts [s]: the bench's figures on the 2-core development machine (README:
1.26 points a second on 1 worker, 2.00 on 2 — 0.8 to 1.0 s a point a worker). A point's cost
grows with the planner's nodes; the estimate scales it in proportion (a little low for more
nodes, where the solver's work grows faster)."""

POINT_S_NODES = 60
"""The nodes :data:`POINT_S` was measured at."""

LONG_S = 3600.0
"""A run estimated to take longer than this is said to, plainly [s]."""


def estimate_s(points: int, workers: int, nodes: int, point_s: float | None = None) -> float:
    """How long ``points`` points take on ``workers`` workers [s].

    Args:
        points: points to compute.
        workers: worker processes (each computes one point at a time).
        nodes: the planner's grid nodes.
        point_s: wall time of a point on one worker [s]; default :data:`POINT_S` scaled by
            ``nodes`` / :data:`POINT_S_NODES`.
    """
    per_point = POINT_S * nodes / POINT_S_NODES if point_s is None else point_s
    return points * per_point / max(1, workers)


def _duration(seconds: float) -> str:
    """``seconds`` in words, rounded as an estimate deserves: "40 s", "12 min", "2.5 h", "9 h"."""
    if seconds < 90:
        return f"{max(1, round(seconds))} s"
    if seconds < 90 * 60:
        return f"{round(seconds / 60)} min"
    hours = seconds / 3600
    return f"{hours:.1f}".removesuffix(".0") + " h" if hours < 10 else f"{round(hours)} h"


def estimate_note(points: int, workers: int, seconds: float) -> str:
    """The line a run prints before it starts: how long it will take, plainly above an hour
    (what to do about it: a Ctrl-C keeps the chunks written, ``--resume`` goes on)."""
    on = f"on {workers} worker{'s' if workers != 1 else ''}"
    if seconds > LONG_S:
        return (
            f"{points} points: this will take about {_duration(seconds)} {on}; Ctrl-C keeps "
            "finished chunks and --resume continues"
        )
    return f"{points} points: about {_duration(seconds)} {on}"


def damaged_note(damaged: dict[str, str], shown: int = 10) -> str:
    """The line a resume prints for the chunk files it computes again: each name and why."""
    items = sorted(damaged.items())
    n = len(items)
    listed = "; ".join(f"{name}: {why}" for name, why in items[:shown])
    if n > shown:
        listed += f"; and {n - shown} more (atlas.json's run lists them)"
    return f"--resume: {n} damaged chunk file{'s' if n != 1 else ''} computed again — {listed}"


__all__ = [
    "LONG_S",
    "POINT_S",
    "POINT_S_NODES",
    "damaged_note",
    "estimate_note",
    "estimate_s",
]
