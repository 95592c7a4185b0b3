"""Velocity RMS and severity zones (haac.vib.chain, haac.vib.severity), and the corrected integration.

The velocity is checked against the analytic v = a g0 / (2 pi f) of synthetic
sines at every speed of 300-1600 rpm (drift and noise as in test_vib_chain),
and against the literal chain (``reference_chain``'s velocity). The corrected
integration removes the trapezoid's known loss: on noise-free sines at the
first and second order the displacement meets the analytic value where the
trapezoid's is 2.9 % low at 53 Hz (1600 rpm, second order).
"""

import json

import numpy as np
import pytest

from haac.cli import main
from haac.vib import severity, synth
from haac.vib.chain import Chain, ChainConfig, reference_chain, trapezoid_gain
from haac.vib.recording import open_reader
from haac.vib.report import speed_rows
from haac.vib.segments import analyse

SPEEDS = list(range(300, 1700, 100))
FS = 800.0


def amp_of(speed):
    return 0.01 + 8e-6 * speed


def sweep(harmonics=((1, 1.0),), noise_rel=0.01, seg_s=20.0, **kw):
    return synth.sweep(SPEEDS, seg_s, amp_g=amp_of, harmonics=harmonics, fs_hz=FS,
                       noise_g=noise_rel * amp_of(300), drift_offset_g=0.02, drift_slope_g_s=2e-4,
                       drift_step_g=0.01, drift_tau_s=30.0, seed=3, **kw)


def rows_of(rec, tmp_path, **cfg):
    path = tmp_path / "rec.npy"
    synth.write_npy(path, rec)
    return speed_rows([analyse(open_reader(str(path)), ChainConfig(**cfg))])


@pytest.mark.parametrize("harmonics", [((1, 1.0),), ((1, 1.0), (2, 0.5), (3, 0.3))])
def test_velocity_equals_analytic_every_speed(tmp_path, harmonics):
    """v = a g0 / (2 pi f) per tone, within 0.2 % at every speed (0.11 % is the worst: the |H|^4 roll-off
    at 5 Hz and the noise)."""
    rec = sweep(harmonics)
    rows = rows_of(rec, tmp_path)
    exp = dict(rec.analytic_velocity())
    errs = [(r["speed_rpm"], r["rms_velocity_mm_s"] / exp[r["speed_rpm"]] - 1) for r in rows]
    print("\nspeed  velocity err %")
    for sp, e in errs:
        print(f"{sp:5.0f}  {e * 100:+.3f}")
    assert [sp for sp, _ in errs] == SPEEDS
    assert max(abs(e) for _, e in errs) < 0.002


def test_velocity_of_the_fast_chain_equals_the_literal_reference():
    """The velocity of the two compiled passes equals sosfiltfilt -> cumulative_trapezoid -> sosfiltfilt away
    from the edges (the same check as acceleration and displacement in test_vib_chain)."""
    rng = np.random.default_rng(5)
    n = int(120 * FS)
    t = np.arange(n) / FS
    x = 0.02 * np.sin(2 * np.pi * 7 * t) + 0.01 * np.sin(2 * np.pi * 23.3 * t) + 1e-3 * rng.standard_normal(n) \
        + 0.01 + 1e-4 * t
    ch = Chain(ChainConfig(integration="trapezoid"))
    _, _, vel, _ = ch.filter_window(x, velocity=True)
    _, rvel, _ = reference_chain(x, FS)
    m = 2 * ch.cfg.edge_n
    assert np.max(np.abs(vel - rvel)[m:-m]) < 1e-6 * np.std(rvel)


@pytest.mark.parametrize("order", [1, 2])
def test_corrected_integration_removes_the_trapezoid_bias(tmp_path, order):
    """Noise-free sines at one order: the trapezoid's displacement is low by (x/tan x)^2 (-2.94 % at 53.3 Hz),
    the corrected one within 0.05 % of the analytic value at every speed, the velocity likewise (below 6 Hz
    the high-pass's |H|^4, |H|^6 take 0.13 %, 0.2 %)."""
    rec = sweep(((order, 1.0),), noise_rel=0.0)
    corr = rows_of(rec, tmp_path)
    trap = rows_of(rec, tmp_path, integration="trapezoid")
    an = {sp: d for sp, _, d in rec.analytic()}
    av = dict(rec.analytic_velocity())
    for c, t in zip(corr, trap):
        sp = c["speed_rpm"]
        f = order * sp / 60.0
        assert c["rms_disp_mm"] == pytest.approx(an[sp], rel=5e-4 if f > 6 else 2.5e-3), sp
        assert c["rms_velocity_mm_s"] == pytest.approx(av[sp], rel=5e-4 if f > 6 else 2e-3), sp
        # the trapezoid as it is, and the report's own trapezoid column, show the predicted loss
        assert t["rms_disp_mm"] == pytest.approx(an[sp] * trapezoid_gain(f, FS) ** 2, rel=2.5e-3), sp
        assert c["rms_disp_mm_trapezoid"] == pytest.approx(t["rms_disp_mm"], rel=1e-12), sp
        assert c["rms_velocity_mm_s_trapezoid"] == pytest.approx(t["rms_velocity_mm_s"], rel=1e-12), sp
    if order == 2:
        assert trap[-1]["rms_disp_mm"] / an[1600] - 1 == pytest.approx(-0.0294, abs=1e-3)


def test_corrected_integration_at_high_frequency(tmp_path):
    """Tones at 100-300 Hz (trapezoid velocity 5-60 % low): corrected within 0.1 %, as the spectral integrator."""
    segs = [synth.Segment(600, 20.0, [(100.0, 0.01, 0.0)]), synth.Segment(900, 20.0, [(200.0, 0.01, 0.0)]),
            synth.Segment(1200, 20.0, [(300.0, 0.01, 0.0)])]
    rec = synth.Recording(FS, segs, drift_offset_g=0.01)
    corr = rows_of(rec, tmp_path)
    spec = rows_of(rec, tmp_path, integration="spectral")
    av = dict(rec.analytic_velocity())
    for c, s in zip(corr, spec):
        sp = c["speed_rpm"]
        assert c["rms_velocity_mm_s"] == pytest.approx(av[sp], rel=1e-3), sp
        assert s["rms_velocity_mm_s"] == pytest.approx(av[sp], rel=1e-3), sp
        assert c["rms_velocity_mm_s_trapezoid"] < 0.95 * av[sp]


@pytest.mark.parametrize("v,zone", [(0.0, "A"), (0.7099, "A"), (0.71, "B"), (1.79, "B"), (1.8, "C"), (4.49, "C"),
                                    (4.5, "D"), (100.0, "D")])
def test_zone_boundaries_class_one(v, zone):
    assert severity.zone(v, severity.limits_for("I")["limits_mm_s"]) == zone


def test_zone_tables_and_custom_limits():
    assert [severity.limits_for(c)["limits_mm_s"] for c in ("I", "II", "III", "IV")] == [
        [0.71, 1.8, 4.5], [1.12, 2.8, 7.1], [1.8, 4.5, 11.2], [2.8, 7.1, 18.0]]
    assert severity.limits_for(zone_limits=(1.4, 2.8, 4.5))["limits_mm_s"] == [1.4, 2.8, 4.5]
    assert severity.worst(["A", "C", None, "B"]) == "C"
    assert severity.zone(None, [1, 2, 3]) is None


def _report(tmp_path, *extra):
    rec = synth.sweep([300, 900, 1600], 9.0, amp_g=0.03, noise_g=1e-4)
    p = tmp_path / "rec.csv"
    synth.write_csv(p, rec)
    out = tmp_path / ("out" + "".join(extra).replace(",", "_").replace("-", ""))
    assert main(["vib", "report", str(p), "--out", str(out), "--quiet", "--no-plot", *extra]) == 0
    return out, rec


def test_zones_in_every_output(tmp_path):
    """speeds.csv, table.csv, table.md, table.json and report.html carry the zones, the band and the class."""
    out, rec = _report(tmp_path)
    doc = json.loads((out / "table.json").read_text())
    lab = doc["labels"]["rec"]
    v = {sp: x for sp, x in rec.analytic_velocity()}
    zones = [severity.zone(v[r["speed_rpm"]], [0.71, 1.8, 4.5]) for r in lab["rows"]]
    assert [r["zone"] for r in lab["rows"]] == zones == ["D", "C", "B"]  # 6.6, 2.2, 1.24 mm/s
    assert lab["summary"]["worst_zone"] == "D"
    sev = doc["settings"]["severity"]
    assert sev["class"] == "I" and sev["band_limited"] and sev["band_hz"] == [2.0, 400.0]
    speeds = (out / "speeds.csv").read_text().splitlines()
    assert speeds[0].split(",")[3:6] == ["rms_velocity_mm_s", "zone", "rms_disp_mm"]
    assert [ln.split(",")[4] for ln in speeds[1:]] == zones
    assert (out / "table.csv").read_text().splitlines()[1].endswith(",D")
    md = (out / "table.md").read_text()
    assert "Band-limited**: 2-400 Hz" in md and "| Worst zone (class I) | D |" in md
    assert 'class="zone zone-D"' in (out / "report.html").read_text()


def test_machine_class_and_zone_limits_options(tmp_path):
    out, _ = _report(tmp_path, "--machine-class", "IV")
    doc = json.loads((out / "table.json").read_text())
    assert [r["zone"] for r in doc["labels"]["rec"]["rows"]] == ["B", "A", "A"]
    out, _ = _report(tmp_path, "--zone-limits", "1.3,7,8")
    doc = json.loads((out / "table.json").read_text())
    assert [r["zone"] for r in doc["labels"]["rec"]["rows"]] == ["B", "B", "A"]
    assert doc["settings"]["severity"]["class"] == "custom"


def test_zone_limits_must_increase(tmp_path, capsys):
    p = tmp_path / "x.csv"
    p.write_text("t_s,accel_g,speed_rpm\n0,0,300\n")
    with pytest.raises(SystemExit) as e:
        main(["vib", "report", str(p), "--out", str(tmp_path / "o"), "--zone-limits", "3,2,1"])
    assert e.value.code == 2
    assert "increasing" in capsys.readouterr().err
