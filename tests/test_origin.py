"""Websocket upgrades from other origins are refused before any message."""

from __future__ import annotations

import pytest

pytest.importorskip("viser")

import viser
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from samen_viz.app.origin import origin_allowed
from samen_viz.app.server import SamenApp


@pytest.mark.parametrize(
    ("origin", "host", "loopback", "ok"),
    [
        ("http://127.0.0.1:8080", "127.0.0.1:8080", True, True),
        ("http://localhost:8080", "localhost:8080", True, True),
        (None, "127.0.0.1:8080", True, True),  # a program, not a page
        ("http://evil.example", "127.0.0.1:8080", True, False),
        ("http://127.0.0.1:9999", "127.0.0.1:8080", True, False),  # another local page
        ("http://evil.example:8080", "evil.example:8080", True, False),  # DNS rebinding
        ("http://evil.example:8080", "evil.example:8080", False, True),  # 0.0.0.0: same origin
        ("http://10.0.0.5:8080", "10.0.0.5:8080", False, True),
        ("http://evil.example", "10.0.0.5:8080", False, False),
        ("null", "127.0.0.1:8080", True, False),  # a sandboxed or file:// page
        ("http://127.0.0.1:8080", None, True, False),
    ],
)
def test_origin_rule(origin, host, loopback, ok) -> None:
    """Same origin as the Host header, and a loopback host when bound to loopback."""
    assert origin_allowed(origin, host, loopback) is ok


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


def test_a_foreign_page_cannot_open_the_websocket(app: SamenApp) -> None:
    """`Origin: http://evil.example` gets 403 Forbidden; the app's own page connects."""
    with pytest.raises(InvalidStatus) as info:
        _connect(app, "http://evil.example")
    assert info.value.response.status_code == 403
    with _connect(app, f"http://127.0.0.1:{app.port}") as ws:
        assert ws.subprotocol == f"viser-v{viser.__version__}"
    with _connect(app, None) as ws:  # no Origin: not a browser
        assert ws.subprotocol is not None
