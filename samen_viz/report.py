"""``samen-viz report``: the paper's figures and tables regenerated for a scenario.

Writes, into one folder: the analogs of Figure 3 (the three paths), Figure 4 (optimal vs
brachistochrone distance), Figure 5 (tracking by both controllers) and Figure 6 (tracking
error) as PNG and SVG; Table 1 and Table 2 as Markdown and CSV; the Theorem 2 verdict; a sweep
over ε of t_f, J and the cycloid-fit residual with its plot; and ``report.json`` with every
number. Plotting needs matplotlib (the ``report`` extra); nothing else in samen_viz imports it.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from samen_viz.errors import SamenVizError
from samen_viz.figures import figure3, figure4
from samen_viz.files import replace_text, replace_with
from samen_viz.present import (
    ATLAS_METRICS,
    CONTROLLER_COLORS,
    CONTROLLER_LABELS,
    PATH_STYLES,
    Column,
    Table,
    cycloid_fit_text,
    limits,
    number,
    table1,
    table2,
    theorem2_verdict,
)
from samen_viz.study.case import Case
from samen_viz.study.plan import get_planner, plan_case
from samen_viz.study.track import track_case

SWEEP_EPS = (0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5)
"""The ε values of the sweep."""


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


def _csv_cell(v: Any) -> Any:
    return "" if v is None else (repr(v) if isinstance(v, float) else v)


def _write_table(folder: Path, stem: str, table: Table) -> list[Path]:
    """``<stem>.csv`` (every value at full precision, SI, machine keys) and ``<stem>.md``
    (the same rows as the command line prints them)."""
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=[c.key for c in table.columns])
    w.writeheader()
    for row in table.records():
        w.writerow({k: _csv_cell(v) for k, v in row.items()})
    notes = "".join(f"\n{note}\n" for note in table.notes)
    return [
        replace_text(folder / f"{stem}.csv", buf.getvalue()),
        replace_text(folder / f"{stem}.md", f"# {table.title}\n\n{table.markdown()}\n{notes}"),
    ]


def _save(fig, folder: Path, stem: str) -> list[Path]:
    return [
        replace_with(
            folder / f"{stem}.{ext}",
            lambda fh, ext=ext: fig.savefig(fh, format=ext, dpi=150, bbox_inches="tight"),
        )
        for ext in ("png", "svg")
    ]


def make_report(
    case: Case,
    folder: Path,
    progress: Callable[[str], None] | None = None,
    atlas: Any = None,
) -> Report:
    """Plan, track and sweep a case; write every figure, table and report.json (and, given a
    loaded grid atlas, its slices: :func:`atlas_figures`).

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

    scenario = case.scenario
    plan = plan_case(case)
    step("plan")
    track = track_case(case, plan)
    step("tracking")

    # --- Figure 3: the three paths, in the vertical plane through start and goal ---------
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for name, path in figure3(plan.trajectories(), scenario.start, scenario.goal).paths.items():
        style = PATH_STYLES[name]
        ax.plot(path.along_m, path.height_m, color=style.color, label=style.label, lw=2)
    ax.set_xlabel("horizontal distance towards the goal [m]")
    ax.set_ylabel("height relative to the start [m]")
    ax.set_title("Figure 3 — the three paths")
    ax.axis("equal")
    ax.legend()
    files += _save(fig, folder, "figure3_paths")
    plt.close(fig)

    # --- Figure 4: distance between the optimal path and the brachistochrone ------------
    fig, ax = plt.subplots(figsize=(6, 3.5))
    f4 = figure4(plan.theorem2.comparison if plan.theorem2 is not None else None)
    if f4.ok:
        ax.plot(f4.t_s, 1e3 * f4.distance_m, color=PATH_STYLES["optimal"].color)
        ax.axhline(
            1e3 * f4.tolerance_m,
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
    fig5, fig6 = tracking_figures(plt, case, plan, track)
    files += _save(fig5, folder, "figure5_tracking")
    files += _save(fig6, folder, "figure6_error")
    plt.close(fig5)
    plt.close(fig6)
    step("figures")

    # --- tables -------------------------------------------------------------------------
    tab1, tab2 = table1(plan), table2(track)
    files += _write_table(folder, "table1", tab1)
    files += _write_table(folder, "table2", tab2)
    verdict = theorem2_verdict(plan)
    from samen_viz.checks.indirect import solve_indirect

    indirect = solve_indirect(scenario, plan.optimal)
    files.append(
        replace_text(
            folder / "theorem2.md",
            f"# Theorem 2\n\n{verdict}\n\n{cycloid_fit_text(plan)}\n\n## The paper's own "
            f"route\n\n{indirect.summary()}\n",
        )
    )
    step("tables")

    # --- the ε sweep ----------------------------------------------------------------------
    sweep = []
    planner = get_planner(scenario.robot, scenario.nodes)
    for eps in SWEEP_EPS:
        # warm from the previous ε (never worse than the timed paths: the planner checks)
        p = plan_case(case.replace(scenario=scenario.replace(eps=eps)), planner=planner, warm=True)
        fit = p.theorem2.fit if p.theorem2 else None
        cmp = p.theorem2.comparison if p.theorem2 else None
        sweep.append(
            {
                "eps": eps,
                "time_s": p.optimal.time,
                "cost": p.optimal.cost,
                "fit_rms_m": fit.rms if fit and fit.ok else None,
                "max_distance_to_brachistochrone_m": (cmp.max_distance if cmp and cmp.ok else None),
            }
        )
        step(f"ε = {eps:g}")
    files += _write_table(folder, "eps_sweep", _sweep_table(sweep))
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.5))
    e = [r["eps"] for r in sweep]
    ax[0].plot(e, [r["time_s"] for r in sweep], "o-", label="t_f [s]")
    ax[0].set_xlabel("ε [1/(N·m)]")
    ax[0].set_ylabel("t_f [s]")
    ax[0].set_title("final time")
    ax[1].plot(
        e,
        [_mm(r["max_distance_to_brachistochrone_m"]) for r in sweep],
        "o-",
        label="max distance to the brachistochrone",
    )
    ax[1].plot(e, [_mm(r["fit_rms_m"]) for r in sweep], "s--", label="cycloid-fit RMS")
    ax[1].set_xlabel("ε [1/(N·m)]")
    ax[1].set_ylabel("distance [mm]")
    ax[1].set_title("how close to a brachistochrone")
    # below the axes: inside, it covered the ε = 0 points
    ax[1].legend(loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2, fontsize="small")
    files += _save(fig, folder, "eps_sweep")
    plt.close(fig)

    data = {
        "plan": plan.to_dict(),
        "track": track.to_dict(),
        "table1": tab1.records(),
        "table2": tab2.records(),
        "theorem2": verdict,
        "indirect": indirect.to_dict(),
        "eps_sweep": sweep,
    }
    if atlas is not None:
        files += atlas_figures(atlas, folder)
        data["atlas"] = {"folder": str(atlas.folder), "summary": atlas.record["summary"]}
        step("atlas slices")
    files.append(replace_text(folder / "report.json", json.dumps(data)))
    step("report.json")
    return Report(folder=folder, files=files, data=data)


_CONTROLLER_LINES = {
    name: {"color": CONTROLLER_COLORS[name], "ls": ls, "lw": 1.4, "label": CONTROLLER_LABELS[name]}
    for name, ls in (("pid", "-"), ("smc", "--"))
}
"""How Figures 5 and 6 draw each controller (the app's colours and names)."""


MAX_SLICES = 6
"""Most horizontal slices drawn for one column (evenly chosen heights beyond that)."""


def atlas_figures(
    atlas: Any, folder: Path, metrics: tuple[str, ...] = tuple(ATLAS_METRICS)
) -> list[Path]:
    """Columns of a grid atlas on slices, one PNG each (``atlas_<metric>.png``): above,
    horizontal slices (one panel a height, the top first, ★ the start); below, the vertical
    slices through the middle of the frame along x and along y. Dark grey: no value there.

    Raises:
        ReportError: for an atlas of pairs (it has no slices), or without matplotlib.
    """
    plt = _pyplot()
    inputs = atlas.record["inputs"]
    grid = inputs["grid"]
    if grid is None:
        raise ReportError(
            f"the atlas in {str(atlas.folder)!r} is of pairs, not a grid: it has no slices"
        )
    nx, ny, nz = grid
    robot = inputs["case"]["scenario"]["robot"]
    anchors = np.asarray(robot["anchors"], dtype=float)
    lo = np.array([anchors[:, 0].min(), anchors[:, 1].min(), robot["floor_z"]])
    hi = np.array([anchors[:, 0].max(), anchors[:, 1].max(), 0.0])
    edges = [np.linspace(lo[d], hi[d], n + 1) for d, n in enumerate(grid)]
    centre = [0.5 * (e[:-1] + e[1:]) for e in edges]
    start = np.asarray(inputs["starts_m"][0], dtype=float)
    levels = np.unique(np.linspace(nz - 1, 0, min(nz, MAX_SLICES)).round().astype(int))[::-1]
    files: list[Path] = []
    for key in metrics:
        metric = ATLAS_METRICS[key]
        v = (atlas.column(metric.column) * metric.scale).reshape(nx, ny, nz)
        vmin, vmax = limits(v, metric.diverging)
        cmap = plt.get_cmap("RdBu_r" if metric.diverging else "viridis").with_extremes(
            bad="#404040"
        )
        style = {"cmap": cmap, "vmin": vmin, "vmax": vmax, "shading": "flat"}
        label = f"{metric.label} [{metric.unit}]"
        fig = plt.figure(figsize=(max(9.0, 2.6 * len(levels)), 6.6), layout="constrained")
        top, bottom = fig.subfigures(2, 1, height_ratios=(1.25, 1.0))
        axes = top.subplots(1, len(levels), squeeze=False)[0]
        for n, (ax, zk) in enumerate(zip(axes, levels, strict=True)):
            mesh = ax.pcolormesh(edges[0], edges[1], np.ma.masked_invalid(v[:, :, zk].T), **style)
            ax.plot(*start[:2], marker="*", color="k", ms=9, ls="")
            ax.set_title(f"z = {centre[2][zk]:.2f} m", fontsize="medium")
            ax.set_aspect("equal")
            ax.set_xlabel("x [m]")
            if n == 0:
                ax.set_ylabel("y [m]")
        ax_x, ax_y = bottom.subplots(1, 2)
        j, i = ny // 2, nx // 2
        ax_x.pcolormesh(edges[0], edges[2], np.ma.masked_invalid(v[:, j, :].T), **style)
        ax_x.set_title(f"vertical slice y = {centre[1][j]:.2f} m", fontsize="medium")
        ax_x.set_xlabel("x [m]")
        ax_y.pcolormesh(edges[1], edges[2], np.ma.masked_invalid(v[i, :, :].T), **style)
        ax_y.set_title(f"vertical slice x = {centre[0][i]:.2f} m", fontsize="medium")
        ax_y.set_xlabel("y [m]")
        for ax in (ax_x, ax_y):
            ax.set_ylabel("z [m]")
        for sub, axs in ((top, list(axes)), (bottom, [ax_x, ax_y])):
            bar = sub.colorbar(mesh, ax=axs, shrink=0.9)
            bar.set_label(f"[{metric.unit}]")
        sc = inputs["case"]["scenario"]
        fig.suptitle(
            f"{atlas.folder.name}: {label} — ε = {sc['eps']:g}, {sc['nodes']} nodes "
            "(★ the start; dark grey: no value)"
        )
        files.append(
            replace_with(
                folder / f"atlas_{metric.key}.png",
                lambda fh, fig=fig: fig.savefig(fh, format="png", dpi=120),
            )
        )
        plt.close(fig)
    return files


def _mark_disturbance(ax, gust_start: float, gust_duration: float, optimal) -> None:
    """Shade the gust's window and mark where the reference motion ends."""
    ax.axvspan(gust_start, gust_start + gust_duration, color="0.85", zorder=0, label="gust")
    if optimal is not None:
        ax.axvline(optimal.time, color="0.4", ls=":", lw=1, label="reference ends (t_f)")


def tracking_figures(plt, case: Case, plan, track) -> tuple[Any, Any]:
    """Figures 5 and 6 for the optimal trajectory: each axis's deviation from the reference
    (three panels) and the 3-D error of Eq. (3.1), both controllers, the gust shaded."""
    runs = [r for r in track.results if r.path == "optimal"]
    fig5, ax5 = plt.subplots(3, 1, figsize=(6.5, 6.0), sharex=True)
    fig6, ax6 = plt.subplots(figsize=(6, 3.5))
    for r in runs:
        style = _CONTROLLER_LINES[r.controller]
        for i in range(3):
            ax5[i].plot(r.t, 1e3 * (r.p[:, i] - r.p_ref[:, i]), **style)
        ax6.plot(r.t, 1e3 * r.error, **style)
    plant = case.plant
    for ax in (*ax5, ax6):
        _mark_disturbance(ax, plant.gust_start, plant.gust_duration, plan.optimal)
    for i, axis in enumerate("xyz"):
        ax5[i].set_ylabel(f"{axis} − {axis}_ref [mm]")
        ax5[i].axhline(0.0, color="k", lw=0.6)
    ax5[-1].set_xlabel("t [s]")
    ax5[0].set_title("Figure 5 — tracking the optimal trajectory: deviation per axis")
    fig5.align_ylabels(ax5)
    _legend_below(fig5, ax5[0])
    ax6.set_xlabel("t [s]")
    ax6.set_ylabel("|p − p_ref| [mm]")
    ax6.set_title("Figure 6 — tracking error, Eq. (3.1)")
    _legend_below(fig6, ax6)
    return fig5, fig6


def _legend_below(fig, ax) -> None:
    """One legend under the axes, in a row, where it covers no curve."""
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(
        handles, labels, loc="lower center", ncol=len(labels), fontsize="small", frameon=False
    )


def _mm(x: float | None) -> float:
    return math.nan if x is None else 1e3 * x


def _sweep_table(sweep: list[dict[str, Any]]) -> Table:
    rows = [
        {
            "eps": number(r["eps"], 2),
            "time_s": number(r["time_s"], 5),
            "cost": number(r["cost"], 5),
            "max_distance_to_brachistochrone_m": number(
                r["max_distance_to_brachistochrone_m"], 1, 1e3
            ),
            "fit_rms_m": number(r["fit_rms_m"], 1, 1e3),
        }
        for r in sweep
    ]
    columns = (
        Column("eps", "ε [1/(N·m)]"),
        Column("time_s", "t_f [s]"),
        Column("cost", "J [s]"),
        Column("max_distance_to_brachistochrone_m", "largest distance to the brachistochrone [mm]"),
        Column("fit_rms_m", "cycloid-fit RMS [mm]"),
    )
    return Table(
        "Sweep over ε: how close the optimal path comes to a brachistochrone", columns, tuple(rows)
    )


__all__ = ["SWEEP_EPS", "Report", "ReportError", "make_report", "tracking_figures"]
