"""What the panel's inputs may hold, and the rule for a change: no viser here.

Every input that changes a result is a :class:`Field` with its range, defined once: the panel
builds its sliders and point fields from these, and the server checks every value a browser
sends against them (a browser can send anything: NaN, a string, a gain beyond its slider).
:class:`Form` keeps the last *accepted* value of each field. A change is accepted when the
field's value is valid and the whole case built from the accepted values with it is valid;
then it becomes part of every later request. A refused change touches nothing else: the
other fields keep their accepted values, whoever set them.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import Any

from samen_viz.config import RobotParams, Scenario
from samen_viz.control import PID, SlidingMode
from samen_viz.errors import InvalidParameterError, SamenVizError
from samen_viz.params import Param, param
from samen_viz.sim import PlantParams
from samen_viz.study.case import REFERENCE_MASS, Case
from samen_viz.validate import check_number, shown

Value = Any
"""A field's value: a float, or a tuple of three floats."""

AXES = ("x", "y", "z")
"""A point's coordinates, in order (its sliders' names)."""


@dataclass(frozen=True)
class Field:
    """One input: its label, range and step, in SI units."""

    name: str
    """Key in the form (``"goal"``, ``"eps"``, ``"kp"``, …)."""
    label: str
    """Label in the panel, with the unit."""
    lo: float | tuple[float, float, float]
    """Smallest value (per component for a point)."""
    hi: float | tuple[float, float, float]
    """Largest value (per component for a point)."""
    step: float
    """Step of the slider or number field."""
    unit: str = ""
    """Unit, for messages."""

    @property
    def is_point(self) -> bool:
        """Whether the field holds (x, y, z)."""
        return isinstance(self.lo, tuple)

    def check(self, value: object) -> Value:
        """The value as floats if it is valid for this field (a point may come as the text
        of its field: "5.2, 5.8, -0.55").

        Raises:
            InvalidParameterError: naming the field, the value and the range.
        """
        if self.is_point:
            parts = parse_point(value) if isinstance(value, str) else value
            if not isinstance(parts, (tuple, list)) or len(parts) != 3:
                raise InvalidParameterError(
                    f"{self.name} must be three numbers x, y, z in m, got {shown(value)}"
                )
            return tuple(
                float(check_number(f"{self.name} {axis}", x, lo, hi, self.unit))
                for axis, x, lo, hi in zip("xyz", parts, self.lo, self.hi, strict=True)  # type: ignore[arg-type]
            )
        return float(check_number(self.name, value, self.lo, self.hi, self.unit))  # type: ignore[arg-type]


def parse_point(text: str) -> tuple[float, ...] | None:
    """The numbers in a point's text — "5.2, 5.8, -0.55", "(5.2 5.8 -0.55)" — or None when
    it is not only numbers (yet: "5.2, 5.8, -" while someone types)."""
    cleaned = text.strip().strip("()[]").replace(",", " ").replace(";", " ")
    try:
        return tuple(float(part) for part in cleaned.split())
    except ValueError:
        return None


def format_point(p: tuple[float, ...]) -> str:
    """A point as its field shows it, every digit kept: "5.2, 5.8, -0.55" (the shortest text
    that reads back to the same numbers)."""
    return ", ".join(repr(float(x)) for x in p)


def scenario_fields(robot: RobotParams) -> dict[str, Field]:
    """The fields that move the scenario: start, goal (1 mm steps, inside the frame's box, up
    to ``robot.z_max``, 1 mm below the lowest anchor) and ε."""
    lo, hi = robot.box_min, robot.box_max
    point_lo = (float(lo[0]), float(lo[1]), float(lo[2]))
    point_hi = (float(hi[0]), float(hi[1]), robot.z_max)
    return {
        "start": Field("start", "start x, y, z [m]", point_lo, point_hi, 0.001, "m"),
        "goal": Field("goal", "goal x, y, z [m]", point_lo, point_hi, 0.001, "m"),
        "eps": field_of("eps", param(Scenario, "eps")),
    }


@dataclass(frozen=True)
class _Tracked:
    """A tracking field: the Case part and the Param it edits (a vector: its x component)."""

    key: str
    """The field's name in the form."""
    part: str
    """The Case attribute (``"pid"``, ``"smc"``, ``"plant"``)."""
    param: Param
    """What it is, its range and default, declared once on the dataclass."""


_TRACKED: tuple[_Tracked, ...] = (
    *(_Tracked(n, "pid", param(PID, n)) for n in ("kp", "ki", "kd")),
    *(_Tracked(n, "smc", param(SlidingMode, n)) for n in ("lam", "k", "phi")),
    *(_Tracked(n, "plant", param(PlantParams, n)) for n in ("wind", "gust", "mass_error")),
    _Tracked("noise", "plant", param(PlantParams, "noise_std")),
)
"""The panel's tracking fields in panel order, each bound to the Param it edits."""


def field_of(key: str, p: Param) -> Field:
    """The panel's field of a Param: its slider range (``Param.slider``), step, label and
    unit; a vector's field holds its x component."""
    lo, hi = p.slider
    label = f"{p.label} [{p.unit}]" if p.unit else p.label
    return Field(key, label, float(lo), float(hi), float(p.step or 0.0), p.unit)


TRACKING_FIELDS: dict[str, Field] = {t.key: field_of(t.key, t.param) for t in _TRACKED}
"""The fields that move the tracking: gains and disturbance, with their sliders' ranges
(derived from the dataclasses' Params)."""


_PER_MASS = frozenset({"kp", "ki", "kd", "k", "wind", "gust"})
"""The tracking fields that are forces, or forces per unit of error: their sliders grow with
the payload, as :func:`~samen_viz.study.case.scaled_to_mass` scales their defaults."""


def tracking_fields(robot: RobotParams) -> dict[str, Field]:
    """The tracking fields for a robot: :data:`TRACKING_FIELDS`, with the sliders of the
    forces and gains scaled by m / 2 kg (and their steps with them), so a payload's scaled
    defaults sit inside them. For the 2 kg camera the fields themselves."""
    f = robot.mass / REFERENCE_MASS
    if f == 1.0:
        return dict(TRACKING_FIELDS)
    return {
        key: replace(fld, hi=fld.hi * f, step=fld.step * f) if key in _PER_MASS else fld  # type: ignore[operator]
        for key, fld in TRACKING_FIELDS.items()
    }


ANCHOR_LIMIT_M = 1000.0
"""Largest anchor coordinate the Robot tab takes, each axis [m] (a stadium is ~100 m)."""

_ROBOT_NUMBERS: tuple[tuple[str, str, float, float, float, str], ...] = (
    # (attribute of RobotParams, label, lo, hi, step, unit): the field's range is what a
    # person may type; RobotParams checks the rest (mass > 0, torque_max > torque_min, …)
    ("mass", "mass [kg]", 0.0, 1e4, 0.01, "kg"),
    ("drum_radius", "drum radius [m]", 0.0, 10.0, 0.001, "m"),
    ("torque_min", "torque min [N·m]", 0.0, 1e6, 0.01, "N·m"),
    ("torque_max", "torque max [N·m]", 0.0, 1e6, 0.1, "N·m"),
    ("v_max", "v_max [m/s]", 0.0, 1e3, 0.1, "m/s"),
    ("floor_z", "floor z [m]", -ANCHOR_LIMIT_M, ANCHOR_LIMIT_M, 0.01, "m"),
)

ANCHOR_FIELDS = tuple(f"anchor{i}" for i in range(4))
"""The names of the four anchors' fields, in cable order."""

ROBOT_FIELDS: dict[str, Field] = {
    **{a: Field(a, label, lo, hi, step, unit) for a, label, lo, hi, step, unit in _ROBOT_NUMBERS},
    **{
        name: Field(
            name,
            f"anchor A{i} x, y, z [m]",
            (-ANCHOR_LIMIT_M,) * 3,
            (ANCHOR_LIMIT_M,) * 3,
            0.001,
            "m",
        )
        for i, name in enumerate(ANCHOR_FIELDS)
    },
}
"""The fields of the robot's values (the Robot tab): each number of ``RobotParams`` and the
four anchors as points; a change builds a new robot with ``dataclasses.replace``."""


def ranged_fields(robot: RobotParams) -> dict[str, Field]:
    """The fields whose ranges follow the robot: the scenario's (its box) and the tracking's
    (its payload), in the panel's order."""
    return {**scenario_fields(robot), **tracking_fields(robot)}


def values_of(case: Case) -> dict[str, Value]:
    """The field values of a case (the scenario's, the robot's, the tracking's)."""
    sc = case.scenario
    robot = sc.robot
    values: dict[str, Value] = {
        "start": tuple(map(float, sc.start)),
        "goal": tuple(map(float, sc.goal)),
        "eps": float(sc.eps),
        **{name: float(getattr(robot, name)) for name, *_ in _ROBOT_NUMBERS},
        **{
            name: tuple(map(float, a)) for name, a in zip(ANCHOR_FIELDS, robot.anchors, strict=True)
        },
    }
    for t in _TRACKED:
        v = getattr(getattr(case, t.part), t.param.name)
        values[t.key] = float(v[0] if t.param.vector else v)
    return values


def case_with(base: Case, values: Mapping[str, Value]) -> Case:
    """``base`` with the field values applied, checked as a whole (the Case).

    Raises:
        SamenVizError: when a value or the case they make is invalid (a point out of reach,
            start equal to goal).
    """
    v = values
    by_part: dict[str, dict[str, Value]] = {}
    for t in _TRACKED:  # a vector field is the force along +x
        value = (v[t.key], 0.0, 0.0) if t.param.vector else v[t.key]
        by_part.setdefault(t.part, {})[t.param.name] = value
    return base.replace(
        scenario=base.scenario.replace(
            robot=robot_with(base.scenario.robot, v),
            start=tuple(v["start"]),
            goal=tuple(v["goal"]),
            eps=v["eps"],
        ),
        **{part: replace(getattr(base, part), **changes) for part, changes in by_part.items()},
    )


def robot_with(robot: RobotParams, values: Mapping[str, Value]) -> RobotParams:
    """``robot`` with the robot fields among ``values`` applied (the same robot when none
    changes it).

    Raises:
        InvalidParameterError: in ``RobotParams``'s words (mass −1, torque_max below
            torque_min, …).
    """
    changes: dict[str, Any] = {
        name: values[name]
        for name, *_ in _ROBOT_NUMBERS
        if name in values and values[name] != getattr(robot, name)
    }
    if any(name in values for name in ANCHOR_FIELDS):
        anchors = tuple(
            tuple(values.get(name, a)) for name, a in zip(ANCHOR_FIELDS, robot.anchors, strict=True)
        )
        if anchors != tuple(map(tuple, robot.anchors)):
            changes["anchors"] = anchors
    return replace(robot, **changes) if changes else robot


class Form:
    """The accepted value of every field, changed one proposal at a time (thread-safe).

    The fields whose ranges follow the robot (start and goal: its box) are made again by
    ``fields_of(robot)`` whenever an accepted change brings another robot."""

    def __init__(
        self,
        fields: Mapping[str, Field],
        base: Case,
        fields_of: Callable[[RobotParams], Mapping[str, Field]] | None = None,
    ) -> None:
        """Start from the values of ``base``; ``fields_of``: the robot-dependent fields."""
        self.fields = dict(fields)
        """Every field by name (replaced whole, never changed in place)."""
        self._fields_of = fields_of
        self._values = values_of(base)
        self._base = base
        self.case = base
        """The case of the accepted values."""
        self.lock = threading.RLock()

    def _accept(self, values: dict[str, Value], case: Case) -> None:
        """Make ``values`` and their ``case`` the accepted ones (under the lock), with the
        ranges of their robot."""
        robot = case.scenario.robot
        if self._fields_of is not None and robot != self.case.scenario.robot:
            self.fields = {**self.fields, **self._fields_of(robot)}
        self._values, self.case = values, case

    def check_case(self, case: Case) -> Case:
        """``case`` if its fields' values are within the ranges its own robot gives them.

        Raises:
            SamenVizError: naming the field, the value and the range (a start outside the
                robot's box), or for a shot (the app plans moves between two points);
                nothing changes.
        """
        if case.scenario.is_shot:
            raise InvalidParameterError(
                f"this scenario is a shot through {len(case.scenario.points)} points; the app "
                "plans moves between two points (a shot's paths: samen-viz plan)"
            )
        fields = self.fields
        if self._fields_of is not None:
            fields = {**fields, **self._fields_of(case.scenario.robot)}
        for name, value in values_of(case).items():
            if name in fields:
                fields[name].check(value)
        return case

    def set_case(self, case: Case) -> None:
        """Take ``case`` whole, robot included, as the new base and accepted values, with
        the ranges of its robot — atomically (check it first with :meth:`check_case`)."""
        with self.lock:
            self._base = case
            self._accept(values_of(case), case)

    def value(self, name: str) -> Value:
        """The accepted value of a field."""
        with self.lock:
            return self._values[name]

    def propose(self, name: str, value: object) -> Case | None:
        """Accept ``value`` for field ``name`` if it and the case it makes are valid.

        Returns:
            The new case, or None when the value is the accepted one already.

        Raises:
            SamenVizError: why it is refused; nothing changes then.
        """
        checked = self.fields[name].check(value)
        with self.lock:
            if checked == self._values[name]:
                return None
            values = {**self._values, name: checked}
            case = self.check_case(case_with(self._base, values))
            self._accept(values, case)
            return case

    def propose_many(self, changes: Mapping[str, object]) -> Case | None:
        """Accept several values at once, checked together (an atlas point's start and goal:
        one of them alone may make no valid case with the other's old value).

        Returns:
            The new case, or None when every value is the accepted one already.

        Raises:
            SamenVizError: why it is refused; nothing changes then.
        """
        checked = {name: self.fields[name].check(v) for name, v in changes.items()}
        with self.lock:
            if all(checked[n] == self._values[n] for n in checked):
                return None
            values = {**self._values, **checked}
            case = self.check_case(case_with(self._base, values))
            self._accept(values, case)
            return case

    def reset(self, case: Case) -> None:
        """Accept every value of ``case`` at once (a valid case: nothing to check)."""
        with self.lock:
            self._accept(values_of(case), case)

    def revert(self, name: str, refused: Value, good: Value) -> bool:
        """Put ``good`` back for ``name`` if its accepted value is still ``refused``."""
        with self.lock:
            if self._values[name] != refused:
                return False
            values = {**self._values, name: good}
            try:
                case = self.check_case(case_with(self._base, values))
            except SamenVizError:  # the good value no longer fits the others: keep them
                return False
            self._accept(values, case)
            return True


__all__ = [
    "ANCHOR_FIELDS",
    "AXES",
    "ROBOT_FIELDS",
    "TRACKING_FIELDS",
    "Field",
    "Form",
    "case_with",
    "field_of",
    "format_point",
    "parse_point",
    "ranged_fields",
    "robot_with",
    "scenario_fields",
    "shown",
    "tracking_fields",
    "values_of",
]
