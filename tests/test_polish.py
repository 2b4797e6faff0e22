"""The optimal plan's exported 1 ms motion is what held tensions within their bounds produce.

Two checks independent of the polish's own rule (Simpson's, per 1 ms interval):

* the refit: for each exported 1 ms interval, the tensions that make its velocity change,
  W̄ T = m (Δv/Δt − g) with W̄ the mean wrench matrix along the interval (Simpson's rule on the
  cubic Hermite curve of the samples), T = T_p + s n along W̄'s null vector, and the least
  excess over [T_min, T_max] over s, found exactly (it is the minimum of a convex piecewise
  linear function: at a crossing of two of its eight lines);
* the replay: the exported held tension integrated by an adaptive 8th-order Runge–Kutta
  (DOP853) from each sample to the next, and the state it reaches compared with the next
  sample, as a force.

Before the polish, the paper preset's exported motion (the Hermite curve through the nodes)
asked up to 2 N beyond the bounds at ε = 0 and 2 mN at ε = 0.05.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from samen_viz.config import RobotParams, preset
from samen_viz.planning.optimal import nodes_to_trajectory, trajectory_cost
from samen_viz.planning.polish import polish
from samen_viz.robot import BOUND_TOL, acceleration, bound_excess
from samen_viz.study.case import Case
from samen_viz.study.plan import plan_case
from samen_viz.trajectory import Trajectory

FEASIBLE_N = 1e-6
"""How far beyond its bounds any 1 ms interval may ask the tensions to be [N]."""


def _units(robot: RobotParams, p: np.ndarray) -> np.ndarray:
    d = robot.anchors_world - p[..., None, :]
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def refit_excess(robot: RobotParams, traj: Trajectory) -> np.ndarray:
    """Per 1 ms interval, the least excess over the tension bounds of the held tensions that
    make its velocity change [N] (≤ 0: feasible with that much to spare)."""
    t, p, v = traj.t, traj.p, traj.v
    dt = np.diff(t)[:, None]
    p_mid = 0.5 * (p[:-1] + p[1:]) + (v[:-1] - v[1:]) * dt / 8.0
    u = (_units(robot, p[:-1]) + 4.0 * _units(robot, p_mid) + _units(robot, p[1:])) / 6.0
    W = np.swapaxes(u, -1, -2)  # (K, 3, 4), columns the mean cable directions
    f = robot.mass * (np.diff(v, axis=0) / dt - robot.gravity_world)
    lo, hi = robot.tension_min, robot.tension_max
    out = np.empty(len(f))
    for k in range(len(f)):
        t_p = np.linalg.lstsq(W[k], f[k], rcond=None)[0]
        n = np.linalg.svd(W[k])[2][-1]
        a = np.concatenate([lo - t_p, t_p - hi])  # excess of each bound: a_j + b_j s
        b = np.concatenate([-n, n])
        best = np.inf
        for i in range(8):
            for j in range(i + 1, 8):
                if abs(b[i] - b[j]) > 1e-14:
                    s = (a[j] - a[i]) / (b[i] - b[j])
                    best = min(best, float(np.max(a + b * s)))
        out[k] = best
    return out


def replay_miss(robot: RobotParams, traj: Trajectory) -> tuple[float, float]:
    """Largest miss between each sample and where its held tension takes the previous one:
    in velocity as a force, m |Δv|/Δt [N], and in position [m]. The integrator carries the
    displacement from the sample, not the position: its tolerance is relative to millimetres."""

    def rhs(_t: float, x: np.ndarray, T: np.ndarray, p0: np.ndarray) -> np.ndarray:
        return np.concatenate([x[3:], acceleration(robot, p0 + x[:3], T)])

    worst_f, worst_p = 0.0, 0.0
    for k in range(len(traj.t) - 1):
        dt = traj.t[k + 1] - traj.t[k]
        x0 = np.concatenate([np.zeros(3), traj.v[k]])
        args = (traj.tensions[k], traj.p[k])
        sol = solve_ivp(rhs, (0.0, dt), x0, args=args, method="DOP853", rtol=1e-13, atol=1e-16)
        x1 = sol.y[:, -1]
        x1[:3] = x1[:3] + traj.p[k]
        m = robot.mass
        worst_f = max(worst_f, m * float(np.max(np.abs(x1[3:] - traj.v[k + 1]))) / dt)
        worst_p = max(worst_p, float(np.max(np.abs(x1[:3] - traj.p[k + 1]))))
    return worst_f, worst_p


@pytest.fixture(scope="module", params=[0.0, 0.05], ids=["eps0", "eps0.05"])
def paper_plan(request: pytest.FixtureRequest):
    sc = preset().replace(eps=request.param)
    return sc, plan_case(Case(sc), theorem2=False).optimal


def test_every_interval_is_feasible_by_refit(paper_plan) -> None:
    sc, opt = paper_plan
    excess = refit_excess(sc.robot, opt.trajectory)
    assert excess.max() <= FEASIBLE_N, (
        f"{int(np.sum(excess > FEASIBLE_N))} of {len(excess)} intervals ask up to "
        f"{excess.max():.3g} N beyond the bounds"
    )
    assert max(bound_excess(sc.robot, opt.trajectory).values()) <= BOUND_TOL


def test_held_tensions_replay_the_motion(paper_plan) -> None:
    sc, opt = paper_plan
    force, position = replay_miss(sc.robot, opt.trajectory)
    assert force <= FEASIBLE_N
    assert position <= 1e-11  # Simpson's rule at 1 ms: under a picometre per interval


def test_the_hermite_curve_alone_is_not_feasible(paper_plan) -> None:
    """The refit catches what the polish fixes: the Hermite curve through the nodes."""
    sc, opt = paper_plan
    raw = nodes_to_trajectory(sc.robot, opt.node_t, opt.node_p, opt.node_v, opt.node_tensions)
    assert refit_excess(sc.robot, raw).max() > 1e-4


def test_polish_keeps_j_ends_and_grid(paper_plan) -> None:
    sc, opt = paper_plan
    rb = sc.robot
    raw = nodes_to_trajectory(rb, opt.node_t, opt.node_p, opt.node_v, opt.node_tensions)
    out = polish(rb, opt.node_t, opt.node_p, opt.node_v, opt.node_tensions, sc.eps)
    tr = out.trajectory
    j_raw = trajectory_cost(raw, sc.eps, rb.drum_radius)
    assert trajectory_cost(tr, sc.eps, rb.drum_radius) == pytest.approx(j_raw, rel=1e-11)
    assert opt.cost == pytest.approx(j_raw, rel=1e-11)
    assert len(tr.t) == len(raw.t)
    np.testing.assert_allclose(tr.t[:-1], raw.t[:-1], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(tr.p[0], sc.start_world)
    np.testing.assert_array_equal(tr.p[-1], sc.goal_world)
    np.testing.assert_array_equal(tr.v[[0, -1]], np.zeros((2, 3)))
    assert out.residual_N <= 1e-7
    # the motion stays the planner's: within 0.1 mm of its Hermite curve (the planner's
    # node states are right to O(h⁴); the 1 ms motion is right to O((1 ms)⁴))
    assert np.max(np.abs(tr.p - raw.p)) < 1e-4
    np.testing.assert_allclose(tr.p[1:-1:50], raw.p[1:-1:50], rtol=0, atol=1e-4)


def test_without_keeping_j_it_still_replays() -> None:
    sc = preset().replace(eps=0.1)
    opt = plan_case(Case(sc), theorem2=False).optimal
    out = polish(
        sc.robot, opt.node_t, opt.node_p, opt.node_v, opt.node_tensions, sc.eps, keep_cost=False
    )
    assert refit_excess(sc.robot, out.trajectory).max() <= FEASIBLE_N
    j = trajectory_cost(out.trajectory, sc.eps, sc.robot.drum_radius)
    assert j == pytest.approx(opt.cost, rel=1e-5)  # the nearest motion: J moves by ~3e-6
