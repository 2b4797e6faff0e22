"""Scenario files: one TOML file that describes a whole case, and reproduces its result.

The keys are the dataclasses' fields, in SI units; every key and section may be left out, and
then takes the value of the preset the file names (``paper`` when it names none), a tracking
key the default scaled to the file's payload (:func:`~samen_viz.study.case.scaled_to_mass`)::

    preset = "paper"          # the base of every key left out
    [robot]                   # RobotParams
    anchors = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 12.0, 0.0], [0.0, 12.0, 0.0]]
    mass = 2.0                # kg
    [move]                    # Scenario: start, goal, eps, nodes
    goal = [5.2, 5.8, -0.55]  # m
    [tracking]                # the Params of PID, SlidingMode, PlantParams and SimSettings
    kp = 9600.0               # N/m

The presets hold no tracking settings: a tracking key left out takes its dataclass's default.
The same content as a dict (:func:`case_to_dict`) is the ``scenario`` block of every JSON the
package writes (``samen-viz plan --json``, ``track --json``, the app's Results), so that JSON
reads back as a scenario too (:func:`load_case` reads a ``.json`` file by its ``scenario``
key). :func:`case_to_toml` writes every key, numbers as ``repr(float)``: a file reads back to
an equal :class:`~samen_viz.study.case.Case`, bit for bit.

What a file cannot say: the controllers' names (always ``pid`` and ``smc``), and a base that
is not one of :data:`~samen_viz.config.PRESETS`; the command line's ``--ideal`` is a flag, not a
key (write the plant's values out instead).

Every mistake raises :class:`~samen_viz.errors.ScenarioFileError` naming the file, the key
(``robot.mass``) and the limit, in the dataclasses' own words.
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import numbers
import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from samen_viz.config import PRESETS, RobotParams, Scenario, preset
from samen_viz.control import PID, SlidingMode
from samen_viz.errors import InvalidParameterError, ScenarioFileError
from samen_viz.params import params_of
from samen_viz.sim.plant import PlantParams
from samen_viz.sim.run import SimSettings
from samen_viz.study.case import Case, scaled_to_mass
from samen_viz.validate import shown

SECTIONS = ("robot", "move", "tracking")
"""The file's sections, in the order it is written."""

TOP_KEYS = ("preset", *SECTIONS)
"""What the top level of a file may hold."""

TRACKING_PARTS: dict[str, type] = {
    "pid": PID,
    "smc": SlidingMode,
    "plant": PlantParams,
    "sim": SimSettings,
}
"""Case attribute → the settings dataclass whose Params are the ``[tracking]`` keys."""

_TRACKING_TITLES = {
    "pid": "PID",
    "smc": "sliding mode",
    "plant": "the plant: how it differs from the model",
    "sim": "the simulation's clocks",
}
"""The comment above each group of ``[tracking]`` keys in a written file."""

_ROBOT_WORDS: dict[str, tuple[str, str]] = {
    "anchors": ("m", "cable anchor points, in cable order (4 × 3)"),
    "mass": ("kg", "end-effector (camera) mass"),
    "drum_radius": ("m", "winch drum radius r_d; torque τ = r_d T"),
    "torque_min": ("N·m", "least motor torque, keeping every cable taut"),
    "torque_max": ("N·m", "greatest motor torque"),
    "v_max": ("m/s", "velocity bound on each axis"),
    "floor_z": ("m", "height of the floor"),
}
"""Unit and words of each RobotParams field (RobotParams declares no Params)."""

_POINT_WORDS = {"start": "start point, at rest", "goal": "goal point, at rest"}


@dataclass(frozen=True)
class Key:
    """One key of a scenario file: where it goes, what it holds, its unit."""

    section: str
    """The section it is written in (``robot``, ``move``, ``tracking``)."""
    name: str
    """The dataclass field it sets (the key's name)."""
    part: str
    """What it sets: ``robot`` (the scenario's robot), ``scenario``, or a Case attribute
    (``pid``, ``smc``, ``plant``, ``sim``)."""
    kind: str
    """``number``, ``integer``, ``point`` (three numbers) or ``anchors`` (4 × 3 numbers)."""
    unit: str
    """SI unit; empty for a pure number."""
    doc: str
    """What it is, in a few words (the comment of a written file)."""
    title: str = ""
    """How the dataclass's messages call it (``PID kp``); the name when empty."""

    @property
    def dotted(self) -> str:
        """``section.name``, as errors name it."""
        return f"{self.section}.{self.name}"


def _robot_keys() -> tuple[Key, ...]:
    out = []
    for f in dataclasses.fields(RobotParams):
        unit, doc = _ROBOT_WORDS.get(f.name, ("", ""))
        number = isinstance(f.default, numbers.Real) and not isinstance(f.default, bool)
        kind = "anchors" if f.name == "anchors" else "number" if number else "value"
        out.append(Key("robot", f.name, "robot", kind, unit, doc))
    return tuple(out)


def _param_keys(section: str, part: str, cls: type) -> tuple[Key, ...]:
    out = []
    for p in params_of(cls):
        kind = "vector" if p.vector else "integer" if p.integer else "number"
        out.append(Key(section, p.name, part, kind, p.unit, p.doc, p.title))
    return tuple(out)


def _move_keys() -> tuple[Key, ...]:
    points = tuple(Key("move", n, "scenario", "vector", "m", _POINT_WORDS[n]) for n in _POINT_WORDS)
    return points + _param_keys("move", "scenario", Scenario)


KEYS: dict[str, tuple[Key, ...]] = {
    "robot": _robot_keys(),
    "move": _move_keys(),
    "tracking": tuple(
        k for part, cls in TRACKING_PARTS.items() for k in _param_keys("tracking", part, cls)
    ),
}
"""Every key of a scenario file, by section, in the order a file is written."""


# --------------------------------------------------------------------------------------------
# reading
# --------------------------------------------------------------------------------------------


def load_case(
    source: str | os.PathLike[str] | Mapping[str, Any],
    *,
    preset: str | None = None,
    name: str | None = None,
) -> Case:
    """The case a scenario file describes.

    Args:
        source: a path (a ``.json`` file is read by its ``scenario`` key, anything else as
            TOML); a dict (a file's content, e.g. a Results JSON's ``scenario`` block); or TOML
            text. A ``str`` is a path when it is one line that ends in ``.toml`` or ``.json``
            or names an existing file, else TOML text.
        preset: the base of the keys the file leaves out, in place of the file's ``preset``.
        name: what errors call the source (default: the path, or "the scenario").

    Raises:
        ScenarioFileError: naming the file, the key and the limit — for a file that cannot be
            read or parsed (with the line), an unknown section or key (with the nearest known
            one), a wrong shape or type, and any value out of its range.
    """
    if isinstance(source, Mapping):
        return case_from_dict(source, preset=preset, name=name or "the scenario")
    if isinstance(source, os.PathLike) or _is_path(source):
        path = Path(source)
        label = name or str(path)
        data = _read_file(path, label)
        return case_from_dict(data, preset=preset, name=label)
    label = name or "the scenario text"
    return case_from_dict(_parse_toml(source, label), preset=preset, name=label)


def _is_path(text: str) -> bool:
    if "\n" in text:
        return False
    if text.endswith((".toml", ".json")):
        return True
    try:
        return Path(text).is_file()
    except (OSError, ValueError):  # a name too long, a NUL byte: not a file's
        return False


def _read_file(path: Path, label: str) -> Mapping[str, Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ScenarioFileError(f"{label}: not UTF-8 text", file=label) from None
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise ScenarioFileError(
            f"cannot read the scenario file {label!r}: {why}", file=label
        ) from None
    if path.suffix.lower() != ".json":
        return _parse_toml(text, label)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ScenarioFileError(f"{label}: not valid JSON: {exc}", file=label) from None
    if not isinstance(data, dict):
        raise ScenarioFileError(f"{label}: a JSON object is needed, got {shown(data)}", file=label)
    block = data.get("scenario")
    if block is None and isinstance(data.get("plan"), dict):  # the app's Results JSON
        block = data["plan"].get("scenario")
    if block is None:
        raise ScenarioFileError(
            f"{label}: no scenario block (a JSON file is read by its 'scenario' key, which the "
            "command line's plan and track JSON and the app's Results hold)",
            file=label,
        )
    if not isinstance(block, dict):
        raise ScenarioFileError(
            f"{label}: its scenario block must be an object, got {shown(block)}", file=label
        )
    return block


def _parse_toml(text: str, label: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioFileError(f"{label}: not valid TOML: {exc}", file=label) from None


def case_from_dict(
    data: Mapping[str, Any], *, preset: str | None = None, name: str = "the scenario"
) -> Case:
    """The case of a scenario file's content (what :func:`case_to_dict` gives, or a parsed
    TOML file); ``preset`` and ``name`` as in :func:`load_case`.

    Raises:
        ScenarioFileError: as :func:`load_case`.
    """
    return _Reader(name).case(data, preset)


class _Reader:
    """Reads one file's content; every error names the file (``name``)."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.given: set[str] = set()
        """The dotted keys the file sets."""

    def fail(self, message: str, key: str | None = None, code: Any = None) -> ScenarioFileError:
        return ScenarioFileError(f"{self.name}: {message}", file=self.name, key=key, code=code)

    # --- the structure -------------------------------------------------------------------

    def case(self, data: Mapping[str, Any], base_name: str | None) -> Case:
        for key in data:
            if key not in TOP_KEYS:
                raise self._unknown_top(str(key), data[key])
        base = self._base(data, base_name)
        values: dict[str, dict[str, Any]] = {"robot": {}, "scenario": {}}
        values.update({part: {} for part in TRACKING_PARTS})
        for section in SECTIONS:
            table = data.get(section, {})
            if not isinstance(table, Mapping):
                raise self.fail(
                    f"{section} must be a section ([{section}]) of keys, got {shown(table)}",
                    section,
                )
            known = {k.name: k for k in KEYS[section]}
            for raw_name, value in table.items():
                key = known.get(str(raw_name))
                if key is None:
                    raise self._unknown_key(section, str(raw_name))
                values[key.part][key.name] = self._value(key, value)
                self.given.add(key.dotted)
        robot = self._build(base.robot, values["robot"], "robot")
        scenario = self._build(
            base, {**values["scenario"], "robot": robot, "preset": base.preset}, "move"
        )
        # a key the file leaves out takes the default scaled to the file's payload
        # (study.case.scaled_to_mass: the defaults themselves for the 2 kg camera)
        defaults = dict(zip(TRACKING_PARTS, scaled_to_mass(robot.mass), strict=True))
        parts = {
            part: self._build(defaults[part], values[part], "tracking") for part in TRACKING_PARTS
        }
        try:
            return Case(scenario=scenario, **parts)
        except InvalidParameterError as exc:  # the endpoints in the robot's workspace
            raise self._located(exc, "move") from None

    def _base(self, data: Mapping[str, Any], override: str | None) -> Scenario:
        if override is not None:  # the caller's choice, not the file's: its own error
            return preset(override)
        name = data.get("preset", "paper")
        known = ", ".join(PRESETS)
        if not isinstance(name, str):
            raise self.fail(
                f"preset must be a preset's name ({known}), got {shown(name)}", "preset"
            )
        if name not in PRESETS:
            near = difflib.get_close_matches(name, list(PRESETS), n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise self.fail(f"preset {name!r} is not a preset{hint} (known: {known})", "preset")
        return preset(name)

    def _unknown_top(self, name: str, value: object) -> ScenarioFileError:
        if isinstance(value, Mapping):
            near = difflib.get_close_matches(name, list(SECTIONS), n=1)
            hint = f"; did you mean [{near[0]}]?" if near else ""
            return self.fail(
                f"unknown section [{name}]{hint} (sections: {', '.join(SECTIONS)})", name
            )
        home = self._home_of(name)
        if home is not None:
            return self.fail(f"unknown key {name} at the top level; it belongs in [{home}]", name)
        near = difflib.get_close_matches(name, list(TOP_KEYS), n=1)
        hint = f"; did you mean {near[0]}?" if near else ""
        return self.fail(
            f"unknown key {name} at the top level{hint} (the top level holds preset and the "
            f"sections {', '.join(SECTIONS)})",
            name,
        )

    def _unknown_key(self, section: str, name: str) -> ScenarioFileError:
        dotted = f"{section}.{name}"
        home = self._home_of(name)
        if home is not None:
            return self.fail(f"unknown key {dotted}; {name} belongs in [{home}]", dotted)
        names = [k.name for k in KEYS[section]]
        near = difflib.get_close_matches(name, names, n=1)
        if near:
            return self.fail(f"unknown key {dotted}; did you mean {section}.{near[0]}?", dotted)
        return self.fail(f"unknown key {dotted}; [{section}] has {', '.join(names)}", dotted)

    @staticmethod
    def _home_of(name: str) -> str | None:
        """The section that has a key ``name``, if one does."""
        for section in SECTIONS:
            if any(k.name == name for k in KEYS[section]):
                return section
        return None

    # --- the values ----------------------------------------------------------------------

    def _value(self, key: Key, value: object) -> Any:
        """The value as the dataclass stores it, once its type and shape are right (its range
        is the dataclass's to check)."""
        if key.kind == "anchors":
            rows = self._sequence(
                key.dotted, value, 4, "four points [x, y, z] in m, one per cable", key.dotted
            )
            return tuple(
                self._point(f"{key.dotted}[{i}]", row, "m", key.dotted)
                for i, row in enumerate(rows)
            )
        if key.kind == "vector":
            return self._point(key.dotted, value, key.unit, key.dotted)
        if key.kind == "value":
            return _tuples(value)
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            what = "an integer" if key.kind == "integer" else "a number"
            unit = f" in {key.unit}" if key.unit else ""
            raise self.fail(f"{key.dotted} must be {what}{unit}, got {shown(value)}", key.dotted)
        if key.kind == "integer":
            return value  # the dataclass refuses a fraction and stores 60.0 as 60
        try:
            return float(value)
        except OverflowError:  # an integer beyond any float (JSON allows one)
            raise self.fail(
                f"{key.dotted} must be a finite number, got {shown(value)}", key.dotted
            ) from None

    def _sequence(self, where: str, value: object, n: int, what: str, key: str) -> list[Any]:
        if not isinstance(value, list | tuple) or len(value) != n:
            raise self.fail(f"{where} must be {what}, got {shown(value, 80)}", key)
        return list(value)

    def _point(self, where: str, value: object, unit: str, key: str) -> tuple[float, ...]:
        what = f"three numbers [x, y, z] in {unit}"
        parts = self._sequence(where, value, 3, what, key)
        for x in parts:
            if isinstance(x, bool) or not isinstance(x, numbers.Real):
                raise self.fail(f"{where} must be {what}, got {shown(value, 80)}", key)
        try:
            return tuple(float(x) for x in parts)
        except OverflowError:
            raise self.fail(f"{where} must be finite, got {shown(value, 80)}", key) from None

    def _build(self, base: Any, changes: dict[str, Any], section: str) -> Any:
        try:
            return dataclasses.replace(base, **changes)
        except InvalidParameterError as exc:  # the dataclass's own check, naming its field
            raise self._located(exc, section) from None

    def _located(self, exc: InvalidParameterError, section: str) -> ScenarioFileError:
        """The dataclass's error, its field named as the file's key (``robot.mass must …``),
        saying so when the value is the preset's, not the file's."""
        text = str(exc)
        keys = KEYS[section]
        named = [k for k in keys if k.name == exc.param]
        # RobotParams names some fields only in its words (no param): find them there
        for k in named or (keys if section == "robot" else ()):
            for head in dict.fromkeys((k.title or k.name, k.name)):
                if text.startswith((f"{head} ", f"{head}:")):
                    text = k.dotted + text[len(head) :]
                    if k.dotted not in self.given:
                        text += f" (the preset's {k.name}: the file does not set {k.dotted})"
                    return self.fail(text, k.dotted, exc.code)
        if named:
            return self.fail(f"{named[0].dotted}: {text}", named[0].dotted, exc.code)
        return self.fail(f"[{section}]: {text}", None, exc.code)


# --------------------------------------------------------------------------------------------
# writing
# --------------------------------------------------------------------------------------------


def _part_of(case: Case, part: str) -> Any:
    if part == "robot":
        return case.scenario.robot
    return case.scenario if part == "scenario" else getattr(case, part)


def _tuples(value: Any) -> Any:
    """Lists as tuples, at every depth (a frozen dataclass holds tuples)."""
    return tuple(_tuples(x) for x in value) if isinstance(value, list | tuple) else value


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
            k.name: _plain(k, getattr(_part_of(case, k.part), k.name)) for k in KEYS[section]
        }
    return out


def _toml_value(value: Any) -> str:
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(x) for x in value) + "]"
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
        for k in KEYS[section]:
            if section == "tracking" and k.part != part:
                part = k.part
                lines.append(f"# {_TRACKING_TITLES[part]}")
            note = ", ".join(x for x in (k.unit, k.doc) if x)
            text = f"{k.name} = {_toml_value(data[section][k.name])}"
            lines.append(f"{text}  # {note}" if note else text)
    return "\n".join(lines) + "\n"


__all__ = [
    "KEYS",
    "SECTIONS",
    "TRACKING_PARTS",
    "Key",
    "case_from_dict",
    "case_to_dict",
    "case_to_toml",
    "load_case",
    "scenario_to_dict",
]
