"""LSS (CiA 305) with the `canopen` package's own LssMaster: three drives that start without a
node-ID (LSS-only: no boot-up, nothing but LSS) on one bus get node-IDs 1..3 by fastscan,
each then boots up on its new node-ID and answers SDO; the IDs and a bit rate configured by
LSS are stored by LSS store configuration and in force after a restart that gives no node-ID;
a fourth drive joining the configured bus gets its node-ID the same way. Switch state
selective, inquire identity and node-ID, a bit rate the drive does not take, and a request out
of state (no answer, as CiA 305 says).

The master takes every answer to a request before it sends the next (SettlingQueue): canopen's
fast_scan reads the first and waits 10 ms, and a late answer of another drive would then be read
as the answer to the next bit check (three Linux drives in the TCG guest answer over up to 59 ms).

The drives are the suite's target kind (HAAC_CONFORMANCE_TARGET, see conftest.py): three
in-process drives (SilNode) on one python-can virtual bus, or three Linux drive processes
(``--node-id lss --serial N``) on vcan (run through hil/run-with-vcan)."""

from __future__ import annotations

import os
import queue
import time
import uuid
from pathlib import Path

import can
import canopen
import pytest
from canopen import lss as cl

pytestmark = pytest.mark.area("LSS")

HERE = Path(__file__).resolve().parent
IN_VM = os.environ.get("HAAC_VCAN") == "vm"  # as conftest.py

SERIALS = (0x00A1B2C3, 0x00000042, 0x1234ABCD)  # fastscan finds the lowest LSS address first
NEWCOMER = 0x00000007
LSS_ONLY = 255
# fastscan's timeout: a bit check that no drive answers waits it out, about half of them
RESPONSE_TIMEOUT_S = 0.3 if IN_VM else 0.2  # a late answer reads as none: fastscan then goes wrong, so slack for a loaded host
ANSWER_TIMEOUT_S = 2.0  # every other request's: each has an answer, or none is the expected outcome of a test
# how long the master takes the other drives' answers to one request before it sends the next
# (canopen's fast_scan returns at the first answer and waits 10 ms): longer than the spread of the
# answers, 54 ms measured between three Linux drives in the TCG guest, 9 ms in-process on a loaded host
SETTLE_S = float(os.environ.get("HAAC_LSS_SETTLE_S", "0.12" if IN_VM else "0.03"))


class SettlingQueue(queue.Queue):
    """LssMaster's answer queue that, once a request's first answer is taken, also takes the
    other nodes' answers to that request for settle_s (and drops them), so that a late one is
    not read as the answer to the next request."""

    def __init__(self, settle_s: float) -> None:
        super().__init__()
        self.settle_s = settle_s

    def get(self, block=True, timeout=None):
        first = super().get(block, timeout)
        end = time.monotonic() + self.settle_s
        while (left := end - time.monotonic()) > 0:
            try:
                super().get(True, left)
            except queue.Empty:
                break
        return first


def suite_conftest(config: pytest.Config):
    """The suite's conftest.py module (its target kind, interface, EDS and frame recorder), as
    pytest loaded it (another conftest.py of the session may hold the name ``conftest``)."""
    for plugin in config.pluginmanager.get_plugins():
        f = getattr(plugin, "__file__", None)
        if f and Path(f).resolve() == HERE / "conftest.py":
            return plugin
    raise RuntimeError("tests/conformance/conftest.py is not loaded")


class Bus:
    """A master's `canopen.Network` and the drives on one bus, started and restarted as the
    target kind says; `recorder` holds every frame the master receives."""

    def __init__(self, tmp_path: Path, conf) -> None:
        self.target, self.iface, self.eds = conf.TARGET, conf.IFACE, conf.EDS
        self.tmp_path = tmp_path
        self.recorder = conf.FrameRecorder()
        self.drives: dict[int, object] = {}
        self.channel = f"lss-{uuid.uuid4().hex}"
        self.net = canopen.Network()
        self.net.listeners.append(self.recorder)
        if self.target == "sil":
            self.net.connect(interface="virtual", channel=self.channel)
        elif self.target == "vcan":
            conf.stop_live_targets()  # the suite's own drive off the one bus
            if not Path(f"/sys/class/net/{self.iface}").exists():
                pytest.skip(f"no CAN interface {self.iface}: run through hil/run-with-vcan (make hil)")
            self.net.connect(interface="socketcan", channel=self.iface)
        else:
            raise pytest.UsageError(f"HAAC_CONFORMANCE_TARGET: expected sil or vcan, got {self.target!r}")
        if SETTLE_S > 0:
            self.net.lss.responses = SettlingQueue(SETTLE_S)  # stays: canopen replaces it only when not empty
        # an answer's time is the drive's (a store writes its file) and the host's: canopen's 0.5 s ran
        # out once under make test's load (store configuration); the suite measures, it does not race
        self.net.lss.RESPONSE_TIMEOUT = ANSWER_TIMEOUT_S
        self.sent: list[tuple[float, int]] = []
        send = self.net.send_message

        def recorded(can_id, data, remote=False):
            self.sent.append((time.time(), can_id))
            return send(can_id, data, remote)

        self.net.send_message = recorded

    def fast_scan(self) -> tuple[bool, list[int] | None]:
        """canopen's fast_scan with RESPONSE_TIMEOUT_S: a bit check that no drive answers waits it out."""
        lss = self.net.lss
        lss.RESPONSE_TIMEOUT = RESPONSE_TIMEOUT_S
        try:
            return lss.fast_scan()
        finally:
            lss.RESPONSE_TIMEOUT = ANSWER_TIMEOUT_S

    def lss_timing(self) -> dict[str, float | int]:
        """Of the LSS requests (0x7E5) sent and the answers (0x7E4) received: how many answers
        came, the largest spread of the answers between one request and the next, and how many
        requests had an answer in the 10 ms before the next request (canopen's fastscan waits 10 ms)."""
        reqs = [t for t, i in self.sent if i == 0x7E5]
        answers = [m.timestamp for m in self.recorder.frames if m.arbitration_id == 0x7E4]
        spread, late = 0.0, 0
        for a, b in zip(reqs, reqs[1:] + [float("inf")]):
            mine = [t - a for t in answers if a <= t < b]
            if mine:
                spread = max(spread, mine[-1] - mine[0])
                late += 1 if b - (a + mine[-1]) < 0.010 and b != float("inf") else 0
        first = [min((t - a for t in answers if a <= t < b), default=0.0)
                 for a, b in zip(reqs, reqs[1:] + [float("inf")])]
        return {"lss_requests": len(reqs), "lss_answers": len(answers),
                "lss_answer_spread_ms": round(spread * 1e3, 2),
                "lss_first_answer_max_ms": round(max(first, default=0.0) * 1e3, 2), "lss_late_answers": late}

    def start(self, serial: int, lss_only: bool) -> None:
        """A drive with this serial number and its own store file: LSS-only, or on its stored node-ID."""
        store = self.tmp_path / f"drive-{serial:08x}.store"
        if self.target == "sil":
            from haac.drive.silbus import SilNode

            d = SilNode(can.Bus(interface="virtual", channel=self.channel), protocol="canopen",
                        node_id=LSS_ONLY if lss_only else 0, store=store, serial=serial)
            d.start()
        else:
            from haac.hil.firmware import FirmwareProcess

            d = FirmwareProcess(self.iface, protocol="canopen", node_id="lss" if lss_only else None, store=store,
                                extra=("--serial", str(serial)),
                                log_path=self.tmp_path / f"drive-{serial:08x}-{time.monotonic_ns()}.log")
            self._wait_banner(d, "(none: LSS only)" if lss_only else "haac-drive: protocol canopen")
        self.drives[serial] = d

    @staticmethod
    def _wait_banner(fw, text: str, timeout_s: float = 30.0) -> None:
        """Wait for the drive process's banner (an LSS-only node sends nothing that says it is up)."""
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if text in Path(fw.log_path).read_text(errors="replace"):
                return
            assert fw.alive(), Path(fw.log_path).read_text(errors="replace")
            time.sleep(0.05)
        raise AssertionError(f"{text!r} not in {fw.log_path}")

    def stop(self, serial: int) -> None:
        d = self.drives.pop(serial)
        if self.target == "sil":
            d.close()
        else:
            assert d.stop() in (0, None)

    def bootups(self, mark: int) -> set[int]:
        """Node-IDs whose boot-up (0x700 + ID, 0x00) came from mark on."""
        return {m.arbitration_id - 0x700 for m in self.recorder.since(mark)
                if 0x701 <= m.arbitration_id <= 0x77F and bytes(m.data) == b"\0"}

    def wait_bootups(self, nodes: set[int], mark: int, timeout_s: float = 20.0 if IN_VM else 5.0) -> None:
        end = time.monotonic() + timeout_s
        while not nodes <= self.bootups(mark) and time.monotonic() < end:
            time.sleep(0.01)
        assert nodes <= self.bootups(mark), f"boot-ups from {sorted(self.bootups(mark))}, expected {sorted(nodes)}"

    def node(self, node_id: int) -> canopen.RemoteNode:
        if node_id in self.net:
            del self.net[node_id]
        return self.net.add_node(canopen.RemoteNode(node_id, str(self.eds)))

    def close(self) -> None:
        for serial in list(self.drives):
            self.stop(serial)
        self.net.disconnect()


@pytest.fixture
def bus(tmp_path, request):
    b = Bus(tmp_path, suite_conftest(request.config))
    try:
        yield b
    finally:
        b.close()


def configure_by_fastscan(bus: Bus, node_id: int) -> list[int]:
    """Fastscan for an unconfigured drive, give it node_id, store, back to waiting: it boots up
    on node_id; returns its LSS address."""
    mark = bus.recorder.mark()
    ok, address = bus.fast_scan()
    assert ok, f"fastscan found no unconfigured drive for node-ID {node_id}"
    bus.net.lss.configure_node_id(node_id)
    bus.net.lss.store_configuration()
    bus.net.lss.send_switch_state_global(bus.net.lss.WAITING_STATE)
    bus.wait_bootups({node_id}, mark)
    return address


@pytest.mark.guest
def test_three_unconfigured_drives_get_node_ids_by_fastscan(bus, case):
    """Three LSS-only drives on one bus send no boot-up; fastscan finds them lowest serial
    first, each boots up on the node-ID configured (1, 2, 3) and answers SDO with its serial;
    none is left unconfigured. Restarted without a node-ID, each is on its stored node-ID; a
    fourth LSS-only drive then joins the configured bus and gets node-ID 4."""
    mark = bus.recorder.mark()
    for s in SERIALS:
        bus.start(s, lss_only=True)
    time.sleep(1.0 if IN_VM else 0.3)
    assert bus.bootups(mark) == set(), "an LSS-only drive sent a boot-up"
    assert bus.recorder.since(mark) == [], "an LSS-only drive sent something"
    t0 = time.monotonic()
    try:
        found = [configure_by_fastscan(bus, k) for k in (1, 2, 3)]
    finally:
        case.figures(**bus.lss_timing())
    scan_s = (time.monotonic() - t0) / 3
    ok, _ = bus.fast_scan()
    assert not ok, "a drive is still unconfigured"
    case.figures(fastscan_s=round(scan_s, 2), lss_timeout_s=RESPONSE_TIMEOUT_S)
    case.detail("LSS addresses " + ", ".join(f"0x{a[3]:08X} -> {k + 1}" for k, a in enumerate(found)))
    assert [a[3] for a in found] == sorted(SERIALS)
    from haac.proto import od as odmod

    dev = odmod.load().device
    assert all(a[:3] == [dev["vendor_number"], dev["product_number"], dev["revision_number"]] for a in found)
    for k, a in enumerate(found):
        node = bus.node(k + 1)
        assert node.sdo[0x1018][4].raw == a[3]
        assert node.sdo[0x2000].raw == k + 1

    serial_of = {k + 1: a[3] for k, a in enumerate(found)}
    for s in SERIALS:
        bus.stop(s)
    mark = bus.recorder.mark()
    for s in SERIALS:
        bus.start(s, lss_only=False)
    bus.wait_bootups({1, 2, 3}, mark)
    for node_id, s in serial_of.items():
        assert bus.node(node_id).sdo[0x1018][4].raw == s

    bus.start(NEWCOMER, lss_only=True)
    time.sleep(0.3)
    assert configure_by_fastscan(bus, 4)[3] == NEWCOMER
    assert bus.node(4).sdo[0x1018][4].raw == NEWCOMER


def test_selective_inquire_and_bit_rate_at_next_reset(bus, case):
    """A configured drive selected by its LSS address (switch state selective) answers inquire
    vendor, product, revision, serial and node-ID; configure bit timing 500 kbit/s is taken,
    800 kbit/s (not one of the EDS's rates) is refused with error 1; after store configuration
    0x2005 says 500 and, after a restart, the drive is on 500 kbit/s with the same node-ID
    while the other drive stays on 1000."""
    for s in SERIALS[:2]:
        bus.start(s, lss_only=True)
    time.sleep(0.3)
    found = [configure_by_fastscan(bus, k) for k in (1, 2)]
    a = found[1]
    lss = bus.net.lss
    assert lss.send_switch_state_selective(*a)
    assert lss.inquire_node_id() == 2
    got = [lss.inquire_lss_address(cs) for cs in (cl.CS_INQUIRE_VENDOR_ID, cl.CS_INQUIRE_PRODUCT_CODE,
                                                  cl.CS_INQUIRE_REVISION_NUMBER, cl.CS_INQUIRE_SERIAL_NUMBER)]
    assert got == list(a)
    lss.configure_bit_timing(2)  # 500 kbit/s
    with pytest.raises(cl.LssError, match="LSS Error: 1"):
        lss.configure_bit_timing(1)  # 800 kbit/s
    lss.store_configuration()
    lss.send_switch_state_global(lss.WAITING_STATE)
    assert bus.node(2).sdo[0x2005].raw == 500
    for s in list(bus.drives):
        bus.stop(s)
    mark = bus.recorder.mark()
    for s in SERIALS[:2]:
        bus.start(s, lss_only=False)
    bus.wait_bootups({1, 2}, mark)
    assert bus.node(2).sdo[0x1018][4].raw == a[3]
    assert bus.node(2).sdo[0x2005].raw == 500
    assert bus.node(1).sdo[0x2005].raw == 1000
    if bus.target == "vcan":
        log = Path(bus.drives[a[3]].log_path).read_text()
        case.detail(log.splitlines()[-1] if log else "")
        assert "node-ID 2, bit rate 500 kbit/s" in log


def test_requests_out_of_state_get_no_answer(bus):
    """In the waiting state configure node-ID and inquire get no answer (CiA 305); a drive
    selected with an address that is not its own stays waiting (no answer); the node-ID is
    unchanged."""
    bus.start(SERIALS[0], lss_only=False)
    time.sleep(0.3)
    lss = bus.net.lss
    lss.send_switch_state_global(lss.WAITING_STATE)
    with pytest.raises(cl.LssError, match="No LSS response"):
        lss.configure_node_id(9)
    with pytest.raises(cl.LssError, match="No LSS response"):
        lss.inquire_node_id()
    from haac.proto import od as odmod

    dev = odmod.load().device
    with pytest.raises(cl.LssError, match="No LSS response"):
        lss.send_switch_state_selective(dev["vendor_number"], dev["product_number"], dev["revision_number"],
                                        SERIALS[0] + 1)
    lss.send_switch_state_global(lss.CONFIGURATION_STATE)
    assert lss.inquire_node_id() == 1
    lss.send_switch_state_global(lss.WAITING_STATE)
    assert bus.node(1).sdo[0x1018][4].raw == SERIALS[0]
