"""NMT slave: boot-up, the states and what each allows, the commands (start, stop,
pre-operational, reset node, reset communication), node-ID addressing."""

import time

import pytest
from canopen.sdo.exceptions import SdoCommunicationError

from cohelp import (emcys, enable, nmt, operational, state, step, sync, tpdo2_torques)

pytestmark = pytest.mark.area("NMT")

HB_STATE = {"PRE-OPERATIONAL": 0x7F, "OPERATIONAL": 0x05, "STOPPED": 0x04}


def _heartbeat_state(target, mark, timeout_s=1.0):
    got = target.frames.wait(lambda m: m.arbitration_id == 0x700 + target.node_id and bytes(m.data) != b"\0",
                             timeout_s, mark)
    return None if got is None else got.data[0]


@pytest.mark.guest
def test_bootup_then_pre_operational(target):
    """The first frame after power-on is the boot-up (0x700 + node-ID, one byte 0x00); the node is
    then pre-operational: its heartbeat says 0x7F, SDO is answered, no PDO goes out."""
    boot = target.frames.since(0)
    assert bytes(boot[0].data) == b"\0" and boot[0].arbitration_id == 0x700 + target.node_id
    assert _heartbeat_state(target, 0) == 0x7F
    assert target.node.sdo[0x1000].raw == 0x00020192
    mark = target.frames.mark()
    sync(target)
    time.sleep(0.15)
    assert [m for m in target.frames.since(mark) if 0x180 <= m.arbitration_id < 0x580] == []


@pytest.mark.parametrize("command", ["OPERATIONAL", "STOPPED", "PRE-OPERATIONAL"])
def test_state_commands(target, command):
    """Start, stop and enter pre-operational (NmtMaster.state): the heartbeat carries the new
    state."""
    target.node.nmt.state = command
    mark = target.frames.mark()
    assert _heartbeat_state(target, mark) == HB_STATE[command]


def test_stopped_answers_nothing_but_nmt(target):
    """In STOPPED: no SDO answer, no PDO, no EMCY; heartbeat and NMT go on (start brings it back)."""
    target.node.nmt.state = "STOPPED"
    time.sleep(0.05)
    target.node.sdo.RESPONSE_TIMEOUT = 0.3
    with pytest.raises(SdoCommunicationError):
        _ = target.node.sdo[0x1000].raw
    mark = target.frames.mark()
    sync(target)
    target.network.send_message(0x200 + target.node_id, b"\x01")  # a short RPDO1
    time.sleep(0.15)
    assert [m.arbitration_id for m in target.frames.since(mark) if m.arbitration_id != 0x700 + target.node_id] == []
    target.node.nmt.state = "OPERATIONAL"
    target.node.sdo.RESPONSE_TIMEOUT = 1.0
    assert target.node.sdo[0x1000].raw == 0x00020192


def test_operational_sends_pdos_on_sync(target):
    """OPERATIONAL: the synchronous TPDO2 (type 1) goes out at every SYNC; the event-driven
    TPDO1 once on entering the state."""
    mark = target.frames.mark()
    operational(target)
    assert target.frames.wait(lambda m: m.arbitration_id == 0x180 + target.node_id, 1.0, mark) is not None
    for _ in range(3):
        sync(target)
    time.sleep(0.1)
    assert len(target.frames.since(mark, 0x280 + target.node_id)) == 3


def test_addressing(target):
    """A command to another node-ID is ignored, node 0 addresses every node, a frame of the wrong
    length (DLC 1) is ignored."""
    nmt(target, 0x02, node=target.node_id + 1)
    target.network.send_message(0x000, b"\x02")
    time.sleep(0.05)
    assert target.node.sdo[0x1000].raw == 0x00020192  # still pre-operational
    mark = target.frames.mark()
    nmt(target, 0x01, node=0)
    assert _heartbeat_state(target, mark) == 0x05


def test_reset_node_reboots(target):
    """Reset node (0x81): boot-up, pre-operational, the dictionary as after power-on (an unstored
    0x1017 back to its default)."""
    target.node.sdo[0x1017].raw = 50
    mark = target.frames.mark()
    target.node.nmt.state = "RESET"
    target.wait_bootup(mark)
    assert target.node.sdo[0x1017].raw == 100


def test_reset_communication_reloads_the_communication_set(target):
    """Reset communication (0x82): boot-up; 0x1000-0x1FFF to their stored values (else defaults),
    the application's objects (a label) untouched."""
    target.node.sdo[0x1017].raw = 50
    target.node.sdo[0x2003].raw = "kept"
    mark = target.frames.mark()
    target.node.nmt.state = "RESET COMMUNICATION"
    target.wait_bootup(mark)
    assert target.node.sdo[0x1017].raw == 100
    assert target.node.sdo[0x2003].raw == "kept"


def test_reset_node_from_operation_enabled_sends_zero_torque_first(target, case):
    """Reset node while OPERATION ENABLED: the TPDO carrying the torque demand goes out with zero
    torque before the boot-up (as every exit from OPERATION ENABLED; issue 22 defect 4)."""
    enc = enable(target)
    for _ in range(5):
        out = step(target, enc, q=(0.3, 0.6))
    assert out is not None and out[:2] != (0, 0)
    mark = target.frames.mark()
    nmt(target, 0x81)
    target.wait_bootup(mark)
    frames = target.frames.since(mark)
    boot = next(i for i, m in enumerate(frames) if m.arbitration_id == 0x700 + target.node_id and bytes(m.data) == b"\0")
    torques = [tpdo2_torques(bytes(m.data)) for m in frames[:boot] if m.arbitration_id == 0x280 + target.node_id]
    case.detail(f"before the boot-up: TPDO2 {torques}")
    assert torques and torques[-1][:2] == (0, 0) and torques[-1][2] & 0x6F != 0x27


def test_reset_communication_keeps_error_register_and_history_while_faulted(target, case):
    """Reset communication while the drive is in FAULT: 0x1001, 0x1003 and 0x603F still say what
    is wrong; the fault stays latched (issue 22 defect 9)."""
    enable(target)
    mark = target.frames.mark()
    for _ in range(12):
        sync(target)  # no sensor set: the communication timeout (10 periods)
    time.sleep(0.1)
    assert state(target) == "FAULT"
    sdo = target.node.sdo
    before = (sdo[0x1001].raw, sdo[0x1003][0].raw, sdo[0x1003][1].raw, sdo[0x603F].raw)
    assert before[0] != 0 and before[3] == 0x7300, before
    mark = target.frames.mark()
    target.node.nmt.state = "RESET COMMUNICATION"
    target.wait_bootup(mark)
    after = (sdo[0x1001].raw, sdo[0x1003][0].raw, sdo[0x1003][1].raw, sdo[0x603F].raw)
    case.detail(f"0x1001, 0x1003 count, 0x1003:1, 0x603F before {before}, after {after}")
    assert after == before
    assert state(target) == "FAULT"
    assert emcys(target, mark) == []
