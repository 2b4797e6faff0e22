"""The feasible workspace's surface: closed, facing out, enclosing the volume where the robot can
hang (against a Monte Carlo estimate from the capacity margin), converging as the grid refines."""

from __future__ import annotations

import numpy as np
import pytest

from samen_viz.config import RobotParams
from samen_viz.workspace import TOP_GAP, feasible_workspace, iso_surface, surface_mesh
from samen_viz.wrench import capacity_margin

ROBOT = RobotParams()
BOX = np.prod(ROBOT.box_max[:2] - ROBOT.box_min[:2]) * (-ROBOT.floor_z - TOP_GAP)


@pytest.fixture(scope="module")
def monte_carlo() -> float:
    rng = np.random.default_rng(0)
    hi = ROBOT.box_max.copy()
    hi[2] = -TOP_GAP
    p = rng.uniform(ROBOT.box_min, hi, size=(100_000, 3))
    return float(np.mean(capacity_margin(ROBOT, p) >= 0.0))


def test_the_surface_is_closed_and_encloses_the_feasible_volume(monte_carlo) -> None:
    coarse = feasible_workspace(ROBOT, (21, 25, 13)).mesh
    fine = feasible_workspace(ROBOT, (41, 49, 25)).mesh
    for mesh in (coarse, fine):
        assert mesh.is_watertight and mesh.is_winding_consistent
        assert mesh.volume > 0.0  # faces point outwards
        lo, hi = mesh.bounds
        assert np.all(lo >= ROBOT.box_min - 1e-12) and hi[2] <= -TOP_GAP + 1e-12
    err_coarse = abs(coarse.volume / BOX - monte_carlo)
    err_fine = abs(fine.volume / BOX - monte_carlo)
    assert err_fine < err_coarse and err_fine < 0.02  # Monte Carlo's own σ is 0.0007


def test_the_surface_separates_where_the_robot_can_hang_from_where_it_cannot() -> None:
    """A step of 0.1 m (under a grid cell) from the surface along its normal: outwards the
    robot cannot hang, inwards it can — at the surface's vertices off the box's faces."""
    mesh = feasible_workspace(ROBOT, (41, 49, 25)).mesh
    v, n = mesh.vertices, mesh.vertex_normals
    lo, hi = mesh.bounds
    top = np.array([*ROBOT.box_max[:2], -1e-4])
    out, inward = v + 0.1 * n, v - 0.1 * n
    usable = np.all((v > lo + 1e-9) & (v < hi - 1e-9), axis=1)
    for p in (out, inward):
        usable &= np.all((p > ROBOT.box_min) & (p < top), axis=1)
    assert usable.sum() > 1000
    assert np.mean(capacity_margin(ROBOT, out[usable]) < 0.0) > 0.99
    assert np.mean(capacity_margin(ROBOT, inward[usable]) >= 0.0) > 0.99


def test_a_ball_gives_its_sphere() -> None:
    """An analytic field, 1 − |p|²: the closed surface of the unit ball, volume 4π/3 to the
    grid's second order."""
    axes = tuple(np.linspace(-1.5, 1.5, 31) for _ in range(3))
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    # nodes such as (1, 0, 0) lie exactly on the surface: their collapsed triangles go
    mesh = surface_mesh(*iso_surface(axes, 1.0 - np.sum(grid**2, axis=-1)))
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.volume == pytest.approx(4.0 * np.pi / 3.0, rel=0.02)
    np.testing.assert_allclose(np.linalg.norm(mesh.vertices, axis=1), 1.0, atol=0.02)


def test_the_stadium_workspace_ends_under_its_lowest_anchor() -> None:
    """Anchors at four heights: the surface is closed, spans the floor and reaches up to
    TOP_GAP under the lowest anchor, never above it."""
    from samen_viz.config import preset
    from samen_viz.workspace import TOP_GAP, feasible_workspace

    robot = preset("stadium").robot
    ws = feasible_workspace(robot, (21, 17, 13))
    lo, hi = ws.mesh.bounds
    assert ws.mesh.is_watertight
    assert lo[2] == robot.floor_z and hi[2] == pytest.approx(robot.top_z - TOP_GAP)
