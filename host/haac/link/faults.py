"""Fault injection between the plant and the drive (HIL harness, lockstep).

``FaultLink`` wraps any Link (CanLink for HIL, SilLink for quick checks) and
corrupts the sensor stream the plant sends, deterministically (seeded): loss,
bursts, duplicates, reordering, delay, corrupted payloads, a frozen sensor, a
position jump. It knows what it broke, so a lockstep run does not wait for a
torque that cannot come (the step holds the previous torque, as a drive's
output would). The cases with their expected behaviour, and a run judged against
them, are haac.sim.faults. ``flood`` is the bus-level fault: seeded random frames
from a second node.
"""

import random
import time

from haac.proto import frames
from haac.proto import Codec, parse_fault
from haac.link.base import Link


class FaultLink(Link):
    """A Link that corrupts the sensor stream to the drive, deterministically (see the module).

    Parameters
    ----------
    base : haac.link.Link
        The link the frames go on to.
    loss, duplicate, corrupt : float
        Probability per sensor frame of its loss, a duplicate, one flipped payload bit.
    reorder, delay : float
        Probability per sensor set of its two frames swapped, of its arrival after the next set.
    burst : tuple of int, optional
        (first step, length) of a burst of lost sets.
    freeze_from : int, optional
        From this step on, the sensor values stay those of this step (the sequence goes on).
    jump_at : int, optional
        At this step, the position jumps by 1 rad.
    seed : int
        Seed of the faults.
    """
    def __init__(self, base, loss=0.0, burst=None, duplicate=0.0, reorder=0.0, delay=0.0, corrupt=0.0,
                 freeze_from=None, jump_at=None, seed=1):
        self.base = base
        self.rng = random.Random(seed)
        self.loss, self.burst, self.duplicate = loss, burst, duplicate
        self.reorder, self.delay, self.corrupt = reorder, delay, corrupt
        self.freeze_from, self.jump_at = freeze_from, jump_at
        self.step = -1
        self.set_frames = []
        self.held = []
        self.frozen = {}
        self.complete = True
        self.corrupted_now = False
        self.fault = None
        self.fault_torque = None
        self.peak_torque = 0.0
        self.nonzero_outside_run = 0
        self.counts = {"dropped": 0, "duplicated": 0, "reordered": 0, "delayed": 0, "corrupted": 0}
        self.codec = Codec() if jump_at is not None else None

    # the runner sends SensorJ1 then SensorJ2 each step; the set is handled
    # when its last frame is sent
    def send(self, fid, data):
        """Pass a frame on; a sensor set is collected and delivered faulted when complete.

        Parameters
        ----------
        fid : int
            The frame's identifier.
        data : bytes
            Its payload.
        """
        if fid not in frames.SENSOR_IDS:
            self.base.send(fid, data)
            return
        if fid == frames.SENSOR_IDS[0]:
            self.step += 1
        self.set_frames.append((fid, bytes(data)))
        if fid == frames.SENSOR_IDS[-1]:
            self._deliver_set()

    def _deliver_set(self):
        k = self.step
        out = []
        for fid, data in self.set_frames:
            if self.freeze_from is not None and k >= self.freeze_from:
                # the sensor stopped updating: values of the freeze step, new Seq
                self.frozen.setdefault(fid, data[:7])
                data = self.frozen[fid] + data[7:]
            if self.jump_at is not None and k >= self.jump_at and fid == frames.SENSOR_IDS[0]:
                msg = self.codec.by_id[fid]
                q = msg.get_signal_by_name("Q")
                raw = {name: int(v) for name, v in self.codec.decode(fid, data, scaling=False)[1].items()}
                raw["Q"] = min(raw["Q"] + round(1.0 / q.scale), round(q.maximum / q.scale))  # +1 rad
                data = self.codec.encode_raw(msg.name, **raw)[1]
            out.append((fid, data))
        self.set_frames = []
        complete = True
        burst = self.burst is not None and self.burst[0] <= k < self.burst[0] + self.burst[1]
        sent = []
        for fid, data in out:
            if burst or self.rng.random() < self.loss:
                self.counts["dropped"] += 1
                complete = False
                continue
            if self.rng.random() < self.corrupt:
                b = bytearray(data)
                i = self.rng.randrange(7)  # payload bytes (the sequence byte stays)
                b[i] ^= 1 << self.rng.randrange(8)
                data = bytes(b)
                self.counts["corrupted"] += 1
            sent.append((fid, data))
            if self.rng.random() < self.duplicate:
                sent.append((fid, data))
                self.counts["duplicated"] += 1
        if len(sent) >= 2 and self.rng.random() < self.reorder:
            sent[0], sent[1] = sent[1], sent[0]
            self.counts["reordered"] += 1
        self.corrupted_now = any(d != o for (_, d), (_, o) in zip(sent, out)) if len(sent) == len(out) else True
        late, self.held = self.held, []
        if complete and self.rng.random() < self.delay:
            # this set arrives after the next one: stale by then, dropped
            self.held = sent
            self.counts["delayed"] += 1
            complete = False
            sent = []
        for fid, data in sent + late:
            self.base.send(fid, data)
        self.complete = complete

    def torque_expected(self):
        """Whether the set just sent reached the drive whole (see Link.torque_expected)."""
        if self.complete and self.corrupted_now:
            return None  # the drive may drop a corrupted frame
        return self.complete

    def recv(self, timeout_s):
        """The next frame, noting the drive's fault code, fault torque and peak torque."""
        f = self.base.recv(timeout_s)
        if f is not None and len(f[1]) == 8:  # the drive's frames are 8 bytes; others are foreign
            if f[0] == frames.DRIVE_FAULT_ID and self.fault is None:
                self.fault = parse_fault(f[1])["code"]
            elif f[0] == frames.TORQUE_ID:
                t = frames.decode_torque(f[1])
                self.peak_torque = max(self.peak_torque, abs(t[0]), abs(t[1]))
                if t[3] != 2 and (t[0] != 0.0 or t[1] != 0.0):
                    self.nonzero_outside_run += 1
                if t[3] == 3:
                    self.fault_torque = (t[0], t[1])
        return f

    def advance(self):
        """One control period has passed (passed on to the wrapped link)."""
        self.base.advance()

    def close(self):
        """Close the wrapped link."""
        self.base.close()


def flood(iface, gap_s=0.001, seed=1, count=None, ids=None, sent_counter=None):
    """Send random standard frames on ``iface`` (random id, length 0-8, data), like cangen's
    random mode but seeded.

    A node impersonating the drive is a bus-level attack CAN cannot stop, and not what a flood
    test of the drive measures: by default no id of the drive's own outputs is drawn, so that
    what the host receives under those ids is the drive's.

    Parameters
    ----------
    iface : str
        The SocketCAN interface.
    gap_s : float
        Seconds between frames.
    seed : int
        Seed of ids, lengths and data.
    count : int, optional
        Frames to send (forever when None).
    ids : iterable of int, optional
        The ids drawn from (default every standard id but frames.DRIVE_TX_IDS).
    sent_counter : multiprocessing.Value, optional
        Counts the frames sent, for a caller in another process.
    """
    import can
    rng = random.Random(seed)
    if ids is None:
        ids = [i for i in range(0x800) if i not in frames.DRIVE_TX_IDS]
    ids = list(ids)
    sent = 0
    with can.Bus(interface="socketcan", channel=iface, receive_own_messages=False) as bus:
        while count is None or sent < count:
            n = rng.randrange(9)
            msg = can.Message(arbitration_id=rng.choice(ids), is_extended_id=False,
                              data=bytes(rng.randrange(256) for _ in range(n)))
            try:
                bus.send(msg)
            except can.CanError:
                pass  # tx queue full: a flood drops frames
            else:
                sent += 1
                if sent_counter is not None:
                    sent_counter.value = sent
            if gap_s > 0:
                time.sleep(gap_s)
    return sent
