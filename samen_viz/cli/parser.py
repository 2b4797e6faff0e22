"""The ``samen-viz`` argument parser: the subcommands, their flags and the command each runs."""

from __future__ import annotations

import argparse
import re
import sys
from typing import NoReturn

from samen_viz.atlas.spec import DEFAULT_CHUNK, MAX_CHUNK, MAX_GRID, PAIR_COLUMNS
from samen_viz.cli.app import cmd_pictures, cmd_screenshot, cmd_serve
from samen_viz.cli.atlas import cmd_atlas
from samen_viz.cli.errors import EXIT_USAGE
from samen_viz.cli.flags import add_case_flags, add_scenario_flags, add_shot_flags, add_track_flags
from samen_viz.cli.report import cmd_report
from samen_viz.cli.tables import cmd_bench, cmd_plan, cmd_presets, cmd_scenario, cmd_track
from samen_viz.config import PATH_NAMES

_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$|^-(inf|infinity|nan)$", re.I)


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors read ``error: …`` and exit 2, and that takes what a user
    types for a negative number — ``-5e-1``, ``-.5``, ``-inf`` — as a value, not an option
    (argparse's own pattern knows only ``-5`` and ``-0.5``)."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The ``samen-viz`` argument parser."""
    parser = _Parser(
        prog="samen-viz",
        description="Minimum-time motion of the Samen cable robot: plan, track, visualize.",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    plan = sub.add_parser("plan", help="plan the paths and print Table 1")
    add_scenario_flags(plan)
    add_shot_flags(plan)
    plan.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    plan.add_argument(
        "--indirect",
        action="store_true",
        help="also solve Pontryagin's boundary value problem (needs eps > 0)",
    )
    plan.add_argument(
        "--check-nodes",
        action="store_true",
        help="also solve the optimal path on twice the nodes and report J's discretisation "
        "error (the relative difference)",
    )
    plan.add_argument(
        "--cables",
        metavar="FILE.csv",
        help="also write each path's winch commands (cable length, rate, tension, torque, "
        "drum angle per sample) to FILE-optimal.csv, FILE-brachistochrone.csv, FILE-linear.csv",
    )
    plan.set_defaults(func=cmd_plan)

    track = sub.add_parser("track", help="track the planned paths with PID and sliding mode")
    add_scenario_flags(track)
    add_shot_flags(track)
    track.add_argument(
        "--path",
        choices=(*PATH_NAMES, "all"),
        default="all",
        help="which reference to track (default all)",
    )
    add_track_flags(track)
    track.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    track.add_argument(
        "--cables",
        metavar="FILE.csv",
        help="also write each run's winch commands (its commanded tensions, its actual "
        "positions) to FILE-<path>-<controller>.csv, e.g. FILE-optimal-pid.csv",
    )
    track.set_defaults(func=cmd_track)

    report = sub.add_parser("report", help="regenerate the paper's figures and tables")
    add_scenario_flags(report)
    add_track_flags(report)
    report.add_argument("--out", required=True, help="the folder to write")
    report.add_argument(
        "--atlas", help="a grid atlas folder: add its columns on horizontal and vertical slices"
    )
    report.set_defaults(func=cmd_report)

    atlas = sub.add_parser(
        "atlas", help="plan and track over the whole workspace, on Dask (a table per point)"
    )
    add_scenario_flags(atlas)
    add_track_flags(atlas)
    atlas.add_argument("--out", required=True, help="the atlas folder to write")
    atlas.add_argument(
        "--grid",
        nargs=3,
        type=int,
        metavar=("NX", "NY", "NZ"),
        help=f"goals at the centres of an NX × NY × NZ grid over the box (each 1 to {MAX_GRID})",
    )
    atlas.add_argument(
        "--pairs", help=f"a CSV file of start/goal pairs, columns {', '.join(PAIR_COLUMNS)} [m]"
    )
    atlas.add_argument(
        "--workers", type=int, help="worker processes of the embedded cluster (default: cores)"
    )
    atlas.add_argument(
        "--scheduler", help="an existing Dask scheduler, tcp://host:port (default: embedded)"
    )
    atlas.add_argument(
        "--chunk",
        type=int,
        default=DEFAULT_CHUNK,
        help=f"points per task (1 to {MAX_CHUNK}; default {DEFAULT_CHUNK})",
    )
    atlas.add_argument(
        "--resume",
        action="store_true",
        help="finish the atlas in --out, computing only what is missing",
    )
    atlas.set_defaults(func=cmd_atlas)

    serve = sub.add_parser("serve", help="run the app in the browser (viser)")
    add_scenario_flags(serve)
    add_shot_flags(serve)
    add_track_flags(serve)
    serve.add_argument("--host", default="127.0.0.1", help="interface (default 127.0.0.1)")
    serve.add_argument("--port", type=int, default=8080, help="port (default 8080)")
    serve.add_argument("--atlas", help="an atlas folder to show in the Atlas tab")
    serve.set_defaults(func=cmd_serve)

    shot = sub.add_parser(
        "screenshot", help="render the app's 3-D view to a PNG, headless, as its Screenshot does"
    )
    add_scenario_flags(shot)
    add_track_flags(shot)
    shot.add_argument("--out", required=True, help="the PNG file to write")
    shot.add_argument("--width", type=int, default=1280, help="pixels (default 1280)")
    shot.add_argument("--height", type=int, default=720, help="pixels (default 720)")
    shot.set_defaults(func=cmd_screenshot)

    pictures = sub.add_parser(
        "pictures",
        help="make the README's pictures again: app.png, the page at 1280 × 720 with its "
        'panels (needs Chromium and Playwright: pip install -e ".[bench]")',
    )
    pictures.add_argument(
        "--out", default="assets", help="the folder to write them in (default assets)"
    )
    pictures.set_defaults(func=cmd_pictures)

    bench = sub.add_parser("bench", help="measure planner, tracking and app speed (medians)")
    add_case_flags(bench)
    bench.add_argument(
        "--nodes", type=int, help="grid nodes (default: the scenario's, 60 for the presets)"
    )
    bench.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    bench.add_argument(
        "--browser",
        action="store_true",
        help="also time the page in headless Chromium: ε step, goal change, drag, launch "
        "(with --against: launch to Table 1 in the page of both sides) "
        '(needs Playwright: pip install -e ".[bench]")',
    )
    bench.add_argument(
        "--peer",
        action="store_true",
        help="also run the paper's routes: SLSQP on the same NLP against IPOPT (time, J, "
        "constraint violation and status of each; capped) and the indirect solve",
    )
    bench.add_argument(
        "--atlas",
        action="store_true",
        help="also time an atlas on Dask: 1 and 2 workers, cost per point and task, and a "
        "separately started cluster",
    )
    bench.add_argument(
        "--against",
        metavar="DIR",
        help="run another checkout's bench (its own environment in DIR/.venv) and this one's "
        "alternately, and print both sides with their ratios (docs/bench.md)",
    )
    bench.add_argument(
        "--rounds",
        type=int,
        default=2,
        help="with --against: runs of each side, alternating (default 2)",
    )
    bench.set_defaults(func=cmd_bench)

    presets = sub.add_parser("presets", help="list the named presets, one line each")
    presets.set_defaults(func=cmd_presets)

    scenario = sub.add_parser(
        "scenario", help="print the scenario file (TOML) of a case: every key, with units"
    )
    add_scenario_flags(scenario)
    add_shot_flags(scenario)
    add_track_flags(scenario)
    scenario.set_defaults(func=cmd_scenario)
    return parser
