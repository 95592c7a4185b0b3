"""HIL fault injection over vcan, lockstep, with the firmware process.

Each scenario of haac.sim.faults.SCENARIOS runs over CAN and is judged against
its expected behaviour; the results are also written as a table (scenario,
expected, observed, pass) to the file HAAC_FAULT_TABLE names (`make
fault-table` sets it), else into the test's temporary directory: a test run
changes nothing in the checkout. Process-level faults
(the plant killed, the firmware killed and restarted) and a frame flood during
a run are tested here too.
"""

import multiprocessing
import os
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import have, recv_matching
from haac.proto import frames
from haac.link import faults
from haac.sim import faults as cases
from haac.link.can import CanLink
from haac.hil.firmware import FirmwareProcess
from haac.run import runner
from haac.link import SilLink, command
from haac.run.scenario import Scenario

SC = Scenario(duration_s=0.4)  # 320 steps; the faults start at step 150
RESULTS = {}


@pytest.fixture(scope="module")
def clean():
    data, _ = runner.run(SC, SilLink(SC), progress=False, telem_decimation=8)
    return data


@pytest.fixture(scope="module", autouse=True)
def table(tmp_path_factory):
    yield
    if RESULTS:
        lines = ["| scenario | expected | observed | pass |", "|---|---|---|---|"]
        for name, (ok, obs, exp) in RESULTS.items():
            lines.append(f"| {name} | {exp} | {obs} | {'yes' if ok else 'NO'} |")
        named = os.environ.get("HAAC_FAULT_TABLE")
        path = Path(named) if named else tmp_path_factory.mktemp("faults") / "hil-faults.md"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("\n".join(lines) + "\n")
        print(f"fault table: {path}")


class _Procs:
    """The firmware process and the links of one scenario, cleaned up together."""

    def __init__(self, iface, tmp):
        self.iface, self.tmp, self.items = iface, tmp, []

    def make_link(self):
        link = CanLink(self.iface, None)
        fw = FirmwareProcess(self.iface, sync="sensor", comm_timeout=10, comm_timeout_wall=4000,
                             log_path=self.tmp / f"fw{len(self.items)}.log")
        self.items.append(fw)
        fw.wait_idle(link)
        return link

    def stop(self):
        return [fw.stop() for fw in self.items]


@pytest.mark.parametrize("name", list(cases.SCENARIOS))
def test_fault_scenario_over_can(iface, tmp_path, clean, name):
    procs = _Procs(iface, tmp_path)
    try:
        ok, observed, info = cases.run_scenario(name, procs.make_link, SC, clean)
    finally:
        status = procs.stop()
    RESULTS[name] = (ok, observed, info["expected"])
    print(f"{name}: {observed}")
    assert status == [0], f"firmware exit status {status}"
    assert ok, observed


def _plant(iface, seconds, q):
    link = CanLink(iface, None)
    try:
        runner.run(Scenario(duration_s=seconds), link, progress=False, telem_decimation=8,
                   on_step=lambda k: q.put(k) if k == 200 else None)
    finally:
        link.close()


def test_plant_killed_mid_run(iface, tmp_path):
    """The plant process dies: the drive trips its wall-clock watchdog, sends
    DriveFault and a zero torque, repeats the zero torque with every heartbeat
    (a lost frame must not leave the last torque), and stays in FAULT.

    The watchdog allows 10 periods by the sequence numbers and 1 s of wall
    time: enough for a lockstep plant in the TCG guest (whose steps stall for
    tens of ms), and still a trip that only the wall-clock rule can cause,
    since a dead plant sends no more sequence numbers. The watcher reads the
    bus throughout, so its socket queue never overflows."""
    wall_periods = 800  # 1 s at 800 Hz
    watch = CanLink(iface, None)
    fw = FirmwareProcess(iface, sync="sensor", comm_timeout=10, comm_timeout_wall=wall_periods,
                         log_path=tmp_path / "fw.log")
    seen = []  # (kernel receive timestamp, id, data)

    def watch_for(seconds):
        end = time.monotonic() + seconds
        while True:
            msg = watch.bus.recv(max(0.0, end - time.monotonic()))
            if msg is None or time.monotonic() > end + 1.0:
                return
            if not (msg.is_extended_id or msg.is_remote_frame or msg.is_error_frame):
                seen.append((msg.timestamp, msg.arbitration_id, bytes(msg.data)))

    try:
        fw.wait_idle(watch)
        q = multiprocessing.Queue()
        p = multiprocessing.get_context("fork").Process(target=_plant, args=(iface, 30.0, q))
        p.start()
        t_end = time.monotonic() + 120
        while q.empty():  # until 200 steps are done
            assert p.is_alive() and time.monotonic() < t_end, "the plant did not reach step 200"
            watch_for(0.05)
        p.kill()
        p.join()
        t_kill = time.monotonic()
        while True:
            watch_for(0.1)
            faults_seen = [d for _, i, d in seen if i == frames.DRIVE_FAULT_ID]
            zeros = [frames.decode_torque(d) for _, i, d in seen
                     if i == frames.TORQUE_ID and frames.decode_torque(d)[3] == 3]
            if (faults_seen and len(zeros) >= 3) or time.monotonic() - t_kill > 10:
                break
        torque_run = [(t, frames.decode_torque(d)) for t, i, d in seen if i == frames.TORQUE_ID]
        last_run = max(t for t, tq in torque_run if tq[3] == 2)
        t_fault = min(t for t, i, _ in seen if i == frames.DRIVE_FAULT_ID) if faults_seen else None
        after = [tq for t, tq in torque_run if t_fault is not None and t >= t_fault]
        fault = faults_seen[0][0] if faults_seen else None
        ok = (fault == 1 and len(zeros) >= 3 and all(tq[:2] == (0.0, 0.0) for tq in after))
        RESULTS["plant process killed"] = (ok, f"FAULT code {fault}, {len(zeros)} zero torques in FAULT",
                                           "watchdog: FAULT(CommTimeout), zero torque repeated, latched")
        assert fault == 1, f"no DriveFault(CommTimeout): {fault}"
        # the wall-clock rule (bus timestamps): about 1 s after the last torque of the run
        # (early by at most a stall of the drive process: see test_hil's watchdog test)
        assert t_fault - last_run > 0.9 * wall_periods / 800, t_fault - last_run
        assert len(zeros) >= 3, f"{len(zeros)} zero torques in FAULT (entry + repeats expected)"
        assert all(tq[:2] == (0.0, 0.0) and tq[6] == 1 for tq in zeros)
        assert all(tq[:2] == (0.0, 0.0) for tq in after), "a non-zero torque after the fault"
        assert fw.alive()
    finally:
        assert fw.stop() == 0
        watch.close()


def test_firmware_killed_and_restarted(iface, tmp_path):
    """The drive process dies mid-run; a new one comes up in IDLE, ignores the
    sensor stream (no torque) until an explicit Enable."""
    link = CanLink(iface, None)
    fw = FirmwareProcess(iface, sync="sensor", comm_timeout=10, comm_timeout_wall=4000, log_path=tmp_path / "a.log")
    fw.wait_idle(link)
    runner.configure(link, Scenario(), telem_decimation=8)
    for k in range(50):
        link.send(0x100, frames.encode_sensor(1.0, 0.0, k))
        link.send(0x101, frames.encode_sensor(0.1, 0.0, k))
        assert link.recv(2.0) is not None
    fw.kill()
    link.drain(0.2)
    fw2 = FirmwareProcess(iface, sync="sensor", comm_timeout=10, comm_timeout_wall=4000, log_path=tmp_path / "b.log")
    try:
        fw2.wait_idle(link)
        got = []
        for k in range(50, 80):
            link.send(0x100, frames.encode_sensor(1.0, 0.0, k))
            link.send(0x101, frames.encode_sensor(0.1, 0.0, k))
            got += [f for f in link.drain(0.02) if f[0] == frames.TORQUE_ID]
        ok_idle = not got
        command(link, 1)  # explicit Enable
        link.send(0x100, frames.encode_sensor(1.0, 0.0, 81))
        link.send(0x101, frames.encode_sensor(0.1, 0.0, 81))
        f = recv_matching(link, lambda i, _: i == frames.TORQUE_ID, 5.0)
        assert f is not None, "no torque within 5 s of Enable"
        t = frames.decode_torque(f[1])
        RESULTS["firmware killed and restarted"] = (ok_idle and t[3] == 2, f"after restart: {len(got)} torque frames "
                                                    f"before Enable, RUN after it", "boots in IDLE, waits for Enable")
        assert ok_idle and t[3] == 2
    finally:
        assert fw2.stop() == 0
        link.close()


@pytest.mark.parametrize("target", ["any id", "the drive's input ids"])
def test_flood_during_a_run(iface, tmp_path, target):
    """A second node floods the bus with random frames (faults.flood: random
    id, length and data every 1 ms, seeded), on any id or on the drive's input
    ids only, while the plant runs: the drive survives and its outputs stay
    legal: every torque finite and within the wire range, zero in every state
    but RUN. The flood spares the drive's own output ids, so every Torque
    frame the host sees is the drive's (with cangen's fully random ids, a
    foreign frame under the Torque id came now and then and was counted as
    the drive's). Random frames include well-formed commands now and then,
    which the drive obeys: Disable, then a parameter in IDLE, then Enable can
    switch the protections of the production preset off, so the rated limits
    are not an invariant of a flood; see docs/fault-injection.md."""
    link = CanLink(iface, None)
    fw = FirmwareProcess(iface, sync="sensor", comm_timeout=10, comm_timeout_wall=4000, log_path=tmp_path / "fw.log")
    flood = None
    try:
        fw.wait_idle(link)
        ctx = multiprocessing.get_context("fork")
        flooded = ctx.Value("l", 0)
        ids = frames.DRIVE_RX_IDS if target != "any id" else None
        flood = ctx.Process(target=faults.flood, args=(iface, 0.001, int(os.environ.get("HAAC_FLOOD_SEED", "7"))),
                            kwargs={"ids": ids, "sent_counter": flooded}, daemon=True)
        flood.start()
        fl = faults.FaultLink(link)
        error = None
        try:
            data, _ = runner.run(Scenario(duration_s=0.5, preset="production"), fl, progress=False,
                                 telem_decimation=8, step_timeout_s=1.0)
        except Exception as e:  # noqa: BLE001 - the drive may have been disabled by a random frame
            error = str(e)
        peak = fl.peak_torque
        alive = fw.alive()
    finally:
        if flood is not None:
            flood.terminate()
            flood.join()
        status = fw.stop()
        link.close()
    obs = f"{'completed' if error is None else 'stopped: ' + error[:60]}; peak torque {peak:.0f} N m; alive {alive}"
    legal = peak <= 32768.0 and fl.nonzero_outside_run == 0
    obs += f"; non-zero torque outside RUN: {fl.nonzero_outside_run}; {flooded.value} random frames"
    RESULTS[f"random-frame flood during a run, {target}"] = (alive and legal and status == 0, obs,
                                                   "survives; torque finite, zero outside RUN")
    assert alive and status == 0
    assert flooded.value >= 50, obs  # the flood ran alongside the run
    assert legal, obs
