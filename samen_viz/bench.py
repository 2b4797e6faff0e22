"""``samen-viz bench``: the speed figures, measured the same way every time.

A benchmark, not a test: it reports medians over repeats on whatever machine runs it.
"""

from __future__ import annotations

import statistics
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from tqdm import tqdm

from samen_viz.config import Scenario, preset
from samen_viz.planning.optimal import OptimalPlanner
from samen_viz.sim import SimSettings
from samen_viz.sim.kernel import kernel
from samen_viz.study.case import Case
from samen_viz.study.plan import get_planner, plan_case
from samen_viz.study.track import track_case

REPLANS = 20
"""Warm re-plans timed."""

STEP_M = 0.01
"""How far the goal moves between re-plans, as a dragged slider moves it [m]."""

SCALING_NODES = (30, 60, 120, 240)
"""Node counts of the scaling measurement."""

REPEATS = 3
"""Repeats of each cold solve (the median is reported)."""

TRACK_REPEATS = 20
"""Repeats of the six tracking runs."""

UI_UPDATES = 20
"""GUI changes timed in the app (each for ε and for the goal)."""

PEER_NODES = 20
"""Grid of the SLSQP comparison (dense SLSQP does not finish at 60 nodes in minutes)."""

PEER_CAP_S = 60.0
"""Time cap of the SLSQP comparison [s] (6.6 s on a quiet machine; 358 s was seen on a loaded
one)."""


def _advance(bar: tqdm, what: str) -> None:
    bar.set_postfix_str(what, refresh=False)
    bar.update()


def _seeds(scenario: Scenario) -> dict[str, Any]:
    plan = plan_case(Case(scenario), optimal=False)
    return {k: p.trajectory for k, p in plan.paths.items() if p.trajectory is not None}


def run_bench(
    nodes: int = 60,
    replans: int = REPLANS,
    scaling_nodes: tuple[int, ...] = SCALING_NODES,
    repeats: int = REPEATS,
    track_repeats: int = TRACK_REPEATS,
    ui_updates: int = UI_UPDATES,
    peer_nodes: int = PEER_NODES,
    kernel_cache: bool = True,
    progress: Callable[[int, str], tqdm] | None = None,
    peer: bool = False,
    browser: bool = False,
    compile_nlp: bool = True,
    atlas: bool = False,
) -> dict:
    """Measure the optimal planner; returns the ``samen-viz bench --json`` object.

    ``peer`` adds the paper's routes (SLSQP at ``peer_nodes``, capped at ``PEER_CAP_S``, and
    the indirect solve); ``browser`` the in-page figures of ``app/bench_browser.py``;
    ``compile_nlp`` the re-plans with compiled derivatives (and it fills the private cache,
    so that the app's launches below load them); ``atlas`` the atlas on Dask
    (:mod:`samen_viz.atlas.bench`)."""
    if not peer:
        peer_nodes = 0
    sc = preset("paper").replace(nodes=nodes)
    make = progress or (lambda total, label: tqdm(total=total, desc=label, file=sys.stderr))
    steps = (
        1
        + 1
        + 1
        + replans
        + len(scaling_nodes) * repeats
        + track_repeats
        + 2 * ui_updates
        + (1 if peer_nodes else 0)
        + (1 if kernel_cache else 0)
        + (replans if compile_nlp else 0)  # the third 1 above: the compile
    )
    if browser:
        from samen_viz.app.bench_browser import LAUNCHES, STEPS, bench_browser

        steps += 1 + LAUNCHES + 2 * STEPS + 1
    if atlas:
        from samen_viz.atlas.bench import BENCH_ATLAS_STEPS, bench_atlas

        steps += BENCH_ATLAS_STEPS
    out: dict[str, Any] = {"nodes": nodes, "preset": sc.preset, "eps": sc.eps, "replans": replans}
    with make(steps, "bench") as bar:
        t0 = time.perf_counter()
        planner = OptimalPlanner(sc.robot, nodes)
        out["cold_build_ms"] = 1e3 * (time.perf_counter() - t0)
        _advance(bar, "NLP built")

        seeds = _seeds(sc)
        first = planner.plan(sc.start, sc.goal, sc.eps, seeds, warm=False)
        out["cold_plan_ms"] = first.solve_ms
        _advance(bar, "cold plan")

        # the goal moved 1 cm at a time; the timed paths as the app has them (not timed here)
        moves = [
            sc.replace(goal=(sc.goal[0] + STEP_M * i, *sc.goal[1:])) for i in range(1, replans + 1)
        ]
        moves = [(moved, _seeds(moved)) for moved in moves]

        def replan_all(label: str) -> tuple[list[float], list[int], list[str]]:
            ms, iters, starts = [], [], []
            for i, (moved, seeds) in enumerate(moves, 1):
                t0 = time.perf_counter()
                res = planner.plan(moved.start, moved.goal, moved.eps, seeds, warm=True)
                ms.append(1e3 * (time.perf_counter() - t0))
                iters.append(res.iterations)
                starts.append(res.start_used)
                _advance(bar, f"{label} {i}")
            return ms, iters, starts

        replan_ms, iters, starts = replan_all("re-plan")
        out["replan_ms_median"] = statistics.median(replan_ms)
        out["replan_ms_p90"] = float(np.percentile(replan_ms, 90))
        out["replan_iterations_median"] = statistics.median(iters)
        out["replan_warm_fraction"] = starts.count("warm") / len(starts)

        # the same re-plans with the Jacobian and Hessian compiled (as `serve` does in the
        # background; a minute or more the first time, then from the private cache)
        if compile_nlp:
            bar.set_postfix_str("compiling the planner's derivatives (cached after the first run)")
            built = planner.ocp.compile_derivatives()
            out["nlp_compile_ms"] = sum(b.build_ms for b in built.values())
            out["nlp_compile_source"] = ",".join(sorted({b.source for b in built.values()}))
            get_planner(sc.robot, nodes).ocp.compile_derivatives()  # the app's planner: cached
            _advance(bar, "derivatives compiled")
            if planner.ocp.native_derivatives:
                planner.plan(sc.start, sc.goal, sc.eps, _seeds(sc), warm=False)
                native_ms, _, _ = replan_all("re-plan, compiled")
                out["replan_native_ms_median"] = statistics.median(native_ms)
                out["replan_native_ms_p90"] = float(np.percentile(native_ms, 90))
            else:  # no compiler: the compiled re-plans are not run
                bar.update(replans)

        scaling = []
        for n in scaling_nodes:
            p_n = OptimalPlanner(sc.robot, n)
            seeds = _seeds(sc)
            guess = p_n.guess_from(seeds["linear"])
            bounds = p_n.bounds(sc.start, sc.goal)
            times, its = [], []
            for _ in range(repeats):
                sol = p_n.ocp.solve(bounds, sc.eps, guess=guess)
                times.append(sol.solve_ms)
                its.append(sol.iterations)
                _advance(bar, f"{n} nodes")
            scaling.append(
                {
                    "nodes": n,
                    "solve_ms": statistics.median(times),
                    "iterations": int(statistics.median(its)),
                    "build_ms": p_n.build_ms,
                }
            )
        out["scaling"] = scaling

        # tracking: all six runs (3 paths × 2 controllers) at 1 kHz, together
        t0 = time.perf_counter()
        kernel(sc.robot, SimSettings().rate_hz, SimSettings().substeps)
        out["track_build_ms"] = 1e3 * (time.perf_counter() - t0)
        case = Case(sc)
        plan = plan_case(case, planner=planner)
        track_ms = []
        for _ in range(track_repeats):
            track_ms.append(track_case(case, plan).elapsed_ms)
            _advance(bar, "tracking")
        out["track_ms_median"] = statistics.median(track_ms)
        out["track_ms_p90"] = float(np.percentile(track_ms, 90))
        if kernel_cache:
            out.update(_bench_kernel_cache())
            _advance(bar, "kernel cache")

        if peer_nodes:
            out.update(_bench_peer(peer_nodes, bar))
            _advance(bar, "SLSQP and indirect")
        if ui_updates:
            from samen_viz.app.bench import bench_app

            out.update(bench_app(ui_updates, lambda what: _advance(bar, what)))
        if browser:
            out.update(bench_browser(advance=lambda what: _advance(bar, f"page: {what}")))
        if atlas:
            out["atlas"] = bench_atlas(advance=lambda what: _advance(bar, what))
    return out


_KERNEL_START = """
import time
t0 = time.perf_counter()
from samen_viz.config import preset
from samen_viz.sim.kernel import compiled_step
r = compiled_step(preset().robot, 1000.0, 2)
print(r.source, r.build_ms, 1e3 * (time.perf_counter() - t0))
"""


def _bench_kernel_cache() -> dict[str, Any]:
    """Two fresh processes on an empty private cache: the first compiles the tracking kernel,
    the second loads it from the cache (what every later start of the app does)."""
    import os
    import subprocess
    import sys
    import tempfile

    with tempfile.TemporaryDirectory(prefix="samen_viz_bench_") as tmp:
        env = {**os.environ, "XDG_CACHE_HOME": tmp}
        runs = [
            subprocess.run(
                [sys.executable, "-c", _KERNEL_START],
                capture_output=True,
                text=True,
                env=env,
                check=True,
                timeout=600,
            ).stdout.split()
            for _ in range(2)
        ]
    (src1, build1, start1), (src2, build2, start2) = runs
    return {
        "kernel_first_source": src1,
        "kernel_compile_ms": float(build1),
        "kernel_second_source": src2,
        "kernel_cache_load_ms": float(build2),
        "kernel_cache_saved_ms": float(build1) - float(build2),
        "kernel_process_first_ms": float(start1),
        "kernel_process_second_ms": float(start2),
    }


def _bench_peer(nodes: int, bar: tqdm | None = None) -> dict[str, Any]:
    """The paper's routes: SLSQP on the same NLP (at ``nodes``: it is dense) against IPOPT,
    and the indirect boundary-value solve at the default grid."""
    from samen_viz.checks.indirect import solve_indirect
    from samen_viz.checks.peer import solve_with_slsqp

    sc = preset("paper").replace(nodes=nodes)
    seeds = _seeds(sc)
    planner = OptimalPlanner(sc.robot, nodes)
    ours = planner.plan(sc.start, sc.goal, sc.eps, seeds, warm=False)
    ipopt = planner.ocp.solve(
        planner.bounds(sc.start, sc.goal), sc.eps, guess=planner.guess_from(seeds["linear"])
    )

    def moved(k: int, seconds: float) -> None:
        if bar is not None:
            bar.set_postfix_str(f"SLSQP iteration {k}, {seconds:.0f} s of {PEER_CAP_S:g}")

    peer = solve_with_slsqp(
        planner,
        sc.start_world,
        sc.goal_world,
        sc.eps,
        seeds["linear"],
        time_cap_s=PEER_CAP_S,
        on_iteration=moved,
    )
    sc60 = preset("paper")
    direct = plan_case(Case(sc60)).optimal
    ind_ms = [solve_indirect(sc60, direct).solve_ms for _ in range(3)]
    return {
        "peer_nodes": nodes,
        "peer_slsqp_ms": peer.solve_ms,
        "peer_ipopt_ms": ipopt.solve_ms,
        "speedup_vs_slsqp": peer.solve_ms / ipopt.solve_ms,
        "peer_cost_rel_diff": (peer.cost - ours.cost) / ours.cost,
        "peer_slsqp_status": peer.message,
        "indirect_ms": statistics.median(ind_ms),
    }


def format_bench(result: dict) -> str:
    """The bench figures as readable lines."""
    lines = [
        f"optimal planner, preset {result['preset']}, ε = {result['eps']:g}, "
        f"{result['nodes']} nodes (medians)",
        f"  cold build            {result['cold_build_ms']:8.1f} ms",
        f"  cold plan (all starts){result['cold_plan_ms']:8.1f} ms",
        f"  warm re-plan median   {result['replan_ms_median']:8.1f} ms   (target ≤ 8 ms; "
        f"goal moved {1e3 * STEP_M:g} mm a step, {result['replans']} re-plans)",
        f"  warm re-plan p90      {result['replan_ms_p90']:8.1f} ms",
    ]
    if "replan_native_ms_median" in result:
        lines.append(
            f"  … derivatives compiled{result['replan_native_ms_median']:8.1f} ms   "
            f"(target ≤ 8 ms); p90 {result['replan_native_ms_p90']:.1f} ms; compile "
            f"{result['nlp_compile_ms'] / 1e3:.1f} s ({result['nlp_compile_source']})"
        )
    lines += [
        "  one cold solve from the timed line, by node count:",
    ]
    for row in result["scaling"]:
        lines.append(
            f"    {row['nodes']:4d} nodes  {row['solve_ms']:8.1f} ms  "
            f"({row['iterations']} iterations; build {row['build_ms']:.0f} ms)"
        )
    lines += [
        "tracking, 3 paths × 2 controllers at 1 kHz, together (medians)",
        f"  six runs              {result['track_ms_median']:8.1f} ms   (target ≤ 30 ms); "
        f"p90 {result['track_ms_p90']:.1f} ms",
        f"  kernel build          {result['track_build_ms']:8.1f} ms   (once a process)",
    ]
    if "kernel_compile_ms" in result:
        lines += [
            "tracking kernel on a fresh private cache, two new processes",
            f"  first start ({result['kernel_first_source']})  "
            f"{result['kernel_compile_ms']:8.0f} ms   "
            f"(import to kernel {result['kernel_process_first_ms']:.0f} ms)",
            f"  second start ({result['kernel_second_source']})    "
            f"{result['kernel_cache_load_ms']:8.0f} ms   "
            f"(import to kernel {result['kernel_process_second_ms']:.0f} ms); "
            f"saved {result['kernel_cache_saved_ms']:.0f} ms a start",
        ]
    if "peer_slsqp_ms" in result:
        lines += [
            f"the paper's routes (SLSQP at {result['peer_nodes']} nodes; indirect at 60)",
            f"  SLSQP                 {result['peer_slsqp_ms']:8.0f} ms   "
            f"(×{result['speedup_vs_slsqp']:.0f} IPOPT's {result['peer_ipopt_ms']:.0f} ms; "
            f"J {100 * result['peer_cost_rel_diff']:+.2f} %; {result['peer_slsqp_status']})",
            f"  indirect (solve_bvp)  {result['indirect_ms']:8.0f} ms",
        ]
    if "ui_update_ms_median" in result:
        lines += [
            "app in-process, GUI change → Table 1 sent (the plan) / whole result set (medians)",
            f"  ε slider step         {result.get('ui_plan_ms_median', float('nan')):8.1f} ms   "
            f"(target ≤ 40 ms) / {result['ui_update_ms_median']:.1f} ms; "
            f"p90 {result.get('ui_plan_ms_p90', float('nan')):.1f} / "
            f"{result['ui_update_ms_p90']:.1f} ms",
            f"  goal moved 1 cm       {result.get('ui_plan_goal_ms_median', float('nan')):8.1f} ms"
            f"   (target ≤ 50 ms) / {result['ui_update_goal_ms_median']:.1f} ms; "
            f"p90 {result.get('ui_plan_goal_ms_p90', float('nan')):.1f} / "
            f"{result['ui_update_goal_ms_p90']:.1f} ms",
            f"  animation frame       {result['animation_frame_ms_median']:8.1f} ms   "
            f"(60 fps = 16.7 ms); p90 {result['animation_frame_ms_p90']:.1f} ms",
        ]
    if "browser_eps_ms_median" in result:
        r = result
        lines += [
            "the page in headless Chromium, input → Table 1 drawn (medians; p90)",
            f"  ε slider step         {r['browser_eps_ms_median']:8.0f} ms   (target ≤ 100 ms); "
            f"p90 {r['browser_eps_ms_p90']:.0f} ms",
            f"  goal moved 1 cm       {r['browser_goal_ms_median']:8.0f} ms   (target ≤ 120 ms); "
            f"p90 {r['browser_goal_ms_p90']:.0f} ms",
            f"  drag, 2 s             {r['browser_drag_updates_per_s']:8.1f} results/s "
            f"(target ≥ 8); the last {r['browser_drag_last_after_end_ms']:.0f} ms after the "
            "drag's end (target ≤ 150 ms)",
            f"  launch → first result {r['first_result_cached_s_median']:8.2f} s    cached "
            f"(target ≤ 2 s); p90 {r['first_result_cached_s_p90']:.2f} s"
            + (
                f"; clean cache {r['first_result_clean_s']:.2f} s (target ≤ 6 s)"
                if "first_result_clean_s" in r
                else ""
            ),
        ]
    if "atlas" in result:
        from samen_viz.atlas.bench import format_atlas_bench

        lines += format_atlas_bench(result["atlas"])
    return "\n".join(lines)


_TABLE_ROWS = (
    # (label, key of the median, key of the p90 or None, unit, target)
    ("warm re-plan, 60 nodes (server)", "replan_ms_median", "replan_ms_p90", "ms", "≤ 8 ms"),
    (
        "warm re-plan, derivatives compiled",
        "replan_native_ms_median",
        "replan_native_ms_p90",
        "ms",
        "≤ 8 ms",
    ),
    (
        "six tracking runs at 1 kHz (server)",
        "track_ms_median",
        "track_ms_p90",
        "ms",
        "≤ 10 ms",
    ),
    ("ε slider step, server: Table 1 sent", "ui_plan_ms_median", "ui_plan_ms_p90", "ms", "≤ 40 ms"),
    ("ε slider step, server: whole result", "ui_update_ms_median", "ui_update_ms_p90", "ms", "—"),
    (
        "goal moved 1 cm, server: Table 1 sent",
        "ui_plan_goal_ms_median",
        "ui_plan_goal_ms_p90",
        "ms",
        "≤ 50 ms",
    ),
    (
        "goal moved 1 cm, server: whole result",
        "ui_update_goal_ms_median",
        "ui_update_goal_ms_p90",
        "ms",
        "—",
    ),
    (
        "ε slider step, in the page",
        "browser_eps_ms_median",
        "browser_eps_ms_p90",
        "ms",
        "≤ 100 ms",
    ),
    (
        "goal moved 1 cm, in the page",
        "browser_goal_ms_median",
        "browser_goal_ms_p90",
        "ms",
        "≤ 120 ms",
    ),
    ("2 s drag: results drawn per second", "browser_drag_updates_per_s", None, "/s", "≥ 8"),
    (
        "2 s drag: last result after its end",
        "browser_drag_last_after_end_ms",
        None,
        "ms",
        "≤ 150 ms",
    ),
    (
        "launch → first result, cached",
        "first_result_cached_s_median",
        "first_result_cached_s_p90",
        "s",
        "≤ 2 s",
    ),
    ("launch → first result, clean cache", "first_result_clean_s", None, "s", "≤ 6 s"),
    (
        "animation frame (server)",
        "animation_frame_ms_median",
        "animation_frame_ms_p90",
        "ms",
        "16.7 ms",
    ),
)


def bench_markdown(result: dict) -> str:
    """The bench figures as the README's Markdown table (rows the result has)."""

    def fmt(value: float, unit: str) -> str:
        if unit == "s":
            return f"{value:.2f} s"
        return f"{value:.1f} {unit}" if value < 100 else f"{value:.0f} {unit}"

    lines = ["| figure | median | p90 | target |", "|---|--:|--:|---|"]
    for label, key, p90, unit, target in _TABLE_ROWS:
        if key not in result:
            continue
        spread = fmt(result[p90], unit) if p90 and p90 in result else "—"
        lines.append(f"| {label} | {fmt(result[key], unit)} | {spread} | {target} |")
        if key == "browser_drag_updates_per_s" and "browser_drag_changes" in result:
            from samen_viz.app.bench_browser import DRAG_PERIOD_S, DRAG_S

            typed = result["browser_drag_changes"] / DRAG_S
            lines.append(
                f"| 2 s drag: goals typed per second | {fmt(typed, '/s')} | — | "
                f"{1 / DRAG_PERIOD_S:g} asked |"
            )
    return "\n".join(lines) + "\n"
