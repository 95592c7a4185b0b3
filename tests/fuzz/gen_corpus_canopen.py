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

OP_FRAME, OP_TICKS, OP_WRITE, OP_READ, OP_SEG, OP_NMT, OP_SYNC, OP_LSS, OP_BLKDN, OP_BLKUP = range(10)
NODE = 5


DOMAIN = 0xFFFF  # OP_BLKDN/OP_BLKUP's selector of the DOMAIN 0x2006 (the harness's buffer)
LSS_CS = [0x04, 0x11, 0x13, 0x15, 0x17, 0x40, 0x41, 0x42, 0x43, 0x46, 0x47, 0x48, 0x49, 0x4A, 0x4B, 0x4C, 0x51,
          0x5A, 0x5B, 0x5C, 0x5D, 0x5E]  # the harness's LSS command selectors, in its order
# the LSS address the harness's node has: vendor, product, revision from the dictionary, serial 0
ADDRESS = (0x00000000, 0x48414143, 0x00010000, 0x00000000)


def header(node=NODE, operational=False, lss_only=False, store_fails=False, domain_len=0):
    """Byte 0 the node-ID, byte 1 the flags and the DOMAIN's length (a multiple of 13, < 416)."""
    assert domain_len % 13 == 0 and domain_len // 13 < 32
    flags = (1 if operational else 0) | (2 if lss_only else 0) | (4 if store_fails else 0) | (domain_len // 13) << 3
    return bytes([(node - 1) % 127, flags])


def lss(cs, data=b""):
    """An LSS request (0x7E5, 8 bytes): the command specifier cs and up to 7 data bytes."""
    return bytes([OP_LSS, LSS_CS.index(cs), 0]) + (bytes(data) + bytes(7))[:7]


def fastscan(address=ADDRESS):
    """The master's side of CiA 305 fastscan for one node of this address (as canopen's
    LssMaster.fast_scan sends it: the bits found so far, each bit from 31 down, then the
    part confirmed and the next part named)."""
    out = lss(0x51, struct.pack("<IBBB", 0, 0x80, 0, 0))
    for sub, part in enumerate(address):
        for bit in range(31, -1, -1):
            out += lss(0x51, struct.pack("<IBBB", part & (0xFFFFFFFF << (bit + 1)) & 0xFFFFFFFF, bit, sub, sub))
        out += lss(0x51, struct.pack("<IBBB", part, 0, sub, (sub + 1) & 3))
    return out


def block_download(sel, payload, crc=True, size=True, bad_crc=False, skip=False, bad_unused=False):
    """OP_BLKDN of payload (< 256 bytes) into the entry at table position sel."""
    flags = (1 if crc else 0) | (2 if size else 0) | (4 if bad_crc else 0) | (8 if skip else 0) \
        | (16 if bad_unused else 0)
    return bytes([OP_BLKDN]) + struct.pack("<H", sel) + bytes([len(payload), flags]) + payload


def block_upload(sel, blksize, crc=True, pst=False, low_ack=False):
    """OP_BLKUP of the entry at table position sel (every block of blksize segments)."""
    flags = (1 if crc else 0) | (2 if pst else 0) | (4 if low_ack else 0)
    return bytes([OP_BLKUP]) + struct.pack("<H", sel) + bytes([blksize, flags])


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
    # LSS: three identify requests, fastscan of the LSS-only node, its node-ID, store, back to
    # waiting (reset communication: boot-up on 7); then SDO to it
    "lss-fastscan": header(lss_only=True) + lss(0x4C) + sdo_write(0x1017, 0, 100, 2) + ticks(10) + fastscan()
    + lss(0x11, b"\x07") + lss(0x13, b"\x00\x02") + lss(0x17) + lss(0x04, b"\x00") + ticks(4)
    + bytes([OP_READ]) + struct.pack("<H", entry(0x1018, 4)) + bytes([0]) + lss(0x4C),
    # LSS on a configured node: requests out of state (configure in waiting), selective switch by the
    # address (and by a wrong one), inquire all, bit timing taken (500), refused (800, table 1),
    # activate, node-IDs 0, 128 and 0xFF, a store that fails, identify remote slave by ranges
    "lss-configure": header(store_fails=True) + lss(0x11, b"\x09") + lss(0x5E)
    + lss(0x40, struct.pack("<I", ADDRESS[0])) + lss(0x41, struct.pack("<I", ADDRESS[1]))
    + lss(0x42, struct.pack("<I", ADDRESS[2])) + lss(0x43, struct.pack("<I", 1))
    + lss(0x40, struct.pack("<I", ADDRESS[0])) + lss(0x41, struct.pack("<I", ADDRESS[1]))
    + lss(0x42, struct.pack("<I", ADDRESS[2])) + lss(0x43, struct.pack("<I", ADDRESS[3]))
    + lss(0x5A) + lss(0x5B) + lss(0x5C) + lss(0x5D) + lss(0x5E) + lss(0x13, b"\x00\x02") + lss(0x13, b"\x00\x01")
    + lss(0x13, b"\x01\x00") + lss(0x15, b"\x64\x00") + lss(0x11, b"\x00") + lss(0x11, b"\x80")
    + lss(0x11, b"\xff") + lss(0x17) + lss(0x11, b"\x05") + lss(0x04, b"\x00")
    + lss(0x46, struct.pack("<I", ADDRESS[0])) + lss(0x47, struct.pack("<I", ADDRESS[1]))
    + lss(0x48, struct.pack("<I", 0)) + lss(0x49, struct.pack("<I", 0xFFFFFFFF)) + lss(0x4A, struct.pack("<I", 0))
    + lss(0x4B, struct.pack("<I", 0xFFFFFFFF)) + lss(0x04, b"\x01") + lss(0x04, b"\x02") + lss(0x04, b"\x00"),
    # SDO block download: the label (CRC, size), the DOMAIN (200 bytes over two blocks of the server's
    # size, without a size), a sequence number skipped, a wrong CRC, a wrong unused-byte count, a
    # value too long for its entry, a 4-byte value
    "block-download": header(domain_len=13 * 4) + block_download(entry(0x2003, 0), b"shoulder joint, left")
    + block_download(DOMAIN, bytes(range(200)), size=False) + block_download(DOMAIN, bytes(range(30)), skip=True)
    + block_download(DOMAIN, bytes(range(40)), bad_crc=True) + block_download(DOMAIN, bytes(range(15)), bad_unused=True)
    + block_download(entry(0x2003, 0), b"a label far too long for the entry", crc=False)
    + block_download(entry(0x1017, 0), b"\x64\x00") + block_download(entry(0x1008, 0), b"read-only")
    + ticks(64) * 17,
    # SDO block upload: the DOMAIN (260 bytes; in blocks of 127, of 5 with one lower acknowledgement),
    # the device name, a size of 0 and of 128 (refused), the protocol switch (a 4-byte object)
    "block-upload": header(domain_len=13 * 20) + block_upload(DOMAIN, 127)
    + block_upload(DOMAIN, 5, low_ack=True)
    + block_upload(entry(0x1008, 0), 3, crc=False) + block_upload(entry(0x1008, 0), 0)
    + block_upload(entry(0x1008, 0), 128) + block_upload(entry(0x1000, 0), 10, pst=True)
    + block_upload(DOMAIN, 2) + ticks(64) * 17,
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
