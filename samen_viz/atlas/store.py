"""An atlas on disk: one Parquet file per finished chunk, then the whole table and its record.

Layout of an atlas folder::

    atlas.json          the inputs, their fingerprint, the versions, the columns with units,
                        the state ("running" or "complete") and, once complete, the summary
    chunks/chunk-000000.parquet …   one per finished task, written atomically
    atlas.parquet       every row, in point order (once complete)
    atlas.csv           the same rows as CSV

Every file is written under a fresh temporary name made exclusively and then renamed, so a
run that is stopped leaves only whole chunks (and nothing planted under a name we use is
written through); ``--resume`` recomputes the chunks that have no file, and those whose file
is damaged — truncated, not Parquet, of other columns, of other inputs (each chunk carries
the atlas's fingerprint in its Parquet metadata) or of other points — naming each and why
(:meth:`AtlasStore.check_chunks`), and nothing else.
"""

from __future__ import annotations

import json
import platform
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

from samen_viz.atlas.point import COLUMNS
from samen_viz.atlas.spec import AtlasSpec
from samen_viz.atlas.summary import summarize
from samen_viz.errors import InvalidParameterError
from samen_viz.files import replace_text, replace_with

ATLAS_JSON = "atlas.json"
TABLE_PARQUET = "atlas.parquet"
TABLE_CSV = "atlas.csv"
CHUNK_DIR = "chunks"
FORMAT = 2
"""Version of the folder's layout and columns."""

_ARROW_TYPES = {"float": pa.float64(), "int": pa.int64(), "bool": pa.bool_(), "str": pa.string()}

SCHEMA = pa.schema([pa.field(c.name, _ARROW_TYPES[c.kind]) for c in COLUMNS])
"""The Parquet schema of every chunk and of the whole table."""

FINGERPRINT_KEY = b"samen_viz.fingerprint"
"""Key of a chunk file's Parquet metadata that holds its atlas's fingerprint."""

PARQUET_MAGIC = b"PAR1"
"""The 4 bytes a Parquet file starts and ends with."""


class AtlasFolderError(InvalidParameterError):
    """The output folder cannot take this atlas (not empty, another atlas, unreadable)."""


@dataclass(frozen=True)
class ChunkCheck:
    """What a resume finds in the chunk files."""

    done: frozenset[int] = frozenset()
    """Chunks whose file holds exactly their rows (kept)."""
    damaged: dict[str, str] = field(default_factory=dict)
    """Chunk file name → why it is computed again (truncated, not Parquet, …)."""


def _columns_problem(schema: pa.Schema) -> str | None:
    """Why a chunk's columns are not :data:`SCHEMA`'s (None if they are)."""
    schema = schema.remove_metadata()
    if schema.equals(SCHEMA):
        return None
    ours, theirs = set(SCHEMA.names), set(schema.names)
    missing = [n for n in SCHEMA.names if n not in theirs]
    extra = [n for n in schema.names if n not in ours]
    typed = [
        f"{n} is {schema.field(n).type}, not {SCHEMA.field(n).type}"
        for n in SCHEMA.names
        if n in theirs and not schema.field(n).type.equals(SCHEMA.field(n).type)
    ]

    def some(names: list[str]) -> str:
        return ", ".join(names[:3]) + (" …" if len(names) > 3 else "")

    parts = [f"missing {some(missing)}"] if missing else []
    parts += [f"unexpected {some(extra)}"] if extra else []
    parts += typed[:2]
    return f"wrong columns ({'; '.join(parts) or 'another order'})"


def chunk_problem(path: Path, indices: range, fingerprint: str) -> str | None:
    """Why the chunk file ``path`` cannot be kept for the points ``indices`` of the atlas
    ``fingerprint``, in words; None if it can.

    The reasons: not a file; not Parquet (no ``PAR1`` at its start); truncated (no Parquet
    footer at its end); unreadable; wrong columns; of other inputs (another atlas's
    fingerprint); of other points.
    """
    try:
        size = path.stat().st_size
        with path.open("rb") as fh:
            head = fh.read(4)
            fh.seek(max(0, size - 4))
            tail = fh.read(4)
    except IsADirectoryError:
        return "not a file"
    except OSError as exc:
        return f"unreadable ({exc.strerror or exc})"
    if head != PARQUET_MAGIC:
        return f"not Parquet ({size} bytes that do not start with PAR1)"
    if size < 12 or tail != PARQUET_MAGIC:
        return f"truncated ({size} bytes, no Parquet footer)"
    try:
        schema = pq.read_schema(path)
        columns = _columns_problem(schema)
        if columns is not None:
            return columns
        theirs = (schema.metadata or {}).get(FINGERPRINT_KEY)
        if theirs is not None and theirs.decode(errors="replace") != fingerprint:
            return "of other inputs (its atlas fingerprint is not this atlas's)"
        index = pq.read_table(path, schema=SCHEMA).column("index").to_pylist()
    except (OSError, pa.ArrowException) as exc:
        return f"unreadable ({type(exc).__name__}: {' '.join(str(exc).split())[:120]})"
    if index != list(indices):
        first = f"{index[0]}…{index[-1]}" if index else "none"
        return f"of other points (rows {first}, this chunk is {indices.start}…{indices.stop - 1})"
    return None


def versions() -> dict[str, str]:
    """Versions of Python and of the packages the rows depend on."""
    out = {"python": platform.python_version()}
    for pkg in ("samen_viz", "numpy", "scipy", "casadi", "dask", "distributed", "pyarrow"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def _write_json(path: Path, obj: dict[str, Any]) -> None:
    replace_text(path, json.dumps(obj, indent=1, allow_nan=False) + "\n")


class AtlasStore:
    """An atlas folder being written (or resumed)."""

    def __init__(self, out: str | Path, spec: AtlasSpec, resume: bool = False) -> None:
        """Check that ``out`` can take ``spec``: a new or empty folder, or this atlas's own
        folder when resuming. Nothing is written until :meth:`start`.

        Raises:
            AtlasFolderError: when ``out`` is a file, a folder with other things in it, an
                atlas of other inputs, or an atlas without ``resume``.
        """
        self.out = Path(out)
        self.spec = spec
        self.fingerprint = spec.fingerprint()
        if self.out.exists() and not self.out.is_dir():
            raise AtlasFolderError(f"{str(self.out)!r} is a file, not a folder", param="out")
        record = self.out / ATLAS_JSON
        if record.exists():
            try:
                old = json.loads(record.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise AtlasFolderError(f"cannot read {str(record)!r}: {exc}") from None
            if not resume:
                raise AtlasFolderError(
                    f"{str(self.out)!r} already holds an atlas; choose another folder, or "
                    "resume it with the same inputs to finish it",
                    param="resume",
                )
            if old.get("fingerprint") != self.fingerprint:
                what = spec.difference(old.get("inputs", {})) or "the inputs"
                raise AtlasFolderError(
                    f"the atlas in {str(self.out)!r} was computed for other inputs ({what}); "
                    "resume it with the same flags, or choose another folder"
                )
        elif self.out.exists() and any(self.out.iterdir()):
            raise AtlasFolderError(
                f"{str(self.out)!r} is not empty and holds no atlas; choose an empty or new folder"
            )
        self.record: dict[str, Any] = {
            "format": FORMAT,
            "state": "running",
            "fingerprint": self.fingerprint,
            "versions": versions(),
            "columns": [
                {"name": c.name, "type": c.kind, "unit": c.unit, "doc": c.doc} for c in COLUMNS
            ],
            "inputs": spec.inputs(),
        }

    def start(self) -> None:
        """Create the folder and write its record ("running"): nothing is written before.

        Raises:
            AtlasFolderError: when the folder cannot be made or written.
        """
        try:
            (self.out / CHUNK_DIR).mkdir(parents=True, exist_ok=True)
            _write_json(self.out / ATLAS_JSON, self.record)
        except OSError as exc:
            raise AtlasFolderError(
                f"cannot write the atlas to {str(self.out)!r}: {exc.strerror or exc}",
                param="out",
            ) from None

    def chunk_path(self, k: int) -> Path:
        """The file of chunk ``k``."""
        return self.out / CHUNK_DIR / f"chunk-{k:06d}.parquet"

    def check_chunks(self) -> ChunkCheck:
        """The chunks whose file holds exactly their rows, and the damaged files with why
        (:func:`chunk_problem`); a chunk with no file is neither."""
        done: set[int] = set()
        damaged: dict[str, str] = {}
        for k in range(self.spec.n_chunks):
            path = self.chunk_path(k)
            if not path.exists() and not path.is_symlink():
                continue
            why = chunk_problem(path, self.spec.chunk_indices(k), self.fingerprint)
            if why is None:
                done.add(k)
            else:
                damaged[path.name] = why
        return ChunkCheck(frozenset(done), damaged)

    def done_chunks(self) -> set[int]:
        """Chunks whose file holds exactly their points (a damaged file is recomputed)."""
        return set(self.check_chunks().done)

    def write_chunk(self, k: int, rows: Sequence[dict[str, Any]]) -> None:
        """Write one finished chunk atomically, with the atlas's fingerprint."""
        table = pa.Table.from_pylist(list(rows), schema=SCHEMA).replace_schema_metadata(
            {FINGERPRINT_KEY: self.fingerprint.encode()}
        )
        replace_with(self.chunk_path(k), lambda fh: pq.write_table(table, fh))

    def finish(self, run: dict[str, Any]) -> pa.Table:
        """Join the chunks into the whole table (Parquet and CSV), summarize it and mark the
        atlas complete."""
        table = read_chunks(self.chunk_path(k) for k in range(self.spec.n_chunks))
        summary = summarize(table)
        replace_with(self.out / TABLE_PARQUET, lambda fh: pq.write_table(table, fh))
        replace_with(self.out / TABLE_CSV, lambda fh: pa_csv.write_csv(table, fh))
        self.record |= {"state": "complete", "summary": summary, "run": run}
        _write_json(self.out / ATLAS_JSON, self.record)
        return table


@dataclass(frozen=True)
class LoadedAtlas:
    """A complete atlas read back from its folder."""

    folder: Path
    """Where it lies."""
    record: dict[str, Any]
    """``atlas.json``: inputs, versions, columns, summary, run."""
    table: pa.Table
    """Every row, in point order."""

    def column(self, name: str) -> np.ndarray:
        """A numeric or bool column as floats, missing values as NaN."""
        return np.asarray(
            self.table.column(name).cast(pa.float64()).to_numpy(zero_copy_only=False), dtype=float
        )


def load_atlas(folder: str | Path) -> LoadedAtlas:
    """Read a complete atlas.

    Raises:
        AtlasFolderError: for a folder with no atlas, an atlas still running (resume it
            first), another format, or a damaged table.
    """
    path = Path(folder)
    try:
        record = json.loads((path / ATLAS_JSON).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise AtlasFolderError(f"{str(path)!r} holds no atlas (no {ATLAS_JSON})") from None
    except (OSError, ValueError) as exc:
        raise AtlasFolderError(f"cannot read {str(path / ATLAS_JSON)!r}: {exc}") from None
    if not isinstance(record, dict) or record.get("format") != FORMAT:
        raise AtlasFolderError(
            f"{str(path)!r} holds an atlas of another format ({record.get('format')!r}, this "
            f"is {FORMAT}); compute it again"
            if isinstance(record, dict)
            else f"{str(path / ATLAS_JSON)!r} is not an atlas record"
        )
    if record.get("state") != "complete":
        raise AtlasFolderError(
            f"the atlas in {str(path)!r} is not finished; resume its computation to finish it"
        )
    try:
        table = pq.read_table(path / TABLE_PARQUET, schema=SCHEMA)
    except (OSError, pa.ArrowException) as exc:
        raise AtlasFolderError(f"cannot read {str(path / TABLE_PARQUET)!r}: {exc}") from None
    return LoadedAtlas(path, record, table)


def read_chunks(paths: Iterable[Path]) -> pa.Table:
    """The rows of several chunk files, in order, as one table."""
    return pa.concat_tables([pq.read_table(p, schema=SCHEMA) for p in paths])


__all__ = [
    "ATLAS_JSON",
    "CHUNK_DIR",
    "SCHEMA",
    "TABLE_CSV",
    "TABLE_PARQUET",
    "AtlasFolderError",
    "AtlasStore",
    "ChunkCheck",
    "LoadedAtlas",
    "chunk_problem",
    "load_atlas",
    "read_chunks",
    "versions",
]
