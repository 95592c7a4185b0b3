"""The telemetry is defined once (firmware/proto/haac_telemetry.toml, layouts from the DBC):
the generated C and Python are fresh, the drive sends the table's frames in its order, the
C packing and the host's run.csv decoding agree with the table and the DBC, and the loader
refuses a table that disagrees with the DBC."""

import ctypes
import random
import re
from pathlib import Path

import numpy as np
import pytest

from haac.proto import frames
from haac.drive.sil import SilDrive, library
from haac.proto import Codec, telemetry, telemetry_table
from haac.run import base as runbase
from haac.run import runner

REPO = Path(__file__).resolve().parents[2]
TABLE = telemetry.load()
codec = Codec()


def test_generated_files_are_fresh(tmp_path):
    """`make gen` output equals the committed files."""
    committed = [telemetry.GEN_DIR / "haac_telem.h", telemetry.GEN_DIR / "haac_telem.c", telemetry.PY_PATH]
    for new, old in zip(telemetry.generate(tmp_path, tmp_path / "telemetry_table.py"), committed):
        assert new.read_text() == old.read_text(), f"{old.name} is stale: run `make gen`"


def test_table_is_the_dbc_telemetry():
    """Every Telem* message of the DBC is in the table, with the DBC's id and length; the drive
    sends them (DRIVE_TX_IDS); run.csv is the host's columns, then the table's."""
    dbc = sorted(m.name for m in codec.db.messages if m.name.startswith("Telem"))
    assert sorted(fr.message for fr in TABLE.frames) == dbc
    for name, fid, length in telemetry_table.FRAMES:
        assert (codec.by_name[name].frame_id, codec.by_name[name].length) == (fid, length), name
        assert fid in frames.DRIVE_TX_IDS
    for n in (1, 2):
        assert runbase.columns(n) == runbase.host_columns(n) + [c.name for c in TABLE.columns]
        assert len(set(runbase.columns(n))) == len(runbase.columns(n))


def test_drive_sends_the_table_in_its_order():
    """Streaming at decimation 1, each step's frames are the send list, in the table's order, then
    Torque (SIL: the order queued)."""
    from haac.link import SilLink
    from haac.run.scenario import Scenario

    sc = Scenario(duration_s=0.01)
    link = SilLink(sc)
    runner.configure(link, sc, telem_decimation=1)
    link.recv(0)
    link.queue.clear()
    for k in range(3):
        for fid in frames.SENSOR_IDS:
            link.send(fid, frames.encode_sensor(0.0, 0.0, k))
        ids = []
        while not ids or ids[-1] != frames.TORQUE_ID:
            f = link.recv(0)
            assert f is not None
            ids.append(f[0])
        assert [i for i in ids if i != frames.TORQUE_ID and i in telemetry_table.FRAME_IDS] == \
            list(telemetry_table.FRAME_IDS)
        link.advance()


# ---- the generated C (in the SIL library) against the table and the DBC ----

def _config(name):
    text = (REPO / "firmware" / "include" / "haac_config.h").read_text()
    return int(re.search(r"#define %s (\d+)" % name, text).group(1))


J, P = _config("HAAC_MAX_JOINTS"), _config("HAAC_MAX_PARAMS")
CTYPES = {"uint8_t": ctypes.c_uint8, "int8_t": ctypes.c_int8, "uint16_t": ctypes.c_uint16,
          "int16_t": ctypes.c_int16, "uint32_t": ctypes.c_uint32, "int32_t": ctypes.c_int32, "float": ctypes.c_float}


class Result(ctypes.Structure):
    """ctrl_result_t of firmware/core/ctrl_backend.h."""
    _fields_ = [("torque_q16", ctypes.c_int32 * J), ("s", ctypes.c_float * J), ("kappa2", ctypes.c_float * J),
                ("qd_rad", ctypes.c_float * J), ("p_hat", ctypes.c_float * P), ("flags", ctypes.c_uint32)]


class Drive(ctypes.Structure):
    """haac_telem_drive_t of the generated header."""
    _fields_ = [(name, CTYPES[ctype]) for name, ctype in TABLE.drive_fields]


def _c():
    lib = library()
    lib.haac_telem_pack.restype = ctypes.c_uint8
    lib.haac_telem_pack.argtypes = [ctypes.c_uint32, ctypes.POINTER(Result), ctypes.POINTER(Drive), ctypes.c_char_p]
    lib.haac_telem_unpack.restype = ctypes.c_int
    lib.haac_telem_unpack.argtypes = [ctypes.c_uint32, ctypes.c_char_p, ctypes.c_uint8, ctypes.POINTER(Result),
                                      ctypes.POINTER(Drive)]
    return lib


def _random(rnd):
    r, d = Result(), Drive()
    for name in ("s", "kappa2", "qd_rad", "p_hat"):
        arr = getattr(r, name)
        for i in range(len(arr)):
            arr[i] = float(np.float32(rnd.uniform(-1e3, 1e3)))
    r.flags = rnd.randint(0, 0xFFFF)  # CtrlFlags' 16 bits
    for sig in (s for fr in TABLE.frames for s in fr.signals if s.source == "drive"):
        msg = codec.by_name[next(fr.message for fr in TABLE.frames if sig in fr.signals)]
        dbc = msg.get_signal_by_name(sig.name)
        setattr(d, sig.field, rnd.randint(int(dbc.minimum), int(dbc.maximum)))
    return r, d


def _source(sig, r, d):
    v = getattr(r if sig.source == "result" else d, sig.field)
    return v[sig.index] if sig.index is not None else v


def test_c_packs_what_the_table_says():
    """For random results: frame i from the C code decodes (cantools, the DBC) into the values the
    table names for its signals; the host's run.csv decoding reads the table's columns from the
    frames; the C unpack gives the values back."""
    lib = _c()
    rnd = random.Random(16)
    words = runbase.telemetry_words()
    for _ in range(200):
        r, d = _random(rnd)
        cols = {}
        for i, fr in enumerate(TABLE.frames):
            buf = ctypes.create_string_buffer(8)
            assert lib.haac_telem_pack(i, ctypes.byref(r), ctypes.byref(d), buf) == fr.length
            data = buf.raw[:fr.length]
            values = codec.by_name[fr.message].decode(data, decode_choices=False, scaling=False)
            for sig in fr.signals:
                want = _source(sig, r, d)
                assert values[sig.name] == want, (fr.message, sig.name)
            w = frames.decode_pair(data)
            for c, j in words.get(fr.frame_id, ()):
                cols[runbase.TELEMETRY_COLUMNS[c]] = w[j]
            r2, d2 = Result(), Drive()
            assert lib.haac_telem_unpack(i, data, fr.length, ctypes.byref(r2), ctypes.byref(d2)) == 0
            for sig in fr.signals:
                assert _source(sig, r2, d2) == _source(sig, r, d), (fr.message, sig.name)
            assert lib.haac_telem_unpack(i, data, fr.length - 1, ctypes.byref(r2), ctypes.byref(d2)) < 0
        for col in TABLE.columns:
            sig = next(s for fr in TABLE.frames if fr.message == col.message for s in fr.signals if s.name == col.signal)
            assert cols[col.name] == _source(sig, r, d), col.name
    r, d = _random(rnd)
    buf = ctypes.create_string_buffer(8)
    assert lib.haac_telem_pack(len(TABLE.frames), ctypes.byref(r), ctypes.byref(d), buf) == 0


# ---- the loader's refusals ----

def _table(tmp_path, text):
    src = telemetry.SOURCE.read_text()
    p = tmp_path / "t.toml"
    p.write_text(text(src))
    return p


@pytest.mark.parametrize("edit, message", [
    (lambda s: s.replace('message = "TelemS"', 'message = "TelemX"'), "the DBC has no message 'TelemX'"),
    (lambda s: s.replace('S2 = "result.s[1]"', 'S3 = "result.s[1]"'), "TelemS.S2 has no source"),
    (lambda s: s.replace('"result.s[1]"', '"result.q[1]"'), "result.q is not in [result]"),
    (lambda s: s.replace('"result.s[1]"', '"result.s"'), "result.s is an array: give an index"),
    (lambda s: s.replace('"result.s[1]"', '"s[1]"'), "is not result.FIELD[i] or drive.FIELD"),
    (lambda s: s.replace('s2 = "TelemS.S2"', 's2 = "TelemStatus.Seq"'), "is not a float32 on bit 0 or 32"),
    (lambda s: s.replace('s2 = "TelemS.S2"', 's2 = "TelemS.S9"'), "is not a signal of a telemetry frame"),
    (lambda s: s.replace('Numeric = "drive.numeric"', 'Numeric = "drive.rx_bad_count"'),
     "drive.rx_bad_count is uint8_t elsewhere, uint16_t here"),
])
def test_loader_refuses_a_table_that_disagrees(tmp_path, edit, message):
    with pytest.raises(telemetry.TelemetryError, match=re.escape(message)):
        telemetry.load(_table(tmp_path, edit))
