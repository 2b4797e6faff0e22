"""The atlas on a cluster that is not the embedded one, for ``samen-viz bench --atlas`` and the
slow tests: a separately started cluster (``dask scheduler`` and ``dask worker`` processes on
127.0.0.1) and a run whose worker is killed mid-way must both give the embedded cluster's
rows."""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from samen_viz.atlas.cluster import dask_env, dask_scratch, local_cluster
from samen_viz.atlas.compute import AtlasRun, run_atlas
from samen_viz.atlas.point import COLUMNS, TIMING_COLUMNS
from samen_viz.atlas.spec import AtlasSpec
from samen_viz.atlas.store import CHUNK_DIR, load_atlas
from samen_viz.errors import SamenVizError

CLUSTER_START_S = 60.0
"""How long the separately started cluster may take to come up [s]."""

KILL_AFTER_CHUNKS = 2
"""Chunks written before a worker is killed."""

KILL_WAIT_S = 120.0
"""How long the killer waits for those chunks [s]."""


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


@contextmanager
def separate_cluster(workers: int = 2) -> Iterator[str]:
    """``dask scheduler`` and ``workers`` ``dask worker`` processes on 127.0.0.1, started as
    commands of their own (argument lists; the scheduler file, the scheduler's and the workers'
    scratch and lock files in a private folder: ``--local-directory`` and Dask's
    ``temporary-directory`` in their environment, :func:`~samen_viz.atlas.cluster.dask_env`);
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
    written: its chunk in flight goes to another worker, and the run still writes every row.

    Returns:
        The run, and ``killed_pids`` (empty when the run ended first), ``chunks_at_kill``
        (chunks written when it was killed: fewer than the spec's, or the kill was not
        mid-run), ``new_workers`` (processes the nanny started in their place) and ``rows``.
    """
    from distributed import Client

    # the worker's death is logged as an error: expected here
    quiet = local_cluster(2, dashboard=False, logs=logging.CRITICAL)
    with quiet as cluster, Client(cluster) as client:
        before = client.run(os.getpid)
        killed: list[int] = []
        written: list[int] = []
        done = threading.Event()

        def kill_one() -> None:
            deadline = time.monotonic() + KILL_WAIT_S
            while time.monotonic() < deadline and not done.is_set():
                chunks = len(list((out / CHUNK_DIR).glob("*.parquet")))
                if chunks >= KILL_AFTER_CHUNKS:
                    pid = next(iter(before.values()))
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                    written.append(chunks)
                    return
                time.sleep(0.05)

        killer = threading.Thread(target=kill_one, daemon=True)
        killer.start()
        try:
            run = run_atlas(spec, out, scheduler=cluster.scheduler_address, progress=False)
        finally:
            done.set()  # no kill once the run is over
        killer.join(timeout=1.0)
        after = client.run(os.getpid)
    return run, {
        "killed_pids": killed,
        "chunks_at_kill": written[0] if written else None,
        "new_workers": len(set(after.values()) - set(before.values())),
        "rows": run.computed,
    }


def separate_cluster_check(
    spec: AtlasSpec,
    out: Path,
    reference: pa.Table,
    on_progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]:
    """The atlas of ``spec`` written to ``out`` on a separately started cluster of two
    workers, against ``reference`` (the embedded cluster's table); ``on_progress(done,
    total)`` after every chunk, while the cluster runs.

    Returns:
        ``points_per_s``, ``workers``, ``same_rows_as_embedded`` and
        ``largest_rel_difference``.
    """
    with separate_cluster(2) as address:
        run = run_atlas(spec, out, scheduler=address, progress=False, on_progress=on_progress)
    same, worst = same_rows(load_atlas(out).table, reference)
    return {
        "points_per_s": run.points_per_s,
        "workers": run.workers,
        "same_rows_as_embedded": same,
        "largest_rel_difference": worst,
    }


def killed_worker_check(spec: AtlasSpec, out: Path, reference: pa.Table) -> dict[str, Any]:
    """:func:`killed_worker_run` written to ``out``, against ``reference`` (the embedded
    cluster's table).

    Returns:
        ``killed_pids``, ``new_workers``, ``rows`` and ``same_rows_as_embedded``.
    """
    _, death = killed_worker_run(spec, out)
    same, _ = same_rows(load_atlas(out).table, reference)
    return death | {"same_rows_as_embedded": same}


__all__ = [
    "CLUSTER_START_S",
    "KILL_AFTER_CHUNKS",
    "killed_worker_check",
    "killed_worker_run",
    "same_rows",
    "separate_cluster",
    "separate_cluster_check",
]
