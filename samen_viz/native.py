"""CasADi functions compiled to native code, or serialized, built in a private folder and
cached on disk.

A compiled function is C code that CasADi generates, compiled by the system's C compiler and
loaded back with :func:`casadi.external`. Everything that touches the disk is done so that no
other user can plant code in it:

* The cache lives in the user's cache directory (``$XDG_CACHE_HOME/samen_viz`` or
  ``~/.cache/samen_viz``; ``~/Library/Caches/samen_viz`` on macOS), created with mode 0700. It
  is refused, with a warning, when it is a symlink, belongs to another user, is writable by
  group or others, or sits in a folder that others may rename entries of (writable by others
  and not sticky); the process then builds in a fresh ``tempfile.mkdtemp()`` folder of its
  own that is removed at exit.
* Each build happens in a fresh ``mkdtemp`` folder inside the cache: the C file is written
  there, compiled there (the compiler gets an argument list, never a shell string, so no path
  is ever parsed by a shell) and the library is moved into the cache by an atomic rename.
* A cached library is keyed by a SHA-256 of the function's serialized form (which, with the
  CasADi version, fixes the generated code; it is also 2–3 times quicker to make than the
  code, which is only generated to build), the compiler (its resolved path and
  ``--version``), the flags and the CasADi version; a manifest beside it records the
  library's own SHA-256. A library is loaded only when it and its manifest are regular files
  of ours that no one else can write and its bytes match the manifest: anything else (damaged,
  foreign, swapped) is rebuilt, never loaded.
* A library may also be found by where its function came from (``origin``: the serialized
  function it was derived from, e.g. an NLP whose Jacobian it is), so that the derivation —
  seconds of CasADi's symbolic work — can be skipped when the library is cached: an alias
  manifest, ours and private like the others, names the library's key; the library is then
  checked as above.
* A function for CasADi's virtual machine that is slow to build but not to evaluate (one
  rebuilt with common-subexpression elimination) may be kept too, as its serialized form
  (``Function.serialize()``, zlib-compressed): keyed by its origin, its name, a label (a
  cheap summary of the origin, which the file name shows), the CasADi version and
  ``SERIALIZED_FORMAT``, with a manifest of the file's SHA-256. Loading one is
  running code CasADi reads from the disk (a serialized function may name a library to
  load), so the same rules hold, more strictly: the file is opened without following a
  link, checked to be a regular file of ours that no one else can write on the descriptor
  it is read from, and the bytes read are the bytes hashed and deserialized. Looking one up
  never creates or warns about the cache folder (every planner build looks).
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import threading
import time
import warnings
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Literal

import casadi as ca

CACHE_FORMAT = 2
"""Bumped when the cache layout or the key changes (2: keyed by the serialized function)."""

SERIALIZED_FORMAT = 1
"""Bumped when the layout or the key of a cached serialized function changes (1:
zlib-compressed ``Function.serialize()`` text, keyed by origin, name and CasADi version)."""

COMPILE_TIMEOUT_S = 300.0
"""Longest a single compile may take before it is abandoned [s]."""


class CacheWarning(UserWarning):
    """The private cache folder was refused (the build goes to a temporary folder)."""


@dataclass(frozen=True)
class NativeFunction:
    """A CasADi function and where its native code came from."""

    function: ca.Function
    """The function: compiled (``source`` "cache" or "compiled") or CasADi's VM ("vm")."""
    source: Literal["cache", "compiled", "vm"]
    """Loaded from the disk cache, compiled now, or not compiled (no compiler, or it failed)."""
    build_ms: float
    """Wall time to generate, compile and load, or to load from the cache [ms]."""
    library: Path | None
    """The shared library loaded; None for the VM."""
    reason: str | None = None
    """Why the function runs in the VM, when it does."""


@dataclass(frozen=True)
class CachedFunction:
    """A CasADi function for the VM, kept in the private cache in its serialized form."""

    function: ca.Function
    """The function (CasADi's VM)."""
    source: Literal["cache", "built"]
    """Loaded from the private cache, or built now."""
    build_ms: float
    """Wall time to build it (and write it to the cache), or to load it [ms]."""
    cached: bool
    """Whether the private cache holds it (False: built, but no private cache to keep it in,
    or writing failed)."""


# --------------------------------------------------------------------------------------------
# the private folder
# --------------------------------------------------------------------------------------------


def user_cache_root() -> Path:
    """The platform's per-user cache directory (not created here)."""
    if sys.platform == "darwin":
        return Path.home() / "Library" / "Caches"
    if os.name == "nt":
        return Path(os.environ.get("LOCALAPPDATA") or Path.home() / "AppData" / "Local")
    xdg = os.environ.get("XDG_CACHE_HOME")
    return Path(xdg) if xdg and os.path.isabs(xdg) else Path.home() / ".cache"


def _trusted_owner(uid: int) -> bool:
    return not hasattr(os, "getuid") or uid in (os.getuid(), 0)


def unsafe_reason(path: Path, *, must_exist: bool = True) -> str | None:
    """Why ``path`` is not a private folder of this user, or None if it is.

    Private: a real folder (not a symlink) owned by this user and writable by no one else,
    reached through folders that only this user or root can change — each one owned by this
    user or root, and writable by others only if sticky (like /tmp, where others cannot rename
    this user's entries). Otherwise another user could swap a folder on the way between the
    check and the use (every later access goes by path).
    """
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return f"{path} does not exist" if must_exist else None
    if stat.S_ISLNK(st.st_mode):
        return f"{path} is a symbolic link"
    if not stat.S_ISDIR(st.st_mode):
        return f"{path} is not a folder"
    if hasattr(os, "getuid") and st.st_uid != os.getuid():
        return f"{path} belongs to user id {st.st_uid}, not to this user ({os.getuid()})"
    if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        return f"{path} is writable by group or others (mode {stat.S_IMODE(st.st_mode):o})"
    for folder in Path(os.path.realpath(path)).parents:
        fs = os.stat(folder)
        if not _trusted_owner(fs.st_uid):
            return f"it lies in {folder}, which belongs to user id {fs.st_uid}"
        if fs.st_mode & (stat.S_IWGRP | stat.S_IWOTH) and not fs.st_mode & stat.S_ISVTX:
            return f"it lies in {folder}, which others may change (writable, not sticky)"
    return None


_fallback: Path | None = None


def _fallback_dir() -> Path | None:
    """A fresh folder of this process (mkdtemp: mode 0700), removed at exit; None when even
    the temporary folder is not a safe place (then nothing is compiled)."""
    global _fallback
    if _fallback is None or unsafe_reason(_fallback) is not None:
        folder = Path(tempfile.mkdtemp(prefix="samen_viz_build_"))
        atexit.register(shutil.rmtree, folder, ignore_errors=True)
        if unsafe_reason(folder) is not None:
            return None
        _fallback = folder
    return _fallback


def cache_dir() -> tuple[Path | None, bool]:
    """The folder to build and cache in, and whether it persists across processes.

    The user's ``samen_viz`` cache folder, created 0700 if missing; when it is refused (see
    :func:`unsafe_reason`) a :class:`CacheWarning` says why and a private temporary folder is
    used instead — or none (None), when the temporary folder is not safe either.
    """
    root = user_cache_root()
    path = root / "samen_viz"
    reason: str | None
    try:
        root.mkdir(parents=True, exist_ok=True)  # ok: the folder itself is checked below
        with contextlib.suppress(FileExistsError):
            path.mkdir(mode=0o700)
        reason = unsafe_reason(path)
    except OSError as exc:
        reason = f"{path} cannot be created ({exc.strerror or exc})"
    if reason is None:
        return path, True
    warnings.warn(
        f"not using the compile cache: {reason}; building in a private temporary folder "
        "instead (nothing is cached for the next start)",
        CacheWarning,
        stacklevel=3,
    )
    return _fallback_dir(), False


# --------------------------------------------------------------------------------------------
# the compiler
# --------------------------------------------------------------------------------------------


@lru_cache(maxsize=1)
def find_compiler() -> tuple[str, str] | None:
    """(resolved path, ``--version`` text) of the C compiler on the PATH, or None."""
    for name in ("gcc", "cc", "clang"):
        exe = shutil.which(name)
        if exe is None:
            continue
        exe = os.path.realpath(exe)
        try:
            out = subprocess.run(
                [exe, "--version"], capture_output=True, text=True, timeout=30, check=True
            ).stdout
        except (OSError, subprocess.SubprocessError):
            continue
        return exe, out.strip()
    return None


def compiler_available() -> bool:
    """Whether a working C compiler is on the PATH."""
    return find_compiler() is not None


# --------------------------------------------------------------------------------------------
# compile, cache, load
# --------------------------------------------------------------------------------------------


def generate_code(fn: ca.Function) -> str:
    """The C code CasADi generates for ``fn`` (a library exporting ``fn.name()``)."""
    cg = ca.CodeGenerator(f"{fn.name()}.c", {"with_header": False})
    cg.add(fn)
    return cg.dump()


def _key(source: str, compiler: tuple[str, str], flags: tuple[str, ...]) -> str:
    h = hashlib.sha256()
    for part in (str(CACHE_FORMAT), ca.__version__, *compiler, *flags, source):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()[:32]


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _own_private_file(path: Path) -> bool:
    try:
        st = os.lstat(path)
    except OSError:
        return False
    return (
        stat.S_ISREG(st.st_mode)
        and (not hasattr(os, "getuid") or st.st_uid == os.getuid())
        and not st.st_mode & (stat.S_IWGRP | stat.S_IWOTH)
    )


def _cached_library(folder: Path, key: str) -> Path | None:
    """The cached library of ``key`` if it is intact and ours, else None (remove it)."""
    lib, manifest = folder / f"{key}.so", folder / f"{key}.json"
    if not (lib.exists() or manifest.exists()):
        return None
    try:
        ok = _own_private_file(lib) and _own_private_file(manifest)
        ok = ok and json.loads(manifest.read_text()).get("sha256") == _sha256(lib)
    except (OSError, ValueError):
        ok = False
    if ok:
        return lib
    for stale in (lib, manifest):  # damaged or foreign: rebuilt, never loaded
        with contextlib.suppress(OSError):
            stale.unlink()
    return None


_RUNNING: set[subprocess.Popen] = set()
_RUNNING_LOCK = threading.Lock()
_STOPS = 0
"""How many times :func:`stop_builds` has run."""


def stops() -> int:
    """How many times :func:`stop_builds` has run: a caller that notes this when it is asked
    to compile, and gives it to :func:`native` as ``since``, starts no compile after a stop
    (its own seconds of symbolic work before the compile may outlast the stop)."""
    return _STOPS


def stop_builds() -> int:
    """End every compile still running (a long one outlives nothing: the app calls this when
    it stops, and at exit); their builds fail and nothing is cached; a build asked for before
    it (:func:`stops`) is not started after it. Returns how many were ended."""
    global _STOPS
    with _RUNNING_LOCK:
        _STOPS += 1
        procs = list(_RUNNING)
    for proc in procs:
        _kill(proc)
    return len(procs)


def _kill(proc: subprocess.Popen) -> None:
    """Kill a compile and what it started (cc1, as: its process group)."""
    with contextlib.suppress(OSError):
        if hasattr(os, "killpg"):
            os.killpg(proc.pid, signal.SIGKILL)
        else:
            proc.kill()


atexit.register(stop_builds)


def _build(
    code: str,
    name: str,
    folder: Path,
    key: str,
    compiler: str,
    flags: tuple[str, ...],
    since: int | None = None,
):
    """Compile ``code`` in a fresh folder inside ``folder``; move the library into place
    (not when :func:`stop_builds` ran after ``since``: RuntimeError)."""
    build = Path(tempfile.mkdtemp(prefix="build_", dir=folder))
    try:
        src, lib = build / f"{name}.c", build / f"{name}.so"
        src.write_text(code)
        cmd = [compiler, *flags, "-fPIC", "-shared", str(src), "-o", str(lib), "-lm"]
        with _RUNNING_LOCK:  # started and registered before a stop, or not at all
            if since is not None and since != _STOPS:
                raise RuntimeError("not compiled: the builds were stopped since it was asked for")
            proc = subprocess.Popen(  # a session of its own: stop_builds ends its children too
                cmd,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.PIPE,
                text=True,
                start_new_session=True,
            )
            _RUNNING.add(proc)
        try:
            _, stderr = proc.communicate(timeout=COMPILE_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            _kill(proc)
            proc.communicate()
            raise
        finally:
            with _RUNNING_LOCK:
                _RUNNING.discard(proc)
        if proc.returncode != 0:
            raise RuntimeError(
                f"{Path(compiler).name} exited {proc.returncode}: {(stderr or '').strip()[-500:]}"
            )
        os.chmod(lib, 0o600)
        digest = _sha256(lib)
        final = folder / f"{key}.so"
        os.replace(lib, final)  # atomic within the folder's file system
        manifest = build / "manifest.json"
        manifest.write_text(json.dumps({"sha256": digest, "function": name, "flags": flags}))
        os.replace(manifest, folder / f"{key}.json")
        return final
    finally:
        shutil.rmtree(build, ignore_errors=True)


def _alias_key(origin: str, name: str, compiler: tuple[str, str], flags: tuple[str, ...]):
    return "alias-" + _key(f"{name}\0{origin}", compiler, flags)


def _write_alias(folder: Path, alias: str, key: str, name: str) -> None:
    tmp = Path(tempfile.mkstemp(dir=folder, prefix=".alias-")[1])
    try:
        tmp.write_text(json.dumps({"key": key, "function": name}))
        os.replace(tmp, folder / f"{alias}.json")
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink()


def cached_native(origin: str, name: str, flags: tuple[str, ...] = ("-O1",)) -> ca.Function | None:
    """The cached library of function ``name`` derived from ``origin`` (a serialized CasADi
    function), loaded, when :func:`native` cached it with that origin before; None
    otherwise (no compiler, no safe cache, nothing cached, or anything not intact and ours).
    Nothing is built."""
    compiler = find_compiler()
    folder, persistent = cache_dir()
    if compiler is None or folder is None or not persistent:
        return None
    alias = folder / f"{_alias_key(origin, name, compiler, flags)}.json"
    if not _own_private_file(alias):
        return None
    try:
        entry = json.loads(alias.read_text())
        key, recorded = str(entry["key"]), entry["function"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if recorded != name or not all(c in "0123456789abcdef" for c in key):
        return None
    lib = _cached_library(folder, key)
    if lib is None:
        return None
    try:
        return ca.external(name, str(lib))
    except RuntimeError:
        return None


def native(
    fn: ca.Function,
    flags: tuple[str, ...] = ("-O1",),
    use_cache: bool = True,
    origin: str | None = None,
    since: int | None = None,
):
    """``fn`` compiled to native code: from the disk cache when an intact copy exists, else
    compiled now (and cached); CasADi's VM when no compiler is found or compiling fails.

    Args:
        fn: a CasADi function whose code can be generated (SX or MX without callbacks).
        flags: compiler flags (part of the cache key).
        use_cache: look in and write to the persistent cache (False: build in a private
            temporary folder, nothing kept).
        origin: what ``fn`` was derived from (serialized): the library is also recorded
            under it, for :func:`cached_native` to find without deriving ``fn`` again.
        since: :func:`stops` when the compile was asked for: none is started once
            :func:`stop_builds` has run since (the VM, and the reason says so).

    Returns:
        A :class:`NativeFunction`.
    """
    t0 = time.perf_counter()
    compiler = find_compiler()
    if compiler is None:
        return NativeFunction(fn, "vm", 0.0, None, "no C compiler on the PATH")
    key = _key(fn.serialize(), compiler, flags)
    folder, persistent = cache_dir() if use_cache else (_fallback_dir(), False)
    if folder is None:
        reason = f"no safe folder to compile in ({tempfile.gettempdir()} is not private)"
        warnings.warn(f"{reason}: using CasADi's virtual machine", CacheWarning, stacklevel=2)
        return NativeFunction(fn, "vm", 1e3 * (time.perf_counter() - t0), None, reason)
    lib = _cached_library(folder, key) if persistent else None
    source: Literal["cache", "compiled"] = "cache"
    if lib is not None:
        try:
            loaded = ca.external(fn.name(), str(lib))
        except RuntimeError:  # a library that will not load is rebuilt, not trusted
            with contextlib.suppress(OSError):
                lib.unlink()
            lib = None
    if lib is None:
        source = "compiled"
        try:
            code = generate_code(fn)
            lib = _build(code, fn.name(), folder, key, compiler[0], flags, since)
            loaded = ca.external(fn.name(), str(lib))
        except (OSError, RuntimeError, subprocess.SubprocessError) as exc:
            return NativeFunction(fn, "vm", 1e3 * (time.perf_counter() - t0), None, str(exc))
    if origin is not None and persistent:
        with contextlib.suppress(OSError):
            _write_alias(folder, _alias_key(origin, fn.name(), compiler, flags), key, fn.name())
    return NativeFunction(loaded, source, 1e3 * (time.perf_counter() - t0), lib)


# --------------------------------------------------------------------------------------------
# serialized functions for the VM
# --------------------------------------------------------------------------------------------


def _function_prefix(name: str, label: str) -> str:
    """The start of the file names of ``name``'s entries labelled ``label``."""
    if not all(c.isascii() and (c.isalnum() or c in "_.") for c in name + label):
        raise ValueError(
            f"a cached function's name and label are letters, digits, _ and .: {name!r}, {label!r}"
        )
    return f"fn-{name}-{label}-"


def _function_key(origin: str, name: str, label: str) -> str:
    h = hashlib.sha256()
    for part in ("serialized", str(SERIALIZED_FORMAT), ca.__version__, name, label, origin):
        h.update(part.encode())
        h.update(b"\0")
    return _function_prefix(name, label) + h.hexdigest()[:32]


def _existing_cache() -> Path | None:
    """The user's cache folder if it exists and is private (:func:`unsafe_reason`), else
    None: nothing is created and nothing warned about (for look-ups only)."""
    path = user_cache_root() / "samen_viz"
    return path if unsafe_reason(path) is None else None


def _read_own_private(path: Path) -> bytes:
    """The bytes of ``path`` when it is a regular file of ours that no one else can write,
    checked on the descriptor read from (no link followed, no FIFO waited on).

    Raises:
        OSError: when it is missing, unreadable or not such a file.
    """
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    with os.fdopen(os.open(path, flags), "rb") as f:
        st = os.fstat(f.fileno())
        if not (
            stat.S_ISREG(st.st_mode)
            and (not hasattr(os, "getuid") or st.st_uid == os.getuid())
            and not st.st_mode & (stat.S_IWGRP | stat.S_IWOTH)
        ):
            raise PermissionError(f"{path} is not a private file of this user")
        return f.read()


def _write_private(folder: Path, name: str, data: bytes) -> None:
    """Write ``data`` to ``folder / name`` by an atomic rename of a fresh 0600 file."""
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".write-")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, folder / name)
    finally:
        with contextlib.suppress(OSError):
            os.unlink(tmp)


def cache_function(origin: str, fn: ca.Function, label: str = "") -> Path | None:
    """Keep ``fn`` (serialized) in the private cache under ``origin`` (what it was derived
    from, serialized), its name and ``label``, for :func:`cached_function`.

    Args:
        origin: what ``fn`` was derived from, serialized.
        fn: the function (its name is part of the key).
        label: a summary of ``origin`` that is cheap to make (letters, digits, ``_``, ``.``;
            an NLP's sizes, say): a look-up makes the origin only when an entry of that
            label is kept.

    Returns:
        The file written; None when there is no persistent private cache (:func:`cache_dir`)
        or writing failed.
    """
    folder, persistent = cache_dir()
    if folder is None or not persistent:
        return None
    key = _function_key(origin, fn.name(), label)
    data = zlib.compress(fn.serialize().encode(), 6)  # ~9 times smaller; 30 ms to expand
    manifest = {
        "sha256": hashlib.sha256(data).hexdigest(),
        "function": fn.name(),
        "casadi": ca.__version__,
        "format": SERIALIZED_FORMAT,
    }
    try:
        _write_private(folder, f"{key}.casadi.z", data)
        _write_private(folder, f"{key}.json", json.dumps(manifest).encode())
    except OSError:
        return None
    return folder / f"{key}.casadi.z"


def cached_function(
    origin: str | Callable[[], str], name: str, label: str = ""
) -> ca.Function | None:
    """The function ``name`` derived from ``origin`` that :func:`cache_function` kept under
    ``label``, loaded; None when the cache folder is missing or not private, nothing is kept,
    or anything is not intact and ours (then removed, so that it is built again: never
    loaded). ``origin`` may be given as what makes it, called only when an entry of
    ``name`` and ``label`` is kept (an NLP's serialization is a few percent of its build)."""
    folder = _existing_cache()
    prefix = _function_prefix(name, label)
    if folder is None or not any(folder.glob(f"{prefix}*.json")):
        return None
    key = _function_key(origin() if callable(origin) else origin, name, label)
    data_path, manifest = folder / f"{key}.casadi.z", folder / f"{key}.json"
    if not (os.path.lexists(data_path) or os.path.lexists(manifest)):
        return None
    fn = None
    try:
        entry = json.loads(_read_own_private(manifest))
        data = _read_own_private(data_path)
        if (
            entry["function"] == name
            and entry["casadi"] == ca.__version__
            and entry["format"] == SERIALIZED_FORMAT
            and entry["sha256"] == hashlib.sha256(data).hexdigest()
        ):
            loaded = ca.Function.deserialize(zlib.decompress(data).decode())
            fn = loaded if loaded.name() == name else None
    except (OSError, ValueError, KeyError, TypeError, RuntimeError, zlib.error):
        fn = None  # (UnicodeDecodeError is a ValueError)
    if fn is None:
        for stale in (data_path, manifest):  # damaged, foreign or another version's
            with contextlib.suppress(OSError):
                stale.unlink()
    return fn


__all__ = [
    "SERIALIZED_FORMAT",
    "CacheWarning",
    "CachedFunction",
    "NativeFunction",
    "cache_dir",
    "cache_function",
    "cached_function",
    "cached_native",
    "compiler_available",
    "find_compiler",
    "native",
    "stop_builds",
    "stops",
    "unsafe_reason",
    "user_cache_root",
]
