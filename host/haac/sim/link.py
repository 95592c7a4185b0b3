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
    def send(self, frame_id, data):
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
        pass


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
        self.pending.append((frame_id, data))

    def _flush(self):
        if self.pending or self.tick_pending:
            self.queue.extend(self.drive.exchange(self.tick_pending, self.pending))
            self.pending = []
            self.tick_pending = False

    def recv(self, timeout_s):
        if not self.queue:
            self._flush()
        return self.queue.popleft() if self.queue else None

    def advance(self):
        self._flush()
        self.tick_pending = True


def command(link, cmd, arg=0, value=0, timeout_s=2.0):
    """Send Command and wait for its Ack; raise HaacError unless Result is 0."""
    import struct
    link.send(frames.COMMAND_ID, struct.pack("<BBI", cmd, arg, value))
    return _wait_ack(link, cmd, timeout_s, f"command {_COMMANDS.get(cmd, cmd)}")


def param_set(link, param_id, index, value, timeout_s=2.0):
    import struct
    link.send(frames.PARAM_SET_ID, struct.pack("<BBf", param_id, index, value))
    return _wait_ack(link, 241, timeout_s, f"parameter {param_id}[{index}] = {value}")


def traj_set(link, joint, field_id, value, timeout_s=2.0):
    import struct
    link.send(frames.TRAJ_SET_ID, struct.pack("<BBf", joint, field_id, value))
    return _wait_ack(link, 242, timeout_s, f"trajectory field {field_id}[{joint}] = {value}")


# the DBC's value tables of Ack (tests/host/test_protocol.py checks them)
_COMMANDS = {1: "Enable", 2: "Disable", 3: "ClearFault", 4: "SelectController", 5: "StartStream",
             6: "StopStream", 7: "StartAccel", 8: "StopAccel"}
_ERRORS = {0: "Ok", -1: "EInval", -2: "ENonfinite", -3: "ERange", -4: "EState", -5: "ETimeout", -6: "EIo",
           -7: "EAgain", -8: "EOverflow", -9: "EProto", -10: "EUnsupported"}
_STATES = {0: "Boot", 1: "Idle", 2: "Run", 3: "Fault"}


def _wait_ack(link, cmd, timeout_s, what):
    import struct
    import time
    deadline = time.monotonic() + timeout_s
    while True:
        f = link.recv(max(0.0, deadline - time.monotonic()))
        if f is None:
            if time.monotonic() >= deadline:
                raise HaacError(f"no acknowledgement from the drive for {what}")
            continue
        fid, data = f
        if fid == frames.ACK_ID:
            c, result, state, arg, value = struct.unpack("<BbBBf", bytes(data[:8]))
            if c == cmd:
                if result != 0:
                    raise HaacError(f"drive refused {what}: {_ERRORS.get(result, 'error')} ({result}) "
                                    f"in state {_STATES.get(state, state)}")
                return value
