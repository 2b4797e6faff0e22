"""Writing a file into a folder a user named: whole or not at all, and never through a file or
link someone else put there.

A fixed temporary name (``<name>.tmp``) or the file's own name can be planted in a shared
folder as a symlink to another file, which a plain ``open(…, "w")`` would write through. Here
the bytes go into a fresh file made exclusively beside the target (``mkstemp``), which is then
renamed over it (a rename replaces a planted link, it does not follow it).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO


def _umask() -> int:
    """The process's umask, read without setting it (``os.umask`` would, for a moment, for
    every thread): from /proc on Linux, else the usual 022."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    return 0o022


def replace_with(path: Path, write: Callable[[BinaryIO], object]) -> Path:
    """Write ``path`` by calling ``write`` with a binary file, atomically; returns ``path``."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # as a plainly written file (mkstemp makes 0600)
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return path


def replace_text(path: Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` as :func:`replace_with` does."""
    return replace_with(path, lambda fh: fh.write(text.encode("utf-8")))


__all__ = ["replace_text", "replace_with"]
