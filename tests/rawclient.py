"""A viser client without a browser for the tests: the bench's raw page
(:class:`samen_viz.bench.rawpage.RawPage`), announcing its camera at once and sending GUI
values as a browser does."""

from __future__ import annotations

import time

from viser import _messages as vm

from samen_viz.bench.rawpage import FIRST_LOOK_AT, FIRST_POSITION, RawPage


class RawClient(RawPage):
    """Connects like a browser page (same origin), announces a camera, sends GUI values."""

    def __init__(self, port: int) -> None:
        super().__init__(port, open_timeout=10)
        self.camera(FIRST_POSITION, FIRST_LOOK_AT)  # viser counts a client connected then

    def set(self, handle, value) -> None:
        """Send a new value for a GUI input, as the browser does when a user changes it."""
        self.send(vm.GuiUpdateMessage(handle._impl.uuid, {"value": value}))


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
