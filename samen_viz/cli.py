"""The command line: ``samen-viz plan`` (more subcommands come with the planner, tracking and
app). Bad input prints ``error: …`` on stderr and exits 2, never a traceback."""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

from samen_viz.case import validate_scenario
from samen_viz.config import MAX_NODES, MIN_NODES, PATH_NAMES, PRESETS, Scenario, preset
from samen_viz.control import PID, SlidingMode
from samen_viz.errors import InvalidParameterError, SamenVizError
from samen_viz.sim import PlantParams, SimSettings

if TYPE_CHECKING:  # the planners load scipy (a second): imported once the input is checked
    from samen_viz.study import Plan, TrackReport

EXIT_USAGE = 2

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


def _add_scenario_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--preset", default="paper", help=f"named scenario ({', '.join(PRESETS)}; default paper)"
    )
    p.add_argument("--start", nargs=3, type=float, metavar=("X", "Y", "Z"), help="start [m]")
    p.add_argument("--goal", nargs=3, type=float, metavar=("X", "Y", "Z"), help="goal [m]")
    p.add_argument("--eps", type=float, help="effort weight ε of Eq. (2.20) [1/(N·m)]")
    p.add_argument(
        "--nodes",
        type=int,
        help=f"optimal planner's grid nodes ({MIN_NODES} to {MAX_NODES}; default 60)",
    )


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
    if fit.available:
        fit_text = (
            f"Least-squares cycloid fit (2.26): r = {fit.r:.4f} m, offset a = {fit.offset:.4f} "
            f"m, RMS {1e3 * fit.rms:.1f} mm, max {1e3 * fit.max:.1f} mm ({ref}the paper fits "
            "r = 0.82 m for its own case)."
        )
    else:
        fit_text = f"Least-squares cycloid fit (2.26): no fit — {fit.reason}."
    paragraphs = [f"Theorem 2 (the optimal path is a brachistochrone): {verdict}.", fit_text]
    return [line for p in paragraphs for line in textwrap.wrap(p, 90)]


def _cmd_plan(args: argparse.Namespace) -> int:
    scenario = validate_scenario(scenario_from_args(args))
    from samen_viz.study import plan_scenario

    plan = plan_scenario(scenario)
    indirect = None
    if args.indirect:
        from samen_viz.checks.indirect import solve_indirect

        indirect = solve_indirect(scenario, plan.optimal)
    if args.json:
        out = plan.to_dict()
        if indirect is not None:
            out["indirect"] = indirect.to_dict()
        json.dump(out, sys.stdout)
        sys.stdout.write("\n")
    else:
        print(format_table1(plan))
        if indirect is not None:
            print(format_indirect(indirect))
    return 0


def format_indirect(r) -> str:
    """The indirect (Pontryagin) cross-check in one paragraph."""
    return "\n" + "\n".join(textwrap.wrap(r.summary(), 90))


def format_table2(report: TrackReport) -> str:
    """Table 2 of the paper: tracking errors of each controller on each path."""
    st = report.settings
    plant = (
        f"mass {100 * st['mass_error']:+g} %, wind {_vec(st['wind_N'])} N, gust peak "
        f"{_vec(st['gust_peak_N'])} N from {st['gust_start_s']:g} s for "
        f"{st['gust_duration_s']:g} s, position noise σ = {1e3 * st['noise_std_m']:g} mm"
    )
    lines = [
        f"Table 2 — tracking at {st['rate_hz']:g} Hz, goal held {st['settle_s']:g} s after the "
        "reference ends",
        *textwrap.wrap(f"plant vs model: {plant}", 90),
        "",
        f"{'path':<17}{'controller':<12}{'MAE [mm]':>9}{'SSE [m²]':>11}{'RMS [mm]':>10}"
        f"{'max [mm]':>10}{'final [mm]':>11}{'peak T [N]':>11}{'saturated':>10}",
    ]
    label = {"pid": "PID", "smc": "sliding mode"}
    for r in report.results:
        m = r.metrics
        lines.append(
            f"{r.path:<17}{label.get(r.controller, r.controller):<12}{1e3 * m.mae:>9.3f}"
            f"{m.sse:>11.3e}{1e3 * m.rms:>10.3f}{1e3 * m.max_error:>10.3f}"
            f"{1e3 * m.final_error:>11.3f}{m.peak_tension:>11.1f}"
            f"{100 * m.saturated_fraction:>9.1f}%"
        )
    for path, reason in report.skipped.items():
        lines.append(f"{path:<17}not tracked: {reason}")
    lines += [
        "",
        "e_k = ‖p_k − p_ref,k‖ at every control sample; SSE = Σ e_k², MAE = Σ e_k / n, Eq. (3.1);",
        *textwrap.wrap(
            f"saturated: samples where the cables delivered a force more than "
            f"{st['saturation_tol_N']:g} N away from the controller's request.",
            90,
        ),
    ]
    return "\n".join(lines)


def _vec(v: Sequence[float]) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"


def _track_settings(args: argparse.Namespace) -> tuple[PID, SlidingMode, PlantParams, SimSettings]:
    pid_defaults, smc_defaults = PID(), SlidingMode()
    pid = PID(
        kp=pid_defaults.kp if args.kp is None else args.kp,
        ki=pid_defaults.ki if args.ki is None else args.ki,
        kd=pid_defaults.kd if args.kd is None else args.kd,
    )
    smc = SlidingMode(
        lam=smc_defaults.lam if args.smc_lambda is None else args.smc_lambda,
        k=smc_defaults.k if args.smc_k is None else args.smc_k,
        phi=smc_defaults.phi if args.smc_phi is None else args.smc_phi,
    )
    if args.ideal:
        plant = PlantParams.ideal()
    else:
        base = PlantParams()
        plant = PlantParams(
            mass_error=base.mass_error if args.mass_error is None else args.mass_error,
            wind=base.wind if args.wind is None else (args.wind, 0.0, 0.0),
            gust=base.gust if args.gust is None else (args.gust, 0.0, 0.0),
            noise_std=base.noise_std if args.noise is None else args.noise,
            seed=args.seed,
        )
    return pid, smc, plant, SimSettings(rate_hz=args.rate, settle=args.settle)


def _cmd_track(args: argparse.Namespace) -> int:
    pid, smc, plant, settings = _track_settings(args)  # every check before any solve
    scenario = validate_scenario(scenario_from_args(args))
    from samen_viz.study import plan_scenario, track_plan

    plan = plan_scenario(scenario)
    paths = PATH_NAMES if args.path == "all" else (args.path,)
    report = track_plan(plan, (pid, smc), plant, settings, paths)
    if args.json:
        json.dump(report.to_dict(), sys.stdout)
        sys.stdout.write("\n")
    else:
        print(format_table2(report))
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from samen_viz.report import SWEEP_EPS, make_report

    scenario = validate_scenario(scenario_from_args(args))  # before any figure
    from tqdm import tqdm

    with tqdm(total=5 + len(SWEEP_EPS), desc="report", unit="step", file=sys.stderr) as bar:

        def step(what: str) -> None:
            bar.set_postfix_str(what)
            bar.update()

        report = make_report(scenario, Path(args.out), progress=step)
    print(f"wrote {len(report.files)} files to {report.folder}")
    print(report.data["theorem2"])
    return 0


def _cmd_serve(args: argparse.Namespace) -> int:
    from samen_viz.app import serve

    if not 0 <= args.port <= 65535:
        raise InvalidParameterError(f"port must be from 0 to 65535, got {args.port}")
    serve(host=args.host, port=args.port)
    return 0


def _cmd_screenshot(args: argparse.Namespace) -> int:
    from samen_viz.app.browser import screenshot
    from samen_viz.app.engine import Settings

    for name in ("width", "height"):
        value = getattr(args, name)
        if not 64 <= value <= 4096:
            raise InvalidParameterError(f"{name} must be from 64 to 4096 px, got {value}")
    if not args.out.lower().endswith(".png"):
        raise InvalidParameterError(f"--out must name a .png file, got {args.out!r}")
    scenario = validate_scenario(scenario_from_args(args))  # before a browser starts
    path = screenshot(Path(args.out), args.width, args.height, Settings(scenario=scenario))
    print(f"wrote {path} ({args.width}×{args.height})")
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from samen_viz.bench import format_bench, run_bench

    if not MIN_NODES <= args.nodes <= MAX_NODES:
        raise InvalidParameterError(
            f"nodes must be from {MIN_NODES} to {MAX_NODES}, got {args.nodes!r}"
        )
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
    track.add_argument("--kp", type=float, help=f"PID Kp [N/m] (default {PID().kp:g})")
    track.add_argument("--ki", type=float, help=f"PID Ki [N/(m·s)] (default {PID().ki:g})")
    track.add_argument("--kd", type=float, help=f"PID Kd [N·s/m] (default {PID().kd:g})")
    track.add_argument(
        "--smc-lambda", type=float, help=f"sliding-mode Λ [1/s] (default {SlidingMode().lam:g})"
    )
    track.add_argument(
        "--smc-k", type=float, help=f"sliding-mode K [N] (default {SlidingMode().k:g})"
    )
    track.add_argument(
        "--smc-phi", type=float, help=f"boundary layer φ [m/s] (default {SlidingMode().phi:g})"
    )
    track.add_argument(
        "--wind", type=float, help=f"steady wind along +x [N] (default {PlantParams().wind[0]:g})"
    )
    track.add_argument(
        "--gust", type=float, help=f"gust peak along +x [N] (default {PlantParams().gust[0]:g})"
    )
    track.add_argument(
        "--mass-error",
        type=float,
        help=f"plant mass error, fraction (default {PlantParams().mass_error:+g})",
    )
    track.add_argument("--noise", type=float, help="position noise σ [m] (default 0)")
    track.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    track.add_argument("--rate", type=float, default=1000.0, help="control rate [Hz]")
    track.add_argument("--settle", type=float, default=0.2, help="goal hold after the end [s]")
    track.add_argument("--ideal", action="store_true", help="no wind, gust, mass error or noise")
    track.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    track.set_defaults(func=_cmd_track)

    report = sub.add_parser("report", help="regenerate the paper's figures and tables")
    _add_scenario_flags(report)
    report.add_argument("--out", required=True, help="the folder to write")
    report.set_defaults(func=_cmd_report)

    serve = sub.add_parser("serve", help="run the app in the browser (viser)")
    serve.add_argument("--host", default="127.0.0.1", help="interface (default 127.0.0.1)")
    serve.add_argument("--port", type=int, default=8080, help="port (default 8080)")
    serve.set_defaults(func=_cmd_serve)

    shot = sub.add_parser("screenshot", help="render the app's 3-D view to a PNG, headless")
    _add_scenario_flags(shot)
    shot.add_argument("--out", required=True, help="the PNG file to write")
    shot.add_argument("--width", type=int, default=1280, help="pixels (default 1280)")
    shot.add_argument("--height", type=int, default=720, help="pixels (default 720)")
    shot.set_defaults(func=_cmd_screenshot)

    bench = sub.add_parser("bench", help="measure planner, tracking and app speed (medians)")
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
