"""The straight line's bead time."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from samen_viz.config import GRAVITY
from samen_viz.planning.linear import line_bead_time


def test_bead_time_matches_integrating_the_slide() -> None:
    """√(2L²/(g Δh)) equals the time a bead takes sliding down the line under gravity."""
    start, goal = np.array([5.0, 6.0, -0.05]), np.array([5.2, 5.8, -0.55])
    L = np.linalg.norm(goal - start)
    along = GRAVITY * (start[2] - goal[2]) / L  # gravity's component along the line

    def arrive(_t: float, x: np.ndarray) -> float:
        return x[0] - L

    arrive.terminal = True
    sol = solve_ivp(lambda _t, x: [x[1], along], (0, 5), [0.0, 0.0], events=arrive, rtol=1e-12)
    assert line_bead_time(start, goal) == pytest.approx(sol.t_events[0][0], rel=1e-9)


def test_vertical_line_is_free_fall() -> None:
    """Straight down, the bead falls freely: √(2h/g)."""
    assert line_bead_time((1, 1, -1), (1, 1, -2)) == pytest.approx(math.sqrt(2 / GRAVITY))


@pytest.mark.parametrize("goal", [(6.0, 6.0, -0.05), (6.0, 6.0, -0.01)])
def test_no_bead_time_when_the_goal_is_not_lower(goal: tuple) -> None:
    """A bead released at rest never reaches a goal at or above its height."""
    assert line_bead_time((5.0, 6.0, -0.05), goal) is None
