"""Meshes of the scene: the frame (boxes, in NumPy) and the camera-shaped end effector (a
GLB file shipped with the package, built with trimesh by ``assets/make_camera.py``).

The app draws both at start without importing trimesh (a second of a launch on two cores):
the frame is a few boxes, and the camera's file goes to the page as it is.
"""

from __future__ import annotations

from importlib import resources
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from samen_viz.config import RobotParams

if TYPE_CHECKING:
    import trimesh

FRAME_COLOR = (150, 150, 160)
"""The frame's grey (RGB)."""

_UNIT_BOX = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
"""The corners of a unit box about the origin (vertex i has bits x, y, z of i: 4, 2, 1)."""

_BOX_FACES = np.array(
    [
        [0, 1, 3], [0, 3, 2],  # x = -1/2, normal -x
        [4, 6, 7], [4, 7, 5],  # x = +1/2
        [0, 4, 5], [0, 5, 1],  # y = -1/2
        [2, 3, 7], [2, 7, 6],  # y = +1/2
        [0, 2, 6], [0, 6, 4],  # z = -1/2
        [1, 5, 7], [1, 7, 3],  # z = +1/2
    ]
)  # fmt: skip
"""Twelve triangles of a box, counter-clockwise seen from outside (normals outwards)."""


class Mesh:
    """Vertices [m] and triangles (indices into them, counter-clockwise from outside)."""

    def __init__(self, vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> None:
        self.vertices = vertices
        self.faces = faces

    @property
    def bounds(self) -> NDArray[np.float64]:
        """[[x, y, z] least, [x, y, z] greatest] [m]."""
        return np.array([self.vertices.min(axis=0), self.vertices.max(axis=0)])


def _box(extents: tuple[float, float, float], rotation: NDArray[np.float64], centre) -> Mesh:
    """A box of ``extents`` [m] turned by ``rotation`` (3 × 3) about its centre, at ``centre``."""
    corners = (_UNIT_BOX * np.asarray(extents, float)) @ rotation.T + np.asarray(centre, float)
    return Mesh(corners, _BOX_FACES.copy())


def _rot_z(angle: float) -> NDArray[np.float64]:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rot_y(angle: float) -> NDArray[np.float64]:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _join(parts: list[Mesh]) -> Mesh:
    offsets = np.cumsum([0] + [len(m.vertices) for m in parts[:-1]])
    return Mesh(
        np.concatenate([m.vertices for m in parts]),
        np.concatenate([m.faces + k for m, k in zip(parts, offsets, strict=True)]),
    )


CAMERA_FILE = "camera.glb"
"""The end-effector mesh the app loads at start: package data of ``samen_viz.app.assets``
(made by its ``make_camera.py``), so that it ships with every install, editable or not."""


def camera_mesh() -> trimesh.Trimesh:
    """The camera: body, lens barrel, lens glass, tally light, attachment ring (one mesh;
    ``assets/make_camera.py`` writes it to the shipped file).

    0.24 × 0.16 × 0.14 m body, the lens looking down (−z); the origin is the cable attachment
    point, the end-effector point of the model.
    """
    import trimesh

    parts: list[tuple[trimesh.Trimesh, tuple[int, int, int, int]]] = []
    body = trimesh.creation.box(extents=(0.24, 0.16, 0.14))
    body.apply_translation((0.0, 0.0, -0.11))
    parts.append((body, (40, 44, 52, 255)))
    barrel = trimesh.creation.cylinder(radius=0.045, height=0.09, sections=32)
    barrel.apply_translation((0.0, 0.0, -0.225))
    parts.append((barrel, (20, 20, 24, 255)))
    glass = trimesh.creation.cylinder(radius=0.035, height=0.004, sections=32)
    glass.apply_translation((0.0, 0.0, -0.272))
    parts.append((glass, (60, 120, 200, 255)))
    light = trimesh.creation.box(extents=(0.08, 0.05, 0.03))
    light.apply_translation((0.06, 0.0, -0.025))
    parts.append((light, (200, 60, 40, 255)))
    ring = trimesh.creation.annulus(r_min=0.012, r_max=0.02, height=0.03, sections=24)
    ring.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, (1.0, 0.0, 0.0)))
    ring.apply_translation((0.0, 0.0, -0.02))
    parts.append((ring, (180, 180, 190, 255)))
    meshes = []
    for mesh, rgba in parts:
        mesh.visual.face_colors = np.tile(np.array(rgba, dtype=np.uint8), (len(mesh.faces), 1))
        meshes.append(mesh)
    return trimesh.util.concatenate(meshes)


def camera_glb() -> bytes:
    """The camera mesh shipped with the package, as its GLB file's bytes (what the page
    draws; ``samen_viz/app/assets/camera.glb``)."""
    return resources.files("samen_viz.app.assets").joinpath(CAMERA_FILE).read_bytes()


def load_camera() -> trimesh.Trimesh:
    """The camera mesh shipped with the package, read by trimesh."""
    import trimesh

    return trimesh.load(trimesh.util.wrap_as_stream(camera_glb()), file_type="glb", force="mesh")


def frame_mesh(robot: RobotParams, post: float = 0.12, beam: float = 0.08) -> Mesh:
    """The frame as it is: a post under each anchor from the floor up to that anchor's own
    height, and a beam along each top edge, from anchor to anchor (sloping where the towers
    differ in height), resting on the posts' tops. Post and beam sizes [m] are those of the
    paper's 12 m frame, in proportion to the frame's longer side."""
    a = robot.anchors_world
    scale = float(np.max(np.ptp(a[:, :2], axis=0))) / 12.0
    post, beam = post * scale, beam * scale
    parts = []
    for x, y, z in a:
        height = float(z - robot.floor_z)
        parts.append(_box((post, post, height), np.eye(3), (x, y, robot.floor_z + height / 2.0)))
    for i in range(len(a)):
        p, q = a[i], a[(i + 1) % len(a)]
        d = q - p
        length = float(np.linalg.norm(d))
        yaw = float(np.arctan2(d[1], d[0]))
        pitch = float(np.arctan2(d[2], np.hypot(d[0], d[1])))
        # tilt about y first (x towards +z), then turn about z
        rotation = _rot_z(yaw) @ _rot_y(-pitch)
        centre = (p + q) / 2.0 + np.array([0.0, 0.0, beam / 2.0])
        parts.append(_box((length, beam, beam), rotation, centre))
    return _join(parts)
