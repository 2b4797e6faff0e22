"""The camera model and the default view: pixels checked against the pinhole's own formula,
and the paper preset's paths drawn apart in a 1280 × 720 picture."""

from __future__ import annotations

import math

import numpy as np
import pytest

from samen_viz.app.view import (
    FILL,
    MIN_SEPARATION_PX,
    View,
    frame_motion,
    project,
    separation,
    whole_robot,
)
from samen_viz.config import preset

W, H = 1280, 720


@pytest.fixture(scope="module")
def paper_paths(paper_plan) -> dict[str, np.ndarray]:
    plan = paper_plan
    return {n: p.trajectory.p for n, p in plan.paths.items() if p.ok}


def test_project_is_a_pinhole_with_a_vertical_field_of_view() -> None:
    """Looking along +y from 4 m: the target at the centre, a point h up and s right of it
    at f·h/4 and f·s/4 px from the centre (f = H/2 / tan(fov/2)); behind the camera: NaN."""
    view = View(eye=(0.0, -4.0, 0.0), target=(0.0, 0.0, 0.0), fov=math.radians(40.0))
    f = 0.5 * H / math.tan(math.radians(20.0))
    px = project(np.array([[0, 0, 0], [0.3, 0, 0.5], [0, -5, 0]], float), view, W, H)
    assert px[0] == pytest.approx([W / 2, H / 2])
    assert px[1] == pytest.approx([W / 2 + f * 0.3 / 4.0, H / 2 - f * 0.5 / 4.0])
    assert np.isnan(px[2]).all()


def test_separation_is_the_widest_gap_from_one_curve_to_the_other() -> None:
    """A polyline with one point 7 px off a straight one: 7 px (not the 3.5 px a vertex
    comparison against a coarse line would make of it)."""
    straight = np.array([[0.0, 0.0], [100.0, 0.0]])
    bent = np.array([[0.0, 0.0], [50.0, 7.0], [100.0, 0.0]])
    assert separation(bent, straight) == pytest.approx(7.0)
    assert separation(straight + np.array([0.0, 10.0]), straight) == pytest.approx(10.0)


def test_the_paper_move_is_drawn_apart_and_fills_the_picture(paper_paths) -> None:
    """The default view of the paper preset draws the optimal path at least 20 px from each
    of the other two in 1280 × 720, with the motion inside the picture filling FILL of it."""
    sc = preset("paper")
    view = frame_motion(paper_paths, sc.start, sc.goal, sc.robot, W, H)
    drawn = {n: project(p, view, W, H) for n, p in paper_paths.items()}
    for other in ("brachistochrone", "linear"):
        assert separation(drawn["optimal"], drawn[other]) >= MIN_SEPARATION_PX, other
    every = np.vstack(list(drawn.values()))
    assert np.all((every >= 0) & (every <= [W, H]))
    extent = np.ptp(every, axis=0) / [W, H]
    assert max(extent) == pytest.approx(FILL, abs=0.02)
    centre = 0.5 * (every.min(axis=0) + every.max(axis=0))
    assert centre == pytest.approx([W / 2, H / 2], abs=2.0)
    # roughly perpendicular to the vertical plane through start and goal, from above
    eye, target = np.asarray(view.eye), np.asarray(view.target)
    d = (eye - target) / np.linalg.norm(eye - target)
    chord = np.subtract(sc.goal, sc.start)[:2]
    along = abs(float(d[:2] @ chord)) / (np.linalg.norm(chord) * np.linalg.norm(d[:2]))
    assert along <= math.sin(math.radians(40.0)) + 1e-9  # within 40° of the plane's normal
    assert 0.0 < d[2] < math.sin(math.radians(56.0))


@pytest.mark.parametrize("shift", [(2.0, 2.5, -0.3), (-3.0, 1.0, 0.0), (1.5, -4.0, -1.0)])
def test_a_move_elsewhere_is_seen_from_outside_and_still_drawn_apart(paper_paths, shift) -> None:
    """The same move shifted towards a side of the frame: the camera and the frame's centre
    are on opposite sides of the vertical plane through start and goal (the frame is the
    backdrop), and the paths are still drawn apart."""
    sc = preset("paper")
    moved = {n: p + shift for n, p in paper_paths.items()}
    view = frame_motion(moved, np.add(sc.start, shift), np.add(sc.goal, shift), sc.robot, W, H)
    centre = 0.5 * (sc.robot.box_min + sc.robot.box_max)
    chord = np.subtract(sc.goal, sc.start)
    normal = np.array([-chord[1], chord[0], 0.0])
    start = np.add(sc.start, shift)
    assert np.dot(np.subtract(view.eye, start), normal) * np.dot(centre - start, normal) < 0
    drawn = {n: project(p, view, W, H) for n, p in moved.items()}
    for other in ("brachistochrone", "linear"):
        assert separation(drawn["optimal"], drawn[other]) >= MIN_SEPARATION_PX, other


def test_the_whole_robot_fits_the_picture() -> None:
    """Every corner of the working box is inside the picture."""
    robot = preset("paper").robot
    view = whole_robot(robot, W, H)
    lo, hi = robot.box_min, robot.box_max
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    px = project(corners, view, W, H)
    assert np.all((px >= 0) & (px <= [W, H]))


@pytest.mark.parametrize("name", ["lab", "stadium"])
def test_each_presets_move_draws_the_three_paths_apart(name: str) -> None:
    """Every preset's move has all three paths (its goal is below its start), and the
    default view draws the optimal path at least MIN_SEPARATION_PX from each of the others
    in a 1280 × 720 picture — the app's own criterion — from a 1 m bench to a stadium."""
    from samen_viz.study.case import Case
    from samen_viz.study.plan import plan_case

    sc = preset(name)
    plan = plan_case(Case(sc), theorem2=False)
    assert all(p.ok for p in plan.paths.values())
    paths = {n: p.trajectory.p for n, p in plan.paths.items()}
    view = frame_motion(paths, sc.start, sc.goal, sc.robot, W, H)
    drawn = {n: project(p, view, W, H) for n, p in paths.items()}
    for other in ("brachistochrone", "linear"):
        assert separation(drawn["optimal"], drawn[other]) >= MIN_SEPARATION_PX


def test_the_whole_robot_view_reaches_the_highest_anchor() -> None:
    """The stadium's towers differ in height: the whole-robot view shows every anchor."""
    robot = preset("stadium").robot
    px = project(robot.anchors_world, whole_robot(robot, W, H), W, H)
    assert np.all((px >= 0) & (px <= (W, H)))


def _marker_px(paths, start, goal, robot) -> float:
    """How big the default view draws a marker at the goal [px]: a 5 cm sphere at the
    paper's move, in proportion to ``scene.marker_scale``."""
    from samen_viz.app.scene import marker_scale

    view = frame_motion(paths, start, goal, robot, 1280, 720)
    eye, target = np.asarray(view.eye), np.asarray(view.target)
    depth = float((np.asarray(goal, float) - eye) @ (target - eye) / np.linalg.norm(target - eye))
    f = 0.5 * 720 / math.tan(0.5 * view.fov)  # a pinhole: a sphere's radius in pixels
    return f * 0.05 * marker_scale(start, goal) / depth


def test_a_tiny_move_is_framed_as_a_short_one_with_its_markers_to_match(
    paper_trajectories,
) -> None:
    """A goal 3 cm above the start is framed as MIN_EXTENT (not blown up to fill the view)
    and its markers are drawn the size the paper's move draws its own (within a factor of
    two, the views' directions differ): they do not fill the picture."""
    from samen_viz.app.view import MIN_EXTENT

    sc = preset("paper")
    paper = {n: t.p for n, t in paper_trajectories.items() if t is not None}
    ref = _marker_px(paper, sc.start, sc.goal, sc.robot)
    start = np.array(sc.start)
    goal = start + np.array([0.0, 0.0, 0.03])
    line = {"optimal": np.linspace(start, goal, 50)}
    tiny = _marker_px(line, start, goal, sc.robot)
    assert 0.5 * ref <= tiny <= 2.0 * ref, (tiny, ref)
    view = frame_motion(line, start, goal, sc.robot, 1280, 720)
    ends = project(np.array([start, goal]), view, 1280, 720)
    span = float(np.linalg.norm(ends[1] - ends[0]))
    assert span <= 0.7 * 720 * 0.03 / MIN_EXTENT * 1.5  # the 3 cm drawn as 3 cm of 15 cm


def test_views_fitted_together_are_those_fitted_one_by_one() -> None:
    """The candidate views of a move, fitted all at once, are each the view fitted alone;
    each fills FILL of the picture along its tighter side (to the last centring step's
    change of perspective)."""
    from samen_viz.app.view import _fitted, _fitted_many

    rng = np.random.default_rng(7)
    pts = rng.normal(size=(60, 3)) * (2.0, 1.0, 0.5) + (5.0, 6.0, -1.0)
    target = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    dirs = rng.normal(size=(9, 3)) * (1.0, 1.0, 0.3) + (0.0, 0.0, 0.6)
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    for view, d in zip(_fitted_many(pts, target, dirs, 796, 720, 0.8), dirs, strict=True):
        alone = _fitted(pts, target, d, 796, 720, 0.8)
        np.testing.assert_allclose(view.eye, alone.eye, rtol=0, atol=1e-9)
        np.testing.assert_allclose(view.target, alone.target, rtol=0, atol=1e-9)
        px = project(pts, view, 796, 720)
        fill = max(np.ptp(px[:, 0]) / 796, np.ptp(px[:, 1]) / 720)
        assert fill == pytest.approx(FILL, rel=1e-3)
