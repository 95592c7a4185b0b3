"""What the conformance tests share: SDO aborts, raw SDO frames, the NMT and SYNC steps,
the encoder's PDOs, the CiA 402 constants. The master is the `canopen` package; these
helpers only wrap its calls (and send the odd malformed frame a master would not)."""

from __future__ import annotations

import struct
import time

import canopen
from canopen.sdo.exceptions import SdoAbortedError

# SDO abort codes (CiA 301 table 22)
ABORT_TOGGLE = 0x05030000
ABORT_TIMEOUT = 0x05040000
ABORT_COMMAND = 0x05040001
ABORT_ACCESS = 0x06010000
ABORT_WRITE_ONLY = 0x06010001
ABORT_READ_ONLY = 0x06010002
ABORT_NO_OBJECT = 0x06020000
ABORT_NO_MAP = 0x06040041
ABORT_MAP_LEN = 0x06040042
ABORT_INCOMPATIBLE = 0x06040043
ABORT_TYPE_LEN = 0x06070010
ABORT_LEN_HIGH = 0x06070012
ABORT_LEN_LOW = 0x06070013
ABORT_NO_SUB = 0x06090011
ABORT_VALUE = 0x06090030
ABORT_VALUE_HIGH = 0x06090031
ABORT_VALUE_LOW = 0x06090032
ABORT_STORE = 0x08000020
ABORT_STATE = 0x08000022

SAVE = 0x65766173  # "save"
LOAD = 0x64616F6C  # "load"
MASTER_ID = 0x7F
ENCODER_ID = 0x40

# CiA 402 statusword states (bits 6, 5, 3..0) and controlword commands
SW_MASK = 0x6F
SW = {"SWITCH ON DISABLED": 0x40, "READY TO SWITCH ON": 0x21, "SWITCHED ON": 0x23, "OPERATION ENABLED": 0x27,
      "QUICK STOP ACTIVE": 0x07, "FAULT REACTION ACTIVE": 0x0F, "FAULT": 0x08}
CW = {"shutdown": 0x06, "switch on": 0x07, "enable operation": 0x0F, "disable voltage": 0x00,
      "quick stop": 0x02, "disable operation": 0x07, "fault reset": 0x80}
CSP, CST = 8, 10


def sw_state(sw: int) -> str:
    """The CiA 402 state a statusword shows."""
    for name, bits in SW.items():
        mask = 0x4F if name in ("SWITCH ON DISABLED", "FAULT", "FAULT REACTION ACTIVE") else SW_MASK
        if sw & mask == bits:
            return name
    return f"0x{sw:04X}"


def abort_code(fn) -> int | None:
    """Run fn (an SDO access); the abort code the drive answered, None if it did not abort."""
    try:
        fn()
    except SdoAbortedError as e:
        return e.code
    return None


def write_abort(sdo_var, value) -> int | None:
    """The abort code of writing value to an SdoVariable (None: accepted)."""
    def w():
        sdo_var.raw = value
    return abort_code(w)


def download_abort(node: canopen.RemoteNode, index: int, sub: int, data: bytes) -> int | None:
    """The abort code of an SDO download of raw bytes (None: accepted)."""
    return abort_code(lambda: node.sdo.download(index, sub, data))


def sdo_exchange(target, request: bytes, timeout_s: float = 1.0) -> bytes | None:
    """Send one raw SDO request frame (8 bytes) and return the drive's answer, or None."""
    mark = target.frames.mark()
    target.network.send_message(0x600 + target.node_id, request.ljust(8, b"\0"))
    got = target.frames.wait(lambda m: m.arbitration_id == 0x580 + target.node_id, timeout_s, mark)
    return None if got is None else bytes(got.data)


def abort_of(answer: bytes | None) -> int | None:
    """The abort code of a raw SDO answer (None if it is not an abort)."""
    if answer is None or answer[0] != 0x80:
        return None
    return struct.unpack_from("<I", answer, 4)[0]


def nmt(target, cs: int, node: int | None = None) -> None:
    """An NMT command (0x000: cs, node-ID; node 0 = all)."""
    target.network.send_message(0x000, bytes([cs, target.node_id if node is None else node]))


def operational(target, settle_s: float = 0.05) -> None:
    """NMT start of the drive."""
    target.node.nmt.state = "OPERATIONAL"
    time.sleep(settle_s)


def sync(target) -> None:
    """One SYNC (the canopen package's producer)."""
    target.network.sync.transmit()


def statusword(target) -> int:
    """0x6041 by SDO."""
    return target.node.sdo[0x6041].raw


def state(target) -> str:
    """The CiA 402 state by SDO."""
    return sw_state(statusword(target))


def controlword(target, cw: int) -> None:
    """0x6040 by SDO."""
    target.node.sdo[0x6040].raw = cw


def emcys(target, mark: int = 0) -> list[tuple[int, int, bytes]]:
    """EMCY frames of the drive from mark on: (code, error register, manufacturer bytes)."""
    return [(m.data[0] | (m.data[1] << 8), m.data[2], bytes(m.data[3:8]))
            for m in target.frames.since(mark, 0x80 + target.node_id)]


def wait_emcy(target, code: int, mark: int, timeout_s: float = 2.0):
    """The drive's EMCY with code from mark on, or None."""
    return target.frames.wait(lambda m: m.arbitration_id == 0x80 + target.node_id and
                              (m.data[0] | (m.data[1] << 8)) == code, timeout_s, mark)


def no_watchdog_trip(target) -> None:
    """The drive's wall-clock communication limit (0x2020 sub 2) to 4000 periods, as a
    lockstep master sets it, so that a test that enables without a sensor stream has 5 s."""
    target.node.sdo[0x2020][2].raw = 4000


class Encoder:
    """The joint encoder's PDOs into the drive's RPDO3/RPDO4 (mapped and enabled here by
    the master with canopen's PdoMap, as haac.hil.canopen_master does): joint positions
    and velocities in 2^-16 rad and 2^-16 rad/s."""

    def __init__(self, target, encoder_id: int = ENCODER_ID) -> None:
        self.target = target
        self.cobs = (0x180 + encoder_id, 0x280 + encoder_id)
        node = target.node
        node.rpdo.read()
        for n, sub, cob in ((3, 1, self.cobs[0]), (4, 2, self.cobs[1])):
            m = node.rpdo[n]
            m.clear()
            m.add_variable(0x2300, sub)
            m.add_variable(0x2301, sub)
            m.cob_id = cob
            m.trans_type = 1
            m.enabled = True
            m.save()

    def send(self, q=(0.0, 0.0), qdot=(0.0, 0.0)) -> None:
        """Both joints' PDOs (positions and velocities in rad, rad/s)."""
        for j in range(2):
            self.target.network.send_message(
                self.cobs[j], struct.pack("<ii", round(q[j] * 65536), round(qdot[j] * 65536)))


def tpdo2_torques(data: bytes) -> tuple[int, int, int]:
    """The default TPDO2 (torque demand 0x2310 sub 1, 2 as INTEGER24, statusword)."""
    t1 = int.from_bytes(data[0:3], "little", signed=True)
    t2 = int.from_bytes(data[3:6], "little", signed=True)
    return t1, t2, data[6] | (data[7] << 8)


def enable(target, mode: int = CSP, encoder: Encoder | None = None) -> Encoder:
    """The drive to OPERATION ENABLED in mode by SDO (0x6060, the controlword 0x06, 0x07, 0x0F),
    NMT operational, the encoder's PDOs mapped; returns the encoder."""
    enc = encoder or Encoder(target)
    no_watchdog_trip(target)
    target.node.sdo[0x6060].raw = mode
    operational(target)
    for cw in (0x06, 0x07, 0x0F):
        controlword(target, cw)
    assert state(target) == "OPERATION ENABLED", f"statusword 0x{statusword(target):04X}"
    return enc


def step(target, enc: Encoder, q=(0.0, 0.0), qdot=(0.0, 0.0), timeout_s: float = 1.0):
    """One cyclic period: the encoder's PDOs, SYNC; the drive's TPDO2 as (torque 1, torque 2,
    statusword) in 2^-8 N m, or None if none came."""
    mark = target.frames.mark()
    if enc is not None:
        enc.send(q, qdot)
    sync(target)
    got = target.frames.wait(lambda m: m.arbitration_id == 0x280 + target.node_id, timeout_s, mark)
    return None if got is None else tpdo2_torques(bytes(got.data))


def store(target, sub: int = 1) -> None:
    """0x1010 sub (1 all, 2 communication, 3 application) = "save"."""
    target.node.sdo[0x1010][sub].raw = SAVE
