"""A viser client without a browser: viser's websocket protocol spoken directly, for the
bench's scripted drag (and the tests' raw clients). It connects as a page of the same origin
does, reads and drops whatever the server sends (so that the server never waits on it), and
sends viser's own client messages."""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import Any

FIRST_POSITION = (5.0, -5.0, 2.0)
FIRST_LOOK_AT = (5.0, 6.0, -1.0)
"""The camera a raw page reports by default [m]."""


class RawPage:
    """One connection to the app's server on 127.0.0.1:``port``."""

    def __init__(self, port: int, open_timeout: float = 30.0) -> None:
        import viser
        from websockets.sync.client import connect

        self.ws = connect(
            f"ws://127.0.0.1:{port}",
            origin=f"http://127.0.0.1:{port}",
            subprotocols=[f"viser-v{viser.__version__}"],
            max_size=None,
            open_timeout=open_timeout,
        )
        threading.Thread(target=self._drain, daemon=True).start()

    def _drain(self) -> None:
        try:
            while True:
                self.ws.recv()
        except Exception:  # the connection closed: nothing more to read
            return

    def send(self, message: Any) -> None:
        """Send one of viser's client messages (``viser._messages``)."""
        import msgspec

        data = message.as_serializable_dict()
        data["type"] = type(message).__name__
        self.ws.send(msgspec.msgpack.encode(data))

    def camera(
        self,
        position: Sequence[float] = FIRST_POSITION,
        look_at: Sequence[float] = FIRST_LOOK_AT,
        width: int = 1280,
        height: int = 720,
    ) -> None:
        """Report a camera pose and canvas, as a page does when it connects (viser counts it
        connected then) and when its view changes."""
        from viser import _messages as vm

        self.send(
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

    def close(self) -> None:
        self.ws.close()


__all__ = ["FIRST_LOOK_AT", "FIRST_POSITION", "RawPage"]
