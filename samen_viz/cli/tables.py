"""The commands that print their result on stdout, a table or one JSON object (``--json``):
``plan`` (Table 1), ``track`` (Table 2) and ``bench``; and the two that print what a case is
made of: ``presets`` (one line each) and ``scenario`` (a case's scenario file)."""

from __future__ import annotations

import argparse
import json
import sys
import textwrap
from typing import TYPE_CHECKING

from samen_viz.cli.cables import cable_files, write_cable_files
from samen_viz.cli.flags import case_from_args
from samen_viz.config import PATH_NAMES, PRESET_NOTES, PRESETS
from samen_viz.errors import InvalidParameterError

if TYPE_CHECKING:  # the planners load scipy (a second): imported once the input is checked
    from samen_viz.study.plan import Plan
    from samen_viz.study.track import TrackReport

WRAP = 90
"""Width of the command line's paragraphs."""


def _wrap(text: str) -> list[str]:
    return textwrap.wrap(text, WRAP)


def format_table1(plan: Plan) -> str:
    """Table 1 of the paper for this plan, with robot times, costs and Theorem 2; a shot's
    segment by segment, with Theorem 2 for each segment that has a brachistochrone."""
    from samen_viz.present import (
        cycloid_fit_text,
        segment_verdicts,
        shot_table1,
        table1,
        theorem2_verdict,
    )

    shot = plan.scenario.is_shot
    t = shot_table1(plan) if shot else table1(plan)
    lines = [t.title, "", t.text(), ""]
    for note in t.notes:
        lines += _wrap(note)
    if plan.segment_checks:
        lines += [""]
        for verdict in segment_verdicts(plan):
            lines += _wrap(verdict)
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


def _refuse_for_a_shot(flag: str, given: bool, why: str) -> None:
    if given:
        raise InvalidParameterError(f"{flag} is for a move, not a shot: {why}")


def cmd_plan(args: argparse.Namespace) -> int:
    case = case_from_args(args, shots=True)
    shot = case.scenario.is_shot
    if shot:
        _refuse_for_a_shot(
            "--indirect", args.indirect, "the indirect method solves one rest-to-rest move"
        )
        _refuse_for_a_shot(
            "--check-nodes",
            getattr(args, "check_nodes", False),
            "the node check re-plans one move on twice the nodes",
        )
    files = cable_files(getattr(args, "cables", None), PATH_NAMES)  # before any solve
    from samen_viz.study.plan import plan_case

    plan = plan_case(case)
    if files:
        missing = {n: p.reason or "" for n, p in plan.paths.items()}
        write_cable_files(files, plan.cables(), missing)
    indirect = None
    if args.indirect:
        from samen_viz.checks.indirect import solve_indirect

        indirect = solve_indirect(case.scenario, plan.optimal)
    nodes = None
    if getattr(args, "check_nodes", False):
        from samen_viz.study.plan import check_nodes

        nodes = check_nodes(case, plan)
    if args.json:
        out = plan.to_dict(case)  # its scenario block: the whole case, a scenario file
        if indirect is not None:
            out["indirect"] = indirect.to_dict()
        if nodes is not None:
            out["discretisation"] = nodes.to_dict()
        _print_json(out)
    else:
        print(format_table1(plan))
        if indirect is not None:
            print("\n" + "\n".join(_wrap(indirect.summary())))
        if nodes is not None:
            print("\n" + nodes.summary())
    return 0


def cmd_track(args: argparse.Namespace) -> int:
    case = case_from_args(args, shots=True)  # every check before any solve
    paths = PATH_NAMES if args.path == "all" else (args.path,)
    runs = [(p, c.name) for p in paths for c in case.controllers]
    files = cable_files(getattr(args, "cables", None), [f"{p}-{c}" for p, c in runs])
    from samen_viz.study.plan import plan_case
    from samen_viz.study.track import track_case

    plan = plan_case(case)
    report = track_case(case, plan, paths)
    if files:
        commands = {f"{r.path}-{r.controller}": report.cables(r) for r in report.results}
        missing = {f"{p}-{c}": report.skipped.get(p, "") for p, c in runs}
        write_cable_files(files, commands, missing)
    if args.json:
        _print_json(report.to_dict())
    else:
        print(format_table2(report))
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    case = case_from_args(args)  # --nodes checked here, as the scenario's
    if args.against is not None:
        return _bench_against(args)
    from samen_viz.bench import BenchOptions, format_bench, run_bench

    options = BenchOptions(
        nodes=case.scenario.nodes,
        case=case,
        peer=args.peer,
        browser=args.browser,
        atlas=args.atlas,
    )
    result = run_bench(options)
    if args.json:
        _print_json(result)
    else:
        print(format_bench(result))
    return 0


def _bench_against(args: argparse.Namespace) -> int:
    from pathlib import Path

    from tqdm import tqdm

    from samen_viz.bench.against import (
        LAUNCHES,
        AgainstError,
        environment_python,
        format_against,
        run_against,
    )

    if args.rounds < 1:  # both before a bar is drawn
        raise AgainstError(f"--rounds must be at least 1, got {args.rounds}")
    environment_python(Path(args.against))
    launches = LAUNCHES if args.browser else 0
    steps = 2 * args.rounds + (1 if launches else 0)
    with tqdm(total=steps, desc="bench --against", file=sys.stderr) as bar:

        def advance(what: str) -> None:
            bar.set_postfix_str(what, refresh=False)
            bar.update()

        result = run_against(
            Path(args.against), args.nodes, args.rounds, advance=advance, launches=launches
        )
    if args.json:
        _print_json(result)
    else:
        print(format_against(result))
    return 0


def cmd_presets(args: argparse.Namespace) -> int:
    for name, sc in PRESETS.items():
        start = ", ".join(f"{x:g}" for x in sc.start)
        goal = ", ".join(f"{x:g}" for x in sc.goal)
        note = PRESET_NOTES.get(name) or f"start ({start}) m → goal ({goal}) m, ε = {sc.eps:g}"
        print(f"{name}: {note}")
    return 0


def cmd_scenario(args: argparse.Namespace) -> int:
    from samen_viz.scenario_file import case_to_toml

    sys.stdout.write(case_to_toml(case_from_args(args, shots=True)))
    return 0
