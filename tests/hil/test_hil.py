"""Hardware-in-the-loop over vcan: the firmware process, python-can, the bus.

Durations are short (the suite also runs inside a TCG guest, ~20x slower than
the host for Python); `haac hil` and `haac bench hil` run the long versions.
"""

import contextlib
import io
import runpy
import struct
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import IN_VM, REPO, have, recv_matching
from haac.proto import frames
from haac.link.can import CanLink
from haac.hil.firmware import FirmwareProcess
from haac.proto import parse_fault
from haac.outdir import OutputDir
from haac.commands.hil import run_hil
from haac.run import runner
from haac.link import SilLink, command
from haac.run.scenario import Scenario

DURATION_S = 0.3
TELEM = 8  # telemetry every 8th step: fewer frames per step in the slow guest


def cantools_cli(argv, stdin, monkeypatch):
    """`python -m cantools ARGV` run in this process (a new interpreter costs about a minute in the TCG
    guest): its standard output; a failing command fails the test with its message."""
    monkeypatch.setattr(sys, "argv", ["cantools", *argv])
    monkeypatch.setattr(sys, "stdin", io.StringIO(stdin))
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        try:
            runpy.run_module("cantools", run_name="__main__", alter_sys=True)
        except SystemExit as e:
            if e.code not in (None, 0):
                pytest.fail(f"cantools {' '.join(argv)}: {e.code}")
    return out.getvalue()


def sil(sc):
    data, _ = runner.run(sc, SilLink(sc), progress=False, telem_decimation=TELEM)
    return data


@pytest.mark.parametrize("numeric", ["float", "fixed"])
@pytest.mark.parametrize("controller", ["haac", "pdac", "smac"])
def test_lockstep_equals_sil(iface, tmp_path, monkeypatch, controller, numeric):
    """The CAN path adds nothing: every sample within 1e-9 rad of the SIL run."""
    sc = Scenario(controller=controller, numeric=numeric, duration_s=DURATION_S)
    with OutputDir(tmp_path / "hil") as out:
        data, m = run_hil(sc, iface, out, "lockstep", progress=False, telem_decimation=TELEM)
    ref = sil(sc)
    dq = np.max(np.abs(data[:, 1:3] - ref[:, 1:3]))
    print(f"{controller}/{numeric}: max |q_hil - q_sil| = {dq:.3g} rad over {len(data)} steps, "
          f"{m['frames_sent']} frames sent, {m['frames_received']} received, {m['wall_time_s']:.2f} s")
    assert data.shape == ref.shape
    assert dq <= 1e-9
    # and the bus log decodes with cantools through the project's DBC
    if controller == "haac" and numeric == "float":
        log = (tmp_path / "hil" / "bus.log").read_text()
        decoded = cantools_cli(["decode", str(REPO / "firmware/proto/haac.dbc")], log, monkeypatch)
        assert decoded.count("Torque(") == len(data) + 1  # + the zero torque of Disable
        assert "SensorJ1(" in decoded and "Heartbeat(" in decoded
        if have("canplayer"):  # and can-utils replays it onto the bus
            r = subprocess.run(["canplayer", "-t", "-I", str(tmp_path / "hil" / "bus.log")],
                               capture_output=True, text=True, timeout=120)
            assert r.returncode == 0, r.stderr


def test_watchdog_on_plant_stop(iface, tmp_path):
    """Stop sending sensor data mid-run: the drive sends zero torque and its
    fault frame after the configured number of wall-clock periods.

    The sequence rule allows 10 periods, the wall-clock rule W (0.5 s native,
    1 s in the TCG guest): long enough that a stalled host step (tens of ms
    on a loaded machine, more in the guest) does not trip it during the
    40-step warm-up. The interval is taken between bus timestamps (kernel
    receive times of the last torque and of DriveFault), so the host's own
    scheduling does not enter it. Early by at most one period (the set
    arrives between two ticks) plus a stall of the drive process itself when
    the last set comes: the Linux port runs the timer expirations of a stall
    after the frames queued meanwhile, so they count against the new set
    (measured in the guest on a loaded machine: from 11.8 ms early to 138 ms
    late). Hence -25 ms / -100 ms (native / guest) before W periods and
    +100 ms / +500 ms after them; a halved or doubled count (W/2, 2 W) fails
    either way."""
    import can
    wall = 800 if IN_VM else 400
    early_ms, late_ms = (100.0, 500.0) if IN_VM else (25.0, 100.0)
    link = CanLink(iface, tmp_path / "bus.log")
    fw = FirmwareProcess(iface, sync="sensor", comm_timeout=10, comm_timeout_wall=wall,
                         log_path=tmp_path / "fw.log")
    try:
        fw.wait_idle(link)
        sc = Scenario(duration_s=0.1)
        runner.configure(link, sc)
        with can.Bus(interface="socketcan", channel=iface) as watch:  # bus timestamps
            seen = []

            def pump(timeout_s):  # read the watcher all along: its queue must not overflow
                msg = watch.recv(timeout_s)
                while msg is not None:
                    seen.append(msg)
                    msg = watch.recv(0.0)

            for k in range(40):
                link.send(0x100, frames.encode_sensor(1.0, 0.0, k))
                link.send(0x101, frames.encode_sensor(0.1, 0.0, k))
                f = recv_matching(link, lambda i, d: i == frames.TORQUE_ID and frames.decode_torque(d)[2] == k,
                                  5.0)
                assert f is not None, f"no torque for step {k}"
                pump(0.0)
            t_last = fault = zero = None
            end = time.monotonic() + 5.0 + 2 * wall / 800
            while (fault is None or zero is None) and time.monotonic() < end:
                if not seen:
                    pump(0.5)
                    continue
                msg = seen.pop(0)
                if msg.is_error_frame or msg.is_remote_frame:
                    continue
                data = bytes(msg.data)
                if msg.arbitration_id == frames.TORQUE_ID:
                    tq = frames.decode_torque(data)
                    if tq[3] == 2:
                        t_last = msg.timestamp
                    elif tq[3] == 3:
                        zero = tq
                if msg.arbitration_id == frames.DRIVE_FAULT_ID and fault is None:
                    fault = parse_fault(data)
                    t_fault = msg.timestamp
    finally:
        fw.stop()
        link.close()
    assert fault is not None, "no fault frame"
    assert t_last is not None
    dt_ms = (t_fault - t_last) * 1e3
    print(f"watchdog: fault frame {dt_ms:.1f} ms after the last torque of the run "
          f"(configured {wall} periods = {wall * 1.25:.1f} ms)")
    assert fault["code"] == 1 and fault["state"] == 3
    assert zero is not None and zero[0] == 0.0 and zero[1] == 0.0 and zero[6] == 1
    assert dt_ms >= (wall - 1) * 1.25 - early_ms
    assert dt_ms <= wall * 1.25 + late_ms


def test_canlink_skips_frames_of_other_protocols(iface, tmp_path):
    """29-bit and remote frames are not of this protocol: CanLink.recv logs
    and skips them and returns the next 11-bit data frame (it used to return
    None, which a lockstep run took for a missing torque)."""
    import can
    link = CanLink(iface, tmp_path / "bus.log")
    try:
        with can.Bus(interface="socketcan", channel=iface) as other:
            other.send(can.Message(arbitration_id=frames.TORQUE_ID, is_extended_id=True, data=bytes(8)))
            other.send(can.Message(arbitration_id=frames.TORQUE_ID, is_extended_id=False, is_remote_frame=True, dlc=8))
            other.send(can.Message(arbitration_id=0x123, is_extended_id=False, data=b"\x01\x02"))
        assert link.recv(2.0) == (0x123, b"\x01\x02")
        assert link.recv(0.0) is None
        assert link.received == 1
    finally:
        link.close()
    assert len((tmp_path / "bus.log").read_text().splitlines()) == 3


def test_bad_frames_change_nothing(iface, tmp_path):
    """Wrong DLC, unknown id, NaN, out-of-range and replayed frames on the bus
    before every sensor set: counted by the drive, trajectory identical to SIL."""
    bad = [(0x100, frames.encode_sensor(1.0, 0.0, 0)[:7]), (0x555, b"\x01\x02"),
           (frames.PARAM_SET_ID, struct.pack("<BBf", 12, 0, float("nan"))),
           (0x100, frames.encode_sensor(5000.0, 0.0, 0))]
    sc = Scenario(duration_s=0.5)

    class Dirty(CanLink):
        last = None

        def send(self, fid, data):
            if fid == 0x100:
                for b in bad:
                    super().send(*b)
                if self.last is not None:  # replay of the previous set
                    super().send(0x100, self.last)
                self.last = data
            super().send(fid, data)

    link = Dirty(iface, tmp_path / "bus.log")
    fw = FirmwareProcess(iface, sync="sensor", comm_timeout=10, comm_timeout_wall=4000, log_path=tmp_path / "fw.log")
    try:
        fw.wait_idle(link)
        data, _ = runner.run(sc, link, progress=False, telem_decimation=TELEM)
    finally:
        status = fw.stop()
        link.close()
    assert status == 0
    assert np.array_equal(data[:, 1:3], sil(sc)[:, 1:3])
    stats = dict(line.split() for line in (tmp_path / "fw.log").read_text().splitlines()
                 if line.startswith("  ") and len(line.split()) == 2)
    n = sc.steps
    assert int(stats["rx_bad_dlc"]) >= n and int(stats["rx_unknown_id"]) >= n
    assert int(stats["rx_rejected"]) >= n and int(stats["rx_bad_range"]) >= n
    assert int(stats["rx_stale_seq"]) >= n - 1


@pytest.mark.skipif(not have("cangen"), reason="can-utils not installed")
def test_cangen_flood_does_not_crash(iface, tmp_path):
    """20 000 random frames (ids, lengths, data) as fast as cangen sends:
    the drive stays alive, answers, and then runs a scenario exactly as SIL."""
    link = CanLink(iface, None)
    fw = FirmwareProcess(iface, sync="sensor", comm_timeout=10, comm_timeout_wall=4000, log_path=tmp_path / "fw.log")
    try:
        fw.wait_idle(link)
        r = subprocess.run(["cangen", iface, "-g", "0", "-I", "r", "-L", "r", "-D", "r", "-n", "20000"],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        link.drain(0.5)
        assert fw.alive()
        for c in (3, 2):  # random frames may have enabled or faulted the drive: back to IDLE
            try:
                command(link, c)
            except Exception:  # noqa: BLE001 - refused in the state it is in
                pass
        sc = Scenario(duration_s=0.5)
        data, _ = runner.run(sc, link, progress=False, telem_decimation=TELEM)
        assert fw.alive()
    finally:
        status = fw.stop()
        link.close()
    assert status == 0
    assert np.array_equal(data[:, 1:3], sil(sc)[:, 1:3])


def test_realtime_run(iface, tmp_path):
    """Realtime mode: the plant on the wall clock at 800 Hz, each torque due
    within its period. The mechanics are checked, with the drive's comm
    timeout relaxed to 400 periods: the run completes with the drive in RUN,
    every step has either a measured round trip or a counted miss, and the
    figures are in the metrics. How many deadlines a wall-clock run meets
    depends on the machine's load (a loaded 2-core machine misses some even
    with native vcan; the TCG guest, where the Python plant makes about 250
    steps/s, most): that is a benchmark, `haac bench hil` (docs/performance.md),
    printed here, not a pass/fail bound."""
    sc = Scenario(duration_s=2.0)
    with OutputDir(tmp_path / "rt") as out:
        data, m = run_hil(sc, iface, out, "realtime", comm_timeout=400, progress=False)
    rt = m["realtime"]
    print(f"realtime: round trip {rt['round_trip_us']}, on time {rt['steps_on_time']}, "
          f"misses {rt['deadline_misses']}, start jitter {rt['start_jitter_us']}")
    assert rt["steps_on_time"] + rt["deadline_misses"] == sc.steps
    assert rt["steps_on_time"] > 0 and 0 < rt["round_trip_us"]["p50"] <= rt["round_trip_us"]["max"]
    assert np.all(np.isfinite(data))
    assert m["steps"] == sc.steps and np.all(data[:, 0] == np.arange(sc.steps) * sc.h)


def test_rig_over_can_loses_no_sample(iface, tmp_path):
    """The accelerometer chain over the bus: plant AccelIn -> drive sampler ->
    AccelBatch; every sample arrives once, in order, over the run (2 s in the
    guest, 60 s natively), and the recording has the commanded speeds."""
    from haac.sim import rig
    import os
    seconds = 60.0 if os.environ.get("HAAC_VCAN") == "native" else 2.0
    link = CanLink(iface, tmp_path / "bus.log")
    fw = FirmwareProcess(iface, controller="haac", model="rig1", sync="sensor", comm_timeout=10,
                         comm_timeout_wall=4000, log_path=tmp_path / "fw.log")
    try:
        fw.wait_idle(link)
        rec, info = rig.run_rig("haac", [600.0, 1600.0], seconds / 2, link, progress=False)
    finally:
        status = fw.stop()
        link.close()
    assert status == 0
    print(f"rig over CAN: {info['samples_received']} of {info['samples_expected']} samples, "
          f"{info['samples_lost']} lost, {info['samples_duplicated']} duplicated")
    assert info["samples_lost"] == 0 and info["samples_duplicated"] == 0
    assert info["samples_received"] == info["steps"]
    assert np.all(np.diff(rec[:, 0]) > 0)
    assert set(np.unique(rec[:, 2])) == {600.0, 1600.0}
