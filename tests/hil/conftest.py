"""HIL tests: they need a vcan interface (hil/run-with-vcan provides one, in
a network namespace of our own or in a QEMU guest); without it they skip,
and `make hil` / `make test` always run them through the runner."""

import os
import shutil
import subprocess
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
