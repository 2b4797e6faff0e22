"""A case: everything one computation of samen_viz needs — the scenario, the two controllers,
the plant and the simulation's clocks — checked once, when it is built.

The command line, the app, the report and the benchmark all build a :class:`Case` from what
the user gave and hand it to the planners and the simulation; nothing downstream checks again.
Every part checks its own values when constructed (the dataclasses); the case adds what needs
the robot: both points inside its workspace, and far enough apart.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from samen_viz.config import Scenario, preset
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
    """Check the start and goal of ``scenario``; return it unchanged if both are valid.

    Raises:
        InvalidParameterError: for a robot that can hang its camera nowhere in its frame.
        WorkspaceError: for a start or goal outside the workspace.
        InvalidParameterError: for endpoints closer than ``MIN_SEPARATION``.
    """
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
    "validate_scenario",
]
