#!/usr/bin/env python3
"""Seed inputs of tests/fuzz/fuzz_canopen.c (its header comment gives the
format): each one walks a receive path of the CANopen stack far enough for
the fuzzer to mutate from there. `make fuzz-canopen-corpus` rewrites them.

    gen_corpus_canopen.py OUT_DIR
"""
import re
import struct
import sys
from pathlib import Path

OD_C = Path(__file__).resolve().parents[2] / "firmware" / "proto" / "gen" / "haac_od.c"

OP_FRAME, OP_TICKS, OP_WRITE, OP_READ, OP_SEG, OP_NMT, OP_SYNC = range(7)
NODE = 5


def header(node=NODE, operational=False):
    return bytes([(node - 1) % 127, 1 if operational else 0])


def frame(sel, dlc, data=b"", raw_id=None):
    d = bytes(data) + bytes(8 - len(data))
    out = bytes([OP_FRAME, sel, dlc]) + d[:8]
    if raw_id is not None:
        out += struct.pack("<H", raw_id)
    return out


def sdo(data):
    """An SDO request frame (selector 2: 0x600 + node)."""
    return frame(2, 8, data)


def sdo_write(index, sub, value, size):
    cs = 0x23 | ((4 - size) << 2)
    return sdo(struct.pack("<BHBI", cs, index, sub, value & 0xFFFFFFFF))


def ticks(n):
    return bytes([OP_TICKS, (n - 1) % 64])


def nmt(cs_index, target=1):
    return bytes([OP_NMT, cs_index, target])


def sync(counter=0):
    return bytes([OP_SYNC, counter])


def entry(index, sub):
    """The position of (index, sub) in the generated table: what OP_WRITE,
    OP_READ and OP_SEG select entries by."""
    rows = re.findall(r"^    \{0x([0-9A-F]{4})u, 0x([0-9A-F]{2})u,", OD_C.read_text(), re.M)
    return rows.index((f"{index:04X}", f"{sub:02X}"))


def seg_download(index, sub, payload):
    """A segmented download by OP_SEG (the harness writes the segments)."""
    return bytes([OP_SEG]) + struct.pack("<H", entry(index, sub)) + bytes([len(payload)]) + payload


def sdo_segment(toggle, data, last):
    n = len(data)
    return sdo(bytes([(toggle << 4) | ((7 - n) << 1) | (1 if last else 0)]) + data)


def sdo_initiate_download(index, sub, size=None):
    """A segmented download's initiate, with the size indicated or not."""
    return sdo(struct.pack("<BHBI", 0x21 if size is not None else 0x20, index, sub, size or 0))


SEEDS = {
    # NMT: start, stop, pre-operational, reset communication, to this node, all and another
    "nmt": header() + nmt(0) + nmt(1) + nmt(2, 0) + nmt(3) + nmt(0, 2) + nmt(4) + nmt(5),
    # PDO mapping as canopen's PdoMap.save writes it, then the PDO and a SYNC
    "pdo-map": header() + sdo_write(0x1402, 1, 0x800001C0, 4) + sdo_write(0x1402, 2, 1, 1)
    + sdo_write(0x1602, 0, 0, 1) + sdo_write(0x1602, 1, 0x23000120, 4) + sdo_write(0x1602, 2, 0x23010120, 4)
    + sdo_write(0x1602, 0, 2, 1) + sdo_write(0x1402, 1, 0x1C0, 4) + nmt(0)
    + frame(0xF0, 8, b"\x01\x02\x03\x04\x05\x06\x07\x08", raw_id=0x1C0) + sync() + ticks(4),
    # RPDO1 (controlword + mode, asynchronous), too short, too long; TPDO2 on SYNC
    "rpdo": header(operational=True) + frame(3, 3, b"\x06\x00\x08") + frame(3, 2, b"\x06\x00")
    + frame(3, 8, b"\x0f\x00\x0a") + sync() + sync() + ticks(8),
    # SYNC with a counter: 0x1019 = 10, then counters with gaps and a wrong length
    "sync-counter": header() + sdo_write(0x1019, 0, 10, 1) + nmt(0) + sync(1) + sync(2) + sync(5) + sync(1)
    + frame(1, 0),
    # SDO: segmented upload of the device name, toggles, an abort, block transfer
    "sdo-upload": header() + bytes([OP_READ]) + struct.pack("<H", 12) + bytes([4])
    + sdo(b"\x60") + sdo(b"\x80\x08\x10\x00") + sdo(b"\xc0\x08\x10\x00") + sdo(b"\xa0\x08\x10\x00"),
    # SDO: segmented download of the label 0x2003 (a string of at most 24 bytes)
    "sdo-download": header() + seg_download(0x2003, 0, b"shoulder joint, left")
    + bytes([OP_WRITE]) + struct.pack("<H", entry(0x2003, 0)) + bytes([2, 0xAA, 0x55, 0, 0]) + ticks(64) + ticks(64),
    # SDO segmented download, its refusals: too long for the entry, the size not indicated (then one
    # short of an indicated size), a wrong toggle, a read-only and an unknown object, a size that
    # is not the entry's, and a transfer left open until the 1 s timeout
    "sdo-download-errors": header() + seg_download(0x2003, 0, b"a label that is far too long")
    + sdo_initiate_download(0x2003, 0) + sdo_segment(0, b"left", True)
    + sdo_initiate_download(0x2003, 0, 10) + sdo_segment(0, b"1234567", False) + sdo_segment(1, b"89", True)
    + sdo_initiate_download(0x2003, 0, 8) + sdo_segment(1, b"1234567", False)
    + sdo_initiate_download(0x1008, 0, 4) + sdo_initiate_download(0x3FFF, 0, 4)
    + sdo_initiate_download(0x1017, 0, 4) + seg_download(0x1017, 0, b"\x64\x00")
    + sdo_initiate_download(0x2003, 0, 14) + sdo_segment(0, b"1234567", False) + ticks(64) * 13
    + sdo_segment(1, b"1234567", True) + frame(2, 7, b"\x40\x08\x10") + nmt(1) + sdo(b"\x40\x08\x10"),
    # communication objects' checks by expedited SDO: SYNC COB-ID (restricted, extended, taken),
    # EMCY COB-ID (moved while valid, then invalid, moved, valid), 0x1019 (1, > 240, in operational),
    # the error field (only 0 clears), heartbeat consumer (bad value, the same node twice)
    "comm-checks": header() + sdo_write(0x1005, 0, 0x081, 4) + sdo_write(0x1005, 0, 0x20000080, 4)
    + sdo_write(0x1005, 0, 0x205, 4) + sdo_write(0x1005, 0, 0x0F0, 4) + sdo_write(0x1014, 0, 0xF5, 4)
    + sdo_write(0x1014, 0, 0x80000085, 4) + sdo_write(0x1014, 0, 0x800000F5, 4) + sdo_write(0x1014, 0, 0xF5, 4)
    + sdo_write(0x1014, 0, 0x185, 4) + sdo_write(0x1019, 0, 1, 1) + sdo_write(0x1019, 0, 241, 1)
    + sdo_write(0x1003, 0, 3, 1) + sdo_write(0x1016, 1, 0x01800010, 4) + sdo_write(0x1016, 1, (0x7F << 16) | 20, 4)
    + sdo_write(0x1016, 2, (0x7F << 16) | 30, 4) + sdo_write(0x1016, 2, 0, 4) + frame(8, 2, b"\x05")
    + nmt(0) + sdo_write(0x1019, 0, 5, 1) + sync() + frame(1, 1),
    # PDO configuration refused: the mapping while valid, an entry while sub 0 is not 0, an unknown or
    # unmappable object, too many bits, the COB-ID moved while valid or onto another PDO's, a
    # reserved type, the inhibit time while valid; then TPDO4 valid with type 0 and a SYNC start value
    "pdo-config-errors": header() + sdo_write(0x1A00, 0, 0, 1) + sdo_write(0x1A00, 1, 0x60410010, 4)
    + sdo_write(0x1800, 1, 0x80000185, 4) + sdo_write(0x1A00, 1, 0x60410010, 4)
    + sdo_write(0x1A00, 0, 0, 1) + sdo_write(0x1A00, 1, 0x3FFF0010, 4) + sdo_write(0x1A00, 1, 0x10000020, 4)
    + sdo_write(0x1A00, 1, 0x60640020, 4) + sdo_write(0x1A00, 2, 0x606C0020, 4) + sdo_write(0x1A00, 3, 0x60410010, 4)
    + sdo_write(0x1A00, 0, 3, 1) + sdo_write(0x1A00, 0, 2, 1) + sdo_write(0x1800, 1, 0x285, 4)
    + sdo_write(0x1800, 1, 0x186, 4) + sdo_write(0x1800, 2, 245, 1) + sdo_write(0x1801, 3, 10, 2)
    + sdo_write(0x1400, 1, 0x205, 4) + sdo_write(0x1400, 1, 0x206, 4)
    + sdo_write(0x1803, 2, 0, 1) + sdo_write(0x1803, 1, 0x485, 4) + sdo_write(0x1802, 6, 3, 1)
    + sdo_write(0x1802, 1, 0x385, 4) + sdo_write(0x1019, 0, 4, 1) + nmt(0)
    + sync(1) + sync(2) + sync(3) + sync(4) + sync(1) + sync(0) + sync(5),
    # leaving operational while the torque TPDO is valid: NMT stop, pre-operational, reset
    # communication, and a lost heartbeat, each from operational (the exit's TPDO2 at once)
    "nmt-leave-op": header(operational=True) + sync() + nmt(1) + nmt(0) + sync() + nmt(2) + nmt(0, 0) + sync()
    + nmt(3) + nmt(0) + sdo_write(0x1016, 1, (0x7F << 16) | 5, 4) + frame(8, 1, b"\x05") + sync()
    + ticks(8) + frame(8, 1, b"\x05") + sync(),
    # RPDO1 too short (the warning event), then of the right length (the EMCY condition ends);
    # RPDO while not operational; SYNC before operational
    "rpdo-bad-then-good": header() + frame(3, 3, b"\x06\x00\x08") + sync() + nmt(0) + frame(3, 2, b"\x06\x00")
    + frame(3, 3, b"\x06\x00\x08") + sync(),
    # heartbeat consumer: monitor node 0x7F, its heartbeats, then silence
    "heartbeat": header(operational=True) + sdo_write(0x1016, 1, (0x7F << 16) | 20, 4)
    + frame(8, 1, b"\x05") + ticks(10) + frame(8, 1, b"\x05") + ticks(40) + frame(8, 1, b"\x05")
    + sdo_write(0x1017, 0, 10, 2) + ticks(20),
    # EMCY and TPDO parameters: inhibit, event timer, SYNC start value
    "tpdo-params": header() + sdo_write(0x1800, 1, 0x80000185, 4) + sdo_write(0x1800, 3, 50, 2)
    + sdo_write(0x1800, 5, 5, 2) + sdo_write(0x1800, 6, 3, 1) + sdo_write(0x1800, 1, 0x185, 4)
    + sdo_write(0x1015, 0, 20, 2) + sdo_write(0x1003, 0, 0, 1) + nmt(0) + ticks(30),
}


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = Path(argv[1])
    out.mkdir(parents=True, exist_ok=True)
    for name, data in SEEDS.items():
        (out / f"seed-{name}").write_bytes(data)
    print(f"wrote {len(SEEDS)} seeds to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
