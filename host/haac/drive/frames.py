"""Hot-path encoding of the drive's frames, equal to the DBC's.

cantools encodes and decodes every frame correctly but costs tens of
microseconds a frame; a 10 s run at 800 Hz exchanges ~60 000 frames. These
functions do the few messages of the control loop with struct and the
scalings of firmware/proto/haac.dbc; tests/host/test_protocol.py checks them
bit-for-bit against cantools on random values. Everything else uses
haac.proto.Codec (cantools).

The codec works on the payload as two little-endian 32-bit words
(``sensor_words``, ``torque_fields``); these ``@jitable`` functions are also
what the compiled loop of haac.sim.fast inlines, on integer views of its frame
buffers, so both loops encode and decode with this code.
"""

import struct

from haac.jitable import jitable

SENSOR_IDS = (0x100, 0x101)
TORQUE_ID = 0x110
TELEM_S_ID = 0x120
TELEM_PHAT_A_ID = 0x121
TELEM_PHAT_B_ID = 0x122
TELEM_KAPPA2_ID = 0x123
TELEM_STATUS_ID = 0x124
ACCEL_BATCH_ID = 0x140
ACCEL_IN_ID = 0x141
ACCEL_STATUS_ID = 0x142
COMMAND_ID = 0x200
PARAM_SET_ID = 0x201
TRAJ_SET_ID = 0x202
ACK_ID = 0x210
SEGMENT_INFO_ID = 0x300
HEARTBEAT_ID = 0x701
DRIVE_HEALTH_ID = 0x702
DRIVE_FAULT_ID = 0x080
# every frame the drive sends / receives (the DBC's messages with sender Drive
# / Host; tests/host/test_protocol.py checks both)
DRIVE_RX_IDS = (*SENSOR_IDS, ACCEL_IN_ID, COMMAND_ID, PARAM_SET_ID, TRAJ_SET_ID, SEGMENT_INFO_ID)
DRIVE_TX_IDS = (DRIVE_FAULT_ID, TORQUE_ID, TELEM_S_ID, TELEM_PHAT_A_ID, TELEM_PHAT_B_ID, TELEM_KAPPA2_ID,
                TELEM_STATUS_ID, ACCEL_BATCH_ID, ACCEL_STATUS_ID, ACK_ID, HEARTBEAT_ID, DRIVE_HEALTH_ID)

Q_SCALE = 65536.0          # SensorJx.Q raw per rad
QDOT_SCALE = 16384.0       # SensorJx.Qdot raw per rad/s
TORQUE_SCALE = 256.0       # Torque.TauX raw per N m
Q_RAW_MAX = 2147483647
QDOT_RAW_MAX = (1 << 23) - 1

_pack_words = struct.Struct("<II").pack
_unpack_words = struct.Struct("<II").unpack
_ff = struct.Struct("<ff")
# |x| below these, in raw units, rounds into the signal's range (rounding half away from zero)
_Q_FIT = Q_RAW_MAX + 0.5
_QDOT_FIT = QDOT_RAW_MAX + 0.5


@jitable
def _round(x):
    """Round half away from zero (the DBC encoders' rounding); |x| < 2^62."""
    return int(x + 0.5) if x >= 0 else -int(-x + 0.5)


@jitable
def sensor_words(q_rad, qdot_rad_s, seq):
    """SensorJx payload as (word0, word1, ok); ok is False (words 0) outside the DBC range or
    for a value that is not finite."""
    x = q_rad * Q_SCALE
    y = qdot_rad_s * QDOT_SCALE
    if not (abs(x) < _Q_FIT and abs(y) < _QDOT_FIT):
        return 0, 0, False
    q = _round(x)
    v = _round(y)
    return q & 0xFFFFFFFF, (v & 0xFFFFFF) | ((seq & 0xFF) << 24), True


def encode_sensor(q_rad, qdot_rad_s, seq):
    """SensorJx payload; raises ValueError outside the DBC range."""
    w0, w1, ok = sensor_words(q_rad, qdot_rad_s, seq)
    if not ok:
        raise ValueError(f"sensor value out of range: q={q_rad} rad, qdot={qdot_rad_s} rad/s")
    return _pack_words(w0, w1)


def sensor_wire_values(q_rad, qdot_rad_s):
    """The values the drive receives after the wire quantisation."""
    return _round(q_rad * Q_SCALE) / Q_SCALE, _round(qdot_rad_s * QDOT_SCALE) / QDOT_SCALE


@jitable
def _s24(x):
    return x - (1 << 24) if x & 0x800000 else x


@jitable
def torque_fields(lo, hi):
    """Torque payload words (non-negative ints) -> (tau1_nm, tau2_nm, seq, state, sat1, sat2, ctrl_fault)."""
    t1 = _s24(lo & 0xFFFFFF)
    t2 = _s24(((lo >> 24) | (hi << 8)) & 0xFFFFFF)
    st = (hi >> 24) & 0xFF
    return (t1 / TORQUE_SCALE, t2 / TORQUE_SCALE, (hi >> 16) & 0xFF, st & 0x3, (st >> 2) & 1, (st >> 3) & 1,
            (st >> 4) & 1)


def decode_torque(data):
    """Torque payload -> (tau1_nm, tau2_nm, seq, state, sat1, sat2, ctrl_fault)."""
    return torque_fields(*_unpack_words(bytes(data[:8])))


def decode_pair(data):
    """TelemS / TelemPhatA / TelemPhatB / TelemKappa2: two float32."""
    return _ff.unpack(bytes(data[:8]))


def decode_telem_status(data):
    seq, state, fault, ctrl_num, flags, rxbad = struct.unpack("<BBBBHH", bytes(data[:8]))
    return {"seq": seq, "state": state, "fault": fault, "controller": ctrl_num & 0xF,
            "numeric": ctrl_num >> 4, "flags": flags, "rx_bad": rxbad}
