"""Where the app may listen: an address checked before viser is asked to bind it."""

from __future__ import annotations

import errno
import socket

from samen_viz.errors import InvalidParameterError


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


__all__ = ["check_listen"]
