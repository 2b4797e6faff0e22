"""Where the app may listen: an address checked before viser is asked to bind it, and
viser's server started there with the origin check — before the planning modules load, so
that a browser's page can load while they do."""

from __future__ import annotations

import contextlib
import errno
import io
import socket
from dataclasses import dataclass
from typing import TYPE_CHECKING

from samen_viz.errors import InvalidParameterError

if TYPE_CHECKING:
    import viser


def check_listen(host: str, port: int) -> None:
    """Refuse, before viser tries, an address this machine cannot listen on.

    Raises:
        InvalidParameterError: for a host that is not an address of this machine, or a port
            in use — naming them (viser itself would wait forever on the first and silently
            take the next port on the second).
    """
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        raise InvalidParameterError(f"cannot serve on host {host!r}: {exc}") from None
    family, kind, proto, _, address = infos[0]
    with socket.socket(family, kind, proto) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server will
        try:
            probe.bind(address)
        except OSError as exc:
            what = "is in use: choose another with --port" if exc.errno == errno.EADDRINUSE else ""
            raise InvalidParameterError(
                f"cannot serve on {host}:{port}: {what or exc.strerror or exc}"
            ) from None


@dataclass(frozen=True)
class Listening:
    """viser's server, listening, and whether its origin check is installed."""

    server: viser.ViserServer
    origin_checked: bool
    """Whether websocket upgrades from foreign origins are refused (see app.origin)."""


def start_server(host: str, port: int) -> Listening:
    """viser's server on ``host``:``port`` (checked first: :func:`check_listen`), with the
    origin check installed (:func:`~samen_viz.app.origin.origin_check`).

    Raises:
        InvalidParameterError: for an address this machine cannot listen on.
    """
    import viser

    from samen_viz.app.origin import origin_check

    check_listen(host, port)  # viser would hang on an address it cannot bind
    with contextlib.redirect_stdout(io.StringIO()), origin_check(host) as check:
        # (viser prints a banner even with verbose=False)
        server = viser.ViserServer(host=host, port=port, verbose=False)
    return Listening(server, check["installed"])


__all__ = ["Listening", "check_listen", "start_server"]
