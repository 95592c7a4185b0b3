"""Write docs/protocol.md from the DBC: message table, signals, bus load.

    python -m haac.proto.doc firmware/proto/haac.dbc docs/protocol.md   (make gen)
"""

from __future__ import annotations

import sys
from pathlib import Path

from cantools.database.can import Database

from haac.proto import busload, od, params, telemetry, telemetry_table
from haac.proto.codec import load_db

BITRATE = 1_000_000

# The telemetry frames (haac.proto.telemetry_table, from firmware/proto/haac_telemetry.toml) at its
# bus-load decimation of 800 Hz control.
TELEMETRY_HZ = 800 / telemetry_table.DECIMATION_BUS_LOAD
TELEMETRY = {name: TELEMETRY_HZ for name, _fid, _length in telemetry_table.FRAMES}
# Default rates (frames per second) in two configurations of the drive.
RATES: dict[str, dict[str, float]] = {
    f"arm2, 800 Hz control, telemetry at {TELEMETRY_HZ:g} Hz": {
        "SensorJ1": 800, "SensorJ2": 800, "Torque": 800, **TELEMETRY, "Heartbeat": 10, "DriveHealth": 10,
    },
    f"rig1, 800 Hz control, accelerometer on, telemetry at {TELEMETRY_HZ:g} Hz": {
        "SensorJ1": 800, "Torque": 800, **TELEMETRY, "Heartbeat": 10, "DriveHealth": 10, "AccelBatch": 800 / 3,
        "AccelStatus": 10, "SegmentInfo": 10,
    },
}
HIL_ONLY: dict[str, float] = {"AccelIn": 800}  # the virtual sensor of the Linux/SIL ports; a real drive reads SPI


def frame_bits(dlc: int, worst_stuffing: bool = True) -> int:
    """Bits of a classic CAN 2.0A frame: 47 + 8 n, plus stuff bits (worst case one
    per 4 bits over the 34 + 8 n bits from SOF to the end of the CRC).

    Parameters
    ----------
    dlc : int
        Payload bytes.
    worst_stuffing : bool, default True
        Count the worst case of stuff bits.
    """
    base = 47 + 8 * dlc
    return base + ((34 + 8 * dlc - 1) // 4 if worst_stuffing else 0)


def load_table(db: Database, rates: dict[str, float]) -> tuple[list[tuple[str, int, int, float, int, float]], float, float]:
    """Per message (name, id, DLC, frames/s, bits/frame, load) and the total load with and without stuffing.

    Parameters
    ----------
    db : cantools.database.can.Database
        The CAN database.
    rates : dict
        Frames per second by message name.
    """
    rows = []
    total = total_nostuff = 0.0
    for name, fps in rates.items():
        m = db.get_message_by_name(name)
        bits = frame_bits(m.length)
        rows.append((name, m.frame_id, m.length, fps, bits, fps * bits / BITRATE))
        total += fps * bits
        total_nostuff += fps * frame_bits(m.length, False)
    return rows, total / BITRATE, total_nostuff / BITRATE


def telemetry_section() -> list[str]:
    """Markdown lines of the telemetry table (firmware/proto/haac_telemetry.toml)."""
    t = telemetry.load()
    column = {(c.message, c.signal): c.name for c in t.columns}
    L = ["## Telemetry", "",
         "Defined once in `firmware/proto/haac_telemetry.toml` (`make gen` generates the drive's send "
         "list, firmware/proto/gen/haac_telem.{h,c}, and the host's table, host/haac/proto/telemetry_table.py). "
         "Every TelemDecimation control steps (StartStream's Value) the drive sends these frames, in this order, "
         "queued before the step's Torque. `result.*` is the step's result (ctrl_result_t), `drive.*` the drive's "
         "state; run.csv records the signals that have a column, after the host's own columns.", "",
         "| # | message | id | signal | from | run.csv |", "|---|---|---|---|---|---|"]
    for i, fr in enumerate(t.frames):
        for j, sig in enumerate(fr.signals):
            src = f"{sig.source}.{sig.field}" + ("" if sig.index is None else f"[{sig.index}]")
            head = f"| {i + 1} | {fr.message} | 0x{fr.frame_id:03X}" if j == 0 else "| | |"
            L.append(f"{head} | {sig.name} | `{src}` | {column.get((fr.message, sig.name), '')} |")
    return L + [""]


def render(db: Database) -> str:
    """docs/protocol.md from the database."""
    L = ["# CAN protocol", "",
         "Generated from `firmware/proto/haac.dbc` by `make gen`; do not edit by hand. "
         "The DBC is the single source: the firmware's pack/unpack code is generated from it "
         "(`make gen`, cantools), the host decodes with cantools, and tests/host/test_protocol.py "
         "checks C, Python and the DBC against each other.", "",
         "Classic CAN 2.0A, 11-bit identifiers, 1 Mbit/s, little-endian signals. The identifiers are node 1's; "
         "other nodes' follow \"Identifiers per node\" below.", "",
         "## Messages", "",
         "| id | name | from | DLC | what |", "|---|---|---|---|---|"]
    for m in sorted(db.messages, key=lambda m: m.frame_id):
        L.append(f"| 0x{m.frame_id:03X} | {m.name} | {', '.join(m.senders)} | {m.length} | "
                 f"{(m.comment or '').replace('|', '/')} |")
    L += ["", "## Signals", ""]
    for m in sorted(db.messages, key=lambda m: m.frame_id):
        L += [f"### 0x{m.frame_id:03X} {m.name}", "",
              "| signal | bits | type | scale | offset | range | unit | values |", "|---|---|---|---|---|---|---|---|"]
        for s in m.signals:
            typ = "float32" if s.is_float else ("int" if s.is_signed else "uint") + str(s.length)
            vals = ", ".join(f"{k} {v}" for k, v in (s.choices or {}).items())
            L.append(f"| {s.name} | {s.start}..{s.start + s.length - 1} | {typ} | {s.scale:g} | {s.offset:g} | "
                     f"{s.minimum:g} .. {s.maximum:g} | {s.unit or ''} | {vals} |")
            if s.comment:
                L.append(f"| | | | | | | | {s.comment} |")
        L.append("")
    L += params.doc_section()
    L += telemetry_section()
    L += ["## Timing", "",
          "- Lockstep (HIL `--mode lockstep`, SIL): the host sends SensorJ1/J2 with Seq = k mod 256; the "
          "drive steps when the set is complete and answers with the telemetry frames (if streaming) and then "
          "Torque with the same Seq. The host advances the plant only after that Torque.",
          "- Realtime: the host sends the set every period on the wall clock; the drive steps on arrival "
          "(sensor sync) or on its own tick (tick sync, newest complete set); a Torque that is not back "
          "within the period is a deadline miss.",
          "- Watchdog: `comm_timeout_periods` ticks of the drive's timer without a complete, valid, new "
          "sensor set put the drive in FAULT(CommTimeout): a zero Torque frame and DriveFault are sent at "
          "once, the fault is latched until ClearFault.",
          "- Heartbeat every 100 ms, DriveHealth with it; DriveFault repeats with it while in FAULT; "
          "AccelStatus with it while sampling.",
          "- Transmit order: a drive whose controller sends its queue by identifier (the MCU port's bxCAN) "
          "puts Torque on the bus before the telemetry queued ahead of it; frames of one identifier keep their "
          "order. SocketCAN and SIL keep the order queued (telemetry, then Torque).", "",
          "## Bus load on a 1 Mbit/s bus", "",
          "Worst-case bit stuffing (one stuff bit per 4 bits of the stuffed region); target at most 50 %.", ""]
    for title, rates in RATES.items():
        rows, load, load0 = load_table(db, rates)
        L += [f"**{title}**", "", "| message | id | DLC | frames/s | bits/frame | load |", "|---|---|---|---|---|---|"]
        for name, fid, dlc, fps, bits, frac in rows:
            L.append(f"| {name} | 0x{fid:03X} | {dlc} | {fps:.1f} | {bits} | {frac * 100:.2f} % |")
        L += [f"| **total** | | | | | **{load * 100:.1f} %** (without stuffing {load0 * 100:.1f} %) |", ""]
    hil = sum(fps * frame_bits(db.get_message_by_name(n).length) for n, fps in HIL_ONLY.items()) / BITRATE
    L += [f"In HIL runs the plant also sends AccelIn (the virtual accelerometer, 800/s): +{hil * 100:.1f} %. "
          "Per-step telemetry (decimation 1, as lockstep runs use on vcan) would add "
          f"{sum(frame_bits(n) for _, _, n in telemetry_table.FRAMES) * 800 / BITRATE * 100:.1f} % at 800 Hz and does not fit a real bus; at 10 kHz "
          f"even the control frames alone need {3 * 10000 * frame_bits(8) / BITRATE * 100:.0f} % of 1 Mbit/s "
          "(the protocol is sized for 800 Hz on classic CAN; faster loops need CAN FD or local sensing).", ""]
    L += busload.section(db, od.load())
    return "\n".join(L)


def main(argv: list[str] | None = None) -> int:
    """``python -m haac.proto.doc DBC OUT.md``; returns the exit status."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print("usage: python -m haac.proto.doc DBC OUT.md", file=sys.stderr)
        return 2
    Path(argv[1]).write_text(render(load_db(argv[0])))
    print(f"wrote {argv[1]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
