"""The 3-D scene: frame, floor, cables, camera, markers with gizmos, the three paths and their
ghosts. Everything is added once; updates only move handles or replace their points."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import viser
from numpy.typing import NDArray

from samen_viz.app.meshes import frame_mesh, load_camera
from samen_viz.config import RobotParams
from samen_viz.present import PATH_STYLES

FloatArray = NDArray[np.float64]


_PATH_RGB = {name: style.rgb for name, style in PATH_STYLES.items()}

CURVE_POINTS = 200
"""Points of every path polyline (fixed, so line-segment handles keep their size)."""

SLACK_COLOR = np.array([60, 130, 255], dtype=float)
LIMIT_COLOR = np.array([235, 40, 40], dtype=float)


def tension_colors(tensions: FloatArray, t_min: float, t_max: float) -> NDArray[np.uint8]:
    """Cable colours from slack blue (T_min) to limit red (T_max). Shape (4, 3)."""
    frac = np.clip((np.asarray(tensions) - t_min) / (t_max - t_min), 0.0, 1.0) ** 0.5
    return (SLACK_COLOR + frac[:, None] * (LIMIT_COLOR - SLACK_COLOR)).astype(np.uint8)


class SceneView:
    """Owns every scene handle of the app."""

    def __init__(
        self,
        server: viser.ViserServer,
        robot: RobotParams,
        on_marker_moved: Callable[[str, FloatArray, bool], None],
    ) -> None:
        """Build the scene.

        Args:
            server: the viser server.
            robot: the robot whose frame to draw.
            on_marker_moved: called with ("start" | "goal", position, finished) when a gizmo
                is dragged.
        """
        self.server = server
        self.robot = robot
        scene = server.scene
        scene.set_up_direction("+z")
        scene.configure_environment_map(hdri=None)  # software WebGL draws its first frame fast
        scene.add_light_ambient("/lights/ambient", intensity=0.7)
        scene.add_light_directional("/lights/sun", intensity=2.2, position=(3.0, -4.0, 6.0))
        scene.add_mesh_trimesh("/frame", frame_mesh(robot))
        lo, hi = robot.box_min, robot.box_max
        scene.add_grid(
            "/floor",
            width=float(hi[0] - lo[0]),
            height=float(hi[1] - lo[1]),
            cell_size=0.5,
            section_size=1.0,
            position=((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, robot.floor_z),
        )
        for i, a in enumerate(robot.anchors_world):
            label_at = tuple(a + np.array([0.0, 0.0, 0.15]))
            scene.add_label(f"/anchors/{i}", f"anchor {i}", position=label_at)

        self.cables = scene.add_line_segments(
            "/cables",
            points=np.zeros((4, 2, 3)),
            colors=np.tile(SLACK_COLOR.astype(np.uint8), (4, 2, 1)),
            thickness=2.5,
            thickness_units="screen",
        )
        self.ee = scene.add_frame("/ee", show_axes=False)
        # drawn at 40 % scale: full size it would hide the half-metre paths it moves along
        scene.add_mesh_trimesh("/ee/camera", load_camera(), scale=0.4)

        self.paths = {
            name: scene.add_line_segments(
                f"/paths/{name}",
                points=np.zeros((CURVE_POINTS - 1, 2, 3)),
                colors=color,
                thickness=4.0,
                thickness_units="screen",
            )
            for name, color in _PATH_RGB.items()
        }
        self.ghosts = {
            name: scene.add_icosphere(
                f"/ghosts/{name}", radius=0.035, color=color, opacity=0.75, cast_shadow=False
            )
            for name, color in _PATH_RGB.items()
        }
        self.markers = {
            "start": scene.add_icosphere("/markers/start", radius=0.025, color=(20, 20, 20)),
            "goal": scene.add_icosphere("/markers/goal", radius=0.025, color=(200, 30, 160)),
        }
        self.marker_labels = {
            name: scene.add_label(f"/markers/{name}_label", name, anchor="bottom-left")
            for name in self.markers
        }
        box = ((lo[0], hi[0]), (lo[1], hi[1]), (robot.floor_z, -0.005))
        self.gizmos = {
            name: scene.add_transform_controls(
                f"/gizmos/{name}",
                scale=0.25,
                disable_rotations=True,
                translation_limits=box,
            )
            for name in ("start", "goal")
        }
        for name, gizmo in self.gizmos.items():
            gizmo.on_update(self._gizmo_callback(name, on_marker_moved))

    def _gizmo_callback(self, name: str, on_moved: Callable[[str, FloatArray, bool], None]):
        def callback(event: viser.TransformControlsEvent) -> None:
            finished = getattr(event, "phase", "end") == "end"
            on_moved(name, np.asarray(event.target.position, dtype=float), finished)

        return callback

    def set_endpoints(self, start: FloatArray, goal: FloatArray, move_gizmos: bool = True) -> None:
        """Put the markers (and, unless a gizmo is being dragged, the gizmos) on the points."""
        for name, p in (("start", start), ("goal", goal)):
            self.markers[name].position = tuple(p)
            self.marker_labels[name].position = tuple(np.asarray(p) + np.array([0.03, 0.0, 0.03]))
            if move_gizmos:
                self.gizmos[name].position = tuple(p)

    def set_path(self, name: str, points: FloatArray | None) -> None:
        """Draw a path through ``points`` (resampled to CURVE_POINTS), or hide it."""
        handle = self.paths[name]
        if points is None or len(points) < 2:
            handle.visible = False
            self.ghosts[name].visible = False
            return
        pts = resample_polyline(points, CURVE_POINTS)
        handle.points = np.stack([pts[:-1], pts[1:]], axis=1)
        handle.visible = True
        self.ghosts[name].visible = True

    def set_robot(self, p: FloatArray, tensions: FloatArray) -> None:
        """Move the cabled camera to ``p`` and colour its cables by tension."""
        self.ee.position = tuple(p)
        seg = np.stack([self.robot.anchors_world, np.tile(p, (4, 1))], axis=1)
        self.cables.points = seg
        colors = tension_colors(tensions, self.robot.tension_min, self.robot.tension_max)
        self.cables.colors = np.repeat(colors[:, None, :], 2, axis=1)

    def set_ghost(self, name: str, p: FloatArray) -> None:
        """Move a path's ghost."""
        self.ghosts[name].position = tuple(p)


def resample_polyline(points: FloatArray, n: int) -> FloatArray:
    """``n`` points evenly spaced in arc length along a polyline. Shape (n, 3)."""
    pts = np.asarray(points, dtype=float)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0.0:
        return np.tile(pts[0], (n, 1))
    q = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(q, s, pts[:, j]) for j in range(3)], axis=1)
