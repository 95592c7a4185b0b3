"""Error control by heartbeat (CiA 301 7.2.8.3.2): the producer 0x1017 and the consumer 0x1016,
the drive's communication watchdog. Node guarding is not implemented (the EDS says heartbeat)."""

import time

import pytest

from cohelp import (ABORT_INCOMPATIBLE, ABORT_VALUE, MASTER_ID, emcys, enable, fault_reset, master_heartbeat,
                    state, wait_emcy, wait_state, write_abort)

pytestmark = pytest.mark.area("Error control")


def _periods(target, mark, n, timeout_s):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end and len(target.frames.since(mark, 0x700 + target.node_id)) < n + 1:
        time.sleep(0.01)
    ts = [m.timestamp for m in target.frames.since(mark, 0x700 + target.node_id)]
    return [b - a for a, b in zip(ts, ts[1:])]


def test_producer_time_changes_the_period(target):
    """0x1017 = 20 ms: heartbeats every 20 ms (mean within 20 %); 0 stops them."""
    target.node.sdo[0x1017].raw = 20
    mark = target.frames.mark()
    d = _periods(target, mark, 20, 3.0)
    assert len(d) >= 20 and abs(sum(d) / len(d) - 0.020) < 0.004, d
    target.node.sdo[0x1017].raw = 0
    time.sleep(0.05)
    mark = target.frames.mark()
    time.sleep(0.3)
    assert target.frames.since(mark, 0x700 + target.node_id) == []


def test_consumer_entry_rules(target):
    """0x1016: one entry per monitored node (a second for the same node: 0x06040043), node-ID above
    127 or reserved bits refused (0x06090030), node 0 or time 0 = entry unused."""
    sdo = target.node.sdo[0x1016]
    sdo[1].raw = (MASTER_ID << 16) | 100
    assert write_abort(sdo[2], (MASTER_ID << 16) | 200) == ABORT_INCOMPATIBLE
    assert write_abort(sdo[2], (0x80 << 16) | 200) == ABORT_VALUE
    assert write_abort(sdo[2], 0x01000000 | (0x10 << 16) | 200) == ABORT_VALUE
    assert write_abort(sdo[2], (MASTER_ID << 16) | 0) is None
    assert write_abort(sdo[2], 0x20 << 16 | 100) is None


def test_consumer_loss_and_return(target, case):
    """The master's heartbeat monitored at 100 ms: silence is EMCY 0x8130 (its node-ID in the
    manufacturer bytes) with the communication bit of 0x1001; its return an EMCY 0x0000 and
    0x1001 = 0. Before the first heartbeat nothing is monitored."""
    target.node.sdo[0x1016][1].raw = (MASTER_ID << 16) | 100
    mark = target.frames.mark()
    time.sleep(0.3)
    assert emcys(target, mark) == []  # not heard yet: not monitored
    hb = master_heartbeat(target, consumer_ms=None)
    time.sleep(0.2)
    mark = target.frames.mark()
    t0 = time.monotonic()
    hb.stop()
    lost = wait_emcy(target, 0x8130, mark, 2.0)
    assert lost is not None and lost.data[3] == MASTER_ID and lost.data[2] & 0x11 == 0x11
    case.figures(loss_detected_ms=round((time.monotonic() - t0) * 1e3, 1))
    assert target.node.sdo[0x1001].raw & 0x10
    mark = target.frames.mark()
    hb = master_heartbeat(target, consumer_ms=None)
    try:
        back = wait_emcy(target, 0x0000, mark, 2.0)
        assert back is not None and back.data[2] == 0
        assert target.node.sdo[0x1001].raw == 0
    finally:
        hb.stop()


def test_supervision_rearmed_after_master_lost_fault(target, case):
    """Master lost while OPERATION ENABLED: fault; reset and enabled again without a heartbeat,
    the drive watches it again and faults after the consumer time (issue 22 defect 5)."""
    hb = master_heartbeat(target, consumer_ms=100)
    enable(target)
    mark = target.frames.mark()
    hb.stop()
    assert wait_emcy(target, 0x8130, mark, 2.0) is not None
    assert wait_state(target, "FAULT") == "FAULT"
    fault_reset(target)
    assert wait_state(target, "SWITCH ON DISABLED") == "SWITCH ON DISABLED"
    enable(target)
    time.sleep(0.4)
    now = state(target)
    case.detail(f"re-enabled without the master's heartbeat: {now} after 0.4 s")
    assert now == "FAULT"
