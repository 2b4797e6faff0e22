"""``samen-viz report``: the paper's figures and tables regenerated for a scenario.

Writes, into one folder: the analogs of Figure 3 (the three paths), Figure 4 (optimal vs
brachistochrone distance), Figure 5 (tracking by both controllers) and Figure 6 (tracking
error) as PNG and SVG; Table 1 and Table 2 as Markdown and CSV; the Theorem 2 verdict; a sweep
over ε of t_f, J and the cycloid-fit residual with its plot; and ``report.json`` with every
number. Plotting needs matplotlib (the ``report`` extra); nothing else in samen_viz imports it.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from samen_viz.config import Scenario
from samen_viz.errors import SamenVizError
from samen_viz.study import Plan, TrackReport, get_planner, plan_scenario, track_plan

SWEEP_EPS = (0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5)
"""The ε values of the sweep."""

COLORS = {"optimal": "#e67e22", "brachistochrone": "#2ea043", "linear": "#3478dc"}
LABELS = {"optimal": "optimal", "brachistochrone": "brachistochrone", "linear": "straight line"}


class ReportError(SamenVizError):
    """The report cannot be made (matplotlib missing, or the output folder unusable)."""


@dataclass(frozen=True)
class Report:
    """What a report run produced."""

    folder: Path
    """Where the files are."""
    files: list[Path]
    """Every file written."""
    data: dict[str, Any]
    """The content of report.json."""


def _pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ReportError('the report needs matplotlib: pip install -e ".[report]"') from exc
    return plt


def table1_rows(plan: Plan) -> list[dict[str, Any]]:
    """Table 1 as rows: path, bead time, robot time, J."""
    rows = []
    if plan.optimal is not None:
        rows.append(
            {
                "path": "optimal",
                "bead_time_s": None,
                "robot_time_s": plan.optimal.time,
                "cost": plan.optimal.cost,
            }
        )
    for name in ("brachistochrone", "linear"):
        p = plan.paths[name]
        rows.append(
            {"path": name, "bead_time_s": p.bead_time, "robot_time_s": p.robot_time, "cost": p.cost}
        )
    return rows


def table2_rows(track: TrackReport) -> list[dict[str, Any]]:
    """Table 2 as rows: path, controller and the figures of (3.1)."""
    return [
        {"path": r.path, "controller": r.controller, **r.metrics.to_dict()} for r in track.results
    ]


def _write_table(folder: Path, stem: str, rows: list[dict[str, Any]], title: str) -> list[Path]:
    keys = list(rows[0]) if rows else []
    csv_path = folder / f"{stem}.csv"
    with csv_path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for row in rows:
            w.writerow(
                {
                    k: "" if v is None else (repr(v) if isinstance(v, float) else v)
                    for k, v in row.items()
                }
            )
    md = [f"# {title}", "", "| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for row in rows:
        md.append("| " + " | ".join(_cell(row[k]) for k in keys) + " |")
    md_path = folder / f"{stem}.md"
    md_path.write_text("\n".join(md) + "\n")
    return [csv_path, md_path]


def _cell(v: Any) -> str:
    if v is None:
        return "—"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _save(fig, folder: Path, stem: str) -> list[Path]:
    out = []
    for ext in ("png", "svg"):
        path = folder / f"{stem}.{ext}"
        fig.savefig(path, dpi=150, bbox_inches="tight")
        out.append(path)
    return out


def make_report(
    scenario: Scenario,
    folder: Path,
    progress: Callable[[str], None] | None = None,
) -> Report:
    """Plan, track and sweep ``scenario``; write every figure, table and report.json.

    Raises:
        ReportError: without matplotlib or when ``folder`` cannot be written.
        SamenVizError: for a bad scenario.
    """
    plt = _pyplot()
    step = progress or (lambda what: None)
    try:
        # the folder the user named: only data goes in, nothing is run from it
        folder.mkdir(parents=True, exist_ok=True)  # ok: see above
    except OSError as exc:
        raise ReportError(f"cannot write to {folder}: {exc}") from exc
    files: list[Path] = []

    plan = plan_scenario(scenario)
    step("plan")
    track = track_plan(plan)
    step("tracking")

    # --- Figure 3: the three paths, in the vertical plane through start and goal ---------
    from samen_viz.checks.theorem2 import plane_coordinates

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for name, traj in _trajectories(plan).items():
        if traj is None:
            continue
        q = plane_coordinates(traj.p, scenario.start, scenario.goal)
        ax.plot(q[:, 0], -q[:, 1], color=COLORS[name], label=LABELS[name], lw=2)
    ax.set_xlabel("horizontal distance towards the goal [m]")
    ax.set_ylabel("height relative to the start [m]")
    ax.set_title("Figure 3 — the three paths")
    ax.axis("equal")
    ax.legend()
    files += _save(fig, folder, "figure3_paths")
    plt.close(fig)

    # --- Figure 4: distance between the optimal path and the brachistochrone ------------
    fig, ax = plt.subplots(figsize=(6, 3.5))
    t2 = plan.theorem2
    if t2 is not None and t2.comparison.available:
        ax.plot(t2.comparison.t, 1e3 * t2.comparison.distance, color=COLORS["optimal"])
        ax.axhline(
            1e3 * t2.comparison.tolerance,
            color="k",
            ls="--",
            lw=1,
            label="tolerance (1 % of the chord)",
        )
        ax.legend()
    else:
        ax.text(
            0.5, 0.5, "no brachistochrone for this scenario", ha="center", transform=ax.transAxes
        )
    ax.set_xlabel("time along the optimal trajectory [s]")
    ax.set_ylabel("distance [mm]")
    ax.set_title("Figure 4 — optimal path vs brachistochrone")
    files += _save(fig, folder, "figure4_distance")
    plt.close(fig)

    # --- Figures 5 and 6: tracking of the optimal trajectory ------------------------------
    fig5, ax5 = plt.subplots(figsize=(6, 3.5))
    fig6, ax6 = plt.subplots(figsize=(6, 3.5))
    for r in track.results:
        if r.path != "optimal":
            continue
        style = "-" if r.controller == "pid" else "--"
        label = "PID" if r.controller == "pid" else "sliding mode"
        ax5.plot(r.t, r.p[:, 2], style, label=f"{label}")
        ax6.plot(r.t, 1e3 * r.error, style, label=label)
        ref_t, ref_z = r.t, r.p_ref[:, 2]
    if any(r.path == "optimal" for r in track.results):
        ax5.plot(ref_t, ref_z, color="k", lw=1, label="reference")
    ax5.set_xlabel("t [s]")
    ax5.set_ylabel("z [m]")
    ax5.set_title("Figure 5 — tracking the optimal trajectory")
    ax5.legend()
    ax6.set_xlabel("t [s]")
    ax6.set_ylabel("e [mm]")
    ax6.set_title("Figure 6 — tracking error, Eq. (3.1)")
    ax6.legend()
    files += _save(fig5, folder, "figure5_tracking")
    files += _save(fig6, folder, "figure6_error")
    plt.close(fig5)
    plt.close(fig6)
    step("figures")

    # --- tables -------------------------------------------------------------------------
    t1, t2rows = table1_rows(plan), table2_rows(track)
    files += _write_table(folder, "table1", t1, "Table 1 — times and costs")
    files += _write_table(
        folder,
        "table2",
        t2rows,
        "Table 2 — tracking errors (saturated: samples whose delivered force misses the "
        f"request by more than {track.settings['saturation_tol_N']:g} N)",
    )
    verdict = _verdict(plan)
    from samen_viz.checks.indirect import solve_indirect

    indirect = solve_indirect(scenario, plan.optimal)
    (folder / "theorem2.md").write_text(
        f"# Theorem 2\n\n{verdict}\n\n## The paper's own route\n\n{indirect.summary()}\n"
    )
    files.append(folder / "theorem2.md")
    step("tables")

    # --- the ε sweep ----------------------------------------------------------------------
    sweep = []
    planner = get_planner(scenario.robot, scenario.nodes)
    for eps in SWEEP_EPS:
        p = plan_scenario(scenario.replace(eps=eps), planner=planner)
        fit = p.theorem2.fit if p.theorem2 else None
        cmp = p.theorem2.comparison if p.theorem2 else None
        sweep.append(
            {
                "eps": eps,
                "time_s": p.optimal.time,
                "cost": p.optimal.cost,
                "fit_rms_m": fit.rms if fit and fit.available else None,
                "max_distance_to_brachistochrone_m": (
                    cmp.max_distance if cmp and cmp.available else None
                ),
            }
        )
        step(f"ε = {eps:g}")
    files += _write_table(folder, "eps_sweep", sweep, "Sweep over ε")
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.5))
    e = [r["eps"] for r in sweep]
    ax[0].plot(e, [r["time_s"] for r in sweep], "o-", label="t_f [s]")
    ax[0].set_xlabel("ε")
    ax[0].set_ylabel("t_f [s]")
    ax[0].set_title("final time")
    ax[1].plot(
        e,
        [_mm(r["max_distance_to_brachistochrone_m"]) for r in sweep],
        "o-",
        label="max distance to the brachistochrone",
    )
    ax[1].plot(e, [_mm(r["fit_rms_m"]) for r in sweep], "s--", label="cycloid-fit RMS")
    ax[1].set_xlabel("ε")
    ax[1].set_ylabel("[mm]")
    ax[1].set_title("how close to a brachistochrone")
    ax[1].legend()
    files += _save(fig, folder, "eps_sweep")
    plt.close(fig)

    data = {
        "plan": plan.to_dict(),
        "track": track.to_dict(),
        "table1": t1,
        "table2": t2rows,
        "theorem2": verdict,
        "indirect": indirect.to_dict(),
        "eps_sweep": sweep,
    }
    (folder / "report.json").write_text(json.dumps(data))
    files.append(folder / "report.json")
    step("report.json")
    return Report(folder=folder, files=files, data=data)


def _mm(x: float | None) -> float:
    return math.nan if x is None else 1e3 * x


def _trajectories(plan: Plan):
    from samen_viz.study import references

    return references(plan)


def _verdict(plan: Plan) -> str:
    t2 = plan.theorem2
    if t2 is None:
        return "no optimal plan"
    c = t2.comparison
    if not c.available:
        return f"cannot hold: there is no brachistochrone ({c.reason})"
    word = "holds" if c.is_brachistochrone else "does not hold"
    return (
        f"Theorem 2 {word}: the optimal path strays up to {1e3 * c.max_distance:.2f} mm from "
        f"the brachistochrone (tolerance {1e3 * c.tolerance:.2f} mm, 1 % of the start–goal "
        f"distance; RMS {1e3 * c.rms_distance:.2f} mm)."
    )


__all__ = ["SWEEP_EPS", "Report", "ReportError", "make_report", "table1_rows", "table2_rows"]
