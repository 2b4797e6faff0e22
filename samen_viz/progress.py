"""A small progress bar for long command-line work, on stderr."""

from __future__ import annotations

import sys
import time
from types import TracebackType
from typing import TextIO


class Progress:
    """``with Progress(total, "label") as bar: … bar.advance()`` — a bar on a terminal, one
    line per step elsewhere (logs stay readable)."""

    def __init__(self, total: int, label: str, stream: TextIO | None = None) -> None:
        self.total = max(int(total), 1)
        self.label = label
        self.done = 0
        self.stream = stream if stream is not None else sys.stderr
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._t0 = time.perf_counter()

    def __enter__(self) -> Progress:
        self._draw("")
        return self

    def advance(self, what: str = "") -> None:
        """Count one step done; ``what`` says which."""
        self.done = min(self.done + 1, self.total)
        self._draw(what)

    def _draw(self, what: str) -> None:
        frac = self.done / self.total
        if self._tty:
            bar = "#" * int(30 * frac) + "." * (30 - int(30 * frac))
            self.stream.write(f"\r{self.label} [{bar}] {self.done}/{self.total} {what[:40]:<40}")
        elif what and (self.done == self.total or self.done % max(self.total // 10, 1) == 0):
            elapsed = time.perf_counter() - self._t0
            self.stream.write(f"{self.label}: {self.done}/{self.total} {what} ({elapsed:.1f} s)\n")
        self.stream.flush()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if self._tty:
            self.stream.write("\n")
            self.stream.flush()
