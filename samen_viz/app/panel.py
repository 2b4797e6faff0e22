"""The panels: the controls on the right; the results and the live plots on the left.

Layout (viser 1.1 docked panels, the 3-D view between them):

* right — the status line with a busy bar, the legend, and three tabs: *Move* (start, goal,
  ε, which endpoint the gizmo drags, reset), *Tracking* (the followed run, playback, the
  error magnification, the gains, the disturbance), *View & export*;
* left, top — *Results*: Table 1, the Theorem 2 verdict, Table 2, as HTML tables (units in
  the headers, one padded column a value);
* left, below — *Plots*: the paths in their vertical plane (the paper's Figure 3) with the
  race's positions, the tracking error (Figure 6), the distance to the brachistochrone
  (Figure 4) and the cable tensions, each with its axes titled and the race time marked.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import viser
import viser.uplot as up
from numpy.typing import NDArray

from samen_viz.app.engine import Snapshot
from samen_viz.app.inputs import Field, format_point, values_of
from samen_viz.app.picture import TRACKED_COLOR
from samen_viz.config import PATH_NAMES
from samen_viz.figures import figure3, figure4
from samen_viz.present import (
    CONTROLLER_COLORS,
    CONTROLLER_LABELS,
    PATH_STYLES,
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

RIGHT_WIDTH = 370
"""Width of the control panel [px]."""

LEFT_WIDTH = 450
"""Width of the results and plots column [px]."""

ERROR_GAINS = ("1", "10", "100", "1000")
"""The choices of the tracked path's error magnification."""

CABLE_COLORS = ("#8c564b", "#e377c2", "#7f7f7f", "#bcbd22")
"""Colours of cables 0–3 in the tension plot."""

"""Colours of the controllers in the error plot."""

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


def _swatch(color: str, label: str, dash: bool = False) -> str:
    style = "dashed" if dash else "solid"
    return (
        f'<span style="display:inline-block;width:1.6em;border-top:3px {style} {color};'
        f'vertical-align:middle;margin:0 0.3em 0 0.6em"></span>{label}'
    )


def tracked_words(panel: Panel) -> str:
    """What the violet line is: "tracked by PID, error × 100"."""
    _, ctrl = panel.followed
    return f"tracked by {CONTROLLER_LABELS[ctrl]}, error × {panel.magnification:g}"


def legend_html(robot_t_min: float, robot_t_max: float, tracked: str = "") -> str:
    """The paths' colours, the tracked path's (``tracked``: what it shows, as
    "tracked by PID, error × 100"), and the cables' tension scale."""
    paths = "".join(_swatch(s.color, s.label) for s in PATH_STYLES.values())
    if tracked:
        paths += "<br>" + _swatch(TRACKED_COLOR, tracked)
    bar = (
        '<span style="display:inline-block;width:7em;height:0.7em;vertical-align:middle;'
        "background:linear-gradient(to right, rgb(60,130,255), rgb(235,40,40));"
        'margin:0 0.4em"></span>'
    )
    return (
        f'<div style="font-size:0.8em;line-height:1.7">{paths}<br>'
        f"<span style='margin-left:0.6em'>cables: {robot_t_min:g} N</span>{bar}"
        f"{robot_t_max:g} N tension</div>"
    )


def _chart(
    gui: viser.GuiApi,
    title: str,
    x_label: str,
    y_label: str,
    lines: list[tuple[str, str]],
    markers: list[str] = (),  # type: ignore[assignment]
    dots: list[str] = (),  # type: ignore[assignment]
    aspect: float = 1.9,
) -> viser.GuiUplotHandle:
    """A live chart: x, one series per (label, colour), then one vertical marker line per
    ``markers`` colour on its own 0–1 scale and one dot per ``dots`` colour (markers, not
    legend entries: the legend is ours). A dot series is invisible but for its points, is not
    scanned for the y range, and is far off the chart but at the dot's sample (``_dot``)."""
    series = [up.Series(label=x_label)]
    series += [up.Series(label=label, stroke=color, width=2) for label, color in lines]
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


def _key(items: list[tuple[str, str]]) -> str:
    return (
        '<div style="font-size:0.78em">'
        + "".join(_swatch(color, label) for label, color in items)
        + "</div>"
    )


class Panel:
    """Every GUI handle of the app and the code that reads and fills them."""

    def __init__(
        self,
        server: viser.ViserServer,
        initial: Case,
        fields: dict[str, Field],
        on_field: Callable[[str, object, viser.ClientHandle | None], None],
    ) -> None:
        """Build the panels.

        Args:
            server: the viser server.
            initial: the case to show first.
            fields: every input that changes a result, with its range (``app.inputs``).
            on_field: called with a field's name, its new value and the browser that sent it
                (None for the server's own code) — for a browser's change on viser's event loop,
                in the order the messages came, with the value the message carried.
        """
        self._plotted: tuple | None = None  # what the charts last showed: (snapshot, run, t)
        gui = server.gui
        gui.configure_theme(control_width="large", show_logo=False, show_share_button=False)
        values = values_of(initial)
        robot = initial.scenario.robot
        self.fields: dict[str, viser.GuiInputHandle] = {}
        self.notes: dict[str, viser.GuiMarkdownHandle] = {}
        """Per field: why its value is refused (hidden while it shows the accepted one)."""
        self.put_back: dict[str, viser.GuiButtonHandle] = {}
        """Per field: the button that puts its accepted value back."""

        def add(name: str) -> viser.GuiInputHandle:
            f = fields[name]
            if f.is_point:  # text: see app.inputs on viser's number inputs and "-0"
                handle = gui.add_text(
                    f.label,
                    initial_value=format_point(values[name]),
                    hint=f"x from {f.lo[0]:g} to {f.hi[0]:g}, y from {f.lo[1]:g} to "
                    f"{f.hi[1]:g}, z from {f.lo[2]:g} to {f.hi[2]:g} m",
                )
            else:
                handle = gui.add_slider(
                    f.label, min=f.lo, max=f.hi, step=f.step, initial_value=values[name]
                )

            async def from_browser(event: viser.GuiEvent, name: str = name) -> None:
                if event.client is not None:  # on the event loop, at once: this message's value
                    on_field(name, event.target.value, event.client)

            def from_code(event: viser.GuiEvent, name: str = name) -> None:
                if event.client is None:  # set by the server: synchronously, in its thread
                    on_field(name, event.target.value, None)

            handle.on_update(from_browser)
            handle.on_update(from_code)
            self.fields[name] = handle
            # a refusal is shown beside its field, with the button that puts the accepted
            # value back (app.fields): what a person typed is never written over
            self.notes[name] = gui.add_markdown("", visible=False)
            self.put_back[name] = gui.add_button(
                "Put back the planned value", visible=False, color="gray"
            )
            return handle

        # --- right: status, legend, controls ------------------------------------------------
        gui.main_panel.dock_right()
        gui.main_panel.set_width(RIGHT_WIDTH)
        self.status = gui.add_markdown("Starting: building the planner…")
        self.progress = gui.add_progress_bar(100.0, animated=True, visible=True)
        self.legend = gui.add_html(legend_html(robot.tension_min, robot.tension_max))
        self.tabs = gui.add_tab_group()
        tabs = self.tabs
        with tabs.add_tab("Move"):
            self.start, self.goal, self.eps = add("start"), add("goal"), add("eps")
            self.gizmo = gui.add_button_group(
                "drag with the gizmo", options=("goal", "start", "off")
            )
            self.reset = gui.add_button("Reset to the preset", hint="every field back to its start")
        with tabs.add_tab("Tracking"):
            self.path = gui.add_dropdown("follow", options=PATH_NAMES, initial_value="optimal")
            self.controller = gui.add_dropdown(
                "controller", options=tuple(CONTROLLER_LABELS.values()), initial_value="PID"
            )
            self.error_gain = gui.add_dropdown(
                "tracked error ×",
                options=ERROR_GAINS,
                initial_value="100",
                hint="the tracked path is drawn with its error from the plan magnified",
            )
            self.play = gui.add_button("Pause")
            self.speed = gui.add_slider("speed ×", min=0.05, max=2.0, step=0.05, initial_value=1.0)
            self.time = gui.add_slider("time [s]", min=0.0, max=1.0, step=0.001, initial_value=0.0)
            with gui.add_folder("PID", expand_by_default=False):
                self.kp, self.ki, self.kd = add("kp"), add("ki"), add("kd")
            with gui.add_folder("Sliding mode", expand_by_default=False):
                self.lam, self.k, self.phi = add("lam"), add("k"), add("phi")
            with gui.add_folder("Disturbance", expand_by_default=False):
                self.wind, self.gust = add("wind"), add("gust")
                self.mass_error, self.noise = add("mass_error"), add("noise")
        with tabs.add_tab("View & export"):
            self.frame_motion = gui.add_button("Frame the motion")
            self.frame_robot = gui.add_button("Show the whole robot")
            self.shot_size = gui.add_dropdown(
                "picture size",
                options=("as on screen ×2", "1280 × 720", "1920 × 1080", "custom"),
                initial_value="as on screen ×2",
            )
            # float-valued: viser casts what a browser sends to the initial value's type, and
            # int(NaN) would raise inside viser; the server checks the value itself
            self.shot_width = gui.add_number(
                "width [px]", initial_value=1280.0, min=64, max=4096, step=1
            )
            self.shot_height = gui.add_number(
                "height [px]", initial_value=720.0, min=64, max=4096, step=1
            )
            self.background = gui.add_dropdown(
                "background", options=("white", "transparent"), initial_value="white"
            )
            self.caption = gui.add_checkbox("caption (paths, times, ε)", initial_value=True)
            self.screenshot = gui.add_button("Screenshot")
            self.export_json = gui.add_button("Results (JSON)")
            self.export_html = gui.add_button("Recording (HTML)")

        # --- left: results, then plots ------------------------------------------------------
        results = gui.add_panel()
        with results.add_tab("Results"):
            self.table1 = gui.add_html("")
            self.theorem2 = gui.add_markdown("")
            self.table2 = gui.add_html("")
        plots = gui.add_panel()
        with plots.add_tab("Plots"):
            style = [(s.label, s.color) for s in PATH_STYLES.values()]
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
            controllers = [(CONTROLLER_LABELS[c], col) for c, col in CONTROLLER_COLORS.items()]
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
        results.dock_left()
        results.set_width(LEFT_WIDTH)
        plots.dock_below(results)

    # ----------------------------------------------------------------------------------------

    @property
    def followed(self) -> tuple[str, str]:
        """(path name, controller name) the cabled camera follows (the defaults for a value
        no option has: a browser can send anything)."""
        path = self.path.value if self.path.value in PATH_NAMES else "optimal"
        ctrl = "smc" if self.controller.value == CONTROLLER_LABELS["smc"] else "pid"
        return str(path), ctrl

    @property
    def magnification(self) -> float:
        """The tracked path's error magnification (1 for a value no option has)."""
        value = self.error_gain.value
        return float(value) if value in ERROR_GAINS else 1.0

    def show_plan(self, case: Case, plan: Plan) -> None:
        """Table 1 of a plan (shown before its Theorem 2 check and tracking are done)."""
        t1 = table1(plan).select("path", "bead_time_s", "robot_time_s", "cost")
        missing = "".join(
            f"<p style='font-size:0.8em;margin:0.3em 0'><i>{PATH_STYLES[n].label}</i>: "
            f"{p.reason}</p>"
            for n, p in plan.paths.items()
            if not p.ok
        )
        head = f"<b>Table 1</b> — ε = {case.scenario.eps:g}"
        if plan.optimal is not None:
            head += f"; the optimal solve {start_words(plan.optimal.start_used)}"
        self.table1.content = f"<div style='font-size:0.85em'>{head}</div>{t1.html()}{missing}"

    def show(self, snap: Snapshot) -> None:
        """Fill the tables and plots from a snapshot."""
        plan = snap.plan
        self.show_plan(snap.case, plan)
        self.theorem2.content = f"{theorem2_verdict(plan)}  \n{cycloid_fit_text(plan)}"
        t2 = table2(snap.track).select(
            "path",
            "controller",
            *(METRIC[n].key for n in ("mae", "sse", "max_error", "saturated_fraction")),
        )
        self.table2.content = (
            "<div style='font-size:0.85em'><b>Table 2</b> — tracking, Eq. (3.1)</div>"
            f"{t2.html(narrow=True)}<p style='font-size:0.75em;margin:0.3em 0'>SMC: sliding "
            f"mode. {t2.notes[-1]}</p>"
        )
        self.time.max = round(max(snap.duration, 1e-3), 3)
        self.figure3_base = figure3_data(snap)
        self.refresh_plots(snap, 0.0)

    def refresh_plots(self, snap: Snapshot, t_now: float) -> None:
        """Plot data for the followed run, with the race time (and positions) marked. Sent
        only when something drawn changes (a paused race sends nothing)."""
        key = (snap.generation, self.followed, t_now)
        if key == self._plotted:
            return
        self._plotted = key
        path, ctrl = self.followed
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
        base = getattr(self, "figure3_base", None)
        if base is not None:
            xi, heights, positions = base
            dots = [
                _dot(xi, float(np.interp(t_now, pt, px)), h)
                for (pt, px), h in zip(positions, heights, strict=True)
            ]
            self.figure3.data = (xi, *heights, *dots)

    def show_note(self, name: str, text: str | None) -> None:
        """Show ``text`` beside field ``name`` with its put-back button, or hide both."""
        self.notes[name].content = "" if text is None else f"<small>⚠ {text}</small>"
        self.notes[name].visible = text is not None
        self.put_back[name].visible = text is not None

    def set_busy(self, busy: bool, text: str | None = None) -> None:
        """Show or hide the busy bar, with a status line."""
        self.progress.visible = busy
        if text is not None:
            self.status.content = text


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


__all__ = ["Panel", "figure3_data", "legend_html"]
