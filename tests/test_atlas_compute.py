"""Computing an atlas on Dask: a 2-worker cluster gives the serial computation's rows, a resumed
run computes only what is missing, a failing point is a row, a bad scheduler is exit 2."""

from __future__ import annotations

import contextlib
import json
import shutil
import socket
from pathlib import Path

import numpy as np
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq
import pytest

from samen_viz.atlas.cluster import SchedulerError, check_address
from samen_viz.atlas.compute import compute_serial, run_atlas
from samen_viz.atlas.estimate import estimate_note, estimate_s
from samen_viz.atlas.point import COLUMNS, TIMING_COLUMNS
from samen_viz.atlas.spec import AtlasSpec
from samen_viz.atlas.store import (
    ATLAS_JSON,
    CHUNK_DIR,
    TABLE_CSV,
    TABLE_PARQUET,
    AtlasFolderError,
    load_atlas,
)
from samen_viz.atlas.summary import summarize
from samen_viz.cli import main
from samen_viz.study.case import Case

pytestmark = pytest.mark.slow

CASE = Case()
COARSE = CASE.replace(scenario=CASE.scenario.replace(nodes=10))  # a point in ~0.2 s
SPEC = AtlasSpec.from_grid(COARSE, (2, 2, 6), chunk=3)  # 24 points, 8 chunks


@pytest.fixture(scope="module")
def scheduler(dask_scheduler):
    """The session's local cluster of two single-threaded worker processes (conftest)."""
    return dask_scheduler


@pytest.fixture(scope="module")
def grid_atlas(scheduler, tmp_path_factory):
    out = tmp_path_factory.mktemp("atlas") / "grid"
    run = run_atlas(SPEC, out, scheduler=scheduler, progress=False)
    return run, out


@pytest.fixture(scope="module")
def serial():
    return compute_serial(SPEC)


def _assert_same_rows(a, b) -> None:
    assert a.num_rows == b.num_rows
    for col in COLUMNS:
        if col.name in TIMING_COLUMNS:
            continue
        x, y = a.column(col.name).to_pylist(), b.column(col.name).to_pylist()
        if col.kind == "float":
            xa = np.array([np.nan if v is None else v for v in x])
            ya = np.array([np.nan if v is None else v for v in y])
            np.testing.assert_allclose(xa, ya, rtol=1e-9, atol=0.0, err_msg=col.name)
        else:
            assert x == y, col.name


def test_a_two_worker_cluster_gives_the_serial_rows(grid_atlas, serial) -> None:
    run, out = grid_atlas
    assert (run.points, run.computed, run.reused, run.workers) == (24, 24, 0, 2)
    table = pq.read_table(out / TABLE_PARQUET)
    assert table.column("index").to_pylist() == list(range(24))
    _assert_same_rows(table, serial)
    assert all(table.column("ok").to_pylist())
    csv = pa_csv.read_csv(out / TABLE_CSV)
    assert csv.num_rows == 24
    np.testing.assert_array_equal(
        csv.column("optimal_time_s").to_numpy(), table.column("optimal_time_s").to_numpy()
    )
    record = json.loads((out / ATLAS_JSON).read_text())
    assert record["state"] == "complete" and record["fingerprint"] == SPEC.fingerprint()
    assert record["summary"] == summarize(serial)
    assert record["versions"]["dask"] != "not installed"


def test_the_workers_scratch_is_a_private_folder_of_ours(scheduler) -> None:
    """Not Dask's fixed /tmp/dask-scratch-space, which another user could create first (the
    workers unpickle what they spill there)."""
    import os
    import stat

    from distributed import Client

    with Client(scheduler) as client:
        dirs = client.run(lambda dask_worker: dask_worker.local_directory)
    for d in dirs.values():
        parent = os.path.dirname(os.path.dirname(d))  # …/samen-dask-XXXX/dask-scratch-space/w
        st = os.stat(parent)
        assert os.path.basename(parent).startswith("samen-dask-"), d
        assert st.st_uid == os.getuid() and stat.S_IMODE(st.st_mode) == 0o700


def test_each_worker_builds_its_planner_once_for_all_its_chunks(grid_atlas) -> None:
    run, _ = grid_atlas
    workers = {c.worker for c in run.chunks}
    assert len(run.chunks) == 8 and len(workers) == 2
    assert {c.planners_built for c in run.chunks} == {1}


def test_resume_computes_only_the_missing_chunks(grid_atlas, scheduler, tmp_path) -> None:
    """An interrupted run: two chunks never written, one half-written (a .tmp left), one
    damaged; the rest must not be recomputed (their files are left as they are)."""
    _, out = grid_atlas
    copy = tmp_path / "resumed"
    shutil.copytree(out, copy)
    chunks = copy / CHUNK_DIR
    for k in (2, 5):
        (chunks / f"chunk-{k:06d}.parquet").unlink()
    (chunks / "chunk-000005.parquet.tmp").write_bytes(b"half")
    (chunks / "chunk-000006.parquet").write_bytes(b"damaged")
    (copy / TABLE_PARQUET).unlink()
    record = json.loads((copy / ATLAS_JSON).read_text())
    (copy / ATLAS_JSON).write_text(json.dumps(record | {"state": "running"}))
    kept = {p.name: p.stat().st_mtime_ns for p in chunks.glob("*.parquet")}
    kept.pop("chunk-000006.parquet")

    with pytest.raises(AtlasFolderError, match="already holds an atlas"):
        run_atlas(SPEC, copy, scheduler=scheduler, progress=False)
    run = run_atlas(SPEC, copy, scheduler=scheduler, resume=True, progress=False)

    assert sorted(c.chunk for c in run.chunks) == [2, 5, 6]
    assert (run.computed, run.reused) == (9, 15)
    assert {p: (chunks / p).stat().st_mtime_ns for p in kept} == kept
    _assert_same_rows(load_atlas(copy).table, pq.read_table(out / TABLE_PARQUET))


def test_a_resume_with_other_inputs_is_refused(grid_atlas, scheduler) -> None:
    _, out = grid_atlas
    other = AtlasSpec.from_grid(COARSE, (2, 2, 6), chunk=4)
    with pytest.raises(AtlasFolderError, match="other inputs"):
        run_atlas(other, out, scheduler=scheduler, resume=True, progress=False)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_the_command_line_atlas_of_pairs(scheduler, tmp_path, capsys) -> None:
    """Two pairs, one of them unreachable: both rows come back (the embedded cluster's path
    is the Atlas tab's, tested with the app)."""
    pairs = tmp_path / "pairs.csv"
    pairs.write_text(
        "start_x,start_y,start_z,goal_x,goal_y,goal_z\n5,6,-0.05,6,7,-1\n5,6,-0.05,0.5,6,-0.01\n",
        encoding="utf-8",
    )
    out = tmp_path / "atlas"
    args = ["atlas", "--out", str(out), "--pairs", str(pairs), "--nodes", "10"]
    assert main([*args, "--scheduler", scheduler, "--chunk", "1"]) == 0
    text = capsys.readouterr()
    assert "computed 2 points" in text.out and "1 of 2 points planned and tracked" in text.out
    assert f"2 worker(s) of {scheduler}" in text.err
    atlas = load_atlas(out)
    assert atlas.table.column("ok").to_pylist() == [True, False]
    assert "out of reach" in atlas.table.column("reason").to_pylist()[1]


def test_an_unreachable_scheduler_is_exit_2_before_any_work(tmp_path, capsys) -> None:
    address = f"tcp://127.0.0.1:{_free_port()}"
    out = tmp_path / "never"
    code = main(["atlas", "--out", str(out), "--grid", "1", "1", "1", "--scheduler", address])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: cannot reach the Dask scheduler at")
    assert address in err and not out.exists()


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["--scheduler", "nonsense"], "is not a scheduler address"),
        (["--scheduler", "udp://127.0.0.1:8786"], "protocol 'udp'"),
        (["--workers", "0"], "workers must be from 1"),
        (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--workers sets the embedded"),
        (["--chunk", "0"], "chunk must be from 1"),
    ],
)
def test_bad_cluster_flags_are_exit_2(tmp_path, capsys, extra, match) -> None:
    code = main(["atlas", "--out", str(tmp_path / "x"), "--grid", "1", "1", "1", *extra])
    assert code == 2 and match in capsys.readouterr().err


def test_check_address_is_quick_to_refuse() -> None:
    with pytest.raises(SchedulerError, match="cannot reach the Dask scheduler"):
        check_address(f"tcp://127.0.0.1:{_free_port()}")


def test_a_folder_that_is_not_an_atlas_is_refused(tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(AtlasFolderError, match="not empty"):
        run_atlas(SPEC, tmp_path, workers=1, progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_a_listener_that_is_no_dask_scheduler_is_exit_2(tmp_path, capsys, monkeypatch) -> None:
    """Something that answers like a web server where the scheduler should be: Dask would read
    its reply as a message length; the command line says what it is, exit 2 (given up on
    after a short handshake here: it never answers as Dask, however long it is given)."""
    import threading

    from samen_viz.atlas import cluster

    monkeypatch.setattr(cluster, "HANDSHAKE_S", 3.0)

    with socket.socket() as srv:
        srv.bind(("127.0.0.1", 0))
        srv.listen(4)

        def answer() -> None:
            with contextlib.suppress(OSError):
                while True:
                    conn, _ = srv.accept()
                    conn.recv(100)
                    conn.sendall(b"HTTP/1.1 400 Bad Request\r\n\r\n" * 4)

        threading.Thread(target=answer, daemon=True).start()
        address = f"tcp://127.0.0.1:{srv.getsockname()[1]}"
        out = tmp_path / "never"
        code = main(["atlas", "--out", str(out), "--grid", "1", "1", "1", "--scheduler", address])
    err = capsys.readouterr().err
    assert code == 2 and "is not a Dask scheduler" in err and address in err
    assert not out.exists()


def test_resume_names_the_damaged_chunks_on_stderr_and_in_the_record(
    scheduler, tmp_path, capsys
) -> None:
    """A truncated chunk, one that is not Parquet, one of other columns, one of another
    atlas: the resume names each file and why before computing, and atlas.json's run keeps
    them; a chunk with no file is not called damaged."""
    import pyarrow as pa

    from samen_viz.atlas.store import FINGERPRINT_KEY

    out = tmp_path / "atlas"
    args = ["atlas", "--out", str(out), "--grid", "2", "1", "3", "--nodes", "10", "--chunk", "1"]
    args += ["--scheduler", scheduler]
    assert main(args) == 0
    capsys.readouterr()
    chunks = out / CHUNK_DIR
    name = [f"chunk-{k:06d}.parquet" for k in range(6)]
    whole = (chunks / name[0]).read_bytes()
    (chunks / name[0]).write_bytes(whole[: len(whole) // 2])
    (chunks / name[1]).write_bytes(b"garbage, not a table")
    pq.write_table(pa.table({"index": [2], "mine": ["x"]}), chunks / name[2])
    other = pq.read_table(chunks / name[3])
    pq.write_table(other.replace_schema_metadata({FINGERPRINT_KEY: b"0" * 64}), chunks / name[3])
    (chunks / name[4]).unlink()  # never written: missing, not damaged
    record = json.loads((out / ATLAS_JSON).read_text())
    (out / ATLAS_JSON).write_text(json.dumps(record | {"state": "running"}))

    assert main([*args, "--resume"]) == 0
    text = capsys.readouterr()
    note = next(line for line in text.err.splitlines() if "damaged chunk" in line)
    assert note.startswith("--resume: 4 damaged chunk files computed again")
    assert f"{name[0]}: truncated" in note
    assert f"{name[1]}: not Parquet" in note
    assert f"{name[2]}: wrong columns (missing" in note and "unexpected mine" in note
    assert f"{name[3]}: of other inputs" in note
    assert name[4] not in note and name[5] not in note
    assert text.err.index(note) < text.err.index("points: about")  # before computing
    run = load_atlas(out).record["run"]
    assert sorted(run["damaged_chunks"]) == name[:4]
    assert run["damaged_chunks"][name[1]].startswith("not Parquet")
    assert (run["computed"], run["reused"]) == (5, 1)


def test_the_estimate_says_plainly_when_a_run_takes_hours() -> None:
    """100,000 points at an injected time a point: the hours, the workers, and what to do."""
    seconds = estimate_s(100_000, 2, nodes=60, point_s=0.65)
    assert seconds == pytest.approx(100_000 * 0.65 / 2)
    line = estimate_note(100_000, 2, seconds)
    assert line == (
        "100000 points: this will take about 9 h on 2 workers; Ctrl-C keeps finished chunks "
        "and --resume continues"
    )
    assert estimate_note(48, 1, 40.0) == "48 points: about 40 s on 1 worker"
    assert estimate_note(720, 2, 12 * 60.0) == "720 points: about 12 min on 2 workers"
    assert "this will take about 1.5 h" in estimate_note(1, 1, 5400.0)
    # the default: the bench's time a point, in proportion to the nodes
    assert estimate_s(10, 1, nodes=120) == pytest.approx(2 * estimate_s(10, 1, nodes=60))


def test_a_handshake_dask_asserts_against_is_tried_again_and_other_errors_are_not(
    monkeypatch,
) -> None:
    """Dask's client asserting on a busy scheduler's first reply is tried again (up to
    CONNECT_ATTEMPTS times, then named); any other error is reported at once."""
    import distributed

    from samen_viz.atlas import cluster

    calls = []

    def flaky(fails: int, error: BaseException):
        class FakeClient:
            def __init__(self, address, timeout):
                calls.append(address)
                if len(calls) <= fails:
                    raise error

        return FakeClient

    monkeypatch.setattr(distributed, "Client", flaky(2, AssertionError()))
    assert isinstance(cluster._client_of("tcp://127.0.0.1:1"), distributed.Client)
    assert len(calls) == 3
    calls.clear()
    monkeypatch.setattr(distributed, "Client", flaky(9, AssertionError()))
    with pytest.raises(cluster.SchedulerError, match="AssertionError"):
        cluster._client_of("tcp://127.0.0.1:1")
    assert len(calls) == cluster.CONNECT_ATTEMPTS
    calls.clear()
    monkeypatch.setattr(distributed, "Client", flaky(9, OSError("refused")))
    with pytest.raises(cluster.SchedulerError, match="refused"):
        cluster._client_of("tcp://127.0.0.1:1")
    assert len(calls) == 1


def test_no_dask_folder_appears_in_the_shared_temp(tmp_path, monkeypatch) -> None:
    """A tiny atlas on the embedded cluster with the temporary folder pointed at a fresh one:
    while it runs, only a private folder of ours (0700) is there — no dask-scratch-space or
    its lock files — and nothing is left afterwards. The run also says how long it will take
    before it starts (an injected time a point)."""
    import os
    import stat
    import tempfile

    shared = tmp_path / "shared-tmp"
    shared.mkdir()
    monkeypatch.setenv("TMPDIR", str(shared))  # the worker processes'
    monkeypatch.setattr(tempfile, "tempdir", str(shared))  # this process's
    spec = AtlasSpec.from_grid(COARSE, (2, 1, 1), chunk=2)
    seen: list[list[str]] = []
    notes: list[str] = []

    def connected(address: str, dashboard: str | None, workers: int) -> None:
        seen.append(sorted(os.listdir(shared)))
        for name in seen[-1]:
            st = os.lstat(shared / name)
            assert stat.S_ISDIR(st.st_mode) and stat.S_IMODE(st.st_mode) == 0o700, name
            assert st.st_uid == os.getuid()

    run = run_atlas(
        spec,
        tmp_path / "atlas",
        workers=1,
        progress=False,
        on_connect=connected,
        on_note=notes.append,
        point_s=4000.0,
    )
    assert run.computed == 2
    assert len(seen) == 1 and all(n.startswith("samen-dask-") for n in seen[0]), seen
    assert list(shared.iterdir()) == []
    assert notes == [
        "2 points: this will take about 2.2 h on 1 worker; Ctrl-C keeps finished chunks and "
        "--resume continues"
    ]
