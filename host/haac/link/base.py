"""How the host reaches the drive: frames out, frames in.

``SilLink`` wraps the in-process drive (haac.drive.sil); ``CanLink`` (in
haac.hil) a python-can bus. The loop in haac.sim.runner only uses this
interface, so SIL and HIL runs execute the same code on the host side.
"""

import collections

from haac.drive import frames
from haac.drive.sil import SilDrive, SYNC_SENSOR
from haac.errors import HaacError
from haac.sim.scenario import CONTROLLERS, MODELS, NUMERIC_ID, PRESETS


class Link:
    """Frames to and from one drive, as ``(frame_id, bytes)``; the run loop's only view of it."""

    def send(self, frame_id, data):
        """Send one frame to the drive."""
        raise NotImplementedError

    def recv(self, timeout_s):
        """Next frame from the drive as (id, bytes), or None after timeout_s."""
        raise NotImplementedError

    def advance(self):
        """One control period has passed (SIL: tick the drive's clock)."""

    def torque_expected(self):
        """Whether the sensor set just sent reached the drive whole: True; False
        (a fault injector dropped part of it: the step holds the torque); None
        (it may have been dropped by the drive's validation: wait briefly)."""
        return True

    def close(self):
        """Release what the link holds (a bus, a log)."""


class SilLink(Link):
    """The drive in-process. Frames sent are delivered, in order, at the next
    recv (with a pending tick first), in one foreign call per step."""

    def __init__(self, scenario, sync=SYNC_SENSOR, comm_timeout_periods=10):
        self.drive = SilDrive(NUMERIC_ID[scenario.numeric], CONTROLLERS[scenario.controller],
                              PRESETS[scenario.preset], MODELS[scenario.model], sync,
                              scenario.period_us, comm_timeout_periods)
        self.queue = collections.deque(self.drive.pop_tx())
        self.pending = []
        self.tick_pending = False

    def send(self, frame_id, data):
        """Queue a frame; it reaches the drive at the next recv or advance."""
        self.pending.append((frame_id, data))

    def _flush(self):
        if self.pending or self.tick_pending:
            self.queue.extend(self.drive.exchange(self.tick_pending, self.pending))
            self.pending = []
            self.tick_pending = False

    def recv(self, timeout_s):
        """The next frame from the drive, or None (the in-process drive never makes one wait)."""
        if not self.queue:
            self._flush()
        return self.queue.popleft() if self.queue else None

    def advance(self):
        """One control period has passed: the drive's tick comes with the next exchange."""
        self._flush()
        self.tick_pending = True


def command(link, cmd, arg=0, value=0, timeout_s=2.0):
    """Send Command and wait for its Ack; raise HaacError unless Result is 0."""
    link.send(frames.COMMAND_ID, frames.encode_command(cmd, arg, value))
    return _wait_ack(link, cmd, timeout_s, None)


def param_set(link, param_id, index, value, timeout_s=2.0):
    """Send ParamSet and wait for its Ack; returns the value the drive took."""
    link.send(frames.PARAM_SET_ID, frames.encode_param_set(param_id, index, value))
    return _wait_ack(link, frames.ACK_PARAM_SET, timeout_s, f"parameter {param_id}[{index}] = {value}")


def traj_set(link, joint, field_id, value, timeout_s=2.0):
    """Send TrajSet and wait for its Ack; returns the value the drive took."""
    link.send(frames.TRAJ_SET_ID, frames.encode_traj_set(joint, field_id, value))
    return _wait_ack(link, frames.ACK_TRAJ_SET, timeout_s, f"trajectory field {field_id}[{joint}] = {value}")


def ack_text(cmd, result=None, state=None, what=None):
    """A request and the drive's answer in the names of the DBC's value tables.

    `what` names the request (default: Ack.Cmd's name of `cmd`, "command Enable"); with `result`
    and `state` the refusal follows ("...: EState (-4) in state Run"). The DBC is loaded here, on
    the first refusal or timeout only: cantools takes over a second to import.
    """
    from haac.proto import choice_name
    what = what or f"command {choice_name('Ack', 'Cmd', cmd)}"
    if result is None:
        return what
    return f"{what}: {choice_name('Ack', 'Result', result)} ({result}) in state {choice_name('Ack', 'State', state)}"


def _wait_ack(link, cmd, timeout_s, what):
    """The Value of the Ack of `cmd` (Ack.Cmd); `what` names the request, None for a Command."""
    import time
    deadline = time.monotonic() + timeout_s
    while True:
        f = link.recv(max(0.0, deadline - time.monotonic()))
        if f is None:
            if time.monotonic() >= deadline:
                raise HaacError(f"no acknowledgement from the drive for {ack_text(cmd, what=what)}")
            continue
        fid, data = f
        if fid == frames.ACK_ID:
            c, result, state, _arg, value = frames.decode_ack(data)
            if c == cmd:
                if result != 0:
                    raise HaacError(f"drive refused {ack_text(cmd, result, state, what)}")
                return value
