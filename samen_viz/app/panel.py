"""The panels: one column on the right, so that the 3-D view keeps the rest of the window
(62 % of a 1280 px window, 75 % of a 1920 px one).

Layout (viser 1.1 docked panels; each can be minimised to a rail, and the splitter between
them dragged):

* top — the status line (a fixed height: its text never moves the controls below it) with a
  busy bar, the legend, and the tabs: *Move* (start, goal, ε, which endpoint the gizmo drags,
  the x, y, z sliders, the Shot list — a shot's points in order, each a stop or a pass, and
  the buttons that add, insert, remove, reorder and toggle them —, reset), *Tracking* (the
  followed run, playback, the error magnification, the gains, the disturbance), *View &
  export*, *Robot*, *Atlas*; each field with its refusal note and put-back button;
* below — *Results* and *Plots*, :class:`~samen_viz.app.results.ResultsPanel`'s (Table 1 and
  Table 2 whole, their notes and the Theorem 2 verdict under them; Figures 3, 6, 4 and the
  cable tensions, live, in a tab of their own so that they never squeeze the view), which the
  :class:`Panel` composes and fills with the followed run.
"""

from __future__ import annotations

from collections.abc import Callable

import viser

from samen_viz.app.engine import Snapshot
from samen_viz.app.inputs import (
    AXES,
    VIA,
    Field,
    Value,
    format_point,
    point_name,
    point_place,
    values_of,
)
from samen_viz.app.results import ResultsPanel, swatch
from samen_viz.config import MAX_SHOT_POINTS, PATH_NAMES, Scenario
from samen_viz.errors import SamenVizError
from samen_viz.present import CONTROLLER_LABELS, PATH_STYLES, TRACKED_COLOR, TRACKED_DASH
from samen_viz.present.tension_scale import TENSION_MAP, TensionScale, tension_scale
from samen_viz.study.case import Case
from samen_viz.study.plan import Plan

RIGHT_WIDTH = 480
"""Width of the right column, the controls and the results [px]: Table 2 whole at the
panel's font, and 800 px of a 1280 px window left to the 3-D view."""

STATUS_LINES = 2
"""Lines the status line always takes: the longest status (a re-plan's four stages and
their times) fits in two at :data:`RIGHT_WIDTH`; a shorter one leaves the rest blank."""

ERROR_GAINS = ("1", "10", "100", "1000")
"""The choices of the tracked path's error magnification."""

SHOT_BUTTONS = {
    "insert": "insert",
    "remove": "remove",
    "↑": "up",
    "↓": "down",
    "stop ⇄ pass": "toggle",
}
"""The Shot list's buttons under its rows, by label: what each does to the selected point
(``inputs.shot_edits``)."""


def _count(n: int, word: str) -> str:
    """``n`` and ``word``, plural for n ≠ 1: "1 pass", "2 passes", "0 stops"."""
    return f"{n} {word}" if n == 1 else f"{n} {word}{'es' if word.endswith('s') else 's'}"


def shot_row(place: int, k: int, point: tuple[float, ...], passes: bool) -> str:
    """A Shot list row's label: "2 · pass · 5.1, 5.9, -0.3" (the start and goal by name)."""
    name = point_name(place, k)
    kind = name if name in ("start", "goal") else ("pass" if passes else "stop")
    return f"{place + 1} · {kind} · {', '.join(f'{x:g}' for x in point)}"


def tracked_words(panel: Panel) -> str:
    """What the grey dotted line is: "optimal as tracked by PID, error × 100"."""
    path, ctrl = panel.followed
    return (
        f"{PATH_STYLES[path].label} as tracked by {CONTROLLER_LABELS[ctrl]}, "
        f"error × {panel.magnification:g}"
    )


def legend_html(scale: TensionScale, tracked: str = "") -> str:
    """The paths' colours and dashes, the tracked path's (``tracked``: what it shows, as
    "optimal as tracked by PID, error × 100"), and the cables' tension scale: the shown run's
    least, middle and greatest tension under the map, then the robot's limits in words."""
    paths = "".join(swatch(s.color, s.label, s.dash) for s in PATH_STYLES.values())
    if tracked:
        paths += "<br>" + swatch(TRACKED_COLOR, tracked, TRACKED_DASH, height_px=2.0)
    ticks = "".join(f"<span>{scale.text(v)}</span>" for v in scale.ticks)
    bar = (
        "<div style='margin:0.1em 0.6em 0 0.6em'>"
        "<div style='height:0.6em;border-radius:2px;"
        f"background:linear-gradient(to right, {', '.join(TENSION_MAP)})'></div>"
        f"<div style='display:flex;justify-content:space-between'>{ticks}</div></div>"
    )
    return (
        f'<div style="font-size:0.78em;line-height:1.4">{paths}<br>'
        "<span style='margin-left:0.6em'>cables by tension over the shown run</span>"
        f"<span style='color:#555'> (limits T_min = {scale.t_min:g} N, "
        f"T_max = {scale.t_max:g} N)</span>{bar}</div>"
    )


def point_hint(f: Field) -> str:
    """A point field's hint: its range per axis."""
    return (
        f"x from {f.lo[0]:g} to {f.hi[0]:g}, y from {f.lo[1]:g} to {f.hi[1]:g}, "  # type: ignore[index]
        f"z from {f.lo[2]:g} to {f.hi[2]:g} m"  # type: ignore[index]
    )


def _wire(
    handle: viser.GuiInputHandle, send: Callable[[object, viser.ClientHandle | None], None]
) -> None:
    """Pass an input's changes to ``send(value, client)``: a browser's on viser's event loop,
    at once and in message order, with the value its message carried; the server's own
    (client None) synchronously, in the thread that set it."""

    async def from_browser(event: viser.GuiEvent) -> None:
        if event.client is not None:
            send(event.target.value, event.client)

    def from_code(event: viser.GuiEvent) -> None:
        if event.client is None:
            send(event.target.value, None)

    handle.on_update(from_browser)
    handle.on_update(from_code)


class StatusLine:
    """The status line: a Markdown-ish text (``**bold**`` only) shown in a box of a fixed
    height, :data:`STATUS_LINES` lines, whatever its length; ``content`` is the text as
    set."""

    def __init__(self, gui: viser.GuiApi, text: str) -> None:
        self._html = gui.add_html("")
        self._text = ""
        self.content = text

    @property
    def content(self) -> str:
        """The text shown."""
        return self._text

    @content.setter
    def content(self, text: str) -> None:
        self._text = text
        self._html.content = status_html(text)


def status_html(text: str) -> str:
    """``text`` (escaped, its ``**bold**`` spans bold) in a box :data:`STATUS_LINES` lines
    tall that scrolls if ever it overflows."""
    escaped = text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    parts = escaped.split("**")
    body = "".join(f"<b>{p}</b>" if i % 2 else p for i, p in enumerate(parts))
    return (
        f'<div style="height:{1.35 * STATUS_LINES:.2f}em;line-height:1.35;overflow-y:auto;'
        f'font-size:0.85em;padding:0 0.6em">{body}</div>'
    )


def slider_label(name: str, axis: str) -> str:
    """A point slider's label: "goal z [m]"."""
    return f"{name} {axis} [m]"


class Panel:
    """Every GUI handle of the app and the code that reads and fills them."""

    def __init__(
        self,
        server: viser.ViserServer,
        initial: Case,
        fields: dict[str, Field],
        on_field: Callable[[str, object, viser.ClientHandle | None], None],
        on_axis: Callable[[int, object, viser.ClientHandle | None], None],
    ) -> None:
        """Build the panels.

        Args:
            server: the viser server.
            initial: the case to show first.
            fields: every input that changes a result, with its range (``app.inputs``).
            on_field: called with a field's name, its new value and the browser that sent it
                (None for the server's own code) — for a browser's change on viser's event loop,
                in the order the messages came, with the value the message carried.
            on_axis: called the same way when a point slider moves, with its axis (0, 1, 2:
                x, y, z) instead of a name (the point is the one being edited).
        """
        gui = server.gui
        gui.configure_theme(control_width="large", show_logo=False, show_share_button=False)
        values = values_of(initial)
        robot = initial.scenario.robot
        self.fields: dict[str, viser.GuiInputHandle] = {}
        self.notes: dict[str, viser.GuiMarkdownHandle] = {}
        """Per field: why its value is refused (hidden while it shows the accepted one)."""
        self.put_back: dict[str, viser.GuiButtonHandle] = {}
        """Per field: the button that puts its accepted value back."""

        self._gui, self._fields, self._values = gui, fields, values
        self._on_field = on_field
        self._on_axis = on_axis
        add = self.add_field

        # --- right: status, legend, controls ------------------------------------------------
        gui.main_panel.dock_right()
        gui.main_panel.set_width(RIGHT_WIDTH)
        self.status = StatusLine(gui, "Starting: building the planner…")
        # always shown (a bar that came and went would move everything below it): full and
        # moving while busy, empty when idle
        self.progress = gui.add_progress_bar(100.0, animated=True)
        self.legend = gui.add_html(
            legend_html(tension_scale(None, robot.tension_min, robot.tension_max))
        )
        self.tabs = gui.add_tab_group()
        tabs = self.tabs
        with tabs.add_tab("Move"):
            # ε first after the points: at a 1280 × 720 window the panel shows down to the
            # x slider without scrolling
            self.start, self.goal, self.eps = add("start"), add("goal"), add("eps")
            self.gizmo = gui.add_button_group(
                "drag with the gizmo",
                options=("goal", "start", "off"),
                hint="the endpoint the gizmo drags and the x, y, z sliders move (off: no gizmo)",
            )
            self.sliders = self.add_point_sliders("goal")
            self.add_shot_list()
            self.show_shot(initial.scenario, "goal")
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
            self.export_cables = gui.add_button("Cable commands (CSV)")

        # --- left: results, then plots ------------------------------------------------------
        self.results = ResultsPanel(gui, below=gui.main_panel)
        """The results and plots column; its handles are the Panel's too (below)."""
        self.table1 = self.results.table1
        self.theorem2 = self.results.theorem2
        self.table2 = self.results.table2
        self.figure3 = self.results.figure3
        self.error_plot = self.results.error_plot
        self.distance_plot = self.results.distance_plot
        self.tension_plot = self.results.tension_plot

    # ----------------------------------------------------------------------------------------

    def add_field(self, name: str, number: bool = False) -> viser.GuiInputHandle:
        """The input of field ``name`` where the GUI is being built (a point: a text field; a
        number: a slider, or a number input with ``number``), with its refusal note and
        put-back button; its changes go to ``on_field``."""
        gui, f, value = self._gui, self._fields[name], self._values[name]
        if f.is_point:  # text: see app.inputs on viser's number inputs and "-0"
            handle = gui.add_text(f.label, initial_value=format_point(value), hint=point_hint(f))
        elif number:
            handle = gui.add_number(f.label, initial_value=value, min=f.lo, max=f.hi, step=f.step)
        else:
            handle = gui.add_slider(f.label, min=f.lo, max=f.hi, step=f.step, initial_value=value)
        on_field = self._on_field
        _wire(handle, lambda value, client: on_field(name, value, client))
        self.fields[name] = handle
        # a refusal is shown beside its field, with the button that puts the accepted
        # value back (app.fields): what a person typed is never written over
        self.notes[name] = gui.add_markdown("", visible=False)
        self.put_back[name] = gui.add_button(
            "Put back the planned value", visible=False, color="gray"
        )
        return handle

    def add_shot_list(self) -> None:
        """The Shot list where the GUI is being built: a folder with one row (a button) per
        point of the shot, in order — clicking one edits it —, the buttons that act on the
        selected point, "Add the goal as a point", and the note of a refused inner point with
        its put-back button. A row's or a button's click goes to the callbacks of
        :meth:`on_shot`, on viser's event loop, in message order."""
        gui = self._gui
        self._on_shot_action: Callable[[str, viser.ClientHandle | None], None] | None = None
        self._on_shot_select: Callable[[object], None] | None = None
        self.shot_folder = gui.add_folder("Shot: the points in order")
        with self.shot_folder:
            self.shot_rows = [
                gui.add_button("", visible=i < 2, color="gray") for i in range(MAX_SHOT_POINTS)
            ]
            """One row per point; the one being edited is coloured."""
            self.shot_names: list[str] = ["start", "goal"]
            """What each shown row selects (:func:`~samen_viz.app.inputs.point_name`)."""
            self.shot_add = gui.add_button(
                "Add the goal as a point",
                hint="the goal becomes a point the camera passes, just before the goal, and "
                "the goal moves on along the last segment: drag it to the next place",
            )
            self.shot_buttons = gui.add_button_group(
                "selected point",
                options=tuple(SHOT_BUTTONS),
                hint="insert a pass in the middle of the segment arriving at it; remove it; "
                "move it earlier or later; stop there or pass through",
            )
            self.notes[VIA] = gui.add_markdown("", visible=False)
            self.put_back[VIA] = gui.add_button(
                "Put back the planned value", visible=False, color="gray"
            )
        for i, row in enumerate(self.shot_rows):
            row.on_click(self._row_clicked(i))

        async def add(event: viser.GuiEvent) -> None:
            if self._on_shot_action is not None:
                self._on_shot_action("add", event.client)

        async def act(event: viser.GuiEvent) -> None:
            action = SHOT_BUTTONS.get(str(event.target.value))
            if action is not None and self._on_shot_action is not None:
                self._on_shot_action(action, event.client)

        self.shot_add.on_click(add)
        self.shot_buttons.on_click(act)

    def _row_clicked(self, i: int):
        async def clicked(_event: viser.GuiEvent) -> None:
            if self._on_shot_select is not None and i < len(self.shot_names):
                self._on_shot_select(self.shot_names[i])

        return clicked

    def on_shot(
        self,
        action: Callable[[str, viser.ClientHandle | None], None],
        select: Callable[[object], None],
    ) -> None:
        """Where the Shot list's clicks go: ``action(name, client)`` for its buttons
        (``inputs.SHOT_ACTIONS``), ``select(point)`` for a row (the point's name)."""
        self._on_shot_action, self._on_shot_select = action, select

    def show_shot(self, scenario: Scenario, editing: str) -> None:
        """The Shot list shows ``scenario``'s points, the one being edited (``editing``)
        coloured, and the folder's title says how many there are."""
        points, passes = scenario.points, scenario.passes
        k = len(points)
        self.shot_names = [point_name(i, k) for i in range(k)]
        for i, row in enumerate(self.shot_rows):
            if i >= k:
                if row.visible:
                    row.visible = False
                continue
            row.label = shot_row(i, k, points[i], passes[i])
            row.color = "blue" if self.shot_names[i] == editing else "gray"
            row.visible = True
        stops = sum(not p for p in passes[1:-1])
        self.shot_folder.label = (
            "Shot: a move (add points to go through)"
            if k == 2
            else f"Shot: {k} points, {_count(k - 2 - stops, 'pass')}, {_count(stops, 'stop')}"
        )

    def add_point_sliders(self, name: str) -> tuple[viser.GuiSliderHandle, ...]:
        """The x, y and z sliders of the endpoint being edited (at first point field
        ``name``) where the GUI is being built: its field's range per axis (the frame's box)
        and step (1 mm); a move goes to ``on_axis`` with the axis, the value and the browser."""
        gui, f, point = self._gui, self._fields[name], self._values[name]
        on_axis = self._on_axis
        handles = []
        for i, axis in enumerate(AXES):
            handle = gui.add_slider(
                slider_label(name, axis),
                min=float(f.lo[i]),  # type: ignore[index]
                max=float(f.hi[i]),  # type: ignore[index]
                step=f.step,
                initial_value=float(point[i]),
                hint=f"{axis} of the endpoint being edited, in 1 mm steps over the frame's box",
            )
            _wire(handle, lambda value, client, i=i: on_axis(i, value, client))
            handles.append(handle)
        self.sliders_show = name
        """The endpoint the point sliders show and move ("start" or "goal")."""
        return tuple(handles)

    def show_point_sliders(
        self, name: str, point: Value, field: Field, keep: int | None = None
    ) -> None:
        """The point sliders show point ``name``: its label, ``field``'s range (its
        robot's box) and ``point`` [m] — but for axis ``keep``, whose value stays as it is.
        Another point of a shot: its Figures 3 and 4 follow."""
        changed = name != self.sliders_show
        self.sliders_show = name
        last = getattr(self, "_plotted_last", None)
        if changed and last is not None and last[0].case.scenario.is_shot:
            self.refresh_plots(*last)
        for i, (axis, handle) in enumerate(zip(AXES, self.sliders, strict=True)):
            handle.label = slider_label(name, axis)
            handle.min, handle.max = float(field.lo[i]), float(field.hi[i])  # type: ignore[index]
            if i != keep:
                handle.value = float(point[i])

    def show_ranges(self, fields: dict[str, Field]) -> None:
        """The inputs take ``fields``' ranges (another robot's): a point's hint says its box,
        a slider's ends and step are its field's."""
        for name, f in fields.items():
            handle = self.fields.get(name)
            if handle is None:
                continue
            if f.is_point:
                handle.hint = point_hint(f)
            elif isinstance(handle, viser.GuiSliderHandle):
                handle.min, handle.max, handle.step = f.lo, f.hi, f.step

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
        self.results.show_plan(case, plan)

    def show(self, snap: Snapshot) -> None:
        """Fill the tables and plots from a snapshot."""
        self.show_plan(snap.case, snap.plan)
        self.results.show(snap)
        self.time.max = round(max(snap.duration, 1e-3), 3)
        self._plotted_last = (snap, 0.0)
        self.refresh_plots(snap, 0.0)

    def refresh_plots(self, snap: Snapshot, t_now: float) -> None:
        """Plot data for the followed run, with the race time (and positions) marked — a
        shot's Figures 3 and 4 for the segment arriving at the point being edited. Sent only
        when something drawn changes (a paused race sends nothing)."""
        self._plotted_last = (snap, t_now)
        self.results.refresh_plots(snap, t_now, self.followed, self.shown_segment(snap))

    def shown_segment(self, snap: Snapshot) -> int:
        """The segment of a shot whose Figures 3 and 4 are shown (0-based): the one arriving
        at the point being edited, the first for the start (0 for a move)."""
        k = len(snap.case.scenario.points)
        try:
            place = point_place(self.sliders_show, k)
        except SamenVizError:
            place = k - 1
        return max(place - 1, 0)

    def show_note(self, name: str, text: str | None) -> None:
        """Show ``text`` beside field ``name`` with its put-back button, or hide both."""
        self.notes[name].content = "" if text is None else f"<small>⚠ {text}</small>"
        self.notes[name].visible = text is not None
        self.put_back[name].visible = text is not None

    @property
    def busy(self) -> bool:
        """Whether the busy bar is running."""
        return bool(self.progress.animated)

    def set_busy(self, busy: bool, text: str | None = None) -> None:
        """Show or hide the busy bar, with a status line."""
        self.progress.value, self.progress.animated = (100.0, True) if busy else (0.0, False)
        if text is not None:
            self.status.content = text


__all__ = [
    "Panel",
    "StatusLine",
    "legend_html",
    "point_hint",
    "slider_label",
    "status_html",
    "tracked_words",
]
