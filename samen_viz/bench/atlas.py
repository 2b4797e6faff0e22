"""The atlas's figures for ``samen-viz bench --atlas``: points a second with one and with two
workers, what a point costs (plan, track, the rest), the scheduler's cost per task, what two
processes give without Dask, and the two cluster checks of :mod:`samen_viz.bench.cluster` (a
separately started cluster, a worker killed) that must give the embedded cluster's rows."""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from samen_viz.atlas.cluster import connect
from samen_viz.atlas.compute import AtlasRun, run_atlas
from samen_viz.atlas.spec import AtlasSpec
from samen_viz.atlas.store import load_atlas
from samen_viz.bench.cluster import KILL_AFTER_CHUNKS, killed_worker_check, separate_cluster_check
from samen_viz.bench.suite import BenchOptions, Figures, Progress, Suite
from samen_viz.study.case import Case

GRID = (4, 4, 3)
"""The benchmark's grid: 48 goals from the paper preset's start."""

NOOP_TASKS = 200
"""Empty tasks timed for the scheduler's own cost per task."""


def _noop(i: int) -> int:
    return i


def _split(run: AtlasRun) -> dict[str, float]:
    """Medians per point [ms]: the plan, the tracking, the rest of the point, and the task's
    time beyond its points (the worker's first chunk builds the planner)."""
    rows = [r for c in run.chunks for r in c.rows if r["ok"]]
    plan = [r["plan_ms"] for r in rows]
    track = [r["track_ms"] for r in rows]
    rest = [r["point_ms"] - r["plan_ms"] - r["track_ms"] for r in rows]
    task_extra = [
        (c.elapsed_ms - sum(r["point_ms"] for r in c.rows)) / len(c.rows) for c in run.chunks
    ]
    median = statistics.median(r["point_ms"] for r in rows)
    first: dict[str, float] = {}  # each worker's first point builds its planner and kernel
    for c in run.chunks:
        first.setdefault(c.worker, c.rows[0]["point_ms"])
    return {
        "worker_first_point_extra_ms_median": statistics.median(v - median for v in first.values()),
        "cluster_start_s": run.connect_s,
        "plan_ms_median": statistics.median(plan),
        "track_ms_median": statistics.median(track),
        "rest_of_point_ms_median": statistics.median(rest),
        "task_beyond_points_ms_median": statistics.median(task_extra),
        "point_ms_median": median,
    }


_SERIAL_RUN = """
import time
from samen_viz.atlas.compute import compute_serial
from samen_viz.atlas.spec import AtlasSpec
from samen_viz.study.case import Case
compute_serial(AtlasSpec.from_grid(Case(), (1, 1, 1)))  # imports, planner, kernel
spec = AtlasSpec.from_grid(Case(), (2, 1, 3))
t0 = time.perf_counter()
compute_serial(spec)
print(time.perf_counter() - t0)
"""


def two_process_ceiling() -> dict[str, float]:
    """What two cores give this work without Dask: the same six points computed by one
    process alone, then by two processes at once (each its own six). On a machine whose two
    cores share caches and memory bandwidth (or a host), two processes are each slower than
    one alone, and no scheduler can beat ``speedup``."""

    def run(n: int) -> list[float]:
        procs = [
            subprocess.Popen([sys.executable, "-c", _SERIAL_RUN], stdout=subprocess.PIPE, text=True)
            for _ in range(n)
        ]
        return [float(p.communicate()[0].split()[-1]) for p in procs]

    alone = run(1)[0]
    together = max(run(2))
    return {"one_alone_s": alone, "two_at_once_s": together, "speedup": 2.0 * alone / together}


def _scheduler_ms_per_task(scheduler: str | None = None, workers: int | None = 2) -> float:
    """Wall time per empty task, submitted all at once and gathered [ms]."""
    with connect(scheduler, workers) as client:
        client.gather(client.map(_noop, range(20), pure=False))  # warm the workers up
        t0 = time.perf_counter()
        client.gather(client.map(_noop, range(NOOP_TASKS), pure=False))
        return 1e3 * (time.perf_counter() - t0) / NOOP_TASKS


def bench_atlas(
    case: Case | None = None,
    grid: tuple[int, int, int] = GRID,
    advance: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """The atlas figures of ``samen-viz bench --json`` (``atlas``)."""
    step = advance or (lambda what: None)
    spec = AtlasSpec.from_grid(case or Case(), grid)
    out: dict[str, Any] = {"grid": list(grid), "points": spec.n_points, "chunk": spec.chunk}
    with tempfile.TemporaryDirectory(prefix="samen-atlas-bench-") as tmp:
        runs: dict[int, AtlasRun] = {}
        for n in (1, 2):
            runs[n] = run_atlas(spec, Path(tmp) / f"w{n}", workers=n, progress=False)
            out[f"points_per_s_{n}_worker{'s' if n > 1 else ''}"] = runs[n].points_per_s
            step(f"atlas on {n} worker(s)")
        out["speedup_2_vs_1"] = runs[2].points_per_s / runs[1].points_per_s
        out["cost_split_1_worker"] = _split(runs[1])
        out["cost_split_2_workers"] = _split(runs[2])
        out["scheduler_ms_per_task"] = _scheduler_ms_per_task()
        step("scheduler cost per task")
        out["two_process_ceiling"] = two_process_ceiling()
        step("two processes without Dask")
        reference = load_atlas(Path(tmp) / "w2").table
        out["separate_cluster"] = separate_cluster_check(spec, Path(tmp) / "separate", reference)
        step("separate cluster")
        out["worker_killed"] = killed_worker_check(spec, Path(tmp) / "killed", reference)
        step("a worker killed")
    return out


BENCH_ATLAS_STEPS = 6
"""How many times :func:`bench_atlas` advances its progress."""


def _run(o: BenchOptions, progress: Progress) -> Figures:
    return {"atlas": bench_atlas(o.case, grid=o.atlas_grid, advance=progress.advance)}


def format_atlas_bench(a: dict[str, Any]) -> list[str]:
    """The atlas rows of ``samen-viz bench``."""
    s1, s2 = a["cost_split_1_worker"], a["cost_split_2_workers"]
    sep = a["separate_cluster"]
    lines = [
        f"atlas, {a['points']} points ({' × '.join(map(str, a['grid']))} grid, "
        f"{a['chunk']} a task):",
        f"  points a second: 1 worker {a['points_per_s_1_worker']:.2f}, 2 workers "
        f"{a['points_per_s_2_workers']:.2f} (speed-up {a['speedup_2_vs_1']:.2f})",
        f"  two processes of the same work at once, without Dask: each "
        f"{a['two_process_ceiling']['two_at_once_s'] / a['two_process_ceiling']['one_alone_s']:.2f}"
        f" × as slow as one alone (the machine's ceiling: speed-up "
        f"{a['two_process_ceiling']['speedup']:.2f})",
        f"  a point, 1 worker: plan {s1['plan_ms_median']:.0f} ms, track "
        f"{s1['track_ms_median']:.0f} ms, rest {s1['rest_of_point_ms_median']:.1f} ms; task "
        f"beyond its points {s1['task_beyond_points_ms_median']:.1f} ms a point",
        f"  once a worker: cluster start {s1['cluster_start_s']:.1f} s; its first point "
        f"+{s1['worker_first_point_extra_ms_median']:.0f} ms (imports, planner, kernel)",
        f"  a point, 2 workers: plan {s2['plan_ms_median']:.0f} ms, track "
        f"{s2['track_ms_median']:.0f} ms",
        f"  scheduler: {a['scheduler_ms_per_task']:.2f} ms an empty task",
        f"  separate cluster (dask scheduler + 2 dask worker): {sep['points_per_s']:.2f} points "
        f"a second, same rows as the embedded one: {sep['same_rows_as_embedded']} (largest "
        f"relative difference {sep['largest_rel_difference']:.1e})",
    ]
    if "worker_killed" in a:
        k = a["worker_killed"]
        if k["killed_pids"]:
            lines.append(
                f"  one of 2 workers killed after {KILL_AFTER_CHUNKS} chunks: {k['rows']} of "
                f"{a['points']} rows, {k['new_workers']} worker restarted, same rows as the "
                f"embedded run: {k['same_rows_as_embedded']}"
            )
        else:
            lines.append(
                f"  no worker killed: the run ended before {KILL_AFTER_CHUNKS} chunks were "
                f"written ({a['chunk']} points a chunk); {k['rows']} of {a['points']} rows"
            )
    return lines


ATLAS = Suite(
    "atlas",
    lambda o: BENCH_ATLAS_STEPS if o.atlas else 0,
    _run,
    lambda r: format_atlas_bench(r["atlas"]),
    "atlas",
)
"""The atlas on Dask."""


__all__ = [
    "ATLAS",
    "BENCH_ATLAS_STEPS",
    "GRID",
    "bench_atlas",
    "format_atlas_bench",
    "two_process_ceiling",
]
