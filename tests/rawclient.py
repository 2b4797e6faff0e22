"""A viser client without a browser: the websocket protocol spoken directly (tests only)."""

from __future__ import annotations

import threading
import time

import msgspec
import viser
from viser import _messages as vm
from websockets.sync.client import connect

FIRST_POSITION = (5.0, -5.0, 2.0)
FIRST_LOOK_AT = (5.0, 6.0, -1.0)
"""The camera a raw client connects with [m]."""


class RawClient:
    """Connects like a browser page (same origin), announces a camera, sends GUI values."""

    def __init__(self, port: int) -> None:
        self.ws = connect(
            f"ws://127.0.0.1:{port}",
            origin=f"http://127.0.0.1:{port}",
            subprotocols=[f"viser-v{viser.__version__}"],
            max_size=None,
            open_timeout=10,
        )
        self._reader = threading.Thread(target=self._drain, daemon=True)
        self._reader.start()
        # viser counts a client as connected once it has sent its camera
        self.camera(FIRST_POSITION, FIRST_LOOK_AT)

    def camera(self, position, look_at, width: int = 1280, height: int = 720) -> None:
        """Report a camera pose, as a browser does when its view changes."""
        self._send(
            vm.ViewerCameraMessage(
                wxyz=(1.0, 0.0, 0.0, 0.0),
                position=tuple(float(v) for v in position),
                fov=1.0,
                near=0.01,
                far=100.0,
                image_height=height,
                image_width=width,
                look_at=tuple(float(v) for v in look_at),
                up_direction=(0.0, 0.0, 1.0),
            )
        )

    def _drain(self) -> None:  # read and drop what the server sends, so it never blocks
        try:
            while True:
                self.ws.recv()
        except Exception:
            return

    def _send(self, message: vm.Message) -> None:
        data = message.as_serializable_dict()
        data["type"] = type(message).__name__
        self.ws.send(msgspec.msgpack.encode(data))

    def set(self, handle, value) -> None:
        """Send a new value for a GUI input, as the browser does when a user changes it."""
        self._send(vm.GuiUpdateMessage(handle._impl.uuid, {"value": value}))

    def close(self) -> None:
        self.ws.close()


def wait_for(predicate, timeout: float) -> bool:
    """Poll ``predicate`` until true (True) or ``timeout`` seconds pass (False)."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True


def wait_for_clients(server, n: int, timeout: float = 10.0) -> None:
    """Until ``n`` clients are connected."""
    if not wait_for(lambda: len(server.get_clients()) >= n, timeout):
        raise TimeoutError(f"{len(server.get_clients())} of {n} clients connected")
