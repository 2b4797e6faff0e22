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


def test_the_branch_gives_the_one_expression_tensions() -> None:
    """The kernel's switch (the nearest-force search only on infeasible samples) returns
    exactly the tensions of the one-expression distribution, which evaluates both branches,
    on feasible and infeasible requests alike."""
    import casadi as ca

    from samen_viz.sim.kernel import _build_step, feasible_tensions

    cols = [ca.SX.sym(f"u{i}", 3) for i in range(4)]
    f = ca.SX.sym("f", 3)
    t_ok, feasible = feasible_tensions(cols, f, ROBOT.tension_min, ROBOT.tension_max)
    T, sat, short = symbolic_distribution(cols, f, ROBOT.tension_min, ROBOT.tension_max)
    both = ca.Function("both", [*cols, f], [T, sat, short, t_ok, feasible])
    switch = _build_step(ROBOT, 1e-3, 2).find_function("distribute")
    rng = np.random.default_rng(5)
    seen = set()
    for _ in range(300):
        p = rng.uniform([0.3, 0.3, -2.9], [9.7, 11.7, -0.02])
        W = wrench_matrix(ROBOT, p)
        force = rng.normal(size=3) * rng.choice([20.0, 500.0, 5000.0])
        T_one, sat_one, _, t_ok_n, feas_n = both(*[W[:, i] for i in range(4)], force)
        T_branch = np.asarray(switch(feas_n, W, force, t_ok_n)).ravel()
        np.testing.assert_array_equal(T_branch, np.asarray(T_one).ravel())
        assert float(sat_one) == 1.0 - float(feas_n)
        seen.add(bool(float(feas_n)))
    assert seen == {True, False}


def test_mapped_chunks_equal_stepping_one_period_at_a_time(refs) -> None:
    """The compiled chunk, mapped over two runs and chained by its last states, gives run by
    run the states, tensions and shortfalls of the step function called one control period
    at a time in CasADi's virtual machine, across a chunk boundary."""
    from samen_viz.control import CONTROLLERS, SlidingMode
    from samen_viz.sim.kernel import CHUNK, _build_step, mapped_kernel
    from samen_viz.sim.run import reference_samples

    plant = PlantParams(noise_std=1e-4, seed=2)
    step = _build_step(ROBOT, 1e-3, 2)
    n_chunks, n = 2, 2
    k_all = n_chunks * CHUNK
    t = np.arange(k_all) * 1e-3
    ref = reference_samples(refs["brachistochrone"], t, 1e-3)
    rng = np.random.default_rng(0)
    noise = plant.noise_std * rng.standard_normal((n, k_all, 3))
    runs = [PID(), SlidingMode()]
    disturbance = [*plant.wind, *plant.gust, plant.gust_start, plant.gust_duration]
    par = np.array(
        [
            [list(CONTROLLERS).index(c.name), *c.gain_vector(), ROBOT.mass, 1.1 * ROBOT.mass]
            for c in runs
        ]
    )
    par = np.hstack([par, np.tile(disturbance, (n, 1))])
    x0 = np.concatenate([ref[0, :3], np.zeros(3)])
    fn = mapped_kernel(ROBOT, 1000.0, 2, n)
    x, z, parts = np.tile(x0, (n, 1)), np.zeros((n, 3)), []
    for c in range(n_chunks):  # two chunks, chained by their last states
        sl = slice(c * CHUNK, (c + 1) * CHUNK)
        x, z, *outs = fn(
            [
                x,
                z,
                np.tile(ref[sl], (n, 1)),
                noise[:, sl].reshape(-1, 3),
                np.tile(t[sl], n),
                np.repeat(par, CHUNK, axis=0),
            ],
        )
        parts.append([o.reshape(n, CHUNK, -1) for o in outs])
    xs, Ts, shorts = (np.concatenate([p[i] for p in parts], axis=1) for i in range(3))
    shorts = shorts[:, :, 0]
    np.testing.assert_array_equal(x, xs[:, -1])
    for j in range(n):
        x, z = x0, np.zeros(3)
        for k in range(k_all):
            x, z, T, short = (
                np.asarray(v).ravel() for v in step(x, z, ref[k], noise[j, k], t[k], par[j])
            )
            np.testing.assert_allclose(xs[j, k], x, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(Ts[j, k], T, rtol=1e-12, atol=1e-9)
            assert shorts[j, k] == pytest.approx(float(short[0]), abs=1e-9)
    assert shorts.max() > 0.1  # the brachistochrone saturates: both branches ran


def test_call_columns_refuses_wrong_inputs() -> None:
    """A wrong number of inputs, an input of the wrong size or a sparse output is a typed
    error naming the input and the size it needs (never a read or write past a buffer)."""
    import casadi as ca

    from samen_viz.errors import InvalidParameterError
    from samen_viz.sim.kernel import call_columns

    x = ca.SX.sym("x", 3, 2)
    fn = ca.Function("double", [x], [2 * x], ["x"], ["y"])
    (y,) = call_columns(fn, [np.arange(6.0)])
    np.testing.assert_array_equal(y, 2 * np.arange(6.0).reshape(2, 3))  # (cols, rows)
    with pytest.raises(InvalidParameterError, match="takes 1 inputs, got 2"):
        call_columns(fn, [np.zeros(6), np.zeros(6)])
    with pytest.raises(InvalidParameterError, match=r"input 'x' of double needs 6 values"):
        call_columns(fn, [np.zeros(5)])
    sparse = ca.Function("diag", [x], [ca.diag(x[:, 0])])
    with pytest.raises(InvalidParameterError, match="output 0 of diag is sparse"):
        call_columns(sparse, [np.zeros(6)])
