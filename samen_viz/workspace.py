"""The statically feasible workspace: where the robot can hang at rest within its tension
bounds, as the iso-surface of the capacity margin (:mod:`samen_viz.wrench`) at zero.

The margin is sampled on a regular grid over the workspace box and the surface margin = 0 is
extracted by marching tetrahedra (each grid cube cut into the six tetrahedra of Kuhn's
triangulation, which meet face to face between neighbouring cubes, so the surface has no
cracks). The grid is padded with an outside layer, so the surface is closed: where the
feasible set reaches the box (the floor), it is closed on the box's face. Triangles face
outwards, from positive margin to negative. trimesh merges the shared vertices.

The margin falls steeply where the cables become coplanar (below the lowest anchor and by
the frame's sides): there the linear interpolation puts the surface up to half a cell inside
the true boundary (a few centimetres at the default grid).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray

from samen_viz.config import RobotParams
from samen_viz.wrench import capacity_margin

FloatArray = NDArray[np.float64]

TOP_GAP = 1e-3
"""How far below the lowest anchor the grid's top layer lies [m] (the box's top, the lowest
anchor's height, is not workspace)."""

# Kuhn's six tetrahedra of a cube whose corners are numbered x + 2y + 4z
_TETS = np.array(
    [[0, 1, 3, 7], [0, 1, 5, 7], [0, 2, 3, 7], [0, 2, 6, 7], [0, 4, 5, 7], [0, 4, 6, 7]]
)
_CORNERS = np.array([[c & 1, (c >> 1) & 1, (c >> 2) & 1] for c in range(8)])


@dataclass(frozen=True)
class Workspace:
    """The feasible workspace of a robot on a grid, and its boundary surface."""

    axes: tuple[FloatArray, FloatArray, FloatArray]
    """The grid's x, y and z values [m]."""
    margin: FloatArray
    """Capacity margin at the grid's nodes [N]. Shape (NX, NY, NZ)."""
    mesh: trimesh.Trimesh
    """The surface margin = 0, closed by the box, facing outwards [m]."""

    @property
    def feasible_fraction(self) -> float:
        """The share of the box's grid nodes where the robot can hang."""
        return float(np.mean(self.margin >= 0.0))


def feasible_workspace(robot: RobotParams, shape: tuple[int, int, int] = (41, 49, 25)) -> Workspace:
    """Sample the capacity margin over the box and extract its zero iso-surface.

    Args:
        robot: the robot.
        shape: grid nodes along x, y and z (each ≥ 2); the default has 0.25 m cells in x and
            y and 0.125 m in z over the paper's frame (a quarter of a second).
    """
    lo, hi = robot.box_min, robot.box_max.copy()
    hi[2] = robot.top_z - TOP_GAP
    axes = tuple(np.linspace(lo[i], hi[i], n) for i, n in enumerate(shape))
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    margin = capacity_margin(robot, grid)
    mesh = surface_mesh(*iso_surface(axes, margin))  # type: ignore[arg-type]
    return Workspace(axes, margin, mesh)  # type: ignore[arg-type]


def surface_mesh(vertices: FloatArray, faces: NDArray[np.int64]) -> trimesh.Trimesh:
    """The triangles of :func:`iso_surface` as one mesh: shared vertices merged, and the
    triangles that collapsed to a point or a line dropped (a node exactly on the surface
    gives them)."""
    mesh = trimesh.Trimesh(vertices, faces, process=True)
    mesh.update_faces(mesh.nondegenerate_faces())
    mesh.update_faces(mesh.unique_faces())
    mesh.remove_unreferenced_vertices()
    return mesh


def iso_surface(
    axes: tuple[FloatArray, FloatArray, FloatArray], values: FloatArray
) -> tuple[FloatArray, NDArray[np.int64]]:
    """The surface values = 0 of a sampled field, closed against the grid's bounds.

    Args:
        axes: the grid's coordinates along x, y and z (increasing).
        values: the field at the nodes, ≥ 0 inside. Shape (NX, NY, NZ).

    Returns:
        vertices (V, 3) and triangles (F, 3), each triangle's normal (right hand) pointing
        from inside (≥ 0) to outside; vertices are not merged.
    """
    # An outside layer one cell beyond the bounds, the mirror image of the layer inside it:
    # the surface crosses half way out, and is then pulled back onto the bounds (no two of its
    # vertices become one, so it stays closed).
    v = np.asarray(values, dtype=float)
    v = np.pad(v, 1, mode="reflect")
    for d in range(3):
        for end in (0, -1):
            face = [slice(None)] * 3
            face[d] = end
            v[tuple(face)] = -np.abs(v[tuple(face)]) - 1e-9
    ax = [np.concatenate([[2 * a[0] - a[1]], a, [2 * a[-1] - a[-2]]]) for a in axes]
    lo = np.array([a[0] for a in axes])
    hi = np.array([a[-1] for a in axes])
    nx, ny, nz = v.shape
    i, j, k = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), np.arange(nz - 1), indexing="ij")
    base = np.stack([i.ravel(), j.ravel(), k.ravel()], axis=-1)  # (C, 3) cube origins
    corner_idx = base[:, None, :] + _CORNERS[None]  # (C, 8, 3)
    corner_val = v[corner_idx[..., 0], corner_idx[..., 1], corner_idx[..., 2]]  # (C, 8)
    corner_pos = np.stack([ax[d][corner_idx[..., d]] for d in range(3)], axis=-1)  # (C, 8, 3)
    tris: list[FloatArray] = []
    for tet in _TETS:
        tris += _cut_tetrahedra(corner_val[:, tet], corner_pos[:, tet])
    if not tris:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    all_tris = np.concatenate(tris)
    vertices = np.clip(all_tris.reshape(-1, 3), lo, hi)
    faces = np.arange(len(vertices), dtype=np.int64).reshape(-1, 3)
    return vertices, faces


def _cut_tetrahedra(val: FloatArray, pos: FloatArray) -> list[FloatArray]:
    """The surface's triangles in tetrahedra with values ``val`` (T, 4) at ``pos`` (T, 4, 3):
    one triangle where one or three vertices are inside, two where two are."""
    inside = val >= 0.0
    n_in = inside.sum(axis=1)
    cut = (n_in > 0) & (n_in < 4)
    val, pos, n_in = val[cut], pos[cut], n_in[cut]
    order = np.argsort(~inside[cut], axis=1, kind="stable")  # inside vertices first
    val = np.take_along_axis(val, order, axis=1)
    pos = np.take_along_axis(pos, order[..., None], axis=1)
    # outwards: from the mean of the inside vertices to the mean of the outside ones
    w_in = (np.arange(4)[None, :] < n_in[:, None]).astype(float)
    c_in = np.einsum("tv,tvd->td", w_in, pos) / n_in[:, None]
    c_out = np.einsum("tv,tvd->td", 1.0 - w_in, pos) / (4 - n_in)[:, None]
    outward = c_out - c_in

    def edge(a: int, b: int, rows: NDArray[np.bool_]) -> FloatArray:
        """Where the field crosses zero between vertex a (inside) and b (outside)."""
        va, vb = val[rows, a], val[rows, b]
        t = (va / (va - vb))[:, None]
        return pos[rows, a] + t * (pos[rows, b] - pos[rows, a])

    one, three, two = n_in == 1, n_in == 3, n_in == 2
    q = [edge(0, 2, two), edge(0, 3, two), edge(1, 3, two), edge(1, 2, two)]
    return [
        _orient(np.stack([edge(0, 1, one), edge(0, 2, one), edge(0, 3, one)], 1), outward[one]),
        _orient(
            np.stack([edge(0, 3, three), edge(1, 3, three), edge(2, 3, three)], 1),
            outward[three],
        ),
        _orient(np.stack([q[0], q[1], q[2]], 1), outward[two]),
        _orient(np.stack([q[0], q[2], q[3]], 1), outward[two]),
    ]


def _orient(tris: FloatArray, outward: FloatArray) -> FloatArray:
    """Flip the triangles whose normal points against ``outward``."""
    normal = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    flip = np.einsum("ij,ij->i", normal, outward) < 0.0
    tris = tris.copy()
    tris[flip] = tris[flip][:, ::-1]
    return tris


__all__ = ["TOP_GAP", "Workspace", "feasible_workspace", "iso_surface", "surface_mesh"]
