"""SDO block transfer (CiA 301 7.2.4.3.9-17) with the `canopen` package's SdoClient
(``sdo.open(..., block_transfer=True)``): upload and download, with the CRC, of a small
object (the device name 0x1008, a label 0x2003) and of a DOMAIN (0x2006, the stored
parameter record: a backup out, the same record in again)."""

from __future__ import annotations

import struct
import time

import pytest

from cohelp import ABORT_COMMAND, ABORT_STORE, abort_code, abort_of, sdo_exchange, store

pytestmark = pytest.mark.area("SDO")

RECORD = 0x2006


def block_upload(target, index: int, sub: int = 0) -> bytes:
    """The object's bytes by block upload (the client asks for the CRC)."""
    with target.node.sdo.open(index, sub, "rb", block_transfer=True) as f:
        return f.read()


def block_download(target, index: int, sub: int, data: bytes) -> None:
    """Write data by block download, its size announced."""
    with target.node.sdo.open(index, sub, "wb", size=len(data), block_transfer=True) as f:
        f.write(data)


def test_block_upload_of_a_string_equals_segmented(shared_target, case):
    """0x1008 (device name) read by block upload gives the same bytes as a segmented upload."""
    t0 = time.monotonic()
    got = block_upload(shared_target, 0x1008)
    dt_ms = (time.monotonic() - t0) * 1e3
    want = shared_target.node.sdo.upload(0x1008, 0)
    case.figures(bytes=len(got), upload_ms=round(dt_ms, 1))
    assert got == want and len(got) > 7


def test_block_download_of_a_string_then_read(target, case):
    """0x2003 (drive label, 24 bytes at most) written by block download (23 bytes: 4 segments,
    the last one short) reads back the same by a segmented upload and by block upload; 25
    bytes are refused (0x06070012)."""
    label = b"left shoulder, joint 1!"
    block_download(target, 0x2003, 0, label)
    assert target.node.sdo.upload(0x2003, 0) == label
    assert block_upload(target, 0x2003) == label
    assert abort_code(lambda: block_download(target, 0x2003, 0, b"x" * 25)) == 0x06070012
    assert target.node.sdo.upload(0x2003, 0) == label


def test_block_transfer_of_the_parameter_record(target, case):
    """The stored record (0x2006, a DOMAIN) read out by block upload after a store: its size is
    the record's (header, entries, CRC-32); written back by block download after the drive's
    parameters were changed and stored again, it is in force after a power cycle."""
    sdo = target.node.sdo
    sdo[0x2020][1].raw = 7
    store(target)
    t0 = time.monotonic()
    backup = block_upload(target, RECORD)
    up_ms = (time.monotonic() - t0) * 1e3
    magic, = struct.unpack_from("<I", backup, 0)
    words = struct.unpack_from("<I", backup, 12)[0]
    assert len(backup) % 4 == 0 and len(backup) == 4 * (words + 5), (len(backup), words)
    sdo[0x2020][1].raw = 12
    store(target)
    assert block_upload(target, RECORD) != backup
    t0 = time.monotonic()
    block_download(target, RECORD, 0, backup)
    down_ms = (time.monotonic() - t0) * 1e3
    case.figures(record_bytes=len(backup), segments=(len(backup) + 6) // 7, upload_ms=round(up_ms, 1),
                 download_ms=round(down_ms, 1), magic=f"0x{magic:08X}")
    assert sdo[0x2020][1].raw == 12, "a record downloaded is in force after the next reset only"
    target.power_cycle()
    target.new_node()
    assert target.node.sdo[0x2020][1].raw == 7


def test_block_download_of_a_damaged_record_is_refused(target, case):
    """A record with one payload byte flipped (its CRC-32 no longer matches) is refused with
    0x08000020 at the end of the block download; the newest record stays in force."""
    sdo = target.node.sdo
    sdo[0x2020][1].raw = 7
    store(target)
    backup = bytearray(block_upload(target, RECORD))
    backup[len(backup) - 8] ^= 0x01
    code = abort_code(lambda: block_download(target, RECORD, 0, bytes(backup)))
    case.detail(f"abort 0x{code or 0:08X}")
    assert code == ABORT_STORE
    target.power_cycle()
    target.new_node()
    assert target.node.sdo[0x2020][1].raw == 7 and target.node.sdo[0x2002].raw in (1, 2)


def test_block_download_with_a_wrong_crc_is_aborted(target, case):
    """A block download whose end frame carries a wrong CRC-16 (raw frames: initiate with CRC,
    one segment, end) is aborted with 0x05040004 (CRC error), and the object keeps its value."""
    before = target.node.sdo.upload(0x2003, 0)
    node = target.node_id
    ans = sdo_exchange(target, bytes([0xC6, 0x03, 0x20, 0x00, 5, 0, 0, 0]))
    assert ans is not None and ans[0] & 0xE3 == 0xA0 and ans[0] & 0x04, ans
    mark = target.frames.mark()
    target.network.send_message(0x600 + node, bytes([0x81]) + b"abcde\0\0")
    ack = target.frames.wait(lambda m: m.arbitration_id == 0x580 + node, 1.0, mark)
    assert ack is not None and ack.data[0] == 0xA2 and ack.data[1] == 1, ack
    ans = sdo_exchange(target, bytes([0xC1 | (2 << 2), 0x00, 0x00]))  # n = 2 unused, CRC 0x0000
    case.detail(f"answer {ans.hex() if ans else None}")
    assert abort_of(ans) == 0x05040004
    assert target.node.sdo.upload(0x2003, 0) == before


def test_block_request_out_of_sequence_is_aborted(shared_target):
    """A block download end with no transfer in progress is aborted (0x05040001, client/server
    command specifier not valid)."""
    ans = sdo_exchange(shared_target, bytes([0xC1, 0x00, 0x00]))
    assert abort_of(ans) == ABORT_COMMAND
