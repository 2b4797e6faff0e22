"""The atlas's figures for ``samen-viz bench --atlas``: points a second with one and with two
workers, what a point costs (plan, track, the rest), the scheduler's cost per task, and a run
on a separately started cluster (``dask scheduler`` and two ``dask worker`` processes on
127.0.0.1) that must give the embedded cluster's rows."""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from samen_viz.atlas.compute import (
    AtlasRun,
    connect,
    dask_env,
    dask_scratch,
    local_cluster,
    run_atlas,
)
from samen_viz.atlas.point import COLUMNS, TIMING_COLUMNS
from samen_viz.atlas.spec import AtlasSpec
from samen_viz.atlas.store import load_atlas
from samen_viz.errors import SamenVizError
from samen_viz.study.case import Case

GRID = (4, 4, 3)
"""The benchmark's grid: 48 goals from the paper preset's start."""

NOOP_TASKS = 200
"""Empty tasks timed for the scheduler's own cost per task."""

CLUSTER_START_S = 60.0
"""How long the separately started cluster may take to come up [s]."""


def _noop(i: int) -> int:
    return i


def same_rows(a: pa.Table, b: pa.Table) -> tuple[bool, float]:
    """Whether two atlases have the same rows (every column but the timings; floats to 1e-9
    relative), and the largest relative difference of a float."""
    if a.num_rows != b.num_rows:
        return False, float("inf")
    worst = 0.0
    for col in COLUMNS:
        if col.name in TIMING_COLUMNS:
            continue
        x, y = a.column(col.name).to_pylist(), b.column(col.name).to_pylist()
        if col.kind != "float":
            if x != y:
                return False, worst
            continue
        xa = np.array([np.nan if v is None else v for v in x], dtype=float)
        ya = np.array([np.nan if v is None else v for v in y], dtype=float)
        if not np.array_equal(np.isnan(xa), np.isnan(ya)):
            return False, worst
        both = ~np.isnan(xa)
        if np.any(both):
            rel = np.abs(xa[both] - ya[both]) / np.maximum(np.abs(ya[both]), 1e-300)
            worst = max(worst, float(np.max(rel)))
    return worst <= 1e-9, worst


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


@contextmanager
def separate_cluster(workers: int = 2) -> Iterator[str]:
    """``dask scheduler`` and ``workers`` ``dask worker`` processes on 127.0.0.1, started as
    commands of their own (argument lists; the scheduler file, the scheduler's and the workers'
    scratch and lock files in a private folder: ``--local-directory`` and Dask's
    ``temporary-directory`` in their environment, :func:`~samen_viz.atlas.compute.dask_env`);
    yields the address."""
    with dask_scratch() as folder:
        yield from _separate_cluster(workers, folder)


def _separate_cluster(workers: int, folder: Path) -> Iterator[str]:
    """The body of :func:`separate_cluster`, its files in ``folder``."""
    file = folder / "scheduler.json"
    env = dask_env(folder)
    py = sys.executable
    common = ["--no-dashboard"]
    procs = [
        subprocess.Popen(
            [py, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
             "--scheduler-file", str(file), *common],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
        )
    ]  # fmt: skip
    try:
        deadline = time.monotonic() + CLUSTER_START_S
        while not file.exists():
            if time.monotonic() > deadline or procs[0].poll() is not None:
                raise SamenVizError("the separate Dask scheduler did not start")
            time.sleep(0.1)
        address = json.loads(file.read_text())["address"]
        for _ in range(workers):
            procs.append(
                subprocess.Popen(
                    [py, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                     "--nworkers", "1", "--host", "127.0.0.1", "--local-directory",
                     str(folder), *common],
                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                )
            )  # fmt: skip
        from distributed import Client

        with Client(address, timeout=CLUSTER_START_S) as client:
            client.wait_for_workers(workers, timeout=CLUSTER_START_S)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()


def killed_worker_run(spec: AtlasSpec, out: Path) -> tuple[AtlasRun, dict[str, Any]]:
    """The atlas on a 2-worker local cluster, one worker killed (SIGKILL) once two chunks are
    written: its chunk in flight goes to another worker, and the run still writes every row."""
    import logging
    import os
    import signal
    import threading

    from distributed import Client

    from samen_viz.atlas.store import CHUNK_DIR

    # the worker's death is logged as an error: expected here
    quiet = local_cluster(2, dashboard=False, logs=logging.CRITICAL)
    with quiet as cluster, Client(cluster) as client:
        before = client.run(os.getpid)
        killed: list[int] = []

        def kill_one() -> None:
            deadline = time.monotonic() + 120.0
            while time.monotonic() < deadline:
                if len(list((out / CHUNK_DIR).glob("*.parquet"))) >= 2:
                    pid = next(iter(before.values()))
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                    return
                time.sleep(0.05)

        killer = threading.Thread(target=kill_one, daemon=True)
        killer.start()
        run = run_atlas(spec, out, scheduler=cluster.scheduler_address, progress=False)
        killer.join(timeout=1.0)
        after = client.run(os.getpid)
    return run, {
        "killed_pids": killed,
        "new_workers": len(set(after.values()) - set(before.values())),
        "rows": run.computed,
    }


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
        with separate_cluster(2) as address:
            ext = run_atlas(spec, Path(tmp) / "separate", scheduler=address, progress=False)
        step("separate cluster")
        reference = load_atlas(Path(tmp) / "w2").table
        same, worst = same_rows(load_atlas(Path(tmp) / "separate").table, reference)
        out["separate_cluster"] = {
            "points_per_s": ext.points_per_s,
            "workers": ext.workers,
            "same_rows_as_embedded": same,
            "largest_rel_difference": worst,
        }
        _, death = killed_worker_run(spec, Path(tmp) / "killed")
        same, _ = same_rows(load_atlas(Path(tmp) / "killed").table, reference)
        out["worker_killed"] = death | {"same_rows_as_embedded": same}
        step("a worker killed")
    return out


BENCH_ATLAS_STEPS = 6
"""How many times :func:`bench_atlas` advances its progress."""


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
        lines.append(
            f"  one of 2 workers killed after 2 chunks: {k['rows']} of {a['points']} rows, "
            f"{k['new_workers']} worker restarted, same rows as the embedded run: "
            f"{k['same_rows_as_embedded']}"
        )
    return lines


__all__ = [
    "BENCH_ATLAS_STEPS",
    "bench_atlas",
    "format_atlas_bench",
    "same_rows",
    "separate_cluster",
]
