"""SYNC consumer (CiA 301 7.2.5): the COB-ID 0x1005, the counter 0x1019, the length rule."""

import time

import pytest

from cohelp import (ABORT_STATE, ABORT_VALUE, emcys, operational, sync, wait_emcy, write_abort)

pytestmark = pytest.mark.area("SYNC")


def test_wrong_length_raises_one_emcy(target, case):
    """SYNCs with a counter byte while 0x1019 = 0 are ignored, with one EMCY 0x8240 (not one per
    SYNC: issue 22 defect 7)."""
    operational(target)
    mark = target.frames.mark()
    for _ in range(10):
        target.network.send_message(0x080, b"\x01")
    time.sleep(0.1)
    codes = [c for c, _, _ in emcys(target, mark)]
    case.detail(f"EMCYs after 10 SYNCs of length 1: {[hex(c) for c in codes]}")
    assert codes == [0x8240]
    assert target.frames.since(mark, 0x280 + target.node_id) == []


def test_cob_id_and_producer_bit(target):
    """0x1005: a new identifier is consumed at once; bit 30 (this node produces SYNC) and reserved
    identifiers are refused (0x06090030)."""
    sdo = target.node.sdo
    assert write_abort(sdo[0x1005], 0x40000080) == ABORT_VALUE
    assert write_abort(sdo[0x1005], 0x701) == ABORT_VALUE
    sdo[0x1005].raw = 0x0A1
    operational(target)
    mark = target.frames.mark()
    target.network.send_message(0x080, b"")
    time.sleep(0.05)
    assert target.frames.since(mark, 0x280 + target.node_id) == []
    target.network.send_message(0x0A1, b"")
    assert target.frames.wait(lambda m: m.arbitration_id == 0x280 + target.node_id, 1.0, mark) is not None


def test_counter(target, case):
    """0x1019 = 5: SYNCs carry the counter 1..5; a gap counts as lost cycles (0x2004 sub 6); 1 and
    values above 240 are refused (0x06090030), any change in operational too (0x08000022)."""
    sdo = target.node.sdo
    assert write_abort(sdo[0x1019], 1) == ABORT_VALUE
    assert write_abort(sdo[0x1019], 241) == ABORT_VALUE
    sdo[0x1019].raw = 5
    operational(target)
    assert write_abort(sdo[0x1019], 0) == ABORT_STATE
    mark = target.frames.mark()
    for c in (1, 2, 3, 5, 1):  # 4 is lost
        target.network.send_message(0x080, bytes([c]))
    time.sleep(0.1)
    assert len(target.frames.since(mark, 0x280 + target.node_id)) == 5
    assert sdo[0x2004][6].raw == 1
    target.network.send_message(0x080, bytes([9]))  # outside 1..5: ignored
    time.sleep(0.05)
    assert len(target.frames.since(mark, 0x280 + target.node_id)) == 5
