"""``samen-viz report``: the paper's figures and tables in a folder, the folder checked first."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from samen_viz.cli.flags import case_from_args
from samen_viz.errors import InvalidParameterError


def cmd_report(args: argparse.Namespace) -> int:
    case = case_from_args(args)  # before any figure
    atlas = None
    if args.atlas is not None:
        from samen_viz.atlas.store import load_atlas

        atlas = load_atlas(args.atlas)
        if atlas.record["inputs"]["grid"] is None:
            raise InvalidParameterError(
                f"--atlas {args.atlas!r} is an atlas of pairs; its slices need a grid atlas "
                "(samen-viz atlas --grid)"
            )
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InvalidParameterError(f"--out {str(out)!r} is a file, not a folder")
    try:  # before matplotlib loads (a second): the folder the user named, data only
        out.mkdir(parents=True, exist_ok=True)  # ok: see above
    except OSError as exc:
        raise InvalidParameterError(f"cannot write to --out {str(out)!r}: {exc.strerror}") from None
    if not os.access(out, os.W_OK):
        raise InvalidParameterError(f"cannot write to --out {str(out)!r}: not writable")
    from tqdm import tqdm

    from samen_viz.report import SWEEP_EPS, make_report

    steps = 5 + len(SWEEP_EPS) + (atlas is not None)
    with tqdm(total=steps, desc="report", unit="step", file=sys.stderr) as bar:

        def step(what: str) -> None:
            bar.set_postfix_str(what)
            bar.update()

        report = make_report(case, out, progress=step, atlas=atlas)
    print(f"wrote {len(report.files)} files to {report.folder}")
    print(report.data["theorem2"])
    return 0
