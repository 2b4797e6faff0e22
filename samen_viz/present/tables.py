"""The paper's Table 1 (the paths' times and J) and Table 2 (tracking, Eq. (3.1)) for a plan
and a tracking report, as :class:`~samen_viz.present.table.Table` s."""

from __future__ import annotations

from typing import Any

from samen_viz.present.styles import CONTROLLER_LABELS, CONTROLLER_SHORT, PATH_STYLES
from samen_viz.present.table import Cell, Column, Table, number, word
from samen_viz.sim.metrics import METRICS


def start_words(start_used: str) -> str:
    """Where the optimal planner's winning solve started, in plain words."""
    seeds = {"linear": "the timed straight line", "brachistochrone": "the timed brachistochrone"}
    if start_used == "warm":
        return "started from the previous answer"
    if start_used.startswith("seed:"):
        name = start_used.removeprefix("seed:")
        return f"no solve beat {seeds.get(name, name)}, which is shown instead"
    name, _, via = start_used.partition(" via ")
    words = f"started from {seeds.get(name, name)}"
    return f"{words}, by continuation from {via}" if via else words


def table1(plan: Any) -> Table:
    """Table 1 of the paper for a plan: bead and robot-feasible times and J of each path."""
    sc = plan.scenario
    rows = []
    for name, p in plan.paths.items():
        if name == "optimal":
            note = start_words(p.optimal.start_used)
        elif not p.ok:
            note = f"unavailable: {p.reason}"
        elif name == "brachistochrone" and p.cycloid is not None:
            c = p.cycloid
            note = (
                "vertical drop (r → ∞)"
                if c.r is None
                else f"r = {c.r:.4f} m, θ_end = {c.theta_end:.4f} rad"
            )
        else:
            note = ""
        rows.append(
            {
                "path": word(PATH_STYLES[name].label, name),
                "bead_time_s": number(p.bead_time, 4),
                "robot_time_s": number(p.time, 4),
                "cost": number(p.cost, 4),
                "note": word(note),
            }
        )
    start = ", ".join(f"{v:g}" for v in sc.start)
    goal = ", ".join(f"{v:g}" for v in sc.goal)
    return Table(
        title=f"Table 1 — preset {sc.preset}: start ({start}) m → goal ({goal}) m, at rest at "
        f"both; ε = {sc.eps:g}",
        columns=(
            Column("path", "path", numeric=False),
            Column("bead_time_s", "bead time [s]"),
            Column("robot_time_s", "robot time [s]"),
            Column("cost", "J [s]"),
            Column("note", "note", numeric=False),
        ),
        rows=tuple(rows),
        notes=(
            "bead time: a frictionless bead released at rest under gravity alone, arriving "
            "with speed (the paper's Table 1); robot time: the fastest rest-to-rest motion "
            "along the path within the tension and velocity bounds; J = t_f + ε² ∫ Σ τ² dt, "
            "Eq. (2.20).",
        ),
    )


def table2(report: Any) -> Table:
    """Table 2 of the paper: how each controller tracks each path, Eq. (3.1)."""
    rows = []
    for r in report.results:
        rows.append(
            {
                "path": word(PATH_STYLES[r.path].label, r.path),
                "controller": word(
                    CONTROLLER_LABELS.get(r.controller, r.controller),
                    r.controller,
                    CONTROLLER_SHORT.get(r.controller, ""),
                ),
                **{
                    m.key: number(getattr(r.metrics, m.name), m.digits, m.scale, style=m.style)
                    for m in METRICS
                },
            }
        )
    for path, reason in report.skipped.items():
        rows.append(
            {
                "path": word(PATH_STYLES[path].label, path),
                "controller": word(f"not tracked: {reason}", None),
                **{m.key: Cell(None, "") for m in METRICS},
            }
        )
    c = report.case
    pl = c.plant
    plant = (
        f"plant vs model: mass {100 * pl.mass_error:+g} %, wind {_vec(pl.wind)} N, gust peak "
        f"{_vec(pl.gust)} N from {pl.gust_start:g} s for {pl.gust_duration:g} s, position "
        f"noise σ = {1e3 * pl.noise_std:g} mm"
    )
    return Table(
        title=f"Table 2 — tracking at {c.sim.rate_hz:g} Hz, goal held {c.sim.settle:g} s after "
        "the reference ends",
        columns=(
            Column("path", "path", numeric=False),
            Column("controller", "controller", numeric=False, short="ctrl."),
            *(
                Column(m.key, m.header(), short=m.header(narrow=True) if m.short else "")
                for m in METRICS
            ),
        ),
        rows=tuple(rows),
        notes=(
            plant,
            "e_k = ‖p_k − p_ref,k‖ at every control sample; SSE = Σ e_k², MAE = Σ e_k / n, "
            "Eq. (3.1).",
            f"saturated: samples where the cables delivered a force more than "
            f"{c.sim.saturation_tol:g} N away from the controller's request.",
        ),
    )


def _vec(v: Any) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"


__all__ = ["start_words", "table1", "table2"]
