"""The firmware as the host sees it.

``Drive`` (haac.drive.device): one drive on a python-can bus as a Python object
(docs/python-api.md); ``silbus.SilBus``: the in-process drive behind a python-can
bus; ``sil``: the in-process drive (ctypes) the simulator's loop drives directly;
``native``: where the firmware's native parts are. The host's links to a drive
(frames as ``(id, bytes)``) are haac.link.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from haac.drive.device import Drive, DriveError

__all__ = ["Drive", "DriveError"]


def __getattr__(name: str) -> Any:
    # imported on first use: python-can and cantools take a second to import, and
    # the simulator's loop (haac.proto.frames, haac.drive.sil) needs neither
    if name in __all__:
        from haac.drive import device
        return getattr(device, name)
    raise AttributeError(f"module 'haac.drive' has no attribute {name!r}")
