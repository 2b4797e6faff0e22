"""Writing a file into a folder a user named: whole or not at all, and never through a file or
link someone else put there; and private scratch folders in the shared temporary folder.

A fixed temporary name (``<name>.tmp``) or the file's own name can be planted in a shared
folder as a symlink to another file, which a plain ``open(…, "w")`` would write through. Here
the bytes go into a fresh file made exclusively beside the target (``mkstemp``), which is then
renamed over it (a rename replaces a planted link, it does not follow it).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import stat
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import BinaryIO

from samen_viz.errors import SamenVizError

PRIVATE_MODE = 0o700
"""Mode of a private folder: only its owner may list, enter or write it."""


class UnsafeFolderError(SamenVizError, OSError):
    """A folder meant to be private is a link, or not ours, or open to others."""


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


def check_private(path: Path) -> None:
    """Check that ``path`` is a real folder (not a link), owned by this user, mode 0700.

    Raises:
        UnsafeFolderError: naming the folder, what it is and what it must be.
    """
    st = os.lstat(path)
    if not stat.S_ISDIR(st.st_mode):
        raise UnsafeFolderError(f"{str(path)!r} is not a folder (a link or a file)")
    if st.st_uid != os.getuid():
        raise UnsafeFolderError(
            f"{str(path)!r} belongs to uid {st.st_uid}, not to this user (uid {os.getuid()})"
        )
    mode = stat.S_IMODE(st.st_mode)
    if mode != PRIVATE_MODE:
        raise UnsafeFolderError(f"{str(path)!r} has mode {mode:04o}; a private folder is 0700")


@contextlib.contextmanager
def private_folder(prefix: str) -> Iterator[Path]:
    """A fresh folder only this user can use (0700, checked), in the temporary folder under a
    random name (made exclusively, so nobody can have made it first); removed afterwards with
    everything in it.

    Args:
        prefix: the start of its name (``"samen-dask-"``).
    """
    path = Path(tempfile.mkdtemp(prefix=prefix))
    try:
        check_private(path)
        yield path
    finally:
        shutil.rmtree(path, ignore_errors=True)


__all__ = [
    "PRIVATE_MODE",
    "UnsafeFolderError",
    "check_private",
    "private_folder",
    "replace_text",
    "replace_with",
]
