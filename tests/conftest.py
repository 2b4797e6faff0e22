"""Shared fixtures: the paper preset and its robot."""

from __future__ import annotations

import pytest
from hypothesis import settings

from samen_viz.config import RobotParams, Scenario, preset

# Property-based tests draw the same examples on every run: a failure is reproducible, and CI
# does not turn red on a draw the developer never saw.
settings.register_profile("samen", derandomize=True, print_blob=True)
settings.load_profile("samen")


@pytest.fixture(autouse=True)
def _cold_planners():
    """Every test starts with planners that remember no earlier answer (no state carried over
    from one test to the next through the process-wide planner cache)."""
    from samen_viz.study.plan import forget_warm_starts

    forget_warm_starts()


@pytest.fixture
def private_env(tmp_path, monkeypatch):
    """A cache root and a temporary folder of the test's own (the private cache of
    :mod:`samen_viz.native` is then ``<root>/samen_viz``); returns the cache root."""
    import tempfile

    from samen_viz import native

    cache_root = tmp_path / "cache"
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setenv("XDG_CACHE_HOME", str(cache_root))
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    monkeypatch.setattr(native, "_fallback", None)
    return cache_root


@pytest.fixture
def scenario() -> Scenario:
    """The paper preset scenario."""
    return preset("paper")


@pytest.fixture
def robot() -> RobotParams:
    """The paper preset robot."""
    return preset("paper").robot


@pytest.fixture(scope="session")
def paper_plan():
    """The paper preset's plan (all three paths), solved once for the tests that only read
    it; the tests of planning itself solve their own."""
    from samen_viz.study.case import Case
    from samen_viz.study.plan import plan_case

    return plan_case(Case())


@pytest.fixture(scope="session")
def paper_trajectories(paper_plan):
    """The paper plan's trajectories by path name."""
    return paper_plan.trajectories()


@pytest.fixture(scope="session")
def tiny_atlas(tmp_path_factory):
    """A complete atlas of six goals (a 2 × 3 × 1 grid, 10 nodes), computed in-process and
    written through the atlas store, as `samen-viz atlas` writes one."""
    from samen_viz.atlas.compute import compute_chunk
    from samen_viz.atlas.spec import AtlasSpec
    from samen_viz.atlas.store import AtlasStore
    from samen_viz.study.case import Case

    case = Case()
    case = case.replace(scenario=case.scenario.replace(nodes=10))
    spec = AtlasSpec.from_grid(case, (2, 3, 1), chunk=6)
    folder = tmp_path_factory.mktemp("atlases") / "tiny"
    store = AtlasStore(folder, spec)
    store.start()
    chunk = compute_chunk(case, 0, list(range(6)), spec.starts, spec.goals)
    store.write_chunk(0, chunk.rows)
    store.finish({"points": 6, "computed": 6, "reused": 0, "workers": 0, "address": "in-process"})
    return folder


@pytest.fixture(scope="session")
def dask_scheduler():
    """One local Dask cluster of two single-threaded worker processes for every test that
    only computes on it (starting one costs seconds), as a scheduler address."""
    from samen_viz.atlas.cluster import local_cluster

    with local_cluster(2, dashboard=False) as cluster:
        yield cluster.scheduler_address


APP_QUIET_S = 0.2
"""The app tests' quiet time before a refusal shows beside its field [s] (1 s for people)."""


@pytest.fixture(scope="module")
def running():
    """One app per test module that drives it (starting one costs a second): a server on
    port 0, no animation, its first case planned."""
    from samen_viz.app.server import SamenApp

    app = SamenApp(port=0, animate=False, quiet_s=APP_QUIET_S)
    assert app.wait_for(1, 120) is not None, app.errors
    yield app
    app.stop()


@pytest.fixture(scope="module")
def browser():
    """One headless Chromium (Debian's, driven by Playwright) for a browser test module; each
    module opens its own pages (``pages.open_page``). Skipped without either."""
    import shutil

    from samen_viz.app.browser import CHROMIUM_FLAGS

    sync_api = pytest.importorskip(
        "playwright.sync_api", reason="the playwright package is missing"
    )
    exe = shutil.which("chromium")
    if exe is None:
        pytest.skip("no chromium on the PATH (apt-get install -y chromium)")
    with sync_api.sync_playwright() as pw:
        b = pw.chromium.launch(
            executable_path=exe,
            args=[f for f in CHROMIUM_FLAGS if not f.startswith("--headless")],
        )
        yield b
        b.close()
