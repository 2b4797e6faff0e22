"""Every use samen_viz makes of viser's internals (viser 1.1.1; ``viser>=1.1.1,<1.2``).

viser has no public option for what these do; each item names the internal it touches, why,
and what happens when a later viser no longer has it (the app says so and runs without it).

* ``websockets.asyncio.server.serve``, as called by ``viser.infra._infra.WebsockServer``'s
  background thread (the one call viser makes to start its HTTP + websocket server):
  :func:`wrap_serve` replaces it while a ``ViserServer`` is constructed, to put a
  ``process_request`` hook in front of viser's own (``app/origin.py`` uses it to refuse foreign
  hosts and origins). If viser starts its server another way the hook is never installed, and
  the state it yields says so.
* ``viser.infra._infra._message_consumer(websocket, handle_message, message_class)``, the
  loop that reads each client's websocket and decodes its messages with
  ``viser.infra._messages.Message.deserialize``: viser lets a decoding error end the
  connection with a 30-line traceback in the log. :func:`guard_client_messages` replaces the
  loop (for the whole process, once: it is looked up each time a client connects) with one
  that checks a message first — a binary frame, msgpack of a mapping whose ``type`` names a
  message (viser's table of names, ``Message._subclass_from_type_string``), no unknown field,
  every field of its annotated type — then hands it to viser's own ``deserialize``; anything
  else is dropped with one warning line and the connection goes on.
  The client's id is read from the ``client_id`` that viser's ``handle_message`` closure
  holds (``inspect.getclosurevars``), ``?`` if it holds none.
* the websocket server's ``_broadcast_buffer`` (its message counter and the clients'
  cursors): :func:`send_gui_first` lets the panel's messages leave before the scene's;
* the GUI API's handler list for ``GuiUpdateMessage``
  (``gui._websock_interface._incoming_handlers``): :func:`guard_gui_updates` vets a browser's
  value *before* viser casts it (``float("0.1")`` would turn a string into a slider value) and
  broadcasts it to every other browser (16 MB of spaces in a text field);
* ``viser._messages`` and the scene serializer's ``_insert_message``:
  :func:`insert_initial_camera` starts a recording from a given camera.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import inspect
import logging
import time
import typing
from collections.abc import Callable, Iterator
from typing import Any

import msgspec
import viser
import websockets.asyncio.server as ws_server

log = logging.getLogger(__name__)

REASON_CHARS = 160
"""Longest reason a malformed-message warning quotes [characters]."""


class MalformedMessage(ValueError):
    """A client sent a websocket message that is not one of viser's messages."""


@contextlib.contextmanager
def wrap_serve(
    make_guard: Callable[[Callable | None], Callable],
) -> Iterator[dict[str, bool]]:
    """While active, websocket servers started in this process run ``make_guard``'s hook.

    Args:
        make_guard: given viser's own ``process_request`` (or None), returns the hook
            ``(connection, request) -> Response | None`` to use instead.

    Yields:
        A dict whose ``"installed"`` turns True once a server was started with the hook.
    """
    original = ws_server.serve
    state = {"installed": False}

    def serve(*args: Any, process_request: Callable | None = None, **kwargs: Any) -> Any:
        state["installed"] = True
        return original(*args, process_request=make_guard(process_request), **kwargs)

    ws_server.serve = serve  # type: ignore[assignment]
    try:
        yield state
    finally:
        ws_server.serve = original  # type: ignore[assignment]


def _short(exc: BaseException) -> str:
    text = str(exc) if isinstance(exc, MalformedMessage) else f"{type(exc).__name__}: {exc}"
    text = " ".join(text.split())
    return text if len(text) <= REASON_CHARS else text[: REASON_CHARS - 1] + "…"


@functools.lru_cache(maxsize=256)
def _fields(message_type: type) -> tuple[dict[str, Any], frozenset[str]] | None:
    """A message type's fields and their annotations, and the fields it cannot be built
    without; None if it is not a dataclass or its annotations cannot be read (then viser's
    ``deserialize`` alone judges it)."""
    try:
        fields = dataclasses.fields(message_type)
        hints = typing.get_type_hints(message_type)
    except (TypeError, NameError):
        return None
    annotations = {f.name: hints.get(f.name, Any) for f in fields}
    required = frozenset(
        f.name
        for f in fields
        if f.init and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    )
    return annotations, required


def check_message(raw: object, message_class: type) -> None:
    """Raise :class:`MalformedMessage` unless ``raw`` is a message viser can decode.

    Args:
        raw: one websocket frame (bytes for binary, str for text).
        message_class: viser's message base class (its subclasses are the message types).

    Raises:
        MalformedMessage: naming what is wrong (not msgpack, no or unknown type, a missing,
            unknown or mistyped field).
    """
    if not isinstance(raw, bytes):
        raise MalformedMessage(f"a {type(raw).__name__} frame, not binary msgpack")
    try:
        mapping = msgspec.msgpack.decode(raw)
    except msgspec.DecodeError as exc:
        raise MalformedMessage(f"not msgpack ({exc})") from None
    if not isinstance(mapping, dict):
        raise MalformedMessage(f"msgpack of a {type(mapping).__name__}, not of a mapping")
    kind = mapping.pop("type", None)
    types = message_class._subclass_from_type_string()  # viser's own table of names
    if not isinstance(kind, str) or kind not in types:
        raise MalformedMessage(f"unknown message type {kind!r}")
    fields = _fields(types[kind])
    if fields is None:
        return
    hints, required = fields
    unknown = sorted(str(k) for k in mapping if k not in hints)
    if unknown:
        raise MalformedMessage(f"{kind} has no field {', '.join(map(repr, unknown))}")
    missing = sorted(required - mapping.keys())
    if missing:
        raise MalformedMessage(f"{kind} lacks {', '.join(map(repr, missing))}")
    for name, value in mapping.items():
        try:
            msgspec.convert(value, hints[name], strict=False)
        except msgspec.ValidationError as exc:
            raise MalformedMessage(f"{kind}.{name}: {exc}") from None
        except TypeError:  # an annotation msgspec cannot check (a NumPy array): viser's
            continue


def _client_id(handle_message: Callable) -> str:
    with contextlib.suppress(TypeError, ValueError):
        return str(inspect.getclosurevars(handle_message).nonlocals["client_id"])
    return "?"


def _message_consumer_factory(message_log: logging.Logger) -> Callable:
    async def _message_consumer(
        websocket: Any, handle_message: Callable[[Any], None], message_class: type
    ) -> None:
        """viser's loop over a client's incoming messages, dropping malformed ones."""
        client = _client_id(handle_message)
        while True:
            raw = await websocket.recv()
            try:
                check_message(raw, message_class)
                message = message_class.deserialize(raw)
            except Exception as exc:  # whatever a client sends, the connection goes on
                message_log.warning(
                    "ignored a malformed message from client %s: %s", client, _short(exc)
                )
                continue
            handle_message(message)

    _message_consumer.samen_viz_guard = True  # type: ignore[attr-defined]
    return _message_consumer


def guard_client_messages() -> bool:
    """Make viser drop malformed client messages with one warning line (idempotent).

    Returns:
        Whether the guard is in place (False: this viser reads messages another way).
    """
    from viser.infra import _infra

    current = getattr(_infra, "_message_consumer", None)
    if current is None:
        return False
    if getattr(current, "samen_viz_guard", False):
        return True
    params = list(inspect.signature(current).parameters)
    if params != ["websocket", "handle_message", "message_class"]:
        return False
    _infra._message_consumer = _message_consumer_factory(log)
    return True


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
    "MalformedMessage",
    "check_message",
    "guard_client_messages",
    "guard_gui_updates",
    "input_uuid",
    "insert_initial_camera",
    "send_gui_first",
    "wrap_serve",
]
