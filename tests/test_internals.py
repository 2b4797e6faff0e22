"""What the app changes inside viser: malformed client messages are dropped with one line."""

from __future__ import annotations

import logging

import msgspec
import pytest

pytest.importorskip("viser")

from samen_viz.app.internals import MalformedMessage, check_message
from samen_viz.app.server import SamenApp
from tests.rawclient import RawClient, wait_for, wait_for_clients

GARBAGE = {
    "not msgpack": b"\xc1\x00garbage",
    "a text frame": "hello",
    "not a mapping": msgspec.msgpack.encode([1, 2, 3]),
    "unknown type": msgspec.msgpack.encode({"type": "NoSuchMessage", "x": 1}),
    "no type": msgspec.msgpack.encode({"uuid": "a"}),
    "unknown field": msgspec.msgpack.encode({"type": "GuiUpdateMessage", "x": 1}),
    "missing field": msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": "a"}),
    "wrong types": msgspec.msgpack.encode(
        {"type": "GuiUpdateMessage", "uuid": 5, "updates": "value"}
    ),
    "wrong length": msgspec.msgpack.encode(
        {
            "type": "ViewerCameraMessage",
            "wxyz": [1.0, 0.0],
            "position": ["a", "b", "c"],
            "fov": 1.0,
            "near": 0.01,
            "far": 100.0,
            "image_height": 720,
            "image_width": 1280,
            "look_at": [0.0, 0.0, 0.0],
            "up_direction": [0.0, 0.0, 1.0],
        }
    ),
    "too deep": b"\x91" * 100_000,
}


def test_check_message_names_what_is_wrong() -> None:
    """Each kind of garbage is refused with its reason; a real message passes."""
    from viser import _messages as vm

    reasons = {}
    for kind, raw in GARBAGE.items():
        if kind == "too deep":
            continue  # msgspec's own RecursionError: the consumer catches it
        with pytest.raises(MalformedMessage) as info:
            check_message(raw, vm.Message)
        reasons[kind] = str(info.value)
    assert "not msgpack" in reasons["not msgpack"]
    assert "str frame" in reasons["a text frame"]
    assert "'NoSuchMessage'" in reasons["unknown type"]
    assert "no field 'x'" in reasons["unknown field"]
    assert "lacks 'updates'" in reasons["missing field"]
    assert reasons["wrong types"].startswith("GuiUpdateMessage.uuid")
    good = vm.GuiUpdateMessage("a-uuid", {"value": 1.5}).as_serializable_dict()
    good["type"] = "GuiUpdateMessage"
    check_message(msgspec.msgpack.encode(good), vm.Message)


@pytest.fixture(scope="module")
def app():
    a = SamenApp(port=0, animate=False)
    yield a
    a.stop()


def test_garbage_is_ignored_with_one_line_and_the_connection_goes_on(app, caplog) -> None:
    """Malformed messages over a websocket: one warning line each, no traceback; the same
    client is still served (its next camera is seen), and a new client connects."""
    caplog.set_level(logging.INFO)
    client = RawClient(app.port)
    try:
        wait_for_clients(app.server, 1)
        (handle,) = app.server.get_clients().values()
        for raw in GARBAGE.values():
            client.ws.send(raw)
        # messages of one connection are handled in order: once this camera is seen, every
        # piece of garbage before it has been read
        client.camera((1.0, 2.0, -0.5), (5.0, 6.0, -1.0))
        assert wait_for(lambda: tuple(handle.camera.position) == (1.0, 2.0, -0.5), 10)
        warned = [
            r
            for r in caplog.records
            if r.name == "samen_viz.app.internals" and r.levelno == logging.WARNING
        ]
        assert len(warned) == len(GARBAGE), [r.getMessage() for r in warned]
        for r in warned:
            message = r.getMessage()
            assert message.startswith(
                f"ignored a malformed message from client {handle.client_id}: "
            )
            assert "\n" not in message and len(message) < 250
        assert not [r for r in caplog.records if r.exc_info or r.levelno >= logging.ERROR]
        second = RawClient(app.port)
        try:
            wait_for_clients(app.server, 2)
        finally:
            second.close()
    finally:
        client.close()
