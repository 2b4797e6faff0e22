"""The latest-request worker: one computation at a time, only the newest request waits."""

from __future__ import annotations

import threading

from samen_viz.app.worker import LatestWorker, Superseded
from samen_viz.errors import InvalidParameterError


def test_only_the_newest_request_waits_while_one_computes() -> None:
    """While request 0 computes, 1 … 19 replace each other; 0 and 19 are computed."""
    seen, started, gate = [], threading.Event(), threading.Event()

    def compute(x: int) -> int:
        if x == 0:
            started.set()
            gate.wait(5)
        return x

    w = LatestWorker(compute, lambda r, res, t: seen.append(res), lambda r, e: None)
    w.submit(0)
    assert started.wait(5)
    for i in range(1, 20):
        w.submit(i)
    gate.set()
    assert w.wait_idle(10)
    w.stop()
    assert seen == [0, 19] and w.submitted == 20 and w.computed == 2


def test_errors_are_reported_and_the_worker_keeps_serving() -> None:
    """A refused request goes to on_error with its exception; the next one is computed."""
    results, errors = [], []

    def compute(x: int) -> int:
        if x < 0:
            raise InvalidParameterError(f"x must be ≥ 0, got {x}")
        if x == 99:
            raise RuntimeError("a bug")
        return x

    w = LatestWorker(compute, lambda r, res, t: results.append(res), lambda r, e: errors.append(e))
    for x in (-1, 99, 3):
        w.submit(x)
        assert w.wait_idle(10)
    w.stop()
    assert results == [3]
    assert isinstance(errors[0], InvalidParameterError) and isinstance(errors[1], RuntimeError)


def test_busy_is_reported_around_the_work() -> None:
    """on_busy(True) before a computation, on_busy(False) once nothing is left."""
    busy: list[bool] = []
    w = LatestWorker(lambda x: x, lambda r, res, t: None, lambda r, e: None, busy.append)
    w.submit(1)
    assert w.wait_idle(10)
    w.stop()
    assert busy == [True, False]


def test_a_computation_can_give_way_to_a_newer_request() -> None:
    """A computation that sees a newer request waiting (``pending``) and raises Superseded is
    neither a result nor an error; the newer request is computed next, and the worker goes
    idle only after it."""
    seen, errors, busy = [], [], []
    started, gate = threading.Event(), threading.Event()

    def compute(x: int) -> int:
        if x == 0:
            started.set()
            gate.wait(5)
            if w.pending():
                raise Superseded()
        return x

    w = LatestWorker(
        compute, lambda r, res, t: seen.append(res), lambda r, e: errors.append(e), busy.append
    )
    assert not w.pending()
    w.submit(0)
    assert started.wait(5)
    w.submit(1)
    assert w.pending()
    gate.set()
    assert w.wait_idle(10)
    w.stop()
    assert seen == [1] and errors == [] and w.superseded == 1
    assert busy[-1] is False and busy.count(False) == 1
