"""The Dask cluster of an atlas run: an embedded ``LocalCluster`` or an existing scheduler.

Without a scheduler address :func:`connect` starts an embedded ``LocalCluster`` on 127.0.0.1
with one single-threaded worker process per core; with one (``tcp://host:port``) it checks the
address, reaches the scheduler within a timeout, waits for a worker and checks that every
worker runs this samen_viz. Every file Dask writes for a cluster of ours (the scheduler's and
the workers' scratch and lock files) goes into a private folder of ours
(:func:`dask_scratch`).
"""

from __future__ import annotations

import logging
import os
import re
import socket
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from samen_viz.errors import InvalidParameterError
from samen_viz.files import private_folder
from samen_viz.validate import check_number

if TYPE_CHECKING:
    from distributed import Client, LocalCluster

CONNECT_TIMEOUT_S = 5.0
"""How long to try to reach a scheduler before giving up [s]."""

HANDSHAKE_S = 30.0
"""How long a scheduler that listens may take to answer Dask's handshake (the client's
connect timeout; 2 s more and it is taken for something that is not one) [s]: a busy
machine's real scheduler took over 7 s, and Dask gave up on a 5 s connect mid-handshake."""

CONNECT_ATTEMPTS = 3
"""How many times a client connects when Dask's own handshake check fails (an empty
AssertionError from ``distributed``'s client on its first message from a scheduler on a
loaded two-core machine; the next attempt connects)."""

WORKER_WAIT_S = 20.0
"""How long to wait for a scheduler that has no worker yet [s]."""

MAX_WORKERS = 256
"""Most worker processes of an embedded cluster."""

_ADDRESS = re.compile(
    r"^(?:(?P<proto>[a-z]+)://)?(?P<host>\[[0-9a-fA-F:]+\]|[^:/\s]+):(?P<port>\d+)$"
)


class SchedulerError(InvalidParameterError):
    """The scheduler address is malformed or cannot be reached, or it has no usable worker."""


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


def dashboard_link(client: Client) -> str | None:
    """The dashboard's address, or None without bokeh."""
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
    ``HANDSHAKE_S``: something that listens there but is not a Dask scheduler
    can make Dask's handshake wait forever or read nonsense (a web server's reply as a
    message length), so the client is made on a thread of its own and given up on."""
    import threading

    from distributed import Client

    made: dict[str, Any] = {}

    def make() -> None:
        for _ in range(CONNECT_ATTEMPTS):
            made.pop("error", None)
            try:
                made["client"] = Client(address, timeout=HANDSHAKE_S)
                return
            except AssertionError as exc:  # a busy scheduler batched its first replies
                made["error"] = exc
            except BaseException as exc:  # whatever the other end made Dask raise
                made["error"] = exc
                return

    thread = threading.Thread(target=make, name="samen-dask-connect", daemon=True)
    thread.start()
    thread.join(CONNECT_ATTEMPTS * HANDSHAKE_S + 2.0)
    if "client" in made:
        return made["client"]
    why = made.get("error")
    reason = (
        f"{type(why).__name__}: {why}"
        if why is not None
        else f"no Dask answer within {CONNECT_ATTEMPTS * HANDSHAKE_S + 2.0:g} s"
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


__all__ = [
    "CONNECT_TIMEOUT_S",
    "HANDSHAKE_S",
    "MAX_WORKERS",
    "WORKER_WAIT_S",
    "SchedulerError",
    "check_address",
    "connect",
    "dashboard_link",
    "dask_env",
    "dask_scratch",
    "local_cluster",
]
