"""The exporter: the Screenshot, Results (JSON), Recording (HTML) and Cable commands (CSV)
buttons.

Exports are what a browser sees: its camera, the gizmo hidden, lines as wide as on screen.
One export is made at a time (a render waits on the browser, and a flood of clicks would
otherwise hold every one of viser's callback threads); each is within the export budget, is
written under the exports folder with a name of the app's own, and is sent to the browser.
"""

from __future__ import annotations

import io
import threading
from collections.abc import Callable
from pathlib import Path

import numpy as np
import viser

from samen_viz.app import notices
from samen_viz.app.cameras import Cameras, client_view
from samen_viz.app.engine import Snapshot
from samen_viz.app.export import EXPORTS, ExportBudget, results_json, write_bytes
from samen_viz.app.panel import Panel, tracked_words
from samen_viz.app.picture import BACKGROUNDS, caption_lines, picture
from samen_viz.app.race import Race
from samen_viz.app.recording import record_camera, with_legend
from samen_viz.app.scene import SceneView
from samen_viz.app.view import View
from samen_viz.errors import SamenVizError
from samen_viz.validate import check_number
from samen_viz.winch import winch_commands

RENDER_TIMEOUT_S = 20.0
"""Longest wait for a browser to render a screenshot [s]."""

SHOT_PX = (64, 4096)
"""Smallest and largest side of a screenshot [px] (as the command line allows)."""

SHOT_SIZES = {"1280 × 720": (1280, 720), "1920 × 1080": (1920, 1080)}
"""The fixed picture sizes of the panel's menu [px]."""


class Exporter:
    """The export buttons and what they make."""

    def __init__(
        self,
        server: viser.ViserServer,
        panel: Panel,
        scene: SceneView,
        cameras: Cameras,
        race: Race,
        latest: Callable[[], Snapshot | None],
        exports: Path = EXPORTS,
    ) -> None:
        """Wire the panel's export buttons; files go under ``exports``."""
        self.server, self.panel, self.scene = server, panel, scene
        self._cameras, self._race, self._latest = cameras, race, latest
        self.exports = exports
        """Where files are written."""
        self.budget = ExportBudget()
        """How often and how much may be exported."""
        self._busy = threading.Lock()
        panel.screenshot.on_click(lambda e: self.screenshot(e.client))
        panel.export_json.on_click(lambda e: self.results(e.client))
        panel.export_html.on_click(lambda e: self.recording(e.client))
        panel.export_cables.on_click(lambda e: self.cables(e.client))

    # --- the buttons --------------------------------------------------------------------------

    def screenshot(self, client: viser.ClientHandle | None) -> None:
        """Render the browser's view at the panel's size and send it as a PNG."""
        if client is None:
            return
        try:
            width, height = self.shot_size(client)
            self.budget.check()
        except SamenVizError as exc:
            notices.notify(client, "Screenshot refused", str(exc), color="red")
            return
        if not self._busy.acquire(blocking=False):
            notices.notify(
                client, "Screenshot refused", "another export is being made", color="red"
            )
            return
        try:
            img = self.render_picture(client, width, height)
        except Exception as exc:  # no WebGL, a closed tab, a timeout
            notices.notify(client, "Screenshot failed", str(exc) or type(exc).__name__, color="red")
            return
        finally:
            self._busy.release()
        buf = io.BytesIO()
        img.save(buf, format="PNG")
        self.save(client, "screenshot", "png", buf.getvalue(), f"{img.width} × {img.height} px")

    def results(self, client: viser.ClientHandle | None) -> None:
        """Send every number of the shown result as JSON."""
        snap = self._latest()
        if snap is None or client is None:
            return
        data = results_json(snap.plan.to_dict(snap.case), snap.track.to_dict())
        self.save(client, "results", "json", data)

    def cables(self, client: viser.ClientHandle | None) -> None:
        """Send the winch commands of the followed path, as planned, as CSV (one row per
        1 ms sample: cable lengths, rates, tensions, torques, drum angles)."""
        snap = self._latest()
        if snap is None or client is None:
            return
        name, _ = self.panel.followed
        path = snap.plan.paths.get(name)
        if path is None or path.trajectory is None:
            why = (path.reason if path is not None else None) or "not planned"
            notices.notify(client, "No cable commands", f"{name} has no motion: {why}", color="red")
            return
        commands = winch_commands(snap.plan.scenario.robot, path.trajectory, name)
        self.save(client, "cables", "csv", commands.to_csv().encode())

    def recording(self, client: viser.ClientHandle | None) -> None:
        """Send one lap of the race, seen from the browser's camera, as an offline page."""
        if client is None:
            return
        try:
            self.budget.check()
        except SamenVizError as exc:
            notices.notify(client, "Recording refused", str(exc), color="red")
            return
        if not self._busy.acquire(blocking=False):
            notices.notify(client, "Recording refused", "another export is being made", color="red")
            return
        try:
            html = self.record_html(view=client_view(client))
        finally:
            self._busy.release()
        if html is not None:
            self.save(client, "race", "html", html.encode())

    # --- what they make -----------------------------------------------------------------------

    def shot_size(self, client: viser.ClientHandle) -> tuple[int, int]:
        """The picture size the panel asks for [px] (checked: a browser can send anything).

        Raises:
            InvalidParameterError: for a custom size outside ``SHOT_PX`` or not whole.
        """
        choice = self.panel.shot_size.value
        if choice in SHOT_SIZES:
            return SHOT_SIZES[choice]
        if choice == "custom":
            return (
                _pixels("width", self.panel.shot_width.value),
                _pixels("height", self.panel.shot_height.value),
            )
        # as on screen, at twice the canvas's own pixels (not the fewer viser draws while
        # frames are slow), within the largest
        w, h = self._cameras.canvas_of(client)
        k = min(2.0, SHOT_PX[1] / max(w, h))
        return _pixels("width", round(w * k)), _pixels("height", round(h * k))

    def render_picture(
        self, client: viser.ClientHandle, width: int, height: int, pixel_scale: float | None = None
    ):
        """The browser's view at ``width`` × ``height`` [px], the gizmo hidden, as the picture
        to keep (background and caption as the panel says); lines ``pixel_scale`` times as
        wide as on screen (by default the picture's height over the canvas's). The Screenshot
        button and ``samen-viz screenshot`` (``app.browser.screenshot``) both render here.

        Raises:
            Exception: what the render raises (no WebGL, a closed tab, a timeout).
        """
        if pixel_scale is None:
            pixel_scale = height / self._cameras.canvas_of(client)[1]
        show_again = self.scene.hide_for_export(pixel_scale)
        try:
            image = client.get_render(
                height=height, width=width, transport_format="png", timeout=RENDER_TIMEOUT_S
            )
        finally:
            show_again()
        snap = self._latest()
        background = self.panel.background.value
        return picture(
            np.asarray(image, dtype=np.uint8),
            snap.plan if snap is not None else None,
            background if background in BACKGROUNDS else "white",
            bool(self.panel.caption.value),
            tracked_words(self.panel),
        )

    def record_html(self, fps: float = 30.0, view: View | None = None) -> str | None:
        """One lap of the race as a self-contained page that plays offline, seen from
        ``view`` (the default view when None), the gizmo hidden, with a legend."""
        snap = self._latest()
        if snap is None:
            return None
        with self._race.paused():
            show_again = self.scene.hide_for_export()
            try:
                serializer = self.server.get_scene_serializer()
                record_camera(serializer, view or self._cameras.default_view)
                for t in np.arange(0.0, snap.duration + 1.0 / fps, 1.0 / fps):
                    self._race.draw(snap, float(t))
                    serializer.insert_sleep(1.0 / fps)
                lines = caption_lines(snap.plan, tracked_words(self.panel))
                return with_legend(serializer.as_html(), lines)
            finally:
                show_again()

    def save(
        self,
        client: viser.ClientHandle | None,
        kind: str,
        ext: str,
        data: bytes,
        detail: str | None = None,
    ) -> Path | None:
        """Write an export under the exports folder, named by the app (within the budget),
        and send it to ``client`` with a notification of its path and ``detail`` (what it
        holds, e.g. its size; None: only written).

        Returns:
            The file's absolute path; None when the budget refused it (the client is told).
        """
        try:
            self.budget.charge(len(data))
        except SamenVizError as exc:
            if client is not None:
                notices.notify(client, "Export refused", str(exc), color="red")
            return None
        path = write_bytes(kind, ext, data, self.exports).resolve()
        if client is not None:
            client.send_file_download(path.name, data, save_immediately=True)
            body = str(path) if detail is None else f"{path} ({detail})"
            notices.notify(client, f"Saved {path.name}", body, auto_close=10.0)
        return path


def _pixels(name: str, value: object) -> int:
    """A screenshot side a browser sent, checked as the command line checks it [px]."""
    return int(check_number(name, value, *SHOT_PX, "px", integer=True))


__all__ = ["RENDER_TIMEOUT_S", "Exporter"]
