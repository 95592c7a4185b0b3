"""Hot-path encoding of the drive's frames, equal to the DBC's.

cantools encodes and decodes every frame correctly but costs tens of
microseconds a frame; a 10 s run at 800 Hz exchanges ~60 000 frames. These
functions do the few messages of the control loop with struct and the
scalings of firmware/proto/haac.dbc; tests/host/test_protocol.py checks them
bit-for-bit against cantools on random values. Everything else uses
haac.proto.Codec (cantools).
"""

from __future__ import annotations

import struct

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
PARAM_GET_ID = 0x203
ACK_ID = 0x210
SEGMENT_INFO_ID = 0x300
HEARTBEAT_ID = 0x701
DRIVE_FAULT_ID = 0x080
# every frame the drive sends / receives (the DBC's messages with sender Drive
# / Host; tests/host/test_protocol.py checks both)
DRIVE_RX_IDS = (*SENSOR_IDS, ACCEL_IN_ID, COMMAND_ID, PARAM_SET_ID, TRAJ_SET_ID, PARAM_GET_ID, SEGMENT_INFO_ID)
DRIVE_TX_IDS = (DRIVE_FAULT_ID, TORQUE_ID, TELEM_S_ID, TELEM_PHAT_A_ID, TELEM_PHAT_B_ID, TELEM_KAPPA2_ID,
                TELEM_STATUS_ID, ACCEL_BATCH_ID, ACCEL_STATUS_ID, ACK_ID, HEARTBEAT_ID)

Q_SCALE = 65536.0          # SensorJx.Q raw per rad
QDOT_SCALE = 16384.0       # SensorJx.Qdot raw per rad/s
TORQUE_SCALE = 256.0       # Torque.TauX raw per N m
Q_RAW_MAX = 2147483647
QDOT_RAW_MAX = (1 << 23) - 1

_pack_sensor = struct.Struct("<iI").pack
_unpack_torque = struct.Struct("<II").unpack
_ff = struct.Struct("<ff")


def _round(x: float) -> int:
    """Round half away from zero (the DBC encoders' rounding)."""
    return int(x + 0.5) if x >= 0 else -int(-x + 0.5)


def encode_sensor(q_rad: float, qdot_rad_s: float, seq: int) -> bytes:
    """SensorJx payload; raises ValueError outside the DBC range.

    Parameters
    ----------
    q_rad, qdot_rad_s : float
        Position and velocity of the joint.
    seq : int
        Sequence number of the set (sent mod 256).
    """
    q = _round(q_rad * Q_SCALE)
    v = _round(qdot_rad_s * QDOT_SCALE)
    if not -Q_RAW_MAX <= q <= Q_RAW_MAX or not -QDOT_RAW_MAX <= v <= QDOT_RAW_MAX:
        raise ValueError(f"sensor value out of range: q={q_rad} rad, qdot={qdot_rad_s} rad/s")
    return _pack_sensor(q, (v & 0xFFFFFF) | ((seq & 0xFF) << 24))


def sensor_wire_values(q_rad: float, qdot_rad_s: float) -> tuple[float, float]:
    """The values the drive receives after the wire quantisation.

    Parameters
    ----------
    q_rad, qdot_rad_s : float
        Position and velocity of the joint.
    """
    return _round(q_rad * Q_SCALE) / Q_SCALE, _round(qdot_rad_s * QDOT_SCALE) / QDOT_SCALE


def _s24(x: int) -> int:
    return x - (1 << 24) if x & 0x800000 else x


def decode_torque(data: bytes) -> tuple[float, float, int, int, int, int, int]:
    """Torque payload -> (tau1_nm, tau2_nm, seq, state, sat1, sat2, ctrl_fault)."""
    lo, hi = _unpack_torque(bytes(data[:8]))
    word = lo | (hi << 32)
    t1 = _s24(word & 0xFFFFFF)
    t2 = _s24((word >> 24) & 0xFFFFFF)
    seq = (word >> 48) & 0xFF
    st = (word >> 56) & 0xFF
    return (t1 / TORQUE_SCALE, t2 / TORQUE_SCALE, seq, st & 0x3, (st >> 2) & 1, (st >> 3) & 1,
            (st >> 4) & 1)


def decode_pair(data: bytes) -> tuple[float, float]:
    """TelemS / TelemPhatA / TelemPhatB / TelemKappa2: two float32."""
    a, b = _ff.unpack(bytes(data[:8]))
    return float(a), float(b)
