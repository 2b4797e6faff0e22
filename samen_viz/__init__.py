"""samen_viz: minimum-time motion of the Samen suspended cable robot.

The core (robot model, tension distribution, planning) is importable without the app; viser
is imported only by :mod:`samen_viz.app`.
"""

from __future__ import annotations

from samen_viz.config import GRAVITY, PRESETS, RobotParams, Scenario, preset
from samen_viz.errors import (
    InfeasibleError,
    InvalidParameterError,
    SamenVizError,
    ScenarioFileError,
    SolverError,
    WorkspaceError,
)
from samen_viz.outcome import Code
from samen_viz.params import Param
from samen_viz.tension import TensionSolution, distribute_tensions
from samen_viz.trajectory import Trajectory

__all__ = [
    "GRAVITY",
    "PRESETS",
    "Code",
    "InfeasibleError",
    "InvalidParameterError",
    "Param",
    "RobotParams",
    "SamenVizError",
    "Scenario",
    "ScenarioFileError",
    "SolverError",
    "TensionSolution",
    "Trajectory",
    "WorkspaceError",
    "distribute_tensions",
    "preset",
]

__version__ = "0.1.0"
