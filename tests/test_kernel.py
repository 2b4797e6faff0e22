"""The compiled closed-loop step: its plant against scipy, its tension distribution against
the NumPy one."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from samen_viz.config import preset
from samen_viz.control import PID
from samen_viz.robot import acceleration, wrench_matrix
from samen_viz.sim import PlantParams, Run, simulate
from samen_viz.sim.kernel import symbolic_distribution
from samen_viz.tension import distribute_tensions
from samen_viz.trajectory import Trajectory

SC = preset("paper")
ROBOT = SC.robot
P_GOAL = np.array(SC.goal)


@pytest.fixture(scope="module")
def refs(paper_trajectories) -> dict[str, Trajectory]:
    return paper_trajectories


def test_kernel_matches_scipy_integration(refs) -> None:
    """Re-integrating the plant with the recorded tensions (solve_ivp, tight tolerances)
    reproduces the compiled RK4 states."""
    plant = PlantParams()
    (res,) = simulate(ROBOT, [Run("linear", refs["linear"], PID())], plant)
    m_true = ROBOT.mass * (1 + plant.mass_error)
    dt = res.t[1] - res.t[0]
    x = np.concatenate([res.p[0], res.v[0]])
    worst = 0.0
    for k in range(len(res.t) - 1):
        T = res.tensions[k]

        def rhs(t, y, T=T):
            f_d = plant.disturbance(np.array([t]))[0]
            return np.concatenate([y[3:], acceleration(ROBOT, y[:3], T, f_d, mass=m_true)])

        x = solve_ivp(rhs, (res.t[k], res.t[k] + dt), x, rtol=1e-11, atol=1e-13).y[:, -1]
        worst = max(worst, float(np.abs(x[:3] - res.p[k + 1]).max()))
        x = np.concatenate([res.p[k + 1], res.v[k + 1]])  # compare step by step
    assert worst < 1e-9


def test_symbolic_distribution_matches_numpy() -> None:
    """The CasADi tension distribution equals the NumPy one, feasible or not."""
    import casadi as ca

    cols = [ca.SX.sym(f"u{i}", 3) for i in range(4)]
    f = ca.SX.sym("f", 3)
    T, sat, short = symbolic_distribution(cols, f, ROBOT.tension_min, ROBOT.tension_max)
    fn = ca.Function("dist", [*cols, f], [T, sat, short])
    rng = np.random.default_rng(3)
    for _ in range(200):
        p = rng.uniform([0.3, 0.3, -2.9], [9.7, 11.7, -0.02])
        W = wrench_matrix(ROBOT, p)
        force = rng.normal(size=3) * rng.choice([20.0, 500.0, 5000.0])
        ref = distribute_tensions(W, force, ROBOT.tension_min, ROBOT.tension_max)
        T_sym, sat_sym, short_sym = fn(*[W[:, i] for i in range(4)], force)
        assert bool(float(sat_sym)) == (not bool(ref.feasible))
        got = np.linalg.norm(W @ np.asarray(T_sym).ravel() - force)
        assert got == pytest.approx(float(ref.force_error), abs=1e-7)
        assert float(short_sym) == pytest.approx(got, abs=1e-9)
        if ref.feasible:
            np.testing.assert_allclose(np.asarray(T_sym).ravel(), ref.tensions, atol=1e-7)
