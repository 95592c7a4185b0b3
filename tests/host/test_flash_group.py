"""haac flash's group transfer (haac.flash.DbcGroup): several simulated drives on one bus, each
answering as firmware/app/update.c does in group mode (UpdateBegin Flags bit 0: UpdateGroupData taken
too, a frame behind its offset ignored, a gap NAKed once with EProto and its offset). One stream for
all, the window held by the slowest, a rewind after a lost frame, a drive that stops answering fails
alone, a drive without the group transfer goes on with its own stream. The clock is the simulation's."""

import struct
import types

import can
import pytest
from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PrivateKey

from haac import flash
from haac import image as im
from haac.proto import codec, layout

FRAME_S = 130e-6  # one frame at 1 Mbit/s
GROUP_ID = 0x7F0


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


class SimDrive:
    """One drive's update (its answers only), update.c's rules."""

    def __init__(self, bus: "SimBus", node: int, running: im.Image, *, group_capable: bool = True) -> None:
        self.bus, self.node, self.running = bus, node, running
        self.ids = {n: layout.frame_id(n, node, bus.db) for n in
                    ("UpdateBegin", "UpdateData", "UpdateEnd", "UpdateAck", "UpdateHash", "FirmwareInfo")}
        self.group_capable = group_capable
        self.size = self.received = self.seq = 0
        self.image_id = None
        self.group = False
        self.nak_sent = False
        self.data = bytearray()
        self.dead_after: int | None = None  # stops answering after taking this many bytes
        self.drop: set[int] = set()  # group frame numbers lost once on the way to this drive
        self.naks = 0
        self.died_at: float | None = None
        self.duplicates = 0

    def _send(self, name: str, signals: dict[str, int]) -> None:
        self.bus.drive_frames += 1
        self.bus.inbox.append((self.ids[name], self.bus.db.get_message_by_name(name).encode(signals)))

    def _ack(self, op: int, result: int = 0) -> None:
        self._send("UpdateAck", {"Op": op, "Result": result, "Reason": 0, "Slot": 1 - self.running.slot,
                                 "Offset": self.received})

    def take(self, fid: int, data: bytes) -> None:
        if self.dead_after is not None and self.received >= self.dead_after:
            self.died_at = self.bus.clock.t if self.died_at is None else self.died_at
            return
        if fid == self.ids["UpdateBegin"]:
            size, image_id = struct.unpack_from("<II", data)
            flags, size = size >> 24, size & 0xFFFFFF
            if not self.group_capable:
                size |= flags << 24  # an older drive: Size is 32 bits there
                flags = 0
                if size > 0x100000:
                    self._ack(0, -3)
                    return
            if (size, image_id) == (self.size, self.image_id):
                self.group = bool(flags & 1)
                self.seq = (self.received // 7) & 0xFF
                self.nak_sent = False
            else:
                self.size, self.image_id, self.received, self.seq = size, image_id, 0, 0
                self.group, self.data = bool(flags & 1), bytearray()
            self._ack(0)
        elif fid in (self.ids["UpdateData"], GROUP_ID):
            if fid == GROUP_ID and not self.group:
                return
            if self.group and 0 < ((self.seq - data[0]) & 0xFF) <= 128:
                self.duplicates += 1
                return
            if data[0] != self.seq:
                if not self.nak_sent:
                    self.nak_sent = True
                    self.naks += 1
                    self._ack(1, -9)
                return
            n = min(7, self.size - self.received)
            self.data += data[1:1 + n]
            self.received += n
            self.seq = (self.seq + 1) & 0xFF
            self.nak_sent = False
            if self.received % (16 * 7) == 0 or self.received == self.size:
                self._ack(1)
        elif fid == self.ids["UpdateEnd"]:
            if data[0] == 3:
                self._send("FirmwareInfo", {"Slot": self.running.slot, "Trial": 0, "Reason": 0, "ParamLayout": 0,
                                            "Version": self.running.version})
            elif data[0] == 0:
                got = [i for i in self.bus.images if i.to_bytes() == bytes(self.data)]
                self.new = got[0] if got else None
                for k in range(6):
                    chunk = (got[0].digest if got else bytes(32))[6 * k:6 * k + 6].ljust(6, b"\0")
                    self._send("UpdateHash", {"Index": k, "Bytes": int.from_bytes(chunk, "little")})
                self._ack(2, 0 if got else -9)
            elif data[0] == 2:
                self._ack(4)
                self.running = self.new
                self._send("FirmwareInfo", {"Slot": self.running.slot, "Trial": 0, "Reason": 0, "ParamLayout": 0,
                                            "Version": self.running.version})


class SimBus:
    """The host's frames reach every drive in order; the drives' answers come back in order."""

    def __init__(self, clock: Clock, images: list[im.Image]) -> None:
        self.clock, self.images = clock, images
        self.db = codec.load_db()
        self.drives: list[SimDrive] = []
        self.inbox: list[tuple[int, bytes]] = []
        self.sent: dict[int, int] = {}  # identifier -> frames the host sent
        self.group_frame = 0
        self.drive_frames = 0  # the drives' answers (acks, hashes, FirmwareInfo)
        self.first_sent: dict[int, float] = {}  # group frame number -> when the host first sent it

    def send(self, msg, timeout=None) -> None:  # noqa: ANN001 - python-can's signature
        fid, data = msg.arbitration_id, bytes(msg.data)
        self.sent[fid] = self.sent.get(fid, 0) + 1
        if fid == GROUP_ID:
            self.group_frame = self.group_frame + 1 if data[0] != self.group_frame & 0xFF else self.group_frame
            k = self.group_frame  # the frame number (frames go forward by one or rewind a little)
            while k & 0xFF != data[0]:
                k -= 1
            self.first_sent.setdefault(k, self.clock.t)
            self.group_frame = k + 1
        self.clock.t += FRAME_S
        for d in self.drives:
            if fid == GROUP_ID and data[0] in d.drop and d.received // 7 % 256 == data[0]:
                d.drop.discard(data[0])  # lost on the way to this drive only
                continue
            d.take(fid, data)

    def recv(self, timeout=None):  # noqa: ANN001 - python-can's signature
        if self.inbox:
            fid, data = self.inbox.pop(0)
            return can.Message(arbitration_id=fid, data=data, is_extended_id=False)
        self.clock.t += timeout or 0.0
        return None


@pytest.fixture(scope="module")
def images():
    key = Ed25519PrivateKey.generate()
    return [im.sign(bytes(range(256)) * 40, key, board_id=0x04050001, version=im.parse_version(v),
                    param_layout=0x11, load_address=im.SLOT_LOAD_ADDRESS[slot])
            for slot, v in ((0, "1.0.0"), (1, "2.0.0"))]


def run(images, monkeypatch, nodes=(1, 2, 3, 4, 5), broadcast=True, setup=None, running=None):
    clock = Clock()
    monkeypatch.setattr(flash, "time", types.SimpleNamespace(monotonic=clock))
    bus = SimBus(clock, images)
    for n in nodes:
        bus.drives.append(SimDrive(bus, n, (running or {}).get(n, images[0])))
    if setup is not None:
        setup(bus)
    ups = [flash.DbcUpdate(n, images) for n in nodes]
    groups = flash.flash_dbc(bus, ups, broadcast=broadcast)  # type: ignore[arg-type]
    return ups, groups, bus


def frames_of(images):
    return -(-len(images[1].to_bytes()) // 7)


def test_one_stream_for_five_drives(images, monkeypatch):
    ups, groups, bus = run(images, monkeypatch)
    assert all(u.ok for u in ups), [u.error for u in ups]
    assert len(groups) == 1 and len(groups[0].members) == 5
    n = frames_of(images)
    assert groups[0].frames_sent == n  # no loss: each frame once, for all five
    assert bus.sent.get(GROUP_ID) == n and all(u.frames_sent == 0 for u in ups)
    assert all(u.stream_frames == n and u.group_size == 5 for u in ups)
    per, _, pbus = run(images, monkeypatch, broadcast=False)
    assert all(u.ok for u in per) and sum(u.frames_sent for u in per) == 5 * n and GROUP_ID not in pbus.sent
    one, each = sum(bus.sent.values()) + bus.drive_frames, sum(pbus.sent.values()) + pbus.drive_frames
    print(f"five drives, {n} data frames an image: one stream {groups[0].frames_sent} data frames, "
          f"{one} frames in all both ways ({one * FRAME_S:.3f} s of a 1 Mbit/s bus); a stream each "
          f"{sum(u.frames_sent for u in per)} data frames, {each} in all ({each * FRAME_S:.3f} s)")


def test_a_lost_frame_rewinds_the_stream_for_that_drive_only(images, monkeypatch):
    def lose(bus):
        bus.drives[2].drop = {100 % 256}  # node 3 misses group frame 100 once

    ups, groups, bus = run(images, monkeypatch, setup=lose)
    assert all(u.ok for u in ups), [u.error for u in ups]
    assert bus.drives[2].naks == 1 and all(d.naks == 0 for i, d in enumerate(bus.drives) if i != 2)
    extra = groups[0].frames_sent - frames_of(images)
    assert 0 < extra <= flash.WINDOW_FRAMES  # rewound to node 3's offset, not to the start
    assert all(d.duplicates >= extra - 1 for i, d in enumerate(bus.drives) if i != 2)  # the others ignored them


def test_a_drive_that_stops_answering_fails_alone(images, monkeypatch):
    def die(bus):
        bus.drives[1].dead_after = 7 * 16 * 10  # node 2 after 160 frames

    ups, groups, bus = run(images, monkeypatch, setup=die)
    assert not ups[1].ok and "no progress at byte 1120" in (ups[1].error or "")
    assert all(u.ok for i, u in enumerate(ups) if i != 1), [u.error for u in ups]
    assert groups[0].frames_sent < frames_of(images) + flash.WINDOW_FRAMES
    # the window waits for the silent drive (at most 32 frames past its last ack) until it fails
    died = bus.drives[1].died_at
    assert died is not None
    assert max(k for k, t in bus.first_sent.items() if t < died + flash.STALL_TIMEOUT_S - 1) < 160 + flash.WINDOW_FRAMES


def test_a_drive_without_the_group_transfer_gets_its_own_stream(images, monkeypatch):
    def old(bus):
        bus.drives[3].group_capable = False

    ups, groups, bus = run(images, monkeypatch, setup=old)
    assert all(u.ok for u in ups), [u.error for u in ups]
    assert ups[3].group is None and ups[3].frames_sent == frames_of(images) and len(groups[0].members) == 4


def test_drives_of_the_other_slot_get_their_own_stream(images, monkeypatch):
    """Nodes 4 and 5 run slot B: they take the image linked for A; the group is the three of B's."""
    ups, groups, bus = run(images, monkeypatch, running={4: images[1], 5: images[1]})
    assert all(u.ok for u in ups), [u.error for u in ups]
    assert [u.node for u in groups[0].members] == [1, 2, 3]
    assert ups[3].frames_sent == ups[4].frames_sent == -(-len(images[0].to_bytes()) // 7)
    assert bus.sent[GROUP_ID] == frames_of(images)


@pytest.mark.parametrize("broadcast", [True, False])
def test_a_host_that_stops_for_a_minute_fails_no_drive(images, monkeypatch, broadcast):
    """The host's process does not run for 60 s in the middle of the data (a loaded machine: seen in
    the TCG guest, a 58 s turn of the loop): the drives' answers wait in its socket, and the time
    counts against no drive's time-out (15 s without progress would fail them all at once)."""
    def stop_host(bus):
        real = bus.recv

        def recv(timeout=None):
            if bus.sent.get(GROUP_ID, 0) + bus.sent.get(0x401, 0) >= 200 and not bus.stopped and not bus.inbox:
                bus.stopped = True
                bus.clock.t += 60.0
            return real(timeout)

        bus.stopped = False
        bus.recv = recv

    ups, _, bus = run(images, monkeypatch, broadcast=broadcast, setup=stop_host)
    assert bus.stopped
    assert all(u.ok for u in ups), [u.error for u in ups]
    assert all(u.longest_turn_s >= 60.0 for u in ups)


@pytest.mark.parametrize("broadcast", [True, False])
def test_a_host_slow_at_every_turn_still_gives_up_a_silent_drive(images, monkeypatch, broadcast):
    """Every turn of the host's loop takes 1 s (a crawling guest) and node 2 stops answering after
    1,120 B: each turn still counts up to HOST_GAP_S against its time-out, so it fails and the
    others finish (with the whole turn credited it would never be given up)."""
    def slow_host_dead_drive(bus):
        bus.drives[1].dead_after = 7 * 16 * 10
        real = bus.recv

        def recv(timeout=None):
            if timeout:
                bus.clock.t += 1.0
            if bus.clock.t > 3600.0:
                raise AssertionError("a silent drive not given up within an hour of the simulated clock")
            return real(timeout)

        bus.recv = recv

    ups, _, bus = run(images, monkeypatch, broadcast=broadcast, setup=slow_host_dead_drive)
    assert not ups[1].ok and "no progress at byte 1120" in (ups[1].error or "")
    assert all(u.ok for i, u in enumerate(ups) if i != 1), [u.error for u in ups]
    assert all(u.longest_turn_s >= 1.0 for u in ups)
