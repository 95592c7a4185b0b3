"""``haac vib report`` end to end: outputs, paper comparison, determinism, and bad input."""

import json
import os

import cantools
import numpy as np
import pytest

from haac.cli import main
from haac.vib import synth
from haac.vib.readers import default_dbc_path

SEG_S = 9.0  # the default chain needs 7.2 s per segment (settle 1 + edges 2 x 3 + RMS 2)


def write_sweep(path, speeds, amp, fmt="csv", controller=None, **kw):
    rec = synth.sweep(speeds, SEG_S, amp_g=amp, noise_g=1e-4, drift_offset_g=0.01, drift_slope_g_s=1e-4, **kw)
    if fmt == "csv":
        synth.write_csv(path, rec)
    elif fmt == "npy":
        synth.write_npy(path, rec)
    else:
        db = cantools.database.load_file(str(default_dbc_path()))
        synth.write_candump(path, rec, db, controller=controller)
    return rec


def steep(s):  # strongly speed-dependent: large variance across speeds
    return 0.004 + 1.6e-5 * s


def flat(s):  # nearly constant: small variance
    return 0.016 + 1e-6 * s


def bumpy(s):  # alternating: large variance of acceleration and displacement
    return 0.005 if (s // 100) % 2 else 0.03


def vib(*argv):
    return main(["vib", "report", *map(str, argv)])


@pytest.fixture
def pair(tmp_path):
    pd = tmp_path / "run_pdac.csv"
    ha = tmp_path / "run_haac.log"
    rec_pd = write_sweep(pd, range(300, 1700, 100), steep)
    rec_ha = write_sweep(ha, range(600, 1700, 100), flat, fmt="candump", controller=0)
    return pd, ha, rec_pd, rec_ha


def test_report_outputs_and_c7_reproduced(tmp_path, pair, capsys):
    pd, ha, rec_pd, rec_ha = pair
    out = tmp_path / "out"
    assert vib(pd, ha, "--out", out, "--compare-paper") == 0
    stdout = capsys.readouterr().out
    assert "claim C7: reproduced" in stdout
    assert sorted(os.listdir(out)) == ["fig-campbell.png", "fig-psd.png", "fig-severity.png", "fig11.png", "peaks.csv",
                                       "psd.csv", "report.html", "speeds.csv", "table.csv", "table.json", "table.md"]
    assert (out / "fig11.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    doc = json.loads((out / "table.json").read_text())
    assert list(doc["labels"]) == ["run_pdac", "run_haac"]
    for label, rec in (("run_pdac", rec_pd), ("run_haac", rec_ha)):
        lab = doc["labels"][label]
        rows = lab["rows"]
        exp = rec.analytic()
        assert [r["speed_rpm"] for r in rows] == [e[0] for e in exp]
        for r, (_, a, d) in zip(rows, exp):
            assert set(r) >= {"speed_rpm", "rms_accel_g", "rms_disp_mm"}
            assert r["rms_accel_g"] == pytest.approx(a, rel=0.005)
            assert r["rms_disp_mm"] == pytest.approx(d, rel=0.02)
        a = np.array([r["rms_accel_g"] for r in rows])
        d = np.array([r["rms_disp_mm"] for r in rows])
        s = lab["summary"]
        assert s["mean_accel_g"] == pytest.approx(a.mean(), rel=1e-12)
        assert s["var_accel_g2"] == pytest.approx(a.var(ddof=1), rel=1e-12)
        assert s["mean_disp_mm"] == pytest.approx(d.mean(), rel=1e-12)
        assert s["var_disp_mm2"] == pytest.approx(d.var(ddof=1), rel=1e-12)
    assert doc["labels"]["run_haac"]["controller"] == "HAAC"
    assert doc["settings"]["band"]["highpass_hz"] == 2.0
    p = doc["paper"]
    assert p["roles"] == {"pdac": "run_pdac", "haac": "run_haac"}
    assert p["rows"][0]["paper"]["var_accel_g2"] == 2.0019e-5 and p["rows"][1]["paper"]["mean_disp_mm"] == 0.0471
    assert p["c7"]["paper"]["status"] == "reproduced"
    c7 = p["c7"]["computed"]
    assert c7["status"] == "reproduced"
    assert c7["var_accel_g2"]["haac"] == doc["labels"]["run_haac"]["summary"]["var_accel_g2"]
    md = (out / "table.md").read_text()
    assert "Claim C7" in md and "**REPRODUCED**" in md and "g^2" in md and "mm^2" in md
    assert "2.0019e-05" in md
    csv_lines = (out / "table.csv").read_text().splitlines()
    assert csv_lines[0].startswith("label,controller,n_speeds,speed_min_rpm,speed_max_rpm,mean_accel_g,var_accel_g2")
    assert len(csv_lines) == 3
    assert len((out / "speeds.csv").read_text().splitlines()) == 1 + 14 + 11


def test_c7_not_reproduced_with_labels(tmp_path, capsys):
    a = tmp_path / "a.csv"
    b = tmp_path / "b.npy"
    write_sweep(a, range(600, 1700, 100), flat)    # PD-AC made flat ...
    write_sweep(b, range(600, 1700, 100), bumpy, fmt="npy")  # ... HAAC bumpy
    out = tmp_path / "out"
    assert vib("--label", f"pdac={a}", "--label", f"haac={b}", "--out", out, "--compare-paper", "--quiet") == 0
    doc = json.loads((out / "table.json").read_text())
    assert list(doc["labels"]) == ["pdac", "haac"]
    c7 = doc["paper"]["c7"]["computed"]
    assert c7["status"] == "not reproduced"
    assert c7["var_accel_g2"]["haac_smaller"] is False and c7["var_disp_mm2"]["haac_smaller"] is False
    # explicit roles override the names
    out2 = tmp_path / "out2"
    assert vib(a, b, "--out", out2, "--compare-paper", "--paper-pdac", "b", "--paper-haac", "a", "--quiet") == 0
    doc2 = json.loads((out2 / "table.json").read_text())
    assert doc2["paper"]["roles"] == {"pdac": "b", "haac": "a"}
    assert doc2["paper"]["c7"]["computed"]["status"] == "reproduced"


def test_outputs_are_deterministic(tmp_path, pair):
    pd, ha, _, _ = pair
    o1, o2 = tmp_path / "o1", tmp_path / "o2"
    assert vib(pd, ha, "--out", o1, "--compare-paper", "--check-spectrum", "--quiet") == 0
    assert vib(pd, ha, "--out", o2, "--compare-paper", "--check-spectrum", "--quiet") == 0
    for name in os.listdir(o1):
        assert (o1 / name).read_bytes() == (o2 / name).read_bytes(), name


def test_spectrum_columns_and_pooled_label(tmp_path):
    a = tmp_path / "low.csv"
    b = tmp_path / "high.csv"
    ra = write_sweep(a, [300, 400], 0.02)
    rb = write_sweep(b, [500, 600, 700], 0.02)
    out = tmp_path / "out"
    assert vib("--label", f"pdac={a}", "--label", f"pdac={b}", "--out", out, "--check-spectrum", "--quiet",
               "--no-plot") == 0
    doc = json.loads((out / "table.json").read_text())
    rows = doc["labels"]["pdac"]["rows"]
    assert [r["speed_rpm"] for r in rows] == [300, 400, 500, 600, 700]
    assert len(doc["labels"]["pdac"]["files"]) == 2
    for r in rows:
        assert r["rms_accel_g"] == pytest.approx(r["rms_accel_g_spectrum"], rel=0.005)
        assert r["rms_disp_mm"] == pytest.approx(r["rms_disp_mm_spectrum"], rel=0.02)
    assert "rms_disp_mm_spectrum" in (out / "speeds.csv").read_text().splitlines()[0]
    assert not [n for n in os.listdir(out) if n.endswith(".png")]


def test_speed_selection_standstill_and_short_segments(tmp_path):
    segs = [synth.Segment(0, SEG_S, [(5.0, 0.01, 0.0)]), synth.Segment(300, SEG_S, [(5.0, 0.01, 0.0)]),
            synth.Segment(600, 3.0, [(10.0, 0.01, 0.0)]), synth.Segment(900, SEG_S, [(15.0, 0.02, 0.0)]),
            synth.Segment(1200, SEG_S, [(20.0, 0.02, 0.0)])]
    p = tmp_path / "mixed.csv"
    synth.write_csv(p, synth.Recording(800.0, segs))
    out = tmp_path / "out"
    # the 3 s segment at 600 rpm is too short: rejected by default, naming its first line
    assert vib(p, "--out", out, "--quiet") == 2
    assert not out.exists()
    assert vib(p, "--out", out, "--quiet", "--short-segments", "skip", "--speed-range", "0:1000") == 0
    doc = json.loads((out / "table.json").read_text())
    lab = doc["labels"]["mixed"]
    assert [r["speed_rpm"] for r in lab["rows"]] == [300, 900]
    reasons = [(e["speed_rpm"], e["reason"].split(":")[0]) for e in lab["excluded"]]
    assert reasons == [(0, "standstill (0 rpm)"), (600, "too short"), (1200, "outside --speed-range 0")]
    first_600 = 2 + int(2 * SEG_S * 800)
    assert lab["excluded"][1]["line"] == first_600


def _one_line_error(capsys, path, line):
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    prefix = f"haac vib: error: {path}:{line}: " if line is not None else f"haac vib: error: {path}"
    assert err.startswith(prefix), err
    assert "Traceback" not in err
    return err


def _no_outputs(tmp_path, out):
    assert not out.exists()
    assert not [n for n in os.listdir(tmp_path) if n.startswith(f".{out.name}.tmp")]


def _valid(tmp_path, name="good.csv"):
    p = tmp_path / name
    write_sweep(p, [300, 400], 0.02)
    return p


BAD = {
    "missing_column": ("t_s,accel_g\n0,1\n", 1, "missing column speed_rpm"),
    "non_monotonic": ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,0.1,300\n0.0025,0.1,300\n0.002,0.1,300\n", 5,
                      "time does not increase"),
    "non_uniform": ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,0.1,300\n0.0025,0.1,300\n0.005,0.1,300\n", 5,
                    "non-uniform time"),
    "nan_accel": ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,nan,300\n0.0025,0.1,300\n", 3, "NaN"),
    "nan_speed": ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,0.1,nan\n", 3, "unknown speed"),
    "negative_speed": ("t_s,accel_g,speed_rpm\n0,0.1,300\n0.00125,0.1,-1\n", 3, "unknown speed"),
    "too_few": ("t_s,accel_g,speed_rpm\n" + "".join(f"{i / 800:.6f},0.01,300\n" for i in range(5000)), 2,
                "too few for the filter"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_one_line_exit_2_no_outputs(tmp_path, capsys, case):
    text, line, msg = BAD[case]
    good = _valid(tmp_path)
    bad = tmp_path / f"{case}.csv"
    bad.write_text(text)
    out = tmp_path / "out"
    capsys.readouterr()
    # the bad file comes second: the first one's results must not be written either
    assert vib(good, bad, "--out", out) == 2
    err = _one_line_error(capsys, bad, line)
    assert msg in err
    _no_outputs(tmp_path, out)


def test_unknown_speed_in_candump(tmp_path, capsys):
    db = cantools.database.load_file(str(default_dbc_path()))
    p = tmp_path / "early.log"
    synth.write_candump(p, synth.sweep([600], SEG_S, amp_g=0.01), db, controller=0, lead_in_frames=4)
    out = tmp_path / "out"
    capsys.readouterr()
    assert vib(p, "--out", out) == 2
    assert "unknown speed" in _one_line_error(capsys, p, 1)
    _no_outputs(tmp_path, out)


def test_failure_keeps_an_existing_output_directory(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "table.md").write_text("old\n")
    bad = tmp_path / "bad.csv"
    bad.write_text(BAD["nan_accel"][0])
    assert vib(bad, "--out", out) == 2
    assert os.listdir(out) == ["table.md"] and (out / "table.md").read_text() == "old\n"


@pytest.mark.parametrize("extra,msg", [
    (["--paper-pdac", "good"], "need --compare-paper"),
    (["--compare-paper", "--paper-haac", "nope"], "no such label"),
    (["--speed-range", "9:3"], "expected 0 <= LO <= HI"),
    (["--highpass-hz", "500"], "--highpass-hz must be in"),
    (["--order", "0"], "--order must be 1..10"),
    (["--label", "good"], "expected NAME=FILE"),
])
def test_usage_errors(tmp_path, capsys, extra, msg):
    good = _valid(tmp_path)
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as e:
        code = vib(good, "--out", out, *extra)
        raise SystemExit(code)
    assert e.value.code == 2
    assert msg in capsys.readouterr().err
    _no_outputs(tmp_path, out)


def test_same_stem_needs_labels(tmp_path, capsys):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    p1 = _valid(tmp_path / "a", "run.csv")
    p2 = _valid(tmp_path / "b", "run.csv")
    assert vib(p1, p2, "--out", tmp_path / "out") == 2
    assert "use --label" in capsys.readouterr().err
    assert vib(p1, p2, "--label", f"x={p1}", "--out", tmp_path / "out", "--quiet") == 0


def test_vib_without_subcommand_prints_help(capsys):
    assert main(["vib"]) == 2
    assert "report" in capsys.readouterr().err


def test_help_documents_labels_units_and_reading(capsys):
    with pytest.raises(SystemExit):
        main(["vib", "report", "--help"])
    h = capsys.readouterr().out
    for s in ("--label NAME=FILE", "pdac", "haac", "g^2", "mm^2", "per-speed RMS", "C7"):
        assert s in h, s


def test_document_labels_are_plain_json(tmp_path):
    """The document's labels (rows, peaks, summaries) are plain JSON for other tools (haac rig calibrate
    embeds them): the spectra live apart, under '_spectra'."""
    from haac.vib import report
    from haac.vib.chain import ChainConfig
    from haac.vib.recording import open_reader
    from haac.vib.segments import analyse

    p = _valid(tmp_path)
    doc = report.build({"x": [analyse(open_reader(str(p)), ChainConfig())]}, ChainConfig())
    json.dumps(doc["labels"], allow_nan=False)
    assert [q.frames > 0 for q in doc["_spectra"]["x"]] == [True, True]
    assert "_spectra" not in json.loads(report.render_json(doc))
