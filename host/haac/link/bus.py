"""A Link (haac.link.base: frames as ``(id, bytes)``) seen as a python-can bus.

The simulator's and the HIL runner's links carry the control loop's frames;
`LinkBus` lets `haac.drive.Drive` speak over the same link (and so into its bus
log), which is how ``haac hil`` configures the drive (haac.run.runner.configure_with_drive;
``haac sim`` packs the same frames itself, without importing python-can and cantools).
"""

from __future__ import annotations

import time
from typing import Any

import can

from haac.link.base import Link


class LinkBus(can.BusABC):
    """A python-can bus over a link; it does not own the link.

    Parameters
    ----------
    link : haac.link.Link
        haac.link.SilLink, haac.link.can.CanLink, haac.link.faults.FaultLink, ...
    **kwargs
        Passed to ``can.BusABC``.
    """

    def __init__(self, link: Link, **kwargs: Any) -> None:
        self.link = link
        self.channel_info = f"link {type(link).__name__}"
        super().__init__(channel="link", **kwargs)

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        """Send a standard data frame on the link (others are not this protocol's).

        Parameters
        ----------
        msg : can.Message
            The frame.
        timeout : float, optional
            Unused (the link's send does not block).
        """
        if not (msg.is_extended_id or msg.is_remote_frame or msg.is_error_frame):
            self.link.send(msg.arbitration_id, bytes(msg.data))

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        f = self.link.recv(60.0 if timeout is None else timeout)
        if f is None:
            return None, False
        return can.Message(arbitration_id=f[0], data=f[1], is_extended_id=False, timestamp=time.time()), False
