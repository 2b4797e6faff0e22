"""Layering: the core imports without the app's dependencies."""

from __future__ import annotations

import subprocess
import sys


def test_core_import_leaves_viser_and_plotting_out() -> None:
    """`import samen_viz` (and its planners and CLI) never imports viser or matplotlib, nor
    Dask and pyarrow (the atlas's; the CLI checks an atlas's flags without them)."""
    code = (
        "import sys, samen_viz, samen_viz.planning, samen_viz.study, samen_viz.cli; "
        "print(sorted(m for m in ('viser', 'matplotlib', 'plotly', 'dask', 'distributed', "
        "'pyarrow') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_product_never_imports_the_bench() -> None:
    """Importing the library, the app's server, the atlas and the command line leaves
    `samen_viz.bench` (and every module of it) out of `sys.modules`: only the `bench`
    subcommand loads it, when it runs."""
    code = (
        "import sys, samen_viz, samen_viz.app.server, samen_viz.atlas, samen_viz.atlas.compute, "
        "samen_viz.checks.peer, samen_viz.cli; "
        "print(sorted(m for m in sys.modules if m == 'samen_viz.bench' "
        "or m.startswith('samen_viz.bench.')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
