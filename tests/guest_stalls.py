"""A pytest plugin for the guest's sessions (make hil loads it with -p guest_stalls): a thread of the
pytest process wakes every 0.1 s, and the session's end prints its longest lateness, the test it fell
in and the machine's CPU split. Seconds of lateness mean the process or the whole guest did not run
(docs/hil.md), not a slow test. It reports; it asserts nothing."""

import threading
import time
from pathlib import Path


class StallMonitor:
    """A thread that wakes every PERIOD_S and keeps its longest lateness, with the test then running."""

    PERIOD_S = 0.1

    def __init__(self):
        self.test = "the collection"
        self.longest_s, self.longest_in = 0.0, ""
        self.over_1s = 0
        self.cpu_start = _cpu_jiffies()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="guest-stall-monitor", daemon=True)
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
        terminalreporter.write_line(f"guest: {_stalls.report()}")
