"""Readers of recordings (haac.vib.readers): CSV, candump through the DBC, npy; validation and line numbers."""

import cantools
import numpy as np
import pytest

from haac.proto import frames
from haac.errors import InputError
from haac.vib import synth
from haac.vib.readers import ACCEL_RATE_HZ, BatchDecoder, CandumpReader, CsvReader, NpyReader, default_dbc_path
from haac.vib.recording import detect_format, open_reader

DBC = default_dbc_path()


@pytest.fixture(scope="module")
def db():
    return cantools.database.load_file(str(DBC))


def collect(reader):
    blocks = list(reader.blocks())
    a = np.concatenate([b.accel_g for b in blocks])
    seg = np.concatenate([b.seg for b in blocks])
    return a, seg, blocks


def write(path, text):
    path.write_text(text)
    return str(path)


def rows(n, fs=800.0, speed=300.0, accel=lambda i: 0.001 * i):
    return "".join(f"{i / fs:.6f},{accel(i):.7f},{speed:g}\n" for i in range(n))


# -- CSV -------------------------------------------------------------------------

def test_csv_columns_any_order_extra_ignored_comments_crlf(tmp_path):
    body = "".join(f"{0.5 * i:g},x{i},{i / 800:.6f},{0.01 * i:.4f},{900 if i < 3 else 1200}\r\n" for i in range(6))
    p = write(tmp_path / "r.csv", "# rig v1\n# more\nfoo,note,t_s,accel_g,speed_rpm\r\n" + body + "\n\n")
    r = CsvReader(p)
    a, seg, blocks = collect(r)
    assert np.allclose(a, 0.01 * np.arange(6))
    assert seg.tolist() == [0, 0, 0, 1, 1, 1]
    assert r.fs_hz == 800.0
    assert [(m.speed_rpm, m.line) for m in r.segments.values()] == [(900.0, 4), (1200.0, 7)]
    assert blocks[0].first_line == 4


def test_csv_without_time_needs_fs(tmp_path):
    p = write(tmp_path / "r.csv", "accel_g,speed_rpm\n0.1,300\n0.2,300\n")
    with pytest.raises(InputError, match=r"r\.csv:1: missing column t_s"):
        collect(CsvReader(p))
    r = CsvReader(p, fs_hz=800.0)
    a, _, _ = collect(r)
    assert a.tolist() == [0.1, 0.2] and r.fs_hz == 800.0


def test_csv_fs_inferred_and_checked(tmp_path):
    p = write(tmp_path / "r.csv", "t_s,accel_g,speed_rpm\n" + rows(50, fs=1000.0))
    r = CsvReader(p)
    collect(r)
    assert r.fs_hz == 1000.0
    with pytest.raises(InputError, match=r"r\.csv:3: t_s steps of 0\.001 s imply 1000 Hz, but --fs is 800 Hz"):
        collect(CsvReader(p, fs_hz=800.0))


@pytest.mark.parametrize("chunk", [64, 1000, 1 << 20])
def test_csv_line_numbers_across_chunks(tmp_path, chunk):
    """An error far into the file names its line whatever the chunking."""
    body = rows(400)
    lines = body.splitlines(keepends=True)
    lines[300] = lines[300].replace(",300", ",nan")
    p = write(tmp_path / "r.csv", "# c\nt_s,accel_g,speed_rpm\n" + "".join(lines))
    with pytest.raises(InputError) as e:
        collect(CsvReader(p, chunk_bytes=chunk))
    assert e.value.line == 303  # comment, header, then row 300 (0-based) is line 303
    assert "unknown speed" in str(e.value)


def test_csv_chunking_does_not_change_values(tmp_path):
    p = write(tmp_path / "r.csv", "t_s,accel_g,speed_rpm\n" + rows(1000, speed=700.0, accel=lambda i: np.sin(i)))
    ref, _, _ = collect(CsvReader(p))
    for chunk in (50, 333, 4096):
        a, seg, _ = collect(CsvReader(p, chunk_bytes=chunk))
        assert np.array_equal(a, ref) and set(seg.tolist()) == {0}


@pytest.mark.parametrize("text,line,msg", [
    ("t_s,accel_g\n0,1\n", 1, "missing column speed_rpm"),
    ("t_s,accel_g,accel_g,speed_rpm\n", 1, "duplicate column 'accel_g'"),
    ("", None, "empty file"),
    ("t_s,accel_g,speed_rpm\n", 1, "no data rows"),
    ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,0.1,300\n0.0025,0.1,300\n0.002,0.1,300\n", 5,
     "time does not increase: t_s = 0.002 after 0.0025"),
    ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,0.1,300\n0.0025,0.1,300\n0.005,0.1,300\n", 5, "non-uniform time"),
    ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,0.1,300\n0.00125,0.1,300\n", 4, "time does not increase"),
    ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,nan,300\n", 3, "NaN/inf acceleration"),
    ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,inf,300\n", 3, "NaN/inf acceleration"),
    ("t_s,accel_g,speed_rpm\n0,0.1,300\nnan,0.1,300\n", 3, "NaN/inf time"),
    ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,0.1,NaN\n", 3, "unknown speed"),
    ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,0.1,\n", 3, "unknown speed: speed_rpm is empty"),
    ("t_s,accel_g,speed_rpm\n0,0.1,-300\n", 2, "unknown speed"),
    ("t_s,accel_g,speed_rpm\n0,0.1,300\n\n0.0025,0.1,300\n", 3, "empty line"),
    ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,0.1\n", 3, "row has 2 fields, the header has 3"),
    ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,0.1x,300\n", 3, "cannot parse '0.1x' as a number in column accel_g"),
    ("t_s,accel_g,speed_rpm\n0,0.1,300\n", 2, "too few samples to infer the sample rate"),
])
def test_csv_errors_name_file_and_line(tmp_path, text, line, msg):
    p = write(tmp_path / "bad.csv", text)
    with pytest.raises(InputError) as e:
        collect(CsvReader(p))
    assert e.value.line == line
    assert msg in str(e.value)
    assert str(e.value).startswith(f"{p}:{line}:" if line else f"{p}:")


def test_csv_slow_drift_is_caught(tmp_path):
    """Steps within 10 % each, but the rate drifts by 3 % overall: rejected."""
    n = 2000
    t = np.cumsum(np.full(n, 1 / 800.0) * np.linspace(1.0, 1.06, n)) - 1 / 800.0
    body = "".join(f"{ti:.7f},0.1,300\n" for ti in t)
    p = write(tmp_path / "drift.csv", "t_s,accel_g,speed_rpm\n" + body)
    with pytest.raises(InputError, match="sample rate drifts"):
        collect(CsvReader(p, chunk_bytes=4096))


def test_csv_time_resolution_of_4_decimals_is_accepted(tmp_path):
    body = "".join(f"{i / 800:.4f},0.1,300\n" for i in range(20000))
    p = write(tmp_path / "coarse.csv", "t_s,accel_g,speed_rpm\n" + body)
    r = CsvReader(p, chunk_bytes=8192)
    collect(r)
    assert r.fs_hz == 800.0  # the estimate within 1e-4 of a whole rate is that rate


# -- npy -------------------------------------------------------------------------

def test_npy_reads_like_csv(tmp_path):
    rec = synth.sweep([300, 600], 2.0, amp_g=0.01, noise_g=1e-3)
    synth.write_npy(tmp_path / "r.npy", rec)
    synth.write_csv(tmp_path / "r.csv", rec)
    a1, s1, _ = collect(NpyReader(tmp_path / "r.npy", block_rows=1000))
    a2, s2, _ = collect(CsvReader(tmp_path / "r.csv", chunk_bytes=10000))
    assert np.allclose(a1, a2, atol=1e-7) and np.array_equal(s1, s2)


def test_npy_errors(tmp_path):
    np.save(tmp_path / "plain.npy", np.zeros((10, 3)))
    with pytest.raises(InputError, match="structured array"):
        collect(NpyReader(tmp_path / "plain.npy"))
    arr = np.zeros(5, dtype=[("t_s", "f8"), ("accel_g", "f8")])
    np.save(tmp_path / "nospeed.npy", arr)
    with pytest.raises(InputError, match="missing field speed_rpm"):
        collect(NpyReader(tmp_path / "nospeed.npy"))
    arr = np.zeros(5, dtype=synth.NPY_DTYPE)
    arr["t_s"] = np.arange(5) / 800
    arr["speed_rpm"] = 300
    arr["accel_g"][3] = np.nan
    np.save(tmp_path / "nan.npy", arr)
    with pytest.raises(InputError) as e:
        collect(NpyReader(tmp_path / "nan.npy"))
    assert e.value.line == 4 and "NaN" in str(e.value)


# -- candump ---------------------------------------------------------------------

def test_dbc_agrees_with_the_reader(db):
    """The reader's constants are the DBC's: AccelBatch at 800 Hz, three samples, Seq wraps at 65536."""
    m = db.get_message_by_name("AccelBatch")
    assert "800 Hz" in m.comment and ACCEL_RATE_HZ == 800.0
    dec = BatchDecoder(db)
    assert dec.seq_modulo == 65536 and dec.frame_id == 0x140
    seg = db.get_message_by_name("SegmentInfo")
    assert seg.frame_id == 0x300 and {s.name for s in seg.signals} >= {"MotorSpeed", "Segment", "Controller"}


def test_vectorised_decode_equals_cantools(db):
    rng = np.random.default_rng(1)
    payloads = rng.integers(0, 256, size=(500, 8), dtype=np.uint8)
    dec = BatchDecoder(db)
    seq, s = dec.decode(payloads.tobytes().hex())
    m = db.get_message_by_name("AccelBatch")
    for i in range(len(payloads)):
        ref = m.decode(payloads[i].tobytes())
        assert seq[i] == ref["Seq"]
        assert s[i].tolist() == [ref["S0"], ref["S1"], ref["S2"]]


def test_candump_round_trip_and_seq_wrap(tmp_path, db):
    rec = synth.sweep([300, 900], 10.0, amp_g=0.02)
    p = tmp_path / "r.log"
    synth.write_candump(p, rec, db, controller=1, seq0=65535 - 3 * 100)  # wraps inside the first segment
    r = CandumpReader(p, dbc_path=DBC, chunk_lines=997)
    a, seg, blocks = collect(r)
    ref = np.concatenate([b[1] for b in rec.blocks(1 << 30)])
    n = len(a)
    assert n == 2 * 8000 - 2 * (8000 % 3)
    assert np.max(np.abs(a[:7998] - ref[:7998])) <= 6.25e-5 / 2 + 1e-12  # quantised by the DBC scale
    assert r.fs_hz == 800.0 and r.controllers == ["PDAC"]
    assert [m.speed_rpm for m in r.segments.values()] == [300.0, 900.0]
    assert r.info()["controller"] == "PDAC"
    # per-sample lines: three samples per frame line
    b = blocks[0]
    assert b.line(0) == b.line(2) and b.line(3) > b.line(2)


def _log(tmp_path, lines):
    p = tmp_path / "x.log"
    p.write_text("".join(l + "\n" for l in lines))
    return p


def _acc(db, seq, vals=(0.0, 0.0, 0.0), ts=1.0):
    m = db.get_message_by_name("AccelBatch")
    return f"({ts:.6f}) vcan0 140#{m.encode({'Seq': seq, 'S0': vals[0], 'S1': vals[1], 'S2': vals[2]}).hex().upper()}"


def _seg(db, speed, segno=1, ctrl=0, ts=1.0):
    m = db.get_message_by_name("SegmentInfo")
    return f"({ts:.6f}) vcan0 300#{m.encode({'MotorSpeed': speed, 'Segment': segno, 'Controller': ctrl}).hex().upper()}"


def test_candump_errors(tmp_path, db):
    cases = [
        ([_acc(db, 0), _seg(db, 300)], 1, "unknown speed: AccelBatch before the first SegmentInfo"),
        ([_seg(db, 300), _acc(db, 0), _acc(db, 3), _acc(db, 9)], 4, "Seq 9, expected 6"),
        ([_seg(db, 300), _acc(db, 0), _acc(db, 0)], 3, "Seq 0, expected 3"),
        ([_seg(db, 300), _acc(db, 0, ts=2.0), _acc(db, 3, ts=1.0)], 3, "time does not increase"),
        ([_seg(db, 300, ctrl=0), _acc(db, 0), _seg(db, 400, ctrl=1)], 3, "controller changes from HAAC to PDAC"),
        ([_seg(db, 300), "(1.0) vcan0 140#0102"], 2, "AccelBatch with 2 data bytes, the DBC says 8"),
        ([_seg(db, 300), "garbage here"], 2, "not a candump log line"),
        (["(1.0) vcan0 zz#00"], 1, "bad CAN id"),
    ]
    for lines, line, msg in cases:
        with pytest.raises(InputError) as e:
            collect(CandumpReader(_log(tmp_path, lines), dbc_path=DBC))
        assert e.value.line == line, (msg, str(e.value))
        assert msg in str(e.value)


def _acc_raw(db, seq, raw, ts=1.0):
    m = db.get_message_by_name("AccelBatch")
    data = m.encode({"Seq": seq, "S0": raw[0], "S1": raw[1], "S2": raw[2]}, scaling=False, strict=False)
    return f"({ts:.6f}) vcan0 140#{data.hex().upper()}"


@pytest.mark.parametrize("chunk", [2, 997])
def test_candump_last_batch_flushed_with_empty_slots(tmp_path, db, chunk):
    """StopAccel flushes the open batch: its empty slots (raw -32768, outside the DBC range) are no
    samples; an empty slot anywhere else is a gap and an error."""
    empty = frames.ACCEL_NO_SAMPLE
    lines = [_seg(db, 300), _acc_raw(db, 0, (1, 2, 3)), _acc_raw(db, 3, (4, 5, 6)), _acc_raw(db, 6, (7, empty, empty))]
    a, seg, _ = collect(CandumpReader(_log(tmp_path, lines), dbc_path=DBC, chunk_lines=chunk))
    assert a.tolist() == [k * 6.25e-5 for k in range(1, 8)] and seg.tolist() == [0] * 7
    for bad, line in [([_seg(db, 300), _acc_raw(db, 0, (1, empty, 3))], 2),
                      ([_seg(db, 300), _acc_raw(db, 0, (1, empty, empty)), _acc_raw(db, 3, (4, 5, 6))], 3),
                      ([_seg(db, 300), _acc_raw(db, 0, (1, empty, empty)), _acc_raw(db, 1, (4, 5, 6))], 3)]:
        with pytest.raises(InputError) as e:
            collect(CandumpReader(_log(tmp_path, bad), dbc_path=DBC, chunk_lines=chunk))
        assert e.value.line == line, str(e.value)


def test_candump_ignores_other_frames_and_repeated_segment_info(tmp_path, db):
    lines = [_seg(db, 300), "(1.0) vcan0 701#0100000000000000", _acc(db, 0, (0.01, 0.02, 0.03)),
             _seg(db, 300), "(1.0) vcan0 00000140#0000000000000000", "(1.0) vcan0 140#R", _acc(db, 3),
             _seg(db, 300, segno=2), _acc(db, 6), _seg(db, 450, segno=2), _acc(db, 9)]
    r = CandumpReader(_log(tmp_path, lines), dbc_path=DBC)
    a, seg, _ = collect(r)
    assert a[:3].tolist() == pytest.approx([0.01, 0.02, 0.03], abs=1e-4)
    assert seg.tolist() == [0] * 6 + [1] * 3 + [2] * 3  # a new Segment number starts a new segment
    assert [(m.speed_rpm, m.segment_no, m.line) for m in r.segments.values()] == [(300.0, 1, 3), (300.0, 2, 9),
                                                                                  (450.0, 2, 11)]


def test_detect_format(tmp_path, db):
    (tmp_path / "a.dat").write_text("(1.0) vcan0 140#00\n")
    (tmp_path / "b.dat").write_text("t_s,accel_g,speed_rpm\n")
    np.save(tmp_path / "c.bin.npy", np.zeros(1, dtype=synth.NPY_DTYPE))
    (tmp_path / "c.bin.npy").rename(tmp_path / "c.bin")
    assert detect_format(tmp_path / "a.dat") == "candump"
    assert detect_format(tmp_path / "b.dat") == "csv"
    assert detect_format(tmp_path / "c.bin") == "npy"
    with pytest.raises(InputError, match="no such file"):
        open_reader(str(tmp_path / "missing.csv"))
