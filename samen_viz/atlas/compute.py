"""Computing an atlas on Dask: chunks of points as tasks, each chunk written as it finishes.

Without a scheduler address the run starts an embedded ``LocalCluster`` on 127.0.0.1 with one
single-threaded worker process per core; with one (``tcp://host:port``) it uses that cluster.
It is the same code path: the local cluster only provides the address.

Each worker process keeps what it builds — the optimal planner (``get_planner``'s cache) and
the compiled tracking kernel (``kernel``'s cache) — for every chunk it is given, so a worker
builds them once, not once per task. Every point is planned cold, so a row does not depend
on which worker computed it or in what order: a cluster's rows equal a serial run's.

A worker that dies loses only its chunk in flight: the scheduler gives it to another worker
(Dask's ``allowed-failures``). A chunk that still fails is left unwritten and reported;
``--resume`` computes it again, and nothing else (and names the chunk files it computes again
because they are damaged).

Before computing, a run says how long it will take (:mod:`samen_viz.atlas.estimate`), plainly
when it is more than an hour. The cluster — embedded or an existing scheduler, and
the private folder for Dask's files — is :mod:`samen_viz.atlas.cluster`'s.
"""

from __future__ import annotations

import os
import socket
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from samen_viz.atlas.cluster import connect, dashboard_link
from samen_viz.atlas.estimate import damaged_note, estimate_note, estimate_s
from samen_viz.atlas.point import atlas_point
from samen_viz.atlas.spec import AtlasSpec
from samen_viz.atlas.store import SCHEMA, AtlasStore
from samen_viz.errors import SamenVizError
from samen_viz.study.case import Case


class AtlasIncompleteError(SamenVizError):
    """Some chunks failed even after their retries; the others are written."""


class AtlasStopped(SamenVizError):
    """The run was asked to stop; the chunks finished are written."""


@dataclass(frozen=True)
class ChunkResult:
    """What a task sends back: its rows and where and how it ran."""

    chunk: int
    """The chunk's number."""
    rows: list[dict[str, Any]]
    """One row per point (:data:`~samen_viz.atlas.point.COLUMNS`)."""
    worker: str
    """host:pid of the process that computed it."""
    planners_built: int
    """Optimal planners that process had built when it finished (1: built once, reused)."""
    elapsed_ms: float
    """Wall time of the task in the worker [ms]."""


def compute_chunk(
    case: Case, chunk: int, indices: list[int], starts: np.ndarray, goals: np.ndarray
) -> ChunkResult:
    """One task: every point of a chunk (runs in a worker, or in-process for a serial run)."""
    from samen_viz.study.plan import planners_built

    t0 = time.perf_counter()
    rows = [
        atlas_point(case, i, s, g) | {"chunk": chunk}
        for i, s, g in zip(indices, starts, goals, strict=True)
    ]
    return ChunkResult(
        chunk,
        rows,
        f"{socket.gethostname()}:{os.getpid()}",
        planners_built(),
        1e3 * (time.perf_counter() - t0),
    )


def _chunk_args(spec: AtlasSpec, k: int) -> tuple[Case, int, list[int], np.ndarray, np.ndarray]:
    idx = spec.chunk_indices(k)
    sl = slice(idx.start, idx.stop)
    return spec.case, k, list(idx), np.array(spec.starts[sl]), np.array(spec.goals[sl])


def compute_serial(spec: AtlasSpec) -> pa.Table:
    """Every point in this process, in order, without Dask (the reference a cluster must
    match, and the cost of a point without a scheduler)."""
    rows = [row for k in range(spec.n_chunks) for row in compute_chunk(*_chunk_args(spec, k)).rows]
    return pa.Table.from_pylist(rows, schema=SCHEMA)


@dataclass(frozen=True)
class AtlasRun:
    """How a run went."""

    out: Path
    """The atlas folder."""
    points: int
    """Points of the atlas."""
    computed: int
    """Points computed by this run."""
    reused: int
    """Points already written by an earlier run (``--resume``)."""
    failed_points: int
    """Rows that are not ``ok`` (each says why)."""
    elapsed_s: float
    """Wall time from connecting to the last chunk written [s]."""
    workers: int
    """Worker processes."""
    address: str
    """The scheduler's address."""
    dashboard: str | None
    """The dashboard's address (None without bokeh)."""
    connect_s: float = 0.0
    """Wall time to start the embedded cluster or reach the scheduler [s]."""
    estimate_s: float = 0.0
    """How long the run was estimated to take before it started [s]."""
    damaged: dict[str, str] = field(default_factory=dict)
    """Chunk file name → why a resume computed it again (damaged)."""
    chunks: tuple[ChunkResult, ...] = field(default_factory=tuple, repr=False)
    """The chunks computed (with their rows)."""

    @property
    def points_per_s(self) -> float:
        """Points computed a second of wall time."""
        return self.computed / self.elapsed_s if self.elapsed_s > 0 else 0.0

    def to_dict(self) -> dict[str, Any]:
        """``atlas.json``'s ``run``."""
        return {
            "points": self.points,
            "computed": self.computed,
            "reused": self.reused,
            "failed_points": self.failed_points,
            "elapsed_s": self.elapsed_s,
            "connect_s": self.connect_s,
            "points_per_s": self.points_per_s,
            "workers": self.workers,
            "address": self.address,
            "estimate_s": self.estimate_s,
            "damaged_chunks": dict(self.damaged),
        }


def run_atlas(
    spec: AtlasSpec,
    out: str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    progress: bool = True,
    on_connect: Callable[[str, str | None, int], None] | None = None,
    on_progress: Callable[[int, int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    on_note: Callable[[str], None] | None = None,
    point_s: float | None = None,
) -> AtlasRun:
    """Compute the atlas of ``spec`` into the folder ``out``.

    Args:
        spec: the inputs.
        out: the atlas folder (new or empty; or this atlas's, with ``resume``).
        scheduler: an existing Dask scheduler's address; None starts an embedded cluster.
        workers: worker processes of the embedded cluster (default: one per core).
        resume: finish the atlas already in ``out``, computing only its missing chunks.
        progress: show a progress bar on stderr (points done, rate, time left).
        on_connect: called with the scheduler's address, the dashboard's and the number of
            workers once connected (the command line prints them).
        on_progress: called with the points written and the total after every chunk (the
            app's progress bar).
        should_stop: polled between chunks; when it returns true the tasks left are
            cancelled and :class:`AtlasStopped` is raised (the chunks written are kept).
        on_note: called, before any point is computed, with each line the run has to say:
            the damaged chunk files a resume computes again, and how long the run will take
            (default: printed on stderr when ``progress``, else dropped).
        point_s: wall time of a point on one worker for that estimate [s] (default
            :data:`~samen_viz.atlas.estimate.POINT_S` scaled by the nodes).

    Raises:
        AtlasFolderError, SchedulerError, InvalidParameterError: before any point is
            computed.
        AtlasIncompleteError: when some chunks failed after their retries (the rest are
            written; ``resume`` computes the failed ones).
        AtlasStopped: when ``should_stop`` asked for it.
    """
    from distributed import as_completed
    from tqdm import tqdm

    if on_note is None:

        def on_note(line: str) -> None:
            if progress:
                print(line, file=sys.stderr, flush=True)

    store = AtlasStore(out, spec, resume=resume)  # checks the folder, writes nothing yet
    checked = store.check_chunks() if resume else None
    if checked is not None and checked.damaged:
        on_note(damaged_note(checked.damaged))
    t_connect = time.perf_counter()
    with connect(scheduler, workers) as client:
        connect_s = time.perf_counter() - t_connect
        store.start()
        done = checked.done if checked is not None else frozenset()
        todo = [k for k in range(spec.n_chunks) if k not in done]
        reused = sum(len(spec.chunk_indices(k)) for k in done)
        n_workers = len(client.nthreads())
        address = str(client.scheduler.address)
        dashboard = dashboard_link(client)
        if on_connect is not None:
            on_connect(address, dashboard, n_workers)
        n_todo = spec.n_points - reused
        expected_s = estimate_s(n_todo, n_workers, spec.case.scenario.nodes, point_s)
        on_note(estimate_note(n_todo, n_workers, expected_s))
        t0 = time.perf_counter()
        futures = [
            client.submit(compute_chunk, *_chunk_args(spec, k), pure=False, retries=1) for k in todo
        ]
        results: list[ChunkResult] = []
        failed: dict[int, str] = {}
        chunk_of = {f.key: k for f, k in zip(futures, todo, strict=True)}
        bar = tqdm(
            total=spec.n_points,
            initial=reused,
            unit="pt",
            desc="atlas",
            disable=not progress,
            dynamic_ncols=True,
        )
        written = reused
        if on_progress is not None:
            on_progress(written, spec.n_points)
        try:
            pending = as_completed(futures, timeout=None)
            for fut in pending:
                if should_stop is not None and should_stop():
                    client.cancel(futures)
                    raise AtlasStopped(
                        f"stopped with {written} of {spec.n_points} points written in "
                        f"{str(out)!r}; resuming the atlas finishes it",
                        param="resume",
                    )
                k = chunk_of[fut.key]
                try:
                    result = fut.result()
                except Exception as exc:  # the task's worker died too often, or similar
                    failed[k] = f"{type(exc).__name__}: {exc}"
                    continue
                finally:
                    fut.release()
                store.write_chunk(k, result.rows)
                results.append(result)
                bar.update(len(result.rows))
                written += len(result.rows)
                if on_progress is not None:
                    on_progress(written, spec.n_points)
        finally:
            bar.close()
        elapsed = time.perf_counter() - t0
    computed = sum(len(r.rows) for r in results)
    run = AtlasRun(
        out=Path(out),
        points=spec.n_points,
        computed=computed,
        reused=reused,
        failed_points=sum(1 for r in results for row in r.rows if not row["ok"]),
        elapsed_s=elapsed,
        workers=n_workers,
        address=address,
        dashboard=dashboard,
        connect_s=connect_s,
        estimate_s=expected_s,
        damaged=dict(checked.damaged) if checked is not None else {},
        chunks=tuple(sorted(results, key=lambda r: r.chunk)),
    )
    if failed:
        k, why = next(iter(sorted(failed.items())))
        raise AtlasIncompleteError(
            f"{len(failed)} of {spec.n_chunks} chunks failed (chunk {k}: {why}); the others "
            f"are written in {str(out)!r}: resume the atlas to compute the failed ones",
            param="resume",
        )
    store.finish(run.to_dict())
    return run


__all__ = [
    "AtlasIncompleteError",
    "AtlasRun",
    "AtlasStopped",
    "ChunkResult",
    "compute_chunk",
    "compute_serial",
    "run_atlas",
]
