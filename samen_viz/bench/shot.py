"""Shots through several points (issue 21): a five-point shot's warm re-plan against a single
move's, and the classic paths re-timed after one point moves.

Two five-point shots over the paper frame, each re-planned warm after its second point moves
1 cm at a time (a gizmo dragged), with the move's warm re-plan timed alternately in the same
loop so both see the same load:

- ``spread``: the points far apart, across the frame and back;
- ``close``: points a few metres apart along a diagonal, the dragged one a stop whose short
  phases run at the speed bound (IPOPT needs several iterations there, as it does for the
  same short move planned alone);
- ``flying``: the same points, every inner one a pass: one run of four phases, no stop.

Each is planned cold first (its NLPs built then: the build is reported apart).

The target is a shot's warm re-plan within 5 × the move's. The classic paths' re-timing after
the edit is timed too: only the legs the moved point ends or lies in are timed again
(:mod:`~samen_viz.planning.shot_classic`).
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

from samen_viz.bench.suite import BenchOptions, Figures, Progress, Suite, spread
from samen_viz.config import PAPER_SHOT, preset

SHOTS: dict[str, tuple[tuple[tuple[float, float, float], ...], tuple[bool, ...]]] = {
    "spread": PAPER_SHOT,
    "close": (
        ((2.0, 2.0, -0.5), (3.5, 4.5, -1.2), (5.0, 6.0, -1.5), (6.5, 8.0, -1.0), (8.0, 10.0, -0.8)),
        (False, True, False, True, False),
    ),
    "flying": (
        ((2.0, 2.0, -0.5), (3.5, 4.5, -1.2), (5.0, 6.0, -1.5), (6.5, 8.0, -1.0), (8.0, 10.0, -0.8)),
        (False, True, True, True, False),
    ),
}
"""The shots timed: their points [m] and whether each is a pass."""

DRAGGED = 2
"""The point moved (0-based: the third; a stop but in ``flying``)."""

TARGET_RATIO = 5.0
"""A five-point shot's warm re-plan within this many single moves' (the issue's target)."""


def _steps(o: BenchOptions) -> int:
    return len(SHOTS) * (1 + o.replans) if o.shots else 0


def _run(o: BenchOptions, progress: Progress) -> Figures:
    from samen_viz.bench.core import seeds_of
    from samen_viz.planning.optimal import OptimalPlanner
    from samen_viz.planning.shot import ShotPlanner, ShotSeed
    from samen_viz.planning.shot_classic import shot_brachistochrone, shot_linear

    sc = preset("paper")
    robot = sc.robot

    def seeds(pts: np.ndarray, passes: tuple[bool, ...]) -> dict[str, ShotSeed]:
        found = {}
        for label, solve in (("brachistochrone", shot_brachistochrone), ("linear", shot_linear)):
            path = solve(robot, pts, passes)
            if path.ok and path.trajectory is not None and path.arrivals is not None:
                found[label] = ShotSeed(path.trajectory, path.arrivals)
        return found

    move = OptimalPlanner(robot, o.nodes)
    move.plan(sc.start, sc.goal, sc.eps, seeds_of(sc), warm=False)
    out: Figures = {"shot_points": len(next(iter(SHOTS.values()))[0])}
    for name, (points, passes) in SHOTS.items():
        planner = ShotPlanner(robot, len(points), o.nodes)
        pts = np.array(points, dtype=float)
        t0 = time.perf_counter()
        first = planner.plan(pts, passes, sc.eps, seeds(pts, passes), warm=False)
        out[f"shot_{name}_build_ms"] = planner.build_ms  # the move's NLP and the runs'
        out[f"shot_{name}_cold_ms"] = 1e3 * (time.perf_counter() - t0) - (
            planner.build_ms - planner.move.ocp.build_ms
        )
        out[f"shot_{name}_cost"] = first.cost
        progress.advance(f"shot {name}: cold plan")
        shot_ms, move_ms, classic_ms, iters = [], [], [], []
        for i in range(1, o.replans + 1):
            moved = pts.copy()
            moved[DRAGGED, 0] += 0.01 * i
            t0 = time.perf_counter()
            given = seeds(moved, passes)  # the classic shots: the touched legs re-timed
            classic_ms.append(1e3 * (time.perf_counter() - t0))
            t0 = time.perf_counter()
            res = planner.plan(moved, passes, sc.eps, given, warm=True)
            shot_ms.append(1e3 * (time.perf_counter() - t0))
            iters.append(res.iterations)
            goal = (sc.goal[0] + 0.01 * i, *sc.goal[1:])
            step = sc.replace(goal=goal)
            move_seeds = seeds_of(step)
            t0 = time.perf_counter()
            move.plan(step.start, step.goal, step.eps, move_seeds, warm=True)
            move_ms.append(1e3 * (time.perf_counter() - t0))
            progress.advance(f"shot {name}: re-plan {i}")
        out.update(spread(f"shot_{name}_replan_ms", shot_ms))
        out.update(spread(f"shot_{name}_move_replan_ms", move_ms))
        out.update(spread(f"shot_{name}_classic_ms", classic_ms))
        out[f"shot_{name}_iterations_median"] = statistics.median(iters)
        out[f"shot_{name}_ratio"] = statistics.median(shot_ms) / statistics.median(move_ms)
    return out


def _lines(r: dict[str, Any]) -> list[str]:
    lines = [f"shots of {r['shot_points']} points (warm re-plan after a point moved 1 cm):"]
    for name in SHOTS:
        ratio = r[f"shot_{name}_ratio"]
        met = "met" if ratio <= TARGET_RATIO else "NOT met"
        lines += [
            f"  {name:<6} re-plan       {r[f'shot_{name}_replan_ms_median']:8.1f} ms   "
            f"{ratio:.1f} × a move's {r[f'shot_{name}_move_replan_ms_median']:.1f} ms "
            f"(target ≤ {TARGET_RATIO:g} ×: {met}); "
            f"{r[f'shot_{name}_iterations_median']:g} iterations",
            f"  {name:<6} classic paths {r[f'shot_{name}_classic_ms_median']:8.1f} ms   "
            "re-timed (the legs the point touches)",
            f"  {name:<6} cold plan     {r[f'shot_{name}_cold_ms']:8.0f} ms   "
            f"(and the NLPs' build, {r[f'shot_{name}_build_ms']:.0f} ms)",
        ]
    return lines


SHOT = Suite("shot", _steps, _run, _lines, "shot_points")
"""A five-point shot's re-plans against a move's."""


__all__ = ["DRAGGED", "SHOT", "SHOTS", "TARGET_RATIO"]
