"""CiA 402 drive profile: the statusword's bits beside the state, the modes of operation, the
actual values and the interpolation time period, through BaseNode402 and SDO."""

import time

import pytest

from cohelp import Encoder, controlword, enable, no_watchdog_trip, operational, state, statusword, step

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
