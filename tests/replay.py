"""Open-loop replay of a trajectory's own tensions, shared by the planner tests."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from samen_viz.config import RobotParams
from samen_viz.robot import acceleration
from samen_viz.trajectory import Trajectory


def replay(robot: RobotParams, traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """Integrate (2.1) from the trajectory's first state with its tensions held over each
    sample interval (solve_ivp, tight tolerances). Returns positions and velocities at the
    sample times, shapes (N, 3)."""
    x = np.concatenate([traj.p[0], traj.v[0]])
    p_out, v_out = [x[:3]], [x[3:]]
    for k in range(len(traj.t) - 1):
        T = traj.tensions[k]
        sol = solve_ivp(
            lambda _t, y, T=T: np.concatenate([y[3:], acceleration(robot, y[:3], T)]),
            (traj.t[k], traj.t[k + 1]),
            x,
            rtol=1e-11,
            atol=1e-13,
        )
        x = sol.y[:, -1]
        p_out.append(x[:3])
        v_out.append(x[3:])
    return np.array(p_out), np.array(v_out)
