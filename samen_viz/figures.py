"""The paper's Figure 3 and Figure 4 as data, built once: the report draws them with
matplotlib, the app's panel with uPlot; neither builds a series of its own.

- **Figure 3**: the paths in the vertical plane through start and goal — for each path its
  horizontal distance towards the goal ξ and its height relative to the start −η
  (:func:`~samen_viz.checks.theorem2.plane_coordinates`) at each sample, with the time.
- **Figure 4**: the distance between the optimal path and the brachistochrone over the
  optimal trajectory's time, with the verdict's tolerance.

Everything is SI (metres, seconds); a renderer scales for its reader (mm). No plotting
library is imported here.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from samen_viz.checks.theorem2 import BrachistochroneComparison, plane_coordinates
from samen_viz.config import PATH_NAMES
from samen_viz.outcome import Code, Outcome
from samen_viz.trajectory import Trajectory

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PlanePath:
    """One path in the vertical plane through start and goal."""

    name: str
    """One of :data:`~samen_viz.config.PATH_NAMES`."""
    t_s: FloatArray
    """Time of each sample [s]. Shape (K,)."""
    along_m: FloatArray
    """Horizontal distance from the start towards the goal, ξ [m]. Shape (K,)."""
    height_m: FloatArray
    """Height relative to the start, −η (negative below it) [m]. Shape (K,)."""


@dataclass(frozen=True)
class ChordGrid:
    """Every path's height over one common grid along the chord (a chart's shared x)."""

    along_m: FloatArray
    """The grid, from 0 to the farthest any path goes towards the goal [m]. Shape (n,)."""
    height_m: dict[str, FloatArray]
    """Each path's height over the grid [m] (a path that turns back is taken as it first
    goes). Shape (n,) each."""


@dataclass(frozen=True)
class Figure3:
    """The paths in the vertical plane through start and goal (the paper's Figure 3)."""

    paths: dict[str, PlanePath]
    """The paths that have a trajectory, in :data:`PATH_NAMES` order."""
    goal_m: tuple[float, float]
    """The goal in the plane: (ξ, height) [m]; the start is (0, 0)."""

    def on_chord_grid(self, points: int) -> ChordGrid:
        """Every path's height resampled on ``points`` samples along the chord."""
        reach = max((float(np.max(p.along_m)) for p in self.paths.values()), default=1.0)
        grid = np.linspace(0.0, reach, points)
        heights = {
            name: np.interp(grid, np.maximum.accumulate(p.along_m), p.height_m)
            for name, p in self.paths.items()
        }
        return ChordGrid(grid, heights)


def figure3(
    trajectories: Mapping[str, Trajectory | None], start: ArrayLike, goal: ArrayLike
) -> Figure3:
    """Figure 3's series from the paths' trajectories (a plan's or a snapshot's)."""
    paths = {}
    for name in PATH_NAMES:
        traj = trajectories.get(name)
        if traj is None:
            continue
        q = plane_coordinates(traj.p, start, goal)
        paths[name] = PlanePath(name, np.asarray(traj.t, dtype=float), q[:, 0], -q[:, 1])
    g = plane_coordinates(np.asarray(goal, dtype=float)[None, :], start, goal)[0]
    return Figure3(paths, (float(g[0]), float(-g[1])))


@dataclass(frozen=True)
class Figure4(Outcome):
    """The distance between the optimal path and the brachistochrone (the paper's Figure 4),
    or why there is none (``ok``)."""

    code: Code
    """``Code.OK``; the comparison's code when there is no brachistochrone; ``NOT_APPLICABLE``
    without an optimal plan."""
    reason: str | None
    """Why not, in words; None when ok."""
    t_s: FloatArray
    """Time along the optimal trajectory [s]. Shape (K,); empty when not ok."""
    distance_m: FloatArray
    """Distance of the optimal path from the brachistochrone at each time [m]. Shape (K,)."""
    tolerance_m: float
    """Theorem 2's tolerance, 1 % of the start–goal distance [m] (nan without a plan)."""


def figure4(comparison: BrachistochroneComparison | None) -> Figure4:
    """Figure 4's series from Theorem 2's comparison (``plan.theorem2.comparison``)."""
    empty = np.zeros(0)
    if comparison is None:
        return Figure4(Code.NOT_APPLICABLE, "no optimal plan", empty, empty, float("nan"))
    if not comparison.ok:
        return Figure4(comparison.code, comparison.reason, empty, empty, comparison.tolerance)
    return Figure4(
        Code.OK,
        None,
        np.asarray(comparison.t, dtype=float),
        np.asarray(comparison.distance, dtype=float),
        float(comparison.tolerance),
    )


__all__ = ["ChordGrid", "Figure3", "Figure4", "PlanePath", "figure3", "figure4"]
