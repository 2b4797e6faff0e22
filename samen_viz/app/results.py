"""The results panel, under the controls: a *Results* tab (Table 1 and Table 2 as HTML
tables with units in the headers, one padded column a value, shown whole; under them their
notes — a path that could not be planned or tracked, what "saturated" means — and the
Theorem 2 verdict) and a *Plots* tab with the four live uPlot charts — the paths in their
vertical plane (the paper's Figure 3) with the race's positions, the tracking error
(Figure 6), the distance to the brachistochrone (Figure 4) and the cable tensions, each with
its axes titled and the race time marked.

:class:`ResultsPanel` holds their handles and fills them; the app's :class:`~samen_viz.app.
panel.Panel` composes it beside the controls and says which run is followed.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import viser
import viser.uplot as up
from numpy.typing import NDArray

from samen_viz.app.engine import Snapshot
from samen_viz.config import PATH_NAMES
from samen_viz.figures import figure3, figure4
from samen_viz.present import (
    CONTROLLER_COLORS,
    CONTROLLER_DASHES,
    CONTROLLER_LABELS,
    PATH_STYLES,
    css_dash_background,
    cycloid_fit_text,
    start_words,
    table1,
    table2,
    theorem2_verdict,
)
from samen_viz.sim.metrics import METRIC
from samen_viz.study.case import Case
from samen_viz.study.plan import Plan

FloatArray = NDArray[np.float64]

SCROLLBAR_PX = 12
"""Room kept right of the tables for the panel's scrollbar, so that it covers no digit."""

ERROR_GAINS = ("1", "10", "100", "1000")
"""The choices of the tracked path's error magnification."""

CABLE_COLORS = ("#8c564b", "#e377c2", "#7f7f7f", "#bcbd22")
"""Colours of cables 0–3 in the tension plot."""

FIGURE3_POINTS = 200
"""Samples of each path along the chord in the Figure 3 chart."""

PLOT_POINTS = 300
"""Most samples a time chart is sent (a chart is about 400 px wide; the runs have one sample a
millisecond): fewer bytes for the page to take in at every refresh of the race marker."""

_NOW = "now"
_SCALES = {
    "x": up.Scale(time=False, auto=True),
    _NOW: up.Scale(time=False, auto=False, range=(0.0, 1.0)),
}


def swatch(color: str, label: str, dash: tuple[float, ...] = (), height_px: float = 3.0) -> str:
    """A legend entry: a short line of ``color`` in its dash pattern [px] (solid for ()),
    ``height_px`` thick, then ``label``."""
    return (
        f'<span style="display:inline-block;width:2.2em;height:{height_px:g}px;'
        f"background:{css_dash_background(color, dash)};"
        f'vertical-align:middle;margin:0 0.3em 0 0.6em"></span>{label}'
    )


def _chart(
    gui: viser.GuiApi,
    title: str,
    x_label: str,
    y_label: str,
    lines: list[tuple],
    markers: list[str] = (),  # type: ignore[assignment]
    dots: list[str] = (),  # type: ignore[assignment]
    aspect: float = 1.9,
) -> viser.GuiUplotHandle:
    """A live chart: x, one series per (label, colour[, dash pattern in px]), then one
    vertical marker line per ``markers`` colour on its own 0–1 scale and one dot per ``dots``
    colour (markers, not legend entries: the legend is ours). A dot series is invisible but
    for its points, is not scanned for the y range, and is far off the chart but at the dot's
    sample (``_dot``)."""
    series = [up.Series(label=x_label)]
    series += [
        up.Series(label=label, stroke=color, width=2, dash=tuple(dash[0]) if dash else ())
        for label, color, *dash in lines
    ]
    series += [up.Series(label=_NOW, stroke=color, width=1, scale=_NOW) for color in markers]
    series += [
        up.Series(
            label=_NOW,
            stroke="rgba(0,0,0,0)",
            width=1,
            auto=False,
            points=up.Series_Points(show=True, size=10, space=0, width=2, stroke=color, fill=color),
        )
        for color in dots
    ]
    return gui.add_uplot(
        data=(np.zeros(2),) * len(series),
        series=tuple(series),
        title=title,
        scales=_SCALES,
        axes=(
            up.Axis(scale="x", label=x_label),
            up.Axis(label=y_label),
            up.Axis(scale=_NOW, show=False),
        ),
        legend=up.Legend(show=False),
        aspect=aspect,
    )


def _key(items: list[tuple]) -> str:
    """A chart's legend: one swatch per (label, colour[, dash])."""
    return (
        '<div style="font-size:0.78em">'
        + "".join(swatch(color, label, *dash) for label, color, *dash in items)
        + "</div>"
    )


class ResultsPanel:
    """The results and plots column: its handles, and the code that reads and fills them."""

    def __init__(self, gui: viser.GuiApi, below: viser.MainPanelHandle) -> None:
        """Build the panel, docked under ``below`` (the controls), its two tabs."""
        self._plotted: tuple | None = None  # what the charts last showed: (snapshot, run, t)
        self.figure3_base: tuple | None = None
        """The Figure 3 chart's series of the snapshot shown (:func:`figure3_data`)."""
        panel = gui.add_panel()
        with panel.add_tab("Results"):
            self.table1 = gui.add_html("")
            self.table2 = gui.add_html("")
            self.notes = gui.add_html("")
            """Under the tables: what a path's missing row means, what "saturated" is."""
            self.theorem2 = gui.add_markdown("")
        with panel.add_tab("Plots"):
            style = [(s.label, s.color, s.dash) for s in PATH_STYLES.values()]
            gui.add_html(_key(style))
            self.figure3 = _chart(
                gui,
                "the paths in their vertical plane (Fig. 3)",
                "along the chord [m]",
                "height [m]",
                style,
                dots=[s.color for s in PATH_STYLES.values()],
                aspect=1.5,
            )
            controllers = [
                (CONTROLLER_LABELS[c], col, CONTROLLER_DASHES[c])
                for c, col in CONTROLLER_COLORS.items()
            ]
            gui.add_html(_key(controllers))
            self.error_plot = _chart(
                gui,
                "tracking error of the followed path (Fig. 6)",
                "t [s]",
                "error [mm]",
                controllers,
                markers=["#555555"],
            )
            self.distance_plot = _chart(
                gui,
                "optimal path ↔ brachistochrone (Fig. 4)",
                "t [s]",
                "distance [mm]",
                [("distance", PATH_STYLES["optimal"].color)],
                markers=["#555555"],
            )
            gui.add_html(_key([(f"cable {i}", c) for i, c in enumerate(CABLE_COLORS)]))
            self.tension_plot = _chart(
                gui,
                "cable tensions of the followed run",
                "t [s]",
                "tension [N]",
                [(f"T{i}", c) for i, c in enumerate(CABLE_COLORS)],
                markers=["#555555"],
            )
        panel.dock_below(below)
        self._missing = ""  # Table 1's notes, until Table 2's come to join them

    def show_plan(self, case: Case, plan: Plan) -> None:
        """Table 1 of a plan (shown before its Theorem 2 check and tracking are done)."""
        t1 = table1(plan).select("path", "bead_time_s", "robot_time_s", "cost")
        self._missing = "".join(
            _note(f"<i>{PATH_STYLES[n].label}</i> not planned: {p.reason}")
            for n, p in plan.paths.items()
            if not p.ok
        )
        head = f"<b>Table 1</b> — ε = {case.scenario.eps:g}"
        if plan.optimal is not None:
            head += f"; the optimal solve {start_words(plan.optimal.start_used)}"
        self.table1.content = (
            f"<div style='padding-right:{SCROLLBAR_PX}px'><div style='font-size:0.85em'>"
            f"{head}</div>{t1.html(narrow=True)}</div>"
        )
        self.notes.content = self._missing

    def show(self, snap: Snapshot) -> None:
        """The Theorem 2 verdict and Table 2 of a snapshot, and its Figure 3 series (Table 1
        is :meth:`show_plan`'s; the charts are sent by :meth:`refresh_plots`)."""
        plan = snap.plan
        self.theorem2.content = f"{theorem2_verdict(plan)}  \n{cycloid_fit_text(plan)}"
        t2 = table2(snap.track).select(
            "path",
            "controller",
            *(METRIC[n].key for n in ("mae", "sse", "max_error", "saturated_fraction")),
        )
        # a path not tracked is a note under the table, not a row whose reason would widen
        # the controller column and push every number out of the panel
        mae = METRIC["mae"].key  # a row without one is a path not tracked
        rows = tuple(r for r in t2.rows if r[mae].value is not None)
        tracked = dataclasses.replace(t2, rows=rows)
        self.table2.content = (
            f"<div style='padding-right:{SCROLLBAR_PX}px'><div style='font-size:0.85em;"
            "margin-top:0.4em'><b>Table 2</b> — tracking, Eq. (3.1)</div>"
            f"{tracked.html(narrow=True)}</div>"
        )
        skipped = "".join(
            _note(f"<i>{PATH_STYLES[path].label}</i> not tracked: {reason}")
            for path, reason in snap.track.skipped.items()
        )
        self.notes.content = self._missing + skipped + _note(f"SMC: sliding mode. {t2.notes[-1]}")
        self.figure3_base = figure3_data(snap)

    def refresh_plots(self, snap: Snapshot, t_now: float, followed: tuple[str, str]) -> None:
        """Plot data for the ``followed`` run (path, controller), with the race time (and
        positions) marked. Sent only when something drawn changes (a paused race sends
        nothing)."""
        key = (snap.generation, followed, t_now)
        if key == self._plotted:
            return
        self._plotted = key
        path, ctrl = followed
        pid, smc = snap.run(path, "pid"), snap.run(path, "smc")
        if pid is not None and smc is not None:
            k = _stride(len(pid.t))
            t = pid.t[::k]
            mark = _marker(t, t_now)
            self.error_plot.data = (t, 1e3 * pid.error[::k], 1e3 * smc.error[::k], mark)
            T = (pid if ctrl == "pid" else smc).tensions[::k]
            self.tension_plot.data = (t, *[T[:, i] for i in range(4)], mark)
        t2 = snap.plan.theorem2
        f4 = figure4(t2.comparison if t2 is not None else None)
        if f4.ok:
            k = _stride(len(f4.t_s))
            t = f4.t_s[::k]
            self.distance_plot.data = (t, 1e3 * f4.distance_m[::k], _marker(t, t_now))
        base = self.figure3_base
        if base is not None:
            xi, heights, positions = base
            dots = [
                _dot(xi, float(np.interp(t_now, pt, px)), h)
                for (pt, px), h in zip(positions, heights, strict=True)
            ]
            self.figure3.data = (xi, *heights, *dots)


def _note(html: str) -> str:
    """A note under the tables."""
    return f"<p style='font-size:0.75em;margin:0.25em 0'>{html}</p>"


def figure3_data(snap: Snapshot):
    """The Figure 3 chart's series (built by :func:`samen_viz.figures.figure3`): the common
    grid along the chord, each path's height over it, and each path's (time, position along
    the chord) for the race markers — a path without a trajectory flat and its marker off the
    chart (a uPlot series cannot be absent)."""
    sc = snap.case.scenario
    fig = figure3(snap.trajectories, sc.start, sc.goal)
    grid = fig.on_chord_grid(FIGURE3_POINTS)
    xi, heights, positions = grid.along_m, [], []
    for name in PATH_NAMES:
        path = fig.paths.get(name)
        if path is None:
            heights.append(np.zeros_like(xi))
            positions.append((np.array([0.0, 1.0]), np.array([-1.0, -1.0])))
            continue
        heights.append(grid.height_m[name])
        positions.append((path.t_s, path.along_m))
    return xi, heights, positions


def _stride(n: int) -> int:
    """Every how many samples a time chart keeps, for at most ``PLOT_POINTS``."""
    return max(1, -(-n // PLOT_POINTS))


def _marker(x: FloatArray, x_now: float) -> FloatArray:
    """A vertical line at ``x_now``: 0 but 1 at the sample nearest to it, on its own fixed
    0–1 scale. (uPlot stops drawing a chart whose data hold NaN, so a lone dot is not an
    option.)"""
    out = np.zeros(len(x))
    if len(x) and np.isfinite(x_now) and x[0] <= x_now <= x[-1]:
        out[int(np.clip(np.searchsorted(x, x_now), 0, len(x) - 1))] = 1.0
    return out


_OFF_CHART = 1e9
"""A dot series' value where it has no dot: far outside any chart's range (clipped)."""


def _dot(x: FloatArray, x_now: float, y: FloatArray) -> FloatArray:
    """A dot on curve ``y`` at the sample nearest to ``x_now``: ``y`` there, off the chart
    everywhere else (uPlot stops drawing a chart whose data hold NaN)."""
    out = np.full(len(x), _OFF_CHART)
    if len(x) and np.isfinite(x_now):
        i = int(np.clip(np.searchsorted(x, x_now), 0, len(x) - 1))
        out[i] = y[i]
    return out


__all__ = ["CABLE_COLORS", "PLOT_POINTS", "ResultsPanel", "figure3_data", "swatch"]
