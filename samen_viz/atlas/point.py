"""One point of an atlas: a full plan and tracking run from a start to a goal, as one row.

:data:`COLUMNS` is the atlas's schema — every column's name, type, unit and meaning — used by
the writer (the Parquet schema), the app (a colour bar's unit) and the docs. A point that
cannot be planned or tracked is still a row: ``ok`` is false, ``code`` says why as a constant
(:class:`~samen_viz.outcome.Code`, what the summary counts) and ``reason`` in words, with
whatever was computed before it failed.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from samen_viz.config import PATH_NAMES
from samen_viz.errors import SamenVizError
from samen_viz.outcome import Code
from samen_viz.robot import in_box
from samen_viz.sim.metrics import METRIC, MetricSpec
from samen_viz.study.case import Case
from samen_viz.wrench import capacity_margin

CONTROLLERS = ("pid", "smc")
"""The tracking controllers, in Table 2's order."""

TRACKED_METRICS: tuple[MetricSpec, ...] = tuple(METRIC[n] for n in ("mae", "sse", "max_error"))
"""The tracking figures a row keeps per path and controller (columns ``<path>_<ctrl>_<key>``)."""

SAVING_THRESHOLD = 0.01
"""A relative time saving counted as "the optimal path saves" in the summary (1 %)."""


@dataclass(frozen=True)
class Column:
    """One column of the atlas table."""

    name: str
    """Column name; the unit is its suffix (``_s``, ``_m``, ``_N``, …)."""
    kind: str
    """``"float"``, ``"int"``, ``"bool"`` or ``"str"``; any value may be missing (null)."""
    unit: str
    """SI unit, ``""`` for a count, a flag or a ratio, ``"-"`` for text."""
    doc: str
    """What it holds."""


def _columns() -> tuple[Column, ...]:
    cols = [
        Column("index", "int", "", "the point's number (the order of the inputs)"),
        Column("chunk", "int", "", "the task that computed it"),
        *(Column(f"start_{a}_m", "float", "m", f"start {a}") for a in "xyz"),
        *(Column(f"goal_{a}_m", "float", "m", f"goal {a}") for a in "xyz"),
        Column("distance_m", "float", "m", "straight-line distance from start to goal"),
        Column("ok", "bool", "", "planned and tracked; false: see code and reason"),
        Column("code", "str", "-", "why not, as a constant: ok, out_of_reach, too_close, …"),
        Column("reason", "str", "-", "why the point could not be planned or tracked, in words"),
        Column(
            "goal_static_feasible",
            "bool",
            "",
            "the goal is in the frame's box and the robot can hang there at rest within its "
            "tension bounds",
        ),
        Column(
            "goal_margin_N",
            "float",
            "N",
            "capacity margin at the goal at rest: the extra force, in any direction, the "
            "cables can still make (negative: cannot hang there; missing outside the frame's "
            "box); CONVENTIONS.md",
        ),
    ]
    for p in PATH_NAMES:
        cols += [
            Column(f"{p}_ok", "bool", "", f"the {p} path exists and is feasible"),
            Column(f"{p}_code", "str", "-", "why not, as a constant (above_start, …)"),
            Column(f"{p}_reason", "str", "-", f"why the {p} path is not ok, in words"),
        ]
        if p != "optimal":
            cols.append(Column(f"{p}_bead_time_s", "float", "s", f"a bead's time on the {p} path"))
        what = "final time t_f" if p == "optimal" else "robot-feasible rest-to-rest time"
        cols += [
            Column(f"{p}_time_s", "float", "s", f"the {p} path's {what}"),
            Column(f"{p}_cost_s", "float", "s", f"J of Eq. (2.20) of the {p} path at ε"),
        ]
    for other in ("linear", "brachistochrone"):
        cols += [
            Column(
                f"saved_vs_{other}_s",
                "float",
                "s",
                f"the {other} path's time minus the optimal path's (negative: slower)",
            ),
            Column(
                f"saved_vs_{other}_rel",
                "float",
                "",
                f"saved_vs_{other}_s over the {other} path's time (a fraction; the app and "
                "the report show %)",
            ),
        ]
    cols += [
        Column(
            "theorem2_distance_m",
            "float",
            "m",
            "largest distance of the optimal path from the brachistochrone (Figure 4)",
        ),
        Column("theorem2_tolerance_m", "float", "m", "the distance under which Theorem 2 holds"),
        Column(
            "theorem2_holds",
            "bool",
            "",
            "the optimal path is the brachistochrone within the tolerance (null: no "
            "brachistochrone to compare)",
        ),
        Column("theorem2_reason", "str", "-", "why there is no comparison"),
    ]
    for p in PATH_NAMES:
        for c in CONTROLLERS:
            cols += [
                Column(f"{p}_{c}_{m.key}", "float", m.unit, f"{m.doc}, of {c} on the {p} path")
                for m in TRACKED_METRICS
            ]
    cols += [
        Column("solver_status", "str", "-", "the optimal planner's status"),
        Column("solver_iterations", "int", "", "iterations of the winning solve"),
        Column("solver_ms", "float", "ms", "wall time of every solve tried"),
        Column("plan_ms", "float", "ms", "wall time of the three paths and Theorem 2"),
        Column("track_ms", "float", "ms", "wall time of the six tracking runs"),
        Column("point_ms", "float", "ms", "wall time of the whole point"),
    ]
    return tuple(cols)


COLUMNS: tuple[Column, ...] = _columns()
"""The atlas's columns, in table order."""

TIMING_COLUMNS = ("solver_ms", "plan_ms", "track_ms", "point_ms", "chunk")
"""Columns that depend on the machine and the schedule, not on the inputs."""

COLUMN_BY_NAME = {c.name: c for c in COLUMNS}


def empty_row(index: int, start: ArrayLike, goal: ArrayLike) -> dict[str, Any]:
    """A row with the point's geometry and every other column missing."""
    s = np.asarray(start, dtype=float)
    g = np.asarray(goal, dtype=float)
    row: dict[str, Any] = dict.fromkeys(COLUMN_BY_NAME)
    row |= {"index": int(index), "ok": False}
    row |= {f"start_{a}_m": float(v) for a, v in zip("xyz", s, strict=True)}
    row |= {f"goal_{a}_m": float(v) for a, v in zip("xyz", g, strict=True)}
    with np.errstate(over="ignore"):  # a goal ~1e154 m away: no distance, not a warning
        row["distance_m"] = _finite(float(np.linalg.norm(g - s)))
    return row


def _finite(x: float | None) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def atlas_point(case: Case, index: int, start: ArrayLike, goal: ArrayLike) -> dict[str, Any]:
    """Plan the three paths from ``start`` to ``goal`` with the case's settings, check
    Theorem 2, track each path with both controllers: one row of :data:`COLUMNS`.

    Never raises for a point: a point outside the workspace, a planner that fails, even a
    bug, gives ``ok = False`` and the reason.
    """
    t0 = time.perf_counter()
    row = empty_row(index, start, goal)
    robot = case.scenario.robot
    g = np.asarray(goal, dtype=float)
    row["goal_static_feasible"] = False  # outside the box it cannot hang there either
    if np.all(np.isfinite(g)) and bool(in_box(robot, g)):
        # only in the box: outside it the robot cannot be, and the margin is left missing
        # rather than a number of room that is not there (CONVENTIONS.md)
        margin = float(capacity_margin(robot, g))
        row["goal_margin_N"] = _finite(margin)
        row["goal_static_feasible"] = bool(margin >= 0.0)
    try:
        _plan_and_track(case, start, goal, row)
    except SamenVizError as exc:
        row["code"], row["reason"] = str(exc.code), str(exc)
    except Exception as exc:  # a bug must not lose the row: it is reported in it
        row["code"] = str(Code.INTERNAL)
        row["reason"] = f"internal failure ({type(exc).__name__}: {exc})"
    row["point_ms"] = 1e3 * (time.perf_counter() - t0)
    return row


def _plan_and_track(case: Case, start: ArrayLike, goal: ArrayLike, row: dict[str, Any]) -> None:
    # Imported here: the planners load CasADi and SciPy, which the spec's checks do not need.
    from samen_viz.checks.theorem2 import compare_optimal
    from samen_viz.study.plan import plan_case
    from samen_viz.study.track import track_case

    sc = case.scenario.replace(start=tuple(map(float, start)), goal=tuple(map(float, goal)))
    point_case = case.replace(scenario=sc)  # checks both points: WorkspaceError if not
    t0 = time.perf_counter()
    # Cold, so that a row never depends on the point computed before it; Theorem 2's verdict
    # needs Figure 4's distance only, not the cycloid fit (a third of a point's time).
    plan = plan_case(point_case, theorem2=False)
    opt = plan.optimal
    cmp = (
        compare_optimal(opt.trajectory, plan.cycloid, sc.start, sc.goal)
        if opt is not None
        else None
    )
    row["plan_ms"] = 1e3 * (time.perf_counter() - t0)
    for name, path in plan.paths.items():
        row[f"{name}_ok"] = path.ok
        row[f"{name}_code"] = str(path.code)
        row[f"{name}_reason"] = path.reason
        if name != "optimal":
            row[f"{name}_bead_time_s"] = _finite(path.bead_time)
        row[f"{name}_time_s"] = _finite(path.time)
        row[f"{name}_cost_s"] = _finite(path.cost)
    if opt is not None:
        row["solver_status"] = opt.status
        row["solver_iterations"] = int(opt.iterations)
        row["solver_ms"] = float(opt.solve_ms)
        for other in ("linear", "brachistochrone"):
            t_other = row[f"{other}_time_s"]
            if t_other is not None:
                saved = t_other - opt.time
                row[f"saved_vs_{other}_s"] = saved
                row[f"saved_vs_{other}_rel"] = saved / t_other
    if cmp is not None:
        row["theorem2_tolerance_m"] = _finite(cmp.tolerance)
        if cmp.ok:
            row["theorem2_distance_m"] = _finite(cmp.max_distance)
            row["theorem2_holds"] = bool(cmp.is_brachistochrone)
        else:
            row["theorem2_reason"] = cmp.reason
    t0 = time.perf_counter()
    report = track_case(point_case, plan)
    row["track_ms"] = 1e3 * (time.perf_counter() - t0)
    for r in report.results:
        for m in TRACKED_METRICS:
            row[f"{r.path}_{r.controller}_{m.key}"] = getattr(r.metrics, m.name)
    row["ok"], row["code"] = True, str(Code.OK)


__all__ = [
    "COLUMNS",
    "COLUMN_BY_NAME",
    "CONTROLLERS",
    "SAVING_THRESHOLD",
    "TIMING_COLUMNS",
    "TRACKED_METRICS",
    "Column",
    "atlas_point",
    "empty_row",
]
