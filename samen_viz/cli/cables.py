"""``--cables FILE.csv`` of ``plan`` and ``track``: the winch commands, one motion a file.

A motor controller runs one motion at a time, so each motion gets a file of its own beside
the named one: ``plan --cables out/move.csv`` writes ``out/move-optimal.csv``,
``out/move-brachistochrone.csv`` and ``out/move-linear.csv``; ``track --cables out/move.csv``
writes ``out/move-<path>-<controller>.csv`` for every run (``move-optimal-pid.csv``, …). The
file names are checked before anything is solved; each file is written whole or not at all
(:func:`samen_viz.files.replace_with`).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from samen_viz.errors import InvalidParameterError

if TYPE_CHECKING:
    from samen_viz.winch import WinchCommands


def cable_files(arg: str | None, names: Iterable[str]) -> dict[str, Path]:
    """The file of each motion ``--cables`` names (none without the flag), checked.

    Raises:
        InvalidParameterError: naming ``--cables``, for a name not ending in ``.csv``, a
            folder that does not exist or cannot be written, or a path that is a folder.
    """
    if arg is None:
        return {}
    from samen_viz.winch import motion_file

    path = Path(arg)
    if path.is_dir():
        raise InvalidParameterError(f"--cables {arg!r} is a folder, not a file")
    if not path.name.lower().endswith(".csv") or len(path.name) <= len(".csv"):
        raise InvalidParameterError(f"--cables must name a .csv file, got {arg!r}")
    folder = path.parent
    if not folder.is_dir():
        what = "is not a folder" if folder.exists() else "does not exist"
        raise InvalidParameterError(f"--cables {arg!r}: the folder {str(folder)!r} {what}")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InvalidParameterError(f"--cables {arg!r}: cannot write to {str(folder)!r}")
    files = {name: motion_file(path, name) for name in names}
    for file in files.values():
        if file.is_dir():
            raise InvalidParameterError(f"--cables {arg!r}: {str(file)!r} is a folder, not a file")
    return files


def write_cable_files(
    files: dict[str, Path], commands: dict[str, WinchCommands], missing: dict[str, str]
) -> None:
    """Write each motion's commands to its file; say on stderr what was written, and which
    motions have no file and why (``missing``: name → reason)."""
    for name, file in files.items():
        cmd = commands.get(name)
        if cmd is None:
            why = missing.get(name) or "not computed"
            print(f"no {file}: {name} has no motion ({why})", file=sys.stderr)
            continue
        cmd.write_csv(file)
        print(f"wrote {file} ({len(cmd)} samples, {cmd.t[-1]:.3f} s)", file=sys.stderr)


__all__ = ["cable_files", "write_cable_files"]
