"""CiA 402 state machine (CiA 402-2 7.3, figure "state machine"): from every state a master can
hold, every controlword command; the statusword must show the state the standard's table gives
(transitions 2-12 and 15), and a command that is no transition there leaves the state unchanged.
Then the fault reaction (13, 14) and quick stop (11, 12) as the TPDO shows them.

QUICK STOP ACTIVE and FAULT REACTION ACTIVE last one control period here: the quick stop option
code is 0 (0x605A: "disable drive function", so 12 follows 11 at once) and the fault reaction is
the zero torque sent at once. A master cannot hold either to send them a command; they are seen in
the TPDO1 statusword (transmission type 255) on the way, and the commands in them are not cases."""

from __future__ import annotations

import time

import pytest

from cohelp import (Encoder, controlword, enable, no_watchdog_trip, operational, state, statusword,
                    step, sw_state, sync, wait_state)

pytestmark = pytest.mark.area("CiA 402")

SOD, RTSO, SO, OE, QSA, FRA, FAULT = ("SWITCH ON DISABLED", "READY TO SWITCH ON", "SWITCHED ON",
                                      "OPERATION ENABLED", "QUICK STOP ACTIVE", "FAULT REACTION ACTIVE",
                                      "FAULT")
# the commands of CiA 402-2 table 27 (bits 7, 3..0); "fault reset" is the 0->1 edge of bit 7 over
# the command that holds the state (so that only the edge differs)
COMMANDS = {"shutdown": 0x06, "switch on": 0x07, "enable operation": 0x0F, "disable voltage": 0x00,
            "quick stop": 0x02, "fault reset": None}
HOLD = {SOD: 0x00, RTSO: 0x06, SO: 0x07, OE: 0x0F, FAULT: 0x00}
# (state, command) -> (state after, transition numbers); absent: no transition, the state stays
TABLE = {
    (SOD, "shutdown"): (RTSO, "2"),
    (RTSO, "switch on"): (SO, "3"), (RTSO, "enable operation"): (OE, "3+4"),
    (RTSO, "disable voltage"): (SOD, "7"), (RTSO, "quick stop"): (SOD, "7"),
    (SO, "enable operation"): (OE, "4"), (SO, "shutdown"): (RTSO, "6"),
    (SO, "disable voltage"): (SOD, "10"), (SO, "quick stop"): (SOD, "10"),
    (OE, "switch on"): (SO, "5 (disable operation)"), (OE, "shutdown"): (RTSO, "8"),
    (OE, "disable voltage"): (SOD, "9"), (OE, "quick stop"): (SOD, "11+12"),
    (FAULT, "fault reset"): (SOD, "15"),
}
CASES = [(s, c) for s in (SOD, RTSO, SO, OE, FAULT) for c in COMMANDS]


def reach(target, name: str) -> Encoder:
    """The drive into state name as a master brings it there; returns the encoder."""
    enc = Encoder(target)
    no_watchdog_trip(target)
    operational(target)
    if name == FAULT:
        enable(target, encoder=enc)
        for _ in range(12):
            sync(target)  # no sensor set: the communication timeout (10 periods)
        assert wait_state(target, FAULT) == FAULT
        controlword(target, 0x00)
        return enc
    cws = {SOD: (), RTSO: (0x06,), SO: (0x06, 0x07), OE: (0x06, 0x07, 0x0F)}[name]
    for cw in cws:
        controlword(target, cw)
    assert state(target) == name, f"statusword 0x{statusword(target):04X}"
    return enc


def _id(p) -> str:
    return f"{p[0]}, {p[1]}"


@pytest.mark.parametrize("start,command", CASES, ids=[_id(p) for p in CASES])
def test_transition(target, start, command, case):
    """From the state, the command by SDO (0x6040): the statusword's state is the one CiA 402's
    state machine gives (the transition's number in the detail), or unchanged where the table has
    no transition for it."""
    enc = reach(target, start)
    cw = COMMANDS[command]
    if cw is None:
        cw = HOLD[start] | 0x80
    want, number = TABLE.get((start, command), (start, "none"))
    mark = target.frames.mark()
    controlword(target, cw)
    if start == OE:
        step(target, enc)  # one period: the quick stop's and disable's zero torque goes out
    got = wait_state(target, want, timeout_s=0.5)
    seen = [sw_state(m.data[0] | (m.data[1] << 8)) for m in target.frames.since(mark, 0x180 + target.node_id)]
    case.detail(f"controlword 0x{cw:04X}: {start} -> {got} (transition {number}); TPDO1 {seen}")
    assert got == want
    if number == "none":
        assert set(seen) <= {start}, f"a statusword of another state went out: {seen}"
    if number == "11+12":
        assert QSA in seen, "QUICK STOP ACTIVE never shown"


def test_boot_transitions(target):
    """Transitions 0 and 1 (power on, NOT READY TO SWITCH ON, then SWITCH ON DISABLED by itself):
    after the boot-up the statusword shows SWITCH ON DISABLED, and the first TPDO1 in operational
    says the same."""
    assert state(target) == SOD
    mark = target.frames.mark()
    operational(target)
    sync(target)
    got = target.frames.wait(lambda m: m.arbitration_id == 0x180 + target.node_id, 1.0, mark)
    assert got is not None and sw_state(got.data[0] | (got.data[1] << 8)) == SOD


@pytest.mark.guest
def test_fault_reaction(target, case):
    """A fault while OPERATION ENABLED (the sensor stream stops: the communication timeout): the
    TPDO1 statusword shows FAULT REACTION ACTIVE then FAULT (transitions 13, 14), the torque demand
    goes to zero, EMCY 0x7300 with 0x1001 != 0, 0x603F = 0x7300; commands other than fault reset
    leave FAULT; fault reset (15) then SWITCH ON DISABLED, the error register clear."""
    enc = reach(target, OE)
    out = [step(target, enc, q=(0.3, 0.6)) for _ in range(3)][-1]
    assert out is not None
    mark = target.frames.mark()
    for _ in range(12):
        sync(target)
    assert wait_state(target, FAULT) == FAULT
    seen = [sw_state(m.data[0] | (m.data[1] << 8)) for m in target.frames.since(mark, 0x180 + target.node_id)]
    torques = [bytes(m.data[0:6]) for m in target.frames.since(mark, 0x280 + target.node_id)]
    emcy = [bytes(m.data) for m in target.frames.since(mark, 0x80 + target.node_id)]
    case.detail(f"TPDO1 {seen}; last TPDO2 torques {torques[-1].hex() if torques else None}; "
                f"EMCY {[e.hex() for e in emcy]}")
    assert FAULT in seen and seen.index(FAULT) >= (seen.index(FRA) if FRA in seen else 0)
    assert torques and torques[-1] == bytes(6)
    assert emcy and emcy[0][0:2] == bytes([0x00, 0x73]) and emcy[0][2] != 0
    assert target.node.sdo[0x603F].raw == 0x7300
    for cw in (0x06, 0x07, 0x0F, 0x02):
        controlword(target, cw)
        assert state(target) == FAULT, f"0x{cw:02X} left FAULT"
    controlword(target, 0x00)
    enc.send()
    controlword(target, 0x80)
    assert wait_state(target, SOD) == SOD
    assert target.node.sdo[0x1001].raw == 0


@pytest.mark.guest
def test_quick_stop(target, case):
    """Quick stop (controlword 0x02) while OPERATION ENABLED and running: the TPDO2 after it carries
    zero torque and a statusword not enabled, TPDO1 shows QUICK STOP ACTIVE (11) then SWITCH ON
    DISABLED (12, quick stop option code 0), and the drive can be enabled again (2, 3, 4)."""
    enc = reach(target, OE)
    for _ in range(3):
        out = step(target, enc, q=(0.3, 0.6))
    assert out is not None and out[:2] != (0, 0)
    mark = target.frames.mark()
    controlword(target, 0x02)
    out = step(target, enc, q=(0.3, 0.6))
    time.sleep(0.05)
    seen = [sw_state(m.data[0] | (m.data[1] << 8)) for m in target.frames.since(mark, 0x180 + target.node_id)]
    case.detail(f"TPDO1 {seen}; TPDO2 after {out}")
    assert out is not None and out[:2] == (0, 0) and out[2] & 0x6F != 0x27
    assert QSA in seen and seen[-1] == SOD
    assert target.node.sdo[0x605A].raw == 0
    for cw in (0x06, 0x07, 0x0F):
        controlword(target, cw)
    assert state(target) == OE
