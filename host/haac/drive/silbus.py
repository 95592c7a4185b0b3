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
