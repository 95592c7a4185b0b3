"""CiA 402 drive profile: the statusword's bits beside the state, the modes of operation, the
actual values, through BaseNode402 and SDO."""

import time

import pytest

from cohelp import (ABORT_STATE, CSP, CST, Encoder, controlword, enable, no_watchdog_trip, operational, state,
                    statusword, step, store, write_abort)

pytestmark = pytest.mark.area("CiA 402")


def test_warning_bit_clears_with_a_correct_rpdo(target):
    """An RPDO1 of the wrong length sets the statusword's warning bit 7; the next RPDO1 of the
    right length clears it (issue 22 defect 11)."""
    operational(target)
    target.network.send_message(0x200 + target.node_id, b"\x06")
    time.sleep(0.05)
    assert statusword(target) & 0x80
    target.network.send_message(0x200 + target.node_id, bytes([0x06, 0x00, 0x08]))
    time.sleep(0.05)
    assert statusword(target) & 0x80 == 0


def test_warning_bit_clears_while_enabled(target):
    """The same in OPERATION ENABLED: a short RPDO1 warns, the right one (enable operation, CSP)
    ends the warning and the drive stays enabled."""
    enable(target)
    target.network.send_message(0x200 + target.node_id, b"\x0F")
    time.sleep(0.05)
    assert statusword(target) & 0x80
    target.network.send_message(0x200 + target.node_id, bytes([0x0F, 0x00, 0x08]))
    time.sleep(0.05)
    sw = statusword(target)
    assert sw & 0x80 == 0 and sw & 0x6F == 0x27, hex(sw)


@pytest.mark.parametrize("name,cws", [("SWITCH ON DISABLED", ()), ("READY TO SWITCH ON", (0x06,)),
                                      ("SWITCHED ON", (0x06, 0x07)), ("OPERATION ENABLED", (0x06, 0x07, 0x0F))])
def test_actual_values_in_every_state(target, name, cws):
    """0x6064/0x6864 (position actual) and 0x606C/0x686C (velocity actual) follow the encoder's
    PDOs at each SYNC in every state of the drive, not only in OPERATION ENABLED (issue 22
    defect 16)."""
    enc = Encoder(target)
    no_watchdog_trip(target)
    operational(target)
    for cw in cws:
        controlword(target, cw)
    assert state(target) == name
    for q, qdot in (((0.5, -0.25), (0.02, -0.02)), ((0.5005, -0.2505), (0.01, -0.03))):  # a plausible set
        step(target, enc, q=q, qdot=qdot)
        time.sleep(0.02)
        got = [target.node.sdo[i].raw for i in (0x6064, 0x6864, 0x606C, 0x686C)]
        assert got == [round(v * 65536) for v in q + qdot], got


def test_mode_unchanged_accepted_while_enabled(target):
    """0x6060 written with the mode in force while OPERATION ENABLED is accepted (issue 22
    defect 10)."""
    enable(target, mode=CSP)
    target.node.sdo[0x6060].raw = CSP
    assert target.node.sdo[0x6061].raw == CSP and state(target) == "OPERATION ENABLED"


def test_rpdo_enable_with_mode_cst(target, case):
    """RPDO1 carrying {controlword enable operation, mode CST} from SWITCHED ON: the drive is
    enabled and in CST from the next SYNC (0x6061 = 10), not in the old mode with the new one
    dropped; CST to CSP while enabled is refused (0x08000022) (issue 22 defect 10)."""
    enc = Encoder(target)
    no_watchdog_trip(target)
    target.node.sdo[0x6060].raw = CSP
    operational(target)
    for cw in (0x06, 0x07):
        controlword(target, cw)
    target.network.send_message(0x200 + target.node_id, bytes([0x0F, 0x00, CST]))
    time.sleep(0.05)
    step(target, enc)
    time.sleep(0.02)
    shown = target.node.sdo[0x6061].raw
    case.detail(f"0x6061 = {shown}, {state(target)}")
    assert shown == CST and state(target) == "OPERATION ENABLED"
    assert write_abort(target.node.sdo[0x6060], CSP) == ABORT_STATE


def test_stored_mode_shown_at_boot(target):
    """0x6060 = CST stored: after a power cycle 0x6061 shows CST before any enable (issue 22
    defect 10; the restore through the write hook of defect 2 made it so)."""
    target.node.sdo[0x6060].raw = CST
    store(target)
    target.power_cycle()
    target.new_node()
    assert target.node.sdo[0x6060].raw == CST and target.node.sdo[0x6061].raw == CST


def test_interpolation_period_is_writable(target, case):
    """0x60C2 as a CSP start-up writes it: 1 x 10^-3 s (sub 1, then sub 2) reads back and is the
    control period 0x2101 = 1000 us; the drive then enables (issue 22 defect 15)."""
    sdo = target.node.sdo
    before = (sdo[0x60C2][1].raw, sdo[0x60C2][2].raw)
    sdo[0x60C2][1].raw = 1
    sdo[0x60C2][2].raw = -3
    got = (sdo[0x60C2][1].raw, sdo[0x60C2][2].raw)
    period = sdo[0x2101].raw
    case.detail(f"0x60C2 {before} -> {got}, 0x2101 = {period}")
    assert got == (1, -3) and period == 1000
    enable(target)
