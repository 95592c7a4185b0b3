"""The in-process drive (haac.drive.sil) behind a python-can bus.

`SilBus` is a ``can.BusABC``: what is sent on it goes to the drive, what the drive
sends is received from it, so code written for a real bus (`haac.drive.Drive`, a
``can.Notifier``, a logger) runs against the firmware without any CAN interface.
Its clock is simulated: while a receive waits, the drive's control timer ticks (one
period of simulated time per tick), so heartbeats come and the watchdog trips as on
a real bus, at any speed of the host; in sensor sync each control step takes one
period too (the bus ticks after a step's Torque, as haac.link.SilLink does).
"""

from __future__ import annotations

import collections
import math
import threading
import time
from typing import Any

import can

from haac.proto import frames
from haac.drive.sil import NUMERIC_ID, SYNC_SENSOR, SYNC_TICK, SilDrive
from haac.proto.frames import CONTROLLERS, MODELS, PRESETS


class SilBus(can.BusABC):
    """A virtual bus with one in-process drive on it.

    Parameters
    ----------
    channel : str, default "sil"
        A name for the bus (python-can's channel).
    controller : {"haac", "pdac", "smac"}, default "haac"
        The drive's controller at boot.
    numeric : {"float", "fixed"}, default "float"
        The controller's numeric backend.
    preset : {"paper", "production"}, default "paper"
        The controller's parameter preset at boot.
    model : {"arm2", "arm2-printed", "rig1"}, default "arm2"
        The plant model the drive is built for.
    sync : {"sensor", "tick"}, default "sensor"
        Step on each complete sensor set (lockstep) or on the drive's timer.
    rate_hz : float, default 800
        Control rate at boot.
    comm_timeout_periods : int, default 10
        Watchdog: periods without a sensor set before FAULT(CommTimeout).
    **kwargs
        Passed to ``can.BusABC`` (e.g. ``can_filters``).
    """

    def __init__(self, channel: str = "sil", controller: str = "haac", numeric: str = "float",
                 preset: str = "paper", model: str = "arm2", sync: str = "sensor", rate_hz: float = 800.0,
                 comm_timeout_periods: int = 10, **kwargs: Any) -> None:
        if sync not in ("sensor", "tick"):
            raise ValueError(f"sync: expected 'sensor' or 'tick', got {sync!r}")
        self.period_us = int(round(1e6 / rate_hz))
        self.sensor_sync = sync == "sensor"
        self.drive = SilDrive(NUMERIC_ID[numeric], CONTROLLERS[controller], PRESETS[preset], MODELS[model],
                              SYNC_SENSOR if sync == "sensor" else SYNC_TICK, self.period_us, comm_timeout_periods)
        self.time_s = 0.0
        self.channel_info = f"in-process drive ({controller}, {numeric}, {model})"
        self._queue: collections.deque[tuple[int, bytes]] = collections.deque(self.drive.pop_tx())
        super().__init__(channel=channel, **kwargs)

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        """Deliver a frame to the drive at once (what it answers is received next).

        Parameters
        ----------
        msg : can.Message
            The frame; extended, remote and error frames do not reach the drive.
        timeout : float, optional
            Unused: the in-process bus never blocks a send.
        """
        if msg.is_extended_id or msg.is_remote_frame or msg.is_error_frame:
            return  # the drive's controller accepts 11-bit data frames only
        self.drive.rx(msg.arbitration_id, bytes(msg.data))
        out = self.drive.pop_tx()
        self._queue.extend(out)
        if self.sensor_sync and any(fid == frames.TORQUE_ID for fid, _ in out):
            self.tick()

    def reboot(self) -> None:
        """Reset the drive (its post-mortem record survives); what it sends at boot is received next."""
        self.drive.reboot()
        self._queue.extend(self.drive.pop_tx())

    def tick(self, periods: int = 1) -> None:
        """Advance the drive's clock by `periods` control periods."""
        for _ in range(periods):
            self.drive.tick()
            self.time_s += self.period_us * 1e-6
            self._queue.extend(self.drive.pop_tx())

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        budget = math.inf if timeout is None else math.ceil(timeout * 1e6 / self.period_us)
        ticks = 0
        while not self._queue and ticks < budget:
            self.tick()
            ticks += 1
        if not self._queue:
            return None, False
        fid, data = self._queue.popleft()
        return can.Message(arbitration_id=fid, data=data, is_extended_id=False, timestamp=self.time_s,
                           channel=self.channel_info), False

    def shutdown(self) -> None:
        """Release the drive."""
        super().shutdown()


class SilNode:
    """The in-process drive as one node of a python-can bus, on the wall clock.

    Where `SilBus` *is* the bus and runs the drive on simulated time, `SilNode` puts the
    drive on a bus shared with other participants (python-can's virtual bus: every
    ``can.Bus(interface="virtual", channel=...)`` of the same channel sees the frames the
    others send), as the Linux drive sits on vcan: a thread takes each frame off its own
    bus instance to the drive, ticks the drive's control timer when a period of wall-clock
    time has passed (late ticks are caught up at once) and sends what the drive sends.
    Masters then run against it with their own timeouts (the `canopen` package's SDO
    client, heartbeat supervision, SYNC producer).

    Parameters
    ----------
    bus : can.BusABC
        The drive's own connection to the bus (closed by `close`).
    protocol : {"canopen", "dbc", "stored"}, default "canopen"
        As the Linux drive's ``--protocol`` ("stored": the stored one, else DBC).
    node_id : int, default 0
        As ``--node-id`` (0: the stored one, else 1; 255 as ``--node-id lss``: none, LSS-only).
    store : str or Path, optional
        As ``--store``: the file of the stored parameters (created if missing).
    numeric : {"float", "fixed"}, default "float"
        The controller's numeric backend.
    rate_hz : float, default 800
        The control rate at boot (the timer's period).
    comm_timeout_periods : int, default 10
        Watchdog: periods without a sensor set before FAULT(CommTimeout).
    serial : int, default 0
        As ``--serial``: 0x1018 sub 4, the last part of the LSS address.
    """

    def __init__(self, bus: can.BusABC, protocol: str = "canopen", node_id: int = 0, store: Any = None,
                 numeric: str = "float", rate_hz: float = 800.0, comm_timeout_periods: int = 10,
                 serial: int = 0) -> None:
        self.bus = bus
        self.period_s = round(1e6 / rate_hz) * 1e-6
        self.drive = SilDrive(NUMERIC_ID[numeric], period_us=int(round(1e6 / rate_hz)),
                              comm_timeout_periods=comm_timeout_periods, protocol=protocol, node_id=node_id,
                              store=store, serial=serial)
        self.ticks = 0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._off = threading.Event()
        self._next = 0.0
        self._thread = threading.Thread(target=self._run, name="sil-node", daemon=True)
        self._started = False

    def start(self) -> "SilNode":
        """Send the drive's first frames (its boot-up) and run it; returns self."""
        self._next = time.monotonic() + self.period_s
        self._flush()
        self._thread.start()
        self._started = True
        return self

    def _flush(self) -> None:
        for fid, data in self.drive.pop_tx():
            self.bus.send(can.Message(arbitration_id=fid, data=data, is_extended_id=False))

    def _run(self) -> None:
        while not self._stop.is_set():
            msg = self.bus.recv(timeout=max(0.0, self._next - time.monotonic()))
            with self._lock:
                if self._off.is_set():
                    continue
                if msg is not None and not (msg.is_extended_id or msg.is_remote_frame or msg.is_error_frame):
                    self.drive.rx(msg.arbitration_id, bytes(msg.data))
                now = time.monotonic()
                while now >= self._next:
                    self.drive.tick()
                    self.ticks += 1
                    self._next += self.period_s
                self._flush()

    def power_cycle(self, off_s: float = 0.0) -> None:
        """Power off (for `off_s` seconds: the node is silent and deaf) and on: the drive
        boots again from its store and sends its boot-up."""
        with self._lock:
            self._off.set()
        time.sleep(off_s)
        with self._lock:
            while self.bus.recv(timeout=0) is not None:
                pass  # frames sent while it was off are lost
            self.drive.power_cycle()
            self._next = time.monotonic() + self.period_s
            self._off.clear()
            self._flush()

    def close(self) -> None:
        """Stop the node, close its store and its bus connection."""
        self._stop.set()
        if self._started:
            self._thread.join(timeout=5.0)
        self.drive.close()
        self.bus.shutdown()
