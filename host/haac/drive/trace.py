"""The drive's trace over the DBC protocol: set it up, capture, read it out, decode it.

The frames are TraceChannel, TraceTrigger, TraceArm, TraceRead, TraceAck and TraceData of
haac.dbc; the readout's layout is docs/trace.md's. Names are checked against the DBC and the
dictionary (haac.proto.trace) before anything is sent. `Drive.trace` is the short way.
"""

from __future__ import annotations

import functools
import json
import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from haac.errors import HaacError, UsageError
from haac.proto import trace as sources
from haac.proto.codec import value_table

if TYPE_CHECKING:
    from haac.drive.device import Drive

MAGIC = 0x43525448
HEADER_WORDS = 10
MAX_CHANNELS = 8
# the value tables of the trace messages (firmware/proto/haac.dbc)
REQUEST = value_table("TraceAck", "Request")
CMD = value_table("TraceArm", "Cmd")
KINDS = {name.lower(): v for name, v in value_table("TraceTrigger", "Kind").items()}
DIRECTIONS = {name.lower(): v for name, v in value_table("TraceTrigger", "Direction").items()}
STATES = tuple(name for name, _ in sorted(value_table("TraceAck", "State").items(), key=lambda kv: kv[1]))
BUFFERS = {"capture": value_table("TraceRead", "Buffer")["Capture"],
           "post-mortem": value_table("TraceRead", "Buffer")["PostMortem"]}
_TYPES = ("f32", "i32", "u32")
_WINDOW_FRAMES = 255
_DATA_BYTES = 7


class TraceError(HaacError):
    """The drive refused a trace request or did not answer it (exit 2, as a bad argument)."""

    exit_code = 2


@dataclass(frozen=True)
class Trigger:
    """A capture's trigger.

    Attributes
    ----------
    kind : {"immediate", "level", "edge", "fault", "emcy", "sync"}
    channel : str or None
        The channel a level or edge trigger watches (one of the captured ones).
    direction : {"rising", "falling", "either"}
    level : float
        Physical level (level, edge) or the SYNC counter / sensor Seq value (sync).
    """

    kind: str = "immediate"
    channel: str | None = None
    direction: str = "rising"
    level: float = 0.0


def parse_trigger(spec: str) -> Trigger:
    """A trigger from its command-line form.

    Parameters
    ----------
    spec : str
        ``immediate``, ``fault``, ``emcy``, ``sync:N``, or ``level|edge:CHANNEL:DIRECTION:LEVEL``
        (``edge:S1:rising:0.01``; a level trigger is ``rising`` (at or above) or ``falling``).

    Returns
    -------
    Trigger

    Raises
    ------
    UsageError
        A spec that does not parse.
    """
    parts = spec.split(":")
    kind = parts[0].strip().lower()
    try:
        if kind in ("immediate", "fault", "emcy") and len(parts) == 1:
            return Trigger(kind)
        if kind == "sync" and len(parts) == 2:
            return Trigger(kind, level=float(int(parts[1], 0)))
        if kind in ("level", "edge") and len(parts) == 4 and parts[2] in DIRECTIONS:
            if kind == "level" and parts[2] == "either":
                raise UsageError(f"trigger {spec!r}: a level trigger is rising or falling")
            return Trigger(kind, parts[1], parts[2], float(parts[3]))
    except ValueError:
        pass
    raise UsageError(f"trigger {spec!r}: expected immediate, fault, emcy, sync:N or "
                     "level|edge:CHANNEL:rising|falling|either:LEVEL")


def _raw(value: float, src: sources.Source) -> int:
    """The raw 32-bit word of physical `value` in `src`'s type and scale."""
    x = value / src.scale
    if src.type == "f32":
        return int(struct.unpack("<I", struct.pack("<f", x))[0])
    return int(round(x)) & 0xFFFFFFFF


@dataclass
class Trace:
    """A capture (or the post-mortem record) read from the drive.

    Attributes
    ----------
    columns : list of str
        Column names: the channels (``name`` or ``name.min`` / ``name.max`` in min/max mode).
    values : numpy.ndarray
        Physical values, one row per record.
    raw : numpy.ndarray
        The raw 32-bit words (uint32), the same shape.
    trigger_index : int or None
        The trigger's record.
    t_s : numpy.ndarray
        Time of each record relative to the trigger's (or the first) record, s.
    header : dict
        The readout's header (docs/trace.md).
    """

    columns: list[str]
    values: np.ndarray
    raw: np.ndarray
    trigger_index: int | None
    t_s: np.ndarray
    header: dict[str, Any] = field(default_factory=dict)

    def write(self, out: str | Path, plot: bool = True) -> list[Path]:
        """Write trace.csv, trace.json, trace.parquet, trace.html and (with `plot`) trace.png into `out`.

        Parameters
        ----------
        out : str or pathlib.Path
            An existing directory.
        plot : bool, default True
            Also the figure.

        Returns
        -------
        list of pathlib.Path
            The files written.
        """
        import pyarrow as pa
        import pyarrow.parquet as pq

        out = Path(out)
        cols = {"t_s": self.t_s, **{c: self.values[:, i] for i, c in enumerate(self.columns)}}
        trig = np.zeros(len(self.t_s), dtype=bool)
        if self.trigger_index is not None:
            trig[self.trigger_index] = True
        cols["trigger"] = trig
        paths = [out / "trace.csv", out / "trace.json", out / "trace.parquet"]
        with open(paths[0], "w", encoding="utf-8") as f:
            f.write(",".join(cols) + "\n")
            for r in range(len(self.t_s)):
                f.write(",".join(repr(float(v[r])) if k != "trigger" else str(int(v[r])) for k, v in cols.items())
                        + "\n")
        doc = {"header": self.header, "columns": self.columns, "trigger_index": self.trigger_index,
               "t_s": self.t_s.tolist(), "values": {c: self.values[:, i].tolist() for i, c in enumerate(self.columns)},
               "raw": {c: self.raw[:, i].tolist() for i, c in enumerate(self.columns)}}
        paths[1].write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
        pq.write_table(pa.table(cols), paths[2])
        from haac.drive import trace_html

        paths.append(out / "trace.html")
        paths[-1].write_text(trace_html.render(self), encoding="utf-8")
        if plot:
            paths.append(self.plot(out / "trace.png"))
        return paths

    def plot(self, path: str | Path) -> Path:
        """A figure of every channel against time, the trigger marked, into `path` (PNG)."""
        from matplotlib.figure import Figure

        n = len(self.columns)
        fig = Figure(figsize=(8, 1.6 + 1.4 * n))
        axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
        for i, (ax, c) in enumerate(zip(axes, self.columns)):
            ax.plot(self.t_s * 1e3, self.values[:, i], lw=0.9)
            ax.set_ylabel(c, fontsize=8)
            if self.trigger_index is not None:
                ax.axvline(self.t_s[self.trigger_index] * 1e3, color="r", lw=0.8, ls="--")
        axes[-1].set_xlabel("t - t(trigger), ms")
        kind = "post-mortem record" if self.header.get("post_mortem") else "trace"
        fig.suptitle(f"{kind}: {len(self.t_s)} records, decimation {self.header.get('decimation')}", fontsize=9)
        fig.tight_layout()
        fig.savefig(path, dpi=100)
        return Path(path)


def decode(buf: bytes) -> Trace:
    """Decode a readout (docs/trace.md's layout).

    Parameters
    ----------
    buf : bytes
        The whole readout, header and records.

    Returns
    -------
    Trace

    Raises
    ------
    TraceError
        Not a readout of this version, or truncated.
    """
    if len(buf) < 4 * HEADER_WORDS or len(buf) % 4:
        raise TraceError(f"trace readout of {len(buf)} bytes: too short")
    w = np.frombuffer(buf, dtype="<u4")
    if int(w[0]) != MAGIC or int(w[1]) & 0xFF != 1:
        raise TraceError("trace readout: not a version-1 trace (magic or version)")
    n = (int(w[1]) >> 8) & 0xFF
    mode = (int(w[1]) >> 16) & 0xFF
    flags = int(w[1]) >> 24
    records = int(w[3])
    per = n * (2 if mode == 1 else 1)
    hw = HEADER_WORDS + 3 * n
    if len(w) != hw + records * per:
        raise TraceError(f"trace readout: {len(w)} words, the header says {hw + records * per}")
    chans: list[tuple[str, str, float]] = []
    for c in range(n):
        src, typ_id, scale_w = (int(x) for x in w[HEADER_WORDS + 3 * c:HEADER_WORDS + 3 * c + 3])
        s = sources.by_id(src)
        scale_f = float(np.frombuffer(struct.pack("<I", scale_w), dtype="<f4")[0])
        chans.append((s.name if s is not None else f"0x{src:X}", _TYPES[typ_id] if typ_id < 3 else "u32", scale_f))
    raw = w[hw:].reshape(records, per).copy() if records else np.zeros((0, per), dtype=np.uint32)
    columns: list[str] = []
    values = np.zeros(raw.shape, dtype=float)
    for c, (name, typ, scale) in enumerate(chans):
        idx = [2 * c, 2 * c + 1] if mode == 1 else [c]
        columns.extend([f"{name}.min", f"{name}.max"] if mode == 1 else [name])
        for j in idx:
            col = raw[:, j]
            x = col.view("<f4") if typ == "f32" else (col.view("<i4") if typ == "i32" else col)
            values[:, j] = x.astype(float) * scale
    trig = int(w[4])
    trigger_index = None if trig == 0xFFFFFFFF else trig
    period_s = int(w[6]) * 1e-6
    dec = int(w[2])
    ref = trigger_index if trigger_index is not None else 0
    t_s = (np.arange(records) - ref) * dec * period_s
    header = {"channels": [{"name": a, "type": b, "scale": s} for a, b, s in chans], "mode": ("sample", "minmax")[mode],
              "post_mortem": bool(flags & 1), "ended_early": bool(flags & 2), "triggered": bool(flags & 4),
              "decimation": dec, "records": records, "trigger_index": trigger_index, "period_us": int(w[6]),
              "trigger_word": int(w[5]), "trigger_step": int(w[7]), "trigger_phase": int(w[8]), "level_raw": int(w[9])}
    if flags & 1:
        header["fault"] = int(w[5]) >> 24
    return Trace(columns, values, raw, trigger_index, t_s, header)


def plan(channels: Sequence[str], trigger: Trigger, pre_pct: int, decimation: int) -> tuple[list[sources.Source], int, int]:
    """The checks of a setup before anything is sent (both protocols).

    Parameters
    ----------
    channels : sequence of str
        1..8 names (haac.proto.trace.resolve).
    trigger : Trigger
        Its channel, for a level or edge trigger, must be among `channels`.
    pre_pct : int
        Pre-trigger part, 0..100 %.
    decimation : int
        Control steps per record, 1..65535.

    Returns
    -------
    tuple of (list of haac.proto.trace.Source, int, int)
        The channels' sources, the trigger's slot and its raw level word.

    Raises
    ------
    UsageError
        An unknown name, too many channels, a trigger on a channel not captured, a bad range.
    """
    if not 1 <= len(channels) <= MAX_CHANNELS:
        raise UsageError(f"{len(channels)} channels: the trace takes 1..{MAX_CHANNELS}")
    try:
        srcs = [sources.resolve(c) for c in channels]
    except sources.UnknownSource as e:
        raise UsageError(str(e)) from None
    names = [s.name for s in srcs]
    slot = 0
    if trigger.kind in ("level", "edge"):
        try:
            tsrc = sources.resolve(trigger.channel or "")
        except sources.UnknownSource as e:
            raise UsageError(f"trigger: {e}") from None
        if tsrc.name not in names:
            raise UsageError(f"trigger on {trigger.channel!r}, which is not among the channels ({', '.join(names)})")
        slot = names.index(tsrc.name)
        level = _raw(trigger.level, tsrc)
    else:
        level = int(trigger.level) & 0xFFFFFFFF
    if not 0 <= pre_pct <= 100:
        raise UsageError(f"pre-trigger {pre_pct} %: expected 0..100")
    if not 1 <= decimation <= 65535:
        raise UsageError(f"decimation {decimation}: expected 1..65535")
    return srcs, slot, level


# the readout's DOMAIN objects in the CANopen dictionary (firmware/proto/haac_od.toml)
OD_INDEX = 0x2009
OD_SUBS = {"capture": 1, "post-mortem": 2}
_ABORTS = {0x08000022: "EState (a capture is running)", 0x08000024: "EInval (nothing to read)"}


def read_canopen(sdo: Any, buffer: str = "capture", block: bool = True) -> bytes:
    """The readout of `buffer` from a CANopen drive: an SDO upload of its DOMAIN object.

    Parameters
    ----------
    sdo : canopen.sdo.SdoClient
        The drive's SDO client (``canopen.RemoteNode(...).sdo``): the canopen package reads it.
    buffer : {"capture", "post-mortem"}, default "capture"
        What to read: object 0x2009 sub 1 or sub 2.
    block : bool, default True
        SDO block upload (else segmented).

    Returns
    -------
    bytes
        The readout, the same bytes as `TraceClient.read`'s (`decode` reads it).

    Raises
    ------
    TraceError
        The drive aborted the upload (a capture still running, nothing to read) or did not answer.
    """
    import canopen

    try:
        with sdo.open(OD_INDEX, OD_SUBS[buffer], "rb", block_transfer=block) as f:
            return bytes(f.read())
    except canopen.SdoAbortedError as e:
        why = _ABORTS.get(e.code, f"SDO abort 0x{e.code:08X}")
        raise TraceError(f"drive refused the {buffer} readout (0x{OD_INDEX:04X} sub {OD_SUBS[buffer]}): {why}") from None
    except canopen.SdoCommunicationError as e:
        raise TraceError(f"no answer to the {buffer} readout (0x{OD_INDEX:04X} sub {OD_SUBS[buffer]}): {e}") from None


# the setup object (0x200A) by sub-index, as firmware/proto/haac_od.toml numbers them
SETUP_INDEX = 0x200A
SETUP_SUB = {"source": 1, "trigger": 9, "trigger_channel": 10, "direction": 11, "level": 12, "channels": 13,
             "mode": 14, "pre_pct": 15, "decimation": 16, "command": 17, "state": 18, "records": 19}
_SETUP_ABORTS = {0x08000022: "EState (a capture is running)", 0x06090030: "EInval (a value the drive does not take)",
                 0x06060000: "EUnsupported (not a number in RAM, or no SYNC counter)"}


def _sdo(sdo: Any, sub: int, what: str, value: int | None = None) -> int:
    """Write `value` to 0x200A `sub` (None: read it), with the drive's refusal as a TraceError."""
    import canopen

    try:
        if value is None:
            return int(sdo[SETUP_INDEX][sub].raw)
        sdo[SETUP_INDEX][sub].raw = value
        return value
    except canopen.SdoAbortedError as e:
        why = _SETUP_ABORTS.get(e.code, f"SDO abort 0x{e.code:08X}")
        raise TraceError(f"drive refused {what} (0x{SETUP_INDEX:04X} sub {sub}): {why}") from None
    except canopen.SdoCommunicationError as e:
        raise TraceError(f"no answer to {what} (0x{SETUP_INDEX:04X} sub {sub}): {e}") from None


def setup_canopen(sdo: Any, channels: Sequence[str], trigger: Trigger = Trigger(), pre_pct: int = 0,
                  decimation: int = 1, minmax: bool = False) -> list[sources.Source]:
    """Check the names, then write the setup to a CANopen drive's 0x200A and arm it.

    Parameters
    ----------
    sdo : canopen.sdo.SdoClient
        The drive's SDO client (the canopen package writes every sub-index).
    channels : sequence of str
        1..8 names (haac.proto.trace.resolve: telemetry signals, dictionary objects, ``k``).
    trigger : Trigger
        The capture's trigger.
    pre_pct : int, default 0
        Pre-trigger part, 0..100 %.
    decimation : int, default 1
        One record per `decimation` control steps (1..65535).
    minmax : bool, default False
        Each record the min and max of the bin.

    Returns
    -------
    list of haac.proto.trace.Source
        The channels' sources.

    Raises
    ------
    UsageError
        As `plan` (nothing is sent then).
    TraceError
        The drive aborted a write (the abort named) or did not answer.
    """
    srcs, slot, level = plan(channels, trigger, pre_pct, decimation)
    for i, src in enumerate(srcs):
        _sdo(sdo, SETUP_SUB["source"] + i, f"channel {i} = {src.name}", src.id)
    _sdo(sdo, SETUP_SUB["trigger"], f"trigger {trigger.kind}", KINDS[trigger.kind])
    _sdo(sdo, SETUP_SUB["trigger_channel"], "the trigger's channel", slot)
    _sdo(sdo, SETUP_SUB["direction"], "the trigger's direction", DIRECTIONS[trigger.direction])
    _sdo(sdo, SETUP_SUB["level"], "the trigger's level", level)
    _sdo(sdo, SETUP_SUB["channels"], "the channels", len(srcs))
    _sdo(sdo, SETUP_SUB["mode"], "the mode", int(minmax))
    _sdo(sdo, SETUP_SUB["pre_pct"], "the pre-trigger", pre_pct)
    _sdo(sdo, SETUP_SUB["decimation"], "the decimation", decimation)
    _sdo(sdo, SETUP_SUB["command"], "arm", CMD["Arm"])
    return srcs


def status_canopen(sdo: Any) -> tuple[str, int]:
    """A CANopen drive's capture: its state (Idle, Armed, Triggered, Done) and records (0x200A subs 18, 19).

    Parameters
    ----------
    sdo : canopen.sdo.SdoClient
        The drive's SDO client.

    Returns
    -------
    tuple of (str, int)
        The state's name and the records held.
    """
    state = _sdo(sdo, SETUP_SUB["state"], "the capture's state")
    return STATES[state] if state < len(STATES) else str(state), _sdo(sdo, SETUP_SUB["records"], "the records")


def wait_canopen(sdo: Any, timeout_s: float, poll_s: float = 0.05) -> None:
    """Until a CANopen drive's capture is Done (its master steps it meanwhile).

    Parameters
    ----------
    sdo : canopen.sdo.SdoClient
        The drive's SDO client.
    timeout_s : float
        Give up after this long, s.
    poll_s : float, default 0.05
        Between two reads of the state, s.

    Raises
    ------
    TraceError
        Not done within `timeout_s`, or the capture went Idle (it took nothing).
    """
    import time

    end = time.monotonic() + timeout_s
    while True:
        state, _ = status_canopen(sdo)
        if state == "Done":
            return
        if state == "Idle":
            raise TraceError("the capture ended with nothing taken (the drive left RUN)")
        if time.monotonic() > end:
            raise TraceError(f"the capture is {state}, not done, after {timeout_s:g} s (is the drive stepped?)")
        time.sleep(poll_s)


class TraceClient:
    """The trace of one drive, over a `Drive`'s bus.

    Parameters
    ----------
    drive : haac.drive.Drive
        The drive; its reader files TraceAck and TraceData frames for this client.
    """

    def __init__(self, drive: Drive) -> None:
        self.drive = drive

    def _ack(self, request: str, send: Callable[[], None], what: str) -> dict[str, Any]:
        d = self.drive
        d._catch_up()  # the answer must find room in the bus's receive queue
        d._trace_in.clear()
        send()
        got: list[dict[str, Any]] = []

        def answered() -> bool:
            while d._trace_in and not got:
                name, v = d._trace_in.popleft()
                if name == "TraceAck" and int(v["Request"]) == REQUEST[request]:
                    got.append(v)
            return bool(got)

        if not d._until(answered, d.timeout_s):
            raise TraceError(f"no TraceAck from the drive for {what} within {d.timeout_s:g} s (an image "
                             "without the trace, or no drive)")
        v = got[0]
        if int(v["Result"]) != 0:
            refusal = d._name("TraceAck", "Result", int(v["Result"]))
            state = STATES[int(v["State"])] if int(v["State"]) < 4 else str(v["State"])
            raise TraceError(f"drive refused {what}: {refusal} ({int(v['Result'])}), capture {state}")
        return v

    def setup(self, channels: Sequence[str], trigger: Trigger = Trigger(), pre_pct: int = 0, decimation: int = 1,
              minmax: bool = False) -> list[sources.Source]:
        """Check the names, then send the channels, the trigger and the arm.

        Parameters
        ----------
        channels : sequence of str
            1..8 names (haac.proto.trace.resolve: telemetry signals, dictionary objects, ``k``).
        trigger : Trigger
        pre_pct : int, default 0
            Pre-trigger part, 0..100 %.
        decimation : int, default 1
            One record per `decimation` control steps (1..65535).
        minmax : bool, default False
            Each record the min and max of the bin.

        Returns
        -------
        list of haac.proto.trace.Source
            The channels' sources.

        Raises
        ------
        UsageError
            An unknown name, too many channels, a trigger on a channel not captured, a bad range
            (nothing is sent then).
        TraceError
            The drive refused a request.
        """
        srcs, slot, level = plan(channels, trigger, pre_pct, decimation)
        d = self.drive
        for i, s in enumerate(srcs):
            frame = d._encode("TraceChannel", Slot=i, Source=s.id)
            self._ack("Channel", functools.partial(d._send, "TraceChannel", frame), f"channel {i} = {s.name}")
        self._ack("Trigger", lambda: d._send("TraceTrigger", d._encode(
            "TraceTrigger", Kind=KINDS[trigger.kind], Channel=slot, Direction=DIRECTIONS[trigger.direction],
            Level=level)), f"trigger {trigger.kind}")
        self._ack("Arm", lambda: d._send("TraceArm", d._encode(
            "TraceArm", Cmd=CMD["Arm"], Channels=len(srcs), Mode=int(minmax), PrePct=pre_pct,
            Decimation=decimation)), "arm")
        return srcs

    def _cmd(self, name: str) -> dict[str, Any]:
        d = self.drive
        return self._ack(name, lambda: d._send("TraceArm", d._encode("TraceArm", Cmd=CMD[name], Channels=0, Mode=0,
                                                                      PrePct=0, Decimation=0)), name)

    def status(self) -> tuple[str, int, int]:
        """The capture's state, its records, and the fault of a held post-mortem record (0: none)."""
        v = self._cmd("Status")
        return STATES[int(v["State"])], int(v["Value"]), int(v["PostMortem"])

    def stop(self) -> None:
        """End the running capture with what it took."""
        self._cmd("Stop")

    def clear_post_mortem(self) -> None:
        """Drop the held post-mortem record: the drive records again."""
        self._cmd("ClearPostMortem")

    def read(self, buffer: str = "capture", retries: int = 3) -> bytes:
        """The whole readout of `buffer`, window by window.

        Parameters
        ----------
        buffer : {"capture", "post-mortem"}, default "capture"
            What to read.
        retries : int, default 3
            Windows with lost frames tolerated in a row.

        Returns
        -------
        bytes
            The readout (docs/trace.md's layout; `decode` reads it).

        Raises
        ------
        TraceError
            Refused (a capture still running: EState; nothing to read: EInval) or frames lost
            more than `retries` times in a row.
        """
        d = self.drive
        out = bytearray()
        size: int | None = None
        failures = 0
        while size is None or len(out) < size:
            offset = len(out)
            v = self._ack("Read", lambda: d._send("TraceRead", d._encode(
                "TraceRead", Buffer=BUFFERS[buffer], Frames=_WINDOW_FRAMES, Offset=offset)),
                f"read {buffer} at {offset}")
            size = int(v["Value"])
            want = min(_WINDOW_FRAMES, -(-(size - offset) // _DATA_BYTES))
            got: dict[int, bytes] = {}

            def complete() -> bool:
                while d._trace_in:
                    name, data = d._trace_in.popleft()
                    if name == "TraceData":
                        got[int(data[0])] = bytes(data[1:8])
                return len(got) >= want

            d._until(complete, d.timeout_s)
            n = 0
            while n in got:
                out += got[n]
                n += 1
            if n < want:
                failures += 1
                if failures > retries:
                    raise TraceError(f"trace readout: frames lost at byte {len(out)} of {size}")
            else:
                failures = 0
            del out[size:]
        return bytes(out)

    def wait_done(self, step: Callable[[], None] | None = None, timeout_steps: int = 1_000_000) -> None:
        """Until the capture is Done: `step()` between status polls (the host's control steps in
        lockstep), or the bus's own pace.

        Parameters
        ----------
        step : callable, optional
            One control step of the host (lockstep); None: the drive steps on its own.
        timeout_steps : int, default 1000000
            Calls (or status polls) before giving up.

        Raises
        ------
        TraceError
            Not done after `timeout_steps` calls of `step`, or the capture went Idle (it took nothing).
        """
        for i in range(timeout_steps):
            if step is not None:
                step()
            if step is None or i % 64 == 63:
                state, _, _ = self.status()
                if state == "Done":
                    return
                if state == "Idle":
                    raise TraceError("the capture ended with nothing taken (the drive left RUN)")
        raise TraceError(f"the capture did not end within {timeout_steps} steps")
