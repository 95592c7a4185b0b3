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
