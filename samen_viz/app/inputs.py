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

import numpy as np

from samen_viz.config import MAX_SHOT_POINTS, RobotParams, Scenario, Waypoint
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


VIA = "via"
"""The form's value that holds a shot's inner points (a tuple of
:class:`~samen_viz.config.Waypoint`, empty for a move): the Shot list's, not a field of its
own — each point is checked with the start's and goal's range (:meth:`Form.check_case`)."""


def values_of(case: Case) -> dict[str, Value]:
    """The field values of a case (the scenario's, the robot's, the tracking's), and its
    shot's inner points (:data:`VIA`)."""
    sc = case.scenario
    robot = sc.robot
    values: dict[str, Value] = {
        "start": tuple(map(float, sc.start)),
        "goal": tuple(map(float, sc.goal)),
        VIA: tuple(sc.via),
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
            via=tuple(v.get(VIA, ())),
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


SHOT_ACTIONS = ("add", "insert", "remove", "up", "down", "toggle")
"""What the Shot list's buttons do to the selected point (:meth:`Form.edit_shot`)."""

GOAL_STEPS = (1.0, 0.5, 0.25)
"""How far the goal moves on when it becomes a point ("add"), in lengths of the shot's last
segment, the first the case takes."""


def point_name(place: int, k: int) -> str:
    """The name of the point at ``place`` (0-based) of a shot of ``k`` points: ``"start"``,
    ``"goal"``, or ``"point N"`` (N = place + 1, as ``validate_shot`` counts them)."""
    if place == 0:
        return "start"
    if place == k - 1:
        return "goal"
    return f"point {place + 1}"


def point_place(name: str, k: int) -> int:
    """The place (0-based) of point ``name`` in a shot of ``k`` points (:func:`point_name`).

    Raises:
        InvalidParameterError: for a name that is no point of such a shot.
    """
    if name == "start":
        return 0
    if name == "goal":
        return k - 1
    number = name.removeprefix("point ")
    if number.isdigit() and 2 <= int(number) <= k - 1:
        return int(number) - 1
    raise InvalidParameterError(f"{name!r} is no point of a shot of {k} points")


def _inner(name: str, via: tuple[Waypoint, ...]) -> int:
    """The place of inner point ``name`` (1 … len(via)), checked."""
    place = point_place(name, len(via) + 2)
    if place in (0, len(via) + 1):
        raise InvalidParameterError(f"{name!r} is not an inner point of the shot")
    return place


def _check_count(via: tuple[Waypoint, ...]) -> None:
    """Refuse inner points that make a shot of more than ``MAX_SHOT_POINTS`` points."""
    if len(via) + 2 > MAX_SHOT_POINTS:
        raise InvalidParameterError(
            f"a shot has at most {MAX_SHOT_POINTS} points (its start and goal included): "
            f"this one would have {len(via) + 2}",
            param="via",
        )


@dataclass(frozen=True)
class ShotEdit:
    """One way a Shot list action may leave the shot: its goal, inner points and the point
    selected after it."""

    goal: tuple[float, float, float]
    """The goal [m]."""
    via: tuple[Waypoint, ...]
    """The inner points."""
    selected: str
    """The point selected afterwards (:func:`point_name`)."""


def shot_edits(scenario: Scenario, action: str, selected: str) -> list[ShotEdit]:
    """What a Shot list action does at point ``selected``, as candidates in order of
    preference (the form takes the first whose case is valid); none when it does not apply.

    - ``"add"``: the goal becomes an inner point, a pass, just before the goal (an operator
      puts the goal where the camera should go through, and adds it), and the goal moves on
      along the shot's last segment, by its length, or half or a quarter of it
      (:data:`GOAL_STEPS`, to 1 mm); the goal stays selected, to be dragged on.
    - ``"insert"``: a pass in the middle of the segment that arrives at ``selected`` (the
      first segment for the start), selected.
    - ``"remove"``: an inner point goes; the point after it is selected.
    - ``"up"``, ``"down"``: an inner point swaps places with the inner point before or after
      it, and stays selected (the start and the goal stay where they are).
    - ``"toggle"``: an inner point is passed instead of stopped at, or stopped at instead.

    Raises:
        InvalidParameterError: for an action not in :data:`SHOT_ACTIONS`, or a point not in
            the shot.
    """
    if action not in SHOT_ACTIONS:
        raise InvalidParameterError(f"the Shot list does {', '.join(SHOT_ACTIONS)}, not {action!r}")
    via, goal = tuple(scenario.via), tuple(map(float, scenario.goal))
    points = scenario.points
    k = len(points)
    place = point_place(selected, k)
    inner = 0 < place < k - 1
    j = place - 1  # its index in via
    if action == "add":
        last = np.subtract(goal, points[-2])
        out = []
        for step in GOAL_STEPS:
            moved = tuple(float(x) for x in np.round(np.add(goal, step * last), 3))
            out.append(ShotEdit(moved, (*via, Waypoint(goal, True)), "goal"))  # type: ignore[arg-type]
        return out
    if action == "insert":
        at = max(place, 1)
        mid = tuple(float(x) for x in np.round(0.5 * np.add(points[at - 1], points[at]), 3))
        changed = (*via[: at - 1], Waypoint(mid, True), *via[at - 1 :])  # type: ignore[arg-type]
        return [ShotEdit(goal, changed, point_name(at, k + 1))]  # type: ignore[arg-type]
    if not inner:
        return []
    if action == "remove":
        changed = (*via[:j], *via[j + 1 :])
        return [ShotEdit(goal, changed, point_name(place, k - 1))]  # type: ignore[arg-type]
    if action in ("up", "down"):
        other = j - 1 if action == "up" else j + 1
        if not 0 <= other < len(via):
            return []
        swapped = list(via)
        swapped[j], swapped[other] = swapped[other], swapped[j]
        return [ShotEdit(goal, tuple(swapped), point_name(other + 1, k))]  # type: ignore[arg-type]
    flipped = Waypoint(via[j].point, not via[j].passes)
    return [ShotEdit(goal, (*via[:j], flipped, *via[j + 1 :]), selected)]  # type: ignore[arg-type]


def _not_applicable(action: str, selected: str) -> str:
    """Why a Shot list action does nothing at point ``selected``, in words."""
    if selected in ("start", "goal"):
        what = {"remove": "removed", "toggle": "a pass: a shot starts and ends at rest"}
        done = what.get(action, "moved: the start and the goal stay at the ends")
        return f"the {selected} cannot be {done}; pick an inner point in the Shot list"
    which = "first" if action == "up" else "last"
    return (
        f"{selected} is the {which} inner point already (the start and the goal stay at the ends)"
    )


def shot_words(scenario: Scenario) -> str:
    """A shot's points in a line: "start (5, 6, -0.05) → 2 pass (5.1, 5.9, -0.3) → goal
    (5.2, 5.8, -0.55)"; a move's two."""
    parts = []
    k = len(scenario.points)
    for i, (p, passes) in enumerate(zip(scenario.points, scenario.passes, strict=True)):
        name = point_name(i, k)
        kind = f"{i + 1} {'pass' if passes else 'stop'}" if 0 < i < k - 1 else name
        parts.append(f"{kind} ({', '.join(f'{x:g}' for x in p)})")
    return " → ".join(parts)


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

        A shot's inner points are checked with the goal's range, each named by its place
        ("point 2 of 4 x must be from 0 to 10 m, got 11 m").

        Raises:
            SamenVizError: naming the field, the value and the range (a start outside the
                robot's box); nothing changes.
        """
        fields = self.fields
        if self._fields_of is not None:
            fields = {**fields, **self._fields_of(case.scenario.robot)}
        for name, value in values_of(case).items():
            if name in fields:
                fields[name].check(value)
        sc = case.scenario
        if sc.via and "goal" in fields:
            k = len(sc.points)
            for i, w in enumerate(sc.via):
                replace(fields["goal"], name=f"point {i + 2} of {k}").check(w.point)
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
        one of them alone may make no valid case with the other's old value; with
        :data:`VIA` ``()``, a move whatever the shot was).

        Returns:
            The new case, or None when every value is the accepted one already.

        Raises:
            SamenVizError: why it is refused; nothing changes then.
        """
        checked = {
            name: tuple(v) if name == VIA else self.fields[name].check(v)  # type: ignore[call-overload]
            for name, v in changes.items()
        }
        with self.lock:
            if all(checked[n] == self._values[n] for n in checked):
                return None
            values = {**self._values, **checked}
            case = self.check_case(case_with(self._base, values))
            self._accept(values, case)
            return case

    def point(self, name: str) -> tuple[float, float, float]:
        """The accepted point ``name``: ``"start"``, ``"goal"`` or an inner point of the shot,
        ``"point N"`` (N its place, 2 … K − 1: :func:`point_name`) [m].

        Raises:
            InvalidParameterError: for a name that is no point of the accepted shot.
        """
        with self.lock:
            if name in ("start", "goal"):
                return self._values[name]
            return self._values[VIA][_inner(name, self._values[VIA]) - 1].point

    def propose_point(self, name: str, value: object) -> Case | None:
        """Accept ``value`` for point ``name`` (the start, the goal or an inner point
        ``"point N"``) if it and the case it makes are valid; an inner point keeps whether it
        is passed.

        Returns:
            The new case, or None when the point is the accepted one already.

        Raises:
            SamenVizError: why it is refused (an inner point outside the box is named by its
                place: "point 2 of 3 x must be …"); nothing changes then.
        """
        if name in ("start", "goal"):
            return self.propose(name, value)
        with self.lock:
            via = self._values[VIA]
            j = _inner(name, via) - 1
            box = replace(self.fields["goal"], name=f"point {j + 2} of {len(via) + 2}")
            checked = box.check(value)
            changed = (*via[:j], Waypoint(checked, via[j].passes), *via[j + 1 :])
            return self.propose_via(changed)

    def propose_via(self, via: tuple[Waypoint, ...]) -> Case | None:
        """Accept a shot's inner points (the Shot list's) if the case they make is valid —
        every point in the workspace, each apart from the one before it (``validate_shot``'s
        messages, naming the point by its place and coordinates).

        Returns:
            The new case, or None when they are the accepted ones already.

        Raises:
            SamenVizError: why they are refused; nothing changes then.
        """
        via = tuple(via)
        with self.lock:
            if via == self._values[VIA]:
                return None
            _check_count(via)
            values = {**self._values, VIA: via}
            case = self.check_case(case_with(self._base, values))
            self._accept(values, case)
            return case

    def edit_shot(self, action: str, selected: str) -> tuple[Case | None, str]:
        """Apply a Shot list action to the accepted shot at point ``selected`` (its name):
        ``"add"`` (the goal becomes an inner point and moves on: :func:`shot_edits`),
        ``"insert"``, ``"remove"``, ``"up"``, ``"down"``, ``"toggle"``. Tried as
        :meth:`propose_many` is: all of it or nothing.

        Returns:
            The new case (None when nothing changed) and the point selected after it.

        Raises:
            SamenVizError: why it is refused (the first candidate's reason when every one is);
                nothing changes then.
        """
        with self.lock:
            sc = self.case.scenario
            first: SamenVizError | None = None
            for edit in shot_edits(sc, action, selected):
                values = {**self._values, "goal": edit.goal, VIA: edit.via}
                try:
                    _check_count(edit.via)
                    self.fields["goal"].check(edit.goal)
                    case = self.check_case(case_with(self._base, values))
                except SamenVizError as exc:
                    first = first or exc
                    continue
                if values == self._values:
                    return None, edit.selected
                self._accept(values, case)
                return case, edit.selected
            if first is None:  # no edit applies (an end cannot be removed, moved, toggled)
                raise InvalidParameterError(_not_applicable(action, selected), param="via")
            if action == "add":
                raise InvalidParameterError(
                    f"the goal cannot move on from {format_point(sc.goal)} m to make room for "
                    f"a point there ({first}); drag the goal back, or insert a point instead",
                    param="via",
                )
            raise first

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
    "GOAL_STEPS",
    "ROBOT_FIELDS",
    "SHOT_ACTIONS",
    "TRACKING_FIELDS",
    "VIA",
    "Field",
    "Form",
    "ShotEdit",
    "case_with",
    "field_of",
    "format_point",
    "parse_point",
    "point_name",
    "point_place",
    "ranged_fields",
    "robot_with",
    "scenario_fields",
    "shot_edits",
    "shot_words",
    "shown",
    "tracking_fields",
    "values_of",
]
