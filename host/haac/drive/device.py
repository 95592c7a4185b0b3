"""`Drive`: one HAAC joint drive on a python-can bus, as a Python object.

Everything is said in the names of firmware/proto/haac.dbc: parameters by the
value table of ParamSet.ParamId ("Kf", or "kf"), trajectory fields by that of
TrajSet.Field, refusals by that of Ack.Result ("EState"), states and faults by
those of Heartbeat and DriveFault. One thread, no background reader: every call
reads the bus until it has what it waits for and keeps what else arrives
(telemetry, accelerometer samples, the last heartbeat, fault and health frames).
docs/python-api.md shows a whole session.
"""

from __future__ import annotations

import collections
import re
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from types import TracebackType
from typing import Any

import can
from cantools.database.can import Database, Message

from haac.proto import frames
from haac.errors import HaacError
from haac.proto import layout, telemetry_table
from haac.proto.codec import decode, load_db
from haac.proto.frames import PRESETS

ACK_PARAM_SET, ACK_TRAJ_SET, ACK_PARAM_GET = frames.ACK_PARAM_SET, frames.ACK_TRAJ_SET, frames.ACK_PARAM_GET
_QUEUE_MAX = 100_000  # records kept for the iterators (the oldest are dropped beyond)
_LATE_FRAMES_MAX = 10_000  # frames already queued that a wait still reads after its timeout


class DriveError(HaacError):
    """The drive refused a request, did not answer it, or reported a fault.

    Parameters
    ----------
    message : str
        The one-line message.
    request, result, state
        As the attributes.

    Attributes
    ----------
    request : str
        What was asked ("Enable", "ParamSet Kf[1] = 150", ...).
    result : str or None
        The drive's refusal, a name of Ack.Result's value table ("EState", "ERange", ...);
        None when it did not answer or reported a fault.
    state : str or None
        The drive's state with the refusal ("Idle", "Run", "Fault"), if known.
    """

    def __init__(self, message: str, request: str = "", result: str | None = None,
                 state: str | None = None) -> None:
        super().__init__(message)
        self.request = request
        self.result = result
        self.state = state


@dataclass(frozen=True)
class Status:
    """The drive's Heartbeat: state, fault, controller and clock."""

    state: str
    fault: str
    controller: str
    numeric: str
    sync: str
    uptime_ms: int


@dataclass(frozen=True)
class Fault:
    """A DriveFault frame: the fault that latched the drive in FAULT (zero torque)."""

    code: str
    state: str
    count: int
    detail: int


@dataclass(frozen=True)
class Torque:
    """The Torque frame of one control step."""

    seq: int
    tau_nm: tuple[float, float]
    state: str
    saturated: tuple[bool, bool]
    ctrl_fault: bool


@dataclass(frozen=True)
class Telemetry:
    """One step's telemetry: the frames of haac.proto.telemetry_table.FRAMES, decoded.

    Attributes
    ----------
    seq : int
        Sequence number of the step (that of its sensor set).
    s : tuple of float
        Sliding variable of eq. (4) per joint, rad/s.
    p_hat : tuple of float
        Parameter estimates P-hat 1-4 (units of the model's parameters).
    kappa2 : tuple of float
        kappa2 of eq. (29) per joint, N m/s.
    state, fault, controller, numeric : str
        From TelemStatus's value tables.
    ctrl_flags : int
        CTRL_OUT_* flags of firmware/core/ctrl.h.
    rx_bad_count : int
        Frames the drive dropped by validation since boot (wraps at 65536).
    signals : Mapping of str to float
        Every signal of every frame of the step by its haac.dbc name (the physical value; 0 for a
        frame that did not arrive): also those of a frame the table gained after this class.
    """

    seq: int
    s: tuple[float, float]
    p_hat: tuple[float, float, float, float]
    kappa2: tuple[float, float]
    state: str
    fault: str
    controller: str
    numeric: str
    ctrl_flags: int
    rx_bad_count: int
    signals: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class AccelSample:
    """One accelerometer sample: its index (counted from StartAccel, unwrapped) and value in g."""

    index: int
    accel_g: float


def _snake(name: str) -> str:
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower()


class Drive:
    """A HAAC joint drive on a python-can bus.

    Parameters
    ----------
    bus : can.BusABC
        Any python-can bus the drive is on (``can.Bus(interface="socketcan", channel="vcan0")``,
        `haac.drive.silbus.SilBus` for the in-process drive). The Drive does not own it.
    node : int, default 1
        The drive's node-ID, 1..NodeIdMax of haac.dbc (5): its identifiers are node 1's plus
        (node - 1) x NodeIdStride (docs/protocol.md); frames of the other nodes are skipped.
    timeout_s : float, default 1.0
        How long a request waits for the drive's answer.
    db : cantools.database.can.Database, optional
        The CAN database; by default the package's haac.dbc.

    Raises
    ------
    ValueError
        A node the protocol cannot address.

    Examples
    --------
    >>> with Drive(can.Bus(interface="socketcan", channel="vcan0")) as drive:  # doctest: +SKIP
    ...     drive.set("Kf", 150.0, index=1)
    ...     drive.enable()
    """

    def __init__(self, bus: can.BusABC, node: int = 1, timeout_s: float = 1.0, db: Database | None = None) -> None:
        self.db = db if db is not None else load_db()
        try:  # node 1 is haac.dbc's identifiers as they are (any DBC)
            stride = 0 if node == 1 else layout.node_stride(self.db)
            if node != 1:
                layout.check_node(node, self.db)
        except layout.LayoutError as e:
            raise ValueError(f"node {node}: {e}") from None
        self.bus = bus
        self.node = node
        self.timeout_s = timeout_s
        self._msgs: dict[str, Message] = {m.name: m for m in self.db.messages}
        self._ids: dict[str, int] = {m.name: layout.message_id(m, node, stride) for m in self.db.messages}
        self._by_id: dict[int, Message] = {self._ids[m.name]: m for m in self.db.messages}
        self._params = self._table("ParamSet", "ParamId")
        self._fields = self._table("TrajSet", "Field")
        self._commands = self._table("Command", "Cmd")
        self._controllers = {k.lower(): v for k, v in self._table("Heartbeat", "Controller").items()}
        self._seq = 0
        self._joints = 2
        self.last_status: Status | None = None
        """The newest Heartbeat received, or None."""
        self.last_fault: Fault | None = None
        """The newest DriveFault received (the drive's fault), or None."""
        self.last_health: dict[str, int | str] | None = None
        """The newest DriveHealth received (signals by name), or None."""
        self.last_accel_status: dict[str, int] | None = None
        """The newest AccelStatus received (Produced, Overruns, Pending), or None."""
        self._telemetry: collections.deque[Telemetry] = collections.deque(maxlen=_QUEUE_MAX)
        self._torques: collections.deque[Torque] = collections.deque(maxlen=_QUEUE_MAX)
        self._accel: collections.deque[AccelSample] = collections.deque(maxlen=_QUEUE_MAX)
        # the frames of one telemetry step, in send order (the table's); the last one closes it
        self._telem = tuple(name for name, _, _ in telemetry_table.FRAMES if name in self._msgs)
        self._partial: dict[str, float] = {}
        self._accel_next: int | None = None
        self._ack: dict[str, Any] | None = None
        # TraceAck (decoded) and TraceData (raw) frames, for haac.drive.trace
        self._trace_in: collections.deque[tuple[str, Any]] = collections.deque(maxlen=_QUEUE_MAX)

    # ---- value tables --------------------------------------------------------------------

    def _table(self, message: str, signal: str) -> dict[str, int]:
        choices: Mapping[int, object] = self._msgs[message].get_signal_by_name(signal).choices or {}
        return {str(name): int(value) for value, name in choices.items()}

    def _name(self, message: str, signal: str, value: int) -> str:
        choices: Mapping[int, object] = self._msgs[message].get_signal_by_name(signal).choices or {}
        return str(choices.get(value, value))

    def parameter_names(self) -> list[str]:
        """The parameters the drive has (the value table of ParamSet.ParamId)."""
        return list(self._params)

    def _param_id(self, name: str) -> int:
        for dbc_name, pid in self._params.items():
            if name in (dbc_name, _snake(dbc_name)):
                return pid
        raise KeyError(f"unknown parameter {name!r} (haac.dbc's ParamSet.ParamId: {', '.join(self._params)})")

    # ---- bus -----------------------------------------------------------------------------

    def _send(self, name: str, data: bytes) -> None:
        msg = can.Message(arbitration_id=self._ids[name], data=data, is_extended_id=False)
        try:
            self.bus.send(msg)
        except can.CanError as e:
            raise DriveError(f"cannot send {name}: {e}", request=name) from None

    def _encode(self, name: str, **signals: float) -> bytes:
        try:
            return bytes(self._msgs[name].encode(signals, scaling=True, strict=True))
        except Exception as e:  # noqa: BLE001 - cantools' range and type errors
            raise ValueError(f"{name}: {e}") from None

    def _receive(self, timeout_s: float) -> bool:
        """Read one frame of the drive within `timeout_s` and file it; False if none came."""
        deadline = time.monotonic() + timeout_s
        while True:
            msg = self.bus.recv(max(0.0, deadline - time.monotonic()))
            if msg is None:
                return False
            if msg.is_extended_id or msg.is_remote_frame or msg.is_error_frame:
                continue
            if self._file(msg.arbitration_id, bytes(msg.data)):
                return True

    def _catch_up(self) -> None:
        """File every frame already queued on the bus, without waiting: a request's answer then finds
        room in a receive queue that was not read for a while (a SocketCAN socket keeps about 278
        frames and drops what comes while it is full; docs/trace.md, "A full receive queue")."""
        for _ in range(_LATE_FRAMES_MAX):
            msg = self.bus.recv(0.0)
            if msg is None:
                return
            if not (msg.is_extended_id or msg.is_remote_frame or msg.is_error_frame):
                self._file(msg.arbitration_id, bytes(msg.data))

    def _until(self, done: Callable[[], bool], timeout_s: float) -> bool:
        """Read frames until ``done()``; False if it still does not hold when the bus has nothing more
        queued and `timeout_s` has passed (what is already queued is always read: timeout 0 drains)."""
        end = time.monotonic() + timeout_s
        late = 0  # frames read past the deadline: bounded, a busy bus never goes quiet
        while not done():
            if time.monotonic() >= end:
                late += 1
                if late > _LATE_FRAMES_MAX:
                    return False
            if not self._receive(max(0.0, end - time.monotonic())) and time.monotonic() >= end:
                return done()
        return True

    def _file(self, fid: int, data: bytes) -> bool:
        m = self._by_id.get(fid)
        if m is None or len(data) != m.length or "Drive" not in m.senders:
            return False  # not a frame of the drive (another node, a host's frame)
        name = m.name
        if name == "Torque":
            t1, t2, seq, st, s1, s2, cf = frames.decode_torque(data)
            self._torques.append(Torque(seq, (t1, t2), self._name("Torque", "State", st), (bool(s1), bool(s2)),
                                        bool(cf)))
            return True
        if name == "TraceData":
            self._trace_in.append((name, data))
            return True
        v = decode(m, data)
        if name == "TraceAck":
            self._trace_in.append((name, dict(v)))
        elif name in self._telem:
            self._partial.update(v)
            if name == self._telem[-1]:
                self._telemetry.append(self._telemetry_record(self._partial))
                self._partial = {}
        elif name == "AccelBatch":
            raw = decode(m, data, scaling=False)
            samples = []
            for sig in ("S0", "S1", "S2"):
                s = m.get_signal_by_name(sig)
                if s.minimum is None or raw[sig] * s.scale >= s.minimum:  # a raw value below the range: no sample (a short last batch)
                    samples.append(float(v[sig]))
            self._file_accel(int(v["Seq"]), samples)
        elif name == "Ack":
            self._ack = dict(v)
        elif name == "Heartbeat":
            self.last_status = Status(
                self._name(name, "State", int(v["State"])), self._name(name, "FaultCode", int(v["FaultCode"])),
                self._name(name, "Controller", int(v["Controller"])), self._name(name, "Numeric", int(v["Numeric"])),
                self._name(name, "Sync", int(v["Sync"])), int(v["UptimeMs"]))
        elif name == "DriveFault":
            self.last_fault = Fault(self._name(name, "FaultCode", int(v["FaultCode"])),
                                    self._name(name, "State", int(v["State"])), int(v["FaultCount"]), int(v["Detail"]))
        elif name == "DriveHealth":
            self.last_health = {k: (self._name(name, k, int(x)) if k == "CanState" else int(x)) for k, x in v.items()}
        elif name == "AccelStatus":
            self.last_accel_status = {k: int(x) for k, x in v.items()}
        return True

    def _file_accel(self, seq16: int, samples: Sequence[float]) -> None:
        if self._accel_next is None:
            base = seq16
        else:  # unwrap the 16-bit index against the next expected one
            base = self._accel_next + ((seq16 - self._accel_next + 0x8000) % 0x10000 - 0x8000)
        for i, a in enumerate(samples):
            self._accel.append(AccelSample(base + i, a))
        self._accel_next = base + len(samples)

    # ---- requests ------------------------------------------------------------------------

    def _request(self, name: str, data: bytes, ack_cmd: int, what: str, arg: int | None = None) -> float:
        self._catch_up()
        self._ack = None
        self._send(name, data)

        def answered() -> bool:
            ack = self._ack
            if ack is not None and int(ack["Cmd"]) == ack_cmd and (arg is None or int(ack["Arg"]) == arg):
                return True
            self._ack = None  # another request's
            return False

        if not self._until(answered, self.timeout_s):
            raise DriveError(f"no acknowledgement from the drive for {what} within {self.timeout_s:g} s",
                             request=what)
        ack = self._ack
        assert ack is not None
        result = int(ack["Result"])
        state = self._name("Ack", "State", int(ack["State"]))
        if result != 0:
            refusal = self._name("Ack", "Result", result)
            raise DriveError(f"drive refused {what}: {refusal} ({result}) in state {state}", request=what,
                             result=refusal, state=state)
        return float(ack["Value"])

    def command(self, name: str, arg: int = 0, value: int = 0) -> None:
        """Send Command `name` (Command.Cmd's value table) and wait for its Ack.

        Parameters
        ----------
        name : str
            "Enable", "Disable", "ClearFault", "SelectController", "StartStream", ...
        arg, value : int
            Command.Arg and Command.Value (see the DBC's comments).

        Raises
        ------
        DriveError
            The drive refused it (``result`` names why) or did not answer.
        """
        cmd = self._commands[name]
        self._request("Command", self._encode("Command", Cmd=cmd, Arg=arg, Value=value), cmd, name)

    def enable(self) -> None:
        """IDLE -> RUN: the drive configures its controller and steps on sensor data."""
        self._torques.clear()  # the zero torques of an earlier Disable or fault
        self.command("Enable")
        self._seq = 0

    def disable(self) -> None:
        """RUN -> IDLE: the drive sends a zero torque and stops stepping."""
        self.command("Disable")

    def clear_fault(self) -> None:
        """FAULT -> IDLE (not for a Config fault, which needs a restart)."""
        self.command("ClearFault")

    def store(self, restore_defaults: bool = False) -> int:
        """Write the parameters, the node-ID and the protocol in force to the drive's non-volatile
        memory (not in RUN); they are loaded at its next boot.

        Parameters
        ----------
        restore_defaults : bool, default False
            Instead, write a record that brings the defaults back at the next boot (the node-ID
            and the protocol are kept).

        Returns
        -------
        int
            The sequence number of the record written.

        Raises
        ------
        DriveError
            Refused (EState in RUN, EUnsupported without a store, EIo) or not answered.
        """
        name = "RestoreDefaults" if restore_defaults else "Store"
        cmd = self._commands[name]
        return int(self._request("Command", self._encode("Command", Cmd=cmd, Arg=0, Value=0), cmd, name))

    def select_controller(self, controller: str, preset: str = "paper") -> None:
        """Select a control law and its parameter preset (IDLE only).

        Parameters
        ----------
        controller : str
            A name of Heartbeat.Controller's value table, any case ("haac", "PDAC", ...).
        preset : {"paper", "production"}
            The parameter preset: the paper's cases, or with saturation, anti-windup and projection.
        """
        kind = self._controllers[controller.lower()]
        self.command("SelectController", arg=kind, value=PRESETS[preset])

    def set(self, name: str, value: float, index: int = 0) -> float:
        """Set controller parameter `name` (IDLE only); returns the value the drive now holds.

        Parameters
        ----------
        name : str
            A name of ParamSet.ParamId's value table ("Kf") or its snake-case form ("kf").
        value : float
            The new value (SI units; see firmware/core/ctrl_params.h).
        index : int, default 0
            Element of a per-joint or per-parameter vector.

        Returns
        -------
        float
            The drive's read-back (float32; integers such as PeriodUs as float).

        Raises
        ------
        KeyError
            An unknown name.
        ValueError
            A value outside the DBC's range of ParamSet.Value or an index outside ParamSet.Index.
        DriveError
            The drive refused it (``result`` "EState" outside IDLE, "ERange", "ENonfinite", ...).
        """
        pid = self._param_id(name)
        data = self._encode("ParamSet", ParamId=pid, Index=index, Value=value)
        return self._request("ParamSet", data, ACK_PARAM_SET, f"parameter {name}[{index}] = {value:g}", arg=pid)

    def get(self, name: str, index: int = 0) -> float:
        """The value of controller parameter `name` (any state).

        Parameters
        ----------
        name : str
            A name of ParamSet.ParamId's value table ("Kf") or its snake-case form ("kf").
        index : int, default 0
            Element of a vector parameter.

        Returns
        -------
        float
            The drive's value (float32; integers as float).

        Raises
        ------
        KeyError
            An unknown name.
        DriveError
            The drive refused it ("EInval": no such index) or did not answer.
        """
        pid = self._param_id(name)
        data = self._encode("ParamGet", ParamId=pid, Index=index)
        return self._request("ParamGet", data, ACK_PARAM_GET, f"parameter {name}[{index}]", arg=pid)

    def load_trajectory(self, joints: Sequence[Mapping[str, float]]) -> None:
        """Set the reference trajectory, joint by joint (IDLE; a ramp's rate also in RUN).

        Parameters
        ----------
        joints : sequence of mapping
            Per joint, fields of TrajSet.Field's value table and their values, by the DBC name
            or its snake-case form: ``{"amp_rad": 1.0, "freq_hz": 1.0, "phase_rad": 0.0,
            "offset_rad": 0.0, "rate_rad_s": 0.0}`` is q_d = sin(2 pi t). Fields not given keep
            the drive's value.

        Raises
        ------
        KeyError
            An unknown field.
        DriveError
            The drive refused a field (``result`` names why).
        """
        by_snake = {_snake(k): v for k, v in self._fields.items()} | self._fields
        for joint, fields in enumerate(joints):
            for fname, value in fields.items():
                if fname not in by_snake:
                    raise KeyError(f"unknown trajectory field {fname!r} (haac.dbc's TrajSet.Field: "
                                   f"{', '.join(self._fields)})")
                fid = by_snake[fname]
                data = self._encode("TrajSet", Joint=joint, Field=fid, Value=value)
                self._request("TrajSet", data, ACK_TRAJ_SET, f"trajectory {fname}[{joint}] = {value:g}", arg=fid)

    # ---- stepping and streams ------------------------------------------------------------

    def send_sensors(self, q_rad: Sequence[float], qdot_rad_s: Sequence[float], seq: int | None = None) -> int:
        """Send one sensor set (SensorJ1, and SensorJ2 for two joints), as a plant or encoder does.

        Parameters
        ----------
        q_rad, qdot_rad_s : sequence of float
            Position and velocity per joint.
        seq : int, optional
            Sequence number (mod 256); by default the next one after Enable.

        Returns
        -------
        int
            The sequence number sent.
        """
        seq = self._seq if seq is None else seq & 0xFF
        for j, name in enumerate(("SensorJ1", "SensorJ2")[:len(q_rad)]):
            self._send(name, frames.encode_sensor(q_rad[j], qdot_rad_s[j], seq))
        self._joints = len(q_rad)
        self._seq = (seq + 1) & 0xFF
        return seq

    def step(self, q_rad: Sequence[float], qdot_rad_s: Sequence[float], timeout_s: float | None = None) -> Torque:
        """One lockstep control step: send the sensor set, wait for its Torque.

        Parameters
        ----------
        q_rad, qdot_rad_s : sequence of float
            Position and velocity per joint.
        timeout_s : float, optional
            How long to wait (default: the Drive's ``timeout_s``).

        Returns
        -------
        Torque
            The step's torque (and its telemetry is queued for `telemetry`).

        Raises
        ------
        DriveError
            No torque in time, or the drive left RUN (a DriveFault: ``last_fault`` says which).
        """
        seq = self.send_sensors(q_rad, qdot_rad_s)
        mine: list[Torque] = []

        def arrived() -> bool:
            while self._torques and not mine:
                t = self._torques.popleft()
                if t.state != "Run" or t.ctrl_fault:
                    fault = self.last_fault.code if self.last_fault else "none reported"
                    raise DriveError(f"the drive left RUN (state {t.state}, fault {fault})", request="step",
                                     state=t.state)
                if t.seq == seq:
                    mine.append(t)
            return bool(mine)

        if not self._until(arrived, self.timeout_s if timeout_s is None else timeout_s):
            raise DriveError(f"no torque from the drive for sensor set {seq}", request="step")
        return mine[0]

    def trace(self, channels: Sequence[str], trigger: str = "immediate", pre_pct: int = 0, decimation: int = 1,
              minmax: bool = False, step: Callable[[], None] | None = None) -> Any:
        """Capture `channels` in the drive at the control rate and read the capture out.

        Parameters
        ----------
        channels : sequence of str
            1..8 names: telemetry signals (``S1``), dictionary objects (``0x6064.0``), ``k``.
        trigger : str, default "immediate"
            haac.drive.trace.parse_trigger's form (``edge:S1:rising:0.01``, ``fault``, ``sync:40``).
        pre_pct : int, default 0
            Records kept before the trigger, % of the buffer.
        decimation : int, default 1
            One record per `decimation` steps.
        minmax : bool, default False
            Min and max per bin instead of one sample.
        step : callable, optional
            Called between status polls, e.g. one lockstep control step (``lambda: d.step(q, qd)``).

        Returns
        -------
        haac.drive.trace.Trace
            The decoded capture (``.write(dir)`` writes CSV, JSON, Parquet and PNG).
        """
        from haac.drive import trace as tr

        client = tr.TraceClient(self)
        client.setup(channels, tr.parse_trigger(trigger), pre_pct, decimation, minmax)
        client.wait_done(step)
        return tr.decode(client.read("capture"))

    def start_telemetry(self, decimation: int = 1) -> None:
        """Stream telemetry every `decimation` control steps (StartStream)."""
        self.command("StartStream", value=decimation)

    def stop_telemetry(self) -> None:
        """Stop the telemetry stream (StopStream)."""
        self.command("StopStream")

    def telemetry(self, timeout_s: float = 0.5) -> Iterator[Telemetry]:
        """The telemetry records received (queued ones first), until `timeout_s` passes without one.

        Parameters
        ----------
        timeout_s : float, default 0.5
            Silence on the bus (no record) that ends the iteration.

        Yields
        ------
        Telemetry
            One record per streamed control step, in order.
        """
        yield from self._drain(self._telemetry, timeout_s)

    def start_accel(self) -> None:
        """Start the accelerometer (800 Hz samples in AccelBatch frames; StartAccel)."""
        self._accel_next = None
        self.command("StartAccel")

    def stop_accel(self) -> None:
        """Stop the accelerometer; the drive sends its last samples first (StopAccel)."""
        self.command("StopAccel")

    def accel(self, timeout_s: float = 0.5) -> Iterator[AccelSample]:
        """The accelerometer samples received (queued ones first), until `timeout_s` passes without one.

        Yields
        ------
        AccelSample
            Samples in order, with their index counted from `start_accel`.
        """
        yield from self._drain(self._accel, timeout_s)

    def send_accel_in(self, index: int, accel_g: float) -> None:
        """Feed the virtual accelerometer of the Linux and in-process drives (AccelIn; HIL only).

        Parameters
        ----------
        index : int
            The sample's index (sent mod 65536).
        accel_g : float
            The acceleration, g (the DBC's range of AccelIn.Accel).
        """
        self._send("AccelIn", self._encode("AccelIn", Seq=index & 0xFFFF, Accel=accel_g))

    def _telemetry_record(self, got: Mapping[str, float]) -> Telemetry:
        """A step's record from its signals: every signal of the table's frames (0 if missing)."""
        owner = {sg.name: f for f in self._telem for sg in self._msgs[f].signals}
        sig = {name: float(got.get(name, 0.0)) for name in owner}
        g = sig.get

        def choice(signal: str, table: str | None = None) -> str:  # a value table's name
            message = table or owner.get(signal)
            value = int(g(signal, 0.0))
            return self._name(message, signal, value) if message is not None else str(value)

        return Telemetry(
            seq=int(g("Seq", 0)), s=(g("S1", 0.0), g("S2", 0.0)),
            p_hat=(g("Phat1", 0.0), g("Phat2", 0.0), g("Phat3", 0.0), g("Phat4", 0.0)),
            kappa2=(g("Kappa2_1", 0.0), g("Kappa2_2", 0.0)), state=choice("State"),
            fault=choice("FaultCode", "DriveFault"), controller=choice("Controller"), numeric=choice("Numeric"),
            ctrl_flags=int(g("CtrlFlags", 0)), rx_bad_count=int(g("RxBadCount", 0)), signals=sig)

    def _drain(self, queue: collections.deque[Any], timeout_s: float) -> Iterator[Any]:
        while True:
            while queue:
                yield queue.popleft()
            if not self._until(lambda: bool(queue), timeout_s):
                return

    # ---- status --------------------------------------------------------------------------

    def _wait_for(self, attr: str, what: str, timeout_s: float | None) -> Any:
        setattr(self, attr, None)
        wait = 1.0 if timeout_s is None else timeout_s  # heartbeats come every 100 ms
        if not self._until(lambda: getattr(self, attr) is not None, wait):
            raise DriveError(f"no {what} from the drive within {wait:g} s", request=what)
        return getattr(self, attr)

    def status(self, timeout_s: float | None = None) -> Status:
        """The next Heartbeat: state, fault, controller, numeric backend, sync, uptime.

        Raises
        ------
        DriveError
            No heartbeat within `timeout_s` (default 1 s; the drive sends one every 100 ms).
        """
        status: Status = self._wait_for("last_status", "Heartbeat", timeout_s)
        return status

    def health(self, timeout_s: float | None = None) -> dict[str, int | str]:
        """The next DriveHealth frame (CAN error counters and state, drops, overruns), by signal name.

        Raises
        ------
        DriveError
            This haac.dbc has no DriveHealth frame, or none came within `timeout_s` (default 1 s).
        """
        if "DriveHealth" not in self._msgs:
            raise DriveError("this protocol (haac.dbc) has no DriveHealth frame", request="DriveHealth")
        health: dict[str, int | str] = self._wait_for("last_health", "DriveHealth", timeout_s)
        return health

    def faults(self, timeout_s: float = 0.0) -> Fault | None:
        """The drive's latched fault: the newest DriveFault (it repeats with every heartbeat), or None.

        Parameters
        ----------
        timeout_s : float, default 0
            Read the bus this long first (e.g. 0.2 s: two heartbeats).
        """
        end = time.monotonic() + timeout_s
        while time.monotonic() < end and self._receive(end - time.monotonic()):
            pass
        return self.last_fault

    # ---- context manager -----------------------------------------------------------------

    def __enter__(self) -> Drive:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        """Disable the drive, whatever happened; a failure to do so is raised unless another error is."""
        try:
            self.disable()
        except DriveError as e:
            if exc is None and e.result != "EState":  # EState: it was not running (IDLE or FAULT)
                raise

