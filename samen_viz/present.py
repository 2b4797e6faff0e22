"""What samen_viz shows, decided once: the paths' labels and colours, Table 1 and Table 2 as
rows of cells (a value in SI units and its text at the precision that means something), and
the Theorem 2 verdict in words. The command line, the app's panel and the report only lay
these out in their medium; the JSON keeps full precision.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from samen_viz.config import PATH_NAMES
from samen_viz.sim.metrics import METRIC, METRICS

# --------------------------------------------------------------------------------------------
# names, labels, colours
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PathStyle:
    """How one path is named and drawn."""

    name: str
    """Its key (:data:`~samen_viz.config.PATH_NAMES`)."""
    label: str
    """Its name for people."""
    color: str
    """Its colour, ``#rrggbb``: line, ghost, legend and figures."""

    @property
    def rgb(self) -> tuple[int, int, int]:
        """The colour as 0–255 integers."""
        return tuple(int(self.color[i : i + 2], 16) for i in (1, 3, 5))  # type: ignore[return-value]


PATH_STYLES: dict[str, PathStyle] = {
    s.name: s
    for s in (
        PathStyle("optimal", "optimal", "#e67e22"),
        PathStyle("brachistochrone", "brachistochrone", "#2ea043"),
        PathStyle("linear", "straight line", "#3478dc"),
    )
}
"""Every path's style, in :data:`PATH_NAMES` order."""
assert tuple(PATH_STYLES) == PATH_NAMES

CONTROLLER_LABELS = {"pid": "PID", "smc": "sliding mode"}
"""Each controller's name for people."""

CONTROLLER_COLORS = {"pid": "#d62728", "smc": "#1f77b4"}
"""Each controller's colour, the same in the app's charts and the report's figures."""

CONTROLLER_SHORT = {"smc": "SMC"}
"""A controller's name in a narrow table, where it differs (explained under the table)."""

# --------------------------------------------------------------------------------------------
# tables
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Cell:
    """One value of a table: the number (SI) or text, and how it reads."""

    value: Any
    """The value in SI units (None where there is none), as the JSON and CSV carry it."""
    text: str
    """How a person reads it."""
    short: str = ""
    """How it reads in a narrow table (``text`` if empty)."""


@dataclass(frozen=True)
class Column:
    """One column: its key (the JSON and CSV name) and its header for people, with unit."""

    key: str
    """Machine name (``robot_time_s``)."""
    header: str
    """Header for people (``robot time [s]``)."""
    numeric: bool = True
    """Right-aligned number (else left-aligned text)."""
    short: str = ""
    """Header in a narrow table (``header`` if empty)."""


@dataclass(frozen=True)
class Table:
    """A table to lay out: columns and rows of cells, with its title and notes."""

    title: str
    """One line saying what it is."""
    columns: tuple[Column, ...]
    """The columns, in order."""
    rows: tuple[dict[str, Cell], ...]
    """One cell per column key."""
    notes: tuple[str, ...] = ()
    """Sentences that explain the table (definitions, tolerances)."""

    def select(self, *keys: str) -> Table:
        """The same table with only some columns (a narrow medium)."""
        return Table(
            self.title, tuple(c for c in self.columns if c.key in keys), self.rows, self.notes
        )

    def records(self) -> list[dict[str, Any]]:
        """The rows as values by key (for CSV)."""
        return [{c.key: row[c.key].value for c in self.columns} for row in self.rows]

    def text(self, gap: int = 2) -> str:
        """A fixed-width text table (headers, then rows; numbers right-aligned)."""
        widths = [
            max(len(c.header), *(len(r[c.key].text) for r in self.rows)) if self.rows else 0
            for c in self.columns
        ]
        sep = " " * gap

        def line(cells: list[str]) -> str:
            parts = [
                cell.rjust(w) if col.numeric else cell.ljust(w)
                for cell, w, col in zip(cells, widths, self.columns, strict=True)
            ]
            return sep.join(parts).rstrip()

        out = [line([c.header for c in self.columns])]
        out += [line([r[c.key].text for c in self.columns]) for r in self.rows]
        return "\n".join(out)

    def html(self, narrow: bool = False) -> str:
        """An HTML table: units in the headers, numbers right-aligned in their own padded
        columns, nothing wrapped (``data-key`` names each cell's column); ``narrow``: the
        short headers and texts (a side panel)."""
        pad = "padding:0.15em 0.45em;white-space:nowrap"

        def cell(tag: str, col: Column, text: str) -> str:
            style = f"{pad};text-align:{'right' if col.numeric else 'left'}"
            return f'<{tag} data-key="{col.key}" style="{style}">{_escape(text)}</{tag}>'

        def header(c: Column) -> str:
            return (narrow and c.short) or c.header

        def text(c: Cell) -> str:
            return (narrow and c.short) or c.text

        head = "".join(cell("th", c, header(c)) for c in self.columns)
        body = "".join(
            "<tr>" + "".join(cell("td", c, text(r[c.key])) for c in self.columns) + "</tr>"
            for r in self.rows
        )
        return (
            '<table style="border-collapse:collapse;font-size:0.82em;width:100%">'
            f'<thead style="border-bottom:1px solid #ccc"><tr>{head}</tr></thead>'
            f"<tbody>{body}</tbody></table>"
        )

    def markdown(self) -> str:
        """A Markdown table (headers and rows)."""
        head = "| " + " | ".join(c.header for c in self.columns) + " |"
        rule = "|" + "|".join("--:" if c.numeric else ":--" for c in self.columns) + "|"
        body = ["| " + " | ".join(r[c.key].text for c in self.columns) + " |" for r in self.rows]
        return "\n".join([head, rule, *body])


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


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


def number(value: float | None, digits: int, scale: float = 1.0, style: str = "f") -> Cell:
    """A number shown with ``digits`` decimals (``style`` "f") or significant digits ("e"),
    after multiplying by ``scale`` (1e3 for mm); "—" where there is none."""
    if value is None or not math.isfinite(value):
        return Cell(None if value is None else float(value), "—")
    return Cell(float(value), f"{value * scale:.{digits}{style}}")


def word(text: str, value: Any = None, short: str = "") -> Cell:
    """A text cell (its value: ``value``, or the text itself; ``short``: its narrow form)."""
    return Cell(text if value is None else value, text, short)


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


# --------------------------------------------------------------------------------------------
# Theorem 2 in words
# --------------------------------------------------------------------------------------------


def theorem2_verdict(plan: Any) -> str:
    """One sentence: does the optimal path of this plan stay within the tolerance of the
    brachistochrone (the paper's Theorem 2)?"""
    t2 = plan.theorem2
    if t2 is None:
        return "Theorem 2 (the optimal path is a brachistochrone): no optimal plan to check."
    c = t2.comparison
    tol = f"tolerance {1e3 * c.tolerance:.1f} mm, 1 % of the start–goal distance"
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
    return f"Theorem 2 (the optimal path is a brachistochrone): {verdict}."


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


# --------------------------------------------------------------------------------------------
# the atlas
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class AtlasMetric:
    """A column of the atlas as the app colours points by it and the report maps it."""

    key: str
    """Its name in menus and files."""
    label: str
    """Its name for people, with the unit shown."""
    column: str
    """The atlas column (:data:`~samen_viz.atlas.point.COLUMNS`)."""
    scale: float
    """Shown value = column × scale (e.g. 100 for a fraction in %)."""
    unit: str
    """The shown value's unit."""
    diverging: bool = False
    """Centred on zero (a saving that can be a loss), else sequential."""


ATLAS_METRICS: dict[str, AtlasMetric] = {
    m.key: m
    for m in (
        AtlasMetric(
            "saved_vs_linear",
            "time saved vs the straight line",
            "saved_vs_linear_rel",
            100.0,
            "%",
            diverging=True,
        ),
        AtlasMetric(
            "saved_vs_brachistochrone",
            "time saved vs the brachistochrone",
            "saved_vs_brachistochrone_rel",
            100.0,
            "%",
            diverging=True,
        ),
        AtlasMetric(
            "theorem2_distance",
            "optimal ↔ brachistochrone, largest distance",
            "theorem2_distance_m",
            1e3,
            "mm",
        ),
        AtlasMetric("optimal_time", "optimal time t_f", "optimal_time_s", 1.0, "s"),
        AtlasMetric(
            "margin", "capacity margin at the goal", "goal_margin_N", 1.0, "N", diverging=True
        ),
        *(
            AtlasMetric(
                f"{c}_mae",
                f"{CONTROLLER_LABELS[c]} {METRIC['mae'].label} on the optimal path",
                f"optimal_{c}_{METRIC['mae'].key}",
                METRIC["mae"].scale,
                METRIC["mae"].shown_unit,
            )
            for c in ("pid", "smc")
        ),
        AtlasMetric("solver_ms", "optimal planner's solve time", "solver_ms", 1.0, "ms"),
    )
}
"""What an atlas can be coloured by, in menu order."""


LIMIT_PERCENTILES = (2.0, 98.0)
"""The colour scale spans these percentiles of the values (a few extreme points would
otherwise wash the rest out); values beyond are drawn at the scale's ends."""


def limits(values: Any, diverging: bool) -> tuple[float, float]:
    """The colour scale's ends: the :data:`LIMIT_PERCENTILES` of the finite values; symmetric
    about 0 when diverging."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return (-1.0, 1.0) if diverging else (0.0, 1.0)
    lo, hi = (float(x) for x in np.percentile(v, LIMIT_PERCENTILES))
    if diverging:
        m = max(abs(lo), abs(hi)) or 1.0
        return -m, m
    if hi <= lo:
        return lo - 0.5, hi + 0.5
    return lo, hi


def _share_text(share: dict[str, Any]) -> str:
    if not share["of"]:
        return "no point"
    return f"{share['count']} of {share['of']} points ({100 * share['fraction']:.0f} %)"


def atlas_summary_lines(summary: dict[str, Any]) -> list[str]:
    """The answers of an atlas in words (``samen-viz atlas``, the app's Atlas panel)."""
    lines = [
        f"{summary['planned']} of {summary['points']} points planned and tracked"
        + (f"; {summary['failed']} could not be" if summary["failed"] else ""),
        *(
            f"  {r['count']} × {r['code']} (e.g. {r['example']})"
            for r in summary.get("failure_codes", [])[:3]
        ),
        "the robot can hang at rest at the goal at "
        + _share_text(summary["goal_statically_feasible"]),
    ]
    others = (("linear", "the straight line"), ("brachistochrone", "the brachistochrone"))
    for other, label in others:
        sv = summary[f"saved_vs_{other}"]
        rel = sv["rel"]
        median = "" if rel["median"] is None else f"; median {100 * rel['median']:+.1f} %"
        lines.append(
            f"optimal vs {label}: faster by more than {100 * sv['threshold_rel']:g} % at "
            f"{_share_text(sv['saves_more_than_threshold'])}, slower at "
            f"{sv['slower']['count']}{median}"
        )
    th = summary["theorem2"]
    dist = th["distance_m"]["median"]
    far = "" if dist is None else f"; median largest distance {1e3 * dist:.1f} mm"
    lines.append(f"Theorem 2 (optimal = brachistochrone) holds at {_share_text(th['holds'])}{far}")
    lines.append(
        "sliding mode tracks the optimal path with a smaller MAE than PID at "
        + _share_text(summary["smc_tracks_optimal_better"])
    )
    return lines


__all__ = [
    "ATLAS_METRICS",
    "CONTROLLER_COLORS",
    "CONTROLLER_LABELS",
    "CONTROLLER_SHORT",
    "LIMIT_PERCENTILES",
    "PATH_STYLES",
    "AtlasMetric",
    "Cell",
    "Column",
    "PathStyle",
    "Table",
    "atlas_summary_lines",
    "cycloid_fit_text",
    "limits",
    "number",
    "start_words",
    "table1",
    "table2",
    "theorem2_verdict",
    "word",
]
