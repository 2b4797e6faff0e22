"""Meshes of the scene, built with trimesh: the frame and the camera-shaped end effector."""

from __future__ import annotations

from importlib import resources

import numpy as np
import trimesh

from samen_viz.config import RobotParams

CAMERA_FILE = "camera.glb"
"""The end-effector mesh the app loads at start: package data of ``samen_viz.app.assets``
(made by its ``make_camera.py``), so that it ships with every install, editable or not."""


def camera_mesh() -> trimesh.Trimesh:
    """The camera: body, lens barrel, lens glass, tally light, attachment ring (one mesh).

    0.24 × 0.16 × 0.14 m body, the lens looking down (−z); the origin is the cable attachment
    point, the end-effector point of the model.
    """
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


def load_camera() -> trimesh.Trimesh:
    """The camera mesh shipped with the package (``samen_viz/app/assets/camera.glb``)."""
    data = resources.files("samen_viz.app.assets").joinpath(CAMERA_FILE).read_bytes()
    return trimesh.load(trimesh.util.wrap_as_stream(data), file_type="glb", force="mesh")


def frame_mesh(robot: RobotParams, post: float = 0.12, beam: float = 0.08) -> trimesh.Trimesh:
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
        pillar = trimesh.creation.box(extents=(post, post, height))
        pillar.apply_translation((x, y, robot.floor_z + height / 2.0))
        parts.append(pillar)
    for i in range(len(a)):
        p, q = a[i], a[(i + 1) % len(a)]
        d = q - p
        length = float(np.linalg.norm(d))
        bar = trimesh.creation.box(extents=(length, beam, beam))
        horizontal = float(np.hypot(d[0], d[1]))
        yaw = float(np.arctan2(d[1], d[0]))
        pitch = float(np.arctan2(d[2], horizontal))
        if pitch != 0.0:  # tilt about y first (x towards +z), then turn about z
            bar.apply_transform(trimesh.transformations.rotation_matrix(-pitch, (0.0, 1.0, 0.0)))
        bar.apply_transform(trimesh.transformations.rotation_matrix(yaw, (0.0, 0.0, 1.0)))
        bar.apply_translation((p + q) / 2.0 + np.array([0.0, 0.0, beam / 2.0]))
        parts.append(bar)
    mesh = trimesh.util.concatenate(parts)
    mesh.visual.face_colors = np.tile(
        np.array([150, 150, 160, 255], np.uint8), (len(mesh.faces), 1)
    )
    return mesh
