"""SDO (CiA 301 7.2.4) beyond the block transfer: the toggle bit, the server's timeout, a new
request in the middle of a segmented transfer, a command specifier that does not exist, a block
download out of sequence, and the server's response time. Malformed steps are raw frames (a
master's SdoClient would not send them); the rest is canopen's SdoClient."""

from __future__ import annotations

import binascii
import statistics
import struct
import time

import pytest

from cohelp import ABORT_COMMAND, ABORT_TIMEOUT, ABORT_TOGGLE, abort_of, sdo_exchange

pytestmark = [pytest.mark.area("SDO"), pytest.mark.guest]

ABORT_SEQUENCE = 0x05040003
LABEL = 0x2003


def _initiate_segmented_download(target, index: int, size: int) -> None:
    ans = sdo_exchange(target, bytes([0x21]) + struct.pack("<HBI", index, 0, size))
    assert ans is not None and ans[0] == 0x60, ans


def test_download_toggle_error(shared_target, case):
    """A segmented download whose first segment has the toggle bit set is aborted with 0x05030000;
    the object keeps its value and the next transfer is served."""
    before = shared_target.node.sdo.upload(LABEL, 0)
    _initiate_segmented_download(shared_target, LABEL, 10)
    ans = sdo_exchange(shared_target, bytes([0x10]) + b"abcdefg")
    case.detail(f"answer {ans.hex() if ans else None}")
    assert abort_of(ans) == ABORT_TOGGLE
    assert shared_target.node.sdo.upload(LABEL, 0) == before


def test_upload_toggle_error(shared_target):
    """A segmented upload (0x1008, 16 bytes) whose second segment request repeats the first's
    toggle bit is aborted with 0x05030000."""
    ans = sdo_exchange(shared_target, bytes([0x40, 0x08, 0x10, 0x00]))
    assert ans is not None and ans[0] == 0x41, ans
    ans = sdo_exchange(shared_target, bytes([0x60]))
    assert ans is not None and ans[0] & 0xF0 == 0x00, ans
    ans = sdo_exchange(shared_target, bytes([0x60]))
    assert abort_of(ans) == ABORT_TOGGLE


def test_server_timeout(shared_target, case):
    """A segmented download left silent after its initiate: the server aborts it with
    0x05040000 of its own (its timeout between frames, 1 s in co_sdo.c), the partial transfer is
    not written, and the next request is served. The time to the abort is measured."""
    before = shared_target.node.sdo.upload(LABEL, 0)
    _initiate_segmented_download(shared_target, LABEL, 10)
    t0 = time.monotonic()
    ans = sdo_exchange(shared_target, bytes([0x00]) + b"abcdefg")
    assert ans is not None and ans[0] == 0x20, ans
    mark = shared_target.frames.mark()
    got = shared_target.frames.wait(lambda m: m.arbitration_id == 0x580 + shared_target.node_id, 5.0, mark)
    dt_s = time.monotonic() - t0
    case.figures(server_timeout_s=round(dt_s, 3))
    assert got is not None, "no abort within 5 s"
    assert abort_of(bytes(got.data)) == ABORT_TIMEOUT
    assert dt_s >= 0.5
    assert shared_target.node.sdo.upload(LABEL, 0) == before


def test_interleaved_initiate(shared_target, case):
    """A new initiate (an expedited upload of 0x1000) in the middle of a segmented download: the
    server serves the new request, the download is dropped (nothing written) and a segment of it
    sent after that is refused with 0x05040001."""
    before = shared_target.node.sdo.upload(LABEL, 0)
    _initiate_segmented_download(shared_target, LABEL, 10)
    ans = sdo_exchange(shared_target, bytes([0x00]) + b"abcdefg")
    assert ans is not None and ans[0] == 0x20, ans
    ans = sdo_exchange(shared_target, bytes([0x40, 0x00, 0x10, 0x00]))
    case.detail(f"answer to the new initiate {ans.hex() if ans else None}")
    assert ans is not None and ans[0] == 0x43 and struct.unpack_from("<I", ans, 4)[0] == 0x00020192, ans
    ans = sdo_exchange(shared_target, bytes([0x11]) + b"hij\0\0\0\0")
    assert abort_of(ans) == ABORT_COMMAND
    assert shared_target.node.sdo.upload(LABEL, 0) == before


def test_unknown_command_specifier(shared_target):
    """Client command specifier 7 (none in CiA 301) is aborted with 0x05040001, naming the index
    and sub-index of the request."""
    ans = sdo_exchange(shared_target, bytes([0xE0, 0x00, 0x10, 0x00]))
    assert abort_of(ans) == ABORT_COMMAND
    assert ans[1:4] == bytes([0x00, 0x10, 0x00])


def test_segment_outside_a_transfer(shared_target):
    """A download segment and an upload segment request with no transfer in progress: 0x05040001."""
    assert abort_of(sdo_exchange(shared_target, bytes([0x00]) + b"abcdefg")) == ABORT_COMMAND
    assert abort_of(sdo_exchange(shared_target, bytes([0x60]))) == ABORT_COMMAND


def _block_initiate(target, size: int) -> None:
    ans = sdo_exchange(target, bytes([0xC6]) + struct.pack("<HBI", LABEL, 0, size))
    assert ans is not None and ans[0] & 0xE3 == 0xA0, ans


def test_block_download_sequence_zero(shared_target):
    """A block download segment numbered 0 (CiA 301: 1..blksize) is aborted with 0x05040003."""
    _block_initiate(shared_target, 10)
    ans = sdo_exchange(shared_target, bytes([0x00]) + b"abcdefg")
    assert abort_of(ans) == ABORT_SEQUENCE


def test_block_download_out_of_sequence_repeated(shared_target, case):
    """Segments 1 and 3 of a block (2 lost): the acknowledgement names 1 as the last good one;
    the client repeats 2 and 3, ends with the CRC of the 17 bytes, and the object holds them."""
    data = b"0123456789abcdefg"
    _block_initiate(shared_target, len(data))
    node = shared_target.node_id
    mark = shared_target.frames.mark()
    shared_target.network.send_message(0x600 + node, bytes([0x01]) + data[0:7])
    shared_target.network.send_message(0x600 + node, bytes([0x83]) + data[14:17].ljust(7, b"\0"))
    ack = shared_target.frames.wait(lambda m: m.arbitration_id == 0x580 + node, 1.0, mark)
    assert ack is not None and ack.data[0] == 0xA2, ack
    case.detail(f"acknowledgement after 1, 3: {bytes(ack.data).hex()}")
    assert ack.data[1] == 1
    mark = shared_target.frames.mark()
    shared_target.network.send_message(0x600 + node, bytes([0x01]) + data[7:14])
    shared_target.network.send_message(0x600 + node, bytes([0x82]) + data[14:17].ljust(7, b"\0"))
    ack = shared_target.frames.wait(lambda m: m.arbitration_id == 0x580 + node, 1.0, mark)
    assert ack is not None and ack.data[0] == 0xA2 and ack.data[1] == 2, ack
    ans = sdo_exchange(shared_target, bytes([0xC1 | (4 << 2)]) + struct.pack("<H", binascii.crc_hqx(data, 0)))
    assert ans is not None and ans[0] == 0xA1, ans
    assert shared_target.node.sdo.upload(LABEL, 0) == data


def test_response_time(shared_target, case):
    """SDO response time (request sent to answer received, on the master's clock): 50 expedited
    uploads of 0x6041 through SdoClient. Reported, not asserted: the in-process drive's figures
    are those of the simulation on a loaded host, not of a bus."""
    sdo = shared_target.node.sdo
    times_ms = []
    for _ in range(50):
        t0 = time.perf_counter()
        sdo.upload(0x6041, 0)
        times_ms.append((time.perf_counter() - t0) * 1e3)
    times_ms.sort()
    case.figures(sdo_response_median_ms=round(statistics.median(times_ms), 3),
                 sdo_response_p95_ms=round(times_ms[int(0.95 * len(times_ms)) - 1], 3),
                 sdo_response_max_ms=round(times_ms[-1], 3))
    case.detail(f"median {statistics.median(times_ms):.2f} ms, max {times_ms[-1]:.2f} ms of {len(times_ms)}")
