"""Timing, measured and reported (results.json ``figures``, docs/conformance.md's timing table),
never asserted tight: the heartbeat's period and jitter, SYNC -> TPDO latency. (The SDO response
time is test_sdo.py's test_response_time.) The in-process drive's figures are those of the
simulation: a drive stepped on the host's wall clock, its frames through python-can's virtual bus
in one process; the vcan target's are those of a Linux process under the guest's kernel. Neither
is the MCU's. The bounds asserted only catch a drive that does not do it at all."""

from __future__ import annotations

import statistics
import time

import pytest

from cohelp import Encoder, no_watchdog_trip, operational, sync

pytestmark = [pytest.mark.area("Timing"), pytest.mark.guest]


def _stats(values_ms: list[float]) -> dict[str, float]:
    v = sorted(values_ms)
    return {"median": round(statistics.median(v), 3), "mean": round(statistics.mean(v), 3),
            "stdev": round(statistics.pstdev(v), 3), "min": round(v[0], 3),
            "p95": round(v[max(0, int(0.95 * len(v)) - 1)], 3), "max": round(v[-1], 3)}


@pytest.mark.parametrize("period_ms", [20, 100])
def test_heartbeat_period_and_jitter(shared_target, period_ms, case):
    """0x1017 = period: the drive's heartbeats over 40 periods, the intervals between them (their
    timestamps on the master's bus) and their spread."""
    target = shared_target
    target.node.sdo[0x1017].raw = period_ms
    hb = 0x700 + target.node_id
    time.sleep(2 * period_ms / 1e3)
    mark = target.frames.mark()
    time.sleep(40 * period_ms / 1e3)
    frames = target.frames.since(mark, hb)
    gaps = [(b.timestamp - a.timestamp) * 1e3 for a, b in zip(frames, frames[1:])]
    assert len(gaps) >= 20, f"{len(frames)} heartbeats in {40 * period_ms} ms"
    s = _stats(gaps)
    case.figures(**{f"heartbeat_{period_ms}ms_{k}_ms": v for k, v in s.items()},
                 **{f"heartbeat_{period_ms}ms_jitter_ms": round(s["max"] - s["min"], 3)})
    case.detail(f"{len(gaps)} intervals: median {s['median']:.2f} ms, stdev {s['stdev']:.2f}, "
                f"[{s['min']:.2f}, {s['max']:.2f}]")
    assert 0.5 * period_ms <= s["median"] <= 2.0 * period_ms


def test_sync_to_tpdo_latency(shared_target, case):
    """100 SYNCs 10 ms apart in operational (the encoder's PDOs before each, as in cyclic
    operation; TPDO2 of type 1, the torque demand): from the SYNC's send on the master to the
    TPDO2's timestamp on the master's bus."""
    target = shared_target
    enc = Encoder(target)
    no_watchdog_trip(target)
    operational(target)
    cob = 0x280 + target.node_id
    lat = []
    for _ in range(100):
        enc.send()
        mark = target.frames.mark()
        t0 = time.time()
        sync(target)
        got = target.frames.wait(lambda m: m.arbitration_id == cob, 1.0, mark)
        assert got is not None, "no TPDO2 after a SYNC"
        lat.append((got.timestamp - t0) * 1e3)
        time.sleep(0.01)
    s = _stats(lat)
    case.figures(**{f"sync_tpdo_{k}_ms": v for k, v in s.items()})
    case.detail(f"{len(lat)} SYNCs: median {s['median']:.3f} ms, p95 {s['p95']:.3f}, max {s['max']:.3f}")
    assert s["median"] < 500.0
