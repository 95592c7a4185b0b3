"""A SocketCAN socket's receive queue: the frames the kernel dropped from it when full, and a
larger one, so that answers wait while a host's threads are busy (haac flash, the HIL's CANopen
master). A bus without a SocketCAN socket is left alone."""

from __future__ import annotations

import socket
import struct

SO_MEMINFO, SK_MEMINFO_DROPS = 55, 8  # <linux/sock_diag.h>: the socket's counters, the drops the 9th
SO_RCVBUFFORCE = 33  # <asm-generic/socket.h>; beyond rmem_max, with CAP_NET_ADMIN
RECEIVE_QUEUE_BYTES = 1 << 22  # 4 MiB: about 5,000 frames, seconds of a busy bus


def socket_drops(bus: object) -> int | None:
    """Frames the kernel dropped from a bus's full receive queue since the socket was opened.

    Parameters
    ----------
    bus : object
        A python-can bus; one without a ``socket`` (not SocketCAN) gives None.

    Returns
    -------
    int or None
        The socket's drop count (SO_MEMINFO), or None.
    """
    sock = getattr(bus, "socket", None)
    if not isinstance(sock, socket.socket):
        return None
    try:
        info = sock.getsockopt(socket.SOL_SOCKET, SO_MEMINFO, 4 * (SK_MEMINFO_DROPS + 1))
    except OSError:
        return None
    return int(struct.unpack_from("<I", info, 4 * SK_MEMINFO_DROPS)[0])


def enlarge_receive_queue(bus: object, size_bytes: int = RECEIVE_QUEUE_BYTES) -> int | None:
    """Give a SocketCAN bus's socket a larger receive queue, so that answers wait while the
    master's threads are busy instead of being dropped.

    Parameters
    ----------
    bus : object
        A python-can bus; one without a ``socket`` (not SocketCAN) is left alone.
    size_bytes : int
        The queue wanted (bounded by rmem_max without CAP_NET_ADMIN).

    Returns
    -------
    int or None
        The size the kernel granted (it doubles the request for its bookkeeping), or None.
    """
    sock = getattr(bus, "socket", None)
    if not isinstance(sock, socket.socket):
        return None
    try:
        sock.setsockopt(socket.SOL_SOCKET, SO_RCVBUFFORCE, size_bytes)
    except OSError:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, size_bytes)
    return int(sock.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF))
