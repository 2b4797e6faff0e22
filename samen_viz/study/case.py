"""A case: everything one computation of samen_viz needs — the scenario, the two controllers,
the plant and the simulation's clocks — checked once, when it is built.

The command line, the app, the report and the benchmark all build a :class:`Case` from what
the user gave and hand it to the planners and the simulation; nothing downstream checks again.
Every part checks its own values when constructed (the dataclasses); the case adds what needs
the robot: both points inside its workspace, and far enough apart.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from samen_viz.config import MAX_SHOT_POINTS, Scenario, preset
from samen_viz.control import PID, Controller, SlidingMode
from samen_viz.errors import InvalidParameterError, WorkspaceError
from samen_viz.outcome import Code
from samen_viz.robot import validate_point
from samen_viz.sim.plant import PlantParams
from samen_viz.sim.run import SimSettings
from samen_viz.wrench import check_can_hang

MIN_SEPARATION = 1e-3
"""Shortest move planned [m]: below a millimetre the 1 ms output grid cannot resolve it."""


def validate_scenario(scenario: Scenario) -> Scenario:
    """Check the start and goal of ``scenario`` (and a shot's inner points); return it
    unchanged if all are valid.

    Raises:
        InvalidParameterError: for a robot that can hang its camera nowhere in its frame.
        WorkspaceError: for a start or goal outside the workspace.
        InvalidParameterError: for endpoints closer than ``MIN_SEPARATION``.
        InvalidParameterError, WorkspaceError: for a shot (:func:`validate_shot`).
    """
    if scenario.is_shot:
        return validate_shot(scenario)
    robot = scenario.robot
    try:
        start = validate_point(robot, scenario.start, "start")
        goal = validate_point(robot, scenario.goal, "goal")
    except WorkspaceError:
        check_can_hang(robot)  # a robot that can hang nowhere: say that, not "out of reach"
        raise
    gap = float(np.linalg.norm(goal - start))
    if gap < MIN_SEPARATION:
        raise InvalidParameterError(
            f"start and goal must be at least {MIN_SEPARATION:g} m apart, they are {gap:.3g} m "
            "apart",
            code=Code.TOO_CLOSE,
        )
    return scenario


def shot_point_param(scenario: Scenario, index: int) -> str:
    """The parameter a shot's point ``index`` (0-based) is set by, as errors name it:
    ``start``, ``goal``, and an inner point's ``via`` (a pass) or ``stop_at`` (a stop) — the
    command line's flags ``--start``, ``--goal``, ``--via``, ``--stop-at``."""
    if index == 0:
        return "start"
    if index == len(scenario.via) + 1:
        return "goal"
    return "via" if scenario.via[index - 1].passes else "stop_at"


def validate_shot(scenario: Scenario) -> Scenario:
    """Check a shot's points (the start, the inner points, the goal): return ``scenario``
    unchanged if they are valid. Each error names the point by its place in the shot and its
    coordinates ("point 3 of 5 (5, 6, -4) m is out of reach: …"), and carries the parameter
    that set it (:func:`shot_point_param`).

    Raises:
        InvalidParameterError: for more than ``MAX_SHOT_POINTS`` points, a robot that can
            hang nowhere, or a point closer than ``MIN_SEPARATION`` to the one before it (a
            segment of zero length; a return to an earlier point that is not the one just
            before is a loop, and allowed).
        WorkspaceError: for a point outside the workspace (as :func:`validate_point` judges
            a start or goal).
    """
    robot = scenario.robot
    points = scenario.points
    k = len(points)
    if k > MAX_SHOT_POINTS:
        raise InvalidParameterError(
            f"a shot has at most {MAX_SHOT_POINTS} points (its start and goal included), got {k}",
            param="via",
        )
    arrays = []
    for i, p in enumerate(points):
        name = f"point {i + 1} of {k}"
        try:
            arrays.append(validate_point(robot, p, name))
        except WorkspaceError as exc:
            check_can_hang(robot)
            text = str(exc)
            if exc.code != Code.INVALID and not text.startswith(f"{name} ("):
                # the message names an axis ("x = 11 m is outside …"): add the point
                text = f"{name} {_fmt(p)} m: {text[len(name) + 1 :]}"
            raise WorkspaceError(text, param=shot_point_param(scenario, i), code=exc.code) from None
    for i in range(1, k):
        gap = float(np.linalg.norm(arrays[i] - arrays[i - 1]))
        if gap < MIN_SEPARATION:
            raise InvalidParameterError(
                f"point {i + 1} of {k} {_fmt(points[i])} m is {gap:.3g} m from point {i} "
                f"before it: consecutive points must be at least {MIN_SEPARATION:g} m apart "
                "(a segment of zero length)",
                param=shot_point_param(scenario, i),
                code=Code.TOO_CLOSE,
            )
    return scenario


def _fmt(p: Sequence[float]) -> str:
    return "(" + ", ".join(f"{float(x):g}" for x in p) + ")"


@dataclass(frozen=True)
class Case:
    """One case to plan and track, valid by construction.

    Raises (when built):
        WorkspaceError, InvalidParameterError: for a scenario whose points are not in the
            workspace or too close (every other setting is checked by its own dataclass).
    """

    scenario: Scenario = field(default_factory=preset)
    """Robot, start, goal, ε and grid."""
    pid: PID = field(default_factory=PID)
    """PID gains."""
    smc: SlidingMode = field(default_factory=SlidingMode)
    """Sliding-mode gains."""
    plant: PlantParams = field(default_factory=PlantParams)
    """How the simulated robot differs from the model."""
    sim: SimSettings = field(default_factory=SimSettings)
    """Control rate, settle time, substeps, saturation tolerance."""

    def __post_init__(self) -> None:
        validate_scenario(self.scenario)

    @property
    def controllers(self) -> tuple[Controller, Controller]:
        """Both tracking controllers, in Table 2's order."""
        return (self.pid, self.smc)

    def replace(self, **changes: object) -> Case:
        """A copy with some parts changed (and checked)."""
        return replace(self, **changes)  # type: ignore[arg-type]


REFERENCE_MASS = 2.0
"""The mass the default gains and disturbance were made for: the paper's camera [kg]."""


def scaled_to_mass(mass: float) -> tuple[PID, SlidingMode, PlantParams, SimSettings]:
    """The default gains, disturbance and saturation tolerance, scaled to another payload.

    Every default is a force or a force per unit of error made for the 2 kg camera; scaled by
    m / 2 kg they give the same closed loop (the PID's three poles stay at −40 rad/s, the
    sliding mode's error bound φ/Λ stays 1 mm) against the same accelerations of wind and
    gust. For the 2 kg camera they are the defaults themselves, bit for bit.
    """
    pid, smc, plant, sim = PID(), SlidingMode(), PlantParams(), SimSettings()
    f = mass / REFERENCE_MASS
    if f == 1.0:
        return pid, smc, plant, sim
    return (
        replace(pid, kp=pid.kp * f, ki=pid.ki * f, kd=pid.kd * f, i_limit=pid.i_limit * f),
        replace(smc, k=smc.k * f),
        replace(
            plant,
            wind=tuple(f * w for w in plant.wind),
            gust=tuple(f * g for g in plant.gust),
        ),
        replace(sim, saturation_tol=sim.saturation_tol * f),
    )


def case_for(scenario: Scenario) -> Case:
    """The case of a scenario with the defaults scaled to its payload
    (:func:`scaled_to_mass`): what a preset's tracking should use."""
    pid, smc, plant, sim = scaled_to_mass(scenario.robot.mass)
    return Case(scenario, pid, smc, plant, sim)


__all__ = [
    "MIN_SEPARATION",
    "REFERENCE_MASS",
    "Case",
    "case_for",
    "scaled_to_mass",
    "shot_point_param",
    "validate_scenario",
    "validate_shot",
]
