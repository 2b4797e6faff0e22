"""The control panel: inputs, the live tables, the plots and the export buttons."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import viser
import viser.uplot as up
from numpy.typing import NDArray

from samen_viz.app.engine import Snapshot
from samen_viz.app.inputs import Field, format_point, values_of
from samen_viz.config import PATH_NAMES
from samen_viz.present import (
    PATH_STYLES,
    cycloid_fit_text,
    table1,
    table2,
    theorem2_verdict,
)
from samen_viz.study.case import Case

FloatArray = NDArray[np.float64]

# (emoji swatches do not render without an emoji font, as in headless Chromium: the legend
# names the colours instead)
_COLOUR_NAMES = {"optimal": "orange", "brachistochrone": "green", "linear": "blue"}


_NOW = up.Series(label="now", stroke="#555555", width=1.5, scale="now")
_SCALES = {"x": up.Scale(time=False, auto=True), "now": up.Scale(auto=False, range=(0.0, 1.0))}
_AXES = (up.Axis(scale="x"), up.Axis(scale="y"))


_CABLE_COLORS = ("#8c564b", "#e377c2", "#7f7f7f", "#bcbd22")


def _chart(gui, title: str, lines: list[tuple[str, str]], width: float = 2.0):
    """A live time-series chart: time, one series per (label, colour), the "now" marker."""
    return gui.add_uplot(
        data=(np.zeros(2),) * (len(lines) + 2),
        series=(
            up.Series(label="t [s]"),
            *[up.Series(label=label, stroke=color, width=width) for label, color in lines],
            _NOW,
        ),
        title=title,
        scales=_SCALES,
        axes=_AXES,
        aspect=1.6,
    )


def table1_markdown(snap: Snapshot) -> str:
    """Table 1 (bead and robot-feasible times, costs) as Markdown, with why a path is missing."""
    t = table1(snap.plan).select("path", "bead_time_s", "robot_time_s", "cost")
    plan = snap.plan
    notes = [
        f"*{PATH_STYLES[n].label}: {p.reason}*" for n, p in plan.paths.items() if not p.available
    ]
    head = f"**Table 1** — ε = {snap.case.scenario.eps:g}"
    if plan.optimal is not None:
        head += f"; optimal won from *{plan.optimal.start_used}*"
    return "\n".join([head, "", t.markdown(), "", *notes])


def theorem2_markdown(snap: Snapshot) -> str:
    """The Theorem 2 verdict and the cycloid fit, in words."""
    return f"{theorem2_verdict(snap.plan)}  \n{cycloid_fit_text(snap.plan)}"


def table2_markdown(snap: Snapshot) -> str:
    """Table 2 (MAE, SSE, largest error, saturation) as Markdown."""
    t = table2(snap.track).select(
        "path", "controller", "mae_m", "sse_m2", "max_error_m", "saturated_fraction"
    )
    return f"**Table 2** — tracking, Eq. (3.1)\n\n{t.markdown()}\n\n*{t.notes[-1]}*"


class Panel:
    """Every GUI handle of the app and the code that reads and fills them."""

    def __init__(
        self,
        server: viser.ViserServer,
        initial: Case,
        fields: dict[str, Field],
        on_field: Callable[[str, object, viser.ClientHandle | None], None],
        on_view: Callable[[], None],
    ) -> None:
        """Build the panel.

        Args:
            server: the viser server.
            initial: the case to show first.
            fields: every input that changes a result, with its range (``app.inputs``).
            on_field: called with a field's name, its new value and the browser that sent it
                (None for the server's own code) — for a browser's change on viser's event loop,
                in the order the messages came, with the value the message carried.
            on_view: called when only what is shown changes (followed path, playback).
        """
        gui = server.gui
        values = values_of(initial)
        self.legend = gui.add_markdown(
            "Paths: "
            + ", ".join(f"**{PATH_STYLES[n].label}** ({_COLOUR_NAMES[n]})" for n in PATH_NAMES)
            + "; markers: start (black), goal (magenta); cables blue (slack) to red (limit)."
        )
        self.status = gui.add_markdown("starting…")
        self.progress = gui.add_progress_bar(0.0, animated=True, visible=False)
        self.fields: dict[str, viser.GuiInputHandle] = {}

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
            return handle

        with gui.add_folder("Scenario"):
            self.start, self.goal, self.eps = add("start"), add("goal"), add("eps")
            self.reset = gui.add_button("Reset to the preset", hint="every field back to its start")
        with gui.add_folder("Follow & playback"):
            self.path = gui.add_dropdown("path", options=PATH_NAMES, initial_value="optimal")
            self.controller = gui.add_dropdown(
                "controller", options=("PID", "sliding mode"), initial_value="PID"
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
        with gui.add_folder("Results"):
            self.table1 = gui.add_markdown("")
            self.theorem2 = gui.add_markdown("")
            self.table2 = gui.add_markdown("")
        with gui.add_folder("Plots"):
            self.error_plot = _chart(
                gui,
                "tracking error (Fig. 6)",
                [("PID [mm]", "#d62728"), ("sliding mode [mm]", "#1f77b4")],
            )
            self.distance_plot = _chart(
                gui,
                "distance to the brachistochrone (Fig. 4)",
                [("optimal ↔ brachistochrone [mm]", PATH_STYLES["optimal"].color)],
            )
            self.tension_plot = _chart(
                gui,
                "cable tensions of the followed run",
                [(f"T{i} [N]", c) for i, c in enumerate(_CABLE_COLORS)],
                width=1.5,
            )
        with gui.add_folder("Export"):
            # float-valued: viser casts what a browser sends to the initial value's type, and
            # int(NaN) would raise inside viser; the server checks the value itself
            self.shot_width = gui.add_number(
                "width [px]", initial_value=1280.0, min=64, max=4096, step=1
            )
            self.shot_height = gui.add_number(
                "height [px]", initial_value=720.0, min=64, max=4096, step=1
            )
            self.screenshot = gui.add_button("Screenshot")
            self.export_json = gui.add_button("Results (JSON)")
            self.export_html = gui.add_button("Recording (HTML)")

        for handle in (self.path, self.controller):
            handle.on_update(lambda _event: on_view())

    # ----------------------------------------------------------------------------------------

    @property
    def followed(self) -> tuple[str, str]:
        """(path name, controller name) the cabled camera follows (the defaults for a value
        no option has: a browser can send anything)."""
        path = self.path.value if self.path.value in PATH_NAMES else "optimal"
        ctrl = "smc" if self.controller.value == "sliding mode" else "pid"
        return str(path), ctrl

    def show(self, snap: Snapshot) -> None:
        """Fill the tables and plots from a snapshot."""
        self.table1.content = table1_markdown(snap)
        self.theorem2.content = theorem2_markdown(snap)
        self.table2.content = table2_markdown(snap)
        self.time.max = max(snap.duration, 1e-3)
        self.refresh_plots(snap, 0.0)

    def refresh_plots(self, snap: Snapshot, t_now: float) -> None:
        """Plot data for the followed path, with the animation time marked."""
        path, ctrl = self.followed
        pid, smc = snap.run(path, "pid"), snap.run(path, "smc")
        if pid is not None and smc is not None:
            t = pid.t
            e_pid, e_smc = 1e3 * pid.error, 1e3 * smc.error
            followed = pid if ctrl == "pid" else smc
            marker = _marker(t, (e_pid if ctrl == "pid" else e_smc), t_now)
            self.error_plot.data = (t, e_pid, e_smc, marker)
            T = followed.tensions
            self.tension_plot.data = (t, *[T[:, i] for i in range(4)], _marker(t, T[:, 0], t_now))
        t2 = snap.plan.theorem2
        opt = snap.plan.optimal
        if t2 is not None and opt is not None and t2.comparison.available:
            t = t2.comparison.t
            d = 1e3 * t2.comparison.distance
            self.distance_plot.data = (t, d, _marker(t, d, t_now))

    def set_busy(self, busy: bool, text: str | None = None) -> None:
        """Show or hide the progress indicator, with a status line."""
        self.progress.visible = busy
        self.progress.value = 100.0 if busy else 0.0
        if text is not None:
            self.status.content = text


def _marker(t: FloatArray, y: FloatArray, t_now: float) -> FloatArray:
    """The "now" series: 0 but 1 at the sample nearest ``t_now``, drawn on its own fixed
    0–1 scale, it is a vertical line at the animation time. (uPlot stops drawing a chart
    whose data hold NaN, so a lone dot is not an option.)"""
    out = np.zeros(len(t))
    out[int(np.clip(np.searchsorted(t, t_now), 0, len(t) - 1))] = 1.0
    return out


__all__ = ["Panel", "table1_markdown", "table2_markdown", "theorem2_markdown"]
