"""Requests for other hosts, and websocket upgrades from other origins, are refused before any
message."""

from __future__ import annotations

import http.client
import logging
import socket

import pytest

pytest.importorskip("viser")

import viser
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from samen_viz.app.origin import FOREIGN_HOST, REPEATED, host_allowed, origin_allowed
from samen_viz.app.server import SamenApp

P = 8080


@pytest.mark.parametrize(
    ("origin", "host", "bind", "ok"),
    [
        ("http://127.0.0.1:8080", "127.0.0.1:8080", "127.0.0.1", True),
        ("http://localhost:8080", "localhost:8080", "127.0.0.1", True),
        ("http://localhost:8080", "127.0.0.1:8080", "127.0.0.1", True),  # both this machine
        ("http://[::1]:8080", "[::1]:8080", "::1", True),
        ("http://127.0.0.2:8080", "127.0.0.2:8080", "127.0.0.2", True),  # the bound address
        (None, "127.0.0.1:8080", "127.0.0.1", True),  # a program, not a page
        ("https://127.0.0.1:8080", "127.0.0.1:8080", "127.0.0.1", False),  # not our scheme
        ("ws://127.0.0.1:8080", "127.0.0.1:8080", "127.0.0.1", False),
        ("http://127.0.0.1", "127.0.0.1:8080", "127.0.0.1", False),  # port 80
        ("http://evil.example", "127.0.0.1:8080", "127.0.0.1", False),
        ("http://127.0.0.1:9999", "127.0.0.1:8080", "127.0.0.1", False),  # another local page
        ("http://127.0.0.1:abc", "127.0.0.1:8080", "127.0.0.1", False),  # malformed
        ("http://evil.example:8080", "evil.example:8080", "127.0.0.1", False),  # DNS rebinding
        ("http://evil.example:8080", "evil.example:8080", "0.0.0.0", True),  # same origin
        ("https://evil.example:8080", "evil.example:8080", "0.0.0.0", False),
        ("http://10.0.0.5:8080", "10.0.0.5:8080", "0.0.0.0", True),
        ("http://10.0.0.5:9999", "10.0.0.5:9999", "0.0.0.0", False),  # not our port
        ("http://evil.example", "10.0.0.5:8080", "0.0.0.0", False),
        ("null", "127.0.0.1:8080", "127.0.0.1", False),  # a sandboxed or file:// page
        ("http://127.0.0.1:8080", None, "0.0.0.0", False),
    ],
)
def test_origin_rule(origin, host, bind, ok) -> None:
    """An upgrade's Origin is http, on the server's port, at a host the server is."""
    assert origin_allowed(origin, host, bind, P) is ok


@pytest.mark.parametrize(
    ("host", "bind", "ok"),
    [
        ("127.0.0.1:8080", "127.0.0.1", True),
        ("localhost:8080", "127.0.0.1", True),
        ("LOCALHOST:8080", "127.0.0.1", True),
        ("[::1]:8080", "127.0.0.1", True),
        ("evil.example:8080", "127.0.0.1", False),  # DNS rebinding
        ("127.0.0.1:9999", "127.0.0.1", False),
        ("127.0.0.1", "127.0.0.1", False),  # port 80
        ("evil.example:abc", "127.0.0.1", False),
        ("[::1", "127.0.0.1", False),
        ("a@127.0.0.1:8080", "127.0.0.1", False),
        ("", "127.0.0.1", False),
        (None, "127.0.0.1", False),
        ("evil.example:8080", "0.0.0.0", True),  # any name may reach a public server
        ("evil.example:abc", "0.0.0.0", False),
    ],
)
def test_host_rule(host, bind, ok) -> None:
    """A loopback server answers only for loopback names and its port."""
    assert host_allowed(host, bind, P) is ok


@pytest.fixture(scope="module")
def app():
    a = SamenApp(port=0, animate=False)
    yield a
    a.stop()


def _connect(app: SamenApp, origin: str | None):
    return connect(
        f"ws://127.0.0.1:{app.port}",
        origin=origin,
        subprotocols=[f"viser-v{viser.__version__}"],
        open_timeout=10,
    )


def _refused(app: SamenApp, origin: str) -> int:
    with pytest.raises(InvalidStatus) as info:
        _connect(app, origin)
    return info.value.response.status_code


def test_a_foreign_page_cannot_open_the_websocket(app: SamenApp) -> None:
    """Another scheme, port or host gets 403 Forbidden; the app's own page connects."""
    assert _refused(app, "http://evil.example") == 403
    assert _refused(app, f"https://127.0.0.1:{app.port}") == 403
    assert _refused(app, f"http://127.0.0.1:{app.port + 1}") == 403
    with _connect(app, f"http://127.0.0.1:{app.port}") as ws:
        assert ws.subprotocol == f"viser-v{viser.__version__}"
    with _connect(app, None) as ws:  # no Origin: not a browser
        assert ws.subprotocol is not None


def _get(app: SamenApp, host: str) -> tuple[int, bytes]:
    conn = http.client.HTTPConnection("127.0.0.1", app.port, timeout=10)
    try:
        conn.putrequest("GET", "/", skip_host=True)
        conn.putheader("Host", host)
        conn.endheaders()
        response = conn.getresponse()
        return response.status, response.read()
    finally:
        conn.close()


def _upgrade(app: SamenApp, host: str) -> bytes:
    """A websocket upgrade with this Host and no Origin (a program), answered how."""
    with socket.create_connection(("127.0.0.1", app.port), timeout=10) as s:
        s.sendall(
            (
                f"GET / HTTP/1.1\r\nHost: {host}\r\nUpgrade: websocket\r\n"
                "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                f"Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: viser-v{viser.__version__}"
                "\r\n\r\n"
            ).encode()
        )
        answer = b""
        while b"\r\n\r\n" not in answer:
            chunk = s.recv(4096)
            if not chunk:
                break
            answer += chunk
        return answer


@pytest.mark.parametrize("host", ["evil.example:{port}", "evil.example:abc", "[::1", "x@y"])
def test_a_request_for_another_host_is_forbidden(app: SamenApp, caplog, host: str) -> None:
    """DNS rebinding: a page or websocket asked for by another name gets a clean 403 with a
    one-line body (not a 500), and the log has no traceback."""
    host = host.format(port=app.port)
    caplog.set_level(logging.INFO)
    status, body = _get(app, host)
    assert (status, body.decode()) == (403, FOREIGN_HOST)
    answer = _upgrade(app, host)
    assert answer.startswith(b"HTTP/1.1 403 "), answer[:80]
    assert not [r for r in caplog.records if r.exc_info or r.levelno >= logging.ERROR]
    # the app's own name still works
    assert _get(app, f"127.0.0.1:{app.port}")[0] == 200
    assert _upgrade(app, f"localhost:{app.port}").startswith(b"HTTP/1.1 101 ")


@pytest.mark.parametrize("repeated", ["Host: evil.example:1", "Origin: http://evil.example"])
def test_a_repeated_host_or_origin_is_a_clean_400(app: SamenApp, caplog, repeated) -> None:
    """Two Host (or Origin) headers: which one would count is ambiguous; a 400 with one line,
    not the 500 a repeated header used to raise."""
    caplog.set_level(logging.INFO)
    with socket.create_connection(("127.0.0.1", app.port), timeout=10) as s:
        s.sendall(
            (
                f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{app.port}\r\n"
                f"Origin: http://127.0.0.1:{app.port}\r\n{repeated}\r\n\r\n"
            ).encode()
        )
        answer = b""
        while chunk := s.recv(4096):  # until the server closes
            answer += chunk
    assert answer.startswith(b"HTTP/1.1 400 ") and answer.endswith(REPEATED.encode())
    assert not [r for r in caplog.records if r.exc_info or r.levelno >= logging.ERROR]
