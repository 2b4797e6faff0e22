"""Every use of viser's internals, in one place (viser 1.1.1; ``viser>=1.1.1,<1.2``).

viser offers no public way to do these three things, so this module reaches inside, each use
guarded so that another viser degrades to the public behaviour instead of failing:

* :func:`send_gui_first` — the websocket server's ``_broadcast_buffer`` (its message counter
  and the clients' cursors), to let the panel's messages leave before the scene's;
* :func:`guard_gui_updates` — the GUI API's handler list for ``GuiUpdateMessage``
  (``gui._websock_interface._incoming_handlers``), to vet a browser's value *before* viser
  casts it (``float("0.1")`` would turn a string into a slider value) and broadcasts it to
  every other browser (16 MB of spaces in a text field);
* :func:`insert_initial_camera` — ``viser._messages`` and the scene serializer's
  ``_insert_message``, to start a recording from a given camera.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from typing import Any

import viser

log = logging.getLogger(__name__)

GUI_WINDOW_S = 0.02
"""Longest wait for the panel's messages to leave before the scene's (viser sends a window of
messages every 1/60 s) [s]."""

Vet = Callable[[int, str, object], tuple[bool, object]]
"""``vet(client_id, uuid, value) -> (keep, value)``: whether viser may apply a browser's new
value of the GUI input ``uuid``, and the value to apply (stripped text, say)."""


def send_gui_first(server: viser.ViserServer, window_s: float = GUI_WINDOW_S) -> None:
    """Let the GUI messages written so far leave in a message window of their own.

    The page applies a batch that touches only the panel at once, but holds one that also
    changes the 3-D scene until its next frame — hundreds of ms in software WebGL. So tables
    go first, the scene after; waits at most ``window_s`` (viser's own window is 1/60 s).
    """
    server.flush()
    buffer = getattr(getattr(server, "_websock_server", None), "_broadcast_buffer", None)
    deadline = time.monotonic() + window_s
    try:
        last = buffer.message_counter - 1  # type: ignore[union-attr]
        while time.monotonic() < deadline:
            if all(c >= last for c in list(buffer.generator_cursors.values())):  # type: ignore[union-attr]
                return
            time.sleep(0.001)
    except AttributeError:  # another viser: wait one window
        time.sleep(max(0.0, deadline - time.monotonic()))


def guard_gui_updates(server: viser.ViserServer, vet: Vet) -> bool:
    """Put ``vet`` in front of viser's handling of a browser's GUI value.

    A value ``vet`` refuses is replaced by the input's current value before viser sees it
    (viser then sees no change: no cast, no callback, no broadcast). Returns whether the guard
    is installed (False on a viser that keeps its handlers elsewhere).
    """
    from viser import _messages

    gui = server.gui
    try:
        handlers: list[Any] = gui._websock_interface._incoming_handlers[  # type: ignore[attr-defined]
            _messages.GuiUpdateMessage
        ]
        inputs: dict[str, Any] = gui._gui_input_handle_from_uuid  # type: ignore[attr-defined]
        index = next(i for i, h in enumerate(handlers) if h == gui._handle_gui_updates)  # type: ignore[attr-defined]
    except (AttributeError, KeyError, StopIteration):
        log.warning("viser keeps its GUI handlers elsewhere: browser values are not vetted")
        return False
    original = handlers[index]

    async def guarded(client_id: int, message: Any) -> None:
        updates = getattr(message, "updates", None)
        if isinstance(updates, dict) and "value" in updates:
            handle = inputs.get(getattr(message, "uuid", None))
            if handle is not None:
                keep, value = vet(client_id, message.uuid, updates["value"])
                updates["value"] = value if keep else handle._impl.value
        await original(client_id, message)

    handlers[index] = guarded
    return True


def insert_initial_camera(serializer: Any, up: tuple, fov: float, eye: tuple, target: tuple):
    """Record a starting camera in a scene recording (seen first, at time 0, as an *initial*
    camera: a viewer may still orbit). viser 1.1.1 offers no public way: setting the server's
    initial camera would move every connected browser."""
    from viser import _messages

    for message in (
        _messages.SetCameraUpDirectionMessage(tuple(up), initial=True),
        _messages.SetCameraFovMessage(float(fov), initial=True),
        _messages.SetCameraPositionMessage(tuple(eye), initial=True),
        _messages.SetCameraLookAtMessage(tuple(target), initial=True),
    ):
        serializer._insert_message(message)


def input_uuid(handle: Any) -> str | None:
    """The uuid viser gives a GUI input handle (its messages name it)."""
    impl = getattr(handle, "_impl", None)
    return getattr(impl, "uuid", None)


__all__ = [
    "GUI_WINDOW_S",
    "guard_gui_updates",
    "input_uuid",
    "insert_initial_camera",
    "send_gui_first",
]
