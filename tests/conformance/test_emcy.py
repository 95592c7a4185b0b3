"""EMCY (CiA 301 7.2.7): the frame, the error register 0x1001 from the active errors, the
pre-defined error field 0x1003, the COB-ID 0x1014 and the inhibit time 0x1015; the `canopen`
package's EMCY consumer reads them."""

import time

import pytest

from cohelp import ABORT_VALUE, emcys, master_heartbeat, operational, wait_emcy, write_abort

pytestmark = pytest.mark.area("EMCY")


def _short_rpdo(target, n=1):
    target.network.send_message(0x100 + 0x100 * n + target.node_id, b"\x01")


def test_emcy_consumer_error_field_and_clear(target):
    """An RPDO shorter than its mapping in operational: EMCY 0x8210 (RPDO number, DLC in the
    manufacturer bytes), seen by the EMCY consumer, listed in 0x1003 (newest first); writing 0 to
    0x1003 sub 0 clears the list, any other value is refused (0x06090030)."""
    operational(target)
    target.node.emcy.reset()
    _short_rpdo(target, 1)
    err = target.node.emcy.wait(0x8210, timeout=2.0)
    assert err is not None and err.register & 0x11 == 0x11 and err.data[:2] == b"\x01\x01"
    sdo = target.node.sdo[0x1003]
    assert sdo[0].raw == 1 and sdo[1].raw & 0xFFFF == 0x8210
    assert write_abort(sdo[0], 1) == ABORT_VALUE
    sdo[0].raw = 0
    assert sdo[0].raw == 0


def test_comm_bit_stays_while_a_heartbeat_is_lost(target, case):
    """Two communication errors at once (a lost heartbeat, a short RPDO): a correct RPDO ends its
    own error only; 0x1001 keeps the communication bit and no EMCY 0x0000 goes out until the
    heartbeat is back (issue 22 defect 6)."""
    hb = master_heartbeat(target, consumer_ms=100)
    time.sleep(0.1)
    operational(target)
    mark = target.frames.mark()
    hb.stop()
    assert wait_emcy(target, 0x8130, mark, 2.0) is not None
    _short_rpdo(target, 1)
    assert wait_emcy(target, 0x8210, mark, 2.0) is not None
    target.network.send_message(0x200 + target.node_id, bytes([0x00, 0x00, 0x08]))  # RPDO1 right
    time.sleep(0.1)
    reg = target.node.sdo[0x1001].raw
    codes = [c for c, _, _ in emcys(target, mark)]
    case.detail(f"EMCYs {[hex(c) for c in codes]}, 0x1001 = 0x{reg:02X} with the heartbeat still lost")
    assert 0x0000 not in codes and reg & 0x10
    mark = target.frames.mark()
    hb = master_heartbeat(target, consumer_ms=None)
    try:
        assert wait_emcy(target, 0x0000, mark, 2.0) is not None
        assert target.node.sdo[0x1001].raw == 0
    finally:
        hb.stop()


def test_emcys_wait_out_the_inhibit_time_in_order(target, case):
    """0x1015 = 50 ms: three EMCYs raised together all go out, in order, spaced by the inhibit time
    (the gaps are reported; the bound checked is half of it, the wall clock of a loaded machine
    being what it is) (issue 22 defect 8)."""
    target.node.sdo[0x1015].raw = 500
    operational(target)
    mark = target.frames.mark()
    _short_rpdo(target, 1)
    _short_rpdo(target, 2)
    target.network.send_message(0x080, b"\x01")  # SYNC with a counter while 0x1019 = 0
    time.sleep(0.5)
    got = target.frames.since(mark, 0x80 + target.node_id)
    codes = [(m.data[0] | m.data[1] << 8, m.data[3]) for m in got]
    gaps = [round((b.timestamp - a.timestamp) * 1e3, 1) for a, b in zip(got, got[1:])]
    case.detail(f"EMCYs (code, byte 3) {[(hex(c), b) for c, b in codes]}")
    case.figures(emcy_gaps_ms=gaps)
    assert codes == [(0x8210, 1), (0x8210, 2), (0x8240, 0)]
    assert min(gaps) >= 25.0


def test_emcy_cob_id_rules(target):
    """0x1014: a reserved identifier refused (0x000, 0x701, 0x080: 0x06090030), the identifier
    changes only while invalid, bit 31 stops the EMCY (issue 22 defect 12)."""
    sdo = target.node.sdo
    cob = sdo[0x1014].raw
    assert cob == 0x80 + target.node_id
    assert write_abort(sdo[0x1014], 0x0A0) == ABORT_VALUE  # valid: no new id
    sdo[0x1014].raw = 0x80000000 | cob
    got = {v: write_abort(sdo[0x1014], v) for v in (0x000, 0x701, 0x080, 0x7FF, 0x601)}
    assert got == {0x000: ABORT_VALUE, 0x701: ABORT_VALUE, 0x080: ABORT_VALUE, 0x7FF: ABORT_VALUE,
                   0x601: ABORT_VALUE}, {hex(k): v and hex(v) for k, v in got.items()}
    operational(target)
    mark = target.frames.mark()
    _short_rpdo(target, 1)
    time.sleep(0.1)
    assert emcys(target, mark) == [] and target.node.sdo[0x1003][0].raw == 1
    sdo[0x1014].raw = 0x0A0
    _short_rpdo(target, 2)
    assert target.frames.wait(lambda m: m.arbitration_id == 0x0A0, 1.0, mark) is not None
