"""The command line: ``samen-viz plan`` (more subcommands come with the planner, tracking and
app). Bad input prints ``error: …`` on stderr and exits 2, never a traceback."""

from __future__ import annotations

import argparse
import json
import os
import sys
import textwrap
from collections.abc import Sequence
from typing import NoReturn

from samen_viz.config import PRESETS, Scenario, preset
from samen_viz.errors import InvalidParameterError, SamenVizError
from samen_viz.study import Plan, plan_scenario

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors read ``error: …`` and exit 2."""

    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"error: {message}\n")


def _add_scenario_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--preset", default="paper", help=f"named scenario ({', '.join(PRESETS)}; default paper)"
    )
    p.add_argument("--start", nargs=3, type=float, metavar=("X", "Y", "Z"), help="start [m]")
    p.add_argument("--goal", nargs=3, type=float, metavar=("X", "Y", "Z"), help="goal [m]")
    p.add_argument("--eps", type=float, help="effort weight ε of Eq. (2.20) [1/(N·m)]")
    p.add_argument("--nodes", type=int, help="optimal planner's grid nodes (≥ 10)")


def scenario_from_args(args: argparse.Namespace) -> Scenario:
    """The preset with the flags that were given applied on top."""
    sc = preset(args.preset)
    changes: dict[str, object] = {}
    if args.start is not None:
        changes["start"] = tuple(args.start)
    if args.goal is not None:
        changes["goal"] = tuple(args.goal)
    if args.eps is not None:
        changes["eps"] = args.eps
    if args.nodes is not None:
        changes["nodes"] = args.nodes
    return sc.replace(**changes) if changes else sc


def _fmt_time(x: float | None) -> str:
    return "—" if x is None else f"{x:.4f}"


def _fmt(x: float | None, digits: int = 4) -> str:
    return "—" if x is None else f"{x:.{digits}f}"


def format_table1(plan: Plan) -> str:
    """Table 1 of the paper for this scenario, with robot times, costs and Theorem 2."""
    sc = plan.scenario
    start = ", ".join(f"{v:g}" for v in sc.start)
    goal = ", ".join(f"{v:g}" for v in sc.goal)
    lines = [
        f"Table 1 — preset {sc.preset}: start ({start}) m → goal ({goal}) m, at rest at both; "
        f"ε = {sc.eps:g}",
        "",
        f"{'path':<17}{'bead time [s]':>15}{'robot time [s]':>16}{'J [s]':>11}  note",
    ]
    if plan.optimal is not None:
        opt = plan.optimal
        lines.append(
            f"{'optimal':<17}{'—':>15}{opt.time:>16.4f}{opt.cost:>11.4f}  "
            f"won from: {opt.start_used}"
        )
    labels = {"brachistochrone": "brachistochrone", "linear": "straight line"}
    for name, p in plan.paths.items():
        note = ""
        if name == "brachistochrone" and p.extras.get("theta_end_rad") is not None:
            r = p.extras.get("r_m")
            note = (
                "vertical drop (r → ∞)"
                if r is None
                else f"r = {r:.4f} m, θ_end = {p.extras['theta_end_rad']:.4f} rad"
            )
        if not p.available:
            note = f"unavailable: {p.reason}"
        lines.append(
            f"{labels.get(name, name):<17}{_fmt(p.bead_time):>15}"
            f"{_fmt(p.robot_time):>16}{_fmt(p.cost):>11}  {note}".rstrip()
        )
    lines += [
        "",
        "bead time: a frictionless bead released at rest under gravity alone, arriving with",
        "speed (the paper's Table 1); robot time: the fastest rest-to-rest motion along the",
        "path within the tension and velocity bounds; J = t_f + ε² ∫ Σ τ² dt, Eq. (2.20).",
    ]
    if plan.theorem2 is not None:
        lines += ["", *format_theorem2(plan)]
    return "\n".join(lines)


def format_theorem2(plan: Plan) -> list[str]:
    """The Theorem 2 verdict and the cycloid fit, as readable lines."""
    assert plan.theorem2 is not None
    fit, cmp = plan.theorem2.fit, plan.theorem2.comparison
    tol_mm = 1e3 * cmp.tolerance
    if not cmp.available:
        verdict = f"cannot hold — there is no brachistochrone here ({cmp.reason})"
    elif cmp.is_brachistochrone:
        verdict = (
            f"holds — the optimal path stays within {1e3 * cmp.max_distance:.1f} mm of the "
            f"brachistochrone (tolerance {tol_mm:.1f} mm, 1 % of the start–goal distance)"
        )
    else:
        verdict = (
            f"does not hold — the optimal path strays up to {1e3 * cmp.max_distance:.1f} mm "
            f"from the brachistochrone (tolerance {tol_mm:.1f} mm, 1 % of the start–goal "
            "distance)"
        )
    cyc_r = plan.cycloid.r
    ref = f"the brachistochrone has r = {cyc_r:.4f} m; " if cyc_r is not None else ""
    paragraphs = [
        f"Theorem 2 (the optimal path is a brachistochrone): {verdict}.",
        f"Least-squares cycloid fit (2.26): r = {fit.r:.4f} m, offset a = {fit.offset:.4f} m, "
        f"RMS {1e3 * fit.rms:.1f} mm, max {1e3 * fit.max:.1f} mm ({ref}the paper fits "
        "r = 0.82 m for its own case).",
    ]
    return [line for p in paragraphs for line in textwrap.wrap(p, 90)]


def _cmd_plan(args: argparse.Namespace) -> int:
    plan = plan_scenario(scenario_from_args(args))
    if args.json:
        json.dump(plan.to_dict(), sys.stdout)
        sys.stdout.write("\n")
    else:
        print(format_table1(plan))
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from samen_viz.bench import format_bench, run_bench

    if args.nodes < 10:
        raise InvalidParameterError(f"nodes must be ≥ 10, got {args.nodes!r}")
    result = run_bench(nodes=args.nodes)
    if args.json:
        json.dump(result, sys.stdout)
        sys.stdout.write("\n")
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
    plan.set_defaults(func=_cmd_plan)

    bench = sub.add_parser("bench", help="measure planner speed (medians)")
    bench.add_argument("--nodes", type=int, default=60, help="grid nodes (default 60)")
    bench.add_argument("--json", action="store_true", help="print one JSON object on stdout")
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
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        # The reader (``| head``) went away: not an error of ours.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug, not bad input: still no traceback for the user
        print(
            f"error: internal failure ({type(exc).__name__}: {exc}); please report it",
            file=sys.stderr,
        )
        return 1


if __name__ == "__main__":
    sys.exit(main())
