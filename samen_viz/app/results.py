"""The results panel, under the controls: a *Results* tab (Table 1 and Table 2 as HTML
tables with units in the headers, one padded column a value, shown whole; under them their
notes — a path that could not be planned or tracked, what "saturated" means — and the
Theorem 2 verdict) and a *Plots* tab with the four live uPlot charts — the paths in their
vertical plane (the paper's Figure 3) with the race's positions, the tracking error
(Figure 6), the distance to the brachistochrone (Figure 4) and the cable tensions, each with
its axes titled and the race time marked.

A shot's Table 1 is its segment by segment (``present.shot_table1``: each path's segments,
then its total), its Theorem 2 verdict one line a segment (``present.segment_verdicts``), and
its Figures 3 and 4 those of one segment — the one arriving at the point being edited (the
first for the start), in the vertical plane through its two points: the paths' parts between
their arrivals at them, the race's dots only while a ghost is on it. A figure that has nothing
true to show (a segment, or a move, without a brachistochrone: no Figure 4) is hidden, and a
line under the charts says why.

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
from samen_viz.planning.shot import ShotPlan
from samen_viz.present import (
    CONTROLLER_COLORS,
    CONTROLLER_DASHES,
    CONTROLLER_LABELS,
    PATH_STYLES,
    css_dash_background,
    cycloid_fit_text,
    segment_verdicts,
    shot_table1,
    start_words,
    table1,
    table2,
    theorem2_verdict,
)
from samen_viz.sim.metrics import METRIC
from samen_viz.study.case import Case
from samen_viz.study.plan import Plan
from samen_viz.trajectory import Trajectory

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

FIGURE3_TITLE = "the paths in their vertical plane (Fig. 3)"
FIGURE4_TITLE = "optimal path ↔ brachistochrone (Fig. 4)"


def segment_words(segment: int) -> str:
    """A shot's segment by its points: "segment 2 → 3" (``segment`` 0-based)."""
    return f"segment {segment + 1} → {segment + 2}"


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
        self._figure3_for: tuple | None = None  # (generation, segment) of figure3_base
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
            self.shot_figures = gui.add_html("", visible=False)
            """For a shot: which segment Figures 3 and 4 show (and a figure hidden, why)."""
            self.figure3 = _chart(
                gui,
                FIGURE3_TITLE,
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
                FIGURE4_TITLE,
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
        """Table 1 of a plan (shown before its Theorem 2 check and tracking are done); a
        shot's segment by segment, its points and the optimal speed at each pass under it."""
        if plan.scenario.is_shot:
            whole = shot_table1(plan)
            t1 = whole.select("path", "segment", "bead_time_s", "robot_time_s", "cost")
            shot = _note(whole.notes[0]) + _pass_speeds(plan)
        else:
            t1 = table1(plan).select("path", "bead_time_s", "robot_time_s", "cost")
            shot = ""
        self._missing = shot + "".join(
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
        if not plan.scenario.is_shot:
            self.theorem2.content = f"{theorem2_verdict(plan)}  \n{cycloid_fit_text(plan)}"
        elif plan.segment_checks:
            self.theorem2.content = "  \n".join(segment_verdicts(plan))
        else:
            self.theorem2.content = "Theorem 2 per segment: no optimal plan to check."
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

    def refresh_plots(
        self, snap: Snapshot, t_now: float, followed: tuple[str, str], segment: int = 0
    ) -> None:
        """Plot data for the ``followed`` run (path, controller), with the race time (and
        positions) marked; a shot's Figures 3 and 4 for its ``segment`` (0-based, clamped).
        Sent only when something drawn changes (a paused race sends nothing)."""
        sc = snap.case.scenario
        segment = min(max(segment, 0), len(sc.points) - 2) if sc.is_shot else 0
        key = (snap.generation, followed, t_now, segment)
        if key == self._plotted:
            return
        self._plotted = key
        if self._figure3_for != (snap.generation, segment):
            self._figure3_for = (snap.generation, segment)
            self.figure3_base = figure3_data(snap, segment)
            self._show_figure_notes(snap, segment)
        path, ctrl = followed
        pid, smc = snap.run(path, "pid"), snap.run(path, "smc")
        if pid is not None and smc is not None:
            k = _stride(len(pid.t))
            t = pid.t[::k]
            mark = _marker(t, t_now)
            self.error_plot.data = (t, 1e3 * pid.error[::k], 1e3 * smc.error[::k], mark)
            T = (pid if ctrl == "pid" else smc).tensions[::k]
            self.tension_plot.data = (t, *[T[:, i] for i in range(4)], mark)
        f4, t_from = _figure4_of(snap.plan, segment)
        self.distance_plot.visible = f4.ok  # never another case's distance, nor none drawn
        if f4.ok:
            k = _stride(len(f4.t_s))
            t = f4.t_s[::k]
            self.distance_plot.data = (t, 1e3 * f4.distance_m[::k], _marker(t, t_now - t_from))
        base = self.figure3_base
        if base is not None:
            xi, heights, positions = base
            dots = [
                _dot(xi, _at(t_now, pt, px, clamp=not sc.is_shot), h)
                for (pt, px), h in zip(positions, heights, strict=True)
            ]
            self.figure3.data = (xi, *heights, *dots)

    def _show_figure_notes(self, snap: Snapshot, segment: int) -> None:
        """The charts' titles and the line under the Plots tab's key: for a shot, which
        segment Figures 3 and 4 show; for any case, why Figure 4 is hidden."""
        plan, shot = snap.plan, snap.case.scenario.is_shot
        where = f", {segment_words(segment)}" if shot else ""
        self.figure3.title = FIGURE3_TITLE.replace(" (Fig. 3)", f"{where} (Fig. 3)")
        self.distance_plot.title = FIGURE4_TITLE.replace(" (Fig. 4)", f"{where} (Fig. 4)")
        f4, _ = _figure4_of(plan, segment)
        lines = []
        if shot:
            lines.append(
                f"A shot: Figures 3 and 4 show {segment_words(segment)}, the segment arriving "
                "at the point being edited (Move tab), in the vertical plane through its two "
                "points."
            )
        if not f4.ok:
            lines.append(f"No Figure 4 here: {f4.reason}.")
        self.shot_figures.content = "".join(_note(line) for line in lines)
        self.shot_figures.visible = bool(lines)


def _note(html: str) -> str:
    """A note under the tables."""
    return f"<p style='font-size:0.75em;margin:0.25em 0'>{html}</p>"


def _pass_speeds(plan: Plan) -> str:
    """A note: the optimal shot's speed through each pass (none for a shot of stops)."""
    opt = plan.optimal
    if not isinstance(opt, ShotPlan):
        return ""
    speeds = [
        f"{i + 1} at {speed:.3g} m/s"
        for i, (passes, speed) in enumerate(zip(opt.passes, opt.speeds, strict=True))
        if passes
    ]
    return _note(f"the optimal path passes through {', '.join(speeds)}.") if speeds else ""


def _figure4_of(plan: Plan, segment: int):
    """Figure 4's series of a move, or of a shot's ``segment``, and the race time its time
    axis starts at [s] (the segment's arrival at its first point on the optimal path)."""
    if not plan.scenario.is_shot:
        t2 = plan.theorem2
        return figure4(t2.comparison if t2 is not None else None), 0.0
    checks, opt = plan.segment_checks, plan.optimal
    if not checks or not isinstance(opt, ShotPlan):
        return figure4(None), 0.0
    check = checks[segment]
    if check is None:
        shot = plan.paths["brachistochrone"].shot
        seg = shot.segments[segment] if shot is not None else None
        why = seg.reason if seg is not None and seg.reason else "a vertical drop, not a cycloid"
        f4 = figure4(None)
        return dataclasses.replace(f4, reason=f"{segment_words(segment)} has none ({why})"), 0.0
    return figure4(check.comparison), float(opt.arrivals[segment])


def _at(t: float, times: FloatArray, along: FloatArray, clamp: bool) -> float:
    """Where along the chord a path is at race time ``t`` (``clamp``: at its ends before and
    after it; else NaN there, no dot: a shot's ghost on another segment)."""
    if not clamp and not times[0] <= t <= times[-1]:
        return float("nan")
    return float(np.interp(t, times, along))


def _segment_part(traj: Trajectory, arrivals: tuple[float, ...] | None, segment: int):
    """The samples of a shot's trajectory between its arrivals at points ``segment`` and
    ``segment + 1`` (their race times kept), or None without arrivals."""
    if arrivals is None:
        return None
    return traj.between(arrivals[segment], arrivals[segment + 1])


def figure3_data(snap: Snapshot, segment: int = 0):
    """The Figure 3 chart's series (built by :func:`samen_viz.figures.figure3`): the common
    grid along the chord, each path's height over it, and each path's (time, position along
    the chord) for the race markers — a path without a trajectory flat and its marker off the
    chart (a uPlot series cannot be absent). A shot's: of its ``segment``, each path's part
    between its arrivals at the segment's points, in the vertical plane through them."""
    sc = snap.case.scenario
    trajectories, start, goal = snap.trajectories, sc.start, sc.goal
    if sc.is_shot:
        start, goal = sc.points[segment], sc.points[segment + 1]
        parts = {}
        for name, path in snap.plan.paths.items():
            traj = path.trajectory
            if traj is None:
                continue
            arrivals = (
                path.optimal.arrivals
                if isinstance(path.optimal, ShotPlan)
                else path.shot.arrivals
                if path.shot is not None
                else None
            )
            parts[name] = _segment_part(traj, arrivals, segment)
        trajectories = parts
    fig = figure3(trajectories, start, goal)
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
