"""The monitor's state: every drive on one bus, decoded through the DBC, as the live view shows it.

`Monitor` reads a python-can bus in a thread of its own. Each frame a drive sends (any node
1..NodeIdMax of haac.dbc's layout) is decoded with cantools (haac.proto.codec): Heartbeat and
DriveFault give the state and fault, DriveHealth the health counters, TelemStatus the
validation drops, and the telemetry frames and Torque the plottable signals, kept for the last
`window_s` seconds with the host's receive time. Parameters are read and written by name with
ParamGet / ParamSet and their Ack, as `haac.drive.Drive` does; a refusal is returned with its
name from Ack.Result. `Recorder` keeps every decoded frame while recording (haac.monitor.record
writes it). docs/monitor.md describes the whole.
"""

from __future__ import annotations

import collections
import itertools
import re
import threading
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import can
from cantools.database.can import Database, Message

from haac.proto import layout, telemetry_table
from haac.proto.codec import decode, load_db

# messages whose signals are plotted (telemetry of one step, and its torque)
PLOT_MESSAGES = tuple(name for name, _, _ in telemetry_table.FRAMES) + ("Torque",)
# plotted signals that are not numbers to draw (sequence counters, value tables)
_NOT_PLOTTED = {"Seq", "State", "FaultCode", "Controller", "Numeric"}
_ACK_PARAM_SET, _ACK_PARAM_GET = 241, 243  # Ack.Cmd of a ParamSet / ParamGet (haac.dbc's value table)
_HISTORY_MAX = 200_000  # samples kept (every node, every plotted frame): > 10 s of 2 drives at 800 Hz


def _snake(name: str) -> str:
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower()


@dataclass
class NodeView:
    """What is known of one drive on the bus.

    Attributes
    ----------
    node : int
        Its node-ID.
    state, fault, controller, numeric : str or None
        From its newest Heartbeat (DBC value-table names).
    uptime_ms : int or None
        From its newest Heartbeat.
    fault_count, fault_detail : int or None
        From its newest DriveFault.
    health : dict
        Its newest DriveHealth, signal by signal (CanState by name).
    rx_bad : int or None
        TelemStatus.RxBadCount: frames it dropped by validation.
    frames : int
        Frames received from it.
    last_seen_s : float
        Monitor time of its newest frame.
    """

    node: int
    state: str | None = None
    fault: str | None = None
    controller: str | None = None
    numeric: str | None = None
    uptime_ms: int | None = None
    fault_count: int | None = None
    fault_detail: int | None = None
    health: dict[str, int | str] = field(default_factory=dict)
    rx_bad: int | None = None
    frames: int = 0
    last_seen_s: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        """The view as plain JSON-able data."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class ParamResult:
    """The answer to a parameter read or write.

    Attributes
    ----------
    ok : bool
        The drive acknowledged it (Ack.Result Ok).
    node : int
    name : str
        The parameter's DBC name.
    index : int
    value : float or None
        The drive's value (its read-back for a write), when ok.
    result : str
        Ack.Result's name ("Ok", "ERange", "EState", ...), "Timeout" without an answer,
        "Unknown" for a name the DBC lacks, "Invalid" for a value outside ParamSet's range.
    state : str or None
        The drive's state in the Ack.
    message : str
        One line for a person.
    """

    ok: bool
    node: int
    name: str
    index: int
    value: float | None
    result: str
    state: str | None
    message: str


class Recorder:
    """Every decoded frame while recording: ``(t_s, node, message, {signal: value})``."""

    def __init__(self) -> None:
        self.rows: list[tuple[float, int, str, dict[str, float]]] = []
        self.started_s: float | None = None
        self.lock = threading.Lock()

    @property
    def on(self) -> bool:
        """Recording now."""
        return self.started_s is not None

    def start(self, t_s: float) -> None:
        """Start a new recording at monitor time `t_s` (what was kept is dropped)."""
        with self.lock:
            self.rows = []
            self.started_s = t_s

    def add(self, t_s: float, node: int, message: str, values: dict[str, float]) -> None:
        """Keep one frame (when recording).

        Parameters
        ----------
        t_s : float
            When it was received, monitor time, s.
        node : int
            The drive's node-ID.
        message : str
            The DBC message's name.
        values : dict of str to float
            Its decoded signals.
        """
        if self.started_s is not None:
            with self.lock:
                self.rows.append((t_s, node, message, values))

    def stop(self) -> list[tuple[float, int, str, dict[str, float]]]:
        """Stop; the frames recorded."""
        with self.lock:
            rows, self.rows, self.started_s = self.rows, [], None
        return rows


class Monitor:
    """Every drive on a python-can bus: states, faults, health, signals, parameters.

    Parameters
    ----------
    bus : can.BusABC
        The bus (the Monitor does not own it; `close` stops reading it).
    nodes : iterable of int, optional
        Only these node-IDs; by default every node of the DBC's layout that sends.
    window_s : float, default 10
        How long the signals are kept.
    timeout_s : float, default 1
        How long a parameter request waits for its Ack.
    db : cantools.database.can.Database, optional
        The CAN database; by default the package's haac.dbc.
    """

    def __init__(self, bus: can.BusABC, nodes: Iterable[int] | None = None, window_s: float = 10.0,
                 timeout_s: float = 1.0, db: Database | None = None) -> None:
        self.bus = bus
        self.db = db if db is not None else load_db()
        self.window_s = window_s
        self.timeout_s = timeout_s
        self.t0 = time.monotonic()
        self._msgs: dict[str, Message] = {m.name: m for m in self.db.messages}
        stride = layout.node_stride(self.db)
        wanted = sorted(set(nodes)) if nodes is not None else list(range(1, layout.node_max(self.db) + 1))
        for n in wanted:
            layout.check_node(n, self.db)
        self.wanted = wanted
        # frame id -> (node, message) for every frame a drive sends, of every wanted node
        self._rx: dict[int, tuple[int, Message]] = {}
        self._tx: dict[int, dict[str, int]] = {}
        for n in wanted:
            self._tx[n] = {m.name: layout.message_id(m, n, stride) for m in self.db.messages}
            for m in self.db.messages:
                if "Drive" in m.senders:
                    self._rx[layout.message_id(m, n, stride)] = (n, m)
        self._params = self._table("ParamSet", "ParamId")
        self.signals: list[dict[str, str]] = [
            {"name": s.name, "message": name, "unit": s.unit or ""}
            for name in PLOT_MESSAGES if name in self._msgs
            for s in self._msgs[name].signals if s.name not in _NOT_PLOTTED]
        self._plotted = {(d["message"], d["name"]) for d in self.signals}
        self.nodes: dict[int, NodeView] = {}
        # (seq, t_s, node, {signal: value}) of the plotted frames
        self.history: collections.deque[tuple[int, float, int, dict[str, float]]] = collections.deque(
            maxlen=_HISTORY_MAX)
        self._seq = itertools.count(1)
        self.last_seq = 0
        self.recorder = Recorder()
        self.frames = 0
        self.lock = threading.Lock()
        self._acks: dict[int, collections.deque[dict[str, float]]] = collections.defaultdict(
            lambda: collections.deque(maxlen=64))
        self._ack_cv = threading.Condition()
        self._request_locks: dict[int, threading.Lock] = collections.defaultdict(threading.Lock)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="haac-monitor-bus", daemon=True)

    # ---- value tables ----------------------------------------------------------------

    def _table(self, message: str, signal: str) -> dict[str, int]:
        choices: Mapping[int, object] = self._msgs[message].get_signal_by_name(signal).choices or {}
        return {str(name): int(value) for value, name in choices.items()}

    def _name(self, message: str, signal: str, value: float) -> str:
        choices: Mapping[int, object] = self._msgs[message].get_signal_by_name(signal).choices or {}
        return str(choices.get(int(value), int(value)))

    def parameter_names(self) -> list[str]:
        """The parameters of haac.dbc (ParamSet.ParamId's value table)."""
        return list(self._params)

    def now(self) -> float:
        """Monitor time, s (0 at its start)."""
        return time.monotonic() - self.t0

    # ---- the bus -----------------------------------------------------------------------

    def start(self) -> Monitor:
        """Start reading the bus; returns self."""
        self._thread.start()
        return self

    def close(self) -> None:
        """Stop reading the bus (the bus stays open)."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                msg = self.bus.recv(timeout=0.05)
            except can.CanError:
                time.sleep(0.05)
                continue
            if msg is None or msg.is_extended_id or msg.is_remote_frame or msg.is_error_frame:
                continue
            self.file(msg.arbitration_id, bytes(msg.data), self.now())

    def file(self, fid: int, data: bytes, t_s: float) -> bool:
        """Decode one frame received at monitor time `t_s` and update the views.

        Parameters
        ----------
        fid : int
            Its identifier.
        data : bytes
            Its payload.
        t_s : float
            When it was received (monitor time).

        Returns
        -------
        bool
            It was a frame of a drive (of a wanted node).
        """
        hit = self._rx.get(fid)
        if hit is None:
            return False
        node, m = hit
        if len(data) != m.length:
            return False
        try:
            v = decode(m, data)
        except Exception:  # noqa: BLE001 - a payload cantools cannot decode is skipped
            return False
        name = m.name
        with self.lock:
            self.frames += 1
            view = self.nodes.get(node)
            if view is None:
                view = self.nodes[node] = NodeView(node)
            view.frames += 1
            view.last_seen_s = t_s
            if name == "Heartbeat":
                view.state = self._name(name, "State", v["State"])
                view.fault = self._name(name, "FaultCode", v["FaultCode"])
                view.controller = self._name(name, "Controller", v["Controller"])
                view.numeric = self._name(name, "Numeric", v["Numeric"])
                view.uptime_ms = int(v["UptimeMs"])
            elif name == "DriveFault":
                view.fault = self._name(name, "FaultCode", v["FaultCode"])
                view.fault_count = int(v["FaultCount"])
                view.fault_detail = int(v["Detail"])
            elif name == "DriveHealth":
                view.health = {k: (self._name(name, k, x) if k == "CanState" else int(x)) for k, x in v.items()}
            elif name == "TelemStatus":
                view.rx_bad = int(v["RxBadCount"])
                view.state = self._name(name, "State", v["State"])
            if name in PLOT_MESSAGES:
                values = {k: x for k, x in v.items() if (name, k) in self._plotted}
                seq = next(self._seq)
                self.history.append((seq, t_s, node, values))
                self.last_seq = seq
        if name == "Ack":
            with self._ack_cv:
                self._acks[node].append(v)
                self._ack_cv.notify_all()
        self.recorder.add(t_s, node, name, v)
        return True

    # ---- views ------------------------------------------------------------------------

    def status(self) -> dict[str, Any]:
        """Every drive seen, its view as plain data, by node-ID (as a string key, for JSON)."""
        with self.lock:
            return {str(n): self.nodes[n].as_dict() for n in sorted(self.nodes)}

    def samples_since(self, seq: int, wanted: Iterable[str] | None = None,
                      since_s: float | None = None) -> tuple[int, dict[str, dict[str, list[list[float]]]]]:
        """The plotted samples after sequence number `seq`, grouped for the page.

        Parameters
        ----------
        seq : int
            The last sequence number already sent (0: everything kept).
        wanted : iterable of str, optional
            Only these signal names; by default all.
        since_s : float, optional
            Only samples received at or after this monitor time.

        Returns
        -------
        tuple
            The newest sequence number, and ``{node: {signal: [[t_s...], [value...]]}}``.
        """
        keep = set(wanted) if wanted is not None else None
        out: dict[str, dict[str, list[list[float]]]] = {}
        with self.lock:
            last = self.last_seq
            if seq >= last:
                return last, out
            rows = [r for r in itertools.takewhile(lambda r: r[0] > seq, reversed(self.history))]
        for _, t, node, values in reversed(rows):
            if since_s is not None and t < since_s:
                continue
            per = out.setdefault(str(node), {})
            for k, x in values.items():
                if keep is None or k in keep:
                    tv = per.setdefault(k, [[], []])
                    tv[0].append(round(t, 6))
                    tv[1].append(x)
        return last, out

    # ---- parameters -------------------------------------------------------------------

    def _param_id(self, name: str) -> tuple[str, int] | None:
        for dbc_name, pid in self._params.items():
            if name in (dbc_name, _snake(dbc_name)):
                return dbc_name, pid
        return None

    def param(self, node: int, name: str, index: int = 0, value: float | None = None) -> ParamResult:
        """Read (`value` None) or write parameter `name` of drive `node`, and wait for its Ack.

        Parameters
        ----------
        node : int
            The drive's node-ID.
        name : str
            A name of ParamSet.ParamId's value table ("Kf") or its snake-case form.
        index : int, default 0
            Element of a vector parameter.
        value : float, optional
            The value to write; None reads.

        Returns
        -------
        ParamResult
            The drive's answer; a refusal, a missing answer or bad input is one too (``ok`` False).
        """
        what = f"{name}[{index}]" + ("" if value is None else f" = {value:g}")
        hit = self._param_id(name)
        if hit is None:
            return ParamResult(False, node, name, index, None, "Unknown", None,
                               f"unknown parameter {name!r} (haac.dbc's ParamSet.ParamId)")
        dbc_name, pid = hit
        if node not in self._tx:
            return ParamResult(False, node, dbc_name, index, None, "Unknown", None, f"node {node} is not monitored")
        msg_name, cmd = ("ParamGet", _ACK_PARAM_GET) if value is None else ("ParamSet", _ACK_PARAM_SET)
        signals: dict[str, float] = {"ParamId": pid, "Index": index}
        if value is not None:
            signals["Value"] = value
        try:
            data = bytes(self._msgs[msg_name].encode(signals, scaling=True, strict=True))
        except Exception as e:  # noqa: BLE001 - cantools' range and type errors
            return ParamResult(False, node, dbc_name, index, None, "Invalid", None, f"{what}: {e}")
        with self._request_locks[node]:
            with self._ack_cv:
                self._acks[node].clear()
            try:
                self.bus.send(can.Message(arbitration_id=self._tx[node][msg_name], data=data, is_extended_id=False))
            except can.CanError as e:
                return ParamResult(False, node, dbc_name, index, None, "Timeout", None, f"cannot send {msg_name}: {e}")
            end = time.monotonic() + self.timeout_s
            ack = None
            with self._ack_cv:
                while ack is None:
                    q = self._acks[node]
                    while q:
                        a = q.popleft()
                        if int(a["Cmd"]) == cmd and int(a["Arg"]) == pid:
                            ack = a
                            break
                    left = end - time.monotonic()
                    if ack is None:
                        if left <= 0:
                            break
                        self._ack_cv.wait(left)
        if ack is None:
            return ParamResult(False, node, dbc_name, index, None, "Timeout", None,
                               f"node {node}: no Ack for {msg_name} {what} within {self.timeout_s:g} s")
        result = self._name("Ack", "Result", ack["Result"])
        state = self._name("Ack", "State", ack["State"])
        if int(ack["Result"]) != 0:
            return ParamResult(False, node, dbc_name, index, None, result, state,
                               f"node {node} refused {msg_name} {what}: {result} in state {state}")
        got = float(ack["Value"])
        return ParamResult(True, node, dbc_name, index, got, result, state,
                           f"node {node}: Ack {result} for {msg_name} {dbc_name}[{index}], value {got:g} ({state})")
