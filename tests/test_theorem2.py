"""Theorem 2 tools: the cycloid fit (2.26) and the distance to the brachistochrone."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar
from scipy.spatial import cKDTree

from samen_viz.checks.theorem2 import (
    compare_with_brachistochrone,
    cycloid_distance,
    distance_to_polyline,
    fit_cycloid,
    plane_coordinates,
)
from samen_viz.config import preset
from samen_viz.planning import LinePath, solve_cycloid
from samen_viz.study.case import Case
from samen_viz.study.plan import plan_case

START, GOAL = np.array([5.0, 6.0, -0.05]), np.array([5.2, 5.8, -0.55])


def test_fit_recovers_the_brachistochrone() -> None:
    """Points on the brachistochrone fit to its own r with zero offset and residual."""
    cyc = solve_cycloid(START, GOAL)
    pts = cyc.path.evaluate(np.linspace(0.0, cyc.path.length, 61)).p
    fit = fit_cycloid(pts, START, GOAL, r0=2.0)  # start far from the answer
    assert fit.r == pytest.approx(cyc.r, rel=1e-9)
    assert abs(fit.offset) < 1e-9 and fit.max < 1e-8


def test_fit_recovers_a_shifted_cycloid() -> None:
    """A cycloid of (2.26) with r = 0.7 m, a = 0.05 m is recovered from its points."""
    r, a = 0.7, 0.05
    th = np.linspace(0.3, 2.5, 40)
    xi, eta = r * (th - np.sin(th)) + a, r * (1 - np.cos(th))
    e_h = np.array([1.0, 0.0, 0.0])
    pts = START + xi[:, None] * e_h - eta[:, None] * np.array([0, 0, 1.0])
    fit = fit_cycloid(pts, START, START + np.array([1.0, 0.0, -1.0]), r0=0.5)
    assert fit.r == pytest.approx(r, rel=1e-8) and fit.offset == pytest.approx(a, abs=1e-8)
    assert fit.rms < 1e-9


def test_out_of_plane_motion_counts_as_residual() -> None:
    """A 3 cm sideways offset of every point shows up as 3 cm of distance."""
    cyc = solve_cycloid(START, GOAL)
    pts = cyc.path.evaluate(np.linspace(0.0, cyc.path.length, 30)).p
    e_n = np.array([0.2, 0.2, 0.0]) / math.hypot(0.2, 0.2)  # ⟂ to the plane's horizontal
    shifted = pts + 0.03 * e_n
    assert np.allclose(plane_coordinates(shifted, START, GOAL)[:, 2] ** 2, 0.03**2)
    fit = fit_cycloid(shifted, START, GOAL, r0=cyc.r)
    assert fit.rms == pytest.approx(0.03, rel=1e-6)


def test_distance_to_a_polyline_circle() -> None:
    """Distance to a finely sampled unit circle is |‖p‖ − 1| for points in its plane."""
    ang = np.linspace(0, 2 * np.pi, 20001)
    circle = np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], axis=1)
    pts = np.array([[0.5, 0.0, 0.0], [2.0, 1.0, 0.0], [0.1, -0.3, 0.0]])
    expected = np.abs(np.linalg.norm(pts, axis=1) - 1.0)
    np.testing.assert_allclose(distance_to_polyline(pts, circle), expected, atol=1e-7)


def test_comparison_verdicts() -> None:
    """The brachistochrone is one; the straight line is not, and its distance is positive."""
    cyc = solve_cycloid(START, GOAL)
    own = cyc.path.evaluate(np.linspace(0.0, cyc.path.length, 200)).p
    same = compare_with_brachistochrone(own, cyc, START, GOAL)
    assert same.is_brachistochrone and same.max_distance < 1e-6
    line = LinePath(tuple(START), tuple(GOAL)).evaluate(np.linspace(0, 0.5745, 200)).p
    other = compare_with_brachistochrone(line, cyc, START, GOAL)
    assert not other.is_brachistochrone and other.max_distance > other.tolerance
    assert other.tolerance == pytest.approx(0.01 * np.linalg.norm(GOAL - START))


def test_without_a_brachistochrone_there_is_no_verdict() -> None:
    """A goal above the start: the comparison is unavailable and says why."""
    up = START + np.array([0.0, 0.5, 0.03])
    cyc = solve_cycloid(START, up)
    res = compare_with_brachistochrone(np.array([START, up]), cyc, START, up)
    assert not res.ok and not res.is_brachistochrone and "above" in res.reason


def test_paper_preset_distance_agrees_with_exact_projection(paper_plan) -> None:
    """The Figure 4 distances (dense polyline) equal a per-point minimization over θ on the
    analytic cycloid, and the paper preset's optimal path is far from the brachistochrone:
    Theorem 2 does not hold for this robot."""
    plan = paper_plan
    cmp, cyc = plan.theorem2.comparison, plan.cycloid
    pts = plan.optimal.trajectory.sample(cmp.t[::50]).p
    exact = []
    for q in pts:

        def dist2(th: float, q=q) -> float:
            return float(np.sum((cyc.path.point([th])[0] - q) ** 2))

        res = minimize_scalar(
            dist2, bounds=(0.0, cyc.theta_end), method="bounded", options={"xatol": 1e-12}
        )
        exact.append(math.sqrt(min(res.fun, dist2(0.0), dist2(cyc.theta_end))))
    np.testing.assert_allclose(cmp.distance[::50], exact, atol=1e-6)
    assert cmp.max_distance > 5 * cmp.tolerance and not cmp.is_brachistochrone


def test_a_path_rising_above_its_start_fits_badly_or_not_at_all() -> None:
    """(2.26) only descends from its cusp: a path that climbs 0.4 m gets no fit (with the
    reason) or one that misses it by decimetres — never a confident cycloid."""
    th = np.linspace(0.0, 1.0, 50)
    pts = START + np.stack([th, np.zeros_like(th), 0.4 * np.sin(np.pi * th)], axis=1)
    fit = fit_cycloid(pts, START, pts[-1])
    assert (not fit.ok and fit.reason) or fit.rms > 0.1


def test_cycloid_distance_is_the_true_distance_to_the_arch() -> None:
    """Against brute force on two million points of the arch: points off the curve, beside
    the cusp, beyond its far end and out of the plane."""
    r, a = 0.5, 0.03
    th = np.linspace(0.0, 2 * np.pi, 2_000_001)
    arch = np.stack([r * (th - np.sin(th)) + a, r * (1 - np.cos(th))], axis=1)
    rng = np.random.default_rng(3)
    q = np.column_stack(
        [rng.uniform(-0.2, 3.5, 300), rng.uniform(-0.1, 1.2, 300), rng.uniform(-0.05, 0.05, 300)]
    )
    e_h = np.array([1.0, 0.0, 0.0])
    pts = START + q[:, :1] * e_h - q[:, 1:2] * np.array([0, 0, 1.0]) + q[:, 2:] * [0, 1.0, 0]
    got = cycloid_distance(pts, START, START + np.array([1.0, 0.0, -1.0]), r, a)
    d_plane = cKDTree(arch).query(q[:, :2])[0]
    np.testing.assert_allclose(got, np.hypot(d_plane, q[:, 2]), atol=2e-6)
    assert np.all(got <= np.hypot(d_plane, q[:, 2]) + 1e-12)  # never above a curve point


def test_paper_preset_fit_reports_the_true_distances_of_the_exported_samples() -> None:
    """The reported RMS and max are those of the exported 1 ms samples from the fitted arch,
    recomputed by brute force (the fit's own residuals were 0.02 mm off before)."""
    sc = preset("paper")
    plan = plan_case(Case(sc))
    fit = plan.theorem2.fit
    th = np.linspace(0.0, 2 * np.pi, 2_000_001)
    arch = np.stack([fit.r * (th - np.sin(th)) + fit.offset, fit.r * (1 - np.cos(th))], axis=1)
    q = plane_coordinates(plan.optimal.trajectory.p, sc.start, sc.goal)
    d = np.hypot(cKDTree(arch).query(q[:, :2])[0], q[:, 2])
    assert fit.rms == pytest.approx(np.sqrt(np.mean(d**2)), rel=1e-6)
    assert fit.max == pytest.approx(d.max(), rel=1e-6)


@pytest.mark.parametrize("name", ["paper", "lab", "traverse"])
def test_the_fit_is_as_good_as_a_derivative_free_minimiser_of_the_true_distances(name) -> None:
    """Nelder–Mead, started at the fitted (r, a) on the sum of squared true distances
    (``cycloid_distance``, out-of-plane offset included), finds no point better by 1e-9
    relative: the fit's analytic Jacobian ends at the least-squares minimum (the old
    finite-difference fit stopped 2e-8 above it on the paper preset, r off by 2.4e-5)."""
    from scipy.optimize import minimize

    sc = preset(name)
    plan = plan_case(Case(sc))
    fit, pts = plan.theorem2.fit, plan.optimal.trajectory.p

    def total(x) -> float:
        d = cycloid_distance(pts, sc.start, sc.goal, math.exp(x[0]), x[1])
        return float(np.sum(d**2))

    x0 = np.array([math.log(fit.r), fit.offset])
    best = minimize(
        total, x0, method="Nelder-Mead", options={"xatol": 1e-12, "fatol": 1e-16, "maxiter": 4000}
    )
    assert total(x0) <= best.fun * (1.0 + 1e-9)


def test_a_goal_above_the_start_has_no_fit_and_says_why() -> None:
    """(2.26) descends from the start: for a goal 3 cm up there is no fit, and the reason
    gives the rise (the first release printed r = 0.0000 m)."""
    up = START + np.array([0.0, 0.5, 0.03])
    pts = START + np.linspace(0, 1, 20)[:, None] * (up - START)
    fit = fit_cycloid(pts, START, up)
    assert not fit.ok and "0.03 m above" in fit.reason


def test_too_few_points_have_no_fit() -> None:
    """Two points cannot determine r, a and a θ per point."""
    fit = fit_cycloid(np.array([START, GOAL]), START, GOAL)
    assert not fit.ok and "too few" in fit.reason
