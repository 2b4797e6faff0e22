"""Reading a viser recording (tests only): the messages a self-contained page replays.

The page carries ``window.__VISER_EMBED_DATA__ = "<base64>"``: 8 bytes of the inner size, then
a zstd stream of [8 bytes msgpack length][msgpack {"messages": [[time, message], ...], ...}]
followed by the binary buffers (viser 1.1's ``StateSerializer.serialize``).
"""

from __future__ import annotations

import base64
import re

import msgspec
import zstandard


def messages(page: str) -> list[tuple[float, dict]]:
    """(time, message) for every message the page replays, in order."""
    found = re.search(r'window\.__VISER_EMBED_DATA__="([^"]*)"', page)
    assert found, "no embedded scene in the page"
    data = base64.b64decode(found.group(1))
    inner_size = int.from_bytes(data[:8], "little")
    inner = zstandard.ZstdDecompressor().decompress(data[8:], max_output_size=inner_size)
    length = int.from_bytes(inner[:8], "little")
    payload = msgspec.msgpack.decode(inner[8 : 8 + length])
    return [(float(t), m) for t, m in payload["messages"]]


def starting_camera(page: str) -> dict[str, object]:
    """The camera the page starts from: what the messages before the first pause set last
    (eye, target, up, fov)."""
    fields = {
        "SetCameraPositionMessage": ("eye", "position"),
        "SetCameraLookAtMessage": ("target", "look_at"),
        "SetCameraUpDirectionMessage": ("up", "position"),
        "SetCameraFovMessage": ("fov", "fov"),
    }
    out: dict[str, object] = {}
    for t, m in messages(page):
        if t > 0.0:
            break
        if m.get("type") in fields:
            name, key = fields[m["type"]]
            out[name] = m[key]
    return out
