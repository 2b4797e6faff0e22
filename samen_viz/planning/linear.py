"""The straight line from start to goal and its bead time."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from samen_viz.config import GRAVITY


def line_bead_time(start: ArrayLike, goal: ArrayLike, g: float = GRAVITY) -> float | None:
    """Time of a bead released at rest sliding down the straight line, √(2L²/(g Δh)) [s].

    The bead accelerates uniformly at g Δh / L along the line of length L and drop Δh. None
    when the goal is not lower than the start (the bead never gets there).
    """
    a = np.asarray(start, dtype=float)
    b = np.asarray(goal, dtype=float)
    drop = float(a[2] - b[2])
    if drop <= 0.0:
        return None
    length = float(np.linalg.norm(b - a))
    return math.sqrt(2.0 * length**2 / (g * drop))
