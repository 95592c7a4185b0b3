"""The in-process drive (haac.drive.sil) as a Link."""

from __future__ import annotations

import collections
from typing import Protocol

from haac.drive.sil import NUMERIC_ID, SYNC_SENSOR, SilDrive
from haac.link.base import Frame, Link
from haac.proto.frames import CONTROLLERS, MODELS, PRESETS


class DriveSetup(Protocol):
    """What the in-process drive boots with (haac.run.scenario.Scenario is one)."""

    @property
    def numeric(self) -> str:
        """The numeric backend: "float" or "fixed"."""

    @property
    def controller(self) -> str:
        """A key of haac.proto.frames.CONTROLLERS."""

    @property
    def preset(self) -> str:
        """A key of haac.proto.frames.PRESETS."""

    @property
    def model(self) -> str:
        """A key of haac.proto.frames.MODELS."""

    @property
    def period_us(self) -> int:
        """The control period, microseconds."""


class SilLink(Link):
    """The drive in-process. Frames sent are delivered, in order, at the next
    recv (with a pending tick first), in one foreign call per step.

    Parameters
    ----------
    scenario : DriveSetup
        Numeric backend, controller, preset, model and rate the drive boots with (a
        haac.run.scenario.Scenario).
    sync : int
        haac.drive.sil.SYNC_SENSOR (lockstep) or SYNC_TICK.
    comm_timeout_periods : int
        Watchdog: periods without a sensor set before FAULT(CommTimeout).
    """

    def __init__(self, scenario: DriveSetup, sync: int = SYNC_SENSOR, comm_timeout_periods: int = 10) -> None:
        self.drive = SilDrive(NUMERIC_ID[scenario.numeric], CONTROLLERS[scenario.controller],
                              PRESETS[scenario.preset], MODELS[scenario.model], sync,
                              scenario.period_us, comm_timeout_periods)
        self.queue: collections.deque[Frame] = collections.deque(self.drive.pop_tx())
        self.pending: list[Frame] = []
        self.tick_pending = False

    def send(self, frame_id: int, data: bytes) -> None:
        """Queue a frame; it reaches the drive at the next recv or advance.

        Parameters
        ----------
        frame_id : int
            The frame's identifier.
        data : bytes
            Its payload.
        """
        self.pending.append((frame_id, data))

    def _flush(self) -> None:
        if self.pending or self.tick_pending:
            self.queue.extend(self.drive.exchange(self.tick_pending, self.pending))
            self.pending = []
            self.tick_pending = False

    def recv(self, timeout_s: float) -> Frame | None:
        """The next frame from the drive, or None (the in-process drive never makes one wait)."""
        if not self.queue:
            self._flush()
        return self.queue.popleft() if self.queue else None

    def advance(self) -> None:
        """One control period has passed: the drive's tick comes with the next exchange."""
        self._flush()
        self.tick_pending = True
