"""Writing a scenario file: a :class:`Case` to the dict of every key (the ``scenario`` block
of the package's JSON) and to TOML text that reads back to an equal case, bit for bit."""

from __future__ import annotations

import json
from typing import Any

from samen_viz.config import PRESETS, Scenario
from samen_viz.errors import ScenarioFileError
from samen_viz.scenario_file.keys import KEYS, SECTIONS, TRACKING_PARTS, Key, move_keys
from samen_viz.study.case import Case

_TRACKING_TITLES = {
    "pid": "PID",
    "smc": "sliding mode",
    "plant": "the plant: how it differs from the model",
    "sim": "the simulation's clocks",
}
"""The comment above each group of ``[tracking]`` keys in a written file."""


def _part_of(case: Case, part: str) -> Any:
    if part == "robot":
        return case.scenario.robot
    return case.scenario if part == "scenario" else getattr(case, part)


def _lists(value: Any) -> Any:
    """Tuples as lists, at every depth (what JSON and TOML hold)."""
    return [_lists(x) for x in value] if isinstance(value, list | tuple) else value


def _plain(key: Key, value: Any) -> Any:
    """A value as JSON and TOML hold it: floats, an int, lists."""
    if key.kind == "value":
        return _lists(value)
    if key.kind == "anchors":
        return [[float(x) for x in row] for row in value]
    if key.kind == "vector":
        return [float(x) for x in value]
    if key.kind == "points":
        return [[float(x) for x in row] for row in value]
    if key.kind == "flags":
        return [bool(x) for x in value]
    return int(value) if key.kind == "integer" else float(value)


def _check_expressible(case: Case) -> None:
    if case.scenario.preset not in PRESETS:
        raise ScenarioFileError(
            f"a scenario file's preset must be one of {', '.join(PRESETS)}; this case's is "
            f"{case.scenario.preset!r}",
            key="preset",
        )
    for part in ("pid", "smc"):
        ctrl, default = getattr(case, part), TRACKING_PARTS[part]()
        if ctrl.name != default.name:
            raise ScenarioFileError(
                f"a scenario file cannot name a controller: {part} is always {default.name!r}, "
                f"this case's is {ctrl.name!r}"
            )


def scenario_to_dict(scenario: Scenario) -> dict[str, Any]:
    """A scenario's part of a file: ``preset``, ``robot`` and ``move``, every key written (it
    reads back with the default tracking settings)."""
    return case_to_dict(Case(scenario=scenario), tracking=False)


def case_to_dict(case: Case, *, tracking: bool = True) -> dict[str, Any]:
    """Everything a scenario file holds of ``case``, every key, as plain JSON values: the
    ``scenario`` block of the package's JSON. ``tracking=False`` leaves the section out.

    Raises:
        ScenarioFileError: for what a file cannot say (a base that is not a preset, a
            controller renamed).
    """
    _check_expressible(case)
    out: dict[str, Any] = {"preset": case.scenario.preset}
    for section in SECTIONS if tracking else SECTIONS[:2]:
        out[section] = {
            k.name: _plain(k, getattr(_part_of(case, k.part), k.name)) for k in _keys(case, section)
        }
    return out


def _keys(case: Case, section: str) -> tuple[Key, ...]:
    """The keys written in ``section``: a shot's ``[move]`` has its points and passes in
    place of start and goal (so a move's file is as it always was)."""
    return move_keys(case.scenario.is_shot) if section == "move" else KEYS[section]


def _toml_value(value: Any) -> str:
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(x) for x in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value) if isinstance(value, int) else repr(value)


def case_to_toml(case: Case) -> str:
    """The scenario file of ``case``: every key, numbers as ``repr(float)`` (they read back bit
    for bit), each with its unit and meaning in a comment.

    Raises:
        ScenarioFileError: as :func:`case_to_dict`.
    """
    data = case_to_dict(case)
    lines = [
        "# samen_viz scenario: keys are the dataclasses' fields, in SI units; a key or section",
        "# left out takes the preset's value (a tracking key its default, scaled to the mass).",
        f"preset = {json.dumps(data['preset'])}",
    ]
    for section in SECTIONS:
        lines += ["", f"[{section}]"]
        part = None
        for k in _keys(case, section):
            if section == "tracking" and k.part != part:
                part = k.part
                lines.append(f"# {_TRACKING_TITLES[part]}")
            note = ", ".join(x for x in (k.unit, k.doc) if x)
            text = f"{k.name} = {_toml_value(data[section][k.name])}"
            lines.append(f"{text}  # {note}" if note else text)
    return "\n".join(lines) + "\n"


__all__ = ["case_to_dict", "case_to_toml", "scenario_to_dict"]
