"""Robot-feasible timing (TOPP): optimality against two independent solutions, bounds, and
re-simulation of the timed paths with their own tensions."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from replay import replay
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from samen_viz.config import GRAVITY, RobotParams
from samen_viz.errors import InvalidParameterError
from samen_viz.planning import LinePath, retime, solve_cycloid
from samen_viz.planning.retime import path_grid
from samen_viz.robot import wrench_matrix

ROBOT = RobotParams()
START, GOAL = (5.0, 6.0, -0.05), (5.2, 5.8, -0.55)
CYCLOID = solve_cycloid(START, GOAL, ROBOT).path
LINE = LinePath(START, GOAL)


def _topp_with_ipopt(robot: RobotParams, path, n: int) -> float:
    """The same discretized problem, posed with the tensions as variables, solved by IPOPT.

    min Σ 2Δs_k/(√b_k + √b_{k+1})  s.t. on each interval k, at both ends j ∈ {k, k+1},
    m (p'_j a_k + p''_j b_j) − m g = W_j T_jk with T_min ≤ T_jk ≤ T_max;
    b_{k+1} = b_k + 2 Δs_k a_k,  0 ≤ b ≤ b_max,  b_0 = b_N = 0.
    """
    s = path_grid(path.length, n)
    ds = np.diff(s)
    ps = path.evaluate(s)
    W = wrench_matrix(robot, ps.p)
    opti = ca.Opti()
    b_inner = opti.variable(n - 1)
    b = ca.vertcat(0, b_inner, 0)
    a = opti.variable(n)
    T = opti.variable(4, n)  # at the start of each interval
    T_end = opti.variable(4, n)  # at its end
    opti.subject_to(b[1:] - b[:-1] == 2 * ds * a)
    b_max = robot.v_max**2 / np.max(ps.dp**2, axis=1)
    opti.subject_to(opti.bounded(0, b_inner, b_max[1:-1]))
    for tensions in (T, T_end):
        opti.subject_to(opti.bounded(robot.tension_min, ca.vec(tensions), robot.tension_max))
    for k in range(n):
        for j, tensions in ((k, T), (k + 1, T_end)):
            force = robot.mass * (ps.dp[j] * a[k] + ps.ddp[j] * b[j] - robot.gravity_world)
            opti.subject_to(force == ca.mtimes(W[j], tensions[:, k]))
    opti.minimize(ca.sum1(2 * ds / (ca.sqrt(b[:-1]) + ca.sqrt(b[1:]))))
    opti.set_initial(b_inner, 0.1 * np.sin(np.pi * s[1:-1] / path.length) ** 2 + 1e-3)
    opti.set_initial(T, 100.0)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": 1e-10})
    return float(opti.solve().value(opti.f))


@pytest.mark.parametrize("path", [CYCLOID, LINE], ids=["cycloid", "line"])
def test_reachability_optimum_matches_ipopt(path) -> None:
    """TOPP-RA's greedy answer (its first pass, piecewise constant s̈) is the global optimum
    of the convex program IPOPT solves."""
    res = retime(ROBOT, path, n_grid=100, refine=False)
    assert res.ok
    assert res.time == pytest.approx(_topp_with_ipopt(ROBOT, path, 100), rel=1e-6)


def _vertical_drop_reference(z0: float, z1: float, robot: RobotParams) -> float:
    """Bang-bang time of the drop below the frame's centre, from the phase plane.

    Below (5, 6) all four cables share u_z = −z/√(61 + z²); with equal tensions the sideways
    pulls cancel, so the fastest motion falls with every cable at T_min and brakes with every
    cable at T_max. ∫u_z dz = −√(61 + z²) gives both energy curves in closed form.
    """
    m, g, c = robot.mass, GRAVITY, 61.0
    k_lo, k_hi = 4 * robot.tension_min / m, 4 * robot.tension_max / m

    def fall(z: float) -> float:  # v²/2 after falling from z0 to z with T_min
        return g * (z0 - z) - k_lo * (math.sqrt(c + z * z) - math.sqrt(c + z0 * z0))

    def brake(z: float) -> float:  # v²/2 needed at z to stop at z1 with T_max
        return k_hi * (math.sqrt(c + z1 * z1) - math.sqrt(c + z * z)) - g * (z - z1)

    z_switch = brentq(lambda z: fall(z) - brake(z), z1, z0, xtol=1e-15)

    def phase_time(z_from: float, k: float, downward: bool) -> float:
        def rhs(_t: float, x: np.ndarray) -> list[float]:
            return [x[1], k * (-x[0]) / math.sqrt(c + x[0] ** 2) - g]

        event = lambda _t, x: x[0] - z_switch  # noqa: E731
        event.terminal = True
        sol = solve_ivp(rhs, (0, 10), [z_from, 0.0], events=event, rtol=1e-12, atol=1e-14)
        return float(sol.t_events[0][0])

    # time reversal maps the braking phase to a rise from the goal at rest
    return phase_time(z0, k_lo, True) + phase_time(z1, k_hi, False)


def test_vertical_drop_matches_bang_bang_and_respects_free_fall() -> None:
    """Timing a vertical drop reproduces the 1-D bang-bang optimum and never beats free fall."""
    z0, z1 = -0.05, -1.05
    res = retime(ROBOT, LinePath((5.0, 6.0, z0), (5.0, 6.0, z1)), n_grid=800)
    ref = _vertical_drop_reference(z0, z1, ROBOT)
    assert res.time == pytest.approx(ref, rel=2e-4)
    assert res.time > math.sqrt(2 * (z0 - z1) / GRAVITY)  # it must also stop
    assert np.all(res.trajectory.a[:, 2] >= -GRAVITY)  # cables only pull up


@pytest.mark.parametrize("path", [CYCLOID, LINE], ids=["cycloid", "line"])
def test_resimulated_with_own_tensions_reaches_goal_at_rest(path) -> None:
    """Open-loop integration with the plan's own tensions follows it and stops at the goal."""
    traj = retime(ROBOT, path).trajectory
    p, v = replay(ROBOT, traj)
    assert np.max(np.linalg.norm(p - traj.p, axis=1)) < 1e-4
    assert np.linalg.norm(p[-1] - np.array(GOAL)) < 1e-4
    assert np.linalg.norm(v[-1]) < 1e-3
    assert np.all(traj.tensions >= ROBOT.tension_min)
    assert np.all(traj.tensions <= ROBOT.tension_max)
    assert np.all(np.abs(traj.v) <= ROBOT.v_max * (1 + 1e-9))


def test_trajectory_is_on_a_1ms_grid_ending_at_rest_at_the_goal() -> None:
    """Samples every millisecond, the last one at t_f, at the goal with zero velocity."""
    res = retime(ROBOT, CYCLOID)
    t = res.trajectory.t
    assert t[0] == 0.0 and t[-1] == res.time
    np.testing.assert_allclose(np.diff(t[:-1]), 1e-3, rtol=1e-9)
    assert 0 < t[-1] - t[-2] <= 1e-3 + 1e-12
    np.testing.assert_allclose(res.trajectory.p[-1], GOAL, atol=1e-12)
    np.testing.assert_allclose(res.trajectory.v[[0, -1]], 0.0, atol=1e-12)


def test_velocity_bound_binds_on_a_long_move() -> None:
    """An 8 m sideways move reaches the 5 m/s axis bound and never exceeds it."""
    res = retime(ROBOT, LinePath((1.0, 6.0, -1.5), (9.0, 6.0, -1.5)))
    vmax = np.abs(res.trajectory.v).max()
    assert vmax <= ROBOT.v_max * (1 + 1e-9)
    assert vmax == pytest.approx(ROBOT.v_max, rel=1e-6)


@pytest.mark.parametrize("path", [CYCLOID, LINE], ids=["cycloid", "line"])
def test_grid_refinement_converges_from_above_at_first_order(path) -> None:
    """The first pass's times (piecewise constant s̈) fall as the grid is refined, halving
    their gap each time (first order), and the default grid is within 0.05 % of the
    Richardson-extrapolated limit."""
    t = [retime(ROBOT, path, n_grid=n, refine=False).time for n in (200, 400, 800)]
    assert t[0] > t[1] > t[2]
    ratio = (t[0] - t[1]) / (t[1] - t[2])
    assert 1.6 < ratio < 2.4
    limit = 2 * t[2] - t[1]
    assert (t[1] - limit) / limit < 5e-4


def test_path_through_unholdable_point_is_unavailable() -> None:
    """A path rising to 5 mm below the anchors cannot be timed; the reason names the point."""
    res = retime(ROBOT, LinePath((5.0, 6.0, -0.3), (5.0, 6.0, -0.005)))
    assert not res.ok and res.code == "out_of_reach" and res.trajectory is None
    assert "cannot hang within its tensions [1, 2000] N" in res.reason


def test_bad_grid_is_a_typed_error() -> None:
    """Fewer than 10 intervals is rejected."""
    with pytest.raises(InvalidParameterError, match="n_grid must be at least 10, got 5"):
        retime(ROBOT, LINE, n_grid=5)


@pytest.mark.parametrize(
    "start, goal",
    [((5.84, 3.36, -0.49), (5.09, 6.12, -0.74)), ((6.88, 8.46, -0.59), (2.94, 7.39, -0.6))],
)
def test_every_sample_of_a_curved_path_keeps_the_speed_bound(start, goal) -> None:
    """On cycloids that reach 5 m/s (sampling the bound only at grid points let their 1 ms
    samples exceed it by up to 2e-6), every sample keeps |v_i| ≤ v_max to 1e-12 and the bound
    is reached."""
    res = retime(ROBOT, solve_cycloid(start, goal, ROBOT).path)
    vmax = np.abs(res.trajectory.v).max()
    assert vmax <= ROBOT.v_max * (1 + 1e-12)
    assert vmax == pytest.approx(ROBOT.v_max, rel=1e-3)


@pytest.fixture(scope="module")
def stadium_classic():
    from samen_viz.config import preset
    from samen_viz.study.plan import plan_classic

    sc = preset("stadium")
    return sc, plan_classic(sc)


@pytest.mark.parametrize("name", ["brachistochrone", "linear"])
def test_stadium_paths_resimulate_to_rest_at_the_goal(stadium_classic, name) -> None:
    """Towers of different heights: open-loop integration with a timed path's own tensions
    follows it and stops at the goal within the paper preset's tolerances, every sample
    within its bounds."""
    from samen_viz.robot import BOUND_TOL, bound_excess

    sc, classic = stadium_classic
    robot, traj = sc.robot, classic.paths[name].trajectory
    p, v = replay(robot, traj)
    assert np.max(np.linalg.norm(p - traj.p, axis=1)) < 1e-4
    assert np.linalg.norm(p[-1] - np.array(sc.goal)) < 1e-4
    assert np.linalg.norm(v[-1]) < 1e-3
    assert max(bound_excess(robot, traj).values()) <= BOUND_TOL


@pytest.mark.parametrize("which", ["linear", "brachistochrone"])
def test_the_passes_are_the_exact_projections_an_lp_finds(which) -> None:
    """Cross-check of the two sequential passes with scipy's LP, stage by stage, on the
    paper move (40 intervals): hi_k and lo_k are the greatest and least b of stage k's set
    {G_k [a, b] ≤ h_k, 0 ≤ b ≤ b_max,k, lo_{k+1} ≤ b + 2 Δs_k a ≤ hi_{k+1}} (the backward
    pass); a_k is the greatest a with G_k [a, b_k] ≤ h_k and b_k + 2 Δs_k a in
    [lo_{k+1}, hi_{k+1}] (the forward pass)."""
    from scipy.optimize import linprog

    from samen_viz.config import preset
    from samen_viz.planning.brachistochrone import solve_cycloid
    from samen_viz.planning.paths import LinePath
    from samen_viz.planning.reachability import backward_pass, forward_pass
    from samen_viz.planning.retime import interval_constraints, path_grid

    sc = preset("paper")
    path = (
        LinePath(sc.start, sc.goal)
        if which == "linear"
        else solve_cycloid(sc.start, sc.goal, sc.robot).path
    )
    s = path_grid(path.length, 40)
    ds = np.diff(s)
    G, h, b_max, _, _ = interval_constraints(sc.robot, path, s, np.zeros(3))
    lo, hi, failed = backward_pass(G, h, b_max, ds)
    assert failed == -1
    for k in range(len(ds)):
        A = np.vstack([G[k], [[2 * ds[k], 1.0], [-2 * ds[k], -1.0]]])
        ub = np.concatenate([h[k], [hi[k + 1], -lo[k + 1]]])
        bounds = [(None, None), (0.0, b_max[k] if np.isfinite(b_max[k]) else None)]
        top = linprog([0.0, -1.0], A_ub=A, b_ub=ub, bounds=bounds, method="highs")
        bottom = linprog([0.0, 1.0], A_ub=A, b_ub=ub, bounds=bounds, method="highs")
        assert top.status == 0 and bottom.status == 0, k
        assert hi[k] == pytest.approx(top.x[1], rel=1e-7, abs=1e-9), k
        assert lo[k] == pytest.approx(bottom.x[1], rel=1e-7, abs=1e-9), k
    b, acc = forward_pass(G, h, lo, hi, ds)
    for k in range(len(ds) - 1):  # the last interval is the stop at the goal
        A = np.vstack([G[k][:, :1], [[2 * ds[k]], [-2 * ds[k]]]])
        ub = np.concatenate([h[k] - G[k][:, 1] * b[k], [hi[k + 1] - b[k], -(lo[k + 1] - b[k])]])
        best = linprog([-1.0], A_ub=A, b_ub=ub, bounds=[(None, None)], method="highs")
        assert best.status == 0, k
        assert acc[k] == pytest.approx(best.x[0], rel=1e-6, abs=1e-8), k


LONG_AND_SHORT = [
    ((1.0, 1.0, -0.1), (4.0, 5.0, -2.9)),  # corner to the floor, 6.2 m of cycloid
    ((1.0, 6.0, -0.1), (7.0, 6.0, -2.5)),  # across the frame, 7.2 m
    ((5.84, 3.36, -0.49), (5.09, 6.12, -0.74)),  # shallow: θ_end near 2π, rides 5 m/s
    ((5.0, 6.0, -1.0), (5.05, 6.0, -1.1)),  # short, steep
]


def _fine_limit(path) -> float:
    """The fine-grid limit of the first pass: Richardson extrapolation of 3200 and 6400
    intervals (its error is first order, so this is within ~1e-6 of the limit)."""
    t3200, t6400 = (retime(ROBOT, path, n_grid=n, refine=False).time for n in (3200, 6400))
    return 2.0 * t6400 - t3200


@pytest.mark.parametrize("start, goal", LONG_AND_SHORT)
@pytest.mark.parametrize("kind", ["cycloid", "line"])
def test_default_grid_meets_the_fine_grid_limit(start, goal, kind) -> None:
    """At the default 400 intervals the time is within 1e-4 of the fine-grid limit, and not
    below it (the timing is feasible, and the limit is the optimum). The first pass alone
    misses it by up to 1.9e-3 on these cycloids."""
    path = solve_cycloid(start, goal, ROBOT).path if kind == "cycloid" else LinePath(start, goal)
    limit = _fine_limit(path)
    t = retime(ROBOT, path).time
    assert -1e-6 < (t - limit) / limit < 1e-4


@pytest.mark.parametrize("start, goal", LONG_AND_SHORT[:3])
def test_every_sample_of_a_long_cycloid_keeps_its_bounds(start, goal) -> None:
    """On long cycloids, timed with s̈ linear along each interval, every 1 ms sample keeps
    the speed bound to 1e-12 and the tension bounds (bound_excess within BOUND_TOL), the
    held tensions make the force the motion needs, and it ends at rest at the goal."""
    from samen_viz.robot import BOUND_TOL, bound_excess

    res = retime(ROBOT, solve_cycloid(start, goal, ROBOT).path)
    assert res.ok and np.any(res.acc_slope != 0.0)
    traj = res.trajectory
    assert np.abs(traj.v).max() <= ROBOT.v_max * (1 + 1e-12)
    assert max(bound_excess(ROBOT, traj).values()) <= BOUND_TOL
    assert res.max_force_error < 1e-6
    np.testing.assert_allclose(traj.p[-1], goal, atol=1e-12)
    p, v = replay(ROBOT, traj)
    assert np.linalg.norm(p[-1] - np.array(goal)) < 1e-3
    assert np.linalg.norm(v[-1]) < 1e-2


@pytest.mark.parametrize(
    "start, goal, kind",
    [
        ((5.0, 6.0, -0.05), (5.2, 5.8, -0.55), "cycloid"),  # the paper move
        ((1.0, 6.0, -1.5), (9.0, 6.0, -1.5), "line"),  # rides 5 m/s: the forward pass loops
        ((1.0, 1.0, -0.1), (4.0, 5.0, -2.9), "line"),  # lo leaves 0 near the goal
        ((1.0, 6.0, -0.1), (7.0, 6.0, -2.5), "cycloid"),
    ],
)
@pytest.mark.parametrize("refine", [False, True])
def test_the_scanned_passes_are_the_sequential_ones(monkeypatch, start, goal, kind, refine) -> None:
    """The recursions solved for all stages at once (cumulative sums and minima) give the
    sequential passes' lo, hi and b to 1e-12, with the scans turned off for the reference."""
    import samen_viz.planning.reachability as rt

    path = solve_cycloid(start, goal, ROBOT).path if kind == "cycloid" else LinePath(start, goal)
    scanned = []
    scan = rt._backward_scan

    def counted(*args, **kwargs):
        out = scan(*args, **kwargs)
        scanned.append(out is not None)
        return out

    monkeypatch.setattr(rt, "_backward_scan", counted)
    fast = retime(ROBOT, path, refine=refine)
    assert any(scanned)  # the backward pass was scanned at least once
    monkeypatch.setattr(rt, "_backward_scan", lambda *args, **kwargs: None)
    monkeypatch.setattr(rt, "_forward_scan", lambda *args, **kwargs: None)
    slow = retime(ROBOT, path, refine=refine)
    assert fast.ok and slow.ok
    np.testing.assert_allclose(fast.b, slow.b, rtol=1e-12, atol=1e-12 * slow.b.max())
    assert fast.time == pytest.approx(slow.time, rel=1e-12)
