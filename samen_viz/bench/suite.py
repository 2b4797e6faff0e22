"""The shape every benchmark suite shares: its options, and a :class:`Suite` that declares how
many progress steps it takes before it runs (the runner sums them for the progress bar)."""

from __future__ import annotations

import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from samen_viz.config import MAX_NODES, MIN_NODES
from samen_viz.study.case import Case
from samen_viz.validate import check_number


def _nothing(what: str) -> None:
    pass


@dataclass(frozen=True)
class Progress:
    """Where a suite reports how far it is."""

    advance: Callable[[str], None] = _nothing
    """Called once a step is done, with what was done (the progress line's postfix)."""
    note: Callable[[str], None] = _nothing
    """Says what goes on within a long step (the postfix, no step counted)."""


Figures = dict[str, Any]
"""What a suite measured: entries of the ``samen-viz bench --json`` object."""


@dataclass(frozen=True)
class BenchOptions:
    """How much each suite does (the defaults are what ``samen-viz bench`` runs).

    Raises:
        InvalidParameterError: for a node count out of [MIN_NODES, MAX_NODES], a count
            below 1 (``ui_updates`` below 0, ``switches`` below 2), or a time cap out of
            [0, 1 day].
    """

    nodes: int = 60
    """Grid nodes of the planner's figures."""
    case: Case = field(default_factory=Case)
    """The case the planner, tracking and atlas figures are measured on (``samen-viz bench
    --scenario``), its scenario at ``nodes``; the peer and browser suites keep the paper
    preset."""
    replans: int = 20
    """Warm re-plans timed."""
    scaling_nodes: tuple[int, ...] = (30, 60, 120, 240)
    """Node counts of the scaling measurement."""
    repeats: int = 3
    """Repeats of each cold solve of the scaling (the median is reported)."""
    compile_nlp: bool = True
    """Also time the re-plans with the NLP's derivatives compiled (it fills the private
    cache, so that the app's launches load them)."""
    track_repeats: int = 20
    """Repeats of the six tracking runs."""
    kernel_cache: bool = True
    """Time the tracking kernel's private cache in two fresh processes."""
    shots: bool = True
    """Time five-point shots' warm re-plans against a move's (:mod:`~samen_viz.bench.shot`)."""
    peer: bool = False
    """Run the paper's routes: SLSQP against IPOPT, and the indirect solve."""
    peer_nodes: int = 20
    """Grid of the SLSQP comparison (dense SLSQP does not finish at 60 nodes in minutes)."""
    peer_cap_s: float = 60.0
    """Time cap of the SLSQP solve [s] (6.6 s on a quiet machine; 358 s was seen on a loaded
    one)."""
    ui_updates: int = 20
    """GUI changes timed in the app in-process (each for ε and for the goal); 0: none."""
    drags: int = 3
    """Scripted gizmo drags timed in the app in-process (``bench.drag``), when it runs."""
    switches: int = 4
    """Robot switches timed in the app in-process (paper → lab → paper → …), when it runs;
    all but the first are to a robot the app has shown."""
    browser: bool = False
    """Time the page in headless Chromium."""
    browser_steps: int = 20
    """ε steps and goal changes timed in the page, each."""
    launches: int = 3
    """App launches timed with a warm cache."""
    clean_launch: bool = True
    """Also time one launch on an empty cache."""
    atlas: bool = False
    """Time an atlas on Dask."""
    atlas_grid: tuple[int, int, int] = (4, 4, 3)
    """The atlas's grid of goals."""

    def __post_init__(self) -> None:
        check_number("nodes", self.nodes, MIN_NODES, MAX_NODES, integer=True)
        check_number("peer_nodes", self.peer_nodes, MIN_NODES, MAX_NODES, integer=True)
        for n in self.scaling_nodes:
            check_number("scaling_nodes", n, MIN_NODES, MAX_NODES, integer=True)
        names = ("replans", "repeats", "track_repeats", "browser_steps", "launches", "drags")
        for name in names:
            check_number(name, getattr(self, name), 1, 10_000, integer=True)
        check_number("ui_updates", self.ui_updates, 0, 10_000, integer=True)
        check_number("switches", self.switches, 2, 10_000, integer=True)
        check_number("peer_cap_s", self.peer_cap_s, 0.0, 86_400.0, "s")


@dataclass(frozen=True)
class Suite:
    """One benchmark suite: a name, the steps it will take, the run that takes them, and how its
    figures read."""

    name: str
    """What it measures (the progress line names it)."""
    steps: Callable[[BenchOptions], int]
    """How many times its run calls ``progress.advance`` with these options; 0: it does not
    run."""
    run: Callable[[BenchOptions, Progress], Figures]
    """Measure; calls ``progress.advance`` once a step, exactly ``steps(options)`` times."""
    lines: Callable[[Figures], list[str]]
    """Its figures as readable lines (of the whole ``--json`` object, which holds them)."""
    marker: str
    """A key its figures always have: a result shows this suite's lines when it has it."""


def total_steps(suites: Sequence[Suite], options: BenchOptions) -> int:
    """The progress bar's total: the steps every suite declares."""
    return sum(suite.steps(options) for suite in suites)


def spread(name: str, values: Sequence[float]) -> dict[str, float]:
    """``{name}_median`` and ``{name}_p90`` of ``values``."""
    return {
        f"{name}_median": statistics.median(values),
        f"{name}_p90": float(np.percentile(values, 90)),
    }


__all__ = ["BenchOptions", "Figures", "Progress", "Suite", "spread", "total_steps"]
