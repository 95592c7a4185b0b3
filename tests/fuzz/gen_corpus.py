#!/usr/bin/env python3
"""Write the seed corpus of tests/fuzz/fuzz_drive.c (`make fuzz-corpus`).

Each seed is a short, meaningful session in the harness's input format
(header comment of fuzz_drive.c, docs/fuzzing.md): boot options, then
operations. The files are small (< 512 bytes) and deterministic; the
committed tests/fuzz/corpus/ is exactly this script's output: seed-* and the
inputs that once made the harness fail (regress-*, see REGRESSIONS).
"""

import struct
import sys
from pathlib import Path

OP_FRAME, OP_TICKS, OP_SENSOR, OP_COMMAND, OP_PARAM, OP_TRAJ, OP_ACCEL, OP_RUN, OP_EXCHANGE, OP_TXFAIL = range(10)
ENABLE, DISABLE, CLEAR, SELECT, START_STREAM, STOP_STREAM, START_ACCEL, STOP_ACCEL, STORE, RESTORE = range(1, 11)
NODE_STRIDE = 0x2C  # haac.dbc's NodeIdStride: node 2's identifiers are node 1's + this
HAAC, PDAC, SMAC = 0, 1, 2
ARM2, ARM2P, RIG1 = 0, 1, 2
PERIODS = [1250, 1000, 625, 500, 250, 100, 99, 1251]
HEARTBEATS = [100, 10, 1, 1000]


PLAUSIBILITY = ["default", "off", "tight", "jump-only"]


def header(q16=False, sensor_sync=False, kind=HAAC, production=False, model=ARM2, plausibility="default",
           comm_timeout=10, period_us=1250, heartbeat_ms=100, wall_timeout=False):
    c0 = (int(q16) | int(sensor_sync) << 1 | kind << 2 | int(production) << 4 | model << 5
          | int(wall_timeout) << 7)
    c2 = PERIODS.index(period_us) | HEARTBEATS.index(heartbeat_ms) << 3 | PLAUSIBILITY.index(plausibility) << 5
    return bytes([c0, comm_timeout - 1, c2])


def cmd(c, arg=0, value=0):
    return bytes([OP_COMMAND, c, arg]) + struct.pack("<I", value)


def param(pid, index, value):
    return bytes([OP_PARAM, pid, index]) + struct.pack("<f", value)


def traj(joint, field, value):
    return bytes([OP_TRAJ, joint, field]) + struct.pack("<f", value)


def run(n, amp=64, freq=4):
    return bytes([OP_RUN, (n - 1) % 64, amp, freq - 1])


def ticks(n):
    return bytes([OP_TICKS, (n - 1) % 128])


def sensor(q1, qd1, q2, qd2, seq=None, skip_j1=False, skip_j2=False, j2_first=False, scale=0):
    flags = int(skip_j1) | int(skip_j2) << 1 | int(j2_first) << 2 | int(seq is None) << 3 | scale << 4
    return bytes([OP_SENSOR, flags, seq or 0]) + struct.pack("<hhhh", q1, qd1, q2, qd2)


def accel(seq, ug):
    return bytes([OP_ACCEL]) + struct.pack("<Hi", seq, ug)


def frame(sel, dlc, data=b"", raw_id=None):
    out = bytes([OP_FRAME, sel, dlc]) + data.ljust(8, b"\0")[:8]
    if raw_id is not None:
        out += struct.pack("<H", raw_id)
    return out


def txfail(n, overflow=False):
    """The next n (1..8) Heartbeat sends fail with EIO (or EOVERFLOW)."""
    return bytes([OP_TXFAIL, (n - 1) | (0x80 if overflow else 0)])


def exchange(tick, records, max_out=16):
    out = bytes([OP_EXCHANGE, int(tick), len(records), max_out])
    for fid, data in records:
        out += struct.pack("<II", fid, len(data)) + data.ljust(8, b"\0")[:8]
    return out


def sensor_data(q_q16, qdot_q16, seq):
    raw = (qdot_q16 // 4) & 0xFFFFFF
    return struct.pack("<i", q_q16) + raw.to_bytes(3, "little") + bytes([seq])


SEEDS = {
    # the main path in each numeric backend and sync mode
    "run-f32-tick-haac": header() + cmd(ENABLE) + run(64) + run(64) + cmd(DISABLE),
    "run-q16-tick-haac": header(q16=True) + cmd(ENABLE) + run(64) + cmd(DISABLE),
    "run-f32-sensor-prod": header(sensor_sync=True, production=True) + cmd(ENABLE) + run(64, amp=200, freq=16)
    + cmd(DISABLE),
    "run-q16-sensor-prod": header(q16=True, sensor_sync=True, production=True) + cmd(ENABLE)
    + run(64, amp=255, freq=32) + cmd(DISABLE),
    "run-pdac-smac": header(kind=PDAC, production=True) + cmd(ENABLE) + run(32) + cmd(DISABLE)
    + cmd(SELECT, SMAC, 1) + cmd(ENABLE) + run(32) + cmd(DISABLE),
    "run-rig1": header(model=RIG1, kind=HAAC, production=True, sensor_sync=True) + traj(0, 1, 0.0)
    + traj(0, 5, 2.0) + cmd(ENABLE) + run(48) + traj(0, 5, -1.0) + run(16) + cmd(DISABLE),
    "run-arm2-printed-q16": header(q16=True, model=ARM2P, kind=SMAC) + cmd(ENABLE) + run(32) + cmd(DISABLE),
    # sensor sets by hand: both orders, partial, stale, duplicate, out of range
    "sensor-sets": header(sensor_sync=True, plausibility="off") + cmd(ENABLE) + sensor(100, 0, 10, 0, seq=1)
    + sensor(110, 5, 12, 1, seq=2, j2_first=True) + sensor(120, 5, 14, 1, seq=2)
    + sensor(130, 5, 16, 1, seq=3, skip_j2=True) + sensor(140, 5, 18, 1, seq=4)
    + sensor(1, 1, 1, 1, seq=0) + sensor(30000, 30000, 30000, 30000, seq=5, scale=2) + ticks(5) + cmd(DISABLE),
    "sensor-tick-sync": header(comm_timeout=20, plausibility="jump-only") + cmd(ENABLE) + sensor(100, 0, 10, 0) + ticks(1)
    + sensor(101, 0, 10, 0) + sensor(102, 0, 10, 0) + ticks(2) + sensor(200, 0, 20, 0, scale=1) + ticks(1),
    # watchdog: timeout, fault latched, ClearFault, Enable again
    "watchdog-clear": header(sensor_sync=True, comm_timeout=5) + cmd(ENABLE) + run(4) + ticks(8) + cmd(ENABLE)
    + cmd(DISABLE) + cmd(CLEAR) + cmd(ENABLE) + run(8) + cmd(DISABLE),
    "sensor-jump": header(sensor_sync=True) + cmd(ENABLE) + sensor(0, 0, 0, 0, seq=1)
    + sensor(8000, 0, 0, 0, seq=2) + cmd(CLEAR) + cmd(ENABLE) + sensor(5, 0, 5, 0, seq=1) + ticks(2),
    "sensor-frozen-tight": header(plausibility="tight", sensor_sync=True) + cmd(ENABLE)
    + sensor(5, 100, 5, 0, seq=1) + sensor(5, 100, 5, 0, seq=2) + sensor(5, 100, 5, 0, seq=3)
    + sensor(5, 100, 5, 0, seq=4) + sensor(5, 100, 5, 0, seq=5) + ticks(2),
    "sensor-checks-off-wall": header(plausibility="off", sensor_sync=True, wall_timeout=True, comm_timeout=3)
    + cmd(ENABLE) + sensor(0, 0, 0, 0, seq=1) + sensor(20000, 0, -20000, 0, seq=2, scale=1) + ticks(100)
    + sensor(0, 0, 0, 0, seq=3) + sensor(0, 0, 0, 0, seq=9) + cmd(CLEAR) + cmd(ENABLE) + run(8),
    # parameters: each id once in IDLE, then refused while running
    "params-idle": header() + b"".join(param(pid, 0, v) for pid, v in [
        (1, 1000.0), (2, 31.0), (3, 6.0), (4, 0.1), (5, 10.0), (6, 1.0), (7, 20.0), (8, 800.0), (9, 100.0),
        (10, 50.0), (11, 1000.0), (12, 150.0), (13, 4.0), (14, 2.0), (15, 0.2), (16, 0.5), (17, 300.0),
        (18, 1.0), (19, 30.0), (20, 100.0), (21, 2.0), (22, 100.0), (23, 300.0), (24, 1.0), (25, 0.2),
        (26, 0.4)]) + cmd(ENABLE) + run(32) + param(12, 0, 100.0) + cmd(DISABLE),
    "params-bad": header() + param(12, 0, float("nan")) + param(12, 0, float("inf")) + param(12, 9, 1.0)
    + param(0, 0, 1.0) + param(27, 0, 1.0) + param(1, 0, 99.0) + param(1, 0, 1000.5) + param(6, 0, 100.0)
    + param(7, 0, -100.0) + param(8, 1, -1.0) + param(19, 0, 5000.0) + cmd(ENABLE) + run(8),
    "torque-limit-prod": header(production=True, sensor_sync=True) + param(8, 0, 5.0) + param(8, 1, 0.0)
    + cmd(ENABLE) + run(64, amp=255, freq=64) + cmd(DISABLE) + param(2, 0, 0.0) + cmd(ENABLE) + run(16)
    + cmd(DISABLE),
    "period-change": header(period_us=1250) + param(1, 0, 100.0) + cmd(ENABLE) + run(16) + cmd(DISABLE)
    + param(1, 0, 500.0) + cmd(ENABLE) + run(16),
    # trajectory
    "traj-sets": header() + traj(0, 1, 0.5) + traj(1, 2, 2.0) + traj(0, 3, 1.0) + traj(1, 4, -0.5)
    + traj(0, 5, 0.1) + traj(2, 1, 1.0) + traj(0, 6, 1.0) + traj(0, 1, float("nan")) + traj(0, 2, 1000.0)
    + cmd(ENABLE) + run(16) + traj(0, 5, 0.3) + traj(0, 1, 0.2) + run(8) + cmd(DISABLE),
    # commands: every command, unknown ones, in each state
    "commands": header() + cmd(START_STREAM, 0, 1) + cmd(ENABLE) + run(8) + cmd(START_STREAM, 0, 3) + run(8)
    + cmd(STOP_STREAM) + cmd(SELECT, 1, 0) + cmd(CLEAR) + cmd(0) + cmd(9) + cmd(255) + cmd(DISABLE)
    + cmd(SELECT, 3, 0) + cmd(SELECT, 2, 2) + cmd(SELECT, 1, 1) + cmd(ENABLE, 1) + run(8),
    "stream-f32-q16": header(q16=True, sensor_sync=True) + cmd(START_STREAM, 0, 1) + cmd(ENABLE) + run(24)
    + cmd(DISABLE),
    # accelerometer: start, samples around ticks, overrun, stop (flush)
    "accel": header() + accel(0, 1000) + cmd(START_ACCEL) + b"".join(accel(i, (i * 7919) % 4000000 - 2000000)
                                                                      for i in range(12))
    + ticks(1) + accel(12, 2047000) + accel(13, -2047000) + accel(14, 3000000) + cmd(STOP_ACCEL)
    + cmd(START_ACCEL) + accel(15, 5) + ticks(1) + cmd(STOP_ACCEL),
    "accel-overrun": header(heartbeat_ms=10) + cmd(START_ACCEL) + b"".join(accel(i, i * 1000) for i in range(70))
    + ticks(9) + cmd(STOP_ACCEL),
    # raw frames: wrong DLC, unknown ids, SegmentInfo, frames the drive sends
    "raw-frames": header() + frame(0, 7, b"\1\2\3\4\5\6\7") + frame(0, 9, b"\0" * 8) + frame(2, 5, b"\1")
    + frame(2, 15, b"\1") + frame(6, 4, b"\1\2\3\4") + frame(7, 8) + frame(8, 8) + frame(0xE0, 8, b"\1", 0x555)
    + frame(0xE1, 6, b"\1", 0xFFFF) + frame(5, 5, b"\0") + frame(5, 6, b"\0\0\xff\xff\xff\x7f"),
    # Store and RestoreDefaults (no NVM in the harness: refused), in IDLE and in RUN; frames of node 2
    # (its sensors, its command, its torque) and the drive's own BootInfo id: ignored
    "store-other-node": header(sensor_sync=True) + cmd(STORE) + cmd(RESTORE) + cmd(ENABLE) + run(8) + cmd(STORE)
    + frame(0xE0, 8, sensor_data(65536, 0, 9), 0x100 + NODE_STRIDE) + frame(0xE0, 8, sensor_data(6553, 0, 9), 0x101 + NODE_STRIDE)
    + frame(0xE0, 6, bytes([DISABLE, 0, 0, 0, 0, 0]), 0x200 + NODE_STRIDE) + frame(0xE0, 8, b"\1", 0x110 + NODE_STRIDE)
    + frame(0xE0, 8, b"\1", 0x703) + run(8) + cmd(DISABLE) + cmd(STORE),
    # sil_exchange: batched frames with and without a tick, partial output
    "exchange": header(sensor_sync=True) + exchange(False, [(0x200, bytes([ENABLE, 0, 0, 0, 0, 0]))])
    + exchange(True, [(0x100, sensor_data(65536, 0, 1)), (0x101, sensor_data(6553, 0, 1))], max_out=1)
    + exchange(True, [(0x100, sensor_data(65600, 4, 2)), (0x101, sensor_data(6600, 4, 2)),
                      (0x555, b"\1\2")], max_out=0)
    + exchange(True, [(0x100, b"\0" * 8)], max_out=3)
    + exchange(False, [(0x200, bytes([DISABLE, 0, 0, 0, 0, 0])), (0x200, bytes([ENABLE, 0, 0, 0, 0, 0])),
                       (0x100, sensor_data(100, 0, 9))]),
    # transmit errors: EIO in RUN faults the drive (CanTx) at the next tick; a full queue only drops
    "can-tx-error": header(sensor_sync=True, heartbeat_ms=10) + cmd(ENABLE) + txfail(1) + run(12) + cmd(CLEAR)
    + cmd(ENABLE) + txfail(3, overflow=True) + run(40) + cmd(DISABLE) + txfail(2) + ticks(20) + cmd(ENABLE) + run(4),
    # boot with a rejected configuration: FAULT(Config) is permanent
    "config-fault": header(period_us=99) + cmd(CLEAR) + cmd(ENABLE) + param(1, 0, 1000.0) + cmd(CLEAR)
    + run(4) + ticks(100),
    "config-fault-long": header(period_us=1251, q16=True) + cmd(ENABLE) + ticks(10),
    "fast-100us-q16": header(q16=True, period_us=100, comm_timeout=3) + cmd(ENABLE) + run(64) + ticks(4)
    + cmd(CLEAR),
}


# Inputs that made the harness fail once (the fix is named in docs/fuzzing.md).
REGRESSIONS = {
    # PD-AC, paper preset (no torque saturation), sensor checks off: a 500 rad
    # position error saturates the Q16.16 torque at INT32_MAX, which rounded
    # to 2^23 and packed into the int24 Tau field as -2^23 (a sign flip)
    "torque-sign-flip": header(kind=PDAC, sensor_sync=True, plausibility="off") + cmd(ENABLE)
    + sensor(-500 * 16, 0, 0, 0, seq=1, scale=3) + sensor(500 * 16, 0, 0, 0, seq=2, scale=3) + cmd(DISABLE),
    # ParamSet and TrajSet were accepted in FAULT (documented: IDLE only)
    "param-set-in-fault": header(comm_timeout=2) + cmd(ENABLE) + ticks(3) + param(12, 0, 150.0)
    + traj(0, 1, 0.5) + cmd(CLEAR) + param(12, 0, 150.0),
    "config-fault-param-set": header(period_us=99) + param(1, 0, 1000.0) + cmd(CLEAR),
    # not a drive defect: the harness's first rule "each step on a newer set than the previous step"
    # was wrong in tick sync, where sets between ticks are skipped (2 -> 20 -> 130, steps on 2 and 130)
    "tick-sync-skips-sets": header(model=RIG1, plausibility="off", comm_timeout=200) + cmd(ENABLE)
    + sensor(0, 0, 0, 0, seq=2) + ticks(1) + sensor(0, 0, 0, 0, seq=20) + sensor(0, 0, 0, 0, seq=130) + ticks(1),
}


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).with_name("corpus"))
    out.mkdir(parents=True, exist_ok=True)
    for old in list(out.glob("seed-*")) + list(out.glob("regress-*")):
        old.unlink()
    for name, data in SEEDS.items():
        assert len(data) < 512, (name, len(data))
        (out / f"seed-{name}").write_bytes(data)
    for name, data in REGRESSIONS.items():
        (out / f"regress-{name}").write_bytes(data)
    print(f"{len(SEEDS)} seeds and {len(REGRESSIONS)} regression inputs in {out}")


if __name__ == "__main__":
    main()
