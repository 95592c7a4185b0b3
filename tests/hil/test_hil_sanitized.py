"""HIL with instrumented builds of the Linux drive, through the mechanism of
haac.hil.firmware.FirmwareProcess: HAAC_DRIVE_BIN (another binary) and
HAAC_DRIVE_WRAPPER (a command prefix).

- ASan + UBSan: build/host-asan/haac-drive (`make sanitize-build`), a lockstep
  run with bad frames before every sensor set; any report ends the process
  with a non-zero status (-fno-sanitize-recover=all, halt_on_error).
- valgrind memcheck: the ordinary gcc build under
  `valgrind --error-exitcode=9`, a short lockstep run (0.3 s simulated) with
  long timeouts and the process watchdog at its 10 s maximum (valgrind
  inside the TCG guest is slow: the first pass over each code path is
  translated first, so the run starts with a warm-up pass).

Both must exit 0 after SIGTERM and reproduce the SIL trajectory exactly, as
the uninstrumented drive does (tests/hil/test_hil.py).
"""

import shlex
import shutil
import struct
import subprocess
import time

import numpy as np
import pytest

from conftest import IN_VM, REPO, recv_matching
from haac.proto import frames
from haac.link.can import CanLink
from haac.hil.firmware import FirmwareProcess
from haac.run import runner
from haac.link import SilLink, command, param_set, traj_set
from haac.run.scenario import Scenario

ASAN_BIN = REPO / "build" / "host-asan" / "haac-drive"
TELEM = 8


def sil(sc):
    data, _ = runner.run(sc, SilLink(sc), progress=False, telem_decimation=TELEM)
    return data


def warm_up(link, timeout_s):
    """One pass over the paths of a run with generous timeouts: under valgrind
    the first use of each code path is translated first (seconds in the TCG
    guest), which the runner's 2 s acknowledgement timeouts do not allow.
    Ends in IDLE; the next Enable reconfigures the controller from scratch."""
    command(link, 4, arg=0, value=0, timeout_s=timeout_s)           # SelectController
    param_set(link, 1, 0, 1250.0, timeout_s=timeout_s)
    traj_set(link, 0, 1, 1.0, timeout_s=timeout_s)
    command(link, 5, value=TELEM, timeout_s=timeout_s)              # StartStream
    command(link, 1, timeout_s=timeout_s)                           # Enable
    link.send(0x100, frames.encode_sensor(0.0, 0.0, 0))
    link.send(0x101, frames.encode_sensor(0.0, 0.0, 0))
    assert recv_matching(link, lambda i, _: i == frames.TORQUE_ID, timeout_s) is not None, "no torque in the warm-up"
    command(link, 2, timeout_s=timeout_s)                           # Disable


def lockstep(iface, tmp_path, sc, link_cls=CanLink, wait_s=10.0, step_timeout_s=2.0, stop_s=5.0, warmup_s=0.0,
             extra_logs=(), extra=()):
    """The firmware process (as the environment selects it) against the plant,
    lockstep; returns (trajectory, exit status, log text, command line). A
    failure of the run carries the tails of the drive's logs."""
    link = link_cls(iface, tmp_path / "bus.log")
    # seq-gap watchdog at 10 periods; wall-clock limit far away (slow hosts)
    fw = FirmwareProcess(iface, controller=sc.controller, numeric=sc.numeric, preset=sc.preset, sync="sensor",
                         comm_timeout=10, comm_timeout_wall=1000000, log_path=tmp_path / "fw.log", extra=extra)
    t0 = time.monotonic()
    phase = "wait for IDLE"
    try:
        fw.wait_idle(link, timeout_s=wait_s)
        if warmup_s:
            phase = "warm-up"
            warm_up(link, warmup_s)
        phase = "run"
        data, _ = runner.run(sc, link, progress=False, step_timeout_s=step_timeout_s, telem_decimation=TELEM)
        link.drain(0.05)
    except Exception as e:  # noqa: BLE001 - re-raised with the logs
        status = fw.stop(timeout_s=stop_s)
        link.close()
        logs = "".join(f"\n--- {p.name} ---\n" + p.read_text(errors="replace")[-2500:]
                       for p in (tmp_path / "fw.log", *extra_logs) if p.exists())
        pytest.fail(f"{phase} failed after {time.monotonic() - t0:.1f} s ({e}); drive status {status}{logs}")
    status = fw.stop(timeout_s=stop_s)
    link.close()
    return data, status, (tmp_path / "fw.log").read_text(errors="replace"), fw.cmd


BAD = [(0x100, frames.encode_sensor(1.0, 0.0, 0)[:7]),            # wrong DLC
       (0x555, b"\x01\x02"),                                       # unknown id
       (frames.PARAM_SET_ID, struct.pack("<BBf", 12, 0, float("nan"))),
       (frames.PARAM_SET_ID, struct.pack("<BBf", 200, 9, 1.0)),    # unknown parameter
       (frames.TRAJ_SET_ID, struct.pack("<BBf", 7, 9, 1.0)),        # bad joint and field
       (0x100, frames.encode_sensor(5000.0, 0.0, 0)),              # beyond q_limit
       (0x141, b"\x00"),                                           # AccelIn, wrong DLC
       (0x200, bytes([99, 0, 0, 0, 0, 0]))]                        # unknown command


class Dirty(CanLink):
    """Bad frames and a replay of the previous set before every SensorJ1."""
    last = None

    def send(self, fid, data):
        if fid == 0x100:
            for b in BAD:
                super().send(*b)
            if self.last is not None:
                super().send(0x100, self.last)
            self.last = data
        super().send(fid, data)


def test_asan_ubsan_drive_lockstep_with_bad_frames(iface, tmp_path, monkeypatch):
    if not ASAN_BIN.exists():
        r = subprocess.run(["make", "-s", "-C", str(REPO), "sanitize-build"], capture_output=True, text=True)
        assert ASAN_BIN.exists(), f"cannot build {ASAN_BIN} (make sanitize-build): {r.stderr[-600:]}"
    monkeypatch.setenv("HAAC_DRIVE_BIN", str(ASAN_BIN))
    monkeypatch.delenv("HAAC_DRIVE_WRAPPER", raising=False)
    monkeypatch.setenv("ASAN_OPTIONS", "detect_leaks=1:halt_on_error=1:detect_stack_use_after_return=1")
    monkeypatch.setenv("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")
    sc = Scenario(controller="haac", numeric="fixed", preset="production", duration_s=0.5)
    data, status, log, cmd = lockstep(iface, tmp_path, sc, link_cls=Dirty, wait_s=30.0)
    assert cmd[0] == str(ASAN_BIN), cmd  # FirmwareProcess ran the sanitized binary
    assert "AddressSanitizer" not in log and "runtime error" not in log, log[-3000:]
    assert status == 0, log[-3000:]
    stats = dict(line.split() for line in log.splitlines() if line.startswith("  ") and len(line.split()) == 2)
    assert int(stats["rx_bad_dlc"]) >= sc.steps and int(stats["rx_rejected"]) >= sc.steps
    assert np.array_equal(data[:, 1:3], sil(sc)[:, 1:3])
    print(f"asan+ubsan haac-drive: {sc.steps} lockstep steps with {len(BAD) + 1} bad frames each, no report")


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind not installed")
def test_valgrind_memcheck_drive_lockstep(iface, tmp_path, monkeypatch):
    vg_log = tmp_path / "memcheck.log"
    monkeypatch.delenv("HAAC_DRIVE_BIN", raising=False)  # the ordinary gcc build
    monkeypatch.setenv("HAAC_DRIVE_WRAPPER", shlex.join([
        "valgrind", "--tool=memcheck", "--error-exitcode=9", "--leak-check=full",
        "--errors-for-leak-kinds=definite", f"--log-file={vg_log}"]))
    sc = Scenario(controller="haac", numeric="float", preset="paper", duration_s=0.3)
    slow = 20.0 if IN_VM else 1.0
    data, status, log, cmd = lockstep(iface, tmp_path, sc, wait_s=30.0 * slow, step_timeout_s=5.0 * slow,
                                      stop_s=30.0 * slow, warmup_s=30.0 * slow, extra_logs=(vg_log,),
                                      # the process watchdog (1 s by default) would trip while valgrind
                                      # translates the control path for its first step in the guest
                                      extra=("--watchdog-ms", "10000"))
    report = vg_log.read_text(errors="replace")
    assert cmd[0] == "valgrind", cmd
    assert "ERROR SUMMARY: 0 errors" in report, report[-3000:]
    assert status == 0, report[-3000:] + log[-2000:]
    assert np.array_equal(data[:, 1:3], sil(sc)[:, 1:3])
    print(f"memcheck haac-drive: {sc.steps} lockstep steps, {report.strip().splitlines()[-1]}")
