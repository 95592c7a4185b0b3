"""A Link (haac.link.base) over a real SocketCAN interface with python-can."""

from __future__ import annotations

import socket
import struct
import time
from pathlib import Path

import can

from haac.errors import HaacError
from haac.link.base import Frame, Link


ARPHRD_CAN = 280
CAN_INV_FILTER = 0x20000000  # linux/can.h


def interface_exists(iface: str) -> bool:
    """True if iface names an existing network interface (any kind)."""
    import os
    if not iface or len(iface) > 15 or "/" in iface or iface in (".", ".."):
        return False
    return os.path.exists(f"/sys/class/net/{iface}")


def is_can_interface(iface: str) -> bool:
    """True if iface exists and is a CAN interface (ARPHRD_CAN)."""
    if not interface_exists(iface):
        return False
    try:
        with open(f"/sys/class/net/{iface}/type") as f:
            return int(f.read().strip()) == ARPHRD_CAN
    except (OSError, ValueError):
        return False


def check_can_interface(iface: str) -> None:
    """Raise UsageError unless iface is a usable CAN interface."""
    from haac.errors import UsageError
    if not iface or len(iface) > 15 or "/" in iface or iface in (".", ".."):
        raise UsageError(f"--can {iface!r}: not a valid CAN interface name")
    if not interface_exists(iface):
        raise UsageError(f"--can {iface}: no such interface (create it with `ip link add dev vcan0 type vcan`, "
                         f"or run through hil/run-with-vcan)")
    if not is_can_interface(iface):
        raise UsageError(f"--can {iface}: not a CAN interface")


class CanLink(Link):
    """Frames to and from the drive of node ``node`` on ``iface``; every frame
    seen or sent is written to ``log_path`` (candump log format, python-can's
    CanutilsLogWriter), with the identifiers of the wire.

    The caller speaks node 1's identifiers (haac.dbc's): the link moves them
    to the node's (haac.proto.layout) and back; the kernel drops the frames
    of the other nodes of the DBC protocol (they are not logged), so several
    drives share one bus. Node 1 is the identity.

    Parameters
    ----------
    iface : str
        The SocketCAN interface (``vcan0``).
    log_path : str or pathlib.Path, optional
        The bus log; none by default.
    node : int
        The drive's node-ID (DBC protocol), 1 by default.
    """

    def __init__(self, iface: str, log_path: str | Path | None = None, node: int = 1) -> None:
        if not interface_exists(iface):
            raise HaacError(f"CAN interface {iface} not found (create it with `ip link add dev {iface} type vcan` "
                            f"or run through hil/run-with-vcan)")
        try:
            self.bus = can.Bus(interface="socketcan", channel=iface, receive_own_messages=False)
        except (OSError, can.CanError) as e:
            raise HaacError(f"cannot open CAN interface {iface}: {e}") from None
        self.iface = iface
        self.node = node
        from haac.proto import layout
        own, self._others = layout.node_maps(node)
        self._from_wire = own if node != 1 else {}
        self._to_wire = {v: k for k, v in self._from_wire.items()}
        self._drop_in_kernel(self._others)
        self.log: can.CanutilsLogWriter | None = can.CanutilsLogWriter(str(log_path), channel=iface) if log_path else None
        self.sent = 0
        self.received = 0

    def _drop_in_kernel(self, ids: set[int] | frozenset[int]) -> None:
        """Have the kernel drop the standard data frames of ``ids`` (the other nodes'), so that
        drives and plants sharing the bus cannot fill this socket's queue; everything else still
        arrives (joined inverted filters, as the Linux drive sets them)."""
        sock = getattr(self.bus, "socket", None)
        if sock is None or not ids:
            return
        mask = 0x7FF | socket.CAN_EFF_FLAG | socket.CAN_RTR_FLAG
        flt = b"".join(struct.pack("=II", fid | CAN_INV_FILTER, mask) for fid in sorted(ids))
        try:
            sock.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_JOIN_FILTERS, 1)
            sock.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_FILTER, flt)
        except OSError as e:
            raise HaacError(f"cannot set the CAN filters on {self.iface}: {e}") from None

    def _log(self, msg: can.Message) -> None:
        if self.log is not None:
            self.log.on_message_received(msg)

    def send(self, frame_id: int, data: bytes) -> None:
        """Send one 11-bit data frame (and log it); a failed send is a HaacError.

        Parameters
        ----------
        frame_id : int
            The frame's identifier (node 1's; the link moves it to the node's).
        data : bytes
            Its payload.
        """
        msg = can.Message(arbitration_id=self._to_wire.get(frame_id, frame_id), data=data, is_extended_id=False,
                          timestamp=time.time())
        try:
            self.bus.send(msg)
        except can.CanError as e:
            raise HaacError(f"CAN send on {self.iface} failed: {e}") from None
        self.sent += 1
        self._log(msg)

    def recv(self, timeout_s: float) -> Frame | None:
        """The next 11-bit data frame as (id, data) within timeout_s (0: only
        what is already queued), else None. Other frames (29-bit, remote,
        error) are logged and skipped: none is of this protocol."""
        end = time.monotonic() + timeout_s
        while True:
            msg = self.bus.recv(max(0.0, end - time.monotonic()))
            if msg is None:
                return None
            self._log(msg)
            if not (msg.is_extended_id or msg.is_remote_frame or msg.is_error_frame):
                fid = msg.arbitration_id
                if fid in self._others:
                    continue  # another drive's
                self.received += 1
                return self._from_wire.get(fid, fid), bytes(msg.data)

    def drain(self, seconds: float) -> list[Frame]:
        """Receive (and log) whatever arrives for a while."""
        out: list[Frame] = []
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            f = self.recv(max(0.0, end - time.monotonic()))
            if f is not None:
                out.append(f)
        return out

    def close(self) -> None:
        """Stop the log and shut the bus down."""
        if self.log is not None:
            self.log.stop()
            self.log = None
        self.bus.shutdown()
