"""The trace's readout over CANopen: the post-mortem record of the in-process CANopen drive (python-
can's virtual bus), read by SDO upload of its DOMAIN object 0x2009 with the canopen package's own
SDO client (haac.drive.trace.read_canopen), block and segmented, decoded as the DBC readout."""

import time
import uuid

import can
import numpy as np
import pyarrow.parquet as pq
import pytest

from haac.cli import main
from haac.drive import trace as tr
from haac.drive.silbus import SilNode
from haac.hil.canopen_master import CanopenMaster


@pytest.fixture
def drive():
    channel = f"trace-co-{uuid.uuid4().hex}"
    master = CanopenMaster(channel, interface="virtual")
    node = SilNode(can.Bus(interface="virtual", channel=channel), protocol="canopen", node_id=1)
    try:
        node.start()
        master.wait_bootup()
        yield master, channel
    finally:
        master.close()
        node.close()


def test_post_mortem_record_by_sdo_upload(drive, tmp_path, capsys):
    drive, channel = drive
    sdo = drive.node.sdo
    with pytest.raises(tr.TraceError, match="nothing to read"):
        tr.read_canopen(sdo, "post-mortem")  # none held yet
    with pytest.raises(tr.TraceError, match="nothing to read"):
        tr.read_canopen(sdo, "capture")
    sdo[0x2020][2].raw = 800  # the wall watchdog: 1 s without encoder PDOs (a slow Python master)
    drive.configure_pdos(target_position=False)
    drive.operational()
    for i in range(300):
        drive.step([0.1 * i / 800, -0.2 * i / 800], [0.1, -0.2])
    # no more encoder PDOs: CommTimeout freezes the record
    deadline = time.monotonic() + 10.0
    while True:
        try:
            buf = tr.read_canopen(sdo, "post-mortem")
            break
        except tr.TraceError:
            assert time.monotonic() < deadline, "no post-mortem record after the encoder PDOs stopped"
            time.sleep(0.1)
    rec = tr.decode(buf)
    k = rec.values[:, 0]
    assert rec.header["post_mortem"] and rec.header["fault"] == 1  # CommTimeout
    assert len(k) == 256 and np.all(np.diff(k) == 1)
    assert rec.values[-1, 1] == pytest.approx(0.1 * 299 / 800, abs=1e-4)  # q of the last sets
    assert rec.values[-1, 2] == pytest.approx(-0.2 * 299 / 800, abs=1e-4)
    assert tr.read_canopen(sdo, "post-mortem", block=False) == buf  # segmented: the same bytes
    out = tmp_path / "scope-co"
    assert main(["scope", "--can", channel, "--interface", "virtual", "--protocol", "canopen", "--post-mortem",
                 "--no-plot", "--out", str(out)]) == 0
    assert pq.read_table(out / "trace.parquet")["k"].to_pylist() == k.tolist()
    assert "SDO block upload" in capsys.readouterr().out


def test_scope_over_canopen_refuses_a_capture_in_one_line(tmp_path, capsys):
    assert main(["scope", "--can", "vcan0", "--protocol", "canopen", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--post-mortem" in err
