"""The viser app: the only package that imports viser (imported on demand)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from samen_viz.study.case import Case


def serve(
    host: str = "127.0.0.1",
    port: int = 8080,
    atlas: Path | None = None,
    case: Case | None = None,
) -> None:
    """Run the app at http://host:port until interrupted (``atlas``: a folder to show;
    ``case``: the case it starts on, the paper preset by default)."""
    from samen_viz.app.serving import serve as _serve

    _serve(host=host, port=port, atlas=atlas, case=case)


__all__ = ["serve"]
