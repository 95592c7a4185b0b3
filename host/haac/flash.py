"""Firmware update over CAN, the host's side: the DBC protocol's transfer (docs/update.md).

One :class:`DbcUpdate` per drive, all driven by :func:`flash_dbc` from one thread on one bus:
query the running image (FirmwareInfo), send the image linked for the other slot (UpdateBegin,
UpdateData in a window of acknowledgements, resuming where the drive stopped; at least every
:data:`PAUSE_EVERY_S` the host stops at an acknowledged offset until the drive has acknowledged all it sent,
so the bus goes idle and the drives' heartbeats, whose identifiers lose arbitration to UpdateData,
go out), verify (the drive's
UpdateHash must be the image's SHA-256, its UpdateAck the check's result), activate (the drive
resets into the new image) and wait until the new image reports its version, confirmed. Any refusal
ends that drive's update with the drive's reason.

With ``broadcast`` several drives that take the same image (the same target slot) form a
:class:`DbcGroup`: one stream of UpdateGroupData for all of them (docs/update.md "The group transfer").
"""

from __future__ import annotations

import dataclasses
import enum
import struct
import time
from collections.abc import Callable, Sequence

import can

from haac import image as im
from haac.errors import HaacError
from haac.proto import codec, layout

BYTES_PER_FRAME = 7
WINDOW_FRAMES = 32
ACK_EVERY_FRAMES = 16  # the drive acknowledges at every multiple of this many frames (firmware/app/update.h)
PAUSE_EVERY_S = 0.05  # the longest stretch of data before a pause (the heartbeat's period is 0.1 s)
ERASE_TIMEOUT_S = 10.0
ACK_TIMEOUT_S = 0.5
VERIFY_TIMEOUT_S = 5.0
BOOT_TIMEOUT_S = 15.0
STALL_TIMEOUT_S = 15.0  # no new byte acknowledged for this long: the drive is gone
HOST_GAP_S = 0.5  # a turn of the host's loop longer than this: the host did not run, the time is not the drives'
NO_SLOT = 255
FLAG_GROUP = 0x01  # UpdateBegin Flags bit 0: the drive also takes UpdateGroupData (firmware/app/update.h)
GROUP_BEHIND_FRAMES = 128  # a drive in group mode ignores a frame up to this far behind its own (update.h)

_OP_BEGIN, _OP_DATA, _OP_VERIFY, _OP_ABORT, _OP_ACTIVATE = range(5)
_END_VERIFY, _END_ABORT, _END_ACTIVATE, _END_INFO = range(4)


class FlashError(HaacError):
    """An update that did not complete: the message names the node and the drive's reason."""

    exit_code = 1


class Phase(enum.Enum):
    """Where one drive's update is."""

    QUERY = "query"
    READY = "ready"  # the image chosen; UpdateBegin waits until the groups are formed
    ERASE = "erase"
    DATA = "data"
    VERIFY = "verify"
    ACTIVATE = "activate"
    BOOT = "boot"
    DONE = "done"
    FAILED = "failed"


@dataclasses.dataclass
class FirmwareInfo:
    """A drive's FirmwareInfo frame."""

    slot: int
    trial: bool
    reason: int
    param_layout: int
    version: int

    def text(self) -> str:
        """``slot A, version 1.2.3, confirmed`` and the like."""
        slot = "AB"[self.slot] if self.slot in (0, 1) else "none"
        return (f"slot {slot}, version {im.version_text(self.version)}, "
                f"{codec.choice_name('FirmwareInfo', 'Reason', self.reason)}")


def data_frame(seq: int, chunk: bytes) -> bytes:
    """UpdateData's payload: Seq, then up to seven bytes of the image (the DBC's layout).

    Parameters
    ----------
    seq : int
        The frame's sequence number (its low byte is sent).
    chunk : bytes
        Up to seven bytes of the image.
    """
    return bytes([seq & 0xFF]) + chunk


def send_window(bus: can.BusABC, ident: int, payload: bytes, next_frame: int, limit: int, acked: int) -> int:
    """Send data frames of `payload` on `ident` from `next_frame` while the window allows.

    Parameters
    ----------
    bus : can.BusABC
        The bus.
    ident : int
        The identifier: a node's UpdateData or the group's UpdateGroupData.
    payload : bytes
        The image's bytes.
    next_frame : int
        The first frame to send.
    limit : int
        No frame from this one on (a pause, or the end).
    acked : int
        The bytes acknowledged: at most :data:`WINDOW_FRAMES` frames beyond them are sent.

    Returns
    -------
    int
        The frame to send next (the interface's full queue stops the sending early).
    """
    while next_frame < limit and next_frame * BYTES_PER_FRAME - acked < WINDOW_FRAMES * BYTES_PER_FRAME:
        o = next_frame * BYTES_PER_FRAME
        try:
            bus.send(can.Message(arbitration_id=ident, data=data_frame(next_frame, payload[o:o + BYTES_PER_FRAME]),
                                 is_extended_id=False), timeout=1.0)
        except can.CanOperationError:
            break  # the interface's queue is full: later
        next_frame += 1
    return next_frame


class DbcUpdate:
    """One drive's update on the DBC protocol (a state machine fed with frames and time).

    Parameters
    ----------
    node : int
        The drive's node-ID.
    images : sequence of Image
        The images of the .himg file; the one linked for the slot the drive does not run is sent.
    allow_downgrade : bool
        Ask the drive to take an older version (FLAG_ALLOW_DOWNGRADE at UpdateEnd).
    """

    def __init__(self, node: int, images: Sequence[im.Image], *, allow_downgrade: bool = False) -> None:
        self.node = node
        self.images = list(images)
        self.allow_downgrade = allow_downgrade
        db = codec.load_db()
        self.ids = {name: layout.frame_id(name, node, db) for name in
                    ("UpdateBegin", "UpdateData", "UpdateEnd", "UpdateAck", "UpdateHash", "FirmwareInfo")}
        self._msg = {name: db.get_message_by_name(name) for name in self.ids}
        self.group_id = layout.frame_id("UpdateGroupData", node, db)
        self.phase = Phase.QUERY
        self.hold = False  # stop in READY after the query (flash_dbc forms the groups)
        self.group: DbcGroup | None = None
        self.frames_sent = 0  # data frames sent on this node's own UpdateData
        self.error: str | None = None
        self.info: FirmwareInfo | None = None
        self.before: FirmwareInfo | None = None
        self.image: im.Image | None = None
        self.payload = b""
        self.acked = 0
        self.next_frame = 0
        self.stop_frame: int | None = None  # a pause: no frame from this one on until all are acknowledged
        self.hash = bytearray(36)
        self.hash_seen = 0
        self.verified = False  # the drive's UpdateAck(Verify) said OK
        self.deadline = 0.0
        self.last_progress = 0.0
        self.last_advance = 0.0
        self.resumes = 0
        self.t_start = 0.0
        self.t_data = 0.0
        self.t_end = 0.0
        self.group_frames: int | None = None  # the frames of the group stream it took (set by the group)
        self.group_size = 0
        self.last_rx = 0.0  # when a frame of this node's update came in
        self.last_ack = ""  # the last UpdateAck, for the stall message
        self.longest_turn_s = 0.0  # the host loop's longest turn (set by flash_dbc), for the stall message
        self.lag_s = 0.0  # the longest time a frame waited in the host's socket (set by flash_dbc), likewise

    # ---- frames out ----
    def _send(self, bus: can.BusABC, name: str, data: bytes) -> None:
        bus.send(can.Message(arbitration_id=self.ids[name], data=data, is_extended_id=False), timeout=1.0)

    def _end(self, bus: can.BusABC, op: int, flags: int = 0) -> None:
        self._send(bus, "UpdateEnd", self._msg["UpdateEnd"].encode({"Op": op, "Flags": flags}))

    def _begin(self, bus: can.BusABC) -> None:
        assert self.image is not None  # chosen before the transfer begins
        self._send(bus, "UpdateBegin", self._msg["UpdateBegin"].encode(
            {"Size": len(self.payload), "ImageId": struct.unpack_from("<I", self.image.digest)[0],
             "Flags": FLAG_GROUP if self.group is not None else 0}))

    def begin_transfer(self, bus: can.BusABC, now: float) -> None:
        """Send UpdateBegin (with the Group flag when in a group): the drive erases, then acks.

        Parameters
        ----------
        bus : can.BusABC
            The bus.
        now : float
            time.monotonic() now, s.
        """
        self.phase = Phase.ERASE
        self._begin(bus)
        self.deadline = now + ERASE_TIMEOUT_S

    def leave_group(self, bus: can.BusABC) -> None:
        """Go on with this node's own UpdateData: UpdateBegin again without the Group flag (a resume).

        Parameters
        ----------
        bus : can.BusABC
            The bus.
        """
        if self.group is not None:
            self.group.members.remove(self)
            self.group = None
            self.group_frames = None
            self._begin(bus)

    @property
    def stream_frames(self) -> int:
        """Data frames sent on the stream this drive took: its group's, or its own."""
        return self.group_frames if self.group_frames is not None else self.frames_sent

    def _stall(self, now: float, more: str = "") -> str:
        heard = f"{now - self.last_rx:.1f} s ago ({self.last_ack or 'no UpdateAck'})" if self.last_rx else "never"
        return (f"no progress at byte {self.acked} of {len(self.payload)} for {STALL_TIMEOUT_S:.0f} s "
                f"({self.resumes} resumes{more}; sent up to byte {self.next_frame * BYTES_PER_FRAME}; "
                f"last heard {heard}; the host's longest turn {self.longest_turn_s:.2f} s, "
                f"a frame waited up to {self.lag_s:.2f} s in its socket)")

    def credit(self, gap_s: float) -> None:
        """Move this drive's time-outs on by `gap_s`: the host did not run (nor read the bus) that long.

        Parameters
        ----------
        gap_s : float
            How long the host's loop was away, s.
        """
        self.deadline += gap_s
        self.last_progress += gap_s
        self.last_advance += gap_s

    def _fail(self, why: str) -> None:
        self.phase = Phase.FAILED
        self.error = f"node {self.node}: {why}"

    def start(self, bus: can.BusABC, now: float) -> None:
        """Ask the drive for its running image.

        Parameters
        ----------
        bus : can.BusABC
            The bus.
        now : float
            time.monotonic() now, s.
        """
        self.t_start = now
        self._end(bus, _END_INFO)
        self.deadline = now + 2.0

    # ---- frames in ----
    def on_frame(self, bus: can.BusABC, msg: can.Message, now: float) -> None:
        """Take one frame addressed to this node's update (others are ignored).

        Parameters
        ----------
        bus : can.BusABC
            The bus (for the frames the answer sends).
        msg : can.Message
            The frame.
        now : float
            time.monotonic() now, s.
        """
        fid = msg.arbitration_id
        self.last_rx = now
        if fid == self.ids["FirmwareInfo"]:
            d = codec.decode(self._msg["FirmwareInfo"], bytes(msg.data), scaling=False)
            self.info = FirmwareInfo(int(d["Slot"]), bool(d["Trial"]), int(d["Reason"]), int(d["ParamLayout"]),
                                     int(d["Version"]))
            self._on_info(bus, now)
        elif fid == self.ids["UpdateAck"]:
            d = codec.decode(self._msg["UpdateAck"], bytes(msg.data), scaling=False)
            self._on_ack(bus, int(d["Op"]), int(d["Result"]), int(d["Reason"]), int(d["Offset"]), now)
        elif fid == self.ids["UpdateHash"] and self.phase == Phase.VERIFY:
            d = codec.decode(self._msg["UpdateHash"], bytes(msg.data), scaling=False)
            k = int(d["Index"])
            if 0 <= k < 6:
                self.hash[6 * k:6 * k + 6] = int(d["Bytes"]).to_bytes(6, "little")
                self.hash_seen |= 1 << k
                self._after_verify(bus, now)

    def _on_info(self, bus: can.BusABC, now: float) -> None:
        assert self.info is not None
        if self.phase == Phase.QUERY:
            self.before = self.info
            if self.info.trial:
                self._fail(f"the running image ({self.info.text()}) is on trial: it must confirm first")
                return
            target = 0 if self.info.slot == 1 else 1
            found = [i for i in self.images if i.slot == target]
            if not found:
                self._fail(f"the drive runs slot {'AB'[1 - target]}: the file has no image linked for slot "
                           f"{'AB'[target]}")
                return
            self.image = found[0]
            self.payload = self.image.to_bytes()
            if self.hold:
                self.phase = Phase.READY
            else:
                self.begin_transfer(bus, now)
        elif self.phase == Phase.BOOT and self.image is not None:
            if self.info.reason not in (0, 1):
                self._fail(f"after the reset: {self.info.text()}")
            elif self.info.version == self.image.version and self.info.slot == self.image.slot and not self.info.trial:
                self.phase = Phase.DONE
                self.t_end = now

    def _reason(self, result: int, reason: int) -> str:
        r = codec.choice_name("UpdateAck", "Result", result)
        return r if reason == 0 else f"{r}, {codec.choice_name('UpdateAck', 'Reason', reason)}"

    def _on_ack(self, bus: can.BusABC, op: int, result: int, reason: int, offset: int, now: float) -> None:
        self.last_ack = f"op {op} result {result} offset {offset}"
        if op == _OP_BEGIN and self.phase in (Phase.ERASE, Phase.DATA):
            if result != 0 and self.group is not None and self.phase == Phase.ERASE:
                self.leave_group(bus)  # a drive without the group transfer reads Flags as Size: per node then
                return
            if result != 0:
                self._fail(f"UpdateBegin refused: {self._reason(result, reason)}")
                return
            if self.phase == Phase.ERASE:
                self.t_data = now
                self.last_advance = now
            self.phase = Phase.DATA
            self.acked = offset
            self.next_frame = offset // BYTES_PER_FRAME
            self.last_progress = now
        elif op == _OP_DATA and self.phase == Phase.DATA:
            if result == 0:
                if offset > self.acked:
                    self.acked = offset
                    self.last_progress = now
                    self.last_advance = now
            elif result == -9:  # EProto: a frame out of sequence, resend from offset
                self.acked = offset
                self.next_frame = offset // BYTES_PER_FRAME
            else:
                self._fail(f"data refused: {self._reason(result, reason)}")
                return
            if self.acked >= len(self.payload):
                self.phase = Phase.VERIFY
                self.hash_seen = 0
                self.verified = False
                self._end(bus, _END_VERIFY, im.FLAG_ALLOW_DOWNGRADE if self.allow_downgrade else 0)
                self.deadline = now + VERIFY_TIMEOUT_S
        elif op == _OP_VERIFY and self.phase == Phase.VERIFY:
            if result != 0:
                self._fail(f"the drive refused the image: {self._reason(result, reason)}")
                return
            self.verified = True
            self._after_verify(bus, now)
        elif op == _OP_ACTIVATE and self.phase == Phase.ACTIVATE:
            if result != 0:
                self._fail(f"activate refused: {self._reason(result, reason)}")
                return
            self.phase = Phase.BOOT
            self.deadline = now + BOOT_TIMEOUT_S

    def _after_verify(self, bus: can.BusABC, now: float) -> None:
        # the hash's last frames may follow the ack: a controller that sends by identifier sends 0x3F0 first
        if self.phase != Phase.VERIFY or not self.verified or self.hash_seen != 0x3F:
            return
        if self.image is None or bytes(self.hash[:32]) != self.image.digest:
            self._fail("the slot's SHA-256 read back is not the image's")
            return
        self.phase = Phase.ACTIVATE
        self._end(bus, _END_ACTIVATE)
        self.deadline = now + 2.0

    # ---- time ----
    @property
    def paused(self) -> bool:
        """Whether this drive lets the bus go idle: not sending data, or all it sent acknowledged at a pause."""
        if self.phase != Phase.DATA:
            return True
        if self.group is not None:
            return self.group.paused
        return self.stop_frame is not None and self.acked >= min(self.stop_frame * BYTES_PER_FRAME, len(self.payload))

    def resume(self) -> None:
        """End a pause."""
        self.stop_frame = None

    def pump(self, bus: can.BusABC, now: float, pause: bool = False) -> int:
        """Send what the window allows; handle time-outs. The number of data frames sent.

        Parameters
        ----------
        bus : can.BusABC
            The bus.
        now : float
            The time (``time.monotonic``).
        pause : bool
            Stop at the next offset the drive acknowledges until :meth:`resume`.

        Returns
        -------
        int
            The number of data frames sent.
        """
        sent = 0
        if self.phase == Phase.DATA and self.group is not None:
            total = len(self.payload)
            if now - self.last_advance > STALL_TIMEOUT_S:
                self._fail(self._stall(now, "; left the group"))
                return 0
            if now - self.last_progress > ACK_TIMEOUT_S and self.acked < min(self.next_frame * BYTES_PER_FRAME, total):
                self.resumes += 1  # frames of the group it has not acknowledged for 0.5 s: where is it?
                self.last_progress = now
                self._begin(bus)
        elif self.phase == Phase.DATA:
            total = len(self.payload)
            frames = -(-total // BYTES_PER_FRAME)
            if pause and self.stop_frame is None:
                self.stop_frame = min(-(-self.next_frame // ACK_EVERY_FRAMES) * ACK_EVERY_FRAMES, frames)
            limit = frames if self.stop_frame is None else self.stop_frame
            before = self.next_frame
            self.next_frame = send_window(bus, self.ids["UpdateData"], self.payload, self.next_frame, limit, self.acked)
            sent = self.next_frame - before
            self.frames_sent += sent
            if now - self.last_advance > STALL_TIMEOUT_S:
                self._fail(self._stall(now))
                return sent
            if now - self.last_progress > ACK_TIMEOUT_S and not self.paused:
                self.resumes += 1
                self.last_progress = now
                self._begin(bus)  # resume: the drive answers with the offset it has
        elif self.phase in (Phase.QUERY, Phase.ERASE, Phase.VERIFY, Phase.ACTIVATE, Phase.BOOT) and now > self.deadline:
            what = {Phase.QUERY: "no FirmwareInfo (is the node there, on the DBC protocol, with updates?)",
                    Phase.ERASE: "no answer to UpdateBegin", Phase.VERIFY: ("the slot's SHA-256 read back is incomplete" if self.verified
                                   else "no answer to UpdateEnd(Verify)"),
                    Phase.ACTIVATE: "no answer to UpdateEnd(Activate)",
                    Phase.BOOT: "the new image did not report its version, confirmed"}[self.phase]
            if self.phase == Phase.BOOT and self.info is not None:
                what += f" (last: {self.info.text()})"
            self._fail(what)
        return sent

    @property
    def done(self) -> bool:
        """Finished, either way."""
        return self.phase in (Phase.DONE, Phase.FAILED)

    @property
    def ok(self) -> bool:
        """Whether the new image runs, confirmed."""
        return self.phase == Phase.DONE


class DbcGroup:
    """Several drives that take one stream of UpdateGroupData (the same image, the same slot).

    The stream's window advances when every drive of the group has acknowledged; a drive's EProto
    or resumed offset rewinds it to that drive (the others ignore what they have); a drive that
    fails (no progress) leaves it and the others go on. Each drive keeps its own UpdateBegin,
    acknowledgements, verify and activate (:class:`DbcUpdate`).

    Parameters
    ----------
    members : sequence of DbcUpdate
        The drives, each with the same image chosen (phase READY).
    """

    def __init__(self, members: Sequence[DbcUpdate]) -> None:
        self.members = list(members)
        for m in self.members:
            m.group = self
            m.group_size = len(self.members)
        self.payload = self.members[0].payload
        self.id = self.members[0].group_id
        self.next_frame: int | None = None
        self.stop_frame: int | None = None
        self.frames_sent = 0

    @property
    def active(self) -> list[DbcUpdate]:
        """The members taking data now."""
        return [m for m in self.members if m.phase == Phase.DATA]

    @property
    def waiting(self) -> bool:
        """Whether a member still erases (the stream starts when all are ready)."""
        return any(m.phase in (Phase.READY, Phase.ERASE) for m in self.members)

    @property
    def paused(self) -> bool:
        """Not sending, or every member acknowledged all up to the pause."""
        act = self.active
        if not act or self.waiting:
            return True
        end = min((self.stop_frame or 0) * BYTES_PER_FRAME, len(self.payload))
        return self.stop_frame is not None and all(m.acked >= end for m in act)

    def resume(self) -> None:
        """End a pause."""
        self.stop_frame = None

    def pump(self, bus: can.BusABC, now: float, pause: bool = False) -> int:
        """Send what the group's window allows. The number of frames sent.

        Parameters
        ----------
        bus : can.BusABC
            The bus.
        now : float
            The time (``time.monotonic``).
        pause : bool
            Stop at the next acknowledged offset until :meth:`resume`.
        """
        if self.waiting or not self.active:
            return 0
        if self.next_frame is None:  # the start: drives that resumed far ahead go on alone (Seq is mod 256)
            start = min(m.next_frame for m in self.active)
            for m in self.active:
                if m.next_frame - start > GROUP_BEHIND_FRAMES // 2:
                    m.leave_group(bus)
            self.next_frame = start
        act = self.active
        if not act:
            return 0
        self.next_frame = min([self.next_frame] + [m.next_frame for m in act])  # a drive's EProto or resume
        total = len(self.payload)
        frames = -(-total // BYTES_PER_FRAME)
        if pause and self.stop_frame is None:
            self.stop_frame = min(-(-self.next_frame // ACK_EVERY_FRAMES) * ACK_EVERY_FRAMES, frames)
        limit = frames if self.stop_frame is None else self.stop_frame
        before = self.next_frame
        self.next_frame = send_window(bus, self.id, self.payload, self.next_frame, limit, min(m.acked for m in act))
        sent = self.next_frame - before
        self.frames_sent += sent
        for m in self.members:
            m.group_frames = self.frames_sent
            if m.phase == Phase.DATA:
                m.next_frame = self.next_frame
        return sent


def flash_dbc(bus: can.BusABC, updates: Sequence[DbcUpdate],
              progress: Callable[[int, int], None] | None = None, *, broadcast: bool = False) -> list[DbcGroup]:
    """Run the updates in parallel on `bus` until each is done or failed (no exception).

    At least every :data:`PAUSE_EVERY_S` all of them pause together until every frame sent is
    acknowledged: the bus goes idle and the heartbeats go out.

    Parameters
    ----------
    bus : can.BusABC
        The drives' bus.
    updates : sequence of DbcUpdate
        One per drive; each holds its outcome.
    progress : callable, optional
        Called as ``progress(bytes acknowledged, bytes in all)`` as the updates go.
    broadcast : bool
        Once every drive has answered the query, the largest set of drives (two or more) that take
        the same image forms a :class:`DbcGroup` with one UpdateGroupData stream; the others (another
        slot) get their own streams as without it. Only one group: its identifier is every node's.

    Returns
    -------
    list of DbcGroup
        The group formed (empty without `broadcast` or with fewer than two drives of one image).
    """
    by_id = {fid: u for u in updates for fid in u.ids.values()}
    now = time.monotonic()
    for u in updates:
        u.hold = broadcast
        u.start(bus, now)
    groups: list[DbcGroup] = []
    formed = not broadcast
    last_pause = now
    while not all(u.done for u in updates):
        turn_s = time.monotonic() - now
        now = time.monotonic()
        for u in updates:
            u.longest_turn_s = max(u.longest_turn_s, turn_s)
            if turn_s > HOST_GAP_S:  # a stopped host (a loaded machine, a suspended laptop) fails no drive
                u.credit(turn_s - HOST_GAP_S)  # a turn still counts up to HOST_GAP_S: a slow host gives up too
        if not formed and not any(u.phase == Phase.QUERY for u in updates):
            formed = True
            ready = [u for u in updates if u.phase == Phase.READY]
            by_image: dict[bytes, list[DbcUpdate]] = {}
            for u in ready:
                by_image.setdefault(u.payload, []).append(u)
            biggest = max(by_image.values(), key=len, default=[])
            if len(biggest) >= 2:
                groups.append(DbcGroup(biggest))
            for u in ready:
                u.begin_transfer(bus, now)
        pause = now - last_pause >= PAUSE_EVERY_S
        if pause and all(u.paused for u in updates if not u.done) and all(g.paused for g in groups):
            for u in updates:
                u.resume()
            for g in groups:
                g.resume()
            last_pause = now
            pause = False
        for u in updates:
            if not u.done:
                u.pump(bus, now, pause)
        for g in groups:
            g.pump(bus, now, pause)
        msg = bus.recv(timeout=0.002)
        while msg is not None:
            if msg.timestamp:
                lag_s = time.time() - msg.timestamp
                for u in updates:
                    u.lag_s = max(u.lag_s, lag_s)
            got = by_id.get(msg.arbitration_id)
            if got is not None and not got.done and not msg.is_error_frame:
                got.on_frame(bus, msg, time.monotonic())
            msg = bus.recv(timeout=0.0)
        if progress is not None:
            done_b = sum(u.acked if u.phase != Phase.DONE else len(u.payload) for u in updates)
            all_b = sum(max(len(u.payload), 1) for u in updates)
            progress(done_b, all_b)
    return groups

