"""Validation of the vibration chain against analytic values (haac.vib.chain, haac.vib.segments).

Synthetic sines of known amplitude and frequency at every speed of 300-1600
rpm, with drift (offset, slope, exponential thermal step) and white noise,
go through the same reader -> segmenter -> chain path as ``haac vib report``.
Tolerances (the issue's): RMS acceleration within 0.5 %, RMS displacement
within 2 % of the analytic values; spectrum cross-check within 0.5 %
(acceleration) and 2 % (displacement).
"""

import math

import numpy as np
import pytest

from haac.vib import G0_M_S2, synth
from haac.vib.chain import (N, SS_ACC, SS_DISP, Chain, ChainConfig, butter_gain, reference_chain,
                            trapezoid_gain)
from haac.vib.readers import NpyReader
from haac.vib.recording import open_reader
from haac.vib.report import speed_rows
from haac.vib.segments import analyse

SPEEDS = list(range(300, 1700, 100))
FS = 800.0


def amp_of(speed):
    return 0.01 + 8e-6 * speed  # 0.0124 g at 300 rpm .. 0.0228 g at 1600 rpm


def sweep_with_drift(seg_s=20.0, noise_rel=0.01, harmonics=((1, 1.0),), seed=3):
    return synth.sweep(SPEEDS, seg_s, amp_g=amp_of, harmonics=harmonics, fs_hz=FS,
                       noise_g=noise_rel * amp_of(300), drift_offset_g=0.02, drift_slope_g_s=2e-4,
                       drift_step_g=0.01, drift_tau_s=30.0, seed=seed)


def run(rec, tmp_path, fmt="npy", **cfg):
    path = tmp_path / f"rec.{fmt}"
    if fmt == "npy":
        synth.write_npy(path, rec)
    else:
        synth.write_csv(path, rec, fixed=(fmt == "csv"))
    reader = open_reader(str(path), "csv" if fmt == "plaincsv" else fmt)
    fr = analyse(reader, ChainConfig(**cfg))
    return speed_rows([fr], cfg.get("check_spectrum", False)), fr


def rel_errors(rows, rec):
    exp = {sp: (a, d) for sp, a, d in rec.analytic()}
    out = []
    for r in rows:
        a, d = exp[r["speed_rpm"]]
        out.append((r["speed_rpm"], r["rms_accel_g"] / a - 1, r["rms_disp_mm"] / d - 1))
    return out


def test_every_speed_within_tolerance_trapezoid(tmp_path):
    rec = sweep_with_drift()
    rows, _ = run(rec, tmp_path, integration="trapezoid")
    assert [r["speed_rpm"] for r in rows] == SPEEDS
    errs = rel_errors(rows, rec)
    worst_a = max(abs(e[1]) for e in errs)
    worst_d = max(abs(e[2]) for e in errs)
    print("\nspeed  accel err %  disp err %")
    for sp, ea, ed in errs:
        print(f"{sp:5.0f}  {ea * 100:+.3f}      {ed * 100:+.3f}")
    print(f"worst: accel {worst_a * 100:.3f} %, disp {worst_d * 100:.3f} %")
    assert worst_a < 0.005
    assert worst_d < 0.02


def test_every_speed_through_csv_matches_npy(tmp_path):
    """The CSV path (text, 1e-7 g resolution) gives the same numbers as the binary one."""
    rec = sweep_with_drift(seg_s=12.0)
    rows_npy, _ = run(rec, tmp_path, "npy")
    rows_csv, _ = run(rec, tmp_path, "csv")
    for a, b in zip(rows_npy, rows_csv, strict=True):
        assert a["speed_rpm"] == b["speed_rpm"]
        assert b["rms_accel_g"] == pytest.approx(a["rms_accel_g"], rel=1e-5)
        assert b["rms_disp_mm"] == pytest.approx(a["rms_disp_mm"], rel=1e-5)
    for sp, ea, ed in rel_errors(rows_csv, rec):
        assert abs(ea) < 0.005 and abs(ed) < 0.02, sp


def test_harmonics_spectral_integration_exact_trapezoid_biased(tmp_path):
    """1x, 2x and 3x rotation tones (up to 80 Hz): the spectral integrator meets 2 % everywhere;
    the trapezoid's displacement loss is the predicted x/tan(x) per integration."""
    harm = ((1, 1.0), (2, 0.5), (3, 0.3))
    rec = sweep_with_drift(harmonics=harm)
    rows_s, _ = run(rec, tmp_path, integration="spectral")
    for sp, ea, ed in rel_errors(rows_s, rec):
        assert abs(ea) < 0.005, sp
        assert abs(ed) < 0.005, sp
    rows_t, _ = run(rec, tmp_path, integration="trapezoid")
    for r in rows_t:
        seg = next(s for s in rec.segments if s.speed_rpm == r["speed_rpm"])
        # predicted: each tone's displacement scaled by |H|^6 and (x/tan x)^2
        pred = math.sqrt(sum(
            (a * G0_M_S2 * 1000 / (2 * math.pi * f) ** 2 * butter_gain(f, FS)[0] ** 6 * trapezoid_gain(f, FS) ** 2) ** 2
            for f, a, _ in seg.tones) / 2)
        assert r["rms_disp_mm"] == pytest.approx(pred, rel=0.003), r["speed_rpm"]


def test_spectrum_cross_check(tmp_path):
    """The time-domain chain against band-limited RMS from the spectrum (Parseval), every speed."""
    rec = sweep_with_drift(noise_rel=0.02)
    rows, _ = run(rec, tmp_path, check_spectrum=True)
    worst_a = max(abs(r["rms_accel_g"] / r["rms_accel_g_spectrum"] - 1) for r in rows)
    worst_d = max(abs(r["rms_disp_mm"] / r["rms_disp_mm_spectrum"] - 1) for r in rows)
    print(f"\nspectrum cross-check: worst accel {worst_a * 100:.3f} %, disp {worst_d * 100:.3f} %")
    assert worst_a < 0.005
    assert worst_d < 0.02
    # and the spectrum itself against the analytic values (it shares nothing with the chain)
    for sp, a, d in rec.analytic():
        r = next(r for r in rows if r["speed_rpm"] == sp)
        assert r["rms_accel_g_spectrum"] == pytest.approx(a, rel=0.005)
        assert r["rms_disp_mm_spectrum"] == pytest.approx(d, rel=0.02)


def test_zero_phase_gain_below_cutoff():
    """A 1.5 Hz tone through the 2 Hz order-4 high-pass keeps |H|^2 of its amplitude (forward+backward),
    not |H| (a single pass)."""
    cfg = ChainConfig()
    ch = Chain(cfg)
    n = int(200 * FS)
    t = np.arange(n) / FS
    x = 0.02 * np.sin(2 * np.pi * 1.5 * t)
    s = ch.process(x, cfg.edge_n, cfg.edge_n)
    h = butter_gain(1.5, FS)[0]
    assert math.sqrt(s[SS_ACC] / s[N]) == pytest.approx(0.02 / math.sqrt(2) * h ** 2, rel=2e-3)
    assert h ** 2 < 0.1  # so the check distinguishes |H|^2 from |H| (0.3)


def test_drift_alone_is_removed():
    cfg = ChainConfig()
    ch = Chain(cfg)
    n = int(60 * FS)
    t = np.arange(n) / FS
    x = 0.05 + 1e-3 * t + 0.02 * (1 - np.exp(-t / 20.0))
    s = ch.process(x, cfg.edge_n, cfg.edge_n)
    assert math.sqrt(s[SS_ACC] / s[N]) < 1e-6
    assert math.sqrt(s[SS_DISP] / s[N]) < 1e-6


def test_fast_chain_equals_literal_reference():
    """The four-pass chain equals sosfiltfilt -> cumulative_trapezoid -> ... away from the edges."""
    rng = np.random.default_rng(5)
    n = int(120 * FS)
    t = np.arange(n) / FS
    x = 0.02 * np.sin(2 * np.pi * 7 * t) + 0.01 * np.sin(2 * np.pi * 23.3 * t) + 1e-3 * rng.standard_normal(n) \
        + 0.01 + 1e-4 * t
    ch = Chain(ChainConfig())
    _, acc, disp = ch.filter_window(x)
    racc, _, rdisp = reference_chain(x, FS)
    m = 2 * ch.cfg.edge_n
    assert np.max(np.abs(acc - racc)[m:-m]) < 1e-6 * np.std(racc)
    assert np.max(np.abs(disp - rdisp)[m:-m]) < 1e-6 * np.std(rdisp)


@pytest.mark.parametrize("fc,order", [(0.5, 4), (1.0, 2), (2.0, 2), (2.0, 4), (2.0, 8), (5.0, 8)])
def test_edge_length_rule(fc, order):
    """Point by point, edge_s = 1.5 * order / fc from either end, a window's output is that of a much
    longer window within 1e-5 (acceleration) and 5e-4 (displacement) of the output RMS; at the
    defaults (2 Hz, order 4) within 1e-4."""
    cfg = ChainConfig(highpass_hz=fc, order=order)
    ch = Chain(cfg)
    rng = np.random.default_rng(11)
    f0 = max(5.0, 2.5 * fc)
    n = int(max(120.0, 40.0 * cfg.edge_auto_s) * FS)
    t = np.arange(n) / FS
    x = 0.02 * np.sin(2 * np.pi * f0 * t) + 0.02 * np.sin(2 * np.pi * 3.3 * f0 * t + 1) \
        + 2e-3 * rng.standard_normal(n) + 0.01 + 1e-3 * t + 1e-5 * t ** 2
    _, acc_l, disp_l = ch.filter_window(x)
    i0, i1 = n // 3, 2 * n // 3
    _, acc_w, disp_w = ch.filter_window(x[i0:i1])
    e = cfg.edge_n
    tol_disp = 1e-4 if (fc, order) == (2.0, 4) else 5e-4
    for full, win, tol in ((acc_l, acc_w, 1e-5), (disp_l, disp_w, tol_disp)):
        ref = full[i0:i1]
        err = np.abs(win - ref)[e:-e] / np.sqrt(np.mean(full ** 2))
        assert err.max() < tol
        # and the rule is not slack by much: half the edge is clearly worse
        err_half = np.abs(win - ref)[e // 2:-(e // 2)] / np.sqrt(np.mean(full ** 2))
        assert err_half.max() > 3 * err.max()


def test_blockwise_equals_one_window(tmp_path):
    """A long segment in many overlapping windows gives the RMS of one window over the same samples."""
    rec = synth.sweep([900], 600.0, amp_g=0.02, fs_hz=FS, noise_g=2e-4, drift_offset_g=0.01,
                      drift_slope_g_s=1e-4, drift_step_g=0.01, drift_tau_s=100.0, seed=2)
    path = tmp_path / "long.npy"
    synth.write_npy(path, rec)
    small = analyse(NpyReader(path), ChainConfig(block_s=20.0))
    one = analyse(NpyReader(path), ChainConfig(block_s=700.0))
    a, b = small.segments[0], one.segments[0]
    assert a.n_rms == b.n_rms == int(600 * FS) - 800 - 2 * 2400
    assert a.rms(SS_ACC) == pytest.approx(b.rms(SS_ACC), rel=1e-5)
    assert a.rms(SS_DISP) == pytest.approx(b.rms(SS_DISP), rel=1e-4)


def test_repeated_speed_pools_segments(tmp_path):
    """Two segments at the same speed give one row, the power-weighted RMS of both."""
    segs = [synth.Segment(600, 15.0, [(10.0, 0.01, 0.0)]), synth.Segment(900, 15.0, [(15.0, 0.02, 0.0)]),
            synth.Segment(600, 25.0, [(10.0, 0.03, 0.0)])]
    rec = synth.Recording(FS, segs)
    rows, fr = run(rec, tmp_path)
    assert [r["speed_rpm"] for r in rows] == [600, 900]
    r600 = rows[0]
    n1, n2 = 15 * 800 - 800 - 4800, 25 * 800 - 800 - 4800
    expected = math.sqrt((n1 * 0.01 ** 2 / 2 + n2 * 0.03 ** 2 / 2) / (n1 + n2))
    assert r600["segments"] == 2
    assert r600["n_rms_samples"] == n1 + n2
    assert r600["rms_accel_g"] == pytest.approx(expected, rel=0.003)


def test_trapezoid_gain_values():
    # the figures quoted in docs/vibration.md and the CLI help
    assert trapezoid_gain(26.7, 800) == pytest.approx(0.9963, abs=1e-4)
    assert trapezoid_gain(100, 800) == pytest.approx(0.948, abs=1e-3)
    assert trapezoid_gain(200, 800) == pytest.approx(0.785, abs=1e-3)


def test_band_report():
    b = ChainConfig().band()
    assert b["highpass_hz"] == 2.0 and b["upper_hz"] == 400.0
    # the -3 dB point of the zero-phase pair: |H|^2 = 1/sqrt(2)
    assert butter_gain(b["accel_minus3db_hz"], FS)[0] ** 2 == pytest.approx(1 / math.sqrt(2), rel=1e-3)


@pytest.mark.parametrize("order", [1, 2, 3, 4, 7])
def test_folded_detrend_equals_explicit(order):
    """Detrending inside the forward pass (the line subtracted sample by sample) gives the explicit
    detrend's output, for every order."""
    ch = Chain(ChainConfig(order=order, integration="trapezoid"))
    rng = np.random.default_rng(4)
    n = int(60 * FS)
    t = np.arange(n) / FS
    x = 0.02 * np.sin(2 * np.pi * 9 * t) + 1e-3 * rng.standard_normal(n) + 0.3 + 0.01 * t
    _, a1, v1, d1 = ch.filter_window(x, velocity=True)
    _, a2, v2, d2 = ch.filter_window(x, fold=False, velocity=True)
    # rounding relative to the removed line (0.3 g + 0.01 g/s, 30x the signal): below 1e-9 of the output
    for one, two in ((a1, a2), (v1, v2), (d1, d2)):
        assert np.max(np.abs(one - two)) < 1e-9 * np.max(np.abs(two))
