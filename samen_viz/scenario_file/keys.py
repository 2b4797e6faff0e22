"""The keys of a scenario file: its sections, and every key's section, field, kind and unit.

The keys are the dataclasses' fields, unchanged: ``[robot]`` the :class:`RobotParams`,
``[move]`` the :class:`Scenario`'s start, goal and Params (a shot: its points and passes in
place of start and goal, :data:`SHOT_KEYS`), ``[tracking]`` the Params of the
dataclasses in :data:`TRACKING_PARTS` (one flat section: their names do not collide).
"""

from __future__ import annotations

import dataclasses
import numbers
from dataclasses import dataclass

from samen_viz.config import MAX_SHOT_POINTS, RobotParams, Scenario
from samen_viz.control import PID, SlidingMode
from samen_viz.params import params_of
from samen_viz.sim.plant import PlantParams
from samen_viz.sim.run import SimSettings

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
    """``number``, ``integer``, ``vector`` (three numbers), ``anchors`` (4 × 3 numbers),
    ``points`` (2 to ``MAX_SHOT_POINTS`` × 3 numbers), ``flags`` (one true or false a point)
    or ``value`` (as it is)."""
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


SHOT_KEYS: tuple[Key, ...] = (
    Key(
        "move",
        "points",
        "scenario",
        "points",
        "m",
        f"a shot's points in order, start to goal (2 to {MAX_SHOT_POINTS}; in place of start and "
        "goal)",
    ),
    Key(
        "move",
        "passes",
        "scenario",
        "flags",
        "",
        "per point: passed through (true) or stopped at (false); false at both ends",
    ),
)
"""The ``[move]`` keys of a shot (the Scenario's ``via`` with its start and goal, issue 21),
in place of ``start`` and ``goal``: a shot's file has these, a move's file those."""

KEYS: dict[str, tuple[Key, ...]] = {
    "robot": _robot_keys(),
    "move": _move_keys(),
    "tracking": tuple(
        k for part, cls in TRACKING_PARTS.items() for k in _param_keys("tracking", part, cls)
    ),
}
"""Every key of a scenario file, by section, in the order a file is written (a move's: a
shot's file has :data:`SHOT_KEYS` in place of ``start`` and ``goal``)."""


def move_keys(shot: bool) -> tuple[Key, ...]:
    """The ``[move]`` keys a file of a move (``shot`` False) or of a shot holds, in order."""
    if not shot:
        return KEYS["move"]
    return SHOT_KEYS + tuple(k for k in KEYS["move"] if k.name not in ("start", "goal"))


def section_keys(section: str) -> tuple[Key, ...]:
    """Every key a file may hold in ``section`` (a move's and a shot's, for ``move``)."""
    return KEYS[section] + (SHOT_KEYS if section == "move" else ())


__all__ = [
    "KEYS",
    "SECTIONS",
    "SHOT_KEYS",
    "TOP_KEYS",
    "TRACKING_PARTS",
    "Key",
    "move_keys",
    "section_keys",
]
