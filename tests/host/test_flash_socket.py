"""haac.link.socket_queue: the kernel's drop count of a full receive queue, and a larger queue
(on loopback UDP: the same SOL_SOCKET options as a SocketCAN socket; the host has no CAN)."""

import socket

import pytest

from haac.link import socket_queue


class _Bus:
    def __init__(self, sock):
        self.socket = sock


def _flood(rx: socket.socket, n: int) -> None:
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        for _ in range(n):
            tx.sendto(b"x" * 16, rx.getsockname())
    finally:
        tx.close()


@pytest.fixture
def small_queue():
    """A loopback UDP socket with a 4 KiB receive queue that nobody reads."""
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    yield rx
    rx.close()


def test_drops_of_a_full_queue_are_counted(small_queue):
    small_queue.bind(("127.0.0.1", 0))
    assert socket_queue.socket_drops(_Bus(small_queue)) == 0
    _flood(small_queue, 500)  # the queue fills, the rest is dropped
    assert socket_queue.socket_drops(_Bus(small_queue)) > 400


def test_a_larger_queue_keeps_what_a_small_one_drops(small_queue):
    granted = socket_queue.enlarge_receive_queue(_Bus(small_queue), 1 << 20)
    assert granted is not None and granted >= min(1 << 20, _rmem_max())
    small_queue.bind(("127.0.0.1", 0))
    _flood(small_queue, 500)
    assert socket_queue.socket_drops(_Bus(small_queue)) == 0


def test_not_a_socket_bus():
    assert socket_queue.socket_drops(object()) is None and socket_queue.enlarge_receive_queue(object()) is None


def _rmem_max() -> int:
    with open("/proc/sys/net/core/rmem_max") as f:
        return int(f.read())


def test_heard_counts_a_nodes_frames_and_the_receive_lag():
    """The master's listener behind the time-out message: frames per node and how late the receive
    thread took them (a master seconds behind the bus misses answers that were on time)."""
    import time

    import can

    from haac import flash_canopen as flc

    heard = flc.Heard()
    now = time.time()
    for ident, age_s in ((0x704, 0.1), (0x584, 3.0), (0x701, 0.2)):
        heard(can.Message(arbitration_id=ident, data=b"\x05", is_extended_id=False, timestamp=now - age_s))
    assert heard.frames == {4: 2, 1: 1}
    assert 3.0 <= heard.lag_s < 4.0
    assert heard.text(4).startswith("the master took 2 frames of this node; its receive thread ran up to 3.")
    assert heard.text(9).startswith("the master took 0 frames of this node")


def test_a_node_that_never_answers_is_silent_not_refused():
    """The canopen package's own SDO time-out marks the update silent (haac flash then appends what the
    master heard); a refusal would not."""
    import canopen

    from haac import flash_canopen as flc

    network = canopen.Network()
    network.connect(interface="virtual", channel="flash-silent")
    try:
        u = flc.CanopenUpdate(node=7, images=[], sdo_timeout_s=0.05)
        flc.flash_canopen_node(network, u, od=flc.load_eds())
    finally:
        network.disconnect()
    assert u.silent and not u.ok, u
    assert u.error is not None and u.error.startswith("node 7: no answer"), u.error
