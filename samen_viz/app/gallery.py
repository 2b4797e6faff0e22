"""The README's pictures, made again by one command: ``samen-viz pictures --out assets``.

``app.png`` is the page a newcomer gets — the 3-D view between the app's panels, the tables,
the charts — in a 1280 × 720 browser window: the app of the paper preset in headless
Chromium, driven by Playwright (which drives the system's Chromium and downloads no browser),
the race stopped where ``samen-viz screenshot`` stops it, and without the notifications
(software WebGL's notice is the headless browser's, not the app's).
"""

from __future__ import annotations

import io
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from samen_viz.app.browser import (
    CHROMIUM_FLAGS,
    BrowserError,
    app_on_its_marks,
    connected_client,
    require_chromium,
    settled_render,
)
from samen_viz.files import replace_with

PAGE_SIZE = (1280, 720)
"""The browser window of ``app.png`` (width, height) [px]."""

PICTURES = ("app.png", "shot.png")
"""The pictures the README shows, each made by :func:`make_pictures` under its name."""


NO_NOTIFICATIONS = ".mantine-Notifications-root { display: none !important; }"
"""The style that leaves the notifications out of a page screenshot."""

PLAYWRIGHT_HINT = (
    'pip install -e ".[bench]" (Playwright drives the system\'s Chromium; it downloads no browser)'
)
"""How to get Playwright."""


@dataclass(frozen=True)
class PagePicture:
    """A picture of the app's page."""

    path: Path
    """The PNG written."""
    size: tuple[int, int]
    """Its width and height [px]."""
    canvas: tuple[float, float, float, float]
    """Where the page drew the 3-D view: x, y, width, height [px] (the rest is the panels)."""


def require_playwright():
    """Playwright's synchronous API.

    Raises:
        BrowserError: saying how to install it.
    """
    try:
        from playwright import sync_api
    except ImportError as exc:
        raise BrowserError(f"samen-viz pictures needs Playwright: {PLAYWRIGHT_HINT}") from exc
    return sync_api


def page_picture(
    out: Path,
    case=None,
    timeout: float = 120.0,
    progress: Callable[[str], None] = lambda _: None,
    size: tuple[int, int] = PAGE_SIZE,
) -> PagePicture:
    """Start the app and a headless page of ``size`` (width, height) [px] on it, wait until
    the page has drawn everything, and write the window, panels and all, to ``out`` as a PNG.

    Raises:
        BrowserError: without Chromium or Playwright, or when the page does not connect or
            settle within ``timeout`` seconds.
    """
    exe = require_chromium()  # both before starting a server for nothing
    sync_api = require_playwright()
    progress("planning the paper preset" if case is None else "planning the case")
    with app_on_its_marks(case, timeout) as (app, _):
        progress(f"opening the page at {size[0]} × {size[1]} in headless Chromium")
        with sync_api.sync_playwright() as pw:
            browser = pw.chromium.launch(
                executable_path=exe,
                args=[f for f in CHROMIUM_FLAGS if not f.startswith("--headless")],
            )
            try:
                width, height = size
                page = browser.new_page(viewport={"width": width, "height": height})
                page.goto(app.url)
                connected_client(app, timeout)
                progress("waiting for the page to draw everything")
                data = settled_render(
                    lambda: page.screenshot(style=NO_NOTIFICATIONS), timeout, decode=_pixels
                )
                box = page.locator("canvas").first.bounding_box()
            finally:
                browser.close()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)  # ok: the folder the user named
    replace_with(out, lambda fh: fh.write(data))
    canvas = (box["x"], box["y"], box["width"], box["height"]) if box else (0, 0, 0, 0)
    return PagePicture(out, Image.open(io.BytesIO(data)).size, canvas)


def _pixels(data: bytes) -> np.ndarray:
    """The RGB pixels of a PNG file."""
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))


def make_pictures(
    folder: Path, timeout: float = 120.0, progress: Callable[[str], None] = lambda _: None
) -> list[Path]:
    """Write every picture the README shows (:data:`PICTURES`) into ``folder``.

    Raises:
        BrowserError: as :func:`page_picture`.
    """
    from samen_viz.config import PAPER_SHOT, preset
    from samen_viz.study.case import Case

    page = page_picture(Path(folder) / "app.png", timeout=timeout, progress=progress)
    case = Case(preset("paper").with_points(*PAPER_SHOT))
    shot = page_picture(Path(folder) / "shot.png", case, timeout=timeout, progress=progress)
    return [page.path, shot.path]


__all__ = [
    "NO_NOTIFICATIONS",
    "PAGE_SIZE",
    "PICTURES",
    "PagePicture",
    "make_pictures",
    "page_picture",
    "require_playwright",
]
