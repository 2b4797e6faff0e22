"""The library's speed: the optimal planner (cold build, cold plan, warm re-plans, compiled
derivatives, one cold solve by node count), the six tracking runs, and the tracking kernel's
private cache. Only the public planning API is used (:mod:`samen_viz.study.plan`,
:class:`~samen_viz.planning.optimal.OptimalPlanner`)."""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Any

from samen_viz.bench.suite import BenchOptions, Figures, Progress, Suite, spread
from samen_viz.config import Scenario
from samen_viz.planning.optimal import OptimalPlan, OptimalPlanner, polish_plan
from samen_viz.sim.kernel import kernel
from samen_viz.study.case import Case
from samen_viz.study.plan import get_planner, plan_case
from samen_viz.study.track import track_case
from samen_viz.trajectory import Trajectory

STEP_M = 0.01
"""How far the goal moves between re-plans, as a dragged slider moves it [m]."""


def seeds_of(scenario: Scenario) -> dict[str, Trajectory]:
    """The timed classic paths of a scenario, by name: the optimal planner's seeds."""
    plan = plan_case(Case(scenario), optimal=False)
    return {k: p.trajectory for k, p in plan.paths.items() if p.trajectory is not None}


def bench_scenario(options: BenchOptions) -> Scenario:
    """The options' scenario (the paper preset by default) at their node count."""
    return options.case.scenario.replace(nodes=options.nodes)


# --- the optimal planner ------------------------------------------------------------------


def _planner_steps(o: BenchOptions) -> int:
    compiled = 1 + o.replans if o.compile_nlp else 0
    return 3 + o.replans + compiled + len(o.scaling_nodes) * o.repeats


def _run_planner(o: BenchOptions, progress: Progress) -> Figures:
    advance = progress.advance
    sc = bench_scenario(o)
    out: Figures = {}
    t0 = time.perf_counter()
    planner = OptimalPlanner(sc.robot, o.nodes)
    out["cold_build_ms"] = 1e3 * (time.perf_counter() - t0)
    advance("NLP built")
    # the warm re-plans in the VM as the app makes them once its planner has them: with the
    # CSE'd derivatives (loaded at build when cached; else built now, seconds, and cached)
    if not planner.cse_derivatives:
        progress.note("building the planner's CSE'd derivatives (cached after the first run)")
    cse = planner.build_cse_derivatives()
    out["cse_build_ms"] = sum(c.build_ms for c in cse.values())
    out["cse_source"] = ",".join(sorted({c.source for c in cse.values()}))
    advance("CSE'd derivatives")

    first = planner.plan(sc.start, sc.goal, sc.eps, seeds_of(sc), warm=False)
    out["cold_plan_ms"] = first.solve_ms
    advance("cold plan")

    # the goal moved 1 cm at a time; the timed paths as the app has them (not timed here)
    moved = [
        sc.replace(goal=(sc.goal[0] + STEP_M * i, *sc.goal[1:])) for i in range(1, o.replans + 1)
    ]
    moves = [(m, seeds_of(m)) for m in moved]

    answers: list[OptimalPlan] = []

    def replan_all(label: str) -> tuple[list[float], list[int], list[str]]:
        ms, iters, starts = [], [], []
        for i, (m, seeds) in enumerate(moves, 1):
            t0 = time.perf_counter()
            res = planner.plan(m.start, m.goal, m.eps, seeds, warm=True)
            ms.append(1e3 * (time.perf_counter() - t0))
            iters.append(res.iterations)
            starts.append(res.start_used)
            answers.append(res)
            advance(f"{label} {i}")
        return ms, iters, starts

    replan_ms, iters, starts = replan_all("re-plan")
    out.update(spread("replan_ms", replan_ms))
    # each re-plan's 1 ms motion polished (the app's second stage, after Table 1 is sent)
    polish_ms = []
    for res in answers:
        t0 = time.perf_counter()
        polish_plan(sc.robot, res)
        polish_ms.append(1e3 * (time.perf_counter() - t0))
    out.update(spread("polish_ms", polish_ms))
    out["replan_iterations_median"] = statistics.median(iters)
    out["replan_warm_fraction"] = starts.count("warm") / len(starts)

    # the same re-plans with the Jacobian and Hessian compiled (as `serve` does in the
    # background; a minute or more the first time, then from the private cache)
    if o.compile_nlp:
        progress.note("compiling the planner's derivatives (cached after the first run)")
        built = planner.compile_derivatives()
        out["nlp_compile_ms"] = sum(b.build_ms for b in built.values())
        out["nlp_compile_source"] = ",".join(sorted({b.source for b in built.values()}))
        get_planner(sc.robot, o.nodes).compile_derivatives()  # the app's planner: cached
        advance("derivatives compiled")
        if planner.native_derivatives:
            planner.plan(sc.start, sc.goal, sc.eps, seeds_of(sc), warm=False)
            native_ms, _, _ = replan_all("re-plan, compiled")
            out.update(spread("replan_native_ms", native_ms))
        else:  # no compiler: the compiled re-plans are not run
            for i in range(1, o.replans + 1):
                advance(f"re-plan, compiled {i}: no compiler")

    scaling = []
    for n in o.scaling_nodes:
        p_n = OptimalPlanner(sc.robot, n)
        seed = seeds_of(sc)["linear"]
        times, its = [], []
        for _ in range(o.repeats):
            sol = p_n.solve_from(sc.start, sc.goal, sc.eps, seed)
            times.append(sol.solve_ms)
            its.append(sol.iterations)
            advance(f"{n} nodes")
        scaling.append(
            {
                "nodes": n,
                "solve_ms": statistics.median(times),
                "iterations": int(statistics.median(its)),
                "build_ms": p_n.build_ms,
            }
        )
    out["scaling"] = scaling
    return out


def _planner_lines(r: dict[str, Any]) -> list[str]:
    lines = [
        f"optimal planner, preset {r['preset']}, ε = {r['eps']:g}, {r['nodes']} nodes (medians)",
        f"  cold build            {r['cold_build_ms']:8.1f} ms",
    ]
    if "cse_build_ms" in r:
        lines.append(
            f"  CSE'd derivatives     {r['cse_build_ms']:8.1f} ms   ({r['cse_source']}; the "
            "warm re-plans in the VM use them)"
        )
    lines += [
        f"  cold plan (all starts){r['cold_plan_ms']:8.1f} ms",
        f"  warm re-plan median   {r['replan_ms_median']:8.1f} ms   (target ≤ 8 ms; "
        f"goal moved {1e3 * STEP_M:g} mm a step, {r['replans']} re-plans)",
        f"  warm re-plan p90      {r['replan_ms_p90']:8.1f} ms",
    ]
    if "polish_ms_median" in r:
        lines.append(
            f"  its 1 ms motion polished {r['polish_ms_median']:5.1f} ms   (after Table 1 is "
            f"sent); p90 {r['polish_ms_p90']:.1f} ms"
        )
    if "replan_native_ms_median" in r:
        lines.append(
            f"  … derivatives compiled{r['replan_native_ms_median']:8.1f} ms   "
            f"(target ≤ 8 ms); p90 {r['replan_native_ms_p90']:.1f} ms; compile "
            f"{r['nlp_compile_ms'] / 1e3:.1f} s ({r['nlp_compile_source']})"
        )
    lines.append("  one cold solve from the timed line, by node count:")
    for row in r["scaling"]:
        lines.append(
            f"    {row['nodes']:4d} nodes  {row['solve_ms']:8.1f} ms  "
            f"({row['iterations']} iterations; build {row['build_ms']:.0f} ms)"
        )
    return lines


PLANNER = Suite("planner", _planner_steps, _run_planner, _planner_lines, "replan_ms_median")
"""The optimal planner's figures."""


# --- tracking -----------------------------------------------------------------------------


def _run_tracking(o: BenchOptions, progress: Progress) -> Figures:
    """All six runs (3 paths × 2 controllers) at 1 kHz, together."""
    sc = bench_scenario(o)
    t0 = time.perf_counter()
    kernel(sc.robot, o.case.sim.rate_hz, o.case.sim.substeps)
    out: Figures = {"track_build_ms": 1e3 * (time.perf_counter() - t0)}
    case = o.case.replace(scenario=sc)
    plan = plan_case(case)
    track_ms = []
    for _ in range(o.track_repeats):
        track_ms.append(track_case(case, plan).elapsed_ms)
        progress.advance("tracking")
    return out | spread("track_ms", track_ms)


def _tracking_lines(r: dict[str, Any]) -> list[str]:
    return [
        "tracking, 3 paths × 2 controllers at 1 kHz, together (medians)",
        f"  six runs              {r['track_ms_median']:8.1f} ms   "
        f"(target ≤ 0.4 × the first release); p90 {r['track_ms_p90']:.1f} ms",
        f"  kernel build          {r['track_build_ms']:8.1f} ms   (once a process)",
    ]


TRACKING = Suite(
    "tracking", lambda o: o.track_repeats, _run_tracking, _tracking_lines, "track_ms_median"
)
"""The six tracking runs' figures."""


# --- the tracking kernel's private cache --------------------------------------------------

_KERNEL_START = """
import time
t0 = time.perf_counter()
from samen_viz.config import preset
from samen_viz.sim.kernel import compiled_step
r = compiled_step(preset().robot, 1000.0, 2)
print(r.source, r.build_ms, 1e3 * (time.perf_counter() - t0))
"""


def _run_kernel_cache(o: BenchOptions, progress: Progress) -> Figures:
    """Two fresh processes on an empty private cache: the first compiles the tracking kernel,
    the second loads it from the cache (what every later start of the app does)."""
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
    progress.advance("kernel cache")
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


def _kernel_cache_lines(r: dict[str, Any]) -> list[str]:
    return [
        "tracking kernel on a fresh private cache, two new processes",
        f"  first start ({r['kernel_first_source']})  {r['kernel_compile_ms']:8.0f} ms   "
        f"(import to kernel {r['kernel_process_first_ms']:.0f} ms)",
        f"  second start ({r['kernel_second_source']})    {r['kernel_cache_load_ms']:8.0f} ms   "
        f"(import to kernel {r['kernel_process_second_ms']:.0f} ms); "
        f"saved {r['kernel_cache_saved_ms']:.0f} ms a start",
    ]


KERNEL_CACHE = Suite(
    "kernel cache",
    lambda o: 1 if o.kernel_cache else 0,
    _run_kernel_cache,
    _kernel_cache_lines,
    "kernel_compile_ms",
)
"""The tracking kernel's private cache, in two fresh processes."""


__all__ = ["KERNEL_CACHE", "PLANNER", "STEP_M", "TRACKING", "bench_scenario", "seeds_of"]
