"""The app's Robot tab: switch the robot live — a preset, the robot's values, a scenario file.

The tab owns its controls, as :mod:`~samen_viz.app.atlas_view` owns the Atlas tab's:

* **preset** — the names of :data:`samen_viz.config.PRESETS` with their one-line notes
  (``config.PRESET_NOTES``): choosing one switches the whole case to
  ``case_for(preset(name))`` (its tracking defaults scaled to its payload);
* **the robot's values** — mass, drum radius, torque bounds, v_max, floor and the four anchors
  ("x, y, z", like the start and goal): they are fields of the form like every other
  (``app.inputs.ROBOT_FIELDS``), so the field desk's rule holds for them — a refused value
  stays as typed, with the reason beside it and a put-back button;
* **Download scenario (TOML)** and **Upload scenario (TOML)** — through
  :mod:`samen_viz.scenario_file` (``case_to_toml``, ``load_case``), imported when used.

The switch itself is the app's (:meth:`SamenApp.set_case <samen_viz.app.server.SamenApp.set_case>`).
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable
from pathlib import Path

import viser

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from samen_viz import config
from samen_viz.app.inputs import ANCHOR_FIELDS, ROBOT_FIELDS
from samen_viz.app.panel import Panel
from samen_viz.errors import SamenVizError
from samen_viz.study.case import Case, case_for

log = logging.getLogger(__name__)

MAX_UPLOAD = 256 * 1024
"""Largest scenario file the tab takes [bytes] (a whole case is about 2 kB)."""


def preset_notes() -> dict[str, str]:
    """Each preset's one-line note (``config.PRESET_NOTES``; empty for a preset without)."""
    return {name: config.PRESET_NOTES.get(name, "") for name in config.PRESETS}


def preset_words(name: str) -> str:
    """The words under the preset menu: the preset's note, or what the case is."""
    note = preset_notes().get(name, "")
    return f"<small>**{name}**: {note}</small>" if note else f"<small>**{name}**</small>"


class RobotTab:
    """The Robot tab's controls, and what they ask the app."""

    def __init__(
        self,
        server: viser.ViserServer,
        panel: Panel,
        case: Case,
        set_case: Callable[[Case, viser.ClientHandle | None], bool],
        case_of: Callable[[], Case],
        save: Callable[[viser.ClientHandle | None, str, str, bytes], Path | None],
        notify: Callable[[viser.ClientHandle | None, str, str, str | None], None],
    ) -> None:
        """Build the tab in the panel's tab group.

        Args:
            server: the viser server.
            panel: the panel (its tab group; the robot's fields are added as its fields, so
                the field desk serves them).
            case: the first case.
            set_case: switches the whole case (False, having said why, when it is refused).
            case_of: the accepted case (what a download writes).
            save: writes an export and sends it (``Exporter.save``: the budget, the name,
                the download and its notification).
            notify: shows a notification (client None: every browser).
        """
        self._server = server
        self._set_case = set_case
        self._case_of = case_of
        self._save = save
        self._notify = notify
        self._writing = False  # the tab's own write of the preset menu
        gui = server.gui
        names = tuple(config.PRESETS)
        current = case.scenario.preset if case.scenario.preset in names else names[0]
        with panel.tabs.add_tab("Robot"):
            self.preset = gui.add_dropdown("preset", options=names, initial_value=current)
            self.preset_note = gui.add_markdown(preset_words(current))
            self.fields: dict[str, viser.GuiInputHandle] = {}
            """The robot's value fields by name (also in ``panel.fields``)."""
            with gui.add_folder("Robot values"):
                for name in ROBOT_FIELDS:
                    self.fields[name] = panel.add_field(name, number=name not in ANCHOR_FIELDS)
            with gui.add_folder("Scenario file"):
                self.download = gui.add_button(
                    "Download scenario (TOML)", hint="the whole case: robot, move, tracking"
                )
                self.upload = gui.add_upload_button(
                    "Upload scenario (TOML)", mime_type=".toml", hint="switch to the file's case"
                )
        self.preset.on_update(self._on_preset)
        self.download.on_click(lambda e: self.download_scenario(e.client))
        self.upload.on_upload(lambda e: self._on_upload(e.target.value.content, e.client))

    # --- what the app tells the tab ---------------------------------------------------------

    def show_case(self, case: Case) -> None:
        """A case was switched to: the menu shows its preset (the fields are the desk's)."""
        name = case.scenario.preset
        if name in config.PRESETS and self.preset.value != name:
            self._writing = True
            try:
                self.preset.value = name
            finally:
                self._writing = False
        self.preset_note.content = preset_words(name)

    # --- the controls ---------------------------------------------------------------------

    def _on_preset(self, event: viser.GuiEvent) -> None:
        if self._writing:
            return
        name = self.preset.value
        if name not in config.PRESETS:  # a browser can send anything
            return
        self.preset_note.content = preset_words(name)
        self._set_case(case_for(config.preset(name)), event.client)

    def _scenario_text(self) -> str:
        """The accepted case as a scenario file (``scenario_file.case_to_toml``)."""
        from samen_viz.scenario_file import case_to_toml

        return case_to_toml(self._case_of())

    def download_scenario(self, client: viser.ClientHandle | None) -> None:
        """Send the accepted case as a TOML file (and save it under exports/)."""
        try:
            data = self._scenario_text().encode("utf-8")
        except SamenVizError as exc:
            self._notify(client, "Cannot write this scenario", str(exc), "red")
            return
        self._save(client, "scenario", "toml", data)

    def _on_upload(self, data: bytes, client: viser.ClientHandle | None = None) -> bool:
        """Switch to the case of an uploaded scenario file; False, having said why, when it
        cannot be read or is refused. The file's text is parsed here: nothing in it is ever
        taken for a path."""
        try:
            case = case_of_upload(data)
        except SamenVizError as exc:
            self._notify(client, "Cannot read this scenario", str(exc), "red")
            return False
        return self._set_case(case, client)


def case_of_upload(data: bytes) -> Case:
    """The case of an uploaded scenario file's bytes (TOML).

    Raises:
        SamenVizError: for a file too large, not UTF-8, not TOML, or whose values are refused
            (``scenario_file.load_case``'s words).
    """
    from samen_viz.errors import InvalidParameterError
    from samen_viz.scenario_file import load_case

    if len(data) > MAX_UPLOAD:
        raise InvalidParameterError(
            f"a scenario file takes at most {MAX_UPLOAD // 1024} kB, got {len(data) // 1024} kB"
        )
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InvalidParameterError(f"the uploaded file is not UTF-8 text: {exc}") from None
    try:
        content = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InvalidParameterError(f"the uploaded file is not TOML: {exc}") from None
    return load_case(content, name="the uploaded file")


__all__ = ["MAX_UPLOAD", "RobotTab", "case_of_upload", "preset_notes", "preset_words"]
