"""Recording formats of CAN loggers and DAQ systems (haac.vib.formats, haac.vib.writers): round trips.

Each format is written by its library's own writer (python-can's ``can.Logger``
for ASC, BLF, TRC and MF4 bus logging; asammdf's ``MDF`` for decoded MDF4
channels; pyarrow for Parquet) from the same recording as a CSV, and ``haac vib
report`` must give the CSV's table. The bus logs carry the samples quantised by
the DBC (6.25e-5 g), so the CSV holds exactly those values (seven decimals are
exact for multiples of 6.25e-5).
"""

import json

import cantools
import numpy as np
import pytest

from haac.cli import main
from haac.vib import synth, writers
from haac.vib.readers import default_dbc_path
from haac.vib.recording import detect_format

FS = 800.0
SPEEDS = [300, 700, 1100, 1600]
METRICS = ("rms_accel_g", "rms_velocity_mm_s", "rms_disp_mm", "rms_disp_mm_trapezoid")


@pytest.fixture(scope="module")
def db():
    return cantools.database.load_file(str(default_dbc_path()))


@pytest.fixture(scope="module")
def rec():
    return synth.sweep(SPEEDS, 9.0, amp_g=lambda s: 0.01 + 6e-6 * s, harmonics=((1, 1.0), (2, 0.3)), noise_g=2e-4,
                       drift_offset_g=0.01, drift_slope_g_s=1e-4, seed=9)


def bus_samples(rec, db):
    """(t_s, accel_g, speed_rpm) as the bus carries them: the decoded AccelBatch samples, 1/fs apart."""
    acc_id = db.get_message_by_name("AccelBatch").frame_id
    seg = db.get_message_by_name("SegmentInfo")
    a, s, speed = [], [], None
    for _, fid, data in synth.can_frames(rec, db):
        if fid == seg.frame_id:
            speed = seg.decode(data)["MotorSpeed"]
        elif fid == acc_id:
            raw = np.frombuffer(data, dtype="<i2")[1:]
            a.extend(raw.tolist())
            s.extend([speed] * 3)
    k = np.arange(len(a))
    return k / FS, np.array(a) * 6.25e-5, np.array(s, dtype=float)


def write_csv(path, t, a, s):
    with open(path, "w") as f:
        f.write("t_s,accel_g,speed_rpm\n")
        f.writelines(f"{ti:.6f},{ai:.7f},{si:.1f}\n" for ti, ai, si in zip(t, a, s))


def report(path, tmp_path, *extra):
    out = tmp_path / f"out-{path.name}"
    assert main(["vib", "report", str(path), "--out", str(out), "--quiet", "--no-plot", *extra]) == 0
    doc = json.loads((out / "table.json").read_text())
    (lab,) = doc["labels"].values()
    return lab


def assert_same_table(lab, ref):
    assert [r["speed_rpm"] for r in lab["rows"]] == [r["speed_rpm"] for r in ref["rows"]] == SPEEDS
    for r, q in zip(lab["rows"], ref["rows"]):
        assert r["n_rms_samples"] == q["n_rms_samples"]
        assert r["zone"] == q["zone"]
        for m in METRICS:
            assert r[m] == pytest.approx(q[m], rel=1e-9), m
        assert [p["integer_order"] for p in r["peaks"]] == [p["integer_order"] for p in q["peaks"]]
    for k in ("mean_accel_g", "var_accel_g2", "mean_disp_mm", "var_disp_mm2", "max_velocity_mm_s"):
        assert lab["summary"][k] == pytest.approx(ref["summary"][k], rel=1e-9), k


@pytest.fixture(scope="module")
def csv_ref(rec, db, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ref")
    p = tmp / "ref.csv"
    write_csv(p, *bus_samples(rec, db))
    return report(p, tmp)


@pytest.mark.parametrize("ext", ["asc", "blf", "trc"])
def test_python_can_logs_equal_the_csv(tmp_path, rec, db, csv_ref, ext):
    """ASC, BLF and TRC written by python-can (can.Logger) read through can.LogReader and the DBC."""
    p = tmp_path / f"bus.{ext}"
    synth.write_canlog(p, rec, db, controller=1)
    assert detect_format(p) == "canlog"
    lab = report(p, tmp_path)
    assert lab["files"][0]["format"] == "canlog" and lab["controller"] == "PDAC"
    assert_same_table(lab, csv_ref)


def test_candump_equals_the_csv(tmp_path, rec, db, csv_ref):
    p = tmp_path / "bus.log"
    synth.write_candump(p, rec, db)
    assert_same_table(report(p, tmp_path), csv_ref)


def test_mf4_bus_logging_equals_the_csv(tmp_path, rec, db, csv_ref):
    """Raw CAN frames in MDF4 (the ASAM CAN_DataFrame group, written by python-can's MF4Writer on asammdf)."""
    p = tmp_path / "bus.mf4"
    synth.write_canlog(p, rec, db)
    lab = report(p, tmp_path)
    assert lab["files"][0]["layout"] == "CAN bus logging"
    assert_same_table(lab, csv_ref)


def test_mf4_decoded_channels_equal_the_csv(tmp_path, rec, db, csv_ref):
    """Decoded channels accel_g and speed_rpm with their master time, written by asammdf itself."""
    from asammdf import MDF, Signal

    t, a, s = bus_samples(rec, db)
    mdf = MDF(version="4.10")
    mdf.append([Signal(a, t, name="accel_g", unit="g"), Signal(s, t, name="speed_rpm", unit="rpm"),
                Signal(np.ones(len(t)), t, name="other")])
    p = tmp_path / "daq.mf4"
    mdf.save(str(p), overwrite=True)
    lab = report(p, tmp_path)
    assert lab["files"][0]["layout"] == "decoded channels"
    assert_same_table(lab, csv_ref)


def test_parquet_equals_the_csv(tmp_path, rec, db, csv_ref):
    import pyarrow as pa
    import pyarrow.parquet as pq

    t, a, s = bus_samples(rec, db)
    p = tmp_path / "daq.parquet"
    pq.write_table(pa.table({"speed_rpm": s, "note": ["x"] * len(t), "accel_g": a, "t_s": t}), str(p),
                   row_group_size=10000)
    assert_same_table(report(p, tmp_path), csv_ref)


@pytest.mark.parametrize("fmt", ["parquet", "mf4"])
def test_own_writers_round_trip(tmp_path, rec, db, csv_ref, fmt):
    """haac.vib.writers (what `haac hil rig --format` uses), in several blocks, read back as the CSV."""
    t, a, s = bus_samples(rec, db)
    seg = np.cumsum(np.r_[0, np.diff(s) != 0])
    p = tmp_path / f"own.{fmt}"
    cut = [0, 5000, 17001, len(t)]
    getattr(writers, f"write_{fmt}")(p, [(t[i:j], a[i:j], s[i:j], seg[i:j]) for i, j in zip(cut[:-1], cut[1:])])
    assert_same_table(report(p, tmp_path), csv_ref)


def _fails(path, tmp_path, capsys, *needles):
    out = tmp_path / "bad-out"
    assert main(["vib", "report", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"haac vib: error: {path}"), err
    for n in needles:
        assert n in err, err
    assert not out.exists()


def test_bad_files(tmp_path, capsys, rec, db):
    import pyarrow as pa
    import pyarrow.parquet as pq
    from asammdf import MDF, Signal

    p = tmp_path / "no_speed.parquet"
    pq.write_table(pa.table({"t_s": [0.0, 0.00125], "accel_g": [0.0, 0.1]}), str(p))
    _fails(p, tmp_path, capsys, "missing column speed_rpm")
    p = tmp_path / "null.parquet"
    pq.write_table(pa.table({"t_s": [0.0, 0.00125, 0.0025], "accel_g": [0.0, None, 0.1], "speed_rpm": [300.0] * 3}),
                   str(p))
    _fails(p, tmp_path, capsys, ":2:", "accel_g is null")
    p = tmp_path / "text.parquet"
    p.write_text("t_s,accel_g,speed_rpm\n")
    _fails(p, tmp_path, capsys, "not a Parquet file")
    p = tmp_path / "other.mf4"
    mdf = MDF(version="4.10")
    t = np.arange(10) / FS
    mdf.append([Signal(np.zeros(10), t, name="torque_nm")])
    mdf.save(str(p), overwrite=True)
    _fails(p, tmp_path, capsys, "no channels accel_g, speed_rpm", "torque_nm")
    p = tmp_path / "broken.asc"
    synth.write_canlog(p, rec, db)
    lines = p.read_text().splitlines(keepends=True)
    p.write_text("".join(lines[:40]))  # cut: a log that ends mid-recording is short, not corrupt
    _fails(p, tmp_path, capsys, "too few for the filter")
    p = tmp_path / "lost.blf"
    import can

    with can.Logger(str(p)) as log:
        frames = list(synth.can_frames(rec, db))
        for i, (ts, fid, data) in enumerate(frames[:3000]):
            if i != 1000 or fid != 0x140:
                log.on_message_received(can.Message(timestamp=ts, arbitration_id=fid, data=data,
                                                    is_extended_id=False))
    _fails(p, tmp_path, capsys, "samples lost or reordered")


def test_detect_format_by_extension_and_content(tmp_path):
    for name, fmt in (("a.asc", "canlog"), ("a.BLF", "canlog"), ("a.trc", "canlog"), ("a.mf4", "mf4"),
                      ("a.parquet", "parquet"), ("a.log", "candump")):
        assert detect_format(tmp_path / name) == fmt
    p = tmp_path / "noext"
    p.write_bytes(b"MDF     4.10    ")
    assert detect_format(p) == "mf4"
    p.write_bytes(b"PAR1....")
    assert detect_format(p) == "parquet"


def test_hil_rig_writes_mf4_and_parquet_directly(tmp_path):
    """`haac hil rig --format mf4|parquet` (the drive in-process, same seed): the same table as its CSV."""
    labs = {}
    for fmt in ("csv", "mf4", "parquet"):
        out = tmp_path / fmt
        assert main(["hil", "rig", "--link", "sil", "--controller", "haac", "--speeds", "600,1200", "--dwell", "9.5",
                     "--out", str(out), "--format", fmt, "--quiet"]) == 0
        assert sorted(p.name for p in out.iterdir()) == sorted([f"haac.{fmt}", "haac.json"])
        labs[fmt] = report(out / f"haac.{fmt}", tmp_path)
    for fmt in ("mf4", "parquet"):
        for r, q in zip(labs[fmt]["rows"], labs["csv"]["rows"], strict=True):
            assert r["speed_rpm"] == q["speed_rpm"] and r["n_rms_samples"] == q["n_rms_samples"]
            for m in METRICS:
                assert r[m] == pytest.approx(q[m], rel=1e-6), (fmt, m)  # the CSV prints 7 significant digits
