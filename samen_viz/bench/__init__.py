"""``samen-viz bench``: the speed figures, measured the same way every time.

A benchmark, not a test: it reports medians over repeats on whatever machine runs it. Nothing
in the product imports this package; the command line does, when ``bench`` runs.

Each suite is one module and declares its steps (:class:`~samen_viz.bench.suite.Suite`):
:mod:`~samen_viz.bench.core` (planner, tracking, kernel cache), :mod:`~samen_viz.bench.peer`
(SLSQP and the indirect solve), :mod:`~samen_viz.bench.app` (the app in-process),
:mod:`~samen_viz.bench.browser` (the page in Chromium) and :mod:`~samen_viz.bench.atlas`
(the atlas on Dask, with the cluster checks of :mod:`~samen_viz.bench.cluster`);
:mod:`~samen_viz.bench.runner` runs them and :mod:`~samen_viz.bench.table` makes the README's
table.
"""

from __future__ import annotations

from samen_viz.bench.runner import SUITES, format_bench, run_bench
from samen_viz.bench.suite import BenchOptions, Progress, Suite, total_steps
from samen_viz.bench.table import bench_markdown

__all__ = [
    "SUITES",
    "BenchOptions",
    "Progress",
    "Suite",
    "bench_markdown",
    "format_bench",
    "run_bench",
    "total_steps",
]
