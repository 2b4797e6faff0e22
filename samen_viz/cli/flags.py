"""Flags → case: the scenario file, the preset, and the scenario and tracking flags, derived
from the dataclasses' Params.

A tracking flag's default, unit, range and help are declared once on its dataclass
(``samen_viz.params``); :data:`TRACK_FLAGS` binds each flag to the Param it sets and
:func:`case_from_args` builds the whole :class:`~samen_viz.study.case.Case` — every value
checked — before a planner is imported or anything is solved: the case of ``--scenario FILE``
(or of ``--preset NAME``), with every flag given on top of it.
"""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from samen_viz.cli.errors import FLAGS
from samen_viz.config import MAX_SHOT_POINTS, PRESETS, Scenario, Waypoint, preset
from samen_viz.errors import InvalidParameterError
from samen_viz.params import Param, param, params_of
from samen_viz.scenario_file import TRACKING_PARTS, load_case
from samen_viz.sim import PlantParams
from samen_viz.study.case import Case, case_for


@dataclass(frozen=True)
class _Flag:
    """A tracking flag: the Case part it changes and the Param it sets (all else derived)."""

    part: str
    """The Case attribute it changes (``pid``, ``smc``, ``plant``, ``sim``)."""
    param: Param
    """What it sets: name, unit, range, default and help, declared on the dataclass."""

    @property
    def flag(self) -> str:
        """The flag, e.g. ``--kp``."""
        return FLAGS[self.param.name]

    @property
    def field(self) -> str:
        """The dataclass field (and the argparse destination)."""
        return self.param.name

    @property
    def along_x(self) -> bool:
        """A force given as its x component (the field is a 3-vector)."""
        return self.param.vector


TRACK_FLAGS = tuple(
    _Flag(part, p)
    for part, cls in TRACKING_PARTS.items()
    for p in params_of(cls)
    if p.name in FLAGS
)
"""The tracking flags, each bound to the Param it sets."""


def add_case_flags(p: argparse.ArgumentParser) -> None:
    """``--scenario FILE`` and ``--preset NAME``: where the case comes from."""
    p.add_argument(
        "--scenario",
        metavar="FILE",
        help="a scenario file (TOML), or a JSON that samen-viz wrote (read by its scenario "
        "block); the flags given override its values",
    )
    p.add_argument(
        "--preset",
        help=f"named scenario ({', '.join(PRESETS)}; default paper); with --scenario, the base "
        "of the keys the file leaves out",
    )


def add_scenario_flags(p: argparse.ArgumentParser) -> None:
    add_case_flags(p)
    p.add_argument("--start", nargs=3, type=float, metavar=("X", "Y", "Z"), help="start [m]")
    p.add_argument("--goal", nargs=3, type=float, metavar=("X", "Y", "Z"), help="goal [m]")
    for name in ("eps", "nodes"):
        prm = param(Scenario, name)
        p.add_argument(FLAGS[name], type=int if prm.integer else float, help=prm.help)


class _ShotPoint(argparse.Action):
    """``--via`` and ``--stop-at``: one point of a shot each time given, appended with
    whether it is passed (the action's ``const``) to one list, so that the two flags keep the
    order in which they were typed."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        points = list(getattr(namespace, self.dest, None) or [])
        points.append((tuple(values), bool(self.const)))
        setattr(namespace, self.dest, points)


def add_shot_flags(p: argparse.ArgumentParser) -> None:
    """``--via X Y Z`` (a pass) and ``--stop-at X Y Z`` (a stop), repeatable, in order: the
    inner points of a shot, between the start and the goal (they replace a file's)."""
    where = "between --start and --goal, in the order given with --via and --stop-at"
    p.add_argument(
        "--via",
        nargs=3,
        type=float,
        metavar=("X", "Y", "Z"),
        dest="shot",
        action=_ShotPoint,
        const=True,
        help=f"a point the camera passes through at speed [m] (repeatable; {where})",
    )
    p.add_argument(
        "--stop-at",
        nargs=3,
        type=float,
        metavar=("X", "Y", "Z"),
        dest="shot",
        action=_ShotPoint,
        const=False,
        help=f"a point where the camera stops, at rest [m] (repeatable; {where})",
    )


def add_track_flags(p: argparse.ArgumentParser) -> None:
    for f in TRACK_FLAGS:
        kind = int if f.param.integer else float
        p.add_argument(f.flag, type=kind, dest=f.field, help=f.param.help)
    p.add_argument("--ideal", action="store_true", help="no wind, gust, mass error or noise")


def base_case(args: argparse.Namespace) -> Case:
    """The case of ``--scenario`` (its missing keys from ``--preset`` when given), else of the
    preset (``paper`` by default), before the other flags.

    Raises:
        ScenarioFileError: for a file that does not describe a valid case.
        InvalidParameterError: for an unknown preset.
    """
    name, source = getattr(args, "preset", None), getattr(args, "scenario", None)
    if source is not None:
        return load_case(Path(source), preset=name)
    return case_for(preset(name or "paper"))  # the defaults scaled to the preset's payload


def case_from_args(args: argparse.Namespace, *, shots: bool = False) -> Case:
    """The case of ``--scenario`` or ``--preset`` with the flags that were given applied on
    top, checked as a whole. ``--via`` and ``--stop-at`` replace the file's inner points
    (``--start`` and ``--goal`` its ends).

    Args:
        args: the parsed command line.
        shots: whether the command plans a shot (``plan``, ``track``, ``scenario``); the
            others refuse a scenario file that describes one.

    Raises:
        SamenVizError: naming the first value out of its range (a file's: its key).
    """
    base = base_case(args)
    shot = getattr(args, "shot", None)
    if shot and len(shot) + 2 > MAX_SHOT_POINTS:
        raise InvalidParameterError(
            f"--via and --stop-at give at most {MAX_SHOT_POINTS - 2} points between the start "
            f"and the goal (a shot has at most {MAX_SHOT_POINTS}), got {len(shot)}"
        )
    changes = {
        "start": tuple(v) if (v := getattr(args, "start", None)) is not None else None,
        "goal": tuple(v) if (v := getattr(args, "goal", None)) is not None else None,
        "eps": getattr(args, "eps", None),
        "nodes": getattr(args, "nodes", None),
        "via": tuple(Waypoint(p, passes) for p, passes in shot) if shot else None,
    }
    scenario = base.scenario.replace(**{k: v for k, v in changes.items() if v is not None})
    parts: dict[str, Any] = {part: getattr(base, part) for part in TRACKING_PARTS}
    by_part: dict[str, dict[str, Any]] = {}
    for f in TRACK_FLAGS:
        value = getattr(args, f.field, None)
        if value is not None:
            by_part.setdefault(f.part, {})[f.field] = (value, 0.0, 0.0) if f.along_x else value
    for part, values in by_part.items():  # each part checks the values it is given
        parts[part] = dataclasses.replace(parts[part], **values)
    if getattr(args, "ideal", False):  # no disturbance, whatever else was given (and checked)
        parts["plant"] = dataclasses.replace(PlantParams.ideal(), seed=parts["plant"].seed)
    case = Case(scenario=scenario, **parts)
    if case.scenario.is_shot and not shots:
        command = getattr(args, "command", None) or "this command"
        raise InvalidParameterError(
            f"{getattr(args, 'scenario', None) or 'the scenario'} is a shot through "
            f"{len(case.scenario.points)} points; samen-viz {command} plans moves between two "
            "points (a shot's paths: samen-viz plan or track)"
        )
    return case
