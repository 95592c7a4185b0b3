"""haac monitor in a real browser: Debian's chromium, headless, driven over its DevTools protocol.

The page is served on 127.0.0.1 from a Monitor on python-can's virtual bus with the in-process
drive (node 1, IDLE: it answers parameters) and a second drive's frames made here (node 2).
The page must load, plot what is sent on the bus, show a parameter write's Ack and a refused
write's reason, and talk to nothing but 127.0.0.1 (every request the browser makes is listed
through the protocol's Network events). A screenshot is written (its path is printed).
chromium is told to resolve no name but 127.0.0.1, so nothing leaves the machine either way.
"""

import base64
import itertools
import json
import os
import shutil
import subprocess
import time
import urllib.request

import can
import pytest

from haac.drive.silbus import SilNode
from haac.monitor import Monitor, MonitorServer
from haac.proto import layout
from haac.proto.codec import load_db

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--hide-scrollbars",
         "--disable-extensions", "--disable-default-apps", "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1",
         "--window-size=1280,1400", "--disable-renderer-backgrounding", "--disable-background-timer-throttling",
         "--disable-backgrounding-occluded-windows"]


class Page:
    """One page of a headless chromium, over the DevTools protocol (websockets' client)."""

    def __init__(self, tmp_path):
        if CHROMIUM is None:
            pytest.fail("chromium is not installed (mk/debian-packages.txt; run make deps)")
        from websockets.sync.client import connect

        profile = tmp_path / "profile"
        self.proc = subprocess.Popen([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", "--remote-debugging-port=0",
                                      "--remote-debugging-address=127.0.0.1", "about:blank"],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = profile / "DevToolsActivePort"
        end = time.monotonic() + 60
        while not (port_file.exists() and port_file.read_text().count("\n") >= 1) and time.monotonic() < end:
            time.sleep(0.1)
        port = int(port_file.read_text().split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as r:
            target = next(t for t in json.load(r) if t["type"] == "page")
        self._conn = connect(target["webSocketDebuggerUrl"], max_size=None, open_timeout=20)
        self.ws = self._conn.__enter__()
        self.ids = itertools.count(1)
        self.events = []

    def call(self, method, **params):
        i = next(self.ids)
        self.ws.send(json.dumps({"id": i, "method": method, "params": params}))
        while True:
            m = json.loads(self.ws.recv(30))
            if m.get("id") == i:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def js(self, expr):
        r = self.call("Runtime.evaluate", expression=expr, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expr}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def state(self):
        return self.js("window.haacMonitor ? window.haacMonitor.state() : null")

    def until(self, cond, timeout_s=15.0):
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            st = self.state()
            if st is not None and cond(st):
                return st
            time.sleep(0.05)
        raise AssertionError(f"the page did not get there within {timeout_s} s: {json.dumps(self.state())[:2000]}")

    def screenshot(self, path):
        data = self.call("Page.captureScreenshot", format="png", captureBeyondViewport=True)["data"]
        path.write_bytes(base64.b64decode(data))
        return path

    def urls(self):
        out = []
        for e in self.events:
            p = e.get("params", {})
            if e.get("method") == "Network.requestWillBeSent":
                out.append(p["request"]["url"])
            elif e.get("method") == "Network.webSocketCreated":
                out.append(p["url"])
        return out

    def cpu_s(self):
        """CPU time (user + system, s) of the browser and every process under it, from /proc."""
        parent, ticks = {}, {}
        for d in os.listdir("/proc"):
            if d.isdigit():
                try:
                    with open(f"/proc/{d}/stat") as f:
                        fields = f.read().rsplit(")", 1)[1].split()
                except OSError:
                    continue
                parent[int(d)], ticks[int(d)] = int(fields[1]), int(fields[11]) + int(fields[12])
        mine, todo = set(), [self.proc.pid]
        while todo:
            pid = todo.pop()
            mine.add(pid)
            todo += [c for c, pp in parent.items() if pp == pid and c not in mine]
        return sum(ticks.get(pid, 0) for pid in mine) / os.sysconf("SC_CLK_TCK")

    def close(self):
        try:
            self.ws.close()
        finally:
            self.proc.terminate()
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.proc.kill()


class FakeDrive:
    def __init__(self, bus, node):
        self.bus, self.node, self.db = bus, node, load_db()

    def send(self, name, **signals):
        m = self.db.get_message_by_name(name)
        self.bus.send(can.Message(arbitration_id=layout.frame_id(name, self.node, self.db), data=m.encode(signals),
                                  is_extended_id=False))

    def run(self, s1, seconds, rate_hz=200.0):
        """TelemS frames at `rate_hz` for `seconds` (S1 = s1, S2 = -s1), and a Run heartbeat."""
        self.send("Heartbeat", State=2, FaultCode=0, Controller=0, Numeric=0, Sync=1, UptimeMs=1000)
        n = int(seconds * rate_hz)
        t0 = time.monotonic()
        for i in range(n):
            self.send("TelemS", S1=s1, S2=-s1)
            self.send("Torque", Tau1=0.1 * s1, Tau2=0.0, Seq=i & 0xFF, State=2, Sat1=0, Sat2=0, CtrlFault=0)
            delay = t0 + (i + 1) / rate_hz - time.monotonic()
            if delay > 0:
                time.sleep(delay)


@pytest.fixture
def live(tmp_path):
    channel = f"test-monitor-browser-{os.getpid()}"
    node = SilNode(can.Bus(interface="virtual", channel=channel), protocol="dbc", node_id=1).start()
    mbus, fbus = can.Bus(interface="virtual", channel=channel), can.Bus(interface="virtual", channel=channel)
    monitor = Monitor(mbus).start()
    server = MonitorServer(monitor, port=0, out=tmp_path / "rec")
    server.start()
    page = Page(tmp_path)
    page.call("Network.enable")
    page.call("Page.enable")
    yield page, server, monitor, FakeDrive(fbus, 2)
    page.close()
    server.stop()
    monitor.close()
    node.close()
    mbus.shutdown()
    fbus.shutdown()


def test_live_view_in_chromium(live, tmp_path):
    page, server, monitor, fake = live
    t0 = time.monotonic()
    page.call("Page.navigate", url=server.url)
    st = page.until(lambda s: s["connected"] and "1" in s["nodes"])
    print(f"\npage connected with drive 1 shown after {time.monotonic() - t0:.2f} s")
    assert st["nodes"]["1"]["state"] == "Idle"
    page.js("window.haacMonitor.choose(['S1', 'Tau1'])")

    # the plots move with the frames sent on the bus
    fake.run(1.5, 0.5)
    st = page.until(lambda s: any(x["name"] == "node 2" and x["v_last"] == 1.5 for x in s["plots"]["S1"]["series"]))
    s1 = next(x for x in st["plots"]["S1"]["series"] if x["name"] == "node 2")
    t_first, frames_first = s1["t_last"], st["plots"]["S1"]["frames"]
    image_first = page.js("document.getElementById('plot-S1').toDataURL()")
    fake.run(-2.5, 0.5)
    st = page.until(lambda s: any(x["name"] == "node 2" and x["v_last"] == -2.5 for x in s["plots"]["S1"]["series"]))
    s1 = next(x for x in st["plots"]["S1"]["series"] if x["name"] == "node 2")
    assert s1["t_last"] > t_first + 0.3 and s1["points"] >= 150
    assert st["plots"]["S1"]["frames"] > frames_first
    assert page.js("document.getElementById('plot-S1').toDataURL()") != image_first
    tau = next(x for x in st["plots"]["Tau1"]["series"] if x["name"] == "node 2")
    assert tau["v_last"] == pytest.approx(-0.25, abs=0.004)
    assert st["nodes"]["2"]["state"] == "Run"
    assert page.js("document.querySelector('#drive-2 td.state-Run') !== null")

    # refresh rate and frame-to-plot latency, measured in the page (printed, not asserted tight)
    u0, d0, w0, c0 = st["updates"], st["draws"], time.monotonic(), page.cpu_s()
    fake.run(0.5, 2.0)
    st = page.state()
    rate = (st["draws"] - d0) / (time.monotonic() - w0)
    browser_cpu = (page.cpu_s() - c0) / (time.monotonic() - w0)
    lat = sorted(st["latencies"])
    print(f"page refresh {rate:.1f} Hz ({st['updates'] - u0} updates in {time.monotonic() - w0:.2f} s); latency from "
          f"frame receipt to drawn: median {1e3 * lat[len(lat) // 2]:.1f} ms, max {1e3 * lat[-1]:.1f} ms "
          f"({len(lat)} draws); drawing: median {sorted(st['renderMs'])[len(st['renderMs']) // 2]:.1f} ms, "
          f"max {max(st['renderMs']):.1f} ms; the browser's CPU {100 * browser_cpu:.0f} % of one core "
          f"(all its processes; drive 2's TelemS and Torque at 200 Hz, drive 1 idle)")
    assert lat[len(lat) // 2] < 1.0  # a page that draws every message falls behind the stream for seconds
    assert rate >= 5  # 25 Hz sent (>= 20 wanted); a floor only: at load 15 headless frames slow to 8 Hz (docs/monitor.md)

    # a parameter write shows the Ack
    page.js("document.getElementById('p-node').value = '1'; document.getElementById('p-name').value = 'Kf';"
            "document.getElementById('p-index').value = '0'; document.getElementById('p-value').value = '150';"
            "document.getElementById('p-write').click()")
    st = page.until(lambda s: s["lastParam"] is not None)
    assert st["lastParam"]["ok"] and st["lastParam"]["value"] == 150.0
    assert st["paramText"].startswith("Ack Ok: Kf[0] = 150")
    assert page.js("document.getElementById('param-result').className") == "ok"
    # a refused write shows the drive's refusal
    page.js("document.getElementById('p-name').value = 'Lambda'; document.getElementById('p-value').value = '-1';"
            "document.getElementById('p-write').click()")
    st = page.until(lambda s: s["lastParam"]["name"] == "Lambda")
    assert not st["lastParam"]["ok"]
    assert st["paramText"].startswith("Refused: ERange in state Idle")
    assert page.js("document.getElementById('param-result').className") == "refused"
    # a read fills the value in
    page.js("document.getElementById('p-name').value = 'Kf'; document.getElementById('p-read').click()")
    page.until(lambda s: s["lastParam"]["name"] == "Kf" and s["lastParam"]["op"] == "get")
    assert page.js("document.getElementById('p-value').value") == "150"

    # the record button
    page.js("document.getElementById('record').click()")
    page.until(lambda s: s["recording"])
    fake.run(3.0, 0.3)
    page.js("document.getElementById('record').click()")
    st = page.until(lambda s: not s["recording"] and s["files"])
    assert st["files"][0].endswith(".parquet")
    import pyarrow.parquet as pq

    df = pq.read_table(st["files"][0]).to_pandas()
    assert ((df.node == 2) & (df.signal == "S1") & (df.value == 3.0)).sum() >= 50

    fake.run(1.0, 0.3)
    page.until(lambda s: any(x["name"] == "node 2" and x["v_last"] == 1.0 for x in s["plots"]["S1"]["series"]))
    shot = page.screenshot(tmp_path / "monitor.png")
    keep = os.environ.get("HAAC_MONITOR_SCREENSHOT")
    if keep:
        shutil.copy(shot, keep)
    print(f"screenshot {shot}")

    urls = page.urls()
    assert any(u.startswith("ws://127.0.0.1:") for u in urls)
    assert all(u.startswith(("http://127.0.0.1:", "ws://127.0.0.1:", "data:")) for u in urls if u != "about:blank"), urls


def test_haac_monitor_sil_shows_a_running_drive(tmp_path):
    """The command itself (`haac monitor --sil`): the in-process drive in RUN, its own telemetry plotted."""
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "haac", "monitor", "--sil", "--port", "0", "--duration", "120",
                             "--out", str(tmp_path / "rec")], stdout=subprocess.PIPE, text=True)
    page = None
    try:
        line = proc.stdout.readline()
        assert line.startswith("haac monitor: http://127.0.0.1:"), line
        url = line.split()[2]
        page = Page(tmp_path)
        page.call("Network.enable")
        page.call("Page.navigate", url=url)
        page.until(lambda s: s["connected"] and s["nodes"].get("1", {}).get("state") == "Run", timeout_s=30)
        page.js("window.haacMonitor.choose(['S1', 'Tau1', 'Phat1'])")
        st = page.until(lambda s: all(x["points"] > 50 for name in ("S1", "Tau1", "Phat1")
                                      for x in s["plots"][name]["series"]) and s["plots"]["S1"]["series"], timeout_s=60)
        t1 = st["plots"]["S1"]["series"][0]["t_last"]
        st = page.until(lambda s: s["plots"]["S1"]["series"][0]["t_last"] > t1 + 1.0, timeout_s=60)
        node = st["nodes"]["1"]
        assert node["health"]["CanState"] == "ErrorActive" and node["rx_bad"] == 0
        time.sleep(2.0)
        shot = page.screenshot(tmp_path / "monitor-sil.png")
        keep = os.environ.get("HAAC_MONITOR_SCREENSHOT")
        if keep:
            shutil.copy(shot, keep.replace(".png", "-sil.png"))
        lat = sorted(page.state()["latencies"])
        print(f"\nscreenshot {shot}; latency frame receipt to drawn: median {1e3 * lat[len(lat) // 2]:.1f} ms, "
              f"max {1e3 * lat[-1]:.1f} ms")
        assert all(u.startswith(("http://127.0.0.1:", "ws://127.0.0.1:")) for u in page.urls() if u != "about:blank")
    finally:
        if page is not None:
            page.close()
        proc.terminate()
        proc.wait(30)
