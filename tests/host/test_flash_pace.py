"""haac flash's pauses (haac.flash): on a simulated 1 Mbit/s bus, with a drive that acknowledges as
firmware/app/update.c does, the host lets the bus go idle at least every PAUSE_EVERY_S, so the
drive's heartbeat (0x701, which loses arbitration to UpdateData 0x401) gets out. The clock is the
simulation's: the numbers are not the host's speed."""

import struct
import types

import pytest
from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PrivateKey

from haac import flash
from haac import image as im
from haac.proto import codec, layout

FRAME_S = 130e-6  # one 8-byte frame at 1 Mbit/s with its stuff bits and the gap after it
DRIVE_S = 250e-6  # the drive takes a received frame in its next tick: its answer is queued that much later
NODE = 1
HEARTBEAT_PERIOD_S = 0.1  # the drive's default producer period


class Clock:
    """The simulation's time."""

    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


class SimBus:
    """The host's bus with one drive on it (its update's answers only), event by event.

    The host's frames wait in its interface's queue and go out one per FRAME_S; the drive's answers
    win arbitration (lower identifiers) and reach the host FRAME_S after they start. Whenever the
    wire is free and the host has nothing queued, the drive's heartbeat would go out: `stretches`
    are the times between such moments while data was sent.
    """

    def __init__(self, clock: Clock, old: im.Image, new: im.Image) -> None:
        self.clock = clock
        self.db = codec.load_db()
        self.ids = {n: layout.frame_id(n, NODE, self.db) for n in
                    ("UpdateBegin", "UpdateData", "UpdateEnd", "UpdateAck", "UpdateHash", "FirmwareInfo")}
        self.old, self.new = old, new
        self.running = old
        self.host_q: list[tuple[int, bytes]] = []
        self.drive_q: list[tuple[float, int, bytes]] = []  # (ready at, id, data)
        self.inbox: list[tuple[int, bytes]] = []
        self.wire_free = 0.0
        self.size = 0
        self.received = 0
        self.busy_since: float | None = None
        self.stretches: list[float] = []

    # ---- the drive (firmware/app/update.c's answers) ----
    def _to_host(self, at: float, name: str, signals: dict[str, int]) -> None:
        self.drive_q.append((at, self.ids[name], self.db.get_message_by_name(name).encode(signals)))

    def _ack(self, at: float, op: int, result: int = 0) -> None:
        self._to_host(at, "UpdateAck", {"Op": op, "Result": result, "Reason": 0, "Slot": 1, "Offset": self.received})

    def _info(self, at: float) -> None:
        self._to_host(at, "FirmwareInfo", {"Slot": self.running.slot, "Trial": 0, "Reason": 0, "ParamLayout": 0,
                                           "Version": self.running.version})

    def _drive_takes(self, at: float, fid: int, data: bytes) -> None:
        at += DRIVE_S
        if fid == self.ids["UpdateBegin"]:
            self.size = struct.unpack_from("<I", data)[0]
            self._ack(at, 0)
        elif fid == self.ids["UpdateData"]:
            if data[0] != (self.received // 7) & 0xFF:
                self._ack(at, 1, -9)
                return
            self.received += min(7, self.size - self.received)
            if self.received % (16 * 7) == 0 or self.received == self.size:
                self._ack(at, 1)
        elif fid == self.ids["UpdateEnd"]:
            if data[0] == 3:
                self._info(at)
            elif data[0] == 0:
                for k in range(6):
                    chunk = self.new.digest[6 * k:6 * k + 6].ljust(6, b"\0")
                    self._to_host(at, "UpdateHash", {"Index": k, "Bytes": int.from_bytes(chunk, "little")})
                self._ack(at, 2)
            elif data[0] == 2:
                self._ack(at, 4)
                self.running = self.new
                self._info(at)

    # ---- the wire ----
    def _run_until(self, t: float) -> None:
        """Put frames on the wire until t (or until one reaches the host)."""
        while not self.inbox:
            start = max(self.wire_free, self.clock.t)
            if start > t:
                self.clock.t = max(self.clock.t, t)
                return
            ready = [f for f in self.drive_q if f[0] <= start]
            if ready:
                f = min(ready, key=lambda f: f[1])
                self.drive_q.remove(f)
                self.wire_free = start + FRAME_S
                self.clock.t = self.wire_free
                self.inbox.append((f[1], f[2]))
            elif self.host_q:
                fid, data = self.host_q.pop(0)
                if fid == self.ids["UpdateData"] and self.busy_since is None:
                    self.busy_since = start
                self.wire_free = start + FRAME_S
                self._drive_takes(self.wire_free, fid, data)
            else:
                if self.busy_since is not None:  # nothing queued: the heartbeat would go out now
                    self.stretches.append(start - self.busy_since)
                    self.busy_since = None
                nxt = min((f[0] for f in self.drive_q), default=t)
                if nxt >= t:
                    self.clock.t = max(self.clock.t, t)
                    return
                self.clock.t = nxt

    def send(self, msg, timeout=None) -> None:  # noqa: ANN001 - python-can's signature
        self.host_q.append((msg.arbitration_id, bytes(msg.data)))

    def recv(self, timeout=None):  # noqa: ANN001 - python-can's signature
        import can

        self._run_until(self.clock.t + (timeout or 0.0))
        if self.inbox:
            fid, data = self.inbox.pop(0)
            return can.Message(arbitration_id=fid, data=data, is_extended_id=False)
        return None


@pytest.fixture(scope="module")
def images():
    key = Ed25519PrivateKey.generate()
    return [im.sign(bytes(range(256)) * 256, key, board_id=0x04050001, version=im.parse_version(v),
                    param_layout=0x11, load_address=im.SLOT_LOAD_ADDRESS[slot])
            for slot, v in ((0, "1.0.0"), (1, "2.0.0"))]


def run(images, monkeypatch):
    clock = Clock()
    monkeypatch.setattr(flash, "time", types.SimpleNamespace(monotonic=clock))
    bus = SimBus(clock, images[0], images[1])
    up = flash.DbcUpdate(NODE, images)
    flash.flash_dbc(bus, [up])  # type: ignore[arg-type]
    return up, bus


def test_the_bus_goes_idle_at_least_every_pause_period(images, monkeypatch):
    up, bus = run(images, monkeypatch)
    assert up.ok, up.error
    assert bus.received == len(images[1].to_bytes())
    longest = max(bus.stretches)
    print(f"64 KiB: {len(bus.stretches)} idle moments in the data, longest stretch {longest * 1e3:.1f} ms, "
          f"data in {(up.t_end - up.t_data):.3f} s (simulated clock)")
    # within one heartbeat period, a heartbeat waiting in the drive's mailbox gets out: the gap stays
    # under two periods, inside a consumer's window of three (docs/update.md)
    assert longest <= HEARTBEAT_PERIOD_S


def test_without_pauses_the_bus_is_never_idle(images, monkeypatch):
    period = flash.PAUSE_EVERY_S
    monkeypatch.setattr(flash, "PAUSE_EVERY_S", 1e9)
    up, bus = run(images, monkeypatch)
    assert up.ok, up.error
    assert max(bus.stretches) > 10 * period  # the simulation sees a saturated bus: one stretch, the whole data
