""":func:`make_report`: plan, track and sweep a case, and write every figure, table and
``report.json`` into one folder (Figures 3 and 4 and the ε sweep drawn here; Figures 5 and 6
by ``report.tracking``; a grid atlas's slices by ``report.atlas``)."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from samen_viz.figures import figure3, figure4
from samen_viz.files import replace_text
from samen_viz.present import (
    PATH_STYLES,
    Column,
    Table,
    cycloid_fit_text,
    number,
    table1,
    table2,
    theorem2_verdict,
)
from samen_viz.report.atlas import atlas_figures
from samen_viz.report.output import ReportError, pyplot, save, write_table
from samen_viz.report.tracking import tracking_figures
from samen_viz.study.case import Case
from samen_viz.study.plan import get_planner, plan_case
from samen_viz.study.track import track_case

SWEEP_EPS = (0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5)
"""The ε values of the sweep."""


@dataclass(frozen=True)
class Report:
    """What a report run produced."""

    folder: Path
    """Where the files are."""
    files: list[Path]
    """Every file written."""
    data: dict[str, Any]
    """The content of report.json."""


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
    plt = pyplot()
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
        ax.plot(
            path.along_m,
            path.height_m,
            color=style.color,
            ls=style.mpl_linestyle(2.0),
            label=style.label,
            lw=2,
        )
    ax.set_xlabel("horizontal distance towards the goal [m]")
    ax.set_ylabel("height relative to the start [m]")
    ax.set_title("Figure 3 — the three paths")
    ax.axis("equal")
    ax.legend()
    files += save(fig, folder, "figure3_paths")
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
    files += save(fig, folder, "figure4_distance")
    plt.close(fig)

    # --- Figures 5 and 6: tracking of the optimal trajectory ------------------------------
    fig5, fig6 = tracking_figures(plt, case, plan, track)
    files += save(fig5, folder, "figure5_tracking")
    files += save(fig6, folder, "figure6_error")
    plt.close(fig5)
    plt.close(fig6)
    step("figures")

    # --- tables -------------------------------------------------------------------------
    tab1, tab2 = table1(plan), table2(track)
    files += write_table(folder, "table1", tab1)
    files += write_table(folder, "table2", tab2)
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
    files += write_table(folder, "eps_sweep", _sweep_table(sweep))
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
    files += save(fig, folder, "eps_sweep")
    plt.close(fig)

    data = {
        "plan": plan.to_dict(case),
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


__all__ = ["SWEEP_EPS", "Report", "make_report"]
