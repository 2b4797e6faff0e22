"""The paper's Table 1 (the paths' times and J; a shot's segment by segment) and Table 2
(tracking, Eq. (3.1)) for a plan and a tracking report, as
:class:`~samen_viz.present.table.Table` s."""

from __future__ import annotations

from typing import Any

from samen_viz.planning.shot import MIXED_START, STOPS_START
from samen_viz.present.styles import CONTROLLER_LABELS, CONTROLLER_SHORT, PATH_STYLES
from samen_viz.present.table import Cell, Column, Table, number, word
from samen_viz.sim.metrics import METRICS


def start_words(start_used: str) -> str:
    """Where the optimal planner's winning solve started, in plain words."""
    seeds = {"linear": "the timed straight line", "brachistochrone": "the timed brachistochrone"}
    if start_used == "warm":
        return "started from the previous answer"
    if start_used == STOPS_START:
        return "started from the answer that stops at every point"
    if start_used == MIXED_START:
        return "started, part by part between the stops, from different answers"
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


def shot_table1(plan: Any) -> Table:
    """Table 1 of a shot (issue 21): each classic path segment by segment, then its total —
    bead time, robot time and J_j of each segment (J the sum) — and where each pass is
    carried through at speed or timed at rest because the path turns there."""
    sc = plan.scenario
    eps, r_d = sc.eps, sc.robot.drum_radius
    points, passes = sc.points, sc.passes
    rows = []
    for name, p in plan.paths.items():
        sp = getattr(p, "shot", None)
        if sp is None:  # the optimal path: its phases
            if p.optimal is not None:
                rows += _optimal_shot_rows(p.optimal, passes)
            continue
        label = PATH_STYLES[name].label
        for seg in sp.segments:
            rows.append(
                {
                    "path": Cell(name, label if seg.index == 0 else ""),
                    "segment": word(f"{seg.index + 1} → {seg.index + 2}", seg.index),
                    "bead_time_s": number(seg.bead_time, 4),
                    "robot_time_s": number(seg.time, 4),
                    "cost": number(seg.cost(eps, r_d), 4),
                    "note": word(_segment_note(seg, passes[seg.index + 1])),
                }
            )
        rows.append(
            {
                "path": Cell(name, ""),
                "segment": word("total", None),
                "bead_time_s": number(sp.bead_time, 4),
                "robot_time_s": number(p.time, 4),
                "cost": number(p.cost, 4),
                "note": word("" if p.ok else f"unavailable: {p.reason}"),
            }
        )
    listed = "; ".join(
        f"{i + 1} ({', '.join(f'{v:g}' for v in pt)}) {'pass' if ps else 'stop'}"
        for i, (pt, ps) in enumerate(zip(points, passes, strict=True))
    )
    return Table(
        title=f"Table 1 — preset {sc.preset}: a shot through {len(points)} points, at rest at "
        f"the stops; ε = {eps:g}",
        columns=(
            Column("path", "path", numeric=False),
            Column("segment", "segment", numeric=False),
            Column("bead_time_s", "bead time [s]"),
            Column("robot_time_s", "robot time [s]"),
            Column("cost", "J [s]"),
            Column("note", "note", numeric=False),
        ),
        rows=tuple(rows),
        notes=(
            f"points [m]: {listed}.",
            "bead time: a frictionless bead released at rest at the segment's first point "
            "(the paper's Table 1; total: their sum); robot time: from the arrival at its first "
            "point to the arrival at its last in the fastest motion through the points within "
            "the tension and velocity bounds, at rest at every stop and wherever the path "
            "turns at a pass (a finite force cannot turn a velocity at once); J_j = T_j + ε² "
            "∫ Σ τ² dt over the segment, Eq. (2.20), and J their sum.",
        ),
    )


def _optimal_shot_rows(opt: Any, passes: tuple[bool, ...]) -> list[dict[str, Cell]]:
    """The optimal shot's rows: each phase's time and J_j (no bead), then the whole; a pass's
    note gives the speed the camera goes through it at."""
    label = PATH_STYLES["optimal"].label
    speeds = opt.speeds
    rows = []
    for j, (t_j, j_j) in enumerate(zip(opt.phase_times, opt.phase_costs, strict=True)):
        end = j + 2
        note = f"through {end} at {speeds[j + 1]:.3g} m/s" if passes[j + 1] else ""
        rows.append(
            {
                "path": Cell("optimal", label if j == 0 else ""),
                "segment": word(f"{j + 1} → {end}", j),
                "bead_time_s": number(None, 4),
                "robot_time_s": number(t_j, 4),
                "cost": number(j_j, 4),
                "note": word(note),
            }
        )
    rows.append(
        {
            "path": Cell("optimal", ""),
            "segment": word("total", None),
            "bead_time_s": number(None, 4),
            "robot_time_s": number(opt.time, 4),
            "cost": number(opt.cost, 4),
            "note": word(start_words(opt.start_used)),
        }
    )
    return rows


def _segment_note(seg: Any, passes: bool) -> str:
    """A segment's note: why it is unavailable, else its cycloid and how it reaches its last
    point (at speed through a pass, or at rest where the path turns at one)."""
    if not seg.ok:
        return f"unavailable: {seg.reason}"
    words = []
    c = seg.cycloid
    if c is not None:
        words.append(
            "vertical drop" if c.r is None else f"r = {c.r:.4f} m, θ_end = {c.theta_end:.4f} rad"
        )
    end = seg.index + 2
    if passes and seg.end_speed is not None and seg.end_speed > 0.0:
        words.append(f"through {end} at {seg.end_speed:.3g} m/s")
    elif passes:
        words.append(f"at rest at {end}: it turns there")
    return ", ".join(words)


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


__all__ = ["shot_table1", "start_words", "table1", "table2"]
