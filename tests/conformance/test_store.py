"""Store and restore (0x1010, 0x1011): what a reboot puts in force, the signatures, the sets,
the state rules, and where the parameters came from (0x2002)."""

import pytest

from cohelp import (ABORT_STATE, ABORT_STORE, LOAD, SAVE, emcys, enable, step, store, wait_emcy,
                    write_abort)

pytestmark = pytest.mark.area("Store/restore")


def _reboot(target):
    target.power_cycle()
    target.new_node()
    return target.node.sdo


def test_stored_comm_timeout_in_force_after_reboot(target, case):
    """0x2020 sub 1 (communication timeout) stored as 3 periods: after a power cycle the drive
    faults (EMCY 0x7300) at the 3rd SYNC without a sensor set, not the default 10th."""
    target.node.sdo[0x2020][1].raw = 3
    store(target)
    sdo = _reboot(target)
    assert sdo[0x2020][1].raw == 3 and sdo[0x2002].raw in (1, 2)
    enc = enable(target)
    assert step(target, enc) is not None
    mark = target.frames.mark()
    for k in range(1, 11):
        step(target, None)
        if wait_emcy(target, 0x7300, mark, timeout_s=0.05) is not None:
            break
    case.detail(f"fault at the SYNC {k} without a sensor set")
    assert k == 3


def test_stored_sensor_jump_limit_in_force_after_reboot(target):
    """0x2020 sub 3 (sensor jump) stored as 100 (1.5 mrad): after a power cycle a 10 mrad step of
    the position with zero velocity is a fault; with the default 0.1 rad it is not."""
    target.node.sdo[0x2020][3].raw = 100
    store(target)
    _reboot(target)
    enc = enable(target)
    mark = target.frames.mark()
    assert step(target, enc, q=(0.0, 0.0))[2] & 0x6F == 0x27
    step(target, enc, q=(0.01, 0.0))
    assert wait_emcy(target, 0x7300, mark, timeout_s=1.0) is not None


def test_stored_frozen_sensor_limit_in_force_after_reboot(target):
    """0x2020 sub 4 (frozen sensor sets) stored as 2: after a power cycle the second repeat of an
    identical set with a non-zero velocity is a fault (default: the 20th)."""
    target.node.sdo[0x2020][4].raw = 2
    store(target)
    _reboot(target)
    enc = enable(target)
    mark = target.frames.mark()
    for _ in range(3):
        step(target, enc, q=(0.0, 0.0), qdot=(0.001, 0.0))
    assert wait_emcy(target, 0x7300, mark, timeout_s=1.0) is not None


def test_consistent_stored_set_is_restored_whole(target, case):
    """A set that is consistent as a whole but not entry by entry in table order (PMin above the
    preset's PMax, PMax raised first) is stored and comes back whole after a power cycle, with
    the communication parameters stored with it (0x2002 says copy A or B)."""
    sdo = target.node.sdo
    p_min, p_max = sdo[0x2106], sdo[0x2107]
    k = next(k for k in range(1, 5) if p_min[k].raw > 0)
    hi = p_max[k].raw
    p_max[k].raw = 4 * hi
    p_min[k].raw = 2 * hi
    sdo[0x1017].raw = 250
    store(target)
    sdo = _reboot(target)
    case.detail(f"PMin[{k}] = {2 * hi:g} above the preset's PMax {hi:g}; 0x2002 = {sdo[0x2002].raw}")
    assert sdo[0x2002].raw in (1, 2)
    assert sdo[0x2106][k].raw == pytest.approx(2 * hi) and sdo[0x2107][k].raw == pytest.approx(4 * hi)
    assert sdo[0x1017].raw == 250
