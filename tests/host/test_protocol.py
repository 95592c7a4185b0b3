"""The CAN message set is defined once (firmware/proto/haac.dbc); the C code,
the C enums and the Python fast path agree with it."""

import ctypes
import random
import re
from pathlib import Path

import numpy as np
import pytest

from haac.proto import frames
from haac.drive.sil import library
from haac.proto import Codec
from haac.proto.gen_c import generate
from haac.proto.frames import PARAM

REPO = Path(__file__).resolve().parents[2]
GEN = REPO / "firmware" / "proto" / "gen"
codec = Codec()
HEADER = (GEN / "haac_can.h").read_text()


def test_generated_c_is_up_to_date(tmp_path):
    """`make gen` output equals the committed files."""
    for f in generate(REPO / "firmware" / "proto" / "haac.dbc", tmp_path):
        assert f.read_text() == (GEN / f.name).read_text(), f"{f.name} is stale: run `make gen`"


CTYPES = {"uint8_t": ctypes.c_uint8, "int8_t": ctypes.c_int8, "uint16_t": ctypes.c_uint16,
          "int16_t": ctypes.c_int16, "uint32_t": ctypes.c_uint32, "int32_t": ctypes.c_int32,
          "uint64_t": ctypes.c_uint64, "int64_t": ctypes.c_int64, "float": ctypes.c_float}


def c_struct(cname):
    body = re.search(r"struct haac_can_%s_t \{(.*?)\};" % cname, HEADER, re.S).group(1)
    fields = re.findall(r"^\s*(\w+) (\w+);", body, re.M)
    return type(cname, (ctypes.Structure,), {"_fields_": [(n, CTYPES[t]) for t, n in fields]}), fields


def c_name(frame_id):
    m = re.search(r"#define HAAC_CAN_(\w+)_FRAME_ID \(0x%xu\)" % frame_id, HEADER)
    return m.group(1).lower()


def raw_range(sig):
    lo = (sig.minimum - sig.offset) / sig.scale
    hi = (sig.maximum - sig.offset) / sig.scale
    return lo, hi


def random_raw(sig, rnd):
    lo, hi = raw_range(sig)
    if sig.is_float:
        return float(np.float32(rnd.uniform(lo, hi)))
    return rnd.randint(int(np.ceil(lo - 1e-9)), int(np.floor(hi + 1e-9)))


@pytest.mark.parametrize("msg", codec.db.messages, ids=lambda m: m.name)
def test_c_and_cantools_round_trip(msg):
    lib = library()
    cname = c_name(msg.frame_id)
    St, fields = c_struct(cname)
    pack = getattr(lib, f"haac_can_{cname}_pack")
    unpack = getattr(lib, f"haac_can_{cname}_unpack")
    sigs = msg.signals
    assert [n for _, n in fields] == [re.sub(r"(?<!^)(?<![_0-9])(?=[A-Z])", "_", s.name).lower() for s in sigs]
    rnd = random.Random(msg.frame_id)
    for _ in range(300):
        raw = {s.name: random_raw(s, rnd) for s in sigs}
        # Python -> C
        data = msg.encode(raw, scaling=False, strict=False)
        st = St()
        assert unpack(ctypes.byref(st), data, len(data)) == 0
        for s, (_, n) in zip(sigs, fields):
            assert getattr(st, n) == pytest.approx(raw[s.name], abs=0), (s.name, getattr(st, n), raw[s.name])
        # C -> Python
        st2 = St(**{n: raw[s.name] for s, (_, n) in zip(sigs, fields)})
        buf = ctypes.create_string_buffer(8)
        assert pack(buf, ctypes.byref(st2), msg.length) == msg.length
        back = msg.decode(buf.raw[: msg.length], scaling=False, decode_choices=False)
        for s in sigs:
            assert back[s.name] == raw[s.name]
        # and the physical values agree with the DBC's scaling
        phys = msg.decode(buf.raw[: msg.length], decode_choices=False)
        for s in sigs:
            assert phys[s.name] == pytest.approx(raw[s.name] * s.scale + s.offset, rel=1e-6, abs=1e-9)
    # too short a payload is refused
    st = St()
    assert unpack(ctypes.byref(st), b"\0" * 8, msg.length - 1) < 0


def test_fast_sensor_encoding_matches_dbc():
    rnd = random.Random(1)
    for _ in range(5000):
        q = rnd.uniform(-30000, 30000) if rnd.random() < 0.2 else rnd.uniform(-4, 4)
        v = rnd.uniform(-500, 500)
        seq = rnd.randint(0, 255)
        fid, ref = codec.encode("SensorJ1", Q=q, Qdot=v, Seq=seq)
        assert frames.encode_sensor(q, v, seq) == ref, (q, v, seq)
    with pytest.raises(ValueError):
        frames.encode_sensor(0.0, 600.0, 0)


def test_fast_torque_and_telemetry_decoding_match_dbc():
    rnd = random.Random(2)
    for _ in range(3000):
        vals = dict(Tau1=rnd.randint(-2 ** 23 + 1, 2 ** 23 - 1) / 256, Tau2=rnd.randint(-2 ** 23 + 1, 2 ** 23 - 1) / 256,
                    Seq=rnd.randint(0, 255), State=rnd.randint(0, 3), Sat1=rnd.randint(0, 1), Sat2=rnd.randint(0, 1),
                    CtrlFault=rnd.randint(0, 1))
        _, data = codec.encode("Torque", **vals)
        assert frames.decode_torque(data) == (vals["Tau1"], vals["Tau2"], vals["Seq"], vals["State"], vals["Sat1"],
                                              vals["Sat2"], vals["CtrlFault"])
        a, b = float(np.float32(rnd.uniform(-1e3, 1e3))), float(np.float32(rnd.uniform(-1e3, 1e3)))
        _, data = codec.encode("TelemPhatA", Phat1=a, Phat2=b)
        assert frames.decode_pair(data) == (a, b)


def test_fast_configuration_and_rig_frames_match_dbc():
    """Command, ParamSet, TrajSet, AccelIn, SegmentInfo as the host packs them, Ack as it reads
    it: equal to cantools' encoding of the DBC on random values."""
    rnd = random.Random(3)
    for _ in range(2000):
        cmd, arg, value = rnd.randint(1, 8), rnd.randint(0, 255), rnd.randint(0, 2 ** 32 - 1)
        assert frames.encode_command(cmd, arg, value) == codec.encode("Command", Cmd=cmd, Arg=arg, Value=value)[1]
        pid, index, x = rnd.randint(1, 26), rnd.randint(0, 7), float(np.float32(rnd.uniform(-1e6, 1e6)))
        assert frames.encode_param_set(pid, index, x) == codec.encode("ParamSet", ParamId=pid, Index=index,
                                                                      Value=x)[1]
        joint, field = rnd.randint(0, 1), rnd.randint(1, 5)
        assert frames.encode_traj_set(joint, field, x) == codec.encode("TrajSet", Joint=joint, Field=field,
                                                                       Value=x)[1]
        seq, a_g = rnd.randint(0, 2 ** 20), rnd.uniform(-2.047, 2.047)
        assert frames.encode_accel_in(seq, a_g) == codec.encode("AccelIn", Seq=seq % 65536, Accel=a_g)[1], a_g
        rpm, seg, ctrl = rnd.randint(0, 65535) / 10 + rnd.uniform(-0.04, 0.04), rnd.randint(0, 1000), rnd.randint(0, 2)
        rpm = min(max(rpm, 0.0), 6553.5)
        assert frames.encode_segment_info(rpm, seg, ctrl) == codec.encode("SegmentInfo", MotorSpeed=rpm,
                                                                          Segment=seg % 256, Controller=ctrl)[1], rpm
        ack = dict(Cmd=rnd.choice([*range(1, 9), 241, 242, 243]), Result=rnd.randint(-10, 0), State=rnd.randint(0, 3),
                   Arg=rnd.randint(0, 255), Value=x)
        assert frames.decode_ack(codec.encode("Ack", **ack)[1]) == (ack["Cmd"], ack["Result"], ack["State"],
                                                                   ack["Arg"], ack["Value"])
    # AccelIn clamps to the DBC's range; an empty AccelBatch slot is outside it
    assert frames.encode_accel_in(0, 9.0) == codec.encode("AccelIn", Seq=0, Accel=2.047)[1]
    assert frames.encode_accel_in(0, -9.0) == codec.encode("AccelIn", Seq=0, Accel=-2.047)[1]
    s0 = codec.by_name["AccelBatch"].get_signal_by_name("S0")
    assert frames.ACCEL_NO_SAMPLE * s0.scale < s0.minimum


def test_python_constants_match_value_tables():
    """The host's numbers of Command.Cmd, Ack.Cmd, TrajSet.Field and the state are the DBC's."""
    cmd = {v: k for k, v in value_table("Command", "Cmd").items()}
    assert (frames.CMD_ENABLE, frames.CMD_DISABLE, frames.CMD_CLEAR_FAULT, frames.CMD_SELECT_CONTROLLER,
            frames.CMD_START_STREAM, frames.CMD_STOP_STREAM, frames.CMD_START_ACCEL, frames.CMD_STOP_ACCEL) == \
        tuple(cmd[n] for n in ("Enable", "Disable", "ClearFault", "SelectController", "StartStream", "StopStream",
                               "StartAccel", "StopAccel"))
    ack = {v: k for k, v in value_table("Ack", "Cmd").items()}
    assert (frames.ACK_PARAM_SET, frames.ACK_TRAJ_SET, frames.ACK_PARAM_GET) == \
        (ack["ParamSet"], ack["TrajSet"], ack["ParamGet"])
    field = {v: k for k, v in value_table("TrajSet", "Field").items()}
    assert (frames.TRAJ_AMP, frames.TRAJ_FREQ, frames.TRAJ_PHASE, frames.TRAJ_OFFSET, frames.TRAJ_RATE) == \
        tuple(field[n] for n in ("AmpRad", "FreqHz", "PhaseRad", "OffsetRad", "RateRadS"))
    assert (frames.TRAJ_EXC_AMP, frames.TRAJ_EXC_PERIOD, frames.TRAJ_EXC_LO, frames.TRAJ_EXC_HI) == \
        tuple(field[n] for n in ("ExcAmpNm", "ExcPeriodSteps", "ExcLineLo", "ExcLineHi"))
    assert value_table("Ack", "State")[frames.STATE_RUN] == "Run"
    # the controllers' numbers (Heartbeat.Controller; SegmentInfo.Controller and SelectController's Arg
    # use the same) as the simulator and the vib readers name them
    from haac.proto import registry
    from haac.proto.frames import CONTROLLERS
    dbc_name = {law.name: law.dbc for law in registry.table().laws}
    assert {dbc_name[k]: v for k, v in CONTROLLERS.items()} == {v: k for k, v in value_table("Heartbeat",
                                                                                             "Controller").items()}
    assert value_table("SegmentInfo", "Controller") == value_table("Heartbeat", "Controller")
    assert value_table("TelemStatus", "Controller") == value_table("Heartbeat", "Controller")
    assert {k.upper(): v for k, v in frames.PROTOCOLS.items()} == {v.upper(): k for k, v in value_table(
        "BootInfo", "Protocol").items()}


def range_gaps(db):
    """Every (message, signal, value) of a DBC value table outside its signal's range, or beyond
    what the signal's bits carry."""
    out = []
    for m in db.messages:
        for s in m.signals:
            if not s.choices:
                continue
            raw_lo, raw_hi = (-(1 << (s.length - 1)), (1 << (s.length - 1)) - 1) if s.is_signed else (0, (1 << s.length) - 1)
            for v in s.choices:
                if not (s.minimum <= int(v) <= s.maximum and raw_lo <= int(v) <= raw_hi):
                    out.append((m.name, s.name, int(v)))
    return out


def test_signal_ranges_cover_their_value_tables():
    """No DBC signal refuses a value of its own value table: the drive and cantools check the range
    (an encoder refuses a value outside it), so a table that outgrew its range would fail on the bus."""
    assert range_gaps(codec.db) == []


def test_a_range_left_behind_its_value_table_is_found(tmp_path):
    """The mutant the test above guards against: one more law in a value table, its range left behind."""
    import cantools
    text = (REPO / "firmware/proto/haac.dbc").read_text()
    extra = len(frames.CONTROLLERS)
    grown = re.sub(r"^(VAL_ 1793 Controller .*) ;$", rf'\g<1> {extra} "EXTRA" ;', text, count=1, flags=re.M)
    assert grown != text
    (tmp_path / "x.dbc").write_text(grown)
    assert range_gaps(cantools.database.load_file(str(tmp_path / "x.dbc"))) == [("Heartbeat", "Controller", extra)]


def test_refusals_name_the_dbc_value_tables():
    from haac.link import ack_text
    assert ack_text(1, -4, 2) == "command Enable: EState (-4) in state Run"
    assert ack_text(241, -3, 1, what="parameter 3[0] = 1e9") == "parameter 3[0] = 1e9: ERange (-3) in state Idle"
    assert ack_text(99) == "command 99"


def value_table(msg, sig):
    return {int(k): str(v) for k, v in codec.by_name[msg].get_signal_by_name(sig).choices.items()}


def c_enum(path, prefix):
    text = (REPO / path).read_text()
    return {int(v): n for n, v in re.findall(r"\b(%s\w+) = (\d+)" % prefix, text) if not n.endswith("_ID_MAX")}


def c_choices(path, prefix, choice):
    """The enumerators `prefix`X = `choice`X_CHOICE of a C header (the DBC's value, through cantools'
    macro) as {X: X}; an enumerator given another way fails."""
    text = (REPO / path).read_text()
    pairs = re.findall(r"\b%s(\w+) = (\S+?),?$" % prefix, text, re.M)
    assert pairs
    for name, value in pairs:
        assert value == f"{choice}{name}_CHOICE", f"{prefix}{name} = {value}: not its DBC value {choice}{name}_CHOICE"
    return [name for name, _ in pairs]


def camel(name, prefix):
    return "".join(p.capitalize() for p in name[len(prefix):].lower().split("_"))


def test_c_enums_match_value_tables():
    params = c_enum("firmware/proto/gen/ctrl_params_gen.h", "PARAM_")
    dbc = value_table("ParamSet", "ParamId")
    assert {k: camel(v, "PARAM_") for k, v in params.items()} == dbc
    assert {PARAM[n]: n for n in PARAM} == {k: v.lower()[6:] for k, v in params.items()}
    cmds = c_choices("firmware/proto/proto.h", "PROTO_CMD_", "HAAC_CAN_COMMAND_CMD_")
    assert sorted(camel(v, "") for v in cmds) == sorted(value_table("Command", "Cmd").values())
    faults = c_enum("firmware/app/drive.h", "DRIVE_FAULT_")
    names = {k: camel(v, "DRIVE_FAULT_") for k, v in faults.items()}
    names = {k: {"Control": "ControlError", "CanTx": "CanTx", "Hard": "HardFault"}.get(v, v) for k, v in names.items()}
    assert names == value_table("DriveFault", "FaultCode")
    errs = {int(v): n for n, v in re.findall(r"\bHAAC_(\w+) = (-?\d+)", (REPO / "firmware/include/haac_err.h").read_text())}
    assert {k: ("E" + n[1:].capitalize() if n.startswith("E") else n.capitalize()) for k, n in errs.items()} == \
        value_table("Ack", "Result")
    traj = c_choices("firmware/proto/proto.h", "PROTO_TRAJ_", "HAAC_CAN_TRAJ_SET_FIELD_")
    assert sorted(camel(v, "") for v in traj) == sorted(value_table("TrajSet", "Field").values())


def test_frame_ids_match_python_constants():
    for name, const in [("SensorJ1", frames.SENSOR_IDS[0]), ("SensorJ2", frames.SENSOR_IDS[1]),
                        ("Torque", frames.TORQUE_ID), ("Ack", frames.ACK_ID),
                        ("Command", frames.COMMAND_ID), ("ParamSet", frames.PARAM_SET_ID),
                        ("TrajSet", frames.TRAJ_SET_ID), ("Heartbeat", frames.HEARTBEAT_ID),
                        ("DriveFault", frames.DRIVE_FAULT_ID), ("AccelBatch", frames.ACCEL_BATCH_ID),
                        ("AccelIn", frames.ACCEL_IN_ID), ("SegmentInfo", frames.SEGMENT_INFO_ID),
                        ("AccelStatus", frames.ACCEL_STATUS_ID), ("DriveHealth", frames.DRIVE_HEALTH_ID)]:
        assert codec.id(name) == const, name
    drive_tx = sorted(m.frame_id for m in codec.db.messages if m.senders == ["Drive"])
    assert sorted(frames.DRIVE_TX_IDS) == drive_tx
    host_tx = sorted(m.frame_id for m in codec.db.messages if m.senders == ["Host"])
    assert sorted(frames.DRIVE_RX_IDS) == host_tx


def test_protocol_doc_is_generated():
    """docs/protocol.md is `make gen` output, not hand-edited."""
    from haac.proto.doc import render
    assert (REPO / "docs" / "protocol.md").read_text() == render(codec.db), "run `make gen`"


def test_bus_load_under_half():
    from haac.proto.doc import RATES, load_table
    for title, rates in RATES.items():
        _, load, _ = load_table(codec.db, rates)
        assert load <= 0.5, (title, load)


def test_the_node_independent_group_data_is_never_offset():
    """UpdateGroupData (BO_ attribute NodeIndependent = 1) keeps 0x7F0 on every node: in the per-node
    table of docs/protocol.md, in the host's Drive and in the generated C (no node offset applied)."""
    import can

    from haac.drive.device import Drive

    row = "| UpdateGroupData | " + " | ".join(["0x7F0"] * 5) + " |"
    assert row in (REPO / "docs" / "protocol.md").read_text()
    assert int(codec.db.get_message_by_name("UpdateGroupData").dbc.attributes["NodeIndependent"].value) == 1
    with can.Bus(interface="virtual", channel="bcast-test") as bus:
        assert Drive(bus, node=3)._ids["UpdateGroupData"] == 0x7F0
        assert Drive(bus, node=3)._ids["UpdateData"] == 0x401 + 2 * 0x2C
    h = (REPO / "firmware" / "proto" / "gen" / "haac_can.h").read_text()
    assert "#define HAAC_CAN_UPDATE_GROUP_DATA_FRAME_ID (0x7f0u)" in h
