"""HIL tests: they need a vcan interface (hil/run-with-vcan provides one, in
a network namespace of our own or in a QEMU guest); without it they skip,
and `make hil` / `make test` always run them through the runner."""

import os
import shutil
import subprocess
import threading
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
IFACE = os.environ.get("HAAC_CAN_IFACE", "vcan0")
IN_VM = os.environ.get("HAAC_VCAN") == "vm"  # set by hil/run-with-vcan


class StallMonitor:
    """A thread of this process that wakes every 0.1 s and keeps its longest lateness, with the test
    that was running: a lateness of seconds is the whole process (or the guest) not running, not a
    slow test. Reported at the session's end (a slow CI guest's log says which it was)."""

    PERIOD_S = 0.1

    def __init__(self):
        self.test = "(no test yet)"
        self.longest_s, self.longest_in = 0.0, ""
        self.over_1s = 0
        self.cpu_start = _cpu_jiffies()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="hil-stall-monitor", daemon=True)
        self._thread.start()

    def _run(self):
        last = time.monotonic()
        while not self._stop.wait(self.PERIOD_S):
            now = time.monotonic()
            late = now - last - self.PERIOD_S
            last = now
            if late > 1.0:
                self.over_1s += 1
            if late > self.longest_s:
                self.longest_s, self.longest_in = late, self.test

    def report(self):
        self._stop.set()
        self._thread.join(1.0)
        cpu = [b - a for a, b in zip(self.cpu_start, _cpu_jiffies())]
        total = max(sum(cpu), 1)
        split = ", ".join(f"{name} {100.0 * v / total:.0f} %" for name, v in
                          zip(("user", "nice", "system", "idle", "iowait", "irq", "softirq", "steal"), cpu))
        return (f"the session's 0.1 s timer thread was at most {self.longest_s:.2f} s late (in {self.longest_in}); "
                f"{self.over_1s} times more than 1 s. CPU since the start: {split}")


def _cpu_jiffies():
    """The machine's CPU time by kind (the first line of /proc/stat), or zeros."""
    try:
        return [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:9]]
    except (OSError, ValueError):
        return [0] * 8


_stalls = None


def pytest_sessionstart(session):
    global _stalls
    _stalls = StallMonitor()


def pytest_runtest_logstart(nodeid, location):
    if _stalls is not None:
        _stalls.test = nodeid


def pytest_terminal_summary(terminalreporter):
    if _stalls is not None:
        terminalreporter.write_line(f"hil: {_stalls.report()}")


def pytest_collection_modifyitems(config, items):
    if not Path(f"/sys/class/net/{IFACE}").exists():
        skip = pytest.mark.skip(reason=f"no CAN interface {IFACE}: run through hil/run-with-vcan (make hil)")
        for item in items:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def iface():
    return IFACE


@pytest.fixture(scope="session", autouse=True)
def firmware_built():
    exe = REPO / "build" / "host-gcc" / "haac-drive"
    if not exe.exists():
        subprocess.run(["make", "-s", "-C", str(REPO), "build/host-gcc/haac-drive"], check=True)
    return exe


def _children():
    """This process's live child processes (pid, command name), from /proc."""
    me, found = os.getpid(), []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            name, rest = stat[stat.index("(") + 1:stat.rindex(")")], stat[stat.rindex(")") + 2:].split()
            if int(rest[1]) == me and rest[0] != "Z":
                found.append((int(d.name), name))
    return found


@pytest.fixture(autouse=True)
def nothing_left_running():
    """Each test ends its threads and processes: a bus reader left running (a network never
    disconnected) or a drive never stopped takes the guest's CPU and the bus from every later test
    of this process (docs/testing.md "Nothing left running")."""
    threads, children = set(threading.enumerate()), set(_children())
    yield
    end = time.monotonic() + 5.0
    while True:
        left_t = [t.name for t in threading.enumerate() if t not in threads and t.is_alive()]
        left_p = [c for c in _children() if c not in children]
        if not (left_t or left_p) or time.monotonic() > end:
            break
        time.sleep(0.05)
    assert not left_t and not left_p, f"left running: threads {left_t}, processes {left_p}"


def have(cmd):
    return shutil.which(cmd) is not None


def recv_matching(link, match, timeout_s):
    """The first frame (id, data) for which match(id, data) holds, within
    timeout_s in all (heartbeats keep coming: a per-frame timeout would wait
    forever for a frame that never comes), else None."""
    end = time.monotonic() + timeout_s
    while True:
        left = end - time.monotonic()
        if left <= 0:
            return None
        f = link.recv(left)
        if f is not None and match(*f):
            return f
