#!/usr/bin/env python3
"""Seed inputs of tests/fuzz/fuzz_canopen.c (its header comment gives the
format): each one walks a receive path of the CANopen stack far enough for
the fuzzer to mutate from there. `make fuzz-canopen-corpus` rewrites them.

    gen_corpus_canopen.py OUT_DIR
"""
import struct
import sys
from pathlib import Path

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
    # SDO: segmented download of the label (entry 73 in table order is near it; the fuzzer moves)
    "sdo-download": header() + bytes([OP_SEG]) + struct.pack("<H", 70) + bytes([20]) + b"shoulder joint, left"
    + bytes([OP_WRITE]) + struct.pack("<H", 71) + bytes([2, 0xAA, 0x55, 0, 0]) + ticks(64) + ticks(64),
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
