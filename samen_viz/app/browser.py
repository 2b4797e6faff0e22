"""A headless Chromium for screenshots with no person at the keyboard.

Debian's ``chromium`` is driven as a plain subprocess with the flags that give it WebGL on
SwiftShader on these machines; viser then renders through it (``client.get_render``).
"""

from __future__ import annotations

import contextlib
import shutil
import subprocess
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from samen_viz.app.view import View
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


RACE_AT = 0.55
"""Where the command line's screenshot stops the race: this share of the longest motion."""

SETTLED_INK = 1e-4
"""Two renders in a row whose ink (:func:`ink_changed`) differs on at most this share of the
pixels: the page has drawn everything it was sent (the labels come a frame or more after
the first pixels)."""


def ink_changed(a: np.ndarray, b: np.ndarray) -> float:
    """The share of pixels that carry ink (a path, a marker, a label's text, the robot: see
    ``app.picture``) in one picture and not in the other; 1 for pictures of other sizes."""
    from samen_viz.app.picture import ink

    if np.shape(a) != np.shape(b):
        return 1.0
    return float(np.mean(ink(a) != ink(b)))


def settled_render(render, timeout: float, interval: float = 0.5, decode=np.asarray):
    """Call ``render`` (a picture, or an exception while the page is not ready) until two in a
    row show something and the same ink (:data:`SETTLED_INK`); returns the last. ``decode``
    makes a picture's pixels (H, W, 3|4) of what ``render`` returns.

    Raises:
        BrowserError: when none settles within ``timeout`` seconds.
    """
    deadline = time.monotonic() + timeout
    last = None
    while time.monotonic() < deadline:
        try:
            shot = render()
            pixels = decode(shot)
        except Exception:  # the first frame can take seconds in software WebGL
            pixels = None
        if pixels is not None and not is_blank(pixels):
            if last is not None and ink_changed(last, pixels) <= SETTLED_INK:
                return shot
            last = pixels
        else:
            last = None
        time.sleep(interval)
    raise BrowserError(f"Chromium drew nothing that settled within {timeout:g} s")


@contextlib.contextmanager
def app_on_its_marks(case=None, timeout: float = 120.0) -> Iterator[tuple]:
    """An app of ``case`` (default: the paper preset's) with its first result and its race
    stopped at ``RACE_AT`` of the lap, as the pictures show it; yields (app, snapshot) and
    stops the app on leaving.

    Raises:
        BrowserError: when the app produces no result within ``timeout`` seconds.
    """
    from samen_viz.app.server import SamenApp

    app = SamenApp(port=0, case=case, animate=False)
    try:
        snap = app.wait_for(1, timeout)
        if snap is None:
            raise BrowserError(f"the app produced no result: {'; '.join(app.errors)}")
        app.race.draw(snap, RACE_AT * max(t.duration for t in snap.trajectories.values() if t))
        yield app, snap
    finally:
        app.stop()


def connected_client(app, timeout: float, process: subprocess.Popen | None = None):
    """The app's first browser, once it has connected and shows the app's view framed for
    its canvas (the page's start-up framing done).

    Raises:
        BrowserError: when it does not within ``timeout`` seconds.
    """
    if not wait_until(lambda: bool(app.server.get_clients()), timeout):
        code = "" if process is None else f" (exit code {process.poll()})"
        raise BrowserError(f"Chromium did not connect to {app.url} within {timeout:g} s{code}")
    client = next(iter(app.server.get_clients().values()))

    def framed() -> bool:
        if app.cameras.framed(client):
            return True
        if app.cameras.moved(client.client_id):
            # nobody drives this page: a pose it reported that the app took for a user's
            # orbit (a busy machine's late start-up poses) is not one — frame it again
            app.cameras.frame(client)
        return False

    if not wait_until(framed, timeout):
        raise BrowserError(f"the page did not take the app's view within {timeout:g} s")
    return client


@dataclass(frozen=True)
class Shot:
    """A screenshot the command line made."""

    path: Path
    """The PNG written."""
    view: View
    """The camera it was rendered from."""
    labels: dict[str, tuple[float, float, float]]
    """Where the start's and the goal's labels are, by name [m] (world frame)."""


def screenshot(out: Path, width: int, height: int, case=None, timeout: float = 120.0) -> Shot:
    """Start the app and a headless Chromium, press the app's Screenshot (its
    ``Exporter.render_picture``: white or transparent as the panel says, the caption, the
    labels, the gizmo hidden) on the default view of a ``width`` × ``height`` canvas, write
    the PNG, stop both.

    Raises:
        BrowserError: without Chromium, or when it does not connect or draw within
            ``timeout`` seconds.
    """
    require_chromium()  # before starting a server for nothing
    with app_on_its_marks(case, timeout) as (app, snap):
        # the window no smaller than 640 × 480 (Chromium does not connect from a tiny one);
        # the render has the size asked for
        with HeadlessChromium(app.url, max(width, 640), max(height, 480)) as browser:
            client = connected_client(app, timeout, browser.process)
            # the view "Frame the motion" gives a width × height canvas, kept as a user's
            view = app.cameras.motion_view(snap, width, height)
            app.cameras.hold_view(client, view)
            if not wait_until(lambda: app.cameras.showing(client), timeout):
                raise BrowserError(f"the page did not take the view within {timeout:g} s")
            # lines as wide as that canvas draws them: the picture is its size
            img = settled_render(
                lambda: app.render_picture(client, width, height, pixel_scale=1.0), timeout
            )
        out = Path(out)
        out.parent.mkdir(parents=True, exist_ok=True)  # ok: the folder of the --out the user named
        replace_with(out, lambda fh: img.save(fh, format="PNG"))
        labels = {n: tuple(map(float, h.position)) for n, h in app.scene.marker_labels.items()}
        return Shot(out, view, labels)
