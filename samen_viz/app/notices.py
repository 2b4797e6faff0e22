"""Notifications to browsers: one call, and a browser closing mid-call harms nothing."""

from __future__ import annotations

import logging

import viser

log = logging.getLogger(__name__)


def notify(
    client: viser.ClientHandle,
    title: str,
    body: str,
    color: str | None = None,
    auto_close: float = 8.0,
) -> None:
    """Show a notification in one browser (closing in ``auto_close`` seconds)."""
    try:
        client.add_notification(title, body, auto_close_seconds=auto_close, color=color)
    except Exception:  # a browser closing mid-call harms nothing
        log.debug("notification to a closing client failed", exc_info=True)


def notify_all(server: viser.ViserServer, title: str, body: str, color: str | None = None) -> None:
    """Show a notification in every connected browser."""
    for client in list(server.get_clients().values()):
        notify(client, title, body, color=color)


__all__ = ["notify", "notify_all"]
