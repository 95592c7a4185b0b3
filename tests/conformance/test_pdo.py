"""PDO: the mapping objects as the EDS gives them, canopen's PdoMap read/save, the CiA 301
mapping procedure and what it refuses, the transmission types, inhibit time and event timer,
the reserved identifiers, RPDO length errors."""

import struct
import time

import canopen
import pytest

from cohelp import (ABORT_ACCESS, ABORT_MAP_LEN, ABORT_NO_MAP, ABORT_VALUE,
                    ABORT_VALUE_HIGH, controlword, emcys, operational, sync, wait_emcy, write_abort)

pytestmark = pytest.mark.area("PDO")

RPDO_MAP = [0x1600 + i for i in range(4)]
TPDO_MAP = [0x1A00 + i for i in range(4)]


def test_mapping_objects_are_pdo_mapping_records(target):
    """The EDS declares 0x1600-0x1603 and 0x1A00-0x1A03 as RECORD (ObjectType 0x9, CiA 306),
    sub 0 the number of mapped objects (rw), subs 1-8 the entries."""
    od = target.node.object_dictionary
    for index in RPDO_MAP + TPDO_MAP:
        obj = od[index]
        assert isinstance(obj, canopen.objectdictionary.ODRecord), f"0x{index:04X} is {type(obj).__name__}"
        assert obj[0].writable and obj[0].data_type == canopen.objectdictionary.UNSIGNED8
        assert [s for s in obj.subindices if s != 0] == list(range(1, 9))


def _saved_map(target, pdo, n, variables, trans_type=1):
    """PdoMap of pdo (target.node.tpdo or .rpdo) number n: read, cleared, the variables, saved."""
    pdo.read()
    m = pdo[n]
    m.clear()
    for v in variables:
        m.add_variable(*v)
    m.trans_type = trans_type
    m.enabled = True
    m.save()
    return m


def _entries(target, index):
    sdo = target.node.sdo[index]
    n = sdo[0].raw
    return [sdo[k].raw for k in range(1, n + 1)]


def test_pdomap_save_same_count_takes_the_new_entries(target, case):
    """TPDO3 remapped by PdoMap.save() with as many entries as before (2): the drive holds the
    new entries and sends frames of the new layout, which the master decodes to the values
    SDO reads."""
    m = _saved_map(target, target.node.tpdo, 3, [(0x6041,), (0x1001,)])
    assert _entries(target, 0x1A02) == [0x60410010, 0x10010008]
    operational(target)
    mark = target.frames.mark()
    sync(target)
    frame = target.frames.wait(lambda f: f.arbitration_id == m.cob_id, 1.0, mark)
    assert frame is not None, "no TPDO3 after the SYNC"
    assert len(frame.data) == 3
    m.wait_for_reception(1.0) if m.data is None else None
    assert m["Statusword"].raw == target.node.sdo[0x6041].raw
    case.detail(f"TPDO3 = 0x6041, 0x1001: frame {bytes(frame.data).hex()}")


def test_pdomap_save_other_count_takes_the_new_entries(target):
    """TPDO1 (3 entries) remapped to 2, TPDO4 (2) to 3, RPDO1 (2) to 1: sub 0 and every entry
    as saved, no entry of the old mapping left over, no abort."""
    _saved_map(target, target.node.tpdo, 1, [(0x6061,), (0x1001,)], trans_type=255)
    assert _entries(target, 0x1A00) == [0x60610008, 0x10010008]
    _saved_map(target, target.node.tpdo, 4, [(0x6041,), (0x6061,), (0x603F,)])
    assert _entries(target, 0x1A03) == [0x60410010, 0x60610008, 0x603F0010]
    _saved_map(target, target.node.rpdo, 1, [(0x6040,)], trans_type=255)
    assert _entries(target, 0x1600) == [0x60400010]


def test_rpdo_remapped_by_pdomap_is_applied(target):
    """RPDO2 remapped from the target positions (2 x 32 bit) to the target torques (2 x 16 bit):
    a 4-byte frame is taken (no length EMCY) and written to 0x6071/0x6871 at the next SYNC
    (transmission type 1)."""
    m = _saved_map(target, target.node.rpdo, 2, [(0x6071,), (0x6871,)])
    operational(target)
    mark = target.frames.mark()
    m["Target torque axis 1"].raw = 123
    m["Target torque axis 2"].raw = -45
    m.transmit()
    time.sleep(0.05)
    assert target.node.sdo[0x6071].raw == 0  # synchronous: not before the SYNC
    sync(target)
    time.sleep(0.05)
    assert target.node.sdo[0x6071].raw == 123 and target.node.sdo[0x6871].raw == -45
    assert emcys(target, mark) == []


def test_mapping_procedure_of_cia301_by_sdo(target):
    """The procedure step by step with SdoClient writes: invalidate the COB-ID (bit 31), sub 0 =
    0, the entries, sub 0 = n, validate; then the PDO carries the new mapping."""
    sdo = target.node.sdo
    cob = sdo[0x1802][1].raw
    assert cob & 0x80000000  # TPDO3 is off by default
    sdo[0x1A02][0].raw = 0
    sdo[0x1A02][1].raw = 0x60410010
    sdo[0x1A02][2].raw = 0x60610008
    sdo[0x1A02][0].raw = 2
    sdo[0x1802][1].raw = cob & ~0x80000000
    operational(target)
    mark = target.frames.mark()
    sync(target)
    frame = target.frames.wait(lambda f: f.arbitration_id == cob & 0x7FF, 1.0, mark)
    assert frame is not None and len(frame.data) == 3
    assert struct.unpack_from("<H", frame.data)[0] == sdo[0x6041].raw


def test_mapping_procedure_refusals(target, case):
    """What the procedure refuses, with CiA 301's abort codes: a mapping change while the PDO is
    valid and an entry while sub 0 != 0 (0x06010000), an entry that does not exist, cannot be
    mapped this way or has the wrong length (0x06040041), n entries over 64 bits (0x06040042),
    sub 0 above 8 (0x06090031), a new identifier while valid (0x06090030)."""
    sdo = target.node.sdo
    tpdo1 = sdo[0x1800][1].raw
    got = {
        "entry while valid": write_abort(sdo[0x1A00][1], 0x60410010),
        "sub 0 while valid": write_abort(sdo[0x1A00][0], 0),
        "new id while valid": write_abort(sdo[0x1800][1], (tpdo1 & ~0x7FF) | 0x1F0),
    }
    sdo[0x1802][1].raw = sdo[0x1802][1].raw | 0x80000000
    got["entry while sub 0 != 0"] = write_abort(sdo[0x1A02][1], 0x60410010)
    sdo[0x1A02][0].raw = 0
    got["no such object"] = write_abort(sdo[0x1A02][1], 0x5FFF0010)
    got["not TPDO-mappable (0x1000)"] = write_abort(sdo[0x1A02][1], 0x10000020)
    got["wrong length (0x6041 as 8 bit)"] = write_abort(sdo[0x1A02][1], 0x60410008)
    sdo[0x1401][1].raw = sdo[0x1401][1].raw | 0x80000000
    sdo[0x1601][0].raw = 0
    got["not RPDO-mappable (0x6041)"] = write_abort(sdo[0x1601][1], 0x60410010)
    for k, v in enumerate((0x60640020, 0x606C0020, 0x68640020), start=1):
        sdo[0x1A02][k].raw = v
    got["96 bits"] = write_abort(sdo[0x1A02][0], 3)
    got["sub 0 = 9"] = write_abort(sdo[0x1A02][0], 9)
    want = {"entry while valid": ABORT_ACCESS, "sub 0 while valid": ABORT_ACCESS,
            "new id while valid": ABORT_VALUE, "entry while sub 0 != 0": ABORT_ACCESS,
            "no such object": ABORT_NO_MAP, "not TPDO-mappable (0x1000)": ABORT_NO_MAP,
            "wrong length (0x6041 as 8 bit)": ABORT_NO_MAP, "not RPDO-mappable (0x6041)": ABORT_NO_MAP,
            "96 bits": ABORT_MAP_LEN, "sub 0 = 9": ABORT_VALUE_HIGH}
    case.detail(", ".join(f"{k}: 0x{(v or 0):08X}" for k, v in got.items()))
    assert got == want
