"""The bench's cluster checks on a tiny atlas: a separately started cluster, and a run that
loses a worker mid-way, both give the embedded cluster's rows (the same functions
`samen-viz bench --atlas` reports)."""

from __future__ import annotations

import pytest

from samen_viz.atlas.compute import run_atlas
from samen_viz.atlas.spec import AtlasSpec
from samen_viz.atlas.store import load_atlas
from samen_viz.bench.cluster import (
    KILL_AFTER_CHUNKS,
    killed_worker_check,
    same_rows,
    separate_cluster_check,
)
from samen_viz.study.case import Case

pytestmark = pytest.mark.slow

CASE = Case()
COARSE = CASE.replace(scenario=CASE.scenario.replace(nodes=10))  # a point in ~0.2 s
SPEC = AtlasSpec.from_grid(COARSE, (2, 2, 3), chunk=1)  # 12 points, 12 chunks


@pytest.fixture(scope="module")
def embedded(tmp_path_factory, dask_scheduler):
    """The tiny atlas's table from the session's local cluster of two workers (conftest)."""
    out = tmp_path_factory.mktemp("atlas") / "embedded"
    run_atlas(SPEC, out, scheduler=dask_scheduler, progress=False)
    return load_atlas(out).table


def test_same_rows_tells_two_atlases_apart(embedded) -> None:
    """An atlas has its own rows; without a row, or with one value changed, it has not."""
    assert same_rows(embedded, embedded) == (True, 0.0)
    assert not same_rows(embedded.slice(1), embedded)[0]
    i = embedded.column_names.index("distance_m")
    changed = embedded.column(i).to_pylist()
    changed[0] = changed[0] * (1 + 1e-6)
    other = embedded.set_column(i, "distance_m", [changed])
    same, worst = same_rows(other, embedded)
    assert not same and worst == pytest.approx(1e-6, rel=1e-3)


def test_a_separately_started_cluster_gives_the_embedded_rows(
    embedded, tmp_path, monkeypatch
) -> None:
    """`dask scheduler` and two `dask worker` processes write the embedded cluster's rows, and
    keep their files in a private folder: no dask-scratch-space in the shared temporary
    folder while they run, nothing left after."""
    import os
    import tempfile

    shared = tmp_path / "shared-tmp"
    shared.mkdir()
    monkeypatch.setenv("TMPDIR", str(shared))
    monkeypatch.setattr(tempfile, "tempdir", str(shared))
    seen: list[list[str]] = []

    def look(done: int, total: int) -> None:
        seen.append(os.listdir(shared))

    out = separate_cluster_check(SPEC, tmp_path / "separate", embedded, on_progress=look)
    assert out["workers"] == 2
    assert out["same_rows_as_embedded"], out
    assert load_atlas(tmp_path / "separate").table.num_rows == SPEC.n_points
    assert seen and all(len(n) == 1 and n[0].startswith("samen-dask-") for n in seen), seen
    assert list(shared.iterdir()) == []


def test_a_worker_killed_mid_run_loses_no_row(embedded, tmp_path) -> None:
    """One of two workers killed (SIGKILL) once two chunks are written: every row still
    arrives, and they are the embedded cluster's."""
    out = killed_worker_check(SPEC, tmp_path / "killed", embedded)
    assert len(out["killed_pids"]) == 1, "the run ended before a worker could be killed"
    assert KILL_AFTER_CHUNKS <= out["chunks_at_kill"] < SPEC.n_chunks  # killed mid-run
    assert out["rows"] == SPEC.n_points
    assert out["same_rows_as_embedded"]
