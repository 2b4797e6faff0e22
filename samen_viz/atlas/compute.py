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

Before computing, a run says how long it will take (:func:`estimate_s`), plainly when it is
more than an hour. Every file Dask writes for a cluster of ours (the scheduler's and the
workers' scratch and lock files) goes into a private folder of ours (:func:`dask_scratch`).
"""

from __future__ import annotations

import logging
import os
import re
import socket
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa

from samen_viz.atlas.point import atlas_point
from samen_viz.atlas.spec import AtlasSpec
from samen_viz.atlas.store import SCHEMA, AtlasStore
from samen_viz.errors import InvalidParameterError, SamenVizError
from samen_viz.files import private_folder
from samen_viz.study.case import Case
from samen_viz.validate import check_number

if TYPE_CHECKING:
    from distributed import Client, LocalCluster

CONNECT_TIMEOUT_S = 5.0
"""How long to try to reach a scheduler before giving up [s]."""

WORKER_WAIT_S = 20.0
"""How long to wait for a scheduler that has no worker yet [s]."""

MAX_WORKERS = 256
"""Most worker processes of an embedded cluster."""

POINT_S = 0.8
"""Wall time of a point on one worker at :data:`POINT_S_NODES` nodes, for the estimate a run
gives before it starts [s]: the bench's figures on the 2-core development machine (README:
1.26 points a second on 1 worker, 2.00 on 2 — 0.8 to 1.0 s a point a worker). A point's cost
grows with the planner's nodes; the estimate scales it in proportion (a little low for more
nodes, where the solver's work grows faster)."""

POINT_S_NODES = 60
"""The nodes :data:`POINT_S` was measured at."""

LONG_S = 3600.0
"""A run estimated to take longer than this is said to, plainly [s]."""

_ADDRESS = re.compile(
    r"^(?:(?P<proto>[a-z]+)://)?(?P<host>\[[0-9a-fA-F:]+\]|[^:/\s]+):(?P<port>\d+)$"
)


class SchedulerError(InvalidParameterError):
    """The scheduler address is malformed or cannot be reached, or it has no usable worker."""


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


def check_address(address: str) -> None:
    """Check a scheduler address's form and that something listens there, quickly.

    Raises:
        SchedulerError: naming the address and the reason.
    """
    m = _ADDRESS.match(address)
    if m is None:
        raise SchedulerError(
            f"scheduler {address!r} is not a scheduler address; expected tcp://host:port",
            param="scheduler",
        )
    proto = m["proto"] or "tcp"
    if proto not in ("tcp", "tls"):
        raise SchedulerError(
            f"scheduler {address!r}: protocol {proto!r} is not supported (tcp or tls)",
            param="scheduler",
        )
    host, port = m["host"].strip("[]"), int(m["port"])
    try:
        check_number(f"scheduler {address!r}: port", port, 1, 65535, param="scheduler")
    except InvalidParameterError as exc:
        raise SchedulerError(str(exc), param="scheduler") from None
    try:
        with socket.create_connection((host, port), timeout=CONNECT_TIMEOUT_S):
            pass
    except OSError as exc:
        reason = exc.strerror or str(exc) or type(exc).__name__
        raise SchedulerError(f"cannot reach the Dask scheduler at {address!r}: {reason}") from None


def _dashboard(client: Client) -> str | None:
    try:
        import bokeh  # noqa: F401  (the dashboard is served only with bokeh installed)
    except ImportError:
        return None
    return str(client.dashboard_link)


@contextmanager
def local_cluster(
    workers: int, dashboard: bool = True, logs: int = logging.ERROR
) -> Iterator[LocalCluster]:
    """The embedded cluster: ``workers`` single-threaded worker processes on 127.0.0.1 (its
    ``scheduler_address`` is what ``--scheduler`` would name); Dask's log lines below
    ``logs`` are not shown.

    The scheduler and the workers keep their scratch files (spilled results, which the
    workers unpickle; lock files) in a fresh private folder of ours, removed afterwards
    (:func:`dask_scratch`).
    """
    from distributed import LocalCluster

    with dask_scratch() as scratch:
        with LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0" if dashboard else None,
            local_directory=str(scratch),
            silence_logs=logs,
        ) as cluster:
            yield cluster


@contextmanager
def dask_scratch() -> Iterator[Path]:
    """A private folder for every file Dask writes meanwhile in this process; yields it.

    Dask's default, ``<temp>/dask-scratch-space`` (with its ``global.lock`` and
    ``purge.lock``), is a fixed name in the shared temporary folder that another user could
    create first, and its workers unpickle what they spill there. Inside the block Dask's
    ``temporary-directory`` is the private folder (0700, ours, checked: :func:`private_folder`),
    so a scheduler or worker made without a ``local_directory`` of its own uses it too; the
    folder is removed with everything in it afterwards. Processes started meanwhile get it in
    ``DASK_TEMPORARY_DIRECTORY`` (:func:`dask_env`).
    """
    import dask

    with (
        private_folder("samen-dask-") as folder,
        dask.config.set({"temporary-directory": str(folder)}),
    ):
        yield folder


def dask_env(folder: Path) -> dict[str, str]:
    """The environment for a Dask process of ours (``dask scheduler``, ``dask worker``):
    this one's, with Dask's ``temporary-directory`` set to ``folder``."""
    return os.environ | {"DASK_TEMPORARY_DIRECTORY": str(folder)}


@contextmanager
def connect(scheduler: str | None = None, workers: int | None = None) -> Iterator[Client]:
    """A Dask client: of an embedded local cluster, or of the scheduler at ``scheduler``.

    Raises:
        SchedulerError: for an unreachable address, a scheduler with no worker, or workers
            that run another samen_viz.
        InvalidParameterError: for a worker count out of range, or ``workers`` with a
            scheduler (an existing cluster has its own).
    """
    from distributed import Client

    if scheduler is None:
        n = workers if workers is not None else os.cpu_count() or 1
        n = check_number("workers", n, 1, MAX_WORKERS, integer=True, param="workers")
        # A Ctrl-C while the cluster starts would leave it half made (Dask then fails in its
        # exit hook): hold it until the cluster is up, then stop it cleanly.
        with ExitStack() as stack:
            with _sigint_held() as interrupted:
                cluster = stack.enter_context(local_cluster(n))
            client = stack.enter_context(Client(cluster))
            if interrupted:
                raise KeyboardInterrupt
            yield client
        return
    if workers is not None:
        raise InvalidParameterError(
            "workers sets the embedded cluster's size; an existing cluster (a scheduler) "
            "has its own workers",
            param="workers",
        )
    check_address(scheduler)
    client = _client_of(scheduler)
    with client:
        try:
            client.wait_for_workers(1, timeout=WORKER_WAIT_S)
        except TimeoutError:
            raise SchedulerError(
                f"the Dask scheduler at {scheduler!r} has no worker (waited {WORKER_WAIT_S:g} s)"
            ) from None
        _check_workers(client, scheduler)
        yield client


@contextmanager
def _sigint_held() -> Iterator[list[int]]:
    """Hold Ctrl-C (SIGINT) for the block; the list it yields is non-empty afterwards if one
    came. Only in the main thread (elsewhere signals are not ours to set)."""
    import signal
    import threading

    came: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield came
        return
    before = signal.signal(signal.SIGINT, lambda signum, frame: came.append(signum))
    try:
        yield came
    finally:
        signal.signal(signal.SIGINT, before)


def _client_of(address: str) -> Client:
    """A client of the scheduler at ``address``, or a :class:`SchedulerError` within
    ``CONNECT_TIMEOUT_S`` + 2 s: something that listens there but is not a Dask scheduler
    can make Dask's handshake wait forever or read nonsense (a web server's reply as a
    message length), so the client is made on a thread of its own and given up on."""
    import threading

    from distributed import Client

    made: dict[str, Any] = {}

    def make() -> None:
        try:
            made["client"] = Client(address, timeout=CONNECT_TIMEOUT_S)
        except BaseException as exc:  # whatever the other end made Dask raise
            made["error"] = exc

    thread = threading.Thread(target=make, name="samen-dask-connect", daemon=True)
    thread.start()
    thread.join(CONNECT_TIMEOUT_S + 2.0)
    if "client" in made:
        return made["client"]
    why = made.get("error")
    reason = (
        f"{type(why).__name__}: {why}"
        if why is not None
        else f"no Dask answer within {CONNECT_TIMEOUT_S + 2.0:g} s"
    )
    raise SchedulerError(
        f"cannot reach the Dask scheduler at {address!r}: something listens there, but it "
        f"is not a Dask scheduler ({reason})"
        if why is None or isinstance(why, (MemoryError, ValueError, TypeError))
        else f"cannot reach the Dask scheduler at {address!r}: {reason}"
    )


def _samen_version() -> str:
    from importlib import metadata

    return metadata.version("samen_viz")


def _check_workers(client: Client, address: str) -> None:
    """Every worker must import this samen_viz: rows of another version would differ."""
    ours = _samen_version()
    try:
        theirs = client.run(_samen_version)
    except Exception as exc:  # a worker without samen_viz raises its ImportError here
        raise SchedulerError(
            f"the workers of {address!r} cannot run samen_viz ({type(exc).__name__}: {exc}); "
            "start them in an environment where samen_viz is installed"
        ) from None
    other = {w: v for w, v in theirs.items() if v != ours}
    if other:
        w, v = next(iter(other.items()))
        raise SchedulerError(
            f"worker {w} of {address!r} runs samen_viz {v}, this is {ours}; the rows would differ"
        )


def estimate_s(points: int, workers: int, nodes: int, point_s: float | None = None) -> float:
    """How long ``points`` points take on ``workers`` workers [s].

    Args:
        points: points to compute.
        workers: worker processes (each computes one point at a time).
        nodes: the planner's grid nodes.
        point_s: wall time of a point on one worker [s]; default :data:`POINT_S` scaled by
            ``nodes`` / :data:`POINT_S_NODES`.
    """
    per_point = POINT_S * nodes / POINT_S_NODES if point_s is None else point_s
    return points * per_point / max(1, workers)


def _duration(seconds: float) -> str:
    """``seconds`` in words, rounded as an estimate deserves: "40 s", "12 min", "2.5 h", "9 h"."""
    if seconds < 90:
        return f"{max(1, round(seconds))} s"
    if seconds < 90 * 60:
        return f"{round(seconds / 60)} min"
    hours = seconds / 3600
    return f"{hours:.1f}".removesuffix(".0") + " h" if hours < 10 else f"{round(hours)} h"


def estimate_note(points: int, workers: int, seconds: float) -> str:
    """The line a run prints before it starts: how long it will take, plainly above an hour
    (what to do about it: a Ctrl-C keeps the chunks written, ``--resume`` goes on)."""
    on = f"on {workers} worker{'s' if workers != 1 else ''}"
    if seconds > LONG_S:
        return (
            f"{points} points: this will take about {_duration(seconds)} {on}; Ctrl-C keeps "
            "finished chunks and --resume continues"
        )
    return f"{points} points: about {_duration(seconds)} {on}"


def damaged_note(damaged: dict[str, str], shown: int = 10) -> str:
    """The line a resume prints for the chunk files it computes again: each name and why."""
    items = sorted(damaged.items())
    n = len(items)
    listed = "; ".join(f"{name}: {why}" for name, why in items[:shown])
    if n > shown:
        listed += f"; and {n - shown} more (atlas.json's run lists them)"
    return f"--resume: {n} damaged chunk file{'s' if n != 1 else ''} computed again — {listed}"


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
            :data:`POINT_S` scaled by the nodes).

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
        dashboard = _dashboard(client)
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
    "SchedulerError",
    "check_address",
    "compute_chunk",
    "compute_serial",
    "connect",
    "damaged_note",
    "dask_env",
    "dask_scratch",
    "estimate_note",
    "estimate_s",
    "local_cluster",
    "run_atlas",
]
