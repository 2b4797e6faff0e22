"""Refuse websocket upgrades from web pages of other origins.

A page on any web site can open a websocket to ``ws://127.0.0.1:8080``: browsers do not apply
the same-origin policy to websockets, they only send an ``Origin`` header. viser 1.1.1 has no
option to check it, so the app wraps the one call viser makes to start its websocket server
(``websockets.asyncio.server.serve``) while the viser server is being constructed, and adds a
``process_request`` hook in front of viser's own: an upgrade whose ``Origin`` is not the page
the app itself serves is answered ``403 Forbidden`` before any message is exchanged.

* Same origin: the ``Origin`` must name the host and port of the request's ``Host`` header.
* No DNS rebinding: when the app is bound to loopback, that host must be a loopback name
  (127.0.0.1, localhost, ::1), so a foreign name resolving to 127.0.0.1 is refused too.
* No ``Origin`` at all: a program, not a web page (browsers always send one); allowed — a
  local program can do whatever the user can anyway.
"""

from __future__ import annotations

import contextlib
import http
import logging
from collections.abc import Callable, Iterator
from typing import Any
from urllib.parse import urlsplit

import websockets.asyncio.server as ws_server

log = logging.getLogger(__name__)

LOOPBACK_NAMES = frozenset({"127.0.0.1", "localhost", "::1"})
"""Host names a loopback-bound app accepts in ``Host`` and ``Origin``."""


def is_loopback(host: str) -> bool:
    """Whether a bind address is loopback only."""
    return host in LOOPBACK_NAMES or host.startswith("127.")


def _split_host(netloc: str) -> tuple[str, str]:
    parts = urlsplit(f"//{netloc}")
    return (parts.hostname or "").lower(), str(parts.port or "")


def origin_allowed(origin: str | None, host_header: str | None, loopback_only: bool) -> bool:
    """Whether a websocket upgrade with these headers comes from the app's own page."""
    if origin is None:
        return True
    if not host_header:
        return False
    o = urlsplit(origin)
    if o.scheme not in ("http", "https") or not o.hostname:
        return False
    host, port = _split_host(host_header)
    if (o.hostname.lower(), str(o.port or "")) != (host, port):
        return False
    return not loopback_only or host in LOOPBACK_NAMES


class _QuietHandshakes(logging.Filter):
    """Drop websockets' report of connections that closed before sending a request: browsers
    open such speculative connections, and the report is a 30-line traceback on stderr."""

    def filter(self, record: logging.LogRecord) -> bool:
        return record.getMessage() not in ("opening handshake failed", "connection rejected")


def quiet_handshake_logs() -> None:
    """Install the filter on websockets' server logger (once)."""
    logger = logging.getLogger("websockets.server")
    if not any(isinstance(f, _QuietHandshakes) for f in logger.filters):
        logger.addFilter(_QuietHandshakes())


@contextlib.contextmanager
def origin_check(bind_host: str) -> Iterator[dict[str, bool]]:
    """While active, websocket servers started in this process refuse foreign origins.

    Yields a dict whose ``"installed"`` turns True once a server was started with the check,
    so the caller can tell whether viser still starts its server the way this expects.
    """
    quiet_handshake_logs()
    original = ws_server.serve
    state = {"installed": False}
    loopback_only = is_loopback(bind_host)

    def serve(*args: Any, process_request: Callable | None = None, **kwargs: Any) -> Any:
        def guard(connection: Any, request: Any) -> Any:
            headers = request.headers
            if headers.get("Upgrade", "").lower() == "websocket" and not origin_allowed(
                headers.get("Origin"), headers.get("Host"), loopback_only
            ):
                log.warning("refused a websocket from origin %r", headers.get("Origin"))
                return connection.respond(
                    http.HTTPStatus.FORBIDDEN, "samen_viz accepts its own page only\n"
                )
            return process_request(connection, request) if process_request else None

        state["installed"] = True
        return original(*args, process_request=guard, **kwargs)

    ws_server.serve = serve  # type: ignore[assignment]
    try:
        yield state
    finally:
        ws_server.serve = original  # type: ignore[assignment]


__all__ = ["LOOPBACK_NAMES", "is_loopback", "origin_allowed", "origin_check"]
