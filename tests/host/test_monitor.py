"""haac monitor's server logic: against the in-process drive on python-can's virtual bus.

The drive (SilNode, DBC protocol, node 1) answers parameters and sends heartbeats and health;
a second node's frames are made here with the DBC (haac.proto.codec) and sent on the same
virtual channel, as a drive would. The WebSocket protocol is tested with the websockets client.
"""

import itertools
import json
import threading
import time
import urllib.error
import urllib.request

import can
import pyarrow.parquet as pq
import pytest

from haac.cli import main
from haac.drive.silbus import SilNode
from haac.monitor import Monitor, MonitorServer, record
from haac.proto import layout
from haac.proto.codec import load_db

_channels = itertools.count()


def wait(cond, timeout_s=5.0):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.02)
    return cond()


class FakeDrive:
    """Frames of drive `node`, encoded with the DBC, sent on a bus."""

    def __init__(self, bus, node, channel=None):
        self.bus, self.node, self.db, self.channel = bus, node, load_db(), channel

    def send(self, name, **signals):
        m = self.db.get_message_by_name(name)
        fid = layout.frame_id(name, self.node, self.db)
        self.bus.send(can.Message(arbitration_id=fid, data=m.encode(signals), is_extended_id=False))


@pytest.fixture
def bench():
    channel = f"test-monitor-{next(_channels)}"
    node = SilNode(can.Bus(interface="virtual", channel=channel), protocol="dbc", node_id=1).start()
    mbus = can.Bus(interface="virtual", channel=channel)
    fbus = can.Bus(interface="virtual", channel=channel)
    monitor = Monitor(mbus).start()
    yield monitor, FakeDrive(fbus, 2, channel), node
    monitor.close()
    node.close()
    mbus.shutdown()
    fbus.shutdown()


def test_every_drive_with_state_fault_and_health(bench):
    monitor, fake, _ = bench
    fake.send("Heartbeat", State=3, FaultCode=1, Controller=1, Numeric=0, Sync=1, UptimeMs=4200)
    fake.send("DriveFault", FaultCode=1, State=3, FaultCount=2, Detail=11)
    fake.send("DriveHealth", Tec=17, Rec=3, CanState=1, ErrPassiveCount=4, BusOffCount=1, TxDrops=9, TorqueDrops=5,
              CtrlOverruns=6)
    fake.send("TelemStatus", Seq=1, State=3, FaultCode=1, Controller=1, Numeric=0, CtrlFlags=0, RxBadCount=33)
    assert wait(lambda: "1" in monitor.status() and monitor.status().get("2", {}).get("rx_bad") == 33)
    st = monitor.status()
    assert st["1"]["state"] == "Idle" and st["1"]["fault"] == "None" and st["1"]["health"]["CanState"] == "ErrorActive"
    two = st["2"]
    assert (two["state"], two["fault"], two["controller"], two["uptime_ms"]) == ("Fault", "CommTimeout", "PDAC", 4200)
    assert (two["fault_count"], two["fault_detail"]) == (2, 11)
    assert two["health"] == {"Tec": 17, "Rec": 3, "CanState": "ErrorPassive", "ErrPassiveCount": 4, "BusOffCount": 1,
                             "TxDrops": 9, "TorqueDrops": 5, "CtrlOverruns": 6}


def test_only_the_nodes_asked_for():
    channel = f"test-monitor-{next(_channels)}"
    mbus, fbus = can.Bus(interface="virtual", channel=channel), can.Bus(interface="virtual", channel=channel)
    monitor = Monitor(mbus, nodes=[3]).start()
    try:
        FakeDrive(fbus, 2).send("TelemS", S1=1.0, S2=2.0)
        FakeDrive(fbus, 3).send("TelemS", S1=3.0, S2=4.0)
        assert wait(lambda: "3" in monitor.status())
        time.sleep(0.1)
        assert list(monitor.status()) == ["3"]
        _, series = monitor.samples_since(0)
        assert series == {"3": {"S1": [[series["3"]["S1"][0][0]], [3.0]], "S2": [[series["3"]["S2"][0][0]], [4.0]]}}
    finally:
        monitor.close()
        mbus.shutdown()
        fbus.shutdown()
    with pytest.raises(layout.LayoutError):
        Monitor(mbus, nodes=[99])


def test_samples_come_once_in_order_and_by_signal(bench):
    monitor, fake, _ = bench
    for i in range(5):
        fake.send("TelemS", S1=float(i), S2=-float(i))
        fake.send("Torque", Tau1=0.5 * i, Tau2=0.0, Seq=i, State=2, Sat1=0, Sat2=0, CtrlFault=0)
    assert wait(lambda: len(monitor.samples_since(0, ["S1"])[1].get("2", {}).get("S1", [[]])[0]) == 5)
    seq, series = monitor.samples_since(0, ["S1", "Tau1"])
    assert series["2"]["S1"][1] == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert series["2"]["Tau1"][1] == [0.0, 0.5, 1.0, 1.5, 2.0]
    assert "S2" not in series["2"]
    t = series["2"]["S1"][0]
    assert t == sorted(t)
    # nothing new: nothing sent again
    assert monitor.samples_since(seq, ["S1"])[1] == {}
    fake.send("TelemS", S1=9.0, S2=0.0)
    assert wait(lambda: monitor.samples_since(seq, ["S1"])[1] != {})
    new = monitor.samples_since(seq, ["S1", "Tau1"])[1]  # the last Torque was sent already
    assert list(new["2"]) == ["S1"] and new["2"]["S1"][1] == [9.0]


def test_parameters_by_name_with_the_drives_ack_and_refusal(bench):
    monitor, _, _ = bench
    assert wait(lambda: "1" in monitor.status())
    w = monitor.param(1, "Kf", 0, 150.0)
    assert (w.ok, w.result, w.value, w.state) == (True, "Ok", 150.0, "Idle")
    r = monitor.param(1, "kf", 0)  # the snake-case name too
    assert (r.ok, r.name, r.value) == (True, "Kf", 150.0)
    bad = monitor.param(1, "Lambda", 0, -1.0)
    assert (bad.ok, bad.result, bad.state) == (False, "ERange", "Idle")
    assert "refused" in bad.message and "ERange" in bad.message
    assert monitor.param(1, "Kf", 7, 1.0).result == "EInval"
    assert monitor.param(1, "Nope", 0, 1.0).result == "Unknown"
    assert monitor.param(1, "Kf", 0, 1e9).result == "Invalid"  # outside ParamSet.Value's range: not sent
    monitor.timeout_s = 0.3
    assert monitor.param(4, "Kf", 0).result == "Timeout"  # nobody is node 4


def test_a_write_takes_its_own_ack_not_another_requests(bench):
    monitor, fake, _ = bench
    db = load_db()
    set_id = layout.frame_id("ParamSet", 2, db)
    pids = {str(v): k for k, v in db.get_message_by_name("ParamSet").get_signal_by_name("ParamId").choices.items()}
    listen = can.Bus(interface="virtual", channel=fake.channel)
    done = threading.Event()

    def answer():  # node 2 answers a late Ack of another parameter first, then this one's
        while not done.is_set():
            msg = listen.recv(0.05)
            if msg is not None and msg.arbitration_id == set_id:
                req = db.get_message_by_name("ParamSet").decode(msg.data, decode_choices=False)
                fake.send("Ack", Cmd=241, Result=0, State=1, Arg=pids["Lambda"], Value=999.0)
                fake.send("Ack", Cmd=241, Result=0, State=1, Arg=req["ParamId"], Value=req["Value"])

    th = threading.Thread(target=answer, daemon=True)
    th.start()
    try:
        r = monitor.param(2, "Kf", 0, 150.0)
    finally:
        done.set()
        th.join()
        listen.shutdown()
    assert (r.ok, r.name, r.value) == (True, "Kf", 150.0)


def test_recording_writes_parquet_and_mdf4(bench, tmp_path):
    monitor, fake, _ = bench
    monitor.recorder.start(monitor.now())
    for i in range(10):
        fake.send("TelemS", S1=float(i), S2=0.0)
    assert wait(lambda: sum(1 for r in monitor.recorder.rows if r[1] == 2) == 10)
    assert wait(lambda: any(r[1] == 1 and r[2] == "Heartbeat" for r in monitor.recorder.rows))
    rows = monitor.recorder.stop()
    paths = record.write(rows, tmp_path, stem="rec", mdf=True)
    assert [p.name for p in paths] == ["rec.parquet", "rec.mf4"]
    df = pq.read_table(paths[0]).to_pandas()
    s1 = df[(df.node == 2) & (df.message == "TelemS") & (df.signal == "S1")]
    assert list(s1.value) == [float(i) for i in range(10)]
    assert (df[df.node == 1].message == "Heartbeat").any()  # the real drive's frames too
    from asammdf import MDF

    with MDF(paths[1]) as mdf:
        sig = mdf.get("n2.TelemS.S1")
    assert list(sig.samples) == [float(i) for i in range(10)]


def _get(url):
    try:
        with urllib.request.urlopen(url, timeout=5) as r:
            return r.status, r.headers, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.headers, b""


def test_server_serves_the_page_its_files_and_a_websocket(bench, tmp_path):
    from websockets.exceptions import InvalidStatus
    from websockets.sync.client import connect

    monitor, fake, _ = bench
    server = MonitorServer(monitor, port=0, out=tmp_path / "rec")
    port = server.start()
    try:
        assert server.url == f"http://127.0.0.1:{port}/"
        status, headers, body = _get(server.url)
        assert status == 200 and headers["Content-Type"].startswith("text/html") and b"/static/plot.js" in body
        assert "default-src 'self'" in headers["Content-Security-Policy"]
        for name in ("plot.js", "monitor.js", "monitor.css"):
            status, headers, body = _get(server.url + "static/" + name)
            assert status == 200 and len(body) > 500, name
        assert _get(server.url + "static/../server.py")[0] == 404
        assert _get(server.url + "nothing")[0] == 404
        with pytest.raises(InvalidStatus):
            connect(f"ws://127.0.0.1:{port}/ws", origin="http://elsewhere.example", open_timeout=5)
        with connect(f"ws://127.0.0.1:{port}/ws", open_timeout=5) as ws:
            hello = json.loads(ws.recv(5))
            assert hello["type"] == "hello" and "Kf" in hello["params"]
            assert {"S1", "Tau1", "Phat1"} <= {s["name"] for s in hello["signals"]}
            ws.send(json.dumps({"type": "plot", "signals": ["S1"]}))
            fake.send("TelemS", S1=4.25, S2=0.0)
            got, nodes = [], {}
            end = time.monotonic() + 5
            while time.monotonic() < end and not (got and "1" in nodes):  # node 1's heartbeat may come later
                m = json.loads(ws.recv(5))
                if m["type"] == "update":
                    nodes = m["nodes"]
                    got = got or m["series"].get("2", {}).get("S1", [[], []])[1]
            assert 4.25 in got
            assert "1" in nodes and nodes["1"]["state"] == "Idle"
            ws.send(json.dumps({"type": "param", "id": 7, "op": "set", "node": 1, "name": "Lambda", "index": 0,
                                "value": -1}))
            ws.send(json.dumps({"type": "param", "id": 8, "op": "set", "node": 1, "name": "Kf", "index": 1,
                                "value": 120}))
            answers = {}
            while len(answers) < 2:
                m = json.loads(ws.recv(5))
                if m["type"] == "param":
                    answers[m["id"]] = m
            assert (answers[7]["ok"], answers[7]["result"]) == (False, "ERange")
            assert (answers[8]["ok"], answers[8]["value"]) == (True, 120.0)
            ws.send(json.dumps({"type": "record", "on": True}))
            while not (m["type"] == "record" and m["recording"]):
                m = json.loads(ws.recv(5))
            fake.send("TelemS", S1=1.0, S2=0.0)
            time.sleep(0.2)
            ws.send(json.dumps({"type": "record", "on": False}))
            while True:
                m = json.loads(ws.recv(5))
                if m["type"] == "record" and not m["recording"]:
                    break
            assert m["files"] and m["files"][0].endswith(".parquet") and m["frames"] > 0
            df = pq.read_table(m["files"][0]).to_pandas()
            assert ((df.node == 2) & (df.signal == "S1") & (df.value == 1.0)).any()
        end = time.monotonic() + 5  # the server sees the close (an update on its way may still count)
        while server.clients and time.monotonic() < end:
            time.sleep(0.01)
        assert server.clients == 0
        n = server.updates
        time.sleep(0.3)
        assert server.updates == n  # the page gone: no more updates
    finally:
        server.stop()


def test_cli_refuses_a_node_outside_the_layout(capsys):
    assert main(["monitor", "--interface", "virtual", "--can", "test-monitor-cli", "--node", "99",
                 "--duration", "0"]) == 2
    assert "99" in capsys.readouterr().err


def test_cost_of_800_hz_telemetry_from_two_drives():
    """The monitor's CPU per second of two drives streaming every step at 800 Hz (printed; it must keep up)."""
    db = load_db()
    mon = Monitor(can.Bus(interface="virtual", channel=f"test-monitor-{next(_channels)}"))
    names = ("TelemS", "TelemPhatA", "TelemPhatB", "TelemKappa2", "TelemStatus", "Torque")
    frames = {}
    for node in (1, 2):
        for name in names:
            m = db.get_message_by_name(name)
            frames[(node, name)] = (layout.frame_id(name, node, db),
                                    m.encode({s.name: 0 for s in m.signals}, strict=False))
    steps = 1600  # 2 s at 800 Hz
    c0 = time.process_time()
    seq = 0
    for k in range(steps):
        for node in (1, 2):
            for name in names:
                fid, data = frames[(node, name)]
                assert mon.file(fid, data, k / 800.0)
        if k % 32 == 0:  # the page's update every 40 ms, three signals plotted
            seq, series = mon.samples_since(seq, ["S1", "S2", "Tau1"])
    cpu = time.process_time() - c0
    mon.bus.shutdown()
    assert mon.frames == steps * 12 and len(mon.status()) == 2
    print(f"\n{mon.frames} frames (2 drives, 800 Hz, 6 frames a step) decoded and served in {cpu:.2f} s of CPU "
          f"for 2 s of bus: {50 * cpu:.0f} % of one core")
    assert cpu < 2.0  # less than one core: it keeps up with the bus
