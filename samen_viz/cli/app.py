"""The app's commands: ``serve`` (viser, in the browser), ``screenshot`` (its 3-D view
rendered to a PNG in headless Chromium, as its Screenshot button renders it) and ``pictures``
(the README's pictures). Every value is checked before viser or a browser loads."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from samen_viz.cli.flags import case_from_args
from samen_viz.errors import InvalidParameterError
from samen_viz.validate import check_number


def cmd_serve(args: argparse.Namespace) -> int:
    from samen_viz.app import serve

    check_number("port", args.port, 0, 65535, integer=True, param="port")
    # the file, the preset and the flags (a shot's points too), before viser loads
    case = case_from_args(args, shots=True)
    atlas = None
    if args.atlas is not None:
        from samen_viz.atlas.store import load_atlas

        atlas = load_atlas(args.atlas).folder  # a folder that holds no atlas: exit 2 now
    serve(host=args.host, port=args.port, atlas=atlas, case=case)
    return 0


def cmd_screenshot(args: argparse.Namespace) -> int:
    for name in ("width", "height"):
        check_number(name, getattr(args, name), 64, 4096, "px", integer=True, param=name)
    if not args.out.lower().endswith(".png"):
        raise InvalidParameterError(f"--out must name a .png file, got {args.out!r}")
    case = case_from_args(args, shots=True)  # before a browser starts
    from samen_viz.app.browser import screenshot

    shot = screenshot(Path(args.out), args.width, args.height, case)
    print(f"wrote {shot.path} ({args.width}×{args.height})")
    return 0


def cmd_pictures(args: argparse.Namespace) -> int:
    from samen_viz.app.gallery import make_pictures

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InvalidParameterError(f"--out must name a folder, got the file {args.out!r}")
    for path in make_pictures(out, progress=lambda step: print(f"{step} …", file=sys.stderr)):
        print(f"wrote {path}")
    return 0
