"""Bus load of several drives on one 1 Mbit/s classic CAN bus, both protocols.

The frame sets come from their sources: the DBC for the DBC protocol (its
messages and lengths), the object dictionary for CANopen (the lengths of the
default PDO mappings). Worst-case bit stuffing as in docs/protocol.md. Used by
haac.proto.doc for the section "Several drives on one bus".
"""

from __future__ import annotations

from cantools.database.can import Database

from haac.proto import layout
from haac.proto import telemetry_table
from haac.proto.od import Dictionary

BITRATE = 1_000_000
RATES_HZ = (800, 1000, 2000, 4000)
MAX_DRIVES = 8
HEARTBEAT_HZ = 10


def frame_bits(dlc: int, worst_stuffing: bool = True) -> int:
    """Bits of a classic CAN 2.0A frame: 47 + 8 n, plus one stuff bit per 4
    bits of the 34 + 8 n bits from SOF to the end of the CRC (worst case).

    Parameters
    ----------
    dlc : int
        Data bytes, 0..8.
    worst_stuffing : bool
        Count the worst-case stuff bits.
    """
    return 47 + 8 * dlc + ((34 + 8 * dlc - 1) // 4 if worst_stuffing else 0)


def dbc_sets(db: Database, rate_hz: float) -> dict[str, tuple[float, float]]:
    """{configuration: (per drive bits/s, shared bits/s)} of the DBC protocol
    (arm2: both sensor frames, Torque; Heartbeat and DriveHealth if the DBC has it), without and
    with the telemetry frames (haac.proto.telemetry_table) at their bus-load decimation.

    Parameters
    ----------
    db : Database
        The DBC (its message lengths).
    rate_hz : float
        Control rate.
    """
    def bits(name: str) -> int:
        return frame_bits(db.get_message_by_name(name).length)

    slow = [m.name for m in db.messages if m.name in ("Heartbeat", "DriveHealth")]
    cyclic = (bits("SensorJ1") + bits("SensorJ2") + bits("Torque")) * rate_hz
    status = sum(bits(n) for n in slow) * HEARTBEAT_HZ
    telem = sum(bits(name) for name, _fid, _length in telemetry_table.FRAMES)
    telem_hz = rate_hz / telemetry_table.DECIMATION_BUS_LOAD
    return {"DBC": (cyclic + status, 0), f"DBC + telemetry {telem_hz:g} Hz": (cyclic + status + telem * telem_hz, 0)}


def _pdo_bytes(od: Dictionary, base: int, n: int) -> int:
    entries = [e for e in od.entries if e.index == base + n - 1]
    count = entries[0].default
    return sum((e.default & 0xFF) // 8 for e in entries[1:count + 1])


def canopen_sets(od: Dictionary, rate_hz: float) -> dict[str, tuple[float, float]]:
    """{configuration: (per drive bits/s, shared bits/s)} of the CANopen
    cyclic set: the encoder's two PDOs (the drive's RPDO3/4), the drive's
    TPDO2, the master's RPDO2 (target positions), the drive's heartbeat; per
    bus one SYNC per period and the master's heartbeat.

    Parameters
    ----------
    od : Dictionary
        The object dictionary (its default PDO mappings).
    rate_hz : float
        Control rate (SYNC rate).
    """
    enc = frame_bits(_pdo_bytes(od, 0x1600, 3)) + frame_bits(_pdo_bytes(od, 0x1600, 4))
    tpdo2 = frame_bits(_pdo_bytes(od, 0x1A00, 2))
    rpdo2 = frame_bits(_pdo_bytes(od, 0x1600, 2))
    hb = frame_bits(1) * HEARTBEAT_HZ
    shared = frame_bits(0) * rate_hz + hb
    return {
        "CANopen CSP (encoder PDOs, target PDO)": ((enc + tpdo2 + rpdo2) * rate_hz + hb, shared),
        "CANopen CSP without target PDO": ((enc + tpdo2) * rate_hz + hb, shared),
        "CANopen, encoder read by the drive": ((tpdo2 + rpdo2) * rate_hz + hb, shared),
    }


def load(per_drive: float, shared: float, n: int) -> float:
    """The bus load (fraction of BITRATE) of n drives.

    Parameters
    ----------
    per_drive : float
        Bits per second of one drive.
    shared : float
        Bits per second shared by all drives (SYNC, the master's heartbeat).
    n : int
        Number of drives.
    """
    return (shared + n * per_drive) / BITRATE


def largest(per_drive: float, shared: float, limit: float) -> int:
    """The largest n (0..127) whose load is at most limit.

    Parameters
    ----------
    per_drive : float
        Bits per second of one drive.
    shared : float
        Bits per second shared by all drives.
    limit : float
        The largest load, a fraction of BITRATE.
    """
    n = 0
    while n < 127 and load(per_drive, shared, n + 1) <= limit:
        n += 1
    return n


def section(db: Database, od: Dictionary) -> list[str]:
    """Markdown lines of docs/protocol.md: the load per number of drives, the
    largest numbers.

    Parameters
    ----------
    db : Database
        The DBC.
    od : Dictionary
        The object dictionary.
    """
    L = ["## Several drives on one bus", "",
         "Bus load of n arm drives (two joints each) on one 1 Mbit/s bus, worst-case bit stuffing, in % of "
         "the bit rate; computed from the DBC's message lengths and the CANopen dictionary's default PDO "
         "mappings (host/haac/proto/busload.py). CANopen shares one SYNC per period and the master's "
         "heartbeat among the drives; its encoder PDOs are the HIL plant's (a drive that reads its encoder "
         "itself sends none: last column).", ""]
    sets_800 = {**dbc_sets(db, 800), **canopen_sets(od, 800)}
    L += ["### At 800 Hz", "", "| drives | " + " | ".join(sets_800) + " |",
          "|---:|" + "---:|" * len(sets_800)]
    for n in range(1, MAX_DRIVES + 1):
        L.append(f"| {n} | " + " | ".join(f"{load(p, s, n) * 100:.1f} %" for p, s in sets_800.values()) + " |")
    for name in ("DBC", "CANopen CSP (encoder PDOs, target PDO)"):
        L += ["", f"### {name} per control rate", "",
              "| drives | " + " | ".join(f"{r} Hz" for r in RATES_HZ) + " |", "|---:|" + "---:|" * len(RATES_HZ)]
        for n in range(1, 5):
            cells = []
            for r in RATES_HZ:
                p, sh = {**dbc_sets(db, r), **canopen_sets(od, r)}[name]
                cells.append(f"{load(p, sh, n) * 100:.1f} %")
            L.append(f"| {n} | " + " | ".join(cells) + " |")
    L += ["", "### The largest number of drives at 800 Hz", "",
          "| configuration | all frames of a period fit the period (load <= 100 %) | within the 50 % target |",
          "|---|---:|---:|"]
    for name, (p, s) in sets_800.items():
        L.append(f"| {name} | {largest(p, s, 1.0)} | {largest(p, s, 0.5)} |")
    dbc_n = largest(*sets_800["DBC"], 1.0)
    co_n = largest(*sets_800["CANopen CSP (encoder PDOs, target PDO)"], 1.0)
    L += ["", f"So at 800 Hz one 1 Mbit/s classic CAN bus carries at most {dbc_n} arm drives with the DBC protocol "
          f"and {co_n} with CANopen as the HIL tests run it (encoder on the bus); within the 50 % design target, "
          f"{largest(*sets_800['DBC'], 0.5)} and {largest(*sets_800['CANopen CSP (encoder PDOs, target PDO)'], 0.5)}. "
          "More drives need a lower rate, the encoders on the drives, several buses or CAN FD. The DBC "
          f"protocol addresses {layout.node_max(db)} nodes (next section), more than fit at 800 Hz; "
          "tests/hil/test_nodes.py runs two drives with their plants on one bus, each run's torques equal to "
          "its run alone to the bit.", ""]
    return L + layout_section(db)


def layout_section(db: Database) -> list[str]:
    """Markdown lines of docs/protocol.md: the DBC protocol's identifiers per node.

    Parameters
    ----------
    db : Database
        The DBC.
    """
    stride, top = layout.node_stride(db), layout.node_max(db)
    layout.bases(db)  # refuses a layout whose identifiers collide
    L = ["## Identifiers per node", "",
         f"A drive of the DBC protocol has a node-ID 1..{top} (haac.dbc's NodeIdMax; `haac-drive --node-id N`, "
         "stored with the parameters, reported in BootInfo). The identifiers above are node 1's, unchanged "
         "since the protocol had one drive, so node 1's frames and recorded logs read as before; node N's are "
         f"node 1's + (N - 1) x NodeIdStride (0x{stride:X}), i.e. base + N x stride. The stride is the multiple of "
         "4 that keeps every identifier of every node distinct and within 11 bits for the most nodes: low bits "
         "as node field cannot keep node 1's identifiers (0x100 and 0x101 differ in bit 0, and only bit 3 is "
         "free in all of them), and a multiple of 4 keeps the receive blocks aligned (the sensor pair on 2, "
         "Command..ParamGet on 4: one mask filter each on an MCU). host/haac/proto/layout.py derives "
         "firmware/proto/gen/haac_layout.h and a DBC of node N (`python -m haac.proto.layout --node N`, to "
         "decode that node's bus log) from the two attributes; the host tools take `--node` "
         "(`haac hil --node N`, `haac.drive.Drive(bus, node=N)`). A drive ignores the other nodes' frames "
         "(counted as rx_ignored, not as bad frames). A message with the BO_ attribute NodeIndependent = 1 "
         "(UpdateGroupData) has one identifier on every node: it is not offset, and no node's identifier "
         "may be it (docs/update.md, \"The group transfer\").", "",
         "| message | " + " | ".join(f"node {n}" for n in range(1, top + 1)) + " |",
         "|---|" + "---:|" * top]
    for m in sorted(db.messages, key=lambda m: m.frame_id):
        L.append(f"| {m.name} | " + " | ".join(f"0x{layout.message_id(m, n, stride):03X}"
                                               for n in range(1, top + 1)) + " |")
    return L + [""]
