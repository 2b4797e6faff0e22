"""The 3-D scene: frame, floor, cables coloured by tension (over the shown run's range), the
camera, the start and goal — and a shot's inner points, a stop a solid cube, a pass a wire
sphere, each labelled with its place — with one small gizmo (on the point being edited), the
three paths with their racing ghosts, and the followed run as tracked, its error magnified.
Everything is added once (the inner points' markers for the most a shot may have, hidden
until used); updates move handles or replace their points. Sizes follow the motion: a
half-metre move gets centimetre markers."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import viser
from numpy.typing import NDArray

from samen_viz.app.meshes import FRAME_COLOR, camera_glb, frame_mesh
from samen_viz.app.view import MIN_EXTENT
from samen_viz.config import MAX_SHOT_POINTS, RobotParams, Waypoint
from samen_viz.present import PATH_STYLES, TRACKED_COLOR, TRACKED_DASH
from samen_viz.present.tension_scale import TensionScale, tension_map, tension_scale

FloatArray = NDArray[np.float64]


_PATH_RGB = {name: style.rgb for name, style in PATH_STYLES.items()}

CURVE_POINTS = 200
"""Points of every path polyline (fixed, so line-segment handles keep their size)."""

CHORD_PX = 800.0
"""How long a move's chord is drawn in the framed view, nominally [px]: a dash pattern's
pixels become metres along a path at this scale (the view frames every move alike)."""

REFERENCE_MOVE = 0.574
"""Length of the move the markers are sized for (the paper preset's chord) [m]."""


def frame_size(robot: RobotParams) -> float:
    """The frame's longer side over the paper's 12 m: how much larger the floor's grid cells
    and the anchors' labels are drawn (1 for the paper's frame)."""
    return float(np.max(np.ptp(robot.anchors_world[:, :2], axis=0))) / 12.0


GIZMO_SCALE = 0.05
"""Size of the endpoint gizmo at the paper preset's move (viser's transform-controls scale)."""

CAMERA_SCALE = 0.12
"""The camera mesh drawn at an eighth of its size (its 24 cm body would hide a half-metre
move)."""

STOP_RGB = (70, 70, 70)
"""A shot's stop: a solid dark cube (the camera halts there)."""

PASS_RGB = (0, 158, 115)
"""A shot's pass: a wire sphere in Okabe–Ito's bluish green (the camera flies through); no
path's colour."""

TRACKED_RGB = tuple(int(TRACKED_COLOR[i : i + 2], 16) for i in (1, 3, 5))
"""Colour of the tracked path (a neutral grey: apart from the three paths' colours)."""

LINE_PX = {"cables": 4.5, "paths": 3.5, "tracked": 2.0}  # the tracked path thinner
"""Line widths on screen [px] (a picture with more pixels than the screen scales them)."""

SLACK_COLOR = tension_map(0.0)[0].astype(float)
"""A cable's colour at the least tension of the scale (light grey)."""
LIMIT_COLOR = tension_map(1.0)[0].astype(float)
"""A cable's colour at the greatest tension of the scale (dark magenta)."""


def tension_colors(tensions: FloatArray, lo: float, hi: float) -> NDArray[np.uint8]:
    """Cable colours on :data:`~samen_viz.present.tension_scale.TENSION_MAP`, ``lo`` its first
    colour and ``hi`` its last (the shown run's least and greatest tension; beyond them, the
    ends). Shape (4, 3)."""
    return TensionScale(lo, hi, lo, hi).colors(tensions)


def gizmo_box(robot: RobotParams) -> tuple[tuple[float, float], ...]:
    """The gizmos' translation limits: the robot's box, stopping 5 mm under the lowest anchor
    (the fields accept 1 mm under it) [m]."""
    lo, hi = robot.box_min, robot.box_max
    return ((lo[0], hi[0]), (lo[1], hi[1]), (robot.floor_z, robot.top_z - 0.005))


def marker_scale(start: FloatArray, goal: FloatArray, via: FloatArray | None = None) -> float:
    """How big the markers, ghosts, gizmo and camera are drawn: 1 at the paper's move, in
    proportion to the move's length (a shot's: the diagonal of its points' box, ``via`` its
    inner points), so that they look the same in every move's framed view — a move shorter
    than the view frames (``view.MIN_EXTENT``) as that long."""
    points = np.vstack([np.reshape(start, (1, 3)), np.reshape(goal, (1, 3))])
    if via is not None and len(via):
        points = np.vstack([points, np.reshape(via, (-1, 3))])
    length = float(np.linalg.norm(np.ptp(points, axis=0)))
    return max(length, MIN_EXTENT) / REFERENCE_MOVE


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
        self.tensions = tension_scale(None, robot.tension_min, robot.tension_max)
        """What the cables' colours span (:meth:`set_tension_scale`)."""
        scene = server.scene
        scene.set_up_direction("+z")
        scene.configure_environment_map(hdri=None)  # software WebGL draws its first frame fast
        # no shadow maps: nothing here needs them, and in software WebGL they halve the frame
        # rate of a racing scene (2.4 → 4.5 frames a second in headless Chromium)
        scene.configure_default_lights(enabled=True, cast_shadow=False)
        scene.add_light_ambient("/lights/ambient", intensity=0.7)
        scene.add_light_directional("/lights/sun", intensity=2.2, position=(3.0, -4.0, 6.0))
        self._draw_frame(robot)

        self.cables = scene.add_line_segments(
            "/cables",
            points=np.zeros((4, 2, 3)),
            colors=np.tile(SLACK_COLOR.astype(np.uint8), (4, 2, 1)),
            thickness=LINE_PX["cables"],
            thickness_units="screen",
        )
        self.ee = scene.add_frame("/ee", show_axes=False)
        self.camera = scene.add_glb("/ee/camera", camera_glb(), scale=CAMERA_SCALE)

        self.paths = {
            name: scene.add_line_segments(
                f"/paths/{name}",
                points=np.zeros((CURVE_POINTS - 1, 2, 3)),
                colors=color,
                thickness=LINE_PX["paths"],
                thickness_units="screen",
            )
            for name, color in _PATH_RGB.items()
        }
        self.tracked = scene.add_line_segments(
            "/tracked",
            points=np.zeros((CURVE_POINTS - 1, 2, 3)),
            colors=TRACKED_RGB,
            thickness=LINE_PX["tracked"],
            thickness_units="screen",
        )
        self.ghosts = {
            name: scene.add_icosphere(
                f"/ghosts/{name}", radius=0.004, color=color, opacity=0.9, cast_shadow=False
            )
            for name, color in _PATH_RGB.items()
        }
        self.markers = {
            "start": scene.add_icosphere("/markers/start", radius=0.003, color=(20, 20, 20)),
            "goal": scene.add_icosphere("/markers/goal", radius=0.003, color=(200, 30, 160)),
        }
        self.marker_labels = {
            name: scene.add_label(f"/markers/{name}_label", name, anchor="center-center")
            for name in self.markers
        }
        inner = range(MAX_SHOT_POINTS - 2)
        self.stops = [
            scene.add_box(f"/shot/stop{j}", color=STOP_RGB, dimensions=(0.006,) * 3, visible=False)
            for j in inner
        ]
        """A shot's inner point j as a stop (a cube), hidden unless it is one."""
        self.passes = [
            scene.add_icosphere(
                f"/shot/pass{j}",
                radius=0.0045,
                color=PASS_RGB,
                subdivisions=1,
                wireframe=True,
                visible=False,
            )
            for j in inner
        ]
        """A shot's inner point j as a pass (a wire sphere), hidden unless it is one."""
        self.point_labels = [
            scene.add_label(f"/shot/label{j}", "", anchor="center-center", visible=False)
            for j in inner
        ]
        """Each inner point's label: its place and kind ("2 pass")."""
        self.via: tuple[Waypoint, ...] = ()
        """The inner points drawn."""
        self.point_index: int | None = None
        """The inner point (index into ``via``) the "point" gizmo drags; None: none."""
        box = gizmo_box(robot)
        self.gizmos = {
            name: scene.add_transform_controls(
                f"/gizmos/{name}",
                scale=GIZMO_SCALE,
                line_width=1.5,
                disable_rotations=True,
                translation_limits=box,
                visible=name == "goal",
            )
            for name in ("start", "goal", "point")
        }
        """The gizmos of the start, the goal and the shot's inner point being edited."""
        self.active_gizmo: str | None = "goal"
        for name, gizmo in self.gizmos.items():
            gizmo.on_update(self._gizmo_callback(name, on_marker_moved))

    def set_robot_model(self, robot: RobotParams) -> None:
        """Draw another robot: its frame, floor and anchor labels replace the old ones (viser
        replaces a node added again under its name), the gizmos stay in its box, and the
        cables are drawn from its anchors from now on."""
        self.robot = robot
        self.tensions = tension_scale(None, robot.tension_min, robot.tension_max)
        self._draw_frame(robot)
        for gizmo in self.gizmos.values():
            gizmo.translation_limits = gizmo_box(robot)

    def _draw_frame(self, robot: RobotParams) -> None:
        """The frame's mesh, the floor's grid and the anchors' labels of ``robot``."""
        scene = self.server.scene
        frame = frame_mesh(robot)
        self.frame = scene.add_mesh_simple(
            "/frame", frame.vertices, frame.faces, color=FRAME_COLOR, flat_shading=True
        )
        lo, hi = robot.box_min, robot.box_max
        size = frame_size(robot)  # the paper's 12 m frame: 1
        self.floor = scene.add_grid(
            "/floor",
            width=float(hi[0] - lo[0]),
            height=float(hi[1] - lo[1]),
            cell_size=0.5 * size,
            section_size=1.0 * size,
            position=((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, robot.floor_z),
        )
        self.anchor_labels = [  # short labels, above the corners
            scene.add_label(
                f"/anchors/{i}", f"A{i}", position=tuple(a + np.array([0.0, 0.0, 0.25 * size]))
            )
            for i, a in enumerate(robot.anchors_world)
        ]

    def show_gizmo(self, name: str | None) -> None:
        """Show the gizmo of one endpoint (``"start"``, ``"goal"``), of the inner point being
        edited (``"point"``: :meth:`select_point`), or none."""
        self.active_gizmo = name
        for key, gizmo in self.gizmos.items():
            gizmo.visible = key == name

    def select_point(self, index: int | None, move_gizmo: bool = True) -> None:
        """The "point" gizmo drags inner point ``index`` (into ``via``) from now on, and
        stands on it (unless ``move_gizmo`` is False: it is being dragged); None: no inner
        point."""
        self.point_index = index
        if index is not None and index < len(self.via) and move_gizmo:
            self.gizmos["point"].position = tuple(self.via[index].point)

    def hide_for_export(self, pixel_scale: float = 1.0) -> Callable[[], None]:
        """Hide what is only for editing (the gizmo) and widen the lines ``pixel_scale`` times
        (a picture at twice the screen's pixels draws them as wide as the screen does);
        returns the function that puts both back."""
        active = self.active_gizmo
        for gizmo in self.gizmos.values():
            gizmo.visible = False
        lines = {
            "cables": [self.cables],
            "paths": list(self.paths.values()),
            "tracked": [self.tracked],
        }
        for kind, handles in lines.items():
            for h in handles:
                h.thickness = LINE_PX[kind] * pixel_scale

        def restore() -> None:
            for kind, handles in lines.items():
                for h in handles:
                    h.thickness = LINE_PX[kind]
            self.show_gizmo(active)

        return restore

    def size_for(self, start: FloatArray, goal: FloatArray, via: FloatArray | None = None) -> None:
        """Scale the markers, ghosts, gizmos and camera to the motion (:func:`marker_scale`)."""
        k = marker_scale(start, goal, via)
        for handle in (*self.ghosts.values(), *self.markers.values(), *self.stops, *self.passes):
            handle.scale = k
        for gizmo in self.gizmos.values():
            gizmo.scale = GIZMO_SCALE * k
        self.camera.scale = CAMERA_SCALE * k

    def _gizmo_callback(self, name: str, on_moved: Callable[[str, FloatArray, bool], None]):
        # on viser's event loop, so the drag's positions arrive in order (``on_moved`` must
        # not block: the app queues them)
        async def callback(event: viser.TransformControlsEvent) -> None:
            finished = getattr(event, "phase", "end") == "end"
            on_moved(name, np.asarray(event.target.position, dtype=float), finished)

        return callback

    def set_endpoints(
        self,
        start: FloatArray,
        goal: FloatArray,
        move_gizmos: bool = True,
        via: tuple[Waypoint, ...] = (),
    ) -> None:
        """Put the markers (and, unless a gizmo is being dragged, the gizmos) on the points —
        a shot's inner points ``via`` too, a stop's cube or a pass's sphere with its place —
        each end's label beyond its point, away from the next one (off the paths)."""
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        inner = np.array([w.point for w in via], dtype=float).reshape(-1, 3)
        points = np.vstack([start, inner, goal])
        k = marker_scale(start, goal, inner)
        gap = 0.025 * k
        for name, p, nxt in (("start", start, points[1]), ("goal", goal, points[-2])):
            away = p - nxt
            away = away / max(float(np.linalg.norm(away)), 1e-9)
            self.markers[name].position = tuple(p)
            self.marker_labels[name].position = tuple(p + gap * away)
            if move_gizmos:
                self.gizmos[name].position = tuple(p)
        self.via = tuple(via)
        for j, (stop, passing, label) in enumerate(
            zip(self.stops, self.passes, self.point_labels, strict=True)
        ):
            shown = j < len(via)
            if shown:
                p = inner[j]
                marker, other = (passing, stop) if via[j].passes else (stop, passing)
                marker.position = tuple(p)
                marker.visible, other.visible = True, False
                label.text = f"{j + 2} {'pass' if via[j].passes else 'stop'}"
                label.position = tuple(p + np.array([0.0, 0.0, gap]))
                label.visible = True
            elif label.visible or stop.visible or passing.visible:
                stop.visible = passing.visible = label.visible = False
        index = self.point_index
        if index is not None and index >= len(via):
            self.point_index = index = None
        if move_gizmos and index is not None:
            self.gizmos["point"].position = tuple(inner[index])
        self.size_for(start, goal, inner)

    def set_path(self, name: str, points: FloatArray | None) -> None:
        """Draw a path through ``points`` in its dash pattern (CURVE_POINTS − 1 segments,
        always), or hide it."""
        handle = self.paths[name]
        if points is None or len(points) < 2:
            handle.visible = False
            self.ghosts[name].visible = False
            return
        handle.points = dashed_segments(points, PATH_STYLES[name].dash, CURVE_POINTS - 1)
        handle.visible = True
        self.ghosts[name].visible = True

    def set_robot(self, p: FloatArray, tensions: FloatArray) -> None:
        """Move the cabled camera to ``p`` and colour its cables by tension."""
        self.ee.position = tuple(p)
        seg = np.stack([self.robot.anchors_world, np.tile(p, (4, 1))], axis=1)
        self.cables.points = seg
        colors = self.tensions.colors(tensions)
        self.cables.colors = np.repeat(colors[:, None, :], 2, axis=1)

    def set_tension_scale(self, scale: TensionScale) -> None:
        """Colour the cables on ``scale`` from the next :meth:`set_robot` on (the shown run's
        tensions; the legend shows the same scale)."""
        self.tensions = scale

    def set_ghost(self, name: str, p: FloatArray) -> None:
        """Move a path's ghost."""
        self.ghosts[name].position = tuple(p)

    def set_tracked(
        self, reference: FloatArray | None, actual: FloatArray | None, gain: float
    ) -> None:
        """Draw the run as tracked with its error from the reference magnified ``gain``
        times, p_ref + gain (p − p_ref) (the legend in the panel says so), dotted, thin and
        grey (no path's look); hide it without a run."""
        if reference is None or actual is None or len(actual) < 2:
            self.tracked.visible = False
            return
        shown = reference + gain * (actual - reference)
        self.tracked.points = dashed_segments(shown, TRACKED_DASH, CURVE_POINTS - 1)
        self.tracked.visible = True


def _arc(points: FloatArray) -> FloatArray:
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(seg)])


def dash_intervals(points: FloatArray, dash: tuple[float, ...], most: int) -> FloatArray:
    """The drawn ("on") stretches of a polyline in ``dash`` (on/off lengths [px], () solid),
    as arc-length intervals [m] (K, 2), K ≤ ``most``: the pattern's pixels are metres at
    :data:`CHORD_PX` over the polyline's chord, stretched so that the line starts and ends
    drawn."""
    pts = np.asarray(points, dtype=float)
    s = _arc(pts)
    total = float(s[-1])
    if not dash or total <= 0.0:
        return np.array([[0.0, total]])
    chord = float(np.linalg.norm(pts[-1] - pts[0])) or total
    period = float(sum(dash))
    ons = len(dash[::2])
    periods = max(1, min(round(total / (period * chord / CHORD_PX)), most // ons))
    unit = total / (periods * period - dash[-1])  # [m / px]: the last gap dropped
    starts = np.concatenate([[0.0], np.cumsum(dash)[:-1]])
    on = [(k * period + a, k * period + a + d) for k in range(periods) for a, d in
          zip(starts[::2], dash[::2], strict=True)]  # fmt: skip
    return np.clip(np.array(on) * unit, 0.0, total)


def dashed_segments(points: FloatArray, dash: tuple[float, ...], n: int) -> FloatArray:
    """Exactly ``n`` line segments (n, 2, 3) that draw a polyline in ``dash`` (viser's lines
    have no dash): each drawn stretch (:func:`dash_intervals`) split into short segments, in
    proportion to its length, at least one each. Solid: the polyline resampled to n + 1
    points evenly spaced in arc length."""
    pts = np.asarray(points, dtype=float)
    s = _arc(pts)
    on = dash_intervals(pts, dash, n)
    length = on[:, 1] - on[:, 0]
    share = (n - len(on)) * length / max(float(length.sum()), 1e-300)
    counts = 1 + np.floor(share).astype(int)
    left = n - int(counts.sum())  # largest remainders first
    counts[np.argsort(-(share - np.floor(share)), kind="stable")[:left]] += 1
    j = np.repeat(np.arange(len(on)), counts)
    k = np.concatenate([np.arange(c) for c in counts])
    step = length[j] / counts[j]
    a = on[j, 0] + k * step
    ends = np.stack([a, a + step], axis=1)  # (n, 2) arc lengths
    return np.stack([np.interp(ends, s, pts[:, i]) for i in range(3)], axis=-1)


def on_dashes(points: FloatArray, dash: tuple[float, ...], n: int, margin: float = 0.25):
    """Which points of a polyline lie on its drawn stretches when drawn with
    :func:`dashed_segments` (n segments), at least ``margin`` of a stretch from its ends
    (every point of a solid line)."""
    pts = np.asarray(points, dtype=float)
    s = _arc(pts)
    on = dash_intervals(pts, dash, n)
    pad = margin * (on[:, 1] - on[:, 0]) if dash else np.zeros(len(on))
    lo, hi = on[:, 0] + pad, on[:, 1] - pad
    return np.any((s[:, None] >= lo) & (s[:, None] <= hi), axis=1)


def resample_polyline(points: FloatArray, n: int) -> FloatArray:
    """``n`` points evenly spaced in arc length along a polyline. Shape (n, 3)."""
    pts = np.asarray(points, dtype=float)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0.0:
        return np.tile(pts[0], (n, 1))
    q = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(q, s, pts[:, j]) for j in range(3)], axis=1)
