"""The in-process drive behind a python-can bus: `SilBus`, now in haac.link.silbus (kept here
for scripts written for this path, docs/python-api.md)."""

from haac.link.silbus import SilBus

__all__ = ["SilBus"]
