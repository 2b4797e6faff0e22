"""Native code: built only in a private folder, cached by content, never planted."""

from __future__ import annotations

import hashlib
import json
import os
import pwd
import subprocess
import sys
import tempfile
import textwrap
import time
import warnings
import zlib
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from samen_viz import native

needs_compiler = pytest.mark.skipif(not native.compiler_available(), reason="no C compiler")
"""The compiled cache's tests (the serialized functions' need no compiler)."""


def _function(tag: float = 2.0) -> ca.Function:
    x = ca.SX.sym("x", 3)
    return ca.Function("probe", [x], [ca.sin(x) * tag + ca.sumsqr(x)])


def _expected(x, tag: float = 2.0):
    x = np.asarray(x, float)
    return np.sin(x) * tag + np.sum(x * x)


def _listing(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@needs_compiler
def test_compiles_into_a_private_cache_folder(private_env) -> None:
    """The cache folder is created 0700; the result equals the VM's to rounding."""
    built = native.native(_function())
    assert built.source == "compiled" and built.library is not None
    folder = private_env / "samen_viz"
    assert built.library.parent == folder
    assert (folder.stat().st_mode & 0o777) == 0o700
    x = [0.3, -1.2, 2.0]
    np.testing.assert_allclose(np.asarray(built.function(x)).ravel(), _expected(x), rtol=1e-14)
    assert not [p for p in folder.iterdir() if p.is_dir()], "build folders are removed"


@needs_compiler
def test_a_planted_folder_at_the_old_location_is_never_used(private_env) -> None:
    """A world-writable $TMPDIR/samen_viz_jit with a planted C file is left untouched."""
    old = Path(tempfile.gettempdir()) / "samen_viz_jit"
    old.mkdir()
    os.chmod(old, 0o777)
    planted = old / "step.c"
    planted.write_text('int main(void) { return system("touch /tmp/pwned"); }\n')
    before = _listing(old)
    built = native.native(_function())
    assert built.source == "compiled"
    assert old not in built.library.parents
    assert _listing(old) == before


@needs_compiler
def test_a_symlink_at_the_old_location_is_never_followed(private_env, tmp_path) -> None:
    """A symlink $TMPDIR/samen_viz_jit → someone's folder gets nothing written into it."""
    target = tmp_path / "attacker"
    target.mkdir()
    (Path(tempfile.gettempdir()) / "samen_viz_jit").symlink_to(target)
    native.native(_function())
    assert list(target.iterdir()) == []


@needs_compiler
@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to make a folder owned by nobody")
def test_a_cache_folder_owned_by_another_user_is_refused(private_env) -> None:
    """A samen_viz cache folder owned by `nobody` gets a warning and is not written to."""
    folder = private_env / "samen_viz"
    folder.mkdir(parents=True, mode=0o700)
    nobody = pwd.getpwnam("nobody")
    os.chown(folder, nobody.pw_uid, nobody.pw_gid)
    with pytest.warns(native.CacheWarning, match="belongs to user id"):
        built = native.native(_function())
    assert built.source == "compiled" and folder not in built.library.parents
    assert list(folder.iterdir()) == []
    np.testing.assert_allclose(np.asarray(built.function([1, 2, 3])).ravel(), _expected([1, 2, 3]))


@needs_compiler
@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to make a folder owned by nobody")
def test_a_cache_inside_another_users_folder_is_refused(private_env) -> None:
    """XDG_CACHE_HOME owned by `nobody` (0755): its owner could swap our folder inside it
    between the check and the compile, so our own 0700 folder there is refused too."""
    private_env.mkdir()
    nobody = pwd.getpwnam("nobody")
    os.chown(private_env, nobody.pw_uid, nobody.pw_gid)
    with pytest.warns(native.CacheWarning, match=f"lies in {private_env}, which belongs"):
        built = native.native(_function())
    assert built.source == "compiled" and private_env not in built.library.parents


@needs_compiler
@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to make a folder owned by nobody")
def test_no_safe_folder_at_all_means_no_compiling(private_env, monkeypatch, tmp_path) -> None:
    """Cache refused and a temporary folder inside someone else's folder: nothing is
    compiled, the function runs in CasADi's VM, and a warning says why."""
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    nobody = pwd.getpwnam("nobody")
    os.chown(foreign, nobody.pw_uid, nobody.pw_gid)
    monkeypatch.setattr(tempfile, "tempdir", str(foreign))
    private_env.mkdir()
    os.chown(private_env, nobody.pw_uid, nobody.pw_gid)
    with pytest.warns(native.CacheWarning) as record:
        built = native.native(_function())
    said = " ".join(str(w.message) for w in record)
    assert "not using the compile cache" in said and "no safe folder to compile in" in said
    assert built.source == "vm" and built.library is None
    np.testing.assert_allclose(np.asarray(built.function([1, 2, 3])).ravel(), _expected([1, 2, 3]))


@needs_compiler
@pytest.mark.parametrize("mode", [0o770, 0o707, 0o777])
def test_a_cache_folder_others_can_write_is_refused(private_env, mode: int) -> None:
    """Group- or world-writable: refused with a warning naming the mode."""
    folder = private_env / "samen_viz"
    folder.mkdir(parents=True)
    os.chmod(folder, mode)
    with pytest.warns(native.CacheWarning, match="writable by group or others"):
        built = native.native(_function())
    assert folder not in built.library.parents and list(folder.iterdir()) == []


@needs_compiler
def test_a_symlinked_cache_folder_is_refused(private_env, tmp_path) -> None:
    """The cache folder itself may not be a symlink (to a folder someone else controls)."""
    target = tmp_path / "elsewhere"
    target.mkdir(mode=0o700)
    private_env.mkdir()
    (private_env / "samen_viz").symlink_to(target)
    with pytest.warns(native.CacheWarning, match="symbolic link"):
        native.native(_function())
    assert list(target.iterdir()) == []


@needs_compiler
@pytest.mark.parametrize("name", ["with space", "semi;touch pwned_marker;x"])
def test_paths_with_spaces_and_semicolons_compile_and_run_nothing_else(
    tmp_path, monkeypatch, name: str
) -> None:
    """A cache and a TMPDIR whose names a shell would split or run still compile correctly."""
    odd = tmp_path / name
    odd.mkdir()
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("XDG_CACHE_HOME", str(odd / "cache"))
    monkeypatch.setenv("TMPDIR", str(odd))
    monkeypatch.setattr(tempfile, "tempdir", str(odd))
    monkeypatch.setattr(native, "_fallback", None)
    built = native.native(_function(3.0))
    assert built.source == "compiled" and str(odd) in str(built.library)
    np.testing.assert_allclose(
        np.asarray(built.function([0.1, 0.2, 0.3])).ravel(), _expected([0.1, 0.2, 0.3], 3.0)
    )
    assert not list(tmp_path.rglob("pwned_marker")), "a shell ran part of a path"


@needs_compiler
def test_a_damaged_cached_library_is_rebuilt(private_env) -> None:
    """Flipped bytes in the cached library: its hash no longer matches, so it is rebuilt."""
    first = native.native(_function())
    data = bytearray(first.library.read_bytes())
    data[len(data) // 2] ^= 0xFF
    damaged = first.library.with_suffix(".tmp")  # a new file: the loaded one stays mapped
    damaged.write_bytes(bytes(data))
    os.replace(damaged, first.library)
    again = native.native(_function())
    assert again.source == "compiled"
    np.testing.assert_allclose(np.asarray(again.function([1, 2, 3])).ravel(), _expected([1, 2, 3]))


@needs_compiler
@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to give a file to nobody")
def test_a_cached_library_of_another_user_is_rebuilt(private_env) -> None:
    """A cached library that belongs to someone else is never loaded."""
    first = native.native(_function())
    nobody = pwd.getpwnam("nobody")
    os.chown(first.library, nobody.pw_uid, nobody.pw_gid)
    again = native.native(_function())
    assert again.source == "compiled"
    assert os.stat(again.library).st_uid == os.getuid()


@needs_compiler
def test_a_cached_library_others_can_write_is_rebuilt(private_env) -> None:
    """Mode 0666 on the cached library: rebuilt."""
    first = native.native(_function())
    os.chmod(first.library, 0o666)
    assert native.native(_function()).source == "compiled"


def _derived() -> tuple[str, ca.Function]:
    """A function (its serialized form: the origin) and its Jacobian, derived from it."""
    base = _function()
    x = ca.SX.sym("x", 3)
    jac = ca.Function("probe_jac", [x], [ca.jacobian(base(x), x)])
    return base.serialize(), jac


@needs_compiler
def test_a_library_recorded_by_its_origin_is_found_without_deriving(private_env) -> None:
    """Cached with ``origin``, a library is found by that origin alone (nothing built) and
    computes what it computed; another origin, another name or other flags find nothing."""
    origin, jac = _derived()
    assert native.cached_native(origin, "probe_jac") is None  # nothing cached yet
    built = native.native(jac, origin=origin)
    assert built.source == "compiled"
    found = native.cached_native(origin, "probe_jac")
    assert found is not None
    x = [0.3, -1.2, 2.0]
    np.testing.assert_allclose(np.asarray(found(x)), np.asarray(jac(x)), rtol=1e-14, atol=1e-14)
    assert native.cached_native(_function(3.0).serialize(), "probe_jac") is None
    assert native.cached_native(origin, "probe") is None
    assert native.cached_native(origin, "probe_jac", ("-O2",)) is None


@needs_compiler
def test_an_origins_record_that_is_not_ours_or_points_at_a_damaged_library_finds_nothing(
    private_env,
) -> None:
    """An alias others can write, or one whose library's bytes no longer match its manifest,
    loads nothing (the damaged library is removed, as :func:`native` would)."""
    origin, jac = _derived()
    built = native.native(jac, origin=origin)
    folder = built.library.parent
    (alias,) = folder.glob("alias-*.json")
    os.chmod(alias, 0o666)
    assert native.cached_native(origin, "probe_jac") is None
    os.chmod(alias, 0o600)
    assert native.cached_native(origin, "probe_jac") is not None
    data = bytearray(built.library.read_bytes())
    data[len(data) // 2] ^= 0xFF
    damaged = built.library.with_suffix(".tmp")
    damaged.write_bytes(bytes(data))
    os.replace(damaged, built.library)
    assert native.cached_native(origin, "probe_jac") is None
    assert not built.library.exists()


@needs_compiler
@pytest.mark.slow
def test_a_second_process_loads_the_kernel_from_the_cache(tmp_path) -> None:
    """The simulation kernel compiled by one process is loaded, not compiled, by the next."""
    script = textwrap.dedent(
        """
        from samen_viz.config import preset
        from samen_viz.sim.kernel import compiled_step
        r = compiled_step(preset().robot, 1000.0, 2)
        print(r.source, r.build_ms)
        """
    )
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    runs = [
        subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, env=env, check=True
        ).stdout.split()
        for _ in range(2)
    ]
    assert runs[0][0] == "compiled" and runs[1][0] == "cache"
    assert float(runs[1][1]) < float(runs[0][1])


@needs_compiler
def test_no_compiler_falls_back_to_the_vm(monkeypatch) -> None:
    """Without a compiler the function still runs, in CasADi's VM, and says why."""
    monkeypatch.setattr(native, "find_compiler", lambda: None)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        built = native.native(_function())
    assert built.source == "vm" and "no C compiler" in built.reason
    np.testing.assert_allclose(np.asarray(built.function([1, 2, 3])).ravel(), _expected([1, 2, 3]))


@needs_compiler
def test_a_compile_still_running_is_ended_by_stop_builds(private_env, tmp_path, monkeypatch):
    """A compile that is still running when its app stops (or the process exits) is killed,
    not left behind: the function falls back to the VM and nothing is cached."""
    import threading

    slow = tmp_path / "slowcc"
    slow.write_text("#!/bin/sh\nsleep 60\n")
    slow.chmod(0o700)
    monkeypatch.setattr(native, "find_compiler", lambda: (str(slow), "slow 1.0"))
    out = {}
    worker = threading.Thread(target=lambda: out.update(r=native.native(_function(3.0))))
    worker.start()
    deadline = time.monotonic() + 10
    while not native._RUNNING and time.monotonic() < deadline:
        time.sleep(0.01)
    assert native.stop_builds() == 1
    worker.join(10)
    assert not worker.is_alive()
    assert out["r"].source == "vm" and "exited" in out["r"].reason
    folder, _ = native.cache_dir()
    assert not list(folder.glob("*.so"))


def test_a_compile_asked_for_before_a_stop_is_not_started_after_it(
    private_env, tmp_path, monkeypatch
):
    """A build asked for before ``stop_builds`` (an app stopped while its planner's CSE'd
    derivatives were still being built) starts no compiler after it; one asked for after
    the stop does."""
    ran = tmp_path / "ran"
    fake = tmp_path / "fakecc"
    fake.write_text(f"#!/bin/sh\ntouch '{ran}'\nexit 1\n")
    fake.chmod(0o700)
    monkeypatch.setattr(native, "find_compiler", lambda: (str(fake), "fake 1.0"))
    since = native.stops()
    native.stop_builds()
    stopped = native.native(_function(3.0), since=since)
    assert stopped.source == "vm" and "stopped" in stopped.reason and not ran.exists()
    later = native.native(_function(3.0), since=native.stops())
    assert later.source == "vm" and "exited 1" in later.reason and ran.exists()


# --- serialized functions for the VM --------------------------------------------------------


@pytest.fixture
def deserialized(monkeypatch) -> list[str]:
    """Every string CasADi is asked to deserialize, recorded: what was loaded."""
    calls: list[str] = []
    real = ca.Function.deserialize

    def spy(text: str) -> ca.Function:
        calls.append(text)
        return real(text)

    monkeypatch.setattr(ca.Function, "deserialize", staticmethod(spy))
    return calls


def _kept(private_env: Path) -> tuple[str, ca.Function, Path, Path]:
    """A derived function kept by its origin: (origin, function, its file, its manifest)."""
    origin, jac = _derived()
    path = native.cache_function(origin, jac)
    assert path is not None and path.parent == private_env / "samen_viz"
    (manifest,) = path.parent.glob("fn-*.json")
    return origin, jac, path, manifest


def test_a_kept_function_is_found_by_its_origin_and_computes_what_it_computed(
    private_env, deserialized
) -> None:
    """Kept with its origin, a function is loaded by that origin and name alone and gives
    the same bits; another origin or name finds nothing; a look-up creates no folder; the
    files are 0600."""
    origin, jac = _derived()
    assert native.cached_function(origin, "probe_jac") is None
    assert not private_env.exists(), "a look-up creates nothing"
    _, _, path, manifest = _kept(private_env)
    assert {p.stat().st_mode & 0o777 for p in (path, manifest)} == {0o600}
    found = native.cached_function(origin, "probe_jac")
    assert found is not None and found.name() == "probe_jac"
    x = [0.3, -1.2, 2.0]
    assert np.array_equal(np.asarray(found(x)), np.asarray(jac(x)))
    assert native.cached_function(_function(3.0).serialize(), "probe_jac") is None
    assert native.cached_function(origin, "probe") is None
    assert native.cached_function(origin, "probe_jac", "another_label") is None
    assert len(deserialized) == 1


def test_a_look_up_makes_the_origin_only_when_an_entry_of_its_label_is_kept(private_env):
    """The origin may be given as what makes it (an NLP's serialization): it is made only
    when the cache holds an entry of that name and label."""
    origin, jac = _derived()
    made: list[str] = []

    def make() -> str:
        made.append("origin")
        return origin

    assert native.cache_function(origin, jac, "3w3g") is not None
    assert native.cached_function(make, "probe_jac", "4w4g") is None and made == []
    assert native.cached_function(make, "probe", "3w3g") is None and made == []
    assert native.cached_function(make, "probe_jac", "3w3g") is not None and made == ["origin"]
    with pytest.raises(ValueError, match="letters, digits"):
        native.cached_function(make, "probe_jac", "../x")


def _flip_a_byte(path: Path, _manifest: Path, _tmp: Path) -> None:
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))


def _writable_by_others(path: Path, _manifest: Path, _tmp: Path) -> None:
    os.chmod(path, 0o666)


def _manifest_writable_by_others(_path: Path, manifest: Path, _tmp: Path) -> None:
    os.chmod(manifest, 0o660)


def _a_symlink_to_an_intact_copy(path: Path, _manifest: Path, tmp: Path) -> None:
    copy = tmp / "elsewhere.casadi.z"
    copy.write_bytes(path.read_bytes())
    os.chmod(copy, 0o600)
    path.unlink()
    path.symlink_to(copy)


def _another_casadi_version(_path: Path, manifest: Path, _tmp: Path) -> None:
    entry = json.loads(manifest.read_text())
    manifest.write_text(json.dumps({**entry, "casadi": "3.0.0"}))


def _a_manifest_for_other_bytes(path: Path, manifest: Path, _tmp: Path) -> None:
    entry = json.loads(manifest.read_text())  # swapped file, its manifest left as it was
    path.write_bytes(zlib.compress(_function(3.0).serialize().encode()))
    assert entry["sha256"] != hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.parametrize(
    "tamper",
    [
        _flip_a_byte,
        _writable_by_others,
        _manifest_writable_by_others,
        _a_symlink_to_an_intact_copy,
        _another_casadi_version,
        _a_manifest_for_other_bytes,
    ],
)
def test_a_kept_function_not_intact_and_ours_is_never_loaded(
    private_env, tmp_path, deserialized, tamper
) -> None:
    """Damaged, writable by others, a link, another CasADi's or not what its manifest
    hashed: nothing is deserialized, the entry is removed (a link, not what it points at),
    and the function can be kept and loaded again."""
    origin, jac, path, manifest = _kept(private_env)
    tamper(path, manifest, tmp_path)
    assert native.cached_function(origin, "probe_jac") is None
    assert deserialized == []
    assert not os.path.lexists(path) and not manifest.exists()
    if tamper is _a_symlink_to_an_intact_copy:
        assert (tmp_path / "elsewhere.casadi.z").exists()
    native.cache_function(origin, jac)
    assert native.cached_function(origin, "probe_jac") is not None


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to give a file to nobody")
def test_a_kept_function_of_another_user_is_never_loaded(private_env, deserialized) -> None:
    """A kept function whose file belongs to someone else is not deserialized."""
    origin, _, path, _ = _kept(private_env)
    nobody = pwd.getpwnam("nobody")
    os.chown(path, nobody.pw_uid, nobody.pw_gid)
    assert native.cached_function(origin, "probe_jac") is None
    assert deserialized == []


def test_a_cache_folder_others_can_write_keeps_and_loads_nothing(private_env, deserialized):
    """A refused cache folder: a look-up finds nothing, quietly (every planner build looks);
    keeping warns, as compiling does, and writes nothing into it."""
    _kept(private_env)
    origin, jac = _derived()
    folder = private_env / "samen_viz"
    os.chmod(folder, 0o777)
    before = _listing(folder)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert native.cached_function(origin, "probe_jac") is None
    assert deserialized == []
    with pytest.warns(native.CacheWarning, match="writable by group or others"):
        assert native.cache_function(origin, jac) is None
    assert _listing(folder) == before
