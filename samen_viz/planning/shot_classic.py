"""The classic paths of a shot (issue 21): the brachistochrone and the straight line through
several points, segment by segment, timed within the robot's bounds.

A shot goes through K points in order, each inner one a *stop* (the camera arrives at rest)
or a *pass* (it goes through at whatever speed is best); the ends are stops. Its classic
paths are made of one segment per pair of consecutive points:

- the brachistochrone: each segment's cycloid from rest, Eqs. (2.3)–(2.19)
  (:func:`~samen_viz.planning.brachistochrone.solve_cycloid`; a segment that goes up has
  none, and then neither has the shot: its reason says which segment);
- the straight line: the polyline through the points.

**Timing.** The path is timed as *legs*: maximal runs of segments joined at passes where its
tangent is continuous; each leg is timed once, rest to rest, by TOPP
(:func:`~samen_viz.planning.retime.retime`), and the legs follow one another in time. Where
the joined path turns at a pass — its unit tangent jumps — the only feasible speed there is
0: a finite force cannot turn a velocity instantly, so a turning pass is timed as a stop.
Every cycloid starts vertical with an unbounded curvature at its cusp (the bead, and the
robot, can only leave it from rest), so two segments of a brachistochrone never join at speed
unless both are vertical drops; on the polyline a pass joins its segments when its neighbours
lie on one line through it, in the same direction (then the leg *is* the straight line from
its first point to its last, and the pass lies on it). A leg of several segments is one path:
TOPP carries the speed through its passes, and the time and speed at each pass are found from
the timing itself (the arc length of the pass solved exactly in the piecewise s̈ motion).

Each segment then has its bead time (a bead released at rest at its first point), its robot
time (between the timed motion's arrivals at its two points), its effort ∫ Σ T² dt over that
time, and its J_j = T_j + ε² r_d² effort_j; the shot's J is their sum. A shot of two points
is one segment and one leg: exactly the move's classic paths, bit for bit.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from samen_viz.config import RobotParams
from samen_viz.outcome import Code, Outcome
from samen_viz.planning.brachistochrone import Cycloid, solve_cycloid
from samen_viz.planning.linear import line_bead_time
from samen_viz.planning.paths import GeometricPath, LinePath
from samen_viz.planning.retime import (
    _GAUSS,
    DEFAULT_GRID,
    RetimeResult,
    _effort_at,
    _in_segment,
    retime,
)
from samen_viz.recent import Recent
from samen_viz.trajectory import Trajectory

FloatArray = NDArray[np.float64]

SMOOTH_TOL = 1e-9
"""Largest difference of the unit tangents of two straight segments at a pass for the pass
to be carried through at speed (their leg is then the straight line from its first point to
its last, through the pass within ~1e-9 of the leg's length). Any larger turn is a corner."""


@dataclass(frozen=True)
class ShotSegment(Outcome):
    """One segment of a shot's classic path, from point ``index`` to point ``index + 1``."""

    index: int
    """Its place in the shot, 0-based: it goes from point ``index`` to point ``index + 1``."""
    start: tuple[float, float, float]
    """Its first point [m]."""
    goal: tuple[float, float, float]
    """Its last point [m]."""
    code: Code
    """``Code.OK``, or why it has no path or no timing (the cycloid's code, ``ABOVE_START``,
    ``BELOW_FLOOR``; the timing's, ``OUT_OF_REACH``, ``NO_TIMING``)."""
    reason: str | None
    """Why not, in words; None when ok."""
    bead_time: float | None
    """Time of a frictionless bead released at rest at its first point [s]; None where no
    bead gets there (the segment goes up)."""
    time: float | None
    """Robot time: from the timed motion's arrival at its first point to its arrival at the
    last [s]; None where it has no timing."""
    effort: float | None
    """∫ Σ_i T_i² dt over that time, of the timed motion itself [N²·s]."""
    end_speed: float | None
    """Path speed at its last point [m/s]: 0 at a stop and at a pass where the path turns."""
    cycloid: Cycloid | None = None
    """Its cycloid (radius, end angle), for the brachistochrone."""

    def cost(self, eps: float, drum_radius: float) -> float | None:
        """J_j = T_j + ε² r_d² effort_j, its share of Eq. (2.20) [s]."""
        if self.time is None or self.effort is None:
            return None
        return self.time + eps**2 * drum_radius**2 * self.effort


@dataclass(frozen=True)
class ShotLeg:
    """A run of segments joined at passes where the path's tangent is continuous, timed
    once from rest to rest."""

    first: int
    """Its first segment (0-based)."""
    stop: int
    """One past its last segment."""
    path: GeometricPath | None
    """The joined path (one segment's own path, or the straight line through several);
    None where a segment has no path."""
    timing: RetimeResult | None
    """Its rest-to-rest timing; None where it has no path."""


@dataclass(frozen=True)
class ShotPath(Outcome):
    """A shot's classic path (``ok``: every segment exists and the robot can go the whole
    way within its bounds): its segments, its legs, and the whole timed motion."""

    name: str
    """``"brachistochrone"`` or ``"linear"``."""
    code: Code
    """``Code.OK``, or the first failing segment's code."""
    reason: str | None
    """Why not, naming the segment; None when ok."""
    points: tuple[tuple[float, float, float], ...]
    """The shot's points, start to goal [m]. K entries."""
    passes: tuple[bool, ...]
    """Whether each point is a pass (False at stops and the ends). K entries."""
    segments: tuple[ShotSegment, ...]
    """One per pair of consecutive points. K − 1 entries."""
    legs: tuple[ShotLeg, ...]
    """The runs of segments timed as one path, in order."""
    arrivals: tuple[float, ...] | None
    """When the timed motion reaches each point [s]: 0 at the start, the total time at the
    goal. K entries; None when not ok."""
    speeds: tuple[float, ...] | None
    """Path speed at each point [m/s]: 0 at stops, at the ends and at passes where the path
    turns. K entries; None when not ok."""
    time: float | None
    """Total robot time, the sum of the legs' times [s]."""
    effort: float | None
    """∫ Σ_i T_i² dt of the whole timed motion, the sum of the segments' [N²·s]."""
    trajectory: Trajectory | None
    """The legs' 1 ms trajectories one after another on one time axis: uniform 1 ms within
    each leg, an arrival at rest at each leg's end (so the interval before it may be
    shorter)."""
    max_force_error: float | None = None
    """Largest miss of the held tensions against the force the sampled motion needs, over
    the legs [N]."""

    @property
    def bead_time(self) -> float | None:
        """The segments' bead times summed (each a bead released at rest at its first
        point) [s]; None when a segment has none."""
        times = [s.bead_time for s in self.segments]
        if any(t is None for t in times):
            return None
        return float(sum(times))  # type: ignore[arg-type]

    def cost(self, eps: float, drum_radius: float) -> float | None:
        """J = t_f + ε² r_d² effort = Σ_j J_j, Eq. (2.20), of the whole timed motion [s]."""
        if self.time is None or self.effort is None:
            return None
        return self.time + eps**2 * drum_radius**2 * self.effort


def shot_brachistochrone(
    robot: RobotParams,
    points: Sequence[ArrayLike],
    passes: Sequence[bool],
    n_grid: int = DEFAULT_GRID,
    dt: float = 1e-3,
) -> ShotPath:
    """The shot's brachistochrone: each segment's cycloid from rest, timed through the
    points (a pass between cycloids is a corner, timed at rest: see the module).

    Args:
        robot: the robot (a cycloid that dips below its floor has no path).
        points: the shot's points, start to goal [m]. K ≥ 2 of them.
        passes: per point, whether it is a pass (False at both ends).
        n_grid: intervals of each leg's timing grid.
        dt: step of the output trajectory's time grid within each leg [s].
    """
    pts = _points(points, passes)
    cycloids = [solve_cycloid(a, b, robot) for a, b in itertools.pairwise(pts)]
    return _time_shot(
        robot,
        "brachistochrone",
        pts,
        tuple(bool(p) for p in passes),
        [c.path if c.ok else None for c in cycloids],
        [c.bead_time for c in cycloids],
        [(c.code, c.reason) for c in cycloids],
        cycloids,
        n_grid,
        dt,
        "has no brachistochrone",
    )


def shot_linear(
    robot: RobotParams,
    points: Sequence[ArrayLike],
    passes: Sequence[bool],
    n_grid: int = DEFAULT_GRID,
    dt: float = 1e-3,
) -> ShotPath:
    """The shot's straight line: the polyline through the points, timed through them (a
    pass where it turns is a corner, timed at rest; one on a straight run is carried through
    at speed). Arguments as :func:`shot_brachistochrone`."""
    pts = _points(points, passes)
    pairs = list(itertools.pairwise(pts))
    return _time_shot(
        robot,
        "linear",
        pts,
        tuple(bool(p) for p in passes),
        [LinePath(a, b) for a, b in pairs],
        [line_bead_time(a, b) for a, b in pairs],
        [(Code.OK, None)] * len(pairs),
        [None] * len(pairs),
        n_grid,
        dt,
        "has no straight line",
    )


def joins_at_speed(before: GeometricPath | None, after: GeometricPath | None) -> bool:
    """Whether two consecutive segments join at a pass with a continuous tangent, so that
    the pass is carried through at speed: both straight, in the same direction (within
    :data:`SMOOTH_TOL`). A cycloid starts from its cusp, where only rest is feasible."""
    if not (isinstance(before, LinePath) and isinstance(after, LinePath)):
        return False
    e0 = np.subtract(before.goal, before.start) / before.length
    e1 = np.subtract(after.goal, after.start) / after.length
    return float(np.linalg.norm(e1 - e0)) <= SMOOTH_TOL


def _points(points: Sequence[ArrayLike], passes: Sequence[bool]) -> list[tuple[float, ...]]:
    pts = [tuple(float(x) for x in np.asarray(p, dtype=float)) for p in points]
    if len(pts) < 2 or len(passes) != len(pts) or passes[0] or passes[-1]:
        raise ValueError(
            "a shot needs at least 2 points and one pass flag per point, False at both ends"
        )
    return pts


def _legs(paths: Sequence[GeometricPath | None], passes: Sequence[bool]) -> list[tuple[int, int]]:
    """The legs as (first, stop) segment ranges: a new leg at every stop and every pass
    where the path does not join at speed."""
    legs, first = [], 0
    for j in range(1, len(paths)):
        if not (passes[j] and joins_at_speed(paths[j - 1], paths[j])):
            legs.append((first, j))
            first = j
    legs.append((first, len(paths)))
    return legs


def _time_shot(
    robot: RobotParams,
    name: str,
    pts: list[tuple[float, ...]],
    passes: tuple[bool, ...],
    paths: list[GeometricPath | None],
    bead_times: list[float | None],
    codes: list[tuple[Code, str | None]],
    cycloids: list[Cycloid | None],
    n_grid: int,
    dt: float,
    missing: str,
) -> ShotPath:
    """Time the segments' paths leg by leg and gather the segments and the whole."""
    n = len(paths)
    rows: list[dict] = [
        {"code": codes[j][0], "reason": codes[j][1], "time": None, "effort": None, "speed": None}
        for j in range(n)
    ]
    local = [0.0] * (n + 1)  # when each point is reached, from its leg's start [s]
    legs: list[ShotLeg] = []
    for first, stop in _legs(paths, passes):
        if any(paths[j] is None for j in range(first, stop)):  # a segment without a path
            legs.append(ShotLeg(first, stop, None, None))
            continue
        path = paths[first] if stop - first == 1 else LinePath(pts[first], pts[stop])
        assert path is not None
        key = (robot, name, pts[first], pts[stop], stop - first == 1, n_grid, dt)
        timing = _LEGS.get(key)
        if timing is None:
            timing = retime(robot, path, n_grid=n_grid, dt=dt, name=name)
            _LEGS.put(key, timing)
        legs.append(ShotLeg(first, stop, path, timing))
        if not timing.ok:
            for j in range(first, stop):
                rows[j] |= {"code": timing.code, "reason": timing.reason}
            continue
        for j, (t_j, e_j, v_j, end) in enumerate(_split(robot, path, timing, pts, first, stop)):
            rows[first + j] |= {"time": t_j, "effort": e_j, "speed": v_j}
            local[first + j + 1] = end
    segments = tuple(
        ShotSegment(
            j,
            pts[j],  # type: ignore[arg-type]
            pts[j + 1],  # type: ignore[arg-type]
            rows[j]["code"],
            rows[j]["reason"],
            bead_times[j],
            rows[j]["time"],
            rows[j]["effort"],
            rows[j]["speed"],
            cycloid=cycloids[j],
        )
        for j in range(n)
    )
    common = {
        "name": name,
        "points": tuple(pts),
        "passes": passes,
        "segments": segments,
        "legs": tuple(legs),
    }
    bad = next((s for s in segments if not s.ok), None)
    if bad is not None:
        reason = bad.reason
        if n > 1:  # a move's words as they are; a shot's name the segment
            reason = f"{_where(bad.index, legs, n, paths[bad.index] is None, missing)}: {reason}"
        empty = {"arrivals": None, "speeds": None, "time": None, "effort": None}
        return ShotPath(code=bad.code, reason=reason, trajectory=None, **common, **empty)
    timings = [leg.timing for leg in legs]
    assert all(t is not None and t.trajectory is not None for t in timings)
    leg_times = [t.time for t in timings]  # type: ignore[union-attr]
    ends = np.cumsum([0.0, *leg_times])  # when each leg starts, and the total time
    arrivals = [0.0] * (n + 1)
    for i, leg in enumerate(legs):
        for j in range(leg.first + 1, leg.stop):
            arrivals[j] = float(ends[i] + local[j])  # a pass inside the leg
        arrivals[leg.stop] = float(ends[i + 1])  # where the leg ends, at rest
    effort = (
        timings[0].effort  # type: ignore[union-attr]
        if n == 1
        else float(sum(s.effort for s in segments))  # type: ignore[misc]
    )
    trajectory = _joined([t.trajectory for t in timings], ends, name)  # type: ignore[union-attr,misc]
    inside = [j for leg in legs for j in range(leg.first + 1, leg.stop)]  # passes within legs
    if inside:  # each point a sample, as the optimal shot's (CONVENTIONS.md)
        trajectory = _with_samples_at(
            trajectory,
            [arrivals[j] for j in inside],
            [pts[j] for j in inside],
            [segments[j - 1].end_speed for j in inside],  # type: ignore[misc]
        )
    return ShotPath(
        code=Code.OK,
        reason=None,
        arrivals=tuple(arrivals),
        speeds=(0.0, *(s.end_speed for s in segments)),  # type: ignore[arg-type]
        time=timings[0].time if len(legs) == 1 else float(ends[-1]),  # type: ignore[union-attr]
        effort=effort,
        trajectory=trajectory,
        max_force_error=max(t.max_force_error for t in timings),  # type: ignore[union-attr]
        **common,
    )


LEGS_KEPT = 64
"""How many timed legs are kept (two paths of a 20-point shot, and some to go back to)."""

_LEGS: Recent[tuple, RetimeResult] = Recent(LEGS_KEPT)
"""The last legs timed, by what their timing depends on: the robot, the path's kind and its
end points (a leg of one segment is that segment's own path; a longer one the straight line
between its ends), the grid and the output step. Editing one point of a shot then re-times
only the legs it ends or lies in."""


def _where(j: int, legs: list[ShotLeg], n: int, no_path: bool, missing: str) -> str:
    """The failing segment ``j`` in words, with what failed: it has no path (``missing``),
    or it cannot be timed — with the segments of its leg, when the leg is a straight run of
    several (its timing is one)."""
    if no_path:
        return f"segment {j + 1} of {n} (point {j + 1} → point {j + 2}) {missing}"
    leg = next(leg for leg in legs if leg.first <= j < leg.stop)
    if leg.stop - leg.first == 1:
        return f"segment {j + 1} of {n} (point {j + 1} → point {j + 2}) cannot be timed"
    return (
        f"segments {leg.first + 1}–{leg.stop} of {n} (point {leg.first + 1} → point "
        f"{leg.stop + 1}, one straight run through its passes) cannot be timed"
    )


def _split(
    robot: RobotParams,
    path: GeometricPath,
    timing: RetimeResult,
    pts: list[tuple[float, ...]],
    first: int,
    stop: int,
) -> list[tuple[float, float, float, float]]:
    """Each segment of a leg: its time, effort, end speed and when its end is reached from
    the leg's start, from the leg's timing. A leg of one segment is its timing's own
    (time, effort, 0, time); in a longer one (the straight line from ``pts[first]`` to
    ``pts[stop]``) each pass is found at its arc length along it."""
    assert timing.time is not None and timing.effort is not None
    if stop - first == 1:
        return [(timing.time, timing.effort, 0.0, timing.time)]
    start = np.asarray(pts[first])
    e = (np.asarray(pts[stop]) - start) / path.length
    marks = [(0.0, 0.0, 0.0)]  # (time, effort up to it, speed) at each point of the leg
    for j in range(first + 1, stop):
        s_star = float(np.clip(np.dot(np.asarray(pts[j]) - start, e), 0.0, path.length))
        marks.append(_at_arc_length(robot, path, timing, s_star))
    marks.append((timing.time, timing.effort, 0.0))
    return [(b[0] - a[0], b[1] - a[1], b[2], b[0]) for a, b in itertools.pairwise(marks)]


def _at_arc_length(
    robot: RobotParams, path: GeometricPath, timing: RetimeResult, s_star: float
) -> tuple[float, float, float]:
    """When the timed motion reaches arc length ``s_star``, the effort ∫ Σ T² dt up to then,
    and the path speed there: τ into its grid interval by bisection on the interval's exact
    motion (s̈ linear in s, :func:`~samen_viz.planning.retime._in_segment`), to the last
    bit; the effort by the timing's own Gauss–Legendre rule on every interval before and on
    [0, τ] of that one (so the segments' efforts sum to the leg's)."""
    s, b, acc, t_grid = timing.s, timing.b, timing.acc, timing.t_grid
    assert b is not None and acc is not None and t_grid is not None
    c = timing.acc_slope if timing.acc_slope is not None else np.zeros(len(acc))
    sqrt_b = np.sqrt(b)
    k = int(np.clip(np.searchsorted(s, s_star, side="right") - 1, 0, len(acc) - 1))
    kk = np.array([k])

    def reached(tau: float) -> tuple[float, float]:
        s_at, sd, _ = _in_segment(s, sqrt_b, acc, c, kk, np.array([tau]))
        return float(s_at[0]), float(sd[0])

    lo, hi = 0.0, float(t_grid[k + 1] - t_grid[k])
    while True:
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if reached(mid)[0] < s_star:
            lo = mid
        else:
            hi = mid
    tau = hi
    speed = reached(tau)[1]
    # the effort up to t_grid[k] + τ: the intervals before, whole, and [0, τ] of interval k
    x, _ = _GAUSS
    durations = np.append(np.diff(t_grid)[:k], tau)
    taus = (0.5 * durations[:, None] * (x[None, :] + 1.0)).ravel()
    ks = np.repeat(np.arange(k + 1), len(x))
    s_n, sd_n, sdd_n = _in_segment(s, sqrt_b, acc, c, ks, taus)
    pieces = np.concatenate([[0.0], np.cumsum(durations)])
    effort = _effort_at(robot, path.evaluate(s_n), sd_n, sdd_n, pieces, np.zeros(3))
    return float(t_grid[k] + tau), effort, speed


def _with_samples_at(
    traj: Trajectory,
    times: list[float],
    points: list[tuple[float, ...]],
    speeds: list[float],
) -> Trajectory:
    """``traj`` with a sample at each of ``times``, where it passes ``points`` at ``speeds``
    along a straight leg (the passes inside a leg fall between its 1 ms samples). The new
    sample is the point itself, its velocity the speed along the leg's direction, its
    acceleration interpolated; it holds the tensions of the interval it splits, so the held
    tensions and the effort are unchanged."""
    t = traj.t
    cols = {f: getattr(traj, f) for f in ("p", "v", "a", "tensions")}
    inserts = []
    for time, point, speed in zip(times, points, speeds, strict=True):
        k = int(np.searchsorted(t, time))
        if k < len(t) and t[k] == time:
            continue  # a sample already
        direction = cols["p"][k] - cols["p"][k - 1]
        direction = direction / np.linalg.norm(direction)
        w = (time - t[k - 1]) / (t[k] - t[k - 1])
        inserts.append(
            (
                k,
                time,
                np.asarray(point, float),
                speed * direction,
                (1.0 - w) * cols["a"][k - 1] + w * cols["a"][k],
                cols["tensions"][k - 1],
            )
        )
    if not inserts:
        return traj
    at = [i[0] for i in inserts]
    return Trajectory(
        t=np.insert(t, at, [i[1] for i in inserts]),
        p=np.insert(cols["p"], at, [i[2] for i in inserts], axis=0),
        v=np.insert(cols["v"], at, [i[3] for i in inserts], axis=0),
        a=np.insert(cols["a"], at, [i[4] for i in inserts], axis=0),
        tensions=np.insert(cols["tensions"], at, [i[5] for i in inserts], axis=0),
        name=traj.name,
    )


def _joined(trajectories: list[Trajectory], ends: FloatArray, name: str) -> Trajectory:
    """The legs' trajectories on one time axis: each leg's samples shifted by the time its
    leg starts, its last sample (the end held at rest) dropped where the next leg starts
    from there at that time with its own tensions. One leg: its trajectory itself."""
    if len(trajectories) == 1:
        return trajectories[0]
    parts = [(tr, float(t0)) for tr, t0 in zip(trajectories, ends[:-1], strict=True)]
    last = len(parts) - 1

    def cut(tr: Trajectory, i: int) -> slice:
        return slice(None) if i == last else slice(0, len(tr.t) - 1)

    t = np.concatenate([t0 + tr.t[cut(tr, i)] for i, (tr, t0) in enumerate(parts)])
    t[-1] = float(ends[-1])  # the goal at the total time itself
    fields = {
        f: np.concatenate([getattr(tr, f)[cut(tr, i)] for i, (tr, _) in enumerate(parts)])
        for f in ("p", "v", "a", "tensions")
    }
    return Trajectory(t=t, name=name, **fields)


__all__ = [
    "SMOOTH_TOL",
    "ShotLeg",
    "ShotPath",
    "ShotSegment",
    "joins_at_speed",
    "shot_brachistochrone",
    "shot_linear",
]
