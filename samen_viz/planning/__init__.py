"""Planners: geometric paths, their bead times and their robot-feasible timing."""

from __future__ import annotations

from samen_viz.planning.brachistochrone import Cycloid, solve_cycloid
from samen_viz.planning.linear import line_bead_time
from samen_viz.planning.paths import CycloidPath, GeometricPath, LinePath, PathSamples
from samen_viz.planning.retime import RetimeResult, retime

__all__ = [
    "Cycloid",
    "CycloidPath",
    "GeometricPath",
    "LinePath",
    "PathSamples",
    "RetimeResult",
    "line_bead_time",
    "retime",
    "solve_cycloid",
]
