"""The CANopen conformance suite's targets and its results file.

The master is the `canopen` package's own API (SdoClient, PdoMap, NmtMaster, the SYNC
producer, the EMCY consumer, BaseNode402) on a python-can bus; the drive is one of two
targets, chosen by HAAC_CONFORMANCE_TARGET:

    sil    (the default) the in-process drive (libhaac_sil.so, haac.drive.silbus.SilNode)
           on python-can's virtual bus, on the wall clock: the host tests
    vcan   the Linux drive (build/host-gcc/haac-drive --protocol canopen) over SocketCAN;
           run through hil/run-with-vcan (make hil)

Both boot the drive as a master meets it: node NODE_ID, CANopen, a store file of its own
(empty at the start of each test), sensor sync, the paper preset of HAAC on the 2-link arm.

Fixtures for every test file of the suite:
    target         a freshly booted drive (boot-up seen, pre-operational) and a master
                   `canopen.Network` on its bus (`target.network`), a `canopen.BaseNode402`
                   for it with the drive's EDS (`target.node`), a recorder of every frame
                   the master's bus receives (`target.frames`), `target.power_cycle()`
    shared_target  the same, one per test module (for read-only sweeps)
    case           what the test reports beyond pass/fail: ``case.detail(text)``,
                   ``case.figures(name=value, ...)`` (timing, counts)
Every test module sets ``pytestmark = pytest.mark.area("SDO")`` (the area of CiA's
conformance test it belongs to).

On vcan there is one bus: a drive with NODE_ID is started only after any other one is
stopped (a `target` stops the module's shared drive, the next `shared_target` boots it again).
In the QEMU guest (HAAC_VCAN=vm, `make hil`) a drive boots in 5-15 s under TCG, so only the
cases marked ``pytest.mark.guest`` run there (one or a few per area, those that use
shared_target, the timing and LSS); the others are skipped with that reason, unless
HAAC_CONFORMANCE_FULL=1 (`make conformance CONF_TARGETS=vcan`). At the end the session writes every case as
{"area", "name", "doc", "target", "pass", "detail", "figures"} into
$HAAC_CONFORMANCE_OUT (default build/conformance/results-<target>.json); `make conformance`
merges the targets' files into build/conformance/results.json.
"""

from __future__ import annotations

import json
import os
import threading
import time
import uuid
from pathlib import Path

import can
import canopen
import pytest

REPO = Path(__file__).resolve().parents[2]
EDS = REPO / "firmware" / "proto" / "haac_drive.eds"
NODE_ID = 5
TARGET = os.environ.get("HAAC_CONFORMANCE_TARGET", "sil")
IFACE = os.environ.get("HAAC_CAN_IFACE", "vcan0")
IN_VM = os.environ.get("HAAC_VCAN") == "vm"
FULL = os.environ.get("HAAC_CONFORMANCE_FULL") == "1"
OUT = Path(os.environ.get("HAAC_CONFORMANCE_OUT", REPO / "build" / "conformance" / f"results-{TARGET}.json"))
BOOT_TIMEOUT_S = 20.0 if IN_VM else 5.0
# the master's SDO timeout: canopen's 0.3 s is a bus figure; a drive stepped on a loaded host's wall
# clock (or in the guest) sometimes answers later, which is no conformance finding (test_sdo.py
# reports the response times)
SDO_TIMEOUT_S = 1.0


class FrameRecorder(can.Listener):
    """Every frame the master's bus receives, in order, with a condition to wait on."""

    def __init__(self) -> None:
        self.frames: list[can.Message] = []
        self.cond = threading.Condition()

    def on_message_received(self, msg: can.Message) -> None:
        with self.cond:
            self.frames.append(msg)
            self.cond.notify_all()

    def mark(self) -> int:
        """The index of the next frame (for `since`)."""
        with self.cond:
            return len(self.frames)

    def since(self, mark: int, can_id: int | None = None) -> list[can.Message]:
        """The frames from index mark on (of one identifier)."""
        with self.cond:
            return [m for m in self.frames[mark:] if can_id is None or m.arbitration_id == can_id]

    def wait(self, match, timeout_s: float, mark: int = 0) -> can.Message | None:
        """The first frame from mark on for which match(msg) holds, waiting up to timeout_s."""
        end = time.monotonic() + timeout_s
        i = mark
        with self.cond:
            while True:
                while i < len(self.frames):
                    if match(self.frames[i]):
                        return self.frames[i]
                    i += 1
                left = end - time.monotonic()
                if left <= 0:
                    return None
                self.cond.wait(left)


class Target:
    """One drive and its master; see the module docstring."""

    kind = "?"

    def __init__(self, tmp_path: Path) -> None:
        self.tmp_path = tmp_path
        self.node_id = NODE_ID
        self.store = tmp_path / "drive.store"
        self.recorder = FrameRecorder()
        self.network: canopen.Network = canopen.Network()
        self.node: canopen.BaseNode402 = None  # type: ignore[assignment]
        self.closed = False

    @property
    def frames(self) -> FrameRecorder:
        """The recorder of every frame the master receives."""
        return self.recorder

    def _connect(self, bus: can.BusABC | None = None, **kwargs) -> None:
        self.network = canopen.Network(bus)
        self.network.listeners.append(self.recorder)
        self.network.connect(**kwargs)
        self.new_node()

    def new_node(self) -> canopen.BaseNode402:
        """A fresh BaseNode402 for the drive (its caches empty), replacing the last one."""
        if self.node is not None and self.node.id in self.network:
            del self.network[self.node.id]
        self.node = canopen.BaseNode402(self.node_id, str(EDS))
        self.node.sdo.RESPONSE_TIMEOUT = SDO_TIMEOUT_S
        self.network.add_node(self.node)
        return self.node

    def wait_bootup(self, mark: int) -> None:
        """The boot-up message (0x700 + node-ID, 0x00) from mark on, else an error."""
        got = self.recorder.wait(lambda m: m.arbitration_id == 0x700 + self.node_id and bytes(m.data) == b"\0",
                                 BOOT_TIMEOUT_S, mark)
        if got is None:
            raise AssertionError(f"no boot-up from node {self.node_id} within {BOOT_TIMEOUT_S} s")

    def start(self) -> None:
        raise NotImplementedError

    def power_cycle(self) -> None:
        """Power off and on: the drive boots from its store; returns after its boot-up."""
        raise NotImplementedError

    def close(self) -> None:
        """Stop the drive and the master (once)."""
        if self.closed:
            return
        self.closed = True
        if self in _LIVE:
            _LIVE.remove(self)
        self._close()

    def _close(self) -> None:
        raise NotImplementedError


_LIVE: list[Target] = []  # the targets whose drive runs


def stop_live_targets() -> None:
    """Stop every running target's drive (vcan: before another drive joins the one bus)."""
    for t in list(_LIVE):
        t.close()


class SilTarget(Target):
    """The in-process drive on python-can's virtual bus."""

    kind = "sil"

    def start(self) -> None:
        from haac.drive.silbus import SilNode

        channel = f"conformance-{uuid.uuid4().hex}"
        self.drive = SilNode(can.Bus(interface="virtual", channel=channel), protocol="canopen",
                             node_id=self.node_id, store=self.store)
        self._connect(can.Bus(interface="virtual", channel=channel))
        mark = self.recorder.mark()
        self.drive.start()
        self.wait_bootup(mark)

    def power_cycle(self) -> None:
        mark = self.recorder.mark()
        self.drive.power_cycle(off_s=0.05)
        self.wait_bootup(mark)

    def _close(self) -> None:
        self.network.disconnect()
        self.drive.close()


class VcanTarget(Target):
    """The Linux drive process over SocketCAN."""

    kind = "vcan"

    def _process(self):
        from haac.hil.firmware import FirmwareProcess

        self.boots = getattr(self, "boots", 0) + 1
        return FirmwareProcess(IFACE, protocol="canopen", node_id=self.node_id, store=self.store, sync="sensor",
                               comm_timeout=10, log_path=self.tmp_path / f"drive-{self.boots}.log")

    def start(self) -> None:
        self._connect(interface="socketcan", channel=IFACE)
        mark = self.recorder.mark()
        self.fw = self._process()
        self.wait_bootup(mark)

    def power_cycle(self) -> None:
        self.fw.kill()
        mark = self.recorder.mark()
        self.fw = self._process()
        self.wait_bootup(mark)

    def _close(self) -> None:
        self.network.disconnect()
        status = self.fw.stop()
        assert status in (0, None), f"the drive process exited with status {status}"


def _make_target(tmp_path: Path) -> Target:
    if TARGET == "sil":
        t: Target = SilTarget(tmp_path)
    elif TARGET == "vcan":
        if not Path(f"/sys/class/net/{IFACE}").exists():
            pytest.skip(f"no CAN interface {IFACE}: run through hil/run-with-vcan (make hil)")
        stop_live_targets()  # one drive with NODE_ID on the one bus
        t = VcanTarget(tmp_path)
    else:
        raise pytest.UsageError(f"HAAC_CONFORMANCE_TARGET: expected sil or vcan, got {TARGET!r}")
    _LIVE.append(t)
    t.start()
    return t


@pytest.fixture
def target(tmp_path):
    t = _make_target(tmp_path)
    try:
        yield t
    finally:
        t.close()


class _Shared:
    """The module's shared drive: booted at first use, again after a `target` stopped it."""

    def __init__(self, directory: Path) -> None:
        self.directory = directory
        self.target: Target | None = None


@pytest.fixture(scope="module")
def _shared_slot(tmp_path_factory):
    slot = _Shared(tmp_path_factory.mktemp("shared"))
    try:
        yield slot
    finally:
        if slot.target is not None:
            slot.target.close()


@pytest.fixture
def shared_target(_shared_slot):
    if _shared_slot.target is None or _shared_slot.target.closed:
        _shared_slot.target = _make_target(_shared_slot.directory)
    return _shared_slot.target


# ---- the results file ----

class Case:
    """What a test reports beyond pass/fail."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.values: dict[str, float | int | str] = {}

    def detail(self, text: str) -> None:
        """A line of the case's detail."""
        self.lines.append(text)

    def figures(self, **values) -> None:
        """Measured numbers (timing, counts) under their names."""
        self.values.update(values)


_CASES: dict[str, dict] = {}


def pytest_configure(config):
    config.addinivalue_line("markers", "area(name): the conformance area of the test (EDS/OD, SDO, PDO, ...)")
    config.addinivalue_line("markers", "guest: the conformance case also runs in the QEMU guest (make hil)")


HERE = Path(__file__).resolve().parent


def pytest_collection_modifyitems(config, items):
    if not (TARGET == "vcan" and IN_VM and not FULL):
        return
    skip = pytest.mark.skip(reason="not in the QEMU guest: a drive boots in 5-15 s under TCG, the guest runs the "
                                   "cases marked guest (the full suite: make conformance CONF_TARGETS=vcan)")
    for item in items:
        if HERE in Path(str(item.fspath)).resolve().parents and item.get_closest_marker("guest") is None:
            item.add_marker(skip)


@pytest.fixture
def case(request):
    c = Case()
    request.node.conformance_case = c
    return c


def _entry(item) -> dict:
    area = item.get_closest_marker("area")
    doc = (item.function.__doc__ or "").strip().split("\n\n")[0]
    return _CASES.setdefault(item.nodeid, {
        "area": area.args[0] if area else "other", "name": item.name, "doc": " ".join(doc.split()),
        "target": TARGET, "pass": None, "detail": "", "figures": {}})


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    rep = outcome.get_result()
    e = _entry(item)
    c = getattr(item, "conformance_case", None)
    if c is not None:
        e["figures"] = dict(c.values)
    if rep.when == "call" or (rep.when == "setup" and not rep.passed):
        if rep.skipped:
            e["pass"] = None
            e["detail"] = "skipped: " + (rep.longrepr[2] if isinstance(rep.longrepr, tuple) else str(rep.longrepr))
        else:
            e["pass"] = bool(rep.passed)
            lines = list(c.lines) if c is not None else []
            if rep.failed:
                lines.append(rep.longrepr.reprcrash.message if hasattr(rep.longrepr, "reprcrash")
                             else str(rep.longrepr).splitlines()[-1])
            e["detail"] = "; ".join(lines)
    elif rep.when == "teardown" and rep.failed and e["pass"]:
        e["pass"] = False
        e["detail"] = (e["detail"] + "; " if e["detail"] else "") + "teardown: " + str(rep.longrepr).splitlines()[-1]
    rep.user_properties = [*rep.user_properties, ("conformance_case", dict(e))]  # to the xdist controller


_RESULTS: dict[str, dict] = {}


def pytest_runtest_logreport(report):
    for key, value in report.user_properties:
        if key == "conformance_case":
            _RESULTS[report.nodeid] = value


def pytest_sessionfinish(session, exitstatus):
    if not _RESULTS or hasattr(session.config, "workerinput"):  # an xdist worker: the controller writes
        return
    OUT.parent.mkdir(parents=True, exist_ok=True)
    by_file = sorted(_RESULTS.items(), key=lambda kv: kv[0].split("::")[0])  # a file's cases in order (loadfile)
    OUT.write_text(json.dumps({"target": TARGET, "cases": [c for _, c in by_file]}, indent=1) + "\n")
