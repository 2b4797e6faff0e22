"""The viser app: the only package that imports viser (imported on demand)."""

from __future__ import annotations

from pathlib import Path


def serve(host: str = "127.0.0.1", port: int = 8080, atlas: Path | None = None) -> None:
    """Run the app at http://host:port until interrupted (``atlas``: a folder to show)."""
    from samen_viz.app.server import serve as _serve

    _serve(host=host, port=port, atlas=atlas)


__all__ = ["serve"]
