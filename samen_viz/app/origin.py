"""Refuse requests for other hosts, and websocket upgrades from web pages of other origins.

A page on any web site can open a websocket to ``ws://127.0.0.1:8080``: browsers do not apply
the same-origin policy to websockets, they only send an ``Origin`` header. viser 1.1.1 has no
option to check it, so the app puts a ``process_request`` hook in front of viser's own while
the viser server is being constructed (``app/internals.py``, :func:`wrap_serve`); every HTTP
request and websocket upgrade goes through it before viser sees it:

* No DNS rebinding: a loopback-bound app answers only requests whose ``Host`` names a loopback
  name (127.0.0.1, localhost, ::1, or the bound address) and its own port; any other ``Host``
  (``evil.example:8080``, a foreign name that resolves to 127.0.0.1; a malformed one) gets
  ``403 Forbidden`` with a one-line body, page and websocket alike. An app bound to another
  interface cannot know every name it is reached by: it checks only that ``Host`` is
  well formed and names its port.
* Same origin: an upgrade's ``Origin`` must be ``http`` (the app serves no https), name the
  server's own port, and a host the app is: a loopback name for a loopback-bound app, else the
  host of the request's ``Host`` header.
* No ``Origin`` at all: a program, not a web page (browsers always send one); allowed — a
  local program can do whatever the user can anyway.

The server's own port is the port the request arrived on (so ``port=0`` works).
"""

from __future__ import annotations

import contextlib
import http
import logging
from collections.abc import Callable, Iterator
from typing import Any
from urllib.parse import urlsplit

from samen_viz.app.internals import guard_client_messages, wrap_serve

log = logging.getLogger(__name__)

LOOPBACK_NAMES = frozenset({"127.0.0.1", "localhost", "::1"})
"""Host names a loopback-bound app accepts in ``Host`` and ``Origin``."""

HTTP_PORT = 80
"""The port a ``Host`` or ``http`` origin without one means."""

FOREIGN_HOST = "samen_viz answers requests for its own address only\n"
FOREIGN_ORIGIN = "samen_viz accepts its own page only\n"
"""Bodies of the 403 answers."""

REPEATED = "samen_viz takes one Host, Origin and Upgrade header at most\n"
"""Body of the 400 answer to a request that repeats one of them."""

CHECKED_HEADERS = ("Host", "Origin", "Upgrade")
"""The headers the check reads (viser reads Upgrade too): each at most once."""

LOGGED_CHARS = 80
"""Most characters of a refused header value quoted in the log."""


def is_loopback(host: str) -> bool:
    """Whether a bind address is loopback only."""
    return host in LOOPBACK_NAMES or host.startswith("127.")


def _names(bind_host: str) -> frozenset[str]:
    return LOOPBACK_NAMES | {bind_host.lower()}


def split_host(netloc: str | None) -> tuple[str, int] | None:
    """``(host, port)`` of a ``Host`` header (lower case; port 80 if none); None if malformed."""
    if not netloc or any(c in netloc for c in "/?#@ \t"):
        return None
    try:
        parts = urlsplit(f"//{netloc}")
        port = parts.port
    except ValueError:  # a port that is not a number, an unclosed [ ...
        return None
    if not parts.hostname:
        return None
    return parts.hostname.lower(), HTTP_PORT if port is None else port


def host_allowed(host_header: str | None, bind_host: str, port: int) -> bool:
    """Whether a request's ``Host`` header names this server.

    Args:
        host_header: the request's ``Host`` (None if it had none).
        bind_host: the address the server is bound to.
        port: the server's own TCP port.
    """
    host = split_host(host_header)
    if host is None or host[1] != port:
        return False
    return not is_loopback(bind_host) or host[0] in _names(bind_host)


def origin_allowed(origin: str | None, host_header: str | None, bind_host: str, port: int) -> bool:
    """Whether a websocket upgrade with these headers comes from the app's own page.

    Args:
        origin: the upgrade's ``Origin`` (None if it had none: not a browser).
        host_header: its ``Host``.
        bind_host: the address the server is bound to.
        port: the server's own TCP port.
    """
    if origin is None:
        return True
    o = urlsplit(origin)
    if o.scheme != "http" or o.path or o.query or o.username is not None:
        return False
    own = split_host(o.netloc)
    if own is None or own[1] != port:
        return False
    if is_loopback(bind_host):
        return own[0] in _names(bind_host)
    return own == split_host(host_header)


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


def _refuse(connection: Any, body: str, status: http.HTTPStatus = http.HTTPStatus.FORBIDDEN) -> Any:
    response = connection.respond(status, body)
    response.headers["Connection"] = "close"
    return response


def _quoted(value: str | None) -> str:
    return repr(
        value if value is None or len(value) <= LOGGED_CHARS else value[:LOGGED_CHARS] + "…"
    )


def _local_port(connection: Any) -> int | None:
    with contextlib.suppress(AttributeError, IndexError, OSError, TypeError):
        return int(connection.local_address[1])
    return None


@contextlib.contextmanager
def origin_check(bind_host: str) -> Iterator[dict[str, bool]]:
    """While active, servers started in this process refuse foreign hosts and origins.

    Also makes viser drop malformed client messages with one warning line
    (:func:`~samen_viz.app.internals.guard_client_messages`).

    Yields:
        A dict whose ``"installed"`` turns True once a server was started with the check, so
        the caller can tell whether viser still starts its server the way this expects;
        ``"messages"`` says whether malformed messages are guarded.
    """
    quiet_handshake_logs()

    def make_guard(process_request: Callable | None) -> Callable:
        def guard(connection: Any, request: Any) -> Any:
            headers = request.headers
            # (Headers.get raises on a repeated header: the 500 a fuzzer found)
            if any(len(headers.get_all(name)) > 1 for name in CHECKED_HEADERS):
                log.warning("refused a request that repeats its Host, Origin or Upgrade header")
                return _refuse(connection, REPEATED, http.HTTPStatus.BAD_REQUEST)
            host, origin = headers.get("Host"), headers.get("Origin")
            port = _local_port(connection)
            if port is None or not host_allowed(host, bind_host, port):
                log.warning("refused a request for host %s", _quoted(host))
                return _refuse(connection, FOREIGN_HOST)
            if headers.get("Upgrade", "").lower() == "websocket" and not origin_allowed(
                origin, host, bind_host, port
            ):
                log.warning("refused a websocket from origin %s", _quoted(origin))
                return _refuse(connection, FOREIGN_ORIGIN)
            return process_request(connection, request) if process_request else None

        return guard

    messages = guard_client_messages()
    if not messages:
        log.warning("viser reads client messages another way: malformed ones are not dropped")
    with wrap_serve(make_guard) as state:
        state["messages"] = messages
        yield state


__all__ = [
    "LOOPBACK_NAMES",
    "host_allowed",
    "is_loopback",
    "origin_allowed",
    "origin_check",
    "split_host",
]
