"""A served app's lifecycle: started for people, warned about beyond loopback, stopped on
Ctrl-C or a terminate."""

from __future__ import annotations

import contextlib
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from samen_viz.app.listen import start_server
from samen_viz.app.origin import is_loopback

if TYPE_CHECKING:
    from samen_viz.app.server import SamenApp
    from samen_viz.study.case import Case


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def serve(
    host: str = "127.0.0.1",
    port: int = 8080,
    on_ready: Callable[[SamenApp], None] | None = None,
    atlas: Path | None = None,
    case: Case | None = None,
) -> None:
    """Run the app until interrupted (Ctrl-C); ``atlas``: a folder to show in the Atlas tab;
    ``case``: the case it starts on (default: the paper preset, default gains)."""
    # listening first: a browser's page loads while the planning modules do (a second of a
    # launch on two cores); the app builds its rooms on this server
    listening = start_server(host, port)
    try:
        from samen_viz.app.server import SamenApp

        app = SamenApp(
            host=host, port=port, case=case, compile_nlp=True, atlas=atlas, listening=listening
        )
    except BaseException:
        listening.server.stop()
        raise
    if not is_loopback(host):
        print(
            f"warning: serving on {host}, not only this machine: there is no authentication, "
            "so anyone who can reach this port can move the robot's plan and write exports "
            "on this machine",
            file=sys.stderr,
            flush=True,
        )
    print(f"samen_viz is running at {app.url} (Ctrl-C to stop)", flush=True)
    if on_ready is not None:
        on_ready(app)
    with contextlib.suppress(ValueError):  # a terminate ends it like Ctrl-C (main thread only)
        signal.signal(signal.SIGTERM, _interrupt)
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        app.stop()


__all__ = ["serve"]
