"""A headless Chromium for screenshots with no person at the keyboard.

Debian's ``chromium`` is driven as a plain subprocess with the flags that give it WebGL on
SwiftShader on these machines; viser then renders through it (``client.get_render``).
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from samen_viz.errors import SamenVizError
from samen_viz.files import replace_with

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")

CHROMIUM_FLAGS = (
    "--headless=new",
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-quic",
    "--mute-audio",
)


class BrowserError(SamenVizError):
    """No browser, or the browser did not connect or draw in time."""


def find_chromium() -> str | None:
    """The path of a Chromium on the PATH, or None."""
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def require_chromium() -> str:
    """The path of a Chromium on the PATH.

    Raises:
        BrowserError: naming what was looked for and how to install it.
    """
    exe = find_chromium()
    if exe is None:
        raise BrowserError(
            "no Chromium found on the PATH (looked for "
            f"{', '.join(CHROMIUM_NAMES)}); install Debian's package: "
            "apt-get install -y chromium"
        )
    return exe


class HeadlessChromium:
    """``with HeadlessChromium(url, width, height): …`` — a browser showing ``url``."""

    def __init__(self, url: str, width: int, height: int) -> None:
        exe = require_chromium()
        self._profile = tempfile.TemporaryDirectory(
            prefix="samen_viz_chromium_", ignore_cleanup_errors=True
        )
        self.process = subprocess.Popen(
            [
                exe,
                *CHROMIUM_FLAGS,
                f"--user-data-dir={self._profile.name}",
                f"--window-size={width},{height}",
                url,
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )

    def __enter__(self) -> HeadlessChromium:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """End the browser and remove its profile."""
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=10)
        self._profile.cleanup()


def is_blank(image: np.ndarray) -> bool:
    """Whether a rendered image shows nothing (transparent or one flat colour)."""
    img = np.asarray(image)
    if img.ndim != 3 or img.size == 0:
        return True
    if img.shape[2] == 4 and np.count_nonzero(img[..., 3]) < 0.01 * img[..., 3].size:
        return True
    return float(np.std(img[..., :3].astype(float))) < 1.0


def wait_until(predicate, timeout: float, interval: float = 0.1) -> bool:
    """Poll ``predicate`` until it is true or ``timeout`` seconds pass."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval)
    return bool(predicate())


def screenshot(out: Path, width: int, height: int, case=None, timeout: float = 120.0) -> Path:
    """Start the app and a headless Chromium, render the default view as the app's Screenshot
    button does (white background, caption, gizmo hidden), write the PNG, stop both.

    Raises:
        BrowserError: without Chromium, or when it does not connect or draw within
            ``timeout`` seconds.
    """
    from samen_viz.app.server import SamenApp

    require_chromium()  # before starting a server for nothing
    app = SamenApp(port=0, case=case, animate=False)
    try:
        snap = app.wait_for(1, timeout)
        if snap is None:
            raise BrowserError(f"the app produced no result: {'; '.join(app.errors)}")
        app.race.draw(snap, 0.55 * max(t.duration for t in snap.trajectories.values() if t))
        # the window no smaller than 640 × 480 (Chromium does not connect from a tiny one);
        # the render has the size asked for
        with HeadlessChromium(app.url, max(width, 640), max(height, 480)) as browser:
            if not wait_until(lambda: bool(app.server.get_clients()), timeout):
                raise BrowserError(
                    f"Chromium did not connect to {app.url} within {timeout:g} s "
                    f"(exit code {browser.process.poll()})"
                )
            client = next(iter(app.server.get_clients().values()))
            view = app.cameras.motion_view(snap, width, height)  # the default view, at this size
            app.cameras.apply_view(client, view)
            deadline = time.monotonic() + timeout
            img = None
            while time.monotonic() < deadline:
                try:
                    img = app.render_picture(client, width, height, pixel_scale=1.0)
                except Exception:  # the first frame can take seconds in software WebGL
                    img = None
                if img is not None and not is_blank(np.asarray(img)):
                    break
                time.sleep(1.0)
            if img is None or is_blank(np.asarray(img)):
                raise BrowserError(f"Chromium drew nothing within {timeout:g} s")
        out = Path(out)
        out.parent.mkdir(parents=True, exist_ok=True)  # ok: the folder of the --out the user named
        return replace_with(out, lambda fh: img.save(fh, format="PNG"))
    finally:
        app.stop()
