"""What a report writes with: matplotlib (loaded on demand, headless), figures as PNG and SVG,
tables as CSV and Markdown — every file replaced whole (``samen_viz.files``)."""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

from samen_viz.errors import SamenVizError
from samen_viz.files import replace_text, replace_with
from samen_viz.present import Table


class ReportError(SamenVizError):
    """The report cannot be made (matplotlib missing, or the output folder unusable)."""


def pyplot():
    """matplotlib.pyplot on the Agg backend (no display)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ReportError('the report needs matplotlib: pip install -e ".[report]"') from exc
    return plt


def _csv_cell(v: Any) -> Any:
    return "" if v is None else (repr(v) if isinstance(v, float) else v)


def write_table(folder: Path, stem: str, table: Table) -> list[Path]:
    """``<stem>.csv`` (every value at full precision, SI, machine keys) and ``<stem>.md``
    (the same rows as the command line prints them)."""
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=[c.key for c in table.columns])
    w.writeheader()
    for row in table.records():
        w.writerow({k: _csv_cell(v) for k, v in row.items()})
    notes = "".join(f"\n{note}\n" for note in table.notes)
    return [
        replace_text(folder / f"{stem}.csv", buf.getvalue()),
        replace_text(folder / f"{stem}.md", f"# {table.title}\n\n{table.markdown()}\n{notes}"),
    ]


def save(fig, folder: Path, stem: str) -> list[Path]:
    """``<stem>.png`` and ``<stem>.svg`` of a figure."""
    return [
        replace_with(
            folder / f"{stem}.{ext}",
            lambda fh, ext=ext: fig.savefig(fh, format=ext, dpi=150, bbox_inches="tight"),
        )
        for ext in ("png", "svg")
    ]


__all__ = ["ReportError", "pyplot", "save", "write_table"]
