"""How the host reaches the drive: frames out, frames in.

`Link` is the one interface (as python-can's ``BusABC`` is for its interfaces):
``SilLink`` (haac.link.sil) wraps the in-process drive, ``CanLink``
(haac.link.can) a SocketCAN bus, ``FaultLink`` (haac.link.faults) corrupts what
another link carries, and ``LinkBus`` (haac.link.bus) shows any link as a
python-can bus. The loop in haac.run.runner only uses this interface, so SIL
and HIL runs execute the same code on the host side.
"""

from __future__ import annotations

import abc

from haac.errors import HaacError
from haac.proto import frames
from haac.proto.params import label as param_label


Frame = tuple[int, bytes]


class Link(abc.ABC):
    """Frames to and from one drive, as ``(frame_id, bytes)``; the run loop's only view of it.

    A link implements `send` and `recv`; `advance`, `torque_expected` and `close` have
    defaults for a link that has no clock of its own, loses nothing and holds nothing.
    """

    @abc.abstractmethod
    def send(self, frame_id: int, data: bytes) -> None:
        """Send one frame to the drive.

        Parameters
        ----------
        frame_id : int
            The CAN identifier (haac.proto.frames ``*_ID``).
        data : bytes
            The payload.
        """

    @abc.abstractmethod
    def recv(self, timeout_s: float) -> Frame | None:
        """Next frame from the drive as (id, bytes), or None after timeout_s."""

    def advance(self) -> None:
        """One control period has passed (SIL: tick the drive's clock)."""

    def torque_expected(self) -> bool | None:
        """Whether the sensor set just sent reached the drive whole: True; False
        (a fault injector dropped part of it: the step holds the torque); None
        (it may have been dropped by the drive's validation: wait briefly)."""
        return True

    def close(self) -> None:
        """Release what the link holds (a bus, a log)."""


def command(link: Link, cmd: int, arg: int = 0, value: int = 0, timeout_s: float = 2.0) -> float:
    """Send Command and wait for its Ack; raise HaacError unless Result is 0.

    Parameters
    ----------
    link : Link
        The drive.
    cmd : int
        Command.Cmd (haac.proto.frames ``CMD_*``).
    arg, value : int
        Command.Arg and Command.Value (see the DBC's comments).
    timeout_s : float
        How long to wait for the Ack, s.

    Returns
    -------
    float
        The Ack's Value.
    """
    link.send(frames.COMMAND_ID, frames.encode_command(cmd, arg, value))
    return _wait_ack(link, cmd, timeout_s, None)


def param_set(link: Link, param_id: int, index: int, value: float, timeout_s: float = 2.0) -> float:
    """Send ParamSet and wait for its Ack; returns the value the drive took.

    Parameters
    ----------
    link : Link
        The drive.
    param_id : int
        ParamSet.ParamId (the DBC's value table).
    index : int
        Element of a vector parameter.
    value : float
        The value in SI units.
    timeout_s : float
        How long to wait for the Ack, s.
    """
    link.send(frames.PARAM_SET_ID, frames.encode_param_set(param_id, index, value))
    return _wait_ack(link, frames.ACK_PARAM_SET, timeout_s, f"parameter {param_label(param_id, index)} = {value:g}")


def traj_set(link: Link, joint: int, field_id: int, value: float, timeout_s: float = 2.0) -> float:
    """Send TrajSet and wait for its Ack; returns the value the drive took.

    Parameters
    ----------
    link : Link
        The drive.
    joint : int
        TrajSet.Joint.
    field_id : int
        TrajSet.Field (haac.proto.frames ``TRAJ_*``).
    value : float
        The value in SI units.
    timeout_s : float
        How long to wait for the Ack, s.
    """
    link.send(frames.TRAJ_SET_ID, frames.encode_traj_set(joint, field_id, value))
    return _wait_ack(link, frames.ACK_TRAJ_SET, timeout_s, f"trajectory field {field_id}[{joint}] = {value}")


def ack_text(cmd: int, result: int | None = None, state: int | None = None, what: str | None = None) -> str:
    """A request and the drive's answer in the names of the DBC's value tables.

    The DBC is loaded here, on the first refusal or timeout only: cantools takes over a
    second to import.

    Parameters
    ----------
    cmd : int
        Ack.Cmd of the request.
    result : int, optional
        Ack.Result of the refusal; None for the request alone (a timeout).
    state : int, optional
        Ack.State with the refusal ("... in state Run").
    what : str, optional
        Names the request (default: Ack.Cmd's name of `cmd`, "command Enable").

    Returns
    -------
    str
        "what", or "what: EState (-4) in state Run".
    """
    from haac.proto import choice_name
    what = what or f"command {choice_name('Ack', 'Cmd', cmd)}"
    if result is None:
        return what
    where = "" if state is None else f" in state {choice_name('Ack', 'State', state)}"
    return f"{what}: {choice_name('Ack', 'Result', result)} ({result}){where}"


def _wait_ack(link: Link, cmd: int, timeout_s: float, what: str | None) -> float:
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
