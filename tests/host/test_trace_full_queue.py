"""The host's requests when its receive queue was not read for a while (the HIL defect of
tests/hil/test_trace.py): a SocketCAN socket keeps a bounded number of frames and drops what comes
while it is full, so an answer sent into a full queue is lost, and stale TraceAck/TraceData frames
of an earlier window must not be taken for the new one's. The in-process drive answers at once on
send, so a full queue drops the answer every time here (docs/trace.md, "A full receive queue")."""

import collections

import pytest

from haac.drive import Drive
from haac.drive import trace as tr
from haac.drive.silbus import SilBus

# frames a SocketCAN raw socket nobody reads kept in the HIL guest (kernel 6.1, rmem_default 212992)
SOCKET_FRAMES = 278


class _SocketQueue(collections.deque):
    """A receive queue that drops newcomers while full, as a socket does."""

    def __init__(self, frames, capacity):
        super().__init__()
        self.capacity = capacity
        self.dropped = 0
        self.extend(frames)

    def append(self, frame):
        if len(self) < self.capacity:
            super().append(frame)
        else:
            self.dropped += 1

    def extend(self, frames):
        for f in frames:
            self.append(f)


class SocketLikeBus(SilBus):
    """SilBus whose receive queue is bounded like a SocketCAN socket's."""

    def __init__(self, capacity=SOCKET_FRAMES, **kwargs):
        super().__init__(**kwargs)
        self._queue = _SocketQueue(self._queue, capacity)


@pytest.fixture
def held():
    """A drive in FAULT(CommTimeout) holding a post-mortem record, its client, and the record."""
    bus = SocketLikeBus()
    d = Drive(bus)
    client = tr.TraceClient(d)
    d.enable()
    for i in range(300):
        d.step([0.1 * i / 800, 0.0], [0.1, 0.0])
    deadline = 200
    while (d.last_fault is None or d.last_fault.code != "CommTimeout") and deadline:
        d._receive(0.01)
        deadline -= 1
    assert d.last_fault is not None and d.last_fault.code == "CommTimeout"
    record = client.read("post-mortem")
    assert len(tr.decode(record).t_s) == 256
    yield bus, d, client, record
    bus.shutdown()


def _window_unread(bus, d, offset):
    """Another reader's window of the record: the drive sends it, this host does not read it."""
    d._send("TraceRead", d._encode("TraceRead", Buffer=tr.BUFFERS["post-mortem"], Frames=255, Offset=offset))
    bus.tick(40)  # 8 frames a period out of RUN: the window is out


def _fill(bus, d):
    for w in range(2):
        _window_unread(bus, d, 255 * 7 * w)
    assert bus._queue.dropped > 0  # the queue was full: what came later was lost


def test_clear_post_mortem_is_answered_after_the_queue_filled_up(held):
    bus, d, client, _ = held
    _fill(bus, d)
    client.clear_post_mortem()
    assert client.status()[2] == 0


def test_a_command_is_acked_after_the_queue_filled_up(held):
    bus, d, _, _ = held
    _fill(bus, d)
    d.clear_fault()
    assert d.status().state == "Idle"


def test_stale_frames_of_another_window_are_not_read_as_the_new_one(held):
    bus, d, client, record = held
    _window_unread(bus, d, 255 * 7)  # queued, not full: its Ack and data frames wait to be read
    assert bus._queue.dropped == 0
    assert client.read("post-mortem") == record
