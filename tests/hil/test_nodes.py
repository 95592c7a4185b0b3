"""The DBC protocol per node over vcan: two drive processes with their plants
on one bus, and the Store command with BootInfo across a kill and a restart.

Lockstep and short, like test_hil.py (the suite also runs in a TCG guest).
"""

import multiprocessing
import os
import signal
import time

import can
import numpy as np
import pytest

from haac.commands.hil import lockstep_step_timeout_s, run_hil
from haac.link.can import CanLink
from haac.drive import Drive
from haac.hil.canopen_master import torque_raw
from haac.hil.firmware import FirmwareProcess
from haac.outdir import OutputDir
from haac.proto import layout
from haac.proto.codec import load_db
from haac.run import runner
from haac.link.sil import SilLink
from haac.run.scenario import Scenario

DURATION_S = 0.3
TELEM = 8


def test_two_drives_on_one_bus_do_not_disturb_each_other(iface, tmp_path):
    """Node 1 runs case 3 (HAAC), node 4 PDAC, each drive process with its
    own plant, at the same time on one vcan: each run's torques and positions
    equal the same run alone on the bus, to the bit."""
    cases = {1: Scenario(controller="haac", disturbance=1, duration_s=DURATION_S),
             4: Scenario(controller="pdac", duration_s=DURATION_S)}
    alone = {}
    for node, sc in cases.items():
        with OutputDir(tmp_path / f"alone{node}") as out:
            alone[node], _ = run_hil(sc, iface, out, "lockstep", progress=False, telem_decimation=TELEM, node=node)

    def run(node):  # in a process of its own (forked: the modules already loaded), as two hosts would
        with OutputDir(tmp_path / f"together{node}") as out:
            data, _ = run_hil(cases[node], iface, out, "lockstep", progress=False, telem_decimation=TELEM, node=node)
        np.save(tmp_path / f"together{node}.npy", data)

    ctx = multiprocessing.get_context("fork")
    procs = {n: ctx.Process(target=run, args=(n,)) for n in cases}
    for p in procs.values():
        p.start()
    for p in procs.values():
        p.join(900)
    assert all(p.exitcode == 0 for p in procs.values()), {n: p.exitcode for n, p in procs.items()}
    together = {n: np.load(tmp_path / f"together{n}.npy") for n in cases}
    for node in cases:
        a, b = torque_raw(together[node]), torque_raw(alone[node])
        print(f"node {node}: {int(np.sum(np.all(a == b, axis=1)))} of {len(b)} steps with both torques equal "
              f"to the single-drive run; max |tau| {np.max(np.abs(b)) / 256:.3g} N m")
        assert together[node].shape == alone[node].shape
        assert np.array_equal(a, b)
        assert np.array_equal(together[node][:, 1:3], alone[node][:, 1:3])
        assert np.max(np.abs(b)) > 0
    assert not np.array_equal(torque_raw(alone[1]), torque_raw(alone[4]))  # two different runs


def test_lockstep_run_outlives_a_stall_of_the_drive_process(iface, tmp_path):
    """A TCG guest on a loaded host stops a process for a second and more (what ended the drive of
    the two-drive run now and then: its 1 s process watchdog). The drive process of node 4 stopped
    for 1.5 s (SIGSTOP, SIGCONT) after step 50 of a lockstep run: the run goes on to the SIL run's
    positions, and the drive exits 0."""
    sc = Scenario(controller="pdac", duration_s=DURATION_S)
    wall = 4000  # as run_hil's lockstep
    link = CanLink(iface, tmp_path / "bus.log", node=4)
    fw = FirmwareProcess(iface, controller=sc.controller, rate_hz=sc.rate_hz, comm_timeout=10,
                         comm_timeout_wall=wall, node_id=4, log_path=tmp_path / "fw.log")

    def stall(k):
        if k == 50:
            os.kill(fw.proc.pid, signal.SIGSTOP)
            time.sleep(1.5)
            os.kill(fw.proc.pid, signal.SIGCONT)

    try:
        fw.wait_idle(link)
        data, _ = runner.run(sc, link, progress=False, on_step=stall, telem_decimation=TELEM,
                             step_timeout_s=lockstep_step_timeout_s(wall, sc.rate_hz),
                             configure_fn=runner.configure_with_drive)
    except Exception as e:
        raise AssertionError(f"{e}; {fw.exit_text()}; {(tmp_path / 'fw.log').read_text()[-400:]}") from None
    finally:
        status = fw.stop()
        link.close()
    assert status == 0, (tmp_path / "fw.log").read_text()
    ref, _ = runner.run(sc, SilLink(sc), progress=False, loop="python", telem_decimation=TELEM)
    assert np.array_equal(data[:, 1:3], ref[:, 1:3])


def _boot_info(bus, node, timeout_s=10.0):
    """The first BootInfo of node on bus, decoded."""
    import time
    m = load_db().get_message_by_name("BootInfo")  # decoded with the value tables' names
    fid = layout.frame_id("BootInfo", node)
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        msg = bus.recv(max(0.0, end - time.monotonic()))
        if msg is not None and msg.arbitration_id == fid and not msg.is_extended_id:
            return m.decode(bytes(msg.data), decode_choices=True)
    raise AssertionError(f"no BootInfo of node {node} within {timeout_s} s")


def _start(iface, tmp_path, name, bus, node, **kw):
    fw = FirmwareProcess(iface, sync="sensor", comm_timeout=10, comm_timeout_wall=4000,
                         log_path=tmp_path / f"{name}.log", **kw)
    return fw, _boot_info(bus, node)


def test_store_kill_restart_keeps_parameters_and_node_id(iface, tmp_path):
    """DBC protocol: node 3 sets Kf[1] and stores; the process is killed and
    started again with the same store file and no --node-id: BootInfo comes
    from node 3 with the stored copy, and Kf[1] is back. A damaged copy boots
    the defaults (node 1) and says so."""
    store = tmp_path / "drive.store"
    with can.Bus(interface="socketcan", channel=iface) as bus:
        fw, info = _start(iface, tmp_path, "s1", bus, 3, node_id=3, store=store)
        try:
            assert (info["NodeId"], str(info["Protocol"]), str(info["ParamSource"])) == (3, "DBC", "NothingStored")
            d = Drive(bus, node=3, timeout_s=2.0)
            default_kf = d.get("Kf", index=1)
            assert d.set("Kf", 150.0, index=1) == 150.0 != default_kf
            seq = d.store()
        finally:
            fw.kill()  # no clean exit: the record is already in the file
        fw, info = _start(iface, tmp_path, "s2", bus, 3, store=store)
        try:
            assert info["NodeId"] == 3 and str(info["ParamSource"]) in ("CopyA", "CopyB")
            assert info["StoreSeq"] == seq
            assert Drive(bus, node=3, timeout_s=2.0).get("Kf", index=1) == 150.0
        finally:
            assert fw.stop() == 0
        raw = bytearray(store.read_bytes())
        at = 0 if raw[0:4] != b"\xff" * 4 else 4 * 4096  # the copy written (nvm_file.c: 4096 words each)
        raw[at + 20] ^= 0x01  # a bit of the record's first entry: its CRC no longer holds
        store.write_bytes(bytes(raw))
        fw, info = _start(iface, tmp_path, "s3", bus, 1, store=store)
        try:
            assert info["NodeId"] == 1 and str(info["ParamSource"]) == "BadCrc"
            assert Drive(bus, node=1, timeout_s=2.0).get("Kf", index=1) == default_kf
        finally:
            assert fw.stop() == 0
