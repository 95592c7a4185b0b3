"""The drive's trace read from the host over the DBC protocol (haac.drive.trace, `haac scope`),
against the in-process drive: a capture equals the telemetry of the same steps to the bit, the
trigger is where the signal crosses, and bad input is refused before anything is sent."""

import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from haac.cli import main
from haac.drive import Drive
from haac.drive import trace as tr
from haac.drive.silbus import SilBus
from haac.errors import UsageError

REST = [0.0, 0.0]


@pytest.fixture
def drive():
    bus = SilBus()
    d = Drive(bus)
    yield d
    bus.shutdown()


def test_capture_equals_the_telemetry_of_the_same_steps(drive):
    drive.start_telemetry(1)
    drive.enable()
    trace = drive.trace(["Seq", "S1", "Phat1"], "immediate", step=lambda: drive.step(REST, REST))
    telem = list(drive.telemetry(timeout_s=0.0))
    assert trace.values.shape == (8192 // 3, 3)
    rows = [(t.seq, t.signals["S1"], t.signals["Phat1"]) for t in telem]
    first = tuple(trace.values[0])
    starts = [i for i, r in enumerate(rows) if r == first]
    assert starts, "the capture's first record is no telemetry step"
    got = np.array(rows[starts[0]:starts[0] + len(trace.values)])
    assert got.shape == trace.values.shape
    assert np.array_equal(got, trace.values)  # to the bit: float32 both ways


def test_scope_cli_edge_trigger_with_pre_trigger(tmp_path):
    out = tmp_path / "scope"
    assert main(["scope", "--sil", "--channels", "k,S1", "--trigger", "edge:S1:rising:0", "--pre", "50",
                 "--decimation", "3", "--out", str(out)]) == 0
    table = pq.read_table(out / "trace.parquet")
    k = np.array(table["k"])
    s1 = np.array(table["S1"])
    trig = np.array(table["trigger"])
    assert np.all(np.diff(k) == 3)  # every third step
    i = int(np.flatnonzero(trig)[0])
    doc = json.loads((out / "trace.json").read_text())
    phase = doc["header"]["trigger_phase"]  # the crossing's step in the bin of record i
    assert 0 <= phase < 3 and s1[i - 1] < 0.0 <= s1[i + 1]
    assert (s1[i] >= 0.0) == (phase == 0)
    assert doc["trigger_index"] == i and doc["header"]["decimation"] == 3
    assert (out / "trace.png").stat().st_size > 1000
    assert (out / "trace.csv").read_text().splitlines()[0] == "t_s,k,S1,trigger"


@pytest.mark.parametrize("channels, trigger, message", [
    (["bogus"], tr.Trigger(), "unknown channel"),
    (["k"] * 9, tr.Trigger(), "1..8"),
    (["k"], tr.Trigger("edge", "S1", "rising", 0.0), "not among the channels"),
    (["k"], tr.Trigger("level", "nothing", "rising", 0.0), "unknown channel"),
])
def test_bad_input_is_refused_before_anything_is_sent(drive, channels, trigger, message):
    sent = []
    drive._send = lambda name, data: sent.append(name)
    with pytest.raises(UsageError, match=message):
        tr.TraceClient(drive).setup(channels, trigger)
    assert sent == []


def test_the_drives_refusals_are_one_line_and_exit_2(tmp_path, capsys):
    assert main(["scope", "--sil", "--post-mortem", "--out", str(tmp_path / "pm")]) == 2  # the SIL keeps none
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "EInval" in err
    assert main(["scope", "--sil", "--trigger", "level:S1:either:0", "--out", str(tmp_path / "x")]) == 2


def test_readout_while_capturing_is_refused(drive):
    drive.enable()
    client = tr.TraceClient(drive)
    client.setup(["k"], tr.Trigger("level", "k", "rising", 1e9))
    drive.step(REST, REST)
    with pytest.raises(tr.TraceError, match="EState"):
        client.read()
    client.stop()
    assert client.status()[0] == "Done"
    assert len(tr.decode(client.read()).t_s) >= 1


def test_decode_refuses_what_is_no_trace():
    with pytest.raises(tr.TraceError, match="magic"):
        tr.decode(bytes(64))


def test_post_mortem_frozen_by_a_fault_survives_a_reboot():
    bus = SilBus()
    try:
        d = Drive(bus)
        client = tr.TraceClient(d)
        d.enable()
        for i in range(300):
            d.step([0.1 * i / 800, -0.2 * i / 800], [0.1, -0.2])  # moving: the record carries q and qdot
        assert client.status() == ("Idle", 0, 0)  # no capture, no record held
        deadline = 200
        while (d.last_fault is None or d.last_fault.code != "CommTimeout") and deadline:
            d._receive(0.01)  # the bus ticks while it waits: no sensor set comes
            deadline -= 1
        assert d.last_fault is not None and d.last_fault.code == "CommTimeout"
        assert client.status()[2] == 1
        first = client.read("post-mortem")
        rec = tr.decode(first)
        k = rec.values[:, 0]
        assert rec.header["post_mortem"] and rec.header["fault"] == 1 and rec.trigger_index == len(k) - 1
        assert len(k) == 256 and np.all(np.diff(k) == 1)
        assert rec.values[-1, 1] == pytest.approx(0.1 * 299 / 800, abs=1e-4)  # q of the last set
        assert rec.values[-1, 2] == pytest.approx(-0.2 * 299 / 800, abs=1e-4)
        assert np.allclose(rec.values[-200:, 3:5], [0.1, -0.2], atol=1e-3)  # qdot of the last sets
        bus.reboot()
        d2 = Drive(bus)
        c2 = tr.TraceClient(d2)
        assert c2.status()[2] == 1  # held across the reset
        assert c2.read("post-mortem") == first
        c2.clear_post_mortem()
        assert c2.status()[2] == 0
        with pytest.raises(tr.TraceError, match="EInval"):
            c2.read("post-mortem")
    finally:
        bus.shutdown()
