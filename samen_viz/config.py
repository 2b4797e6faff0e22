"""Robot parameters, scenarios and the named presets.

All values are SI: m, s, kg, N, N·m, rad. The ``paper`` preset is this project's reading of
the Samen robot of the paper (its tables were lost); its numbers are fixed — tests and users
compare against them.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from samen_viz.errors import InvalidParameterError
from samen_viz.params import Param, check_params
from samen_viz.validate import check_number

GRAVITY = 9.81
"""Magnitude of the gravitational acceleration [m/s²]; the vector is (0, 0, −GRAVITY)."""


ANCHOR_CLEARANCE = 1e-3
"""How far below the lowest anchor a start or goal must lie [m]: the frame's box is
[floor_z, top_z) in z, and the points that may be typed end this far below its top (for the
paper preset z ≤ −0.001 m, as the app's fields always had it)."""


def _check_finite(name: str, value: float) -> None:
    check_number(name, value, -math.inf, math.inf, param=name)


def _fmt_anchors(a: NDArray[np.float64]) -> str:
    return ", ".join("(" + ", ".join(f"{x:g}" for x in row) + ")" for row in a)


def _check_anchor_geometry(a: NDArray[np.float64]) -> None:
    """Refuse anchors all at one point or on one line (no frame spans a box over them)."""
    span = float(np.max(np.ptp(a, axis=0)))
    if span <= 1e-9 * (1.0 + float(np.max(np.abs(a)))):
        raise InvalidParameterError(
            f"anchors must not all be at one point, got {_fmt_anchors(a)} m", param="anchors"
        )
    d = a - a.mean(axis=0)
    sv = np.linalg.svd(d, compute_uv=False)
    if sv[1] <= 1e-9 * sv[0]:
        raise InvalidParameterError(
            f"anchors must not lie on one line, got {_fmt_anchors(a)} m", param="anchors"
        )
    a_min, a_max = a[:, :2].min(axis=0), a[:, :2].max(axis=0)
    if np.any(a_max - a_min <= 1e-9 * (1.0 + float(np.max(np.abs(a))))):
        raise InvalidParameterError(
            f"anchors must span an area in x and y (the frame's footprint), got "
            f"{_fmt_anchors(a)} m",
            param="anchors",
        )


@dataclass(frozen=True)
class RobotParams:
    """The cable robot: anchors, end-effector mass, drums and actuator bounds.

    The anchors are the tops of the frame's towers, at any heights (not in one line, not all
    at one point); the end effector works in the frame's box: over the anchors' footprint in
    x and y, from the floor (z ≥ ``floor_z``) up to below the lowest anchor (z < ``top_z``;
    a start or goal at most ``z_max`` = ``top_z`` − :data:`ANCHOR_CLEARANCE`).
    """

    anchors: tuple[tuple[float, float, float], ...] = (
        (0.0, 0.0, 0.0),
        (10.0, 0.0, 0.0),
        (10.0, 12.0, 0.0),
        (0.0, 12.0, 0.0),
    )
    """Cable anchor points in the world frame, in cable order [m]. Shape (4, 3)."""
    mass: float = 2.0
    """End-effector (camera) mass [kg]."""
    drum_radius: float = 0.05
    """Radius of every winch drum, r_d [m]; motor torque τ_i = r_d T_i."""
    torque_min: float = 0.05
    """Least motor torque, keeping every cable taut [N·m]."""
    torque_max: float = 100.0
    """Greatest motor torque [N·m]."""
    v_max: float = 5.0
    """Velocity bound on each axis, |v_x|, |v_y|, |v_z| ≤ v_max [m/s]."""
    floor_z: float = -3.0
    """Height of the floor, the lowest the end effector may go [m]."""

    def __post_init__(self) -> None:
        a = np.asarray(self.anchors, dtype=float)
        if a.shape != (4, 3):
            raise InvalidParameterError(
                f"anchors must have shape (4, 3) — four cables, three DOF — got {a.shape}"
            )
        if not np.all(np.isfinite(a)):
            raise InvalidParameterError("anchors must be finite")
        _check_anchor_geometry(a)
        for name in ("mass", "drum_radius", "torque_min", "torque_max", "v_max", "floor_z"):
            _check_finite(name, getattr(self, name))
        for name in ("mass", "drum_radius", "torque_min", "v_max"):
            check_number(name, getattr(self, name), 0.0, math.inf, lo_open=True, param=name)
        if self.torque_max <= self.torque_min:
            raise InvalidParameterError(
                f"torque_max ({self.torque_max!r} N·m) must exceed torque_min "
                f"({self.torque_min!r} N·m)"
            )
        top = float(a[:, 2].min())
        if self.floor_z >= top - ANCHOR_CLEARANCE:
            raise InvalidParameterError(
                f"floor_z must be below the lowest anchor (z = {top:g} m) by more than "
                f"{ANCHOR_CLEARANCE:g} m, got {self.floor_z!r} m",
                param="floor_z",
            )

    @cached_property
    def anchors_world(self) -> NDArray[np.float64]:
        """Anchors as an array [m]. Shape (n_cables, 3). Read-only."""
        a = np.array(self.anchors, dtype=float)
        a.setflags(write=False)
        return a

    @property
    def n_cables(self) -> int:
        """Number of cables."""
        return len(self.anchors)

    @property
    def tension_min(self) -> float:
        """Least cable tension, torque_min / r_d [N]."""
        return self.torque_min / self.drum_radius

    @property
    def tension_max(self) -> float:
        """Greatest cable tension, torque_max / r_d [N]."""
        return self.torque_max / self.drum_radius

    @property
    def top_z(self) -> float:
        """Height of the lowest anchor, the top of the frame's box (excluded) [m]."""
        return float(self.anchors_world[:, 2].min())

    @property
    def z_max(self) -> float:
        """Highest start or goal: ``ANCHOR_CLEARANCE`` below the lowest anchor [m]."""
        return self.top_z - ANCHOR_CLEARANCE

    @property
    def box_min(self) -> NDArray[np.float64]:
        """Lower corner of the frame's box (x, y from the anchors, z the floor) [m]."""
        a = self.anchors_world
        return np.array([a[:, 0].min(), a[:, 1].min(), self.floor_z])

    @property
    def box_max(self) -> NDArray[np.float64]:
        """Upper corner of the frame's box: x, y from the anchors, z the lowest anchor's
        height ``top_z``, itself excluded (the paper's anchor plane z = 0) [m]."""
        a = self.anchors_world
        return np.array([a[:, 0].max(), a[:, 1].max(), self.top_z])

    @property
    def gravity_world(self) -> NDArray[np.float64]:
        """Gravity vector g in the world frame [m/s²]. Shape (3,)."""
        return np.array([0.0, 0.0, -GRAVITY])


PATH_NAMES = ("optimal", "brachistochrone", "linear")
"""The three paths of every scenario, in the order tables list them."""

MIN_NODES = 10
"""Fewest intervals of the optimal planner's transcription."""

MAX_NODES = 240
"""Most intervals: a plan at 240 takes up to about 20 s on a 2-core machine (ε = 0, whose
continuation solves from every seed), and the time grows faster than the node count."""

MAX_EPS = 100.0
"""Largest ε accepted [1/(N·m)]; beyond it J is effort alone, to many digits."""

MAX_SHOT_POINTS = 20
"""Most points of a shot, its start and goal included (issue 21): each inner point is a phase
boundary of the optimal planner, whose problem grows with every phase."""


@dataclass(frozen=True)
class Waypoint:
    """An inner point of a shot: where the camera goes between the start and the goal, and
    whether it passes through (at whatever speed is best) or stops there (at rest)."""

    point: tuple[float, float, float]
    """The point [m] (three numbers; checked against the workspace with the scenario, by
    :func:`~samen_viz.study.case.validate_scenario`)."""
    passes: bool = False
    """True: the camera passes through; False: it arrives at rest (a stop)."""

    def __post_init__(self) -> None:
        try:
            point = tuple(float(x) for x in self.point)
        except (TypeError, ValueError):
            raise InvalidParameterError(
                f"a shot's point must be three numbers (x, y, z) in m, got {self.point!r}",
                param="via",
            ) from None
        if len(point) != 3:
            raise InvalidParameterError(
                f"a shot's point must be three numbers (x, y, z) in m, got {len(point)}",
                param="via",
            )
        if not isinstance(self.passes, bool | np.bool_):
            raise InvalidParameterError(
                f"a shot's point passes (true) or stops (false), got {self.passes!r}",
                param="via",
            )
        object.__setattr__(self, "point", point)
        object.__setattr__(self, "passes", bool(self.passes))


@dataclass(frozen=True)
class Scenario:
    """One planning case: the robot, the two rest points and the optimal planner's settings;
    with ``via``, a *shot* through several points (issue 21), from ``start`` through each
    inner point in order to ``goal``. Without ``via`` it is a move, exactly as before shots
    existed (equal, hashed and planned the same)."""

    robot: RobotParams = field(default_factory=RobotParams)
    """The cable robot."""
    start: tuple[float, float, float] = (5.0, 6.0, -0.05)
    """Start point, at rest [m]."""
    goal: tuple[float, float, float] = (5.2, 5.8, -0.55)
    """Goal point, at rest [m]."""
    eps: float = Param(
        "eps", "ε (epsilon)", "1/(N·m)", 0.0, MAX_EPS, 0.05, "effort weight ε of Eq. (2.20)",
        step=0.005, ui_hi=0.5,
    ).field()  # fmt: skip
    """Effort weight ε of J = ∫(1 + ε² Σ τ_i²) dt, Eq. (2.20) [1/(N·m)]."""
    nodes: int = Param(
        "nodes", "nodes", "", MIN_NODES, MAX_NODES, 60, "optimal planner's grid nodes",
        integer=True,
    ).field()  # fmt: skip
    """Grid nodes of the optimal planner's transcription."""
    preset: str = "paper"
    """Name of the preset this scenario came from."""
    via: tuple[Waypoint, ...] = ()
    """The inner points of a shot, in order (empty for a move of two points); each a stop
    or a pass. The start and the goal are always stops."""

    def __post_init__(self) -> None:
        check_params(self)  # ε and the nodes against their Params (60.0 stored as 60)
        via = tuple(self.via)
        for w in via:
            if not isinstance(w, Waypoint):
                raise InvalidParameterError(
                    f"a shot's inner points must be Waypoints, got {w!r}", param="via"
                )
        object.__setattr__(self, "via", via)

    @property
    def is_shot(self) -> bool:
        """Whether this is a shot through inner points (else a move of two points)."""
        return bool(self.via)

    @property
    def points(self) -> tuple[tuple[float, float, float], ...]:
        """Every point in order: the start, the inner points, the goal [m]. K entries."""
        return (
            tuple(self.start),
            *(w.point for w in self.via),
            tuple(self.goal),
        )  # type: ignore[return-value]

    @property
    def points_world(self) -> NDArray[np.float64]:
        """:attr:`points` as an array [m]. Shape (K, 3). Read-only."""
        a = np.array(self.points, dtype=float)
        a.setflags(write=False)
        return a

    @property
    def passes(self) -> tuple[bool, ...]:
        """Whether the camera passes each point (True) or stops there (False), in the order
        of :attr:`points`: False at both ends. K entries."""
        return (False, *(w.passes for w in self.via), False)

    def with_points(
        self, points: Sequence[Sequence[float]], passes: Sequence[bool] | None = None
    ) -> Scenario:
        """A copy that goes through ``points`` in order (the start, the inner points, the
        goal), passing where ``passes`` says True (default: a stop at every point). Two points
        make a move (no ``via``), exactly as ``replace(start=…, goal=…)``.

        Raises:
            InvalidParameterError: for fewer than 2 or more than :data:`MAX_SHOT_POINTS`
                points, ``passes`` of another length than ``points``, or a pass at an end.
        """
        pts = [tuple(float(x) for x in p) for p in points]
        k = len(pts)
        if not 2 <= k <= MAX_SHOT_POINTS:
            raise InvalidParameterError(
                f"a shot has 2 to {MAX_SHOT_POINTS} points (its start and goal included), got {k}",
                param="points",
            )
        flags = [False] * k if passes is None else [bool(x) for x in passes]
        if len(flags) != k:
            raise InvalidParameterError(
                f"a shot's passes must have one entry per point ({k}), got {len(flags)}",
                param="passes",
            )
        for i in (0, k - 1):
            if flags[i]:
                which = "start" if i == 0 else "goal"
                raise InvalidParameterError(
                    f"point {i + 1} of {k}, the {which}, is a stop: a shot starts and ends at "
                    "rest (its passes must be false at both ends)",
                    param="passes",
                )
        via = tuple(Waypoint(p, f) for p, f in zip(pts[1:-1], flags[1:-1], strict=True))
        return self.replace(start=pts[0], goal=pts[-1], via=via)

    @property
    def start_world(self) -> NDArray[np.float64]:
        """Start point as an array [m]. Shape (3,)."""
        return np.array(self.start, dtype=float)

    @property
    def goal_world(self) -> NDArray[np.float64]:
        """Goal point as an array [m]. Shape (3,)."""
        return np.array(self.goal, dtype=float)

    def replace(self, **changes: object) -> Scenario:
        """A copy with some fields changed (configs are never mutated in place)."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]


LAB_BENCH = RobotParams(
    anchors=((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)),
    mass=0.3,
    drum_radius=0.01,
    torque_min=0.001,
    torque_max=0.2,
    v_max=1.0,
    floor_z=-1.0,
)
"""A desktop rig: a 1 m cube, a 300 g payload, 10 mm drums on small motors (0.2 N·m), 1 m/s."""

STADIUM = RobotParams(
    anchors=((0.0, 0.0, 0.0), (100.0, 0.0, 10.0), (100.0, 70.0, 15.0), (0.0, 70.0, 5.0)),
    mass=20.0,
    drum_radius=0.15,
    torque_min=3.0,
    torque_max=1500.0,
    v_max=10.0,
    floor_z=-30.0,
)
"""A stadium camera (a Skycam): towers 30, 40, 45 and 35 m tall over a 100 m × 70 m pitch,
a 20 kg camera, 0.15 m drums with 1.5 kN·m winches (20 N … 10 kN), 10 m/s."""

PRESETS: dict[str, Scenario] = {
    "paper": Scenario(),
    # A longer sideways move, deeper in the frame: the cycloid dips below the goal.
    "traverse": Scenario(start=(3.0, 4.0, -0.5), goal=(6.0, 7.0, -1.0), preset="traverse"),
    "lab": Scenario(
        robot=LAB_BENCH, start=(0.5, 0.5, -0.05), goal=(0.6, 0.4, -0.3), eps=0.5, preset="lab"
    ),
    "stadium": Scenario(
        robot=STADIUM,
        start=(50.0, 35.0, -2.0),
        goal=(56.0, 30.0, -14.0),
        eps=0.005,
        preset="stadium",
    ),
}
"""Named scenarios. ``paper`` is the default everywhere; none may change its numbers."""

PRESET_NOTES: dict[str, str] = {
    "paper": "the paper's robot (10 m × 12 m, 3 m tall, a 2 kg camera), 0.5 m down, ε = 0.05",
    "traverse": "the paper's robot, a 4.3 m sideways move deeper in the frame",
    "lab": "a lab bench: a 1 m cube, a 300 g payload on 10 mm drums, 1 m/s",
    "stadium": "a stadium: 100 m × 70 m, towers 30–45 m, a 20 kg camera, 10 m/s",
}
"""What each preset is, in one line (``samen-viz presets``, the docs)."""

PAPER_SHOT: tuple[tuple[tuple[float, float, float], ...], tuple[bool, ...]] = (
    ((2.0, 2.0, -0.5), (5.0, 6.0, -1.5), (8.0, 10.0, -0.8), (8.0, 3.0, -1.2), (3.0, 9.0, -2.0)),
    (False, True, False, True, False),
)
"""A five-point shot over the paper preset's frame, across it and back, passing the second
and fourth points and stopping at the third: its points [m] and passes
(``preset("paper").with_points(*PAPER_SHOT)``). The README's picture of a shot and the
bench's ``spread`` shot."""


def preset(name: str = "paper") -> Scenario:
    """Return the named preset scenario.

    Raises:
        InvalidParameterError: if no preset has that name.
    """
    try:
        return PRESETS[name]
    except KeyError:
        known = ", ".join(sorted(PRESETS))
        raise InvalidParameterError(f"unknown preset {name!r}; known presets: {known}") from None
