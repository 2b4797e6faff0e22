"""One worker that always computes the newest request: never two solves at once, no backlog.

viser runs GUI callbacks concurrently on a thread pool, and a dragged slider sends about
twenty updates a second. Callbacks therefore only drop their request into a single pending
slot (replacing any older one) and return; this thread takes whatever is newest when it is
free. A computation can also ask whether a newer request is waiting (:meth:`pending`) and
give up with :class:`Superseded`: the worker then goes straight on to the newer one.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from typing import Generic, TypeVar

from samen_viz.errors import SamenVizError

Req = TypeVar("Req")
Res = TypeVar("Res")

log = logging.getLogger(__name__)


class Superseded(Exception):
    """Raised by a computation that gives up because a newer request is waiting."""


class LatestWorker(Generic[Req, Res]):
    """Computes ``compute(request)`` for the newest submitted request, one at a time."""

    def __init__(
        self,
        compute: Callable[[Req], Res],
        on_result: Callable[[Req, Res, float], None],
        on_error: Callable[[Req, Exception], None],
        on_busy: Callable[[bool], None] | None = None,
    ) -> None:
        """Start the worker thread.

        Args:
            compute: the work; may raise.
            on_result: called with the request, its result and the time it was submitted
                (``time.perf_counter()``), so that the caller can measure its latency.
            on_error: called with the request and the exception it raised.
            on_busy: called with True when work starts and False when the queue empties.
        """
        self._compute = compute
        self._on_result = on_result
        self._on_error = on_error
        self._on_busy = on_busy or (lambda busy: None)
        self._cond = threading.Condition()
        self._pending: tuple[Req, float] | None = None
        self._running = False
        self._stop = False
        self.computed = 0
        """How many requests were computed."""
        self.submitted = 0
        """How many requests were submitted."""
        self.superseded = 0
        """How many computations gave up for a newer request."""
        self.started_from = 0.0
        """When the request being computed was submitted (``time.perf_counter()``)."""
        self._thread = threading.Thread(target=self._loop, name="samen-worker", daemon=True)
        self._thread.start()

    def submit(self, request: Req) -> None:
        """Queue ``request``, replacing any request not yet started."""
        with self._cond:
            self._pending = (request, time.perf_counter())
            self.submitted += 1
            self._cond.notify_all()

    def pending(self) -> bool:
        """Whether a request is waiting (a computation may then give up: :class:`Superseded`)."""
        with self._cond:
            return self._pending is not None

    def wait_idle(self, timeout: float = 30.0) -> bool:
        """Block until nothing is pending or running; False on timeout."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while self._pending is not None or self._running:
                left = deadline - time.monotonic()
                if left <= 0 or not self._cond.wait(left):
                    return self._pending is None and not self._running
        return True

    def stop(self) -> None:
        """End the thread after the current computation."""
        with self._cond:
            self._stop = True
            self._cond.notify_all()
        self._thread.join(timeout=30.0)

    def _loop(self) -> None:
        while True:
            with self._cond:
                while self._pending is None and not self._stop:
                    self._cond.wait()
                if self._stop:
                    return
                request, submitted_at = self._pending  # type: ignore[misc]
                self.started_from = submitted_at
                self._pending = None
                self._running = True
            self._on_busy(True)
            try:
                result = self._compute(request)
                self.computed += 1
                self._on_result(request, result, submitted_at)
            except Superseded:
                self.superseded += 1
            except SamenVizError as exc:
                self._on_error(request, exc)
            except Exception as exc:  # a bug: report it, keep serving
                log.exception("computation failed")
                self._on_error(request, exc)
            finally:
                with self._cond:
                    self._running = False
                    idle = self._pending is None
                    self._cond.notify_all()
                if idle:
                    self._on_busy(False)
