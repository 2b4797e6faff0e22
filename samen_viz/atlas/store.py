"""An atlas on disk: one Parquet file per finished chunk, then the whole table and its record.

Layout of an atlas folder::

    atlas.json          the inputs, their fingerprint, the versions, the columns with units,
                        the state ("running" or "complete") and, once complete, the summary
    chunks/chunk-000000.parquet …   one per finished task, written atomically
    atlas.parquet       every row, in point order (once complete)
    atlas.csv           the same rows as CSV

Every file is written under a fresh temporary name made exclusively and then renamed, so a
run that is stopped leaves only whole chunks (and nothing planted under a name we use is
written through); ``--resume`` recomputes the chunks that have no file and nothing else.
"""

from __future__ import annotations

import json
import platform
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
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


class AtlasFolderError(InvalidParameterError):
    """The output folder cannot take this atlas (not empty, another atlas, unreadable)."""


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

    def done_chunks(self) -> set[int]:
        """Chunks whose file holds exactly their points (a damaged file is recomputed)."""
        done = set()
        for k in range(self.spec.n_chunks):
            path = self.chunk_path(k)
            if not path.exists():
                continue
            try:
                index = pq.read_table(path, columns=["index"]).column("index").to_pylist()
            except (OSError, pa.ArrowException):
                continue
            if index == list(self.spec.chunk_indices(k)):
                done.add(k)
        return done

    def write_chunk(self, k: int, rows: Sequence[dict[str, Any]]) -> None:
        """Write one finished chunk atomically."""
        table = pa.Table.from_pylist(list(rows), schema=SCHEMA)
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
    "LoadedAtlas",
    "load_atlas",
    "read_chunks",
    "versions",
]
