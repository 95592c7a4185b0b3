"""The trace's CANopen readout over vcan: the Linux drive with --protocol canopen --post-mortem
FILE, the canopen package as master; the post-mortem record a CommTimeout froze, read by SDO
block upload of 0x2009 sub 2 (its time printed) and by segmented upload, and by `haac scope
--protocol canopen --post-mortem` after the process was killed and started on the same file."""

import time

import pyarrow.parquet as pq
import numpy as np
import pytest

from haac.cli import main
from haac.drive import trace as tr
from haac.hil.canopen_master import CanopenMaster
from haac.hil.firmware import FirmwareProcess

NODE = 5
SDO_TIMEOUT_S = 5.0  # the TCG guest on a loaded machine; canopen's 0.3 s is for a real bus


def _start(iface, tmp_path, tag, pm):
    master = CanopenMaster(iface, node_id=NODE, log_path=tmp_path / f"bus-{tag}.log")
    # the wall-clock limit and the process watchdog both 8 s: a stall of the TCG guest is not a fault;
    # the SDO server's 1 s is for a real bus: canopen's client takes 0.3-1 s for a block of 127 in
    # the guest (an abort 0x05040000 in the CI run of 2026-12-24)
    fw = FirmwareProcess(iface, sync="sensor", comm_timeout=10, comm_timeout_wall=8000, protocol="canopen", node_id=NODE,
                         extra=("--post-mortem", str(pm)), log_path=tmp_path / f"firmware-{tag}.log",
                         sdo_timeout_ms=int(SDO_TIMEOUT_S * 1000))
    master.wait_bootup(fw.alive)
    master.node.sdo.RESPONSE_TIMEOUT = SDO_TIMEOUT_S
    n = master.node  # BaseNode402's state changes: its 0.4-0.8 s ran out in the loaded guest
    n.TIMEOUT_SWITCH_STATE_FINAL = n.TIMEOUT_SWITCH_STATE_SINGLE = n.TIMEOUT_SWITCH_OP_MODE = SDO_TIMEOUT_S
    return master, fw


def test_post_mortem_by_sdo_upload_over_vcan(iface, tmp_path):
    pm = tmp_path / "drive.pm"
    master, fw = _start(iface, tmp_path, "1", pm)
    try:
        sdo = master.node.sdo
        with pytest.raises(tr.TraceError, match="nothing to read"):
            tr.read_canopen(sdo, "post-mortem")  # a new record file holds nothing
        master.configure_pdos(target_position=False)
        master.operational()
        for i in range(300):
            master.step([0.1 * i / 800, -0.2 * i / 800], [0.1, -0.2], timeout_s=SDO_TIMEOUT_S)
        # no more encoder PDOs: CommTimeout freezes the record
        deadline = time.monotonic() + 40.0
        while True:
            try:
                t0 = time.monotonic()
                buf = tr.read_canopen(sdo, "post-mortem")
                block_s = time.monotonic() - t0
                break
            except tr.TraceError:
                assert time.monotonic() < deadline, "no post-mortem record after the encoder PDOs stopped"
                time.sleep(0.5)
        t0 = time.monotonic()
        seg = tr.read_canopen(sdo, "post-mortem", block=False)
        seg_s = time.monotonic() - t0
        print(f"post-mortem record ({len(buf)} B) by SDO over {iface}: block upload {block_s:.2f} s, "
              f"segmented {seg_s:.2f} s")
        assert seg == buf
        rec = tr.decode(buf)
        k = rec.values[:, 0]
        assert rec.header["post_mortem"] and rec.header["fault"] == 1  # CommTimeout
        assert len(k) == 256 and np.all(np.diff(k) == 1)
        assert rec.values[-1, 1] == pytest.approx(0.1 * 299 / 800, abs=1e-4)  # q of the last sets
    finally:
        master.close()
        fw.kill()  # no clean exit, as a watchdog reset
    master, fw = _start(iface, tmp_path, "2", pm)
    try:
        master.close()  # the command's own canopen Network reads it
        out = tmp_path / "scope-co"
        assert main(["scope", "--can", iface, "--protocol", "canopen", "--node", str(NODE), "--post-mortem",
                     "--timeout", str(SDO_TIMEOUT_S), "--no-plot", "--out", str(out)]) == 0
        assert pq.read_table(out / "trace.parquet")["k"].to_pylist() == k.tolist()  # held across the restart
    finally:
        fw.kill()


def test_capture_of_eight_channels_by_sdo_over_vcan(iface, tmp_path):
    """A full buffer (8 channels x 1,024 records) set up through 0x200A and read by SDO block upload
    of 0x2009 sub 1 over vcan: the readout's time printed (docs/trace.md, "Measured")."""
    master, fw = _start(iface, tmp_path, "cap", tmp_path / "drive.pm")
    try:
        sdo = master.node.sdo
        master.configure_pdos(target_position=False)
        master.operational()
        eight = ["k", "0x6064.0", "0x606C.0", "0x6864.0", "0x686C.0", "S1", "S2", "0x6041.0"]
        tr.setup_canopen(sdo, eight)
        steps = 0
        while tr.status_canopen(sdo)[0] != "Done":
            for _ in range(64):
                master.step([0.0, 0.0], [0.0, 0.0], timeout_s=SDO_TIMEOUT_S)
            steps += 64
            assert steps < 4096, "the capture did not end"
        t0 = time.monotonic()
        buf = tr.read_canopen(sdo, "capture")
        read_s = time.monotonic() - t0
        rec = tr.decode(buf)
        print(f"capture 8 x {len(rec.t_s)} ({len(buf)} B) by SDO block upload over {iface}: {read_s:.2f} s")
        assert len(rec.t_s) == 1024 and np.all(np.diff(rec.values[:, 0]) == 1)
    finally:
        master.close()
        fw.kill()
