"""Files the app writes: PNG screenshots, results as JSON, the race as an offline HTML page,
the followed path's winch commands as CSV.

Everything goes under ``exports/`` (relative to the working directory) with names made here:
``<kind>-YYYYmmdd-HHMMSS-mmm.<ext>``; nothing a user types becomes part of a path.
"""

from __future__ import annotations

import datetime as _dt
import io
import json
import math
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from samen_viz.errors import SamenVizError

EXPORTS = Path("exports")
"""Where the app writes files."""


def export_path(kind: str, ext: str, root: Path = EXPORTS) -> Path:
    """A fresh, timestamped path under ``root`` for a file of ``kind`` (created parents)."""
    if not kind.isidentifier() or not ext.isalnum():
        raise ValueError(f"bad export name {kind!r}.{ext!r}")
    root.mkdir(parents=True, exist_ok=True)  # ok: data only, each file created exclusively
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S-%f")[:-3]
    path = root / f"{kind}-{stamp}.{ext}"
    n = 1
    while path.exists():
        path = root / f"{kind}-{stamp}-{n}.{ext}"
        n += 1
    return path


def encode_png(image: NDArray[np.uint8]) -> bytes:
    """A PNG file of an (H, W, 3) RGB or (H, W, 4) RGBA uint8 image (Pillow)."""
    img = np.ascontiguousarray(image)
    if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] not in (3, 4):
        raise ValueError(f"need an (H, W, 3|4) uint8 image, got {img.dtype} {img.shape}")
    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format="PNG")
    return buf.getvalue()


def png_size(data: bytes) -> tuple[int, int]:
    """(width, height) of a PNG file."""
    with Image.open(io.BytesIO(data)) as img:
        if img.format != "PNG":
            raise ValueError("not a PNG file")
        return img.size


def write_bytes(kind: str, ext: str, data: bytes, root: Path = EXPORTS) -> Path:
    """Write ``data`` to a fresh export path (created exclusively: never over an existing
    file or through a planted symlink); returns it."""
    while True:
        path = export_path(kind, ext, root)
        try:
            with path.open("xb") as fh:
                fh.write(data)
            return path
        except FileExistsError:  # another export took the name in between: take the next
            continue


class ExportRefused(SamenVizError):
    """An export would exceed the server's export budget."""


class ExportBudget:
    """How often and how much a server may write: at most one export every
    ``min_interval_s`` and ``max_total_bytes`` in all, whoever asks (thread-safe)."""

    def __init__(self, min_interval_s: float = 2.0, max_total_bytes: int = 256 * 2**20) -> None:
        self.min_interval_s = min_interval_s
        self.max_total_bytes = max_total_bytes
        self.written = 0
        """Bytes written so far."""
        self._last = -math.inf
        self._lock = threading.Lock()

    def check(self) -> None:
        """Raise :class:`ExportRefused` if an export now would come too soon."""
        with self._lock:
            self._check_locked()

    def _check_locked(self) -> None:
        wait = self._last + self.min_interval_s - time.monotonic()
        if wait > 0:
            raise ExportRefused(
                f"one export every {self.min_interval_s:g} s: try again in {wait:.1f} s"
            )

    def charge(self, nbytes: int) -> None:
        """Count an export of ``nbytes``, or raise :class:`ExportRefused` (too soon, too much)."""
        with self._lock:
            self._check_locked()
            if self.written + nbytes > self.max_total_bytes:
                raise ExportRefused(
                    f"this server has written {self.written / 2**20:.0f} MB of exports, its limit "
                    f"is {self.max_total_bytes / 2**20:.0f} MB: restart it to export more"
                )
            self.written += nbytes
            self._last = time.monotonic()


def results_json(plan_dict: dict[str, Any], track_dict: dict[str, Any]) -> bytes:
    """The current results as one JSON document: ``samen-viz plan`` and ``track`` together."""
    return json.dumps({"plan": plan_dict, "track": track_dict}).encode()
