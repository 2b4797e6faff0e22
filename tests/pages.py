"""What the browser tests share: the page's client and camera, and where things are drawn.

Not a test module: ``tests/test_browser*.py`` import it.
"""

from __future__ import annotations

import io
import shutil

import numpy as np
import pytest
from PIL import Image

from samen_viz.app.view import View, project

BROWSER_MARKS = [
    pytest.mark.slow,
    pytest.mark.skipif(
        shutil.which("chromium") is None,
        reason="no chromium on the PATH (apt-get install -y chromium)",
    ),
]
"""A browser test module's marks (``pytestmark``): slow, and skipped, saying why, without
Chromium (the ``browser`` fixture of conftest.py skips without Playwright)."""

WINDOWS = ((1280, 720), (1920, 1080))
"""The browser windows the page is tried in: a laptop's and a desktop's [px] (issue 19)."""

CANVAS_BOX = """() => {
  const r = document.querySelector("canvas").getBoundingClientRect();
  return [r.left, r.top, r.width, r.height];
}"""
"""The 3-D canvas's box in the page [CSS px]: left, top, width, height."""


def open_page(browser, app, size: tuple[int, int], text: str = "Table 1", **context):
    """A browser context and a page of ``size`` (width, height) on ``app``, once the page has
    connected and shows ``text``; ``context``: more of Playwright's context options."""
    ctx = browser.new_context(viewport={"width": size[0], "height": size[1]}, **context)
    page = ctx.new_page()
    page.goto(app.url)
    assert app.wait_until(lambda: bool(app.server.get_clients()), 90), "the page never connected"
    page.get_by_text(text).first.wait_for(timeout=60_000)
    return ctx, page


def png_pixels(data: bytes) -> np.ndarray:
    """Decode a PNG (Pillow, a test dependency)."""
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"))


def canvas_box(page) -> tuple[float, float, float, float]:
    """The 3-D canvas's box in the page (left, top, width, height) [CSS px]."""
    return tuple(page.evaluate(CANVAS_BOX))


def only_client(app):
    """The page's client handle (the module's only browser)."""
    (cid, client), *_ = app.server.get_clients().items()
    return cid, client


def browser_view(client) -> tuple[View, int, int]:
    """The camera the browser reports: pose, field of view, canvas size [px]."""
    cam = client.camera
    view = View(
        tuple(map(float, cam.position)),
        tuple(map(float, cam.look_at)),
        float(cam.fov),
        tuple(map(float, cam.up_direction)),
    )
    return view, int(cam.image_width), int(cam.image_height)


def canvas_view(client, page) -> tuple[View, int, int]:
    """The browser's camera with the canvas's CSS size to project into: viser reports fewer
    pixels when it lowers the resolution of slow frames, never another shape."""
    view, w, h = browser_view(client)
    _, _, cw, ch = canvas_box(page)
    cw, ch = round(cw), round(ch)
    assert abs(w / h - cw / ch) < 0.01 and w <= cw, (w, h, cw, ch)
    return view, cw, ch


def shows(app, cid, client) -> bool:
    """Whether the browser reports the view the app gave it."""
    given = app.view_of(cid)
    if given is None:
        return False
    return bool(
        np.allclose(client.camera.position, given.eye, atol=1e-4)
        and np.allclose(client.camera.look_at, given.target, atol=1e-4)
    )


def drawn_share(img: np.ndarray, px: np.ndarray, rgb, radius: int = 2, tol: float = 60.0):
    """Share of the projected points inside the picture with a pixel of colour ``rgb``
    within ``radius`` px (other lines and markers cover the rest)."""
    h, w = img.shape[:2]
    hits = n = 0
    for x, y in px[:: max(1, len(px) // 80)]:
        if not (radius <= x < w - radius and radius <= y < h - radius):
            continue
        n += 1
        patch = img[int(y) - radius : int(y) + radius + 1, int(x) - radius : int(x) + radius + 1]
        hits += np.min(np.linalg.norm(patch[..., :3].astype(float) - rgb, axis=-1)) < tol
    return hits / max(n, 1)


def robot_box(at, view, w: int, h: int, margin: float = 4.0) -> np.ndarray:
    """The pixels the camera mesh covers when it hangs at ``at``: the box round its
    projected bounding box [[x0, y0], [x1, y1]]."""
    from samen_viz.app.meshes import load_camera
    from samen_viz.app.scene import CAMERA_SCALE

    lo, hi = load_camera().bounds * CAMERA_SCALE
    corners = np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    px = project(corners + np.asarray(at, float), view, w, h)
    return np.array([px.min(axis=0) - margin, px.max(axis=0) + margin])


def drawn(points: np.ndarray, dash: tuple[float, ...]) -> np.ndarray:
    """The points of a line the scene draws (its dashes' "on" stretches, the same layout as
    ``app.scene.set_path``: the gaps have nothing to find)."""
    from samen_viz.app.scene import CURVE_POINTS, on_dashes

    return points[on_dashes(points, dash, CURVE_POINTS - 1)]


def unhidden(px: np.ndarray, box: np.ndarray) -> np.ndarray:
    """The projected points outside a box of pixels (:func:`robot_box`)."""
    return px[~np.all((px >= box[0]) & (px <= box[1]), axis=1)]
