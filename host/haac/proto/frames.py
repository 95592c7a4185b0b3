"""Hot-path encoding of the drive's frames, equal to the DBC's.

cantools encodes and decodes every frame correctly but costs tens of
microseconds a frame; a 10 s run at 800 Hz exchanges ~60 000 frames. These
functions do the few messages of the control loop with struct and the
scalings of firmware/proto/haac.dbc; tests/host/test_protocol.py checks them
bit-for-bit against cantools on random values. Everything else uses
haac.proto.Codec (cantools).

The codec works on the payload as two little-endian 32-bit words
(``sensor_words``, ``torque_fields``); these ``@jitable`` functions are also
what the compiled loop of haac.run.fast inlines, on integer views of its frame
buffers, so both loops encode and decode with this code.
"""

from __future__ import annotations

import struct

from haac.jitable import jitable
from haac.proto import registry as _registry
from haac.proto.params import table as _param_table
from haac.proto.telemetry_table import FRAME_IDS as TELEMETRY_IDS

SENSOR_IDS = (0x100, 0x101)
TORQUE_ID = 0x110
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
DRIVE_HEALTH_ID = 0x702
BOOT_INFO_ID = 0x703
FIRMWARE_INFO_ID = 0x704
UPDATE_ACK_ID = 0x3F0
UPDATE_HASH_ID = 0x3F1
UPDATE_BEGIN_ID = 0x400
UPDATE_DATA_ID = 0x401
UPDATE_END_ID = 0x402
UPDATE_GROUP_DATA_ID = 0x7F0  # node-independent: the same on every node
DRIVE_FAULT_ID = 0x080
# the trace (docs/trace.md): requests, then the drive's answer and readout frames
TRACE_CHANNEL_ID, TRACE_TRIGGER_ID, TRACE_ARM_ID, TRACE_READ_ID = 0x218, 0x219, 0x21A, 0x21B
TRACE_ACK_ID, TRACE_DATA_ID = 0x6C0, 0x6C1
# every frame the drive sends / receives (the DBC's messages with sender Drive
# / Host; tests/host/test_protocol.py checks both); the telemetry frames are
# the table's (haac.proto.telemetry_table, from firmware/proto/haac_telemetry.toml)
DRIVE_RX_IDS = (*SENSOR_IDS, ACCEL_IN_ID, COMMAND_ID, PARAM_SET_ID, TRAJ_SET_ID, PARAM_GET_ID, SEGMENT_INFO_ID,
                TRACE_CHANNEL_ID, TRACE_TRIGGER_ID, TRACE_ARM_ID, TRACE_READ_ID, UPDATE_BEGIN_ID, UPDATE_DATA_ID,
                UPDATE_END_ID, UPDATE_GROUP_DATA_ID)
DRIVE_TX_IDS = (DRIVE_FAULT_ID, TORQUE_ID, *TELEMETRY_IDS, ACCEL_BATCH_ID, ACCEL_STATUS_ID, ACK_ID, TRACE_ACK_ID,
                TRACE_DATA_ID, HEARTBEAT_ID, DRIVE_HEALTH_ID, BOOT_INFO_ID, FIRMWARE_INFO_ID, UPDATE_ACK_ID,
                UPDATE_HASH_ID)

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
def _round(x: float) -> int:
    """Round half away from zero (the DBC encoders' rounding); |x| < 2^62."""
    return int(x + 0.5) if x >= 0 else -int(-x + 0.5)


@jitable
def sensor_words(q_rad: float, qdot_rad_s: float, seq: int) -> tuple[int, int, bool]:
    """SensorJx payload as (word0, word1, ok); ok is False (words 0) outside the DBC range or
    for a value that is not finite. The compiled loop (haac.run.fast) inlines it.

    Parameters
    ----------
    q_rad, qdot_rad_s : float
        Position and velocity of the joint.
    seq : int
        Sequence number of the set (sent mod 256).
    """
    x = q_rad * Q_SCALE
    y = qdot_rad_s * QDOT_SCALE
    if not (abs(x) < _Q_FIT and abs(y) < _QDOT_FIT):
        return 0, 0, False
    q = _round(x)
    v = _round(y)
    return q & 0xFFFFFFFF, (v & 0xFFFFFF) | ((seq & 0xFF) << 24), True


def encode_sensor(q_rad: float, qdot_rad_s: float, seq: int) -> bytes:
    """SensorJx payload; raises ValueError outside the DBC range.

    Parameters
    ----------
    q_rad, qdot_rad_s : float
        Position and velocity of the joint.
    seq : int
        Sequence number of the set (sent mod 256).
    """
    w0, w1, ok = sensor_words(q_rad, qdot_rad_s, seq)
    if not ok:
        raise ValueError(f"sensor value out of range: q={q_rad} rad, qdot={qdot_rad_s} rad/s")
    return _pack_words(w0, w1)


def sensor_wire_values(q_rad: float, qdot_rad_s: float) -> tuple[float, float]:
    """The values the drive receives after the wire quantisation.

    Parameters
    ----------
    q_rad, qdot_rad_s : float
        Position and velocity of the joint.
    """
    return _round(q_rad * Q_SCALE) / Q_SCALE, _round(qdot_rad_s * QDOT_SCALE) / QDOT_SCALE


@jitable
def _s24(x: int) -> int:
    return x - (1 << 24) if x & 0x800000 else x


@jitable
def torque_fields(lo: int, hi: int) -> tuple[float, float, int, int, int, int, int]:
    """Torque payload words -> (tau1_nm, tau2_nm, seq, state, sat1, sat2, ctrl_fault). The
    compiled loop (haac.run.fast) inlines it.

    Parameters
    ----------
    lo, hi : int
        The payload's bytes 0-3 and 4-7 as little-endian unsigned 32-bit words.
    """
    t1 = _s24(lo & 0xFFFFFF)
    t2 = _s24(((lo >> 24) | (hi << 8)) & 0xFFFFFF)
    st = (hi >> 24) & 0xFF
    return (t1 / TORQUE_SCALE, t2 / TORQUE_SCALE, (hi >> 16) & 0xFF, st & 0x3, (st >> 2) & 1, (st >> 3) & 1,
            (st >> 4) & 1)


def decode_torque(data: bytes) -> tuple[float, float, int, int, int, int, int]:
    """Torque payload -> (tau1_nm, tau2_nm, seq, state, sat1, sat2, ctrl_fault)."""
    return torque_fields(*_unpack_words(bytes(data[:8])))


def decode_pair(data: bytes) -> tuple[float, float]:
    """A payload's two little-endian 32-bit words as float32 (TelemS, TelemPhatA/B, TelemKappa2; the
    run.csv telemetry columns)."""
    a, b = _ff.unpack(bytes(data[:8]))
    return float(a), float(b)


# ---- the configuration and rig frames (Command, ParamSet, TrajSet, Ack, AccelIn, SegmentInfo),
# checked against cantools by tests/host/test_protocol.py like the loop's frames ----

# Command.Cmd and Ack.Cmd: the numbers of the DBC's value tables (their names, for messages, come
# from the DBC itself: haac.proto.choice_name)
CMD_ENABLE, CMD_DISABLE, CMD_CLEAR_FAULT, CMD_SELECT_CONTROLLER = 1, 2, 3, 4
CMD_START_STREAM, CMD_STOP_STREAM, CMD_START_ACCEL, CMD_STOP_ACCEL = 5, 6, 7, 8
ACK_PARAM_SET, ACK_TRAJ_SET, ACK_PARAM_GET = 241, 242, 243
TRAJ_AMP, TRAJ_FREQ, TRAJ_PHASE, TRAJ_OFFSET, TRAJ_RATE = 1, 2, 3, 4, 5  # TrajSet.Field
TRAJ_EXC_AMP, TRAJ_EXC_PERIOD, TRAJ_EXC_LO, TRAJ_EXC_HI = 17, 18, 19, 20  # the drive's excitation (excite.h)
STATE_RUN = 2  # Torque.State / Ack.State / Heartbeat.State
# Command SelectController: Arg (Heartbeat.Controller, SegmentInfo.Controller) and Value, the
# models (0x2010 sub 2, the in-process drive's and haac-drive's --model): name -> number, from the
# registry of laws and models (firmware/proto/haac_registry.toml)
CONTROLLERS = _registry.controllers()
PRESETS = _registry.presets()
MODELS = _registry.models()
PROTOCOLS = {"dbc": 0, "canopen": 1}  # BootInfo.Protocol (the drive's --protocol)
# ParamSet.ParamId / ParamGet.ParamId, by haac sim's --param names
# ParamId by name, from the parameter table (firmware/proto/haac_params.toml)
PARAM = {p.name: p.id for p in _param_table().params}

ACCEL_IN_SCALE_G = 1e-6         # AccelIn.Accel g per raw
ACCEL_IN_RAW_MAX = 2047000      # AccelIn.Accel range, raw
ACCEL_NO_SAMPLE = -32768        # AccelBatch.Sx raw of a slot without a sample (outside the DBC range)
SPEED_SCALE_RPM = 0.1           # SegmentInfo.MotorSpeed rpm per raw

_cmd = struct.Struct("<BBI")      # Command: Cmd, Arg, Value
_set = struct.Struct("<BBf")      # ParamSet / TrajSet: id, index, Value (float32)
_ack = struct.Struct("<BbBBf")    # Ack: Cmd, Result, State, Arg, Value (float32)
_accel_in = struct.Struct("<Hi")  # AccelIn: Seq, Accel
_segment = struct.Struct("<HBB")  # SegmentInfo: MotorSpeed, Segment, Controller


def encode_command(cmd: int, arg: int = 0, value: int = 0) -> bytes:
    """Command payload (6 bytes).

    Parameters
    ----------
    cmd : int
        Command.Cmd (``CMD_*``).
    arg, value : int
        Command.Arg (0..255) and Command.Value (0..2^32 - 1).
    """
    return _cmd.pack(cmd, arg, value)


def encode_param_set(param_id: int, index: int, value: float) -> bytes:
    """ParamSet payload (6 bytes).

    Parameters
    ----------
    param_id : int
        ParamSet.ParamId (the DBC's value table).
    index : int
        Element of a vector parameter.
    value : float
        The value in SI units (sent as float32).
    """
    return _set.pack(param_id, index, value)


def encode_traj_set(joint: int, field_id: int, value: float) -> bytes:
    """TrajSet payload (6 bytes).

    Parameters
    ----------
    joint : int
        TrajSet.Joint (0 or 1).
    field_id : int
        TrajSet.Field (the DBC's value table).
    value : float
        The value in SI units (sent as float32).
    """
    return _set.pack(joint, field_id, value)


def decode_ack(data: bytes) -> tuple[int, int, int, int, float]:
    """Ack payload -> (cmd, result, state, arg, value)."""
    c, result, state, arg, value = _ack.unpack(bytes(data[:8]))
    return c, result, state, arg, float(value)


def encode_accel_in(seq: int, accel_g: float) -> bytes:
    """AccelIn payload (6 bytes): one accelerometer sample, clamped to the DBC's range.

    Parameters
    ----------
    seq : int
        Sample number (sent mod 65536).
    accel_g : float
        Acceleration in g.
    """
    raw = round(accel_g / ACCEL_IN_SCALE_G)  # as cantools encodes it: value / scale, half to even
    return _accel_in.pack(seq & 0xFFFF, max(-ACCEL_IN_RAW_MAX, min(ACCEL_IN_RAW_MAX, raw)))


def encode_segment_info(speed_rpm: float, segment: int, controller: int) -> bytes:
    """SegmentInfo payload (4 bytes).

    Parameters
    ----------
    speed_rpm : float
        Motor speed of the segment, 0..6553.5 rpm.
    segment : int
        Segment number (sent mod 256).
    controller : int
        SegmentInfo.Controller (`CONTROLLERS`).
    """
    return _segment.pack(round(speed_rpm / SPEED_SCALE_RPM), segment & 0xFF, controller)

