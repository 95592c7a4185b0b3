"""The trace over CANopen, the in-process CANopen drive on python-can's virtual bus and the canopen
package's own SDO client: the post-mortem record read by SDO upload of its DOMAIN object 0x2009
(haac.drive.trace.read_canopen), block and segmented, decoded as the DBC readout; a capture set up
by writing 0x200A (haac.drive.trace.setup_canopen) and read by 0x2009 sub 1; `haac scope
--protocol canopen` for both."""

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


def test_scope_over_canopen_checks_names_before_the_bus(tmp_path, capsys):
    assert main(["scope", "--can", "vcan-none", "--protocol", "canopen", "--channels", "k,NoSuch",
                 "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "NoSuch" in err
    assert main(["scope", "--protocol", "canopen", "--out", str(tmp_path / "y")]) == 2
    assert "--can" in capsys.readouterr().err

def test_capture_set_up_and_read_over_canopen(drive, tmp_path, capsys):
    """The capture's setup written to 0x200A by SDO (channels by name, a level trigger with a
    pre-trigger part), armed, stepped by the master's encoder PDOs and SYNC, read by 0x2009 sub 1;
    then the same by `haac scope --protocol canopen` while the master steps the drive."""
    import threading

    master, channel = drive
    sdo = master.node.sdo
    sdo[0x2020][2].raw = 8000  # the wall watchdog: a slow Python master
    master.configure_pdos(target_position=False)
    master.operational()
    with pytest.raises(tr.TraceError, match="EUnsupported"):
        tr.setup_canopen(sdo, ["k"], tr.Trigger("sync", level=5))  # SYNC carries no counter (0x1019 = 0)
    eight = ["k", "0x6064.0", "0x606C.0", "0x6864.0", "0x686C.0", "S1", "S2", "0x6041.0"]  # 1,024 records
    srcs = tr.setup_canopen(sdo, eight, tr.Trigger("level", "0x6064.0", "rising", 0.05), pre_pct=25, decimation=2)
    assert [s.name for s in srcs] == eight
    assert tr.status_canopen(sdo)[0] == "Armed"
    with pytest.raises(tr.TraceError, match="EState"):
        tr.read_canopen(sdo, "capture")  # refused while capturing
    with pytest.raises(tr.TraceError, match="EState"):
        tr.setup_canopen(sdo, ["k"])  # no setup while capturing
    i = 0
    while tr.status_canopen(sdo)[0] != "Done":
        q_rad = max(0, i - 600) * 0.5 / 800  # at rest until the pre-trigger part is full, then a ramp
        master.step([q_rad, 0.0], [0.0, 0.0])
        i += 1
        assert i < 6000, "the capture did not end"
    rec = tr.decode(tr.read_canopen(sdo, "capture"))
    k, q = rec.values[:, 0], rec.values[:, 1]
    assert len(k) == 1024 and np.all(np.diff(k) == 2)  # decimation 2
    t = rec.trigger_index
    assert q[t] >= 0.05 > q[t - 1]  # the trigger: the first record at or above the level
    assert t == 256  # 25 % before it

    out = tmp_path / "scope-cap"
    result = {}
    cmd = threading.Thread(target=lambda: result.setdefault("rc", main([
        "scope", "--can", channel, "--interface", "virtual", "--protocol", "canopen", "--channels", ",".join(eight),
        "--decimation", "1", "--no-plot", "--wait", "20", "--out", str(out)])))
    cmd.start()
    while cmd.is_alive():
        master.step([q_rad, 0.0], [0.0, 0.0])  # held where the ramp ended (a jump is a sensor fault)
    assert result["rc"] == 0
    k2 = pq.read_table(out / "trace.parquet")["k"].to_pylist()
    assert len(k2) == 1024 and all(b - a == 1 for a, b in zip(k2, k2[1:]))
    assert "0x2009 sub 1" in capsys.readouterr().out
