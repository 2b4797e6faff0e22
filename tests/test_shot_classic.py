"""A shot's classic paths (issue 21): the brachistochrone segment by segment and the
polyline, timed through the points — at rest at stops and at turning passes, at speed
through a pass on a straight run — every sample within the robot's bounds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from samen_viz.config import GRAVITY, preset
from samen_viz.outcome import Code
from samen_viz.planning.brachistochrone import solve_cycloid
from samen_viz.planning.linear import line_bead_time
from samen_viz.planning.paths import LinePath
from samen_viz.planning.retime import retime
from samen_viz.planning.shot_classic import (
    ShotPath,
    joins_at_speed,
    shot_brachistochrone,
    shot_linear,
)
from samen_viz.robot import BOUND_TOL, bound_excess
from samen_viz.study.case import Case
from samen_viz.study.plan import plan_case, plan_classic

ROBOT = preset().robot
DOWN = ((5.0, 6.0, -0.05), (5.3, 5.8, -0.4), (5.0, 5.5, -0.9), (4.6, 5.6, -1.3))
"""Three segments, each going down: every one has a cycloid."""
COLUMN = ((5.0, 6.0, -0.2), (5.0, 6.0, -0.8), (5.0, 6.0, -1.4))
"""A vertical line through a middle point."""
SLANT = ((3.0, 4.0, -0.5), (4.0, 5.0, -1.0), (5.0, 6.0, -1.5), (6.0, 7.0, -2.0))
"""A slanted straight line through two middle points."""


def _within_bounds(sp: ShotPath) -> None:
    assert sp.trajectory is not None
    excess = bound_excess(ROBOT, sp.trajectory)
    assert max(excess.values()) <= BOUND_TOL, excess
    t = sp.trajectory.t
    assert t[0] == 0.0 and t[-1] == sp.time and np.all(np.diff(t) > 0.0)
    assert np.all(np.diff(t) <= 1e-3 * (1.0 + 1e-9))


def test_the_brachistochrones_bead_times_are_each_segments_cycloid() -> None:
    """Each segment's bead time is solve_cycloid's, and the closed form T = θ_end √(r/g) of
    the cycloid from rest through that segment's two points, its θ_end solved here
    independently from (θ − sin θ)/(1 − cos θ) = d/h by bisection."""
    sp = shot_brachistochrone(ROBOT, DOWN, [False, True, False, False])
    assert sp.ok and len(sp.segments) == 3
    for seg, a, b in zip(sp.segments, DOWN[:-1], DOWN[1:], strict=True):
        cyc = solve_cycloid(a, b, ROBOT)
        assert seg.bead_time == cyc.bead_time and seg.cycloid == cyc
        d = math.hypot(b[0] - a[0], b[1] - a[1])
        h = a[2] - b[2]
        lo, hi = 1e-9, 2.0 * math.pi - 1e-9
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if (mid - math.sin(mid)) / (1.0 - math.cos(mid)) < d / h:
                lo = mid
            else:
                hi = mid
        theta = 0.5 * (lo + hi)
        r = h / (1.0 - math.cos(theta))
        assert seg.bead_time == pytest.approx(theta * math.sqrt(r / GRAVITY), rel=1e-12)
    assert sp.bead_time == pytest.approx(sum(s.bead_time for s in sp.segments), rel=1e-15)
    _within_bounds(sp)


def test_the_lines_bead_times_are_each_segments() -> None:
    """The polyline's bead time per segment is that segment's straight line's."""
    sp = shot_linear(ROBOT, DOWN, [False, False, True, False])
    for seg, a, b in zip(sp.segments, DOWN[:-1], DOWN[1:], strict=True):
        assert seg.bead_time == line_bead_time(a, b)


@pytest.mark.parametrize("name", ["brachistochrone", "linear"])
def test_a_shot_of_two_points_is_the_move_bit_for_bit(name: str) -> None:
    """Two points: one segment, one leg — the move's classic path, every number and every
    sample the same."""
    sc = preset()
    move = plan_classic(sc).paths[name]
    solve = shot_brachistochrone if name == "brachistochrone" else shot_linear
    sp = solve(ROBOT, [sc.start, sc.goal], [False, False])
    assert (sp.time, sp.effort, sp.bead_time) == (move.time, move.effort, move.bead_time)
    assert sp.max_force_error == move.max_force_error and sp.code == move.code
    assert sp.arrivals == (0.0, move.time) and sp.speeds == (0.0, 0.0)
    for key in ("t", "p", "v", "a", "tensions"):
        assert np.array_equal(getattr(sp.trajectory, key), getattr(move.trajectory, key))
    seg = sp.segments[0]
    assert (seg.time, seg.effort, seg.bead_time) == (move.time, move.effort, move.bead_time)
    eps, r_d = sc.eps, ROBOT.drum_radius
    assert sp.cost(eps, r_d) == seg.cost(eps, r_d) == move.time + eps**2 * r_d**2 * move.effort


def test_a_collinear_pass_is_carried_through_at_speed() -> None:
    """A pass on a straight run: one leg, faster than stopping there; the segments' times
    sum to the leg's, their efforts to its effort, and the pass is reached at speed."""
    through = shot_linear(ROBOT, COLUMN, [False, True, False])
    stopped = shot_linear(ROBOT, COLUMN, [False, False, False])
    assert len(through.legs) == 1 and len(stopped.legs) == 2
    leg = through.legs[0].timing
    assert through.time == leg.time and through.time < 0.8 * stopped.time
    times = [s.time for s in through.segments]
    assert sum(times) == pytest.approx(leg.time, rel=1e-14)
    assert through.arrivals == pytest.approx((0.0, times[0], leg.time), rel=1e-14)
    assert sum(s.effort for s in through.segments) == pytest.approx(leg.effort, rel=1e-12)
    assert through.speeds[1] > 1.0 and through.segments[0].end_speed == through.speeds[1]
    _within_bounds(through)
    _within_bounds(stopped)


def test_a_pass_is_reached_where_the_timed_motion_is_at_it() -> None:
    """The arrival at a pass found from the timing: the exported motion is at the pass then
    (to the sampling's accuracy) and moves at the speed reported; each segment's J_j is its
    time and its share of the effort, and J is their sum."""
    sp = shot_linear(ROBOT, SLANT, [False, True, True, False])
    assert sp.ok and len(sp.legs) == 1
    state = sp.trajectory.interpolate(np.array(sp.arrivals[1:3]))
    np.testing.assert_allclose(state.p, SLANT[1:3], atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(state.v, axis=1), sp.speeds[1:3], rtol=1e-4)
    eps, r_d = 0.05, ROBOT.drum_radius
    assert sp.cost(eps, r_d) == pytest.approx(sum(s.cost(eps, r_d) for s in sp.segments), rel=1e-12)
    _within_bounds(sp)


def test_a_turning_pass_is_timed_from_rest_to_rest() -> None:
    """Where the path turns at a pass the speed there can only be 0: the pass is timed as a
    stop, each segment rest to rest, the same times as each segment's own move."""
    passes = [False, True, True, False]
    for solve in (shot_brachistochrone, shot_linear):
        through = solve(ROBOT, DOWN, passes)
        stopped = solve(ROBOT, DOWN, [False] * 4)
        assert len(through.legs) == 3 and through.speeds == (0.0, 0.0, 0.0, 0.0)
        for seg, a, b, other in zip(
            through.segments, DOWN[:-1], DOWN[1:], stopped.segments, strict=True
        ):
            path = solve_cycloid(a, b, ROBOT).path if solve is shot_brachistochrone else None
            alone = retime(ROBOT, path or LinePath(a, b))
            assert seg.time == alone.time == other.time and seg.effort == alone.effort
        assert through.time == pytest.approx(sum(s.time for s in through.segments), rel=1e-14)
        assert through.arrivals[-1] == through.time
        _within_bounds(through)


def test_legs_meet_at_rest_on_one_time_axis() -> None:
    """The legs' trajectories one after another: each stop is a sample at its arrival, at
    rest, at the point; the samples within each leg are its own, shifted."""
    sp = shot_linear(ROBOT, DOWN, [False] * 4)
    tr = sp.trajectory
    for i, t in enumerate(sp.arrivals):
        (k,) = np.flatnonzero(tr.t == t)
        np.testing.assert_allclose(tr.p[k], DOWN[i], atol=1e-12)
        assert np.all(tr.v[k] == 0.0)
    leg = sp.legs[1].timing.trajectory
    k = int(np.flatnonzero(tr.t == sp.arrivals[1])[0])
    assert np.array_equal(tr.tensions[k : k + len(leg.t) - 1], leg.tensions[:-1])
    np.testing.assert_allclose(tr.t[k : k + len(leg.t) - 1], sp.arrivals[1] + leg.t[:-1])


def test_only_straight_runs_join_at_speed() -> None:
    """Two lines in one direction join; a turn, a reversal or a cycloid does not."""
    a, b, c = (5.0, 6.0, -0.2), (5.0, 6.0, -0.8), (5.0, 6.0, -1.4)
    assert joins_at_speed(LinePath(a, b), LinePath(b, c))
    assert not joins_at_speed(LinePath(a, b), LinePath(b, (5.0, 6.1, -1.4)))
    assert not joins_at_speed(LinePath(a, c), LinePath(c, b))  # back the way it came
    drop = solve_cycloid(a, b, ROBOT).path
    assert isinstance(drop, LinePath) and joins_at_speed(drop, solve_cycloid(b, c).path)
    assert not joins_at_speed(drop, solve_cycloid(b, (5.5, 6.0, -1.4)).path)


def test_vertical_drops_join_at_a_pass_on_the_brachistochrone() -> None:
    """Straight down through a pass: both cycloids degenerate to the vertical drop, which
    joins at speed, as on the polyline."""
    sp = shot_brachistochrone(ROBOT, COLUMN, [False, True, False])
    line = shot_linear(ROBOT, COLUMN, [False, True, False])
    assert len(sp.legs) == 1 and sp.time == pytest.approx(line.time, rel=1e-12)


def test_a_segment_that_goes_up_has_no_brachistochrone_and_says_which() -> None:
    """A segment going up: no cycloid (its code and reason), so no whole brachistochrone,
    and the reason names the segment; the other segments keep their times. The polyline
    still exists, that segment without a bead time."""
    pts = ((5.0, 6.0, -0.5), (5.3, 6.0, -1.0), (5.6, 6.0, -0.7), (5.9, 6.0, -1.2))
    sp = shot_brachistochrone(ROBOT, pts, [False, True, False, False])
    assert sp.code == Code.ABOVE_START and sp.trajectory is None and sp.time is None
    assert sp.reason.startswith(
        "segment 2 of 3 (point 2 → point 3) has no brachistochrone: the goal is 0.3 m above"
    )
    first, up, last = sp.segments
    assert up.code == Code.ABOVE_START and up.bead_time is None and up.time is None
    assert first.ok and last.ok and first.time > 0 and last.time > 0
    line = shot_linear(ROBOT, pts, [False, True, False, False])
    assert line.ok and line.segments[1].bead_time is None and line.bead_time is None
    _within_bounds(line)


def test_a_shot_plans_its_classic_paths_and_its_optimal_phases() -> None:
    """plan_case of a shot: its classic paths (PathResults of the whole, J at the case's ε,
    the sum of the segments'), then the optimal shot seeded by them: never above the best
    of them, its phases' J summing to its own, one Theorem 2 check per segment."""
    from samen_viz.planning.shot import ShotPlan

    sc = preset().with_points(DOWN, [False, True, False, False])
    case = Case(sc)
    plan = plan_case(case, optimal=False)
    assert list(plan.paths) == ["brachistochrone", "linear"] and plan.optimal is None
    for path in plan.paths.values():
        sp = path.shot
        assert path.ok and path.time == sp.time and path.trajectory is sp.trajectory
        assert path.cost == sp.cost(sc.eps, ROBOT.drum_radius)
        assert path.cost == pytest.approx(
            sum(s.cost(sc.eps, ROBOT.drum_radius) for s in sp.segments), rel=1e-12
        )
    whole = plan_case(case)
    opt = whole.optimal
    assert isinstance(opt, ShotPlan) and list(whole.paths) == ["optimal", *plan.paths]
    assert opt.cost <= min(p.cost for p in plan.paths.values())
    assert sum(opt.phase_costs) == pytest.approx(opt.cost, rel=1e-9)
    assert len(whole.segment_checks) == len(DOWN) - 1
    out = whole.to_dict(case)
    assert out["scenario"]["move"]["points"] == [list(p) for p in DOWN]
    assert out["scenario"]["move"]["passes"] == [False, True, False, False]
    rows = out["paths"]["linear"]["segments"]
    assert [r["from_point"] for r in rows] == [0, 1, 2] and rows[0]["robot_time_s"] > 0
    assert out["paths"]["brachistochrone"]["arrivals_s"][-1] == plan.paths["brachistochrone"].time
    assert out["optimal"]["phase_times_s"] == list(opt.phase_times)
    assert out["optimal"]["speeds_mps"][1] > 0.0  # through the pass at speed
    assert len(out["segment_fits"]) == len(DOWN) - 1


def test_a_straight_run_that_cannot_be_timed_names_its_segments() -> None:
    """A run joined at a pass is timed as one: when it cannot be, the reason names all its
    segments; split at a stop, the first segment alone."""
    pts = ((0.2, 5.0, -2.5), (0.2, 2.0, -2.5), (0.2, 0.5, -2.5))  # along a wall, out of reach
    run = shot_linear(ROBOT, pts, [False, True, False])
    assert run.code == Code.OUT_OF_REACH and run.reason.startswith(
        "segments 1–2 of 2 (point 1 → point 3, one straight run through its passes) cannot "
        "be timed: the path passes through (0.2, 5, -2.5) m"
    )
    split = shot_linear(ROBOT, pts, [False, False, False])
    assert split.reason.startswith("segment 1 of 2 (point 1 → point 2) cannot be timed: ")


def test_editing_one_point_re_times_only_the_legs_it_touches(monkeypatch) -> None:
    """Five points, all stops (four legs a path): moving the middle point re-times the two
    legs it ends, on each path — four TOPP runs, not eight — and the untouched segments keep
    their times to the bit."""
    import samen_viz.planning.shot_classic as shot_classic

    calls = []
    real = shot_classic.retime

    def counting(robot, path, **kwargs):
        calls.append(path)
        return real(robot, path, **kwargs)

    monkeypatch.setattr(shot_classic, "retime", counting)
    pts = [(2.1, 2.3, -0.4), (3.7, 4.1, -1.1), (5.2, 5.9, -1.9), (6.8, 7.7, -1.3), (8.2, 9.6, -2.2)]
    stops = [False] * 5
    first = {n: f(ROBOT, pts, stops) for n, f in (("b", shot_brachistochrone), ("l", shot_linear))}
    assert len(calls) == 2 * 4 - sum(not s.ok for p in first.values() for s in p.segments)
    calls.clear()
    moved = [*pts[:2], (5.21, 5.9, -1.9), *pts[3:]]
    again = {
        n: f(ROBOT, moved, stops) for n, f in (("b", shot_brachistochrone), ("l", shot_linear))
    }
    timed = 2 * 2 - sum(not again[n].segments[j].ok for n in again for j in (1, 2))
    assert len(calls) == timed
    for n in again:
        for j in (0, 3):
            assert again[n].segments[j].time == first[n].segments[j].time
