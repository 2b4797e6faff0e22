"""The one table model: columns and rows of cells (a value in SI units and its text at the
precision that means something), laid out per medium by :class:`Table`'s methods (text,
HTML, Markdown, CSV records); :meth:`Table.select` narrows it."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Cell:
    """One value of a table: the number (SI) or text, and how it reads."""

    value: Any
    """The value in SI units (None where there is none), as the JSON and CSV carry it."""
    text: str
    """How a person reads it."""
    short: str = ""
    """How it reads in a narrow table (``text`` if empty)."""


@dataclass(frozen=True)
class Column:
    """One column: its key (the JSON and CSV name) and its header for people, with unit."""

    key: str
    """Machine name (``robot_time_s``)."""
    header: str
    """Header for people (``robot time [s]``)."""
    numeric: bool = True
    """Right-aligned number (else left-aligned text)."""
    short: str = ""
    """Header in a narrow table (``header`` if empty)."""


@dataclass(frozen=True)
class Table:
    """A table to lay out: columns and rows of cells, with its title and notes."""

    title: str
    """One line saying what it is."""
    columns: tuple[Column, ...]
    """The columns, in order."""
    rows: tuple[dict[str, Cell], ...]
    """One cell per column key."""
    notes: tuple[str, ...] = ()
    """Sentences that explain the table (definitions, tolerances)."""

    def select(self, *keys: str) -> Table:
        """The same table with only some columns (a narrow medium)."""
        return Table(
            self.title, tuple(c for c in self.columns if c.key in keys), self.rows, self.notes
        )

    def records(self) -> list[dict[str, Any]]:
        """The rows as values by key (for CSV)."""
        return [{c.key: row[c.key].value for c in self.columns} for row in self.rows]

    def text(self, gap: int = 2) -> str:
        """A fixed-width text table (headers, then rows; numbers right-aligned). A row's last
        non-empty cell may run on past its column (a path's reason for not being tracked):
        it sets no column's width."""
        keys = [c.key for c in self.columns]

        def runs_on(row: dict[str, Cell], i: int) -> bool:
            return all(not row[k].text for k in keys[i + 1 :]) and i < len(keys) - 1

        widths = [
            max([len(c.header)] + [len(r[c.key].text) for r in self.rows if not runs_on(r, i)])
            for i, c in enumerate(self.columns)
        ]
        sep = " " * gap

        def line(cells: list[str]) -> str:
            parts = [
                cell.rjust(w) if col.numeric else cell.ljust(w)
                for cell, w, col in zip(cells, widths, self.columns, strict=True)
            ]
            return sep.join(parts).rstrip()

        out = [line([c.header for c in self.columns])]
        out += [line([r[c.key].text for c in self.columns]) for r in self.rows]
        return "\n".join(out)

    def html(self, narrow: bool = False) -> str:
        """An HTML table: units in the headers, numbers right-aligned in their own padded
        columns, nothing wrapped (``data-key`` names each cell's column); ``narrow``: the
        short headers and texts and tighter rows (a side panel, where both tables must show
        whole)."""
        pad = f"padding:{0.02 if narrow else 0.15}em 0.45em;white-space:nowrap"

        def cell(tag: str, col: Column, text: str) -> str:
            style = f"{pad};text-align:{'right' if col.numeric else 'left'}"
            return f'<{tag} data-key="{col.key}" style="{style}">{_escape(text)}</{tag}>'

        def header(c: Column) -> str:
            return (narrow and c.short) or c.header

        def text(c: Cell) -> str:
            return (narrow and c.short) or c.text

        head = "".join(cell("th", c, header(c)) for c in self.columns)
        body = "".join(
            "<tr>" + "".join(cell("td", c, text(r[c.key])) for c in self.columns) + "</tr>"
            for r in self.rows
        )
        return (
            '<table style="border-collapse:collapse;font-size:0.82em;width:100%">'
            f'<thead style="border-bottom:1px solid #ccc"><tr>{head}</tr></thead>'
            f"<tbody>{body}</tbody></table>"
        )

    def markdown(self) -> str:
        """A Markdown table (headers and rows)."""
        head = "| " + " | ".join(c.header for c in self.columns) + " |"
        rule = "|" + "|".join("--:" if c.numeric else ":--" for c in self.columns) + "|"
        body = ["| " + " | ".join(r[c.key].text for c in self.columns) + " |" for r in self.rows]
        return "\n".join([head, rule, *body])


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def number(value: float | None, digits: int, scale: float = 1.0, style: str = "f") -> Cell:
    """A number shown with ``digits`` decimals (``style`` "f") or significant digits ("e"),
    after multiplying by ``scale`` (1e3 for mm); "—" where there is none."""
    if value is None or not math.isfinite(value):
        return Cell(None if value is None else float(value), "—")
    return Cell(float(value), f"{value * scale:.{digits}{style}}")


def word(text: str, value: Any = None, short: str = "") -> Cell:
    """A text cell (its value: ``value``, or the text itself; ``short``: its narrow form)."""
    return Cell(text if value is None else value, text, short)


__all__ = ["Cell", "Column", "Table", "number", "word"]
