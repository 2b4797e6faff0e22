"""The probe as a unit: it keeps the newest entries, and loses none to threads."""

from __future__ import annotations

import threading

import pytest

import samen_viz.app.probe as probe_mod
from samen_viz.app.probe import KEEP, Probe

WAIT_S = 30.0
"""Longest wait for a thread (it only bounds a hang) [s]."""


def _together(*jobs) -> None:
    """Run the jobs on threads released at the same moment, and wait for them."""
    start = threading.Barrier(len(jobs))

    def run(job) -> None:
        start.wait(WAIT_S)
        job()

    threads = [threading.Thread(target=run, args=(job,)) for job in jobs]
    for t in threads:
        t.start()
    for t in threads:
        t.join(WAIT_S)
        assert not t.is_alive()


def test_it_keeps_the_newest_keep_entries() -> None:
    """Past ``KEEP`` entries a list keeps exactly the newest ``KEEP``, oldest first."""
    probe = Probe()
    for i in range(KEEP + 250):
        probe.record("latencies_ms", i)
    assert probe.latencies_ms == [float(i) for i in range(250, KEEP + 250)]
    assert KEEP == 600


def test_each_list_is_its_own() -> None:
    """Recording into one list leaves the others as they were."""
    probe = Probe()
    probe.record("frame_ms", 16.7)
    probe.record("plan_latencies_ms", 120.0)
    assert probe.frame_ms == [16.7] and probe.plan_latencies_ms == [120.0]
    assert probe.latencies_ms == []


def test_an_unknown_list_is_refused() -> None:
    """A name that is not one of the probe's lists raises instead of creating one."""
    with pytest.raises(AttributeError):
        Probe().record("no_such_ms", 1.0)


def test_two_threads_lose_no_entry(monkeypatch) -> None:
    """Two threads appending 20 000 entries each at once: all 40 000 are there, each
    thread's in the order it recorded them."""
    monkeypatch.setattr(probe_mod, "KEEP", 10**6)
    probe = Probe()
    n = 20_000
    _together(
        lambda: [probe.record("frame_ms", i) for i in range(n)],
        lambda: [probe.record("frame_ms", -1 - i) for i in range(n)],
    )
    assert len(probe.frame_ms) == 2 * n
    assert [v for v in probe.frame_ms if v >= 0] == [float(i) for i in range(n)]
    assert [v for v in probe.frame_ms if v < 0] == [float(-1 - i) for i in range(n)]


def test_two_threads_at_the_cap_keep_only_the_newest() -> None:
    """Two threads recording past the cap at once: the list is exactly ``KEEP`` long, and
    what is left of each thread's entries is its newest, in order (only the oldest go)."""
    probe = Probe()
    n = 5 * KEEP
    _together(
        lambda: [probe.record("frame_ms", i) for i in range(n)],
        lambda: [probe.record("frame_ms", -1 - i) for i in range(n)],
    )
    assert len(probe.frame_ms) == KEEP
    for mine in ([v for v in probe.frame_ms if v >= 0], [-v - 1 for v in probe.frame_ms if v < 0]):
        assert mine == [float(i) for i in range(n - len(mine), n)]  # a suffix of its sequence
