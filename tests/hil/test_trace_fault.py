"""A capture triggered by a fault of the fault matrix (haac.sim.faults), over vcan with the Linux drive
(issue 25): the trace of the periods before the fault equals the drive's telemetry of the same periods,
raw word for raw word and by the header's scales. The telemetry is decimated (every 8th step): the
periods both have are compared, matched by the sensor set's Seq."""

import can
import numpy as np

from haac.drive import Drive
from haac.drive import trace as tr
from haac.hil.firmware import FirmwareProcess
from haac.link import SilLink
from haac.link.can import CanLink
from haac.proto.codec import load_db
from haac.proto.telemetry_table import FRAMES
from haac.run import runner
from haac.run.scenario import Scenario
from haac.sim import faults as cases

SC = Scenario(duration_s=0.4)  # 320 steps; the matrix's faults start at step 150
CASE = "position jump 1 rad"  # FAULT(SensorJump) at the jumped set: the last step is 149
CHANNELS = ["k", "S1", "S2", "Phat1", "Phat2", "Seq", "State", "CtrlFlags"]
ACK_TIMEOUT_S = 10.0  # the TCG guest on a loaded machine


class _Recording(CanLink):
    """A CanLink that keeps every frame it received, in order."""

    def __init__(self, iface):
        super().__init__(iface)
        self.frames = []

    def recv(self, timeout_s):
        f = super().recv(timeout_s)
        if f is not None:
            self.frames.append(f)
        return f


def _telemetry(frames_rx):
    """{Seq: {signal: (raw, physical)}} of the telemetry steps in RUN: each TelemStatus with the
    frames of its step before it (they go out together, TelemStatus last)."""
    db = load_db()
    by_id = {fid: db.get_message_by_name(name) for name, fid, _ in FRAMES}
    status_id = next(fid for name, fid, _ in FRAMES if name == "TelemStatus")
    out, step = {}, {}
    for fid, data in frames_rx:
        msg = by_id.get(fid)
        if msg is None:
            continue
        word = int.from_bytes(data, "little")
        phys = msg.decode(data, decode_choices=False)
        for s in msg.signals:  # the raw bits by the DBC's positions (all little-endian)
            step[s.name] = ((word >> s.start) & ((1 << s.length) - 1), float(phys[s.name]))
        if fid == status_id:
            if step["State"][0] == 2:
                out[step["Seq"][0]] = step
            step = {}
    return out


def test_fault_capture_equals_telemetry(iface, tmp_path):
    clean, _ = runner.run(SC, SilLink(SC), progress=False, telem_decimation=8)
    fw = FirmwareProcess(iface, sync="sensor", comm_timeout=10, comm_timeout_wall=4000, log_path=tmp_path / "fw.log")
    links = []
    try:
        with can.Bus(interface="socketcan", channel=iface) as bus:
            client = tr.TraceClient(Drive(bus, timeout_s=ACK_TIMEOUT_S))

            def make_link():
                link = _Recording(iface)
                links.append(link)
                fw.wait_idle(link)
                client.setup(CHANNELS, tr.parse_trigger("fault"), pre_pct=100)  # armed in IDLE
                return link

            ok, observed, info = cases.run_scenario(CASE, make_link, SC, clean)
            assert ok, observed
            assert client.status()[0] == "Done"
            trace = tr.decode(client.read())
    finally:
        assert fw.stop() == 0
    telem = _telemetry(links[0].frames)
    col = {c: i for i, c in enumerate(trace.columns)}
    seq = trace.raw[:, col["Seq"]]
    h = trace.header
    print(f"{CASE}: {observed}; capture of {h['records']} records, trigger record {trace.trigger_index}, "
          f"{len(telem)} telemetry steps in RUN")
    assert h["triggered"] and trace.trigger_index == h["records"] - 1  # 100 % pre-trigger: the trigger's record last
    assert np.all(np.diff(trace.raw[:, col["k"]].astype(np.int64)) == 1)  # every step, none lost
    assert int(seq[-1]) == 149  # the fault's period: the last step, the set before the jump
    assert np.all(trace.raw[:, col["State"]] == 2)
    both = [i for i, s in enumerate(seq) if int(s) in telem]
    assert len(both) >= 18  # steps 0, 8, .. 144 of the 150 the capture holds
    for i in both:
        t = telem[int(seq[i])]
        for name in CHANNELS[1:]:
            raw, phys = t[name]
            assert int(trace.raw[i, col[name]]) == raw, f"Seq {seq[i]} {name}: trace raw {trace.raw[i, col[name]]:#x}, telemetry {raw:#x}"
            assert trace.values[i, col[name]] == phys, f"Seq {seq[i]} {name}: trace {trace.values[i, col[name]]}, telemetry {phys}"
    print(f"trace equals telemetry in {len(both)} periods x {len(CHANNELS) - 1} signals, raw and scaled")
