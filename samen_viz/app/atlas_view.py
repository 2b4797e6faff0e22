"""The app's Atlas tab: an atlas's points in the frame, coloured by a chosen column (its
map, ends and ticks: :func:`~samen_viz.atlas.colors.color_scale`), small and faded near the
planned move (:mod:`~samen_viz.app.atlas_fade`), the statically feasible workspace as a
translucent surface, and a click that makes a point the move to plan (and frames it).

Atlases are found under ``exports/atlases/`` (where ``samen-viz atlas --out`` can put them, and
where the tab's own coarse atlases go, under names the app makes) and at the folder given to
``samen-viz serve --atlas``; nothing a browser sends becomes a path. A coarse atlas is computed
on a Dask cluster of one worker process in the background, so the app keeps a core, with its
progress in the tab (:mod:`~samen_viz.app.atlas_coarse`).
"""

from __future__ import annotations

import dataclasses
import json
import threading
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import viser
from numpy.typing import NDArray

from samen_viz.app.atlas_coarse import CoarseAtlas
from samen_viz.app.atlas_fade import FADED_SIZE, Fade, fade_near, faded_colors
from samen_viz.app.atlas_pick import (
    SIZED_FOR,
    click_radius,
    metres_per_px,
    pick,
    point_radius,
)
from samen_viz.app.colormap import colorbar_html, colors_for
from samen_viz.app.view import whole_robot
from samen_viz.config import RobotParams
from samen_viz.present import ATLAS_METRICS, atlas_summary_lines, color_scale
from samen_viz.study.case import Case

if TYPE_CHECKING:  # pyarrow takes a quarter of a second to import: not before an atlas is
    from samen_viz.atlas.store import LoadedAtlas  # shown

FloatArray = NDArray[np.float64]

ATLAS_DIR = "atlases"
"""The folder under ``exports/`` where atlases are looked for and coarse ones written."""

NONE = "(none)"
"""The menu entry that shows no atlas."""

WHOLE_FRAME_CANVASES = ((1280, 720), SIZED_FOR, (640, 720), (450, 720))
"""The canvases [px] whose whole-frame view's camera the fade's lines of sight go to (the
view the atlas is shown in; its distance depends on the canvas's shape)."""

WORKSPACE_RGB = (70, 110, 150)
"""The feasible workspace's colour: a slate blue, greyer than the brachistochrone's and darker
than the scene's grey grid (over white at :data:`WORKSPACE_OPACITY`: a pale blue-grey)."""

WORKSPACE_OPACITY = 0.25
"""The feasible workspace's opacity: seen at once, the paths inside still plain through it."""


def find_atlases(root: Path, extra: Path | None = None) -> dict[str, Path]:
    """Atlases under ``root`` (one level) and at ``extra``, by menu label."""
    from samen_viz.atlas.store import ATLAS_JSON

    found: dict[str, Path] = {}
    if extra is not None:
        found[f"{extra.name} (--atlas)"] = extra
    if root.is_dir():
        for folder in sorted(root.iterdir()):
            if (folder / ATLAS_JSON).is_file():
                found[folder.name] = folder
    return found


def of_robot(record: dict, robot: RobotParams) -> bool:
    """Whether an atlas's ``atlas.json`` record was computed for ``robot``."""
    try:
        theirs = record["inputs"]["case"]["scenario"]["robot"]
    except (KeyError, TypeError):
        return False
    return theirs == json.loads(json.dumps(dataclasses.asdict(robot)))


class AtlasView:
    """The Atlas tab and its scene nodes."""

    def __init__(
        self,
        server: viser.ViserServer,
        tabs: viser.GuiTabGroupHandle,
        robot: RobotParams,
        exports: Path,
        case_of: Callable[[], Case],
        on_pick: Callable[[FloatArray, FloatArray, int, viser.ClientHandle | None], None],
        notify: Callable[[viser.ClientHandle | None, str, str, str | None], None],
        preload: Path | None = None,
        on_shown: Callable[[], None] | None = None,
    ) -> None:
        """Build the tab.

        Args:
            server: the viser server.
            tabs: the tab group to add the tab to.
            robot: the robot (its feasible workspace is drawn).
            exports: the app's export folder; atlases live in its ``atlases/``.
            case_of: the app's current case (the settings of a coarse atlas).
            on_pick: called with a point's start, goal, row index and the browser that
                clicked it (None: not a browser) when it is clicked.
            notify: shows a notification (client None: every browser).
            preload: an atlas folder to offer and show first (``serve --atlas``).
            on_shown: called after an atlas is drawn (the app shows the whole frame: an atlas
                spans it, the view of a move does not).
        """
        self._server = server
        self._robot = robot
        self._root = exports / ATLAS_DIR
        self._extra = preload
        self._on_pick = on_pick
        self._on_shown = on_shown
        self._notify = notify
        self._lock = threading.Lock()
        self._known: dict[str, Path] = {}
        self.atlas: LoadedAtlas | None = None
        """The atlas shown (None: none)."""
        self._goals = np.zeros((0, 3))
        self._starts = np.zeros((0, 3))
        self._radius = self._click = 0.1
        self._paths: list[FloatArray] = []  # the planned move's, which the points fade near
        self.fade = Fade.none(0)
        """How faded each point of the atlas shown is (near the planned move)."""
        self._points: viser.BatchedMeshHandle | None = None  # invisible: they take the clicks
        self._vivid: viser.PointCloudHandle | None = None  # what is seen: the points as they
        self._faded: viser.PointCloudHandle | None = None  # are, and those near the move
        self._surface: viser.MeshHandle | None = None
        gui = server.gui
        labels = tuple(m.label for m in ATLAS_METRICS.values())
        with tabs.add_tab("Atlas"):
            self.status = gui.add_markdown(
                "No atlas shown. Make one with `samen-viz atlas --out exports/atlases/NAME` "
                "and pick it here, or compute a coarse one below."
            )
            self.choice = gui.add_dropdown("atlas", options=(NONE,), initial_value=NONE)
            self.look = gui.add_button("Look for atlases", hint=f"in exports/{ATLAS_DIR}/")
            self.metric = gui.add_dropdown("colour by", options=labels, initial_value=labels[0])
            self.show_points = gui.add_checkbox("points", initial_value=True)
            self.show_surface = gui.add_checkbox(
                "feasible workspace", initial_value=False, hint="where the robot can hang at rest"
            )
            self.colorbar = gui.add_html("")
            self.summary = gui.add_markdown("")
            self.coarse = CoarseAtlas(
                gui, lambda: self._root, case_of, notify, on_done=self._on_computed
            )
            """The coarse atlas: its grid, button, progress and thread."""
        self.choice.on_update(lambda _e: self._on_choice())
        self.look.on_click(lambda _e: self.refresh())
        self.metric.on_update(lambda _e: self._recolor())
        self.show_points.on_update(lambda _e: self._set_visible())
        self.show_surface.on_update(lambda _e: self._on_surface())
        self.refresh(select=preload is not None)

    # --- loading ----------------------------------------------------------------------------

    def refresh(self, select: bool = False) -> None:
        """Look for atlases again (and show the ``--atlas`` one when ``select``)."""
        self._known = find_atlases(self._root, self._extra)
        current = self.choice.value if self.choice.value in self._known else NONE
        self.choice.options = (NONE, *self._known)
        if select and self._extra is not None:
            current = next(iter(self._known))
        self.choice.value = current
        if select:
            self._on_choice()

    def _on_choice(self) -> None:
        label = self.choice.value
        if label == NONE or label not in self._known:  # a browser can send anything
            self.show(None)
            return
        if self.atlas is not None and self.atlas.folder == self._known[label]:
            return  # shown already
        from samen_viz.atlas.store import AtlasFolderError, load_atlas

        try:
            self.show(load_atlas(self._known[label]))
        except AtlasFolderError as exc:
            self._notify(None, "Cannot show this atlas", str(exc), "red")
            # the menu shows what is on screen, not the atlas that could not be shown
            shown = self.atlas.folder if self.atlas is not None else None
            self.choice.value = next((k for k, v in self._known.items() if v == shown), NONE)

    def set_robot(self, robot: RobotParams) -> None:
        """Another robot is drawn: its feasible workspace (made again when next shown), and
        no atlas of another robot on it (hidden, and the tab says so)."""
        with self._lock:
            if robot == self._robot:
                return
            self._robot = robot
            if self._surface is not None:
                self._surface.remove()
                self._surface = None
        if self.show_surface.value:
            self._on_surface()
        atlas = self.atlas
        if atlas is not None and not of_robot(atlas.record, robot):
            self.show(None)
            self.choice.value = NONE
            self.status.content = (
                f"The atlas **{atlas.folder.name}** was computed for another robot: hidden."
            )

    def show(self, atlas: LoadedAtlas | None) -> None:
        """Show an atlas (None: hide the points); one of another robot is refused, and the
        tab says so."""
        if atlas is not None and not of_robot(atlas.record, self._robot):
            self.show(None)
            self.status.content = (
                f"The atlas **{atlas.folder.name}** was computed for another robot than the one "
                "shown: not shown (switch to its robot in the Robot tab first)."
            )
            return
        with self._lock:
            self.atlas = atlas
            if atlas is None:
                self._goals = self._starts = np.zeros((0, 3))
                self.fade = Fade.none(0)
                self._remove_points()
                self.colorbar.content = ""
                self.summary.content = ""
                self.status.content = "No atlas shown."
                return
            self._goals = np.stack([atlas.column(f"goal_{a}_m") for a in "xyz"], axis=1)
            self._starts = np.stack([atlas.column(f"start_{a}_m") for a in "xyz"], axis=1)
            view = whole_robot(self._robot, *SIZED_FOR)
            self._radius = point_radius(self._goals, metres_per_px(view, SIZED_FOR[1]))
            self._click = click_radius(self._goals, self._radius)
            self.fade = self._fade()
            self._remove_points()  # a new atlas: new points
            inputs = atlas.record["inputs"]
            sc = inputs["case"]["scenario"]
            self.status.content = (
                f"**{atlas.folder.name}**: {atlas.table.num_rows} points, ε = {sc['eps']:g}, "
                f"{sc['nodes']} nodes. Click a point to plan its move; *Show the whole "
                "robot* (View & export) brings every point into view."
            )
            self.summary.content = "\n".join(
                f"- {line}" for line in atlas_summary_lines(atlas.record["summary"])
            )
            self._draw_points()
        if self._on_shown is not None:
            self._on_shown()

    def _metric(self):
        label = self.metric.value
        return next((m for m in ATLAS_METRICS.values() if m.label == label), None)

    @property
    def radius(self) -> float:
        """The drawn radius of the points as they are [m] (faded ones: half of it)."""
        return self._radius

    def set_move(self, paths: list[FloatArray]) -> None:
        """The planned move's paths (each (K, 3) [m]): the points fade near them."""
        with self._lock:
            self._paths = [np.asarray(p, dtype=float) for p in paths]
            if self.atlas is None:
                return
            self.fade = self._fade()
            self._draw_points()

    def _fade(self) -> Fade:
        eyes = [whole_robot(self._robot, *size).eye for size in WHOLE_FRAME_CANVASES]
        return fade_near(self._goals, self._paths, self._radius, eyes)

    def _draw_points(self) -> None:
        atlas, metric = self.atlas, self._metric()
        if atlas is None or metric is None:
            return
        values = atlas.column(metric.column) * metric.scale
        scale = color_scale(values, metric)
        colors = colors_for(values, scale)
        self.colorbar.content = colorbar_html(metric, scale, int(np.sum(~np.isfinite(values))))
        shown = bool(self.show_points.value)
        fade, scene = self.fade, self._server.scene
        for handle in (self._vivid, self._faded):
            if handle is not None:
                handle.remove()
        # The colours as point clouds, unlit and flat, so that they are the colour bar's
        # exactly (lit balls came out lighter and shifted in hue); made again when the move
        # changes which points are faded (a handle keeps its number of points)
        self._vivid = scene.add_point_cloud(
            "/atlas/colours",
            points=self._goals[fade.vivid].astype(np.float32).reshape(-1, 3),
            colors=colors[fade.vivid].reshape(-1, 3),
            point_size=self._radius,  # viser draws a point's radius at its size, in metres
            point_shape="circle",
            point_shading="flat",
            precision="float32",
            visible=shown,
        )
        self._faded = scene.add_point_cloud(
            "/atlas/faded",
            points=self._goals[fade.faded].astype(np.float32).reshape(-1, 3),
            colors=faded_colors(colors[fade.faded], fade.amount[fade.faded]).reshape(-1, 3),
            point_size=FADED_SIZE * self._radius,
            point_shape="circle",
            point_shading="flat",
            precision="float32",
            visible=shown,
        )
        if self._points is not None:
            return
        # invisible balls over them take the clicks (a point cloud cannot be clicked in
        # viser 1.1), larger than the dots so that a dot is easy to hit
        import trimesh  # slow to import: not on a launch's path

        n = len(self._goals)
        ball = trimesh.creation.icosphere(subdivisions=1, radius=self._click)
        self._points = scene.add_batched_meshes_simple(
            "/atlas/points",
            np.asarray(ball.vertices, dtype=np.float32),
            np.asarray(ball.faces, dtype=np.uint32),
            batched_wxyzs=np.tile(np.array([1.0, 0.0, 0.0, 0.0], dtype=np.float32), (n, 1)),
            batched_positions=self._goals.astype(np.float32),
            lod="off",
            opacity=0.0,
            cast_shadow=False,
            receive_shadow=False,
            visible=shown,
        )
        self._points.on_click(self._on_click)

    def _remove_points(self) -> None:
        for handle in (self._points, self._vivid, self._faded):
            if handle is not None:
                handle.remove()
        self._points = self._vivid = self._faded = None

    def _recolor(self) -> None:
        with self._lock:
            self._draw_points()

    def _set_visible(self) -> None:
        for handle in (self._points, self._vivid, self._faded):
            if handle is not None:
                handle.visible = bool(self.show_points.value)

    # --- the feasible workspace -------------------------------------------------------------

    def _on_surface(self) -> None:
        if not self.show_surface.value:
            if self._surface is not None:
                self._surface.visible = False
            return
        if self._surface is None:
            from samen_viz.workspace import feasible_workspace

            mesh = feasible_workspace(self._robot).mesh  # ~0.5 s, once
            lo, hi = self._robot.box_min, self._robot.box_max
            share = mesh.volume / float(np.prod(hi - lo))
            self.show_surface.hint = (
                f"where the robot can hang at rest: {100 * share:.0f} % of the frame's box"
            )
            self._surface = self._server.scene.add_mesh_simple(
                "/atlas/workspace",
                np.asarray(mesh.vertices, dtype=np.float32),
                np.asarray(mesh.faces, dtype=np.uint32),
                color=WORKSPACE_RGB,
                opacity=WORKSPACE_OPACITY,
                side="double",
                flat_shading=False,
                cast_shadow=False,
                receive_shadow=False,
            )
        self._surface.visible = True

    # --- picking ----------------------------------------------------------------------------

    def _on_click(self, event: viser.SceneNodePointerEvent) -> None:
        with self._lock:
            goals, radius, shown = self._goals, self._click, ~self.fade.hidden
        i = event.instance_index
        if i is None or not 0 <= i < len(goals) or not shown[i]:  # a hidden point: not it
            origin, direction = np.array(event.ray_origin), np.array(event.ray_direction)
            i = pick(goals, origin, direction, radius, allowed=shown)
        if i is None:
            return
        self.pick_index(i, event.client)

    def pick_index(self, i: int, client: viser.ClientHandle | None = None) -> None:
        """Make point ``i`` of the atlas shown the move to plan (``client``: the browser that
        clicked it, whose view then frames the move)."""
        with self._lock:
            if not 0 <= i < len(self._goals):
                return
            start, goal = self._starts[i], self._goals[i]
        self._on_pick(start, goal, i, client)

    # --- a coarse atlas, computed -----------------------------------------------------------

    @property
    def computed(self) -> Path | None:
        """The folder of the last coarse atlas the tab computed."""
        return self.coarse.computed

    def _on_computed(self, out: Path) -> None:
        self.refresh()
        self.choice.value = out.name  # runs _on_choice

    def stop(self) -> None:
        """Stop a coarse atlas being computed (its chunks written are kept)."""
        self.coarse.stop()


__all__ = ["ATLAS_DIR", "AtlasView", "find_atlases", "of_robot"]
