"""A drive to look at without hardware: the in-process drive on python-can's virtual bus, in RUN.

`SilDemo` puts `haac.drive.silbus.SilNode` (DBC protocol) on a virtual channel, enables it, starts
its telemetry and feeds it sensor sets on the wall clock (joint 1 moves as a slow sine), so the
monitor sees what a running drive sends: heartbeats, health, telemetry and torques.
"""

from __future__ import annotations

import math
import threading
import time

import can


class SilDemo:
    """The in-process drive in RUN on virtual channel `channel`.

    Parameters
    ----------
    channel : str
        The python-can virtual channel (the monitor opens the same one).
    rate_hz : float, default 800
        The drive's control rate (the feeder sends one sensor set per period).
    decimation : int, default 4
        Telemetry every `decimation` steps.
    amp_rad, freq_hz : float
        Joint 1's motion.
    """

    def __init__(self, channel: str, rate_hz: float = 800.0, decimation: int = 4, amp_rad: float = 0.3,
                 freq_hz: float = 0.5) -> None:
        from haac.drive.silbus import SilNode

        self.channel = channel
        self.rate_hz = rate_hz
        self.decimation = decimation
        self.amp_rad, self.freq_hz = amp_rad, freq_hz
        self.node = SilNode(can.Bus(interface="virtual", channel=channel), protocol="dbc", node_id=1,
                            rate_hz=rate_hz, comm_timeout_periods=int(rate_hz))
        self._bus = can.Bus(interface="virtual", channel=channel)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="haac-monitor-demo", daemon=True)
        self.sets = 0
        self.restarts = 0
        self._fault_id = 0

    def start(self) -> SilDemo:
        """Boot the drive, enable it, start its telemetry and its sensors; returns self."""
        from haac.drive import Drive

        self.node.start()
        self.drive = Drive(self._bus, node=1, timeout_s=2.0)
        self._fault_id = self.drive._ids["DriveFault"]
        self._enable()
        self._thread.start()
        return self

    def _enable(self) -> None:
        self.drive.send_sensors([0.0, 0.0], [0.0, 0.0], seq=0)
        self.drive.enable()
        self.drive.start_telemetry(self.decimation)

    def _run(self) -> None:
        period = 1.0 / self.rate_hz
        t0 = time.monotonic()
        nxt = t0
        w = 2 * math.pi * self.freq_hz
        while not self._stop.is_set():
            t = time.monotonic() - t0
            q = self.amp_rad * math.sin(w * t)
            qd = self.amp_rad * w * math.cos(w * t)
            self.drive.send_sensors([q, 0.0], [qd, 0.0])
            self.sets += 1
            faulted = False
            while (msg := self._bus.recv(timeout=0)) is not None:  # the demo's own copy of what the drive sends
                faulted = faulted or msg.arbitration_id == self._fault_id
            if faulted:  # starved of sensors by a busy host (CommTimeout): start again
                self.restarts += 1
                try:
                    self.drive.clear_fault()
                    self._enable()
                except Exception:  # noqa: BLE001 - tried again at the next fault frame
                    pass
                t0, nxt = time.monotonic(), time.monotonic()
                continue
            nxt += period
            delay = nxt - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            else:
                nxt = time.monotonic()

    def close(self) -> None:
        """Stop the sensors and the drive."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)
        self.node.close()
        self._bus.shutdown()
