"""CANopen HIL over vcan: the drive process with --protocol canopen, the canopen
package (pinned) as master with the drive's EDS, the plant as the encoder node.

The runs are short (the suite also runs in a TCG guest); lockstep throughout:
the master sends SYNC once per step, the drive's timer runs on the wall clock.
"""

import os
import signal
import subprocess
import time

import numpy as np
import pytest

from conftest import IN_VM, have
from haac.errors import HaacError
from haac.hil.canopen_master import CanopenMaster, run_canopen, run_canopen_hil, torque_raw
from haac.hil.firmware import FirmwareProcess
from haac.link import socket_queue
from haac.commands.hil import run_hil
from haac.outdir import OutputDir
from haac.proto import od as odmod
from haac.run.scenario import Scenario

DURATION_S = 0.3
NODE = 5


def start(iface, tmp_path, name, node_id=NODE, **kw):
    """A master listening, then the drive: (master, process)."""
    master = CanopenMaster(iface, node_id=node_id, log_path=tmp_path / f"{name}-bus.log")
    kw.setdefault("protocol", "canopen")
    kw.setdefault("node_id", node_id)
    fw = FirmwareProcess(iface, sync="sensor", comm_timeout=10, log_path=tmp_path / f"{name}-fw.log", **kw)
    master.wait_bootup(fw.alive)
    return master, fw


def test_identity_pdo_nmt_and_402_transitions(iface, tmp_path):
    """Load the EDS, read the identity by SDO (the name by segmented upload),
    configure the PDOs by SDO, NMT start, the 402 path to OPERATION ENABLED
    in CSP, and back."""
    master, fw = start(iface, tmp_path, "id")
    try:
        ident = master.identity()
        assert ident["device_type"] == 0x00020192
        assert ident["product_code"] == odmod.load().device["product_number"]
        assert ident["name"] == "HAAC joint drive"
        assert ident["hardware"] == "linux-socketcan"
        assert master.node.sdo[0x1018][0].raw == 4
        assert master.node.sdo[0x6502].raw & 0x280 == 0x280  # CSP and CST
        master.configure(Scenario(duration_s=DURATION_S))
        master.configure_pdos()
        assert master.node.sdo[0x1602][1].raw == 0x23000120  # the encoder's position, as configured
        assert master.node.sdo[0x1402][1].raw == 0x180 + master.encoder_id
        master.start_heartbeat()
        master.operational()
        assert master.node.state == "OPERATION ENABLED"
        assert master.node.op_mode == "CYCLIC SYNCHRONOUS POSITION"
        sw = master.statusword()
        assert sw & 0x6F == 0x27 and sw & 0x1000 == 0  # bit 12: the target position is not used
        assert master.node.sdo[0x2004][1].raw == 2  # the drive's RUN
        master.node.state = "SWITCHED ON"
        assert master.node.sdo[0x2004][1].raw == 1  # IDLE
        master.node.state = "SWITCH ON DISABLED"
        assert master.node.sdo[0x2002].raw == 0  # parameters: defaults (no store given)
    finally:
        master.close()
        status = fw.stop()
    assert status == 0


def test_csp_case3_torques_equal_the_dbc_run_to_the_bit(iface, tmp_path):
    """Case 3 (HAAC, eq. 26) in CSP with SYNC per step: every torque, raw
    2^-8 N m, equals the DBC protocol's HIL run, and so every position."""
    sc = Scenario(controller="haac", disturbance=1, duration_s=DURATION_S)
    with OutputDir(tmp_path / "dbc") as out:
        ref, _ = run_hil(sc, iface, out, "lockstep", progress=False, telem_decimation=8)
    with OutputDir(tmp_path / "co") as out:
        data, m, ident = run_canopen_hil(sc, iface, out, node_id=NODE, progress=False)
    t_co, t_dbc = torque_raw(data), torque_raw(ref)
    same = int(np.sum(np.all(t_co == t_dbc, axis=1)))
    print(f"case 3 CSP: {same} of {len(t_dbc)} steps with both torques equal to the bit; "
          f"max |q_co - q_dbc| = {np.max(np.abs(data[:, 1:3] - ref[:, 1:3])):.3g} rad; {m['frames_sent']} frames "
          f"sent by master and encoder, {m['wall_time_s']:.2f} s")
    assert data.shape == ref.shape
    assert np.array_equal(t_co, t_dbc)
    assert np.array_equal(data[:, 1:3], ref[:, 1:3])
    assert np.max(np.abs(t_dbc)) > 0  # a run that did something
    assert m["emergencies"] == []


def test_lost_master_heartbeat_faults_and_needs_a_fault_reset(iface, tmp_path):
    """Stop the master's heartbeat (and the SYNC) while the drive runs: one
    EMCY 0x8130 (one entry in 0x1003), fault reaction, the zero torque at once
    (no SYNC comes after the master is gone), FAULT; the heartbeat coming back
    does not clear it, an explicit fault reset (controlword bit 7) does."""
    sc = Scenario(duration_s=0.1)
    master, fw = start(iface, tmp_path, "hb")
    try:
        master.configure(sc)
        master.configure_pdos(target_position=False)
        master.start_heartbeat(period_s=0.05, consumer_ms=300 if IN_VM else 150)
        master.operational()
        run_canopen(sc, master, progress=False)
        master.node.state = "OPERATION ENABLED"  # run_canopen ended with disable operation
        for _ in range(20):
            t1, t2, sw = master.step((1.0, 0.1), (0.0, 0.0))
        assert sw & 0x6F == 0x27 and (t1, t2) != (0, 0)
        master.node.sdo[0x1003][0].raw = 0  # an empty error history
        master.emergencies()
        master.stop_heartbeat()
        t_stop = time.monotonic()
        out = master.wait_torque(timeout_s=5.0)
        assert out is not None, "no torque frame after the heartbeat stopped: the zero torque waits for a SYNC"
        fault_seen = time.monotonic() - t_stop
        t1, t2, sw = out
        assert (t1, t2) == (0, 0) and sw & 0x4F in (0x0F, 0x08), f"{out}"  # FAULT REACTION ACTIVE or FAULT
        time.sleep(0.1)
        codes = [c for c, _, _ in master.emergencies()]
        assert codes == [0x8130]
        assert master.node.sdo[0x1003][0].raw == 1
        assert master.node.sdo[0x1003][1].raw & 0xFFFF == 0x8130
        assert master.node.sdo[0x603F].raw == 0x8130
        assert master.statusword() & 0x4F == 0x08
        print(f"heartbeat lost: zero torque {fault_seen * 1e3:.0f} ms after the heartbeat stopped; EMCY {codes}")
        master.start_heartbeat(period_s=0.05, consumer_ms=300)
        time.sleep(0.3)
        t1, t2, sw = master.step((1.0, 0.1), (0.0, 0.0))
        assert sw & 0x4F == 0x08 and (t1, t2) == (0, 0), "the fault cleared itself"
        master.controlword(0x00)
        master.controlword(0x80)  # fault reset: the rising edge of bit 7
        deadline = time.monotonic() + 2.0
        while master.statusword() & 0x4F != 0x40 and time.monotonic() < deadline:
            time.sleep(0.02)
        assert master.statusword() & 0x4F == 0x40  # SWITCH ON DISABLED
    finally:
        master.close()
        status = fw.stop()
    assert status == 0


def test_store_kill_restart_keeps_parameters_and_node_id(iface, tmp_path):
    """Set a parameter and a new node-ID, store (0x1010), kill the process,
    start it again with the same store file and no --node-id: it boots at
    the new node-ID with the parameter, and says it loaded a copy."""
    store = tmp_path / "drive.store"
    master, fw = start(iface, tmp_path, "s1", store=store)
    try:
        assert master.node.sdo[0x2002].raw == 0  # nothing stored yet
        master.set_param(12, 1, 123.25)  # Kf[1]
        master.node.sdo[0x2003].raw = "elbow"  # the label, by segmented download
        master.node.sdo[0x2000].raw = 9  # the node-ID after the next reset
        master.node.sdo[0x1017].raw = 250
        master.node.sdo[0x1010][1].raw = 0x65766173  # "save"
    finally:
        master.close()
    fw.kill()  # no clean exit: the store is already on disk
    master, fw = start(iface, tmp_path, "s2", node_id=9, store=store, protocol="canopen")
    try:
        sdo = master.node.sdo
        assert sdo[0x2002].raw in (1, 2)  # copy A or B
        assert sdo[0x210C][2].raw == pytest.approx(123.25)
        assert sdo[0x2003].raw == "elbow"
        assert sdo[0x1017].raw == 250
        assert sdo[0x2000].raw == 9
        sdo[0x1011][1].raw = 0x64616F6C  # "load": the defaults at the next reset, the node-ID kept
    finally:
        master.close()
        status = fw.stop()
    assert status == 0
    master, fw = start(iface, tmp_path, "s3", node_id=9, store=store, protocol="canopen")
    try:
        assert master.node.sdo[0x2002].raw == 5  # restored defaults
        assert master.node.sdo[0x1017].raw == 100
    finally:
        master.close()
        fw.stop()


def test_nmt_reset_node_reboots_and_stopped_silences_sdo(iface, tmp_path):
    master, fw = start(iface, tmp_path, "nmt")
    try:
        master.node.nmt.state = "STOPPED"
        with pytest.raises(Exception):  # no SDO answer in STOPPED
            master.node.sdo.RESPONSE_TIMEOUT = 0.3
            _ = master.node.sdo[0x1000].raw
        master.node.sdo.RESPONSE_TIMEOUT = 2.0
        master.node.nmt.state = "RESET"
        master.wait_bootup(fw.alive)
        assert master.node.sdo[0x1000].raw == 0x00020192
    finally:
        master.close()
        fw.stop()


def test_two_nodes_on_one_bus_do_not_disturb_each_other(iface, tmp_path):
    """Two CANopen drives (nodes 5 and 6), one master each, the same bus:
    each answers its own SDO and NMT only."""
    m5, f5 = start(iface, tmp_path, "n5", node_id=5)
    m6, f6 = start(iface, tmp_path, "n6", node_id=6)
    try:
        m5.node.sdo[0x2003].raw = "five"
        m6.node.sdo[0x2003].raw = "six"
        assert m5.node.sdo[0x2003].raw == "five" and m6.node.sdo[0x2003].raw == "six"
        m5.node.nmt.state = "STOPPED"
        assert m6.node.sdo[0x1000].raw == 0x00020192
    finally:
        m5.close()
        m6.close()
        assert f5.stop() == 0 and f6.stop() == 0


@pytest.mark.skipif(not have("cangen"), reason="can-utils not installed")
def test_other_nodes_frames_are_filtered_out_by_the_kernel(iface, tmp_path):
    """The Linux drive takes only the identifiers its node receives, as the MCU's acceptance filters
    do: 2,000 frames of other nodes (SDO requests, PDOs, a heartbeat) sent while the drive does not
    run (stopped, as a loaded machine deschedules it) fill none of its receive queue (278 frames in
    the guest; its exit line counts the kernel's drops), and it answers after. The master's own queue
    is enlarged (CanopenMaster): at the default size it overflowed and dropped the drive's answer
    (1 run in 2 in the guest, "No SDO response received")."""
    master, fw = start(iface, tmp_path, "flood", extra=["--watchdog-ms", "10000"])
    try:
        os.kill(fw.proc.pid, signal.SIGSTOP)
        try:
            for ident in ("604", "184", "204", "703"):  # node 4's SDO request, TPDO1, RPDO1; node 3's heartbeat
                r = subprocess.run(["cangen", iface, "-g", "0", "-I", ident, "-L", "8", "-D", "r", "-n", "500"],
                                   capture_output=True, text=True, timeout=120)
                assert r.returncode == 0, r.stderr
        finally:
            os.kill(fw.proc.pid, signal.SIGCONT)
        master.node.sdo.RESPONSE_TIMEOUT = 30.0  # the master's own socket and log take the flood too
        assert master.node.sdo[0x1000].raw == 0x00020192
        if (master.receive_queue_bytes or 0) >= socket_queue.RECEIVE_QUEUE_BYTES:  # root: not bounded by rmem_max
            assert socket_queue.socket_drops(master.net.bus) == 0  # the master lost none: its queue took the flood
        master.node.sdo[0x2003].raw = "after"
        assert master.node.sdo[0x2003].raw == "after"
    finally:
        master.close()
        status = fw.stop()
    assert status == 0
    exit_line = [ln for ln in (tmp_path / "flood-fw.log").read_text().splitlines() if "haac-drive: exit" in ln]
    assert exit_line and exit_line[-1].endswith("frames dropped from the full receive queue 0"), exit_line


def test_master_errors_are_one_line(iface, tmp_path):
    with pytest.raises(HaacError, match="no boot-up"):
        m = CanopenMaster(iface, node_id=77)
        try:
            m.wait_bootup(timeout_s=0.3)
        finally:
            m.close()
