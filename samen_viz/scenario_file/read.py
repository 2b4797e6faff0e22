"""Reading a scenario file: a path, TOML text or a dict to a :class:`Case`, every mistake a
:class:`~samen_viz.errors.ScenarioFileError` naming the file, the key and the limit."""

from __future__ import annotations

import dataclasses
import difflib
import json
import numbers
import os
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from samen_viz.config import MAX_SHOT_POINTS, PRESETS, Scenario, preset
from samen_viz.errors import InvalidParameterError, ScenarioFileError
from samen_viz.scenario_file.keys import (
    SECTIONS,
    TOP_KEYS,
    TRACKING_PARTS,
    Key,
    section_keys,
)
from samen_viz.study.case import Case, scaled_to_mass
from samen_viz.validate import shown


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
            known = {k.name: k for k in section_keys(section)}
            for raw_name, value in table.items():
                key = known.get(str(raw_name))
                if key is None:
                    raise self._unknown_key(section, str(raw_name))
                values[key.part][key.name] = self._value(key, value)
                self.given.add(key.dotted)
        robot = self._build(base.robot, values["robot"], "robot")
        shot = self._shot(values["scenario"])  # points and passes, taken out of the values
        scenario = self._build(
            base, {**values["scenario"], "robot": robot, "preset": base.preset}, "move"
        )
        if shot is not None:
            scenario = scenario.with_points(*shot)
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

    def _shot(
        self, values: dict[str, Any]
    ) -> tuple[tuple[tuple[float, ...], ...], tuple[bool, ...]] | None:
        """A shot's ``points`` and ``passes`` (taken out of ``values``), checked against each
        other; None when the file gives no points (then it is a move, or the preset's)."""
        points = values.pop("points", None)
        passes = values.pop("passes", None)
        if points is None:
            if passes is not None:
                raise self.fail(
                    "move.passes says which of move.points are passed, and the file gives no "
                    "move.points",
                    "move.passes",
                )
            return None
        both = [f"move.{n}" for n in ("start", "goal") if n in values]
        if both:
            raise self.fail(
                f"move.points and {' and '.join(both)} are both given: move.points is the whole "
                "shot, its start and goal included, so give either move.points or move.start "
                "and move.goal",
                "move.points",
            )
        k = len(points)
        if passes is None:
            passes = (False,) * k
        if len(passes) != k:
            raise self.fail(
                f"move.passes must have one true or false per point of move.points ({k}), got "
                f"{len(passes)}",
                "move.passes",
            )
        for i, word in ((0, "starts"), (k - 1, "ends")):
            if passes[i]:
                raise self.fail(
                    f"move.passes[{i}] must be false: a shot {word} at rest (its first and last "
                    "points are stops), got true",
                    "move.passes",
                )
        return points, passes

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
        names = [k.name for k in section_keys(section)]
        near = difflib.get_close_matches(name, names, n=1)
        if near:
            return self.fail(f"unknown key {dotted}; did you mean {section}.{near[0]}?", dotted)
        return self.fail(f"unknown key {dotted}; [{section}] has {', '.join(names)}", dotted)

    @staticmethod
    def _home_of(name: str) -> str | None:
        """The section that has a key ``name``, if one does."""
        for section in SECTIONS:
            if any(k.name == name for k in section_keys(section)):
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
        if key.kind == "points":
            if not isinstance(value, list | tuple) or not 2 <= len(value) <= MAX_SHOT_POINTS:
                raise self.fail(
                    f"{key.dotted} must be 2 to {MAX_SHOT_POINTS} points [x, y, z] in m, start "
                    f"to goal, got {shown(value, 80)}",
                    key.dotted,
                )
            return tuple(
                self._point(f"{key.dotted}[{i}]", row, "m", key.dotted)
                for i, row in enumerate(value)
            )
        if key.kind == "flags":
            if not isinstance(value, list | tuple) or not all(isinstance(x, bool) for x in value):
                raise self.fail(
                    f"{key.dotted} must be a list of true (passed) or false (a stop), one per "
                    f"point, got {shown(value, 80)}",
                    key.dotted,
                )
            return tuple(value)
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
        if section == "move" and "move.points" in self.given and exc.param in _POINT_PARAMS:
            # the file gave the points as one list: its errors are that key's
            return self.fail(f"move.points: {text}", "move.points", exc.code)
        keys = section_keys(section)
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


_POINT_PARAMS = {None, "start", "goal", "via", "stop_at", "points", "passes"}
"""The params of the scenario's points' errors (:func:`~samen_viz.study.case.validate_scenario`;
None: start and goal too close)."""


def _tuples(value: Any) -> Any:
    """Lists as tuples, at every depth (a frozen dataclass holds tuples)."""
    return tuple(_tuples(x) for x in value) if isinstance(value, list | tuple) else value


__all__ = ["case_from_dict", "load_case"]
