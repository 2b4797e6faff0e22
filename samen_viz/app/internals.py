"""Every use samen_viz makes of viser's internals (viser 1.1.1), in one place.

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
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import inspect
import logging
import typing
from collections.abc import Callable, Iterator
from typing import Any

import msgspec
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


__all__ = ["MalformedMessage", "check_message", "guard_client_messages", "wrap_serve"]
