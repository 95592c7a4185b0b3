"""The trace of the Linux drive on vcan, read by the host (haac.drive.trace): a capture of 8
channels x 1,024 samples in RUN, read in IDLE (its readout time printed), and the post-mortem record frozen by
a CommTimeout fault, read in the same process and again after the process is killed and started
on the same record file, by Drive.trace's client and by `haac scope --can --post-mortem`."""

import time

import can
import numpy as np
import pyarrow.parquet as pq

from haac.cli import main
from haac.drive import Drive
from haac.drive import trace as tr
from haac.hil.firmware import FirmwareProcess
from haac.link.can import CanLink

REST = [0.0, 0.0]
EIGHT = ["k", "S1", "S2", "Phat1", "Phat2", "Seq", "State", "CtrlFlags"]


# an Ack within this long: generous for the TCG guest on a loaded machine (a lost Ack was the
# full receive queue, docs/trace.md, not the wait)
ACK_TIMEOUT_S = 10.0

def _start(iface, tmp_path, tag, pm):
    fw = FirmwareProcess(iface, sync="sensor", comm_timeout=10, comm_timeout_wall=8000,
                         extra=("--post-mortem", str(pm)), log_path=tmp_path / f"firmware-{tag}.log")
    link = CanLink(iface)
    try:
        fw.wait_idle(link)
    finally:
        link.close()
    return fw


def test_capture_and_post_mortem_over_vcan(iface, tmp_path):
    pm = tmp_path / "drive.pm"
    fw = _start(iface, tmp_path, "1", pm)
    try:
        with can.Bus(interface="socketcan", channel=iface) as bus:
            d = Drive(bus, timeout_s=ACK_TIMEOUT_S)
            client = tr.TraceClient(d)
            assert client.status() == ("Idle", 0, 0)  # a new record file holds nothing
            d.enable()
            client.setup(EIGHT, tr.parse_trigger("immediate"), pre_pct=10)
            client.wait_done(lambda: d.step(REST, REST))
            d.disable()  # read in IDLE: no sensor sets come while reading, the watchdog would trip in RUN
            t0 = time.monotonic()
            trace = tr.decode(client.read())
            read_s = time.monotonic() - t0
            print(f"readout of 8 channels x {len(trace.t_s)} records ({4 * trace.raw.size} B of data) "
                  f"over {iface}: {read_s:.2f} s")
            assert trace.values.shape == (1024, 8)
            assert np.all(np.diff(trace.values[:, 0]) == 1)  # k: every step, none lost
            assert np.all((np.diff(trace.values[:, 5]) % 256) == 1)  # the sensor sets' Seq
            assert np.all(trace.values[:, 6] == 2)  # RUN
            last_k = None
            d.enable()  # k counts from 0 again: more steps than the record holds, so it is this run's only
            for _ in range(300):
                d.step(REST, REST)
            # no more sensor sets: CommTimeout freezes the record
            deadline = time.monotonic() + 40.0
            while time.monotonic() < deadline and (d.last_fault is None or d.last_fault.code != "CommTimeout"):
                d._receive(0.2)
            assert d.last_fault is not None and d.last_fault.code == "CommTimeout"
            state, _, fault = client.status()
            assert fault == 1  # CommTimeout
            t0 = time.monotonic()
            first = client.read("post-mortem")
            print(f"readout of the post-mortem record ({len(first)} B) over {iface}: {time.monotonic() - t0:.2f} s")
            rec = tr.decode(first)
            assert rec.header["post_mortem"] and rec.header["fault"] == 1
            k = rec.values[:, 0]
            assert len(k) == 256 and np.all(np.diff(k) == 1)
            last_k = int(k[-1])
    finally:
        fw.kill()  # no clean exit, as a watchdog reset
    fw = _start(iface, tmp_path, "2", pm)
    try:
        with can.Bus(interface="socketcan", channel=iface) as bus:
            client = tr.TraceClient(Drive(bus, timeout_s=ACK_TIMEOUT_S))
            assert client.status()[2] == 1  # held across the restart
            again = client.read("post-mortem")
            assert again == first and int(tr.decode(again).values[-1, 0]) == last_k
            # the command over vcan: the same record into files, trace.html among them
            out = tmp_path / "scope-pm"
            # this bus's socket is not read meanwhile: it fills up, the next request must still be answered
            assert main(["scope", "--can", iface, "--post-mortem", "--timeout", str(ACK_TIMEOUT_S), "--no-plot", "--out", str(out)]) == 0
            k = pq.read_table(out / "trace.parquet")["k"].to_pylist()
            assert len(k) == 256 and int(k[-1]) == last_k and (out / "trace.html").stat().st_size > 5000
            # this bus's queue is full; another reader's window keeps it full while the request goes out
            d = client.drive
            with can.Bus(interface="socketcan", channel=iface) as other:
                other.send(can.Message(arbitration_id=d._ids["TraceRead"], is_extended_id=False, data=d._encode(
                    "TraceRead", Buffer=tr.BUFFERS["post-mortem"], Frames=255, Offset=0)))
                streaming = 0
                deadline = time.monotonic() + ACK_TIMEOUT_S
                while streaming < 16 and time.monotonic() < deadline:
                    msg = other.recv(0.5)
                    streaming += msg is not None and msg.arbitration_id == d._ids["TraceData"]
                assert streaming == 16  # the window is on its way
                client.clear_post_mortem()  # its answer comes amid the window (ClearPostMortem ends it)
            assert client.status()[2] == 0
    finally:
        assert fw.stop() == 0
    assert "post-mortem record of fault 1, 256 periods" in (tmp_path / "firmware-2.log").read_text()
