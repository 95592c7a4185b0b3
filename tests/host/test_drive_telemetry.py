"""`Drive.telemetry()` follows the telemetry table (haac.proto.telemetry_table, generated from
firmware/proto/haac_telemetry.toml): a record is the frames of FRAMES, in their order, closed by
the last of them, with every signal of every frame; a frame added to the table (and the DBC)
reaches the records with no edit of haac.drive."""

import can
import pytest

from haac.drive import Drive
from haac.drive.silbus import SilBus
from haac.plant.arm2 import Arm2Plant
from haac.proto import load_db, telemetry_table
from haac.proto.codec import DBC_PATH

DB = load_db()


def table_signals(db):
    """The signal names of the table's frames, in send order."""
    return [s.name for name, _, _ in telemetry_table.FRAMES for s in db.get_message_by_name(name).signals]


def test_records_carry_every_signal_of_the_table_s_frames():
    """A SIL run streamed at decimation 1: one record per step, with each of the table's signals,
    and the named fields are those signals."""
    bus = SilBus()
    d = Drive(bus)
    d.start_telemetry()
    d.enable()
    plant = Arm2Plant()
    for _ in range(20):
        t = d.step(plant.q, plant.qd)
        plant.step(t.tau_nm, 1 / 800)
    d.disable()
    tel = list(d.telemetry(timeout_s=0))
    bus.shutdown()
    assert len(tel) == 20
    for r in tel:
        assert list(r.signals) == table_signals(DB)
        assert r.s == (r.signals["S1"], r.signals["S2"])
        assert r.p_hat == tuple(r.signals[f"Phat{i}"] for i in range(1, 5))
        assert r.kappa2 == (r.signals["Kappa2_1"], r.signals["Kappa2_2"])
        assert r.seq == r.signals["Seq"] and r.ctrl_flags == r.signals["CtrlFlags"]
    assert any(r.s != (0.0, 0.0) for r in tel) and tel[-1].state == "Run"


# a message no table has: its name and the first identifier after the telemetry's that is free
NEW_ID = min(i for i in range(0x125, 0x140) if i not in {m.frame_id for m in DB.messages})
NEW = ("TelemProbe", NEW_ID, 8)
NEW_DBC = f"""
BO_ {NEW_ID} TelemProbe: 8 Drive
 SG_ Probe1 : 0|32@1- (1,0) [-1E+06|1E+06] "rad" Host
 SG_ Probe2 : 32|32@1- (1,0) [-1E+06|1E+06] "rad" Host
"""


@pytest.fixture
def table_with_a_new_frame(tmp_path, monkeypatch):
    """haac.dbc with one more telemetry message, and the table with it last (what `make telemetry`
    would generate from a [[frame]] added at the end)."""
    text = DBC_PATH.read_text()
    at = text.index("\nCM_ ")
    text = (text[:at] + NEW_DBC + text[at:]
            + f"SIG_VALTYPE_ {NEW_ID} Probe1 : 1;\nSIG_VALTYPE_ {NEW_ID} Probe2 : 1;\n")
    path = tmp_path / "haac-more.dbc"
    path.write_text(text)
    monkeypatch.setattr(telemetry_table, "FRAMES", telemetry_table.FRAMES + (NEW,))
    return load_db(path)


def test_a_frame_added_to_the_table_reaches_the_records(table_with_a_new_frame):
    """The frames of one step sent on a python-can virtual bus, each signal a distinct value: no
    record before the table's last frame (now the new one), then one with all of them."""
    db = table_with_a_new_frame
    drive_side = can.Bus(interface="virtual", channel="telemetry-table")
    host_side = can.Bus(interface="virtual", channel="telemetry-table")
    try:
        d = Drive(host_side, db=db)
        want = {}
        for k, (name, fid, length) in enumerate(telemetry_table.FRAMES):
            m = db.get_message_by_name(name)
            assert (m.frame_id, m.length) == (fid, length)
            values = {}
            for i, s in enumerate(m.signals):
                values[s.name] = float(k * 8 + i + 1) if s.is_float else min(k * 8 + i + 1, int(s.maximum))
            want.update(values)
            drive_side.send(can.Message(arbitration_id=fid, data=m.encode(values), is_extended_id=False))
            got = list(d.telemetry(timeout_s=0.2))
            last = k == len(telemetry_table.FRAMES) - 1
            assert len(got) == (1 if last else 0), f"after {name}: {len(got)} records"
        r = got[0]
        assert dict(r.signals) == pytest.approx(want)
        assert list(r.signals) == table_signals(db)
        assert (r.signals["Probe1"], r.signals["Probe2"]) == (want["Probe1"], want["Probe2"])
        assert r.s == (want["S1"], want["S2"]) and r.seq == want["Seq"]
    finally:
        drive_side.shutdown()
        host_side.shutdown()
