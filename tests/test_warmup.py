"""The warm-up room as a unit: the planner's compile replaced by a recorder, its delay by a
short one; synchronised on the room's ``done`` event."""

from __future__ import annotations

import threading
import time
from types import SimpleNamespace

import pytest
from fakes import small_case

import samen_viz.app.warmup as warmup
from samen_viz.app.warmup import Warmup
from samen_viz.planning.transcription import PointMassOCP
from samen_viz.study.plan import get_planner

WAIT_S = 30.0
"""Longest wait for the compile thread (it only bounds a hang) [s]."""


class Compiles:
    """Stands in for ``PointMassOCP.compile_derivatives``: records each call (the planner,
    its thread, when) and answers as a cache load of both functions would."""

    def __init__(self, fail: Exception | None = None) -> None:
        self.calls: list[tuple[object, str, float]] = []
        self.fail = fail

    def __call__(self, ocp, flags=("-O1",)):
        self.calls.append((ocp, threading.current_thread().name, time.monotonic()))
        if self.fail is not None:
            raise self.fail
        return {
            "jac_g": SimpleNamespace(source="cache", build_ms=420.0, reason=None),
            "hess_l": SimpleNamespace(source="vm", build_ms=1500.0, reason="no compiler"),
        }

    def install(self, monkeypatch) -> Compiles:
        """Put this recorder in place of the planner's compile (as a method)."""

        def compile_derivatives(ocp, flags=("-O1",)):
            return self(ocp, flags)

        monkeypatch.setattr(PointMassOCP, "compile_derivatives", compile_derivatives)
        return self


@pytest.fixture
def compiles(monkeypatch) -> Compiles:
    return Compiles().install(monkeypatch)


def test_disabled_does_nothing(compiles, monkeypatch) -> None:
    """A disabled warm-up started (and stopped) compiles nothing, starts no thread and says
    nothing."""
    monkeypatch.setattr(warmup, "COMPILE_AFTER_S", 0.0)
    w = Warmup(enabled=False)
    w.start(small_case())
    w.stop()
    assert compiles.calls == [] and not w.done.is_set() and w.note is None
    assert "samen-compile" not in {t.name for t in threading.enumerate()}


def test_enabled_compiles_once_on_its_own_thread(compiles, monkeypatch) -> None:
    """Enabled and started twice: the case's planner is compiled once, on the warm-up's own
    thread; ``done`` is set and the note says how each function came."""
    monkeypatch.setattr(warmup, "COMPILE_AFTER_S", 0.0)
    case = small_case()
    w = Warmup(enabled=True)
    w.start(case)
    w.start(case)
    assert w.done.wait(WAIT_S)
    w.stop()
    assert len(compiles.calls) == 1
    ocp, thread, _ = compiles.calls[0]
    # the served app's planner: the one its engine uses (built on cached derivatives)
    assert ocp is get_planner(case.scenario.robot, case.scenario.nodes, True).ocp
    assert thread == "samen-compile" != threading.current_thread().name
    assert w.note == "jac_g: cache (0.4 s); hess_l: vm (1.5 s), no compiler"


def test_the_compile_waits_its_delay(compiles, monkeypatch) -> None:
    """The compile starts no sooner than ``COMPILE_AFTER_S`` after ``start``."""
    monkeypatch.setattr(warmup, "COMPILE_AFTER_S", 0.3)
    w = Warmup(enabled=True)
    begun = time.monotonic()
    w.start(small_case())
    assert w.done.wait(WAIT_S)
    assert compiles.calls[0][2] - begun >= 0.3


def test_a_failed_compile_is_said_and_done(monkeypatch) -> None:
    """A compile that raises: ``done`` is still set, and the note names the error."""
    monkeypatch.setattr(warmup, "COMPILE_AFTER_S", 0.0)
    Compiles(fail=RuntimeError("no cc on PATH")).install(monkeypatch)
    w = Warmup(enabled=True)
    w.start(small_case())
    assert w.done.wait(WAIT_S)
    assert w.note == "not compiled: RuntimeError('no cc on PATH')"


def test_stop_before_the_compile_fires(compiles, monkeypatch) -> None:
    """Stopped before its delay is over: nothing is compiled, ``done`` is set and the note
    says the app stopped first."""
    monkeypatch.setattr(warmup, "COMPILE_AFTER_S", 3600.0)
    w = Warmup(enabled=True)
    w.start(small_case())
    w.stop()
    assert w.done.is_set() and compiles.calls == []
    assert w.note == "not compiled: the app stopped first"
    assert warmup.COMPILE_AFTER_S == 3600.0


def test_the_default_delay_leaves_the_first_seconds_to_the_page() -> None:
    """By default the compile waits 5 s after the first result."""
    assert warmup.COMPILE_AFTER_S == 5.0
