"""``samen-viz atlas``: plan and track over a grid or a file of pairs, on Dask."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from samen_viz.atlas.spec import AtlasSpec, read_pairs
from samen_viz.cli.errors import error_text
from samen_viz.cli.flags import case_from_args
from samen_viz.errors import InvalidParameterError


def _atlas_spec(args: argparse.Namespace) -> AtlasSpec:
    if args.goal is not None:
        raise InvalidParameterError(
            "--goal: an atlas's goals come from --grid or --pairs (--start sets a grid's start)"
        )
    if (args.grid is None) == (args.pairs is None):
        raise InvalidParameterError("give either --grid NX NY NZ or --pairs FILE")
    case = case_from_args(args)
    if args.pairs is not None:
        if args.start is not None:
            raise InvalidParameterError("--start: with --pairs every pair has its own start")
        starts, goals = read_pairs(args.pairs)
        return AtlasSpec(case, starts, goals, chunk=args.chunk)
    return AtlasSpec.from_grid(case, tuple(args.grid), chunk=args.chunk)


def cmd_atlas(args: argparse.Namespace) -> int:
    spec = _atlas_spec(args)  # every value, the grid or the pairs file, before any work
    from samen_viz.atlas.compute import AtlasIncompleteError, run_atlas
    from samen_viz.atlas.store import ATLAS_JSON, load_atlas
    from samen_viz.present import atlas_summary_lines

    def connected(address: str, dashboard: str | None, workers: int) -> None:
        board = dashboard or 'the dashboard needs bokeh (pip install -e ".[dashboard]")'
        print(
            f"{spec.n_points} points in {spec.n_chunks} chunks on {workers} worker(s) of "
            f"{address}; dashboard: {board}",
            file=sys.stderr,
        )

    try:
        run = run_atlas(
            spec,
            args.out,
            scheduler=args.scheduler,
            workers=args.workers,
            resume=args.resume,
            on_connect=connected,
        )
    except AtlasIncompleteError as exc:
        print(f"error: {error_text(exc)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        chunks = Path(args.out) / "chunks"
        kept = chunks.is_dir() and any(chunks.glob("*.parquet"))
        print(
            f"error: interrupted; the chunks finished are kept in {args.out!r}: run the same "
            "command with --resume to finish"
            if kept
            else "error: interrupted before any point was written",
            file=sys.stderr,
        )
        return 130
    atlas = load_atlas(args.out)
    print(
        f"computed {run.computed} point{'s' if run.computed != 1 else ''} in "
        f"{run.elapsed_s:.1f} s on {run.workers} worker(s) "
        f"({run.points_per_s:.2f} points/s)"
        + (f"; {run.reused} already written" if run.reused else "")
    )
    for line in atlas_summary_lines(atlas.record["summary"]):
        print("  " + line)
    print(f"wrote {Path(args.out) / ATLAS_JSON}, atlas.parquet and atlas.csv")
    return 0
