"""The command line, ``samen-viz``: plan, track, report, atlas, serve, screenshot, bench.

Every value is checked — the whole :class:`~samen_viz.study.case.Case` is built — before a
planner is imported or anything is solved. Bad input prints ``error: …`` on stderr and exits
2, never a traceback. The flags of the tracking settings are derived from the dataclasses'
Params (``samen_viz.params``: their defaults, units, ranges and help); :data:`FLAGS` maps a
library parameter's name to its flag, for the flags and for the errors.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import sys
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from samen_viz.atlas.spec import (
    DEFAULT_CHUNK,
    MAX_CHUNK,
    MAX_GRID,
    PAIR_COLUMNS,
    AtlasSpec,
    read_pairs,
)
from samen_viz.config import PATH_NAMES, PRESETS, Scenario, preset
from samen_viz.control import PID, SlidingMode
from samen_viz.errors import InvalidParameterError, SamenVizError
from samen_viz.params import Param, param, params_of
from samen_viz.sim import PlantParams, SimSettings
from samen_viz.study.case import Case
from samen_viz.validate import check_number

if TYPE_CHECKING:  # the planners load scipy (a second): imported once the input is checked
    from samen_viz.study.plan import Plan
    from samen_viz.study.track import TrackReport

EXIT_USAGE = 2

WRAP = 90
"""Width of the command line's paragraphs."""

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


# --------------------------------------------------------------------------------------------
# flags → case
# --------------------------------------------------------------------------------------------


FLAGS: dict[str, str] = {
    "kp": "--kp",
    "ki": "--ki",
    "kd": "--kd",
    "lam": "--smc-lambda",
    "k": "--smc-k",
    "phi": "--smc-phi",
    "wind": "--wind",
    "gust": "--gust",
    "mass_error": "--mass-error",
    "noise_std": "--noise",
    "seed": "--seed",
    "rate_hz": "--rate",
    "settle": "--settle",
    "start": "--start",
    "goal": "--goal",
    "eps": "--eps",
    "nodes": "--nodes",
    "grid": "--grid",
    "chunk": "--chunk",
    "workers": "--workers",
    "scheduler": "--scheduler",
    "resume": "--resume",
    "out": "--out",
    "atlas": "--atlas",
    "port": "--port",
    "width": "--width",
    "height": "--height",
}
"""Library parameter name → the flag that sets it: the one table of the command line's names.
A tracking setting (a Param of the dataclasses in ``_TRACK_PARTS``) has a flag when its name
is here; an error whose ``param`` is here is printed after its flag (:func:`error_text`): the
library's own messages name parameters, never flags."""


def error_text(exc: BaseException) -> str:
    """An error as the command line prints it after ``error:``: the library's message with the
    flag of the parameter it is about — in place of the parameter's name where the message
    starts with it (``--workers must be from 1 to 64, got 0``), else before it (``--kp: PID kp
    must be …``)."""
    name = getattr(exc, "param", None) or ""
    text, flag = str(exc), FLAGS.get(name)
    if flag is None:
        return text
    if text.startswith((f"{name} ", f"{name}:")):
        return flag + text[len(name) :]
    return f"{flag}: {text}"


_TRACK_PARTS: dict[str, type] = {
    "pid": PID,
    "smc": SlidingMode,
    "plant": PlantParams,
    "sim": SimSettings,
}
"""Case attribute → the settings dataclass whose Params give the tracking flags."""


@dataclass(frozen=True)
class _Flag:
    """A tracking flag: the Case part it changes and the Param it sets (all else derived)."""

    part: str
    """The Case attribute it changes (``pid``, ``smc``, ``plant``, ``sim``)."""
    param: Param
    """What it sets: name, unit, range, default and help, declared on the dataclass."""

    @property
    def flag(self) -> str:
        """The flag, e.g. ``--kp``."""
        return FLAGS[self.param.name]

    @property
    def field(self) -> str:
        """The dataclass field (and the argparse destination)."""
        return self.param.name

    @property
    def along_x(self) -> bool:
        """A force given as its x component (the field is a 3-vector)."""
        return self.param.vector


TRACK_FLAGS = tuple(
    _Flag(part, p) for part, cls in _TRACK_PARTS.items() for p in params_of(cls) if p.name in FLAGS
)
"""The tracking flags, each bound to the Param it sets."""


def _add_scenario_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--preset", default="paper", help=f"named scenario ({', '.join(PRESETS)}; default paper)"
    )
    p.add_argument("--start", nargs=3, type=float, metavar=("X", "Y", "Z"), help="start [m]")
    p.add_argument("--goal", nargs=3, type=float, metavar=("X", "Y", "Z"), help="goal [m]")
    for name in ("eps", "nodes"):
        prm = param(Scenario, name)
        p.add_argument(FLAGS[name], type=int if prm.integer else float, help=prm.help)


def _add_track_flags(p: argparse.ArgumentParser) -> None:
    for f in TRACK_FLAGS:
        kind = int if f.param.integer else float
        p.add_argument(f.flag, type=kind, dest=f.field, help=f.param.help)
    p.add_argument("--ideal", action="store_true", help="no wind, gust, mass error or noise")


def case_from_args(args: argparse.Namespace) -> Case:
    """The preset with the flags that were given applied on top, checked as a whole.

    Raises:
        SamenVizError: naming the first value out of its range.
    """
    scenario = preset(args.preset)
    changes = {
        "start": tuple(args.start) if args.start is not None else None,
        "goal": tuple(args.goal) if args.goal is not None else None,
        "eps": args.eps,
        "nodes": args.nodes,
    }
    scenario = scenario.replace(**{k: v for k, v in changes.items() if v is not None})
    parts: dict[str, Any] = {part: cls() for part, cls in _TRACK_PARTS.items()}
    by_part: dict[str, dict[str, Any]] = {}
    for f in TRACK_FLAGS:
        value = getattr(args, f.field, None)
        if value is not None:
            by_part.setdefault(f.part, {})[f.field] = (value, 0.0, 0.0) if f.along_x else value
    for part, values in by_part.items():  # each part checks the values it is given
        parts[part] = dataclasses.replace(parts[part], **values)
    if getattr(args, "ideal", False):  # no disturbance, whatever else was given (and checked)
        parts["plant"] = dataclasses.replace(PlantParams.ideal(), seed=parts["plant"].seed)
    return Case(scenario=scenario, **parts)


# --------------------------------------------------------------------------------------------
# output
# --------------------------------------------------------------------------------------------


def _wrap(text: str) -> list[str]:
    return textwrap.wrap(text, WRAP)


def format_table1(plan: Plan) -> str:
    """Table 1 of the paper for this plan, with robot times, costs and Theorem 2."""
    from samen_viz.present import cycloid_fit_text, table1, theorem2_verdict

    t = table1(plan)
    lines = [t.title, "", t.text(), ""]
    for note in t.notes:
        lines += _wrap(note)
    if plan.theorem2 is not None:
        lines += ["", *_wrap(theorem2_verdict(plan)), *_wrap(cycloid_fit_text(plan))]
    return "\n".join(lines)


def format_table2(report: TrackReport) -> str:
    """Table 2 of the paper: tracking errors of each controller on each path."""
    from samen_viz.present import table2

    t = table2(report)
    plant, *notes = t.notes
    lines = [t.title, *_wrap(plant), "", t.text(), ""]
    for note in notes:
        lines += _wrap(note)
    return "\n".join(lines)


def _print_json(obj: object) -> None:
    json.dump(obj, sys.stdout)
    sys.stdout.write("\n")


# --------------------------------------------------------------------------------------------
# commands
# --------------------------------------------------------------------------------------------


def _cmd_plan(args: argparse.Namespace) -> int:
    case = case_from_args(args)
    from samen_viz.study.plan import plan_case

    plan = plan_case(case)
    indirect = None
    if args.indirect:
        from samen_viz.checks.indirect import solve_indirect

        indirect = solve_indirect(case.scenario, plan.optimal)
    if args.json:
        out = plan.to_dict()
        if indirect is not None:
            out["indirect"] = indirect.to_dict()
        _print_json(out)
    else:
        print(format_table1(plan))
        if indirect is not None:
            print("\n" + "\n".join(_wrap(indirect.summary())))
    return 0


def _cmd_track(args: argparse.Namespace) -> int:
    case = case_from_args(args)  # every check before any solve
    from samen_viz.study.plan import plan_case
    from samen_viz.study.track import track_case

    plan = plan_case(case)
    report = track_case(case, plan, PATH_NAMES if args.path == "all" else (args.path,))
    if args.json:
        _print_json(report.to_dict())
    else:
        print(format_table2(report))
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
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


def _cmd_atlas(args: argparse.Namespace) -> int:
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


def _cmd_serve(args: argparse.Namespace) -> int:
    from samen_viz.app import serve

    check_number("port", args.port, 0, 65535, integer=True, param="port")
    atlas = None
    if args.atlas is not None:
        from samen_viz.atlas.store import load_atlas

        atlas = load_atlas(args.atlas).folder  # a folder that holds no atlas: exit 2 now
    serve(host=args.host, port=args.port, atlas=atlas)
    return 0


def _cmd_screenshot(args: argparse.Namespace) -> int:
    for name in ("width", "height"):
        check_number(name, getattr(args, name), 64, 4096, "px", integer=True, param=name)
    if not args.out.lower().endswith(".png"):
        raise InvalidParameterError(f"--out must name a .png file, got {args.out!r}")
    case = case_from_args(args)  # before a browser starts
    from samen_viz.app.browser import screenshot

    path = screenshot(Path(args.out), args.width, args.height, case)
    print(f"wrote {path} ({args.width}×{args.height})")
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    param(Scenario, "nodes").check(args.nodes)
    from samen_viz.bench import BenchOptions, format_bench, run_bench

    options = BenchOptions(nodes=args.nodes, peer=args.peer, browser=args.browser, atlas=args.atlas)
    result = run_bench(options)
    if args.json:
        _print_json(result)
    else:
        print(format_bench(result))
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``samen-viz`` argument parser."""
    parser = _Parser(
        prog="samen-viz",
        description="Minimum-time motion of the Samen cable robot: plan, track, visualize.",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    plan = sub.add_parser("plan", help="plan the paths and print Table 1")
    _add_scenario_flags(plan)
    plan.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    plan.add_argument(
        "--indirect",
        action="store_true",
        help="also solve Pontryagin's boundary value problem (needs eps > 0)",
    )
    plan.set_defaults(func=_cmd_plan)

    track = sub.add_parser("track", help="track the planned paths with PID and sliding mode")
    _add_scenario_flags(track)
    track.add_argument(
        "--path",
        choices=(*PATH_NAMES, "all"),
        default="all",
        help="which reference to track (default all)",
    )
    _add_track_flags(track)
    track.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    track.set_defaults(func=_cmd_track)

    report = sub.add_parser("report", help="regenerate the paper's figures and tables")
    _add_scenario_flags(report)
    _add_track_flags(report)
    report.add_argument("--out", required=True, help="the folder to write")
    report.add_argument(
        "--atlas", help="a grid atlas folder: add its columns on horizontal and vertical slices"
    )
    report.set_defaults(func=_cmd_report)

    atlas = sub.add_parser(
        "atlas", help="plan and track over the whole workspace, on Dask (a table per point)"
    )
    _add_scenario_flags(atlas)
    _add_track_flags(atlas)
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
    atlas.set_defaults(func=_cmd_atlas)

    serve = sub.add_parser("serve", help="run the app in the browser (viser)")
    serve.add_argument("--host", default="127.0.0.1", help="interface (default 127.0.0.1)")
    serve.add_argument("--port", type=int, default=8080, help="port (default 8080)")
    serve.add_argument("--atlas", help="an atlas folder to show in the Atlas tab")
    serve.set_defaults(func=_cmd_serve)

    shot = sub.add_parser("screenshot", help="render the app's 3-D view to a PNG, headless")
    _add_scenario_flags(shot)
    _add_track_flags(shot)
    shot.add_argument("--out", required=True, help="the PNG file to write")
    shot.add_argument("--width", type=int, default=1280, help="pixels (default 1280)")
    shot.add_argument("--height", type=int, default=720, help="pixels (default 720)")
    shot.set_defaults(func=_cmd_screenshot)

    bench = sub.add_parser("bench", help="measure planner, tracking and app speed (medians)")
    bench.add_argument("--nodes", type=int, default=60, help="grid nodes (default 60)")
    bench.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    bench.add_argument(
        "--browser",
        action="store_true",
        help="also time the page in headless Chromium: ε step, goal change, drag, launch "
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
    bench.set_defaults(func=_cmd_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, or a usage error already printed as `error: …`
        return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_USAGE
    try:
        return int(args.func(args))
    except SamenVizError as exc:
        print(f"error: {error_text(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        # The reader (``| head``) went away: not an error of ours.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:  # the output could not be written (a full disk): not a bug
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except Exception as exc:  # a bug, not bad input: still no traceback for the user
        print(
            f"error: internal failure ({type(exc).__name__}: {exc}); please report it",
            file=sys.stderr,
        )
        return 1


if __name__ == "__main__":
    sys.exit(main())
