"""PDO transmission types (CiA 301 7.2.2.2, 0x1800 sub 2; sub 6 the SYNC start value): 0 (acyclic
synchronous: at the SYNC after a change), 1-240 (every n-th SYNC), 254/255 (event driven: at a
change, never closer than the inhibit time, and every event timer period); and RPDO types 255 (at
once) and 0-240 (at the SYNC).

The TPDO under test is TPDO3, mapped by canopen's PdoMap to the modes of operation display 0x6061,
which the master changes through 0x6060 (SWITCH ON DISABLED: the display follows at once). TPDO4,
type 1, is the SYNC's marker: the drive sends its TPDOs in order, so once TPDO4 of a SYNC is in,
TPDO3 of that SYNC is in too (or was not sent)."""

from __future__ import annotations

import statistics
import time

import pytest

from cohelp import CSP, CST, operational, sync

pytestmark = pytest.mark.area("PDO")


def _map(target, n: int, variables, trans_type: int, inhibit_100us: int | None = None,
         event_ms: int | None = None):
    pdo = target.node.tpdo
    pdo.read()
    m = pdo[n]
    m.clear()
    for v in variables:
        m.add_variable(*v)
    m.trans_type = trans_type
    if inhibit_100us is not None:
        m.inhibit_time = inhibit_100us
    if event_ms is not None:
        m.event_timer = event_ms
    m.enabled = True
    m.save()
    return m


def _setup(target, trans_type: int, **kw):
    """TPDO3 = 0x6061 of the type, TPDO4 = 0x6041 type 1 (the marker); the COB-IDs."""
    t3 = _map(target, 3, [(0x6061,)], trans_type, **kw)
    t4 = _map(target, 4, [(0x6041,)], 1)
    return t3.cob_id & 0x7FF, t4.cob_id & 0x7FF


def _syncs(target, cob3: int, cob4: int, count: int, between=None) -> list[int]:
    """count SYNCs, each waited for by its TPDO4; the number of TPDO3 frames after each one
    (between(k) runs before SYNC k)."""
    got = []
    for k in range(count):
        if between is not None:
            between(k)
        mark = target.frames.mark()
        sync(target)
        marker = target.frames.wait(lambda m: m.arbitration_id == cob4, 1.0, mark)
        assert marker is not None, f"no TPDO4 after SYNC {k}"
        got.append(len(target.frames.since(mark, cob3)))
    return got


def test_type_0_acyclic_synchronous(target, case):
    """Type 0: sent at the first SYNC in operational, then only at the SYNC after the mapped value
    changed (once, not at the change itself, not at the SYNCs after)."""
    cob3, cob4 = _setup(target, 0)
    sdo = target.node.sdo
    operational(target)
    changed_at = {3: CST, 6: CSP}

    def between(k):
        if k in changed_at:
            mark = target.frames.mark()
            sdo[0x6060].raw = changed_at[k]
            time.sleep(0.03)
            assert target.frames.since(mark, cob3) == [], "type 0 sent at the change, not the SYNC"

    got = _syncs(target, cob3, cob4, 9, between)
    case.detail(f"TPDO3 frames per SYNC {got} (0x6060 changed before SYNCs 3 and 6)")
    assert got == [1, 0, 0, 1, 0, 0, 1, 0, 0]


@pytest.mark.parametrize("n", [1, pytest.param(2, marks=pytest.mark.guest), 5, 240])
def test_type_n_every_nth_sync(target, n, case):
    """Type n (1..240): sent at the first SYNC in operational and then at every n-th one, whatever
    the value does (2n + 1 SYNCs; n = 240 is 481)."""
    cob3, cob4 = _setup(target, n)
    operational(target)
    count = 2 * n + 1
    got = _syncs(target, cob3, cob4, count)
    sent_at = [k for k, c in enumerate(got) if c]
    case.detail(f"{count} SYNCs: TPDO3 at SYNCs {sent_at}")
    assert sent_at == [0, n, 2 * n] and max(got) == 1


def test_sync_start_value(target, case):
    """Type 2 with SYNC start value 3 (0x1802 sub 6) while the SYNC carries a counter (0x1019 = 10):
    the first TPDO3 goes out at the SYNC whose counter is 3, then at every second SYNC (5, 7, 9,
    1, ...), not from the first SYNC on."""
    target.node.sdo[0x1019].raw = 10
    t3 = _map(target, 3, [(0x6061,)], 2)
    t3.enabled = False
    t3.save()
    t3.sync_start_value = 3
    t3.enabled = True
    t3.save()
    cob3, cob4 = t3.cob_id & 0x7FF, _map(target, 4, [(0x6041,)], 1).cob_id & 0x7FF
    operational(target)
    sent_at = []
    for counter in list(range(1, 11)) + [1, 2, 3]:
        mark = target.frames.mark()
        target.network.sync.transmit(counter)
        assert target.frames.wait(lambda m: m.arbitration_id == cob4, 1.0, mark) is not None
        if target.frames.since(mark, cob3):
            sent_at.append(counter)
    case.detail(f"TPDO3 at the SYNC counters {sent_at}")
    assert sent_at == [3, 5, 7, 9, 1, 3]


@pytest.mark.parametrize("trans_type", [254, 255])
def test_event_type_and_inhibit_time(target, trans_type, case):
    """Types 254 and 255: sent at each change of the mapped value without a SYNC; with an inhibit
    time of 100 ms (0x1802 sub 3 = 1000), a second change 10 ms after the first goes out no sooner
    than the inhibit time after the first frame (the gap is reported), and carries the new value."""
    cob3, _ = _setup(target, trans_type, inhibit_100us=1000)
    sdo = target.node.sdo
    operational(target)
    time.sleep(0.15)
    mark = target.frames.mark()
    sdo[0x6060].raw = CST
    time.sleep(0.01)
    sdo[0x6060].raw = CSP
    second = target.frames.wait(lambda m: m.arbitration_id == cob3 and m.data[0] == CSP, 1.0, mark)
    frames = target.frames.since(mark, cob3)
    assert second is not None and len(frames) == 2 and frames[0].data[0] == CST, [bytes(f.data) for f in frames]
    gap_ms = (frames[1].timestamp - frames[0].timestamp) * 1e3
    case.figures(inhibit_gap_ms=round(gap_ms, 2))
    case.detail(f"inhibit 100 ms: gap {gap_ms:.1f} ms")
    assert gap_ms >= 90.0


@pytest.mark.parametrize("trans_type", [254, pytest.param(255, marks=pytest.mark.guest)])
def test_event_timer(target, trans_type, case):
    """Types 254 and 255 with an event timer of 50 ms (0x1802 sub 5) and no change: a frame every
    period (the periods measured and reported, not asserted tight), no SYNC needed."""
    cob3, _ = _setup(target, trans_type, event_ms=50)
    operational(target)
    mark = target.frames.mark()
    time.sleep(1.05)
    frames = target.frames.since(mark, cob3)
    periods = [(b.timestamp - a.timestamp) * 1e3 for a, b in zip(frames, frames[1:])]
    assert len(periods) >= 5, f"{len(frames)} frames in 1.05 s"
    case.figures(event_timer_mean_ms=round(statistics.mean(periods), 2),
                 event_timer_min_ms=round(min(periods), 2), event_timer_max_ms=round(max(periods), 2))
    case.detail(f"{len(frames)} frames in 1.05 s, period {statistics.mean(periods):.1f} ms "
                f"[{min(periods):.1f}, {max(periods):.1f}]")
    assert 25.0 <= statistics.median(periods) <= 200.0


def test_event_type_not_sent_before_operational(target):
    """An event-driven TPDO is not sent in pre-operational, at a change or by its event timer."""
    cob3, _ = _setup(target, 255, event_ms=20)
    mark = target.frames.mark()
    target.node.sdo[0x6060].raw = CST
    time.sleep(0.15)
    assert target.frames.since(mark, cob3) == []


@pytest.mark.parametrize("trans_type", [255, 1])
def test_rpdo_types(target, trans_type, case):
    """RPDO1 (controlword, mode) of type 255 is applied at once, of type 1 at the next SYNC only."""
    rpdo = target.node.rpdo
    rpdo.read()
    m = rpdo[1]
    m.trans_type = trans_type
    m.save()
    operational(target)
    target.network.send_message(0x200 + target.node_id, bytes([0x06, 0x00, CSP]))
    time.sleep(0.05)
    before = target.node.sdo[0x6040].raw
    sync(target)
    time.sleep(0.05)
    after = target.node.sdo[0x6040].raw
    case.detail(f"0x6040 before the SYNC 0x{before:04X}, after 0x{after:04X}")
    assert after == 0x06
    assert before == (0x06 if trans_type == 255 else 0x00)
