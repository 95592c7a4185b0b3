"""Spectra of constant-speed segments (haac.vib.spectrum): Welch PSD, peaks and orders, fixed-frequency lines."""

import json
import math

import numpy as np
import pytest
import scipy.signal

from haac.cli import main
from haac.vib import spectrum, synth
from haac.vib.chain import Chain, ChainConfig

FS = 800.0


def welch_of(x, nperseg=2048, blocks=(1, 777, 5000, 65536)):
    w = spectrum.Welch(FS, nperseg)
    i, k = 0, 0
    while i < len(x):
        n = blocks[k % len(blocks)]
        w.feed(x[i:i + n])
        i += n
        k += 1
    return w.finish()


def test_streaming_welch_equals_scipy_welch():
    """Fed in blocks of any size, the density equals scipy.signal.welch's (Hann, 50 %, constant detrend)."""
    rng = np.random.default_rng(1)
    t = np.arange(60000) / FS
    x = 0.02 * np.sin(2 * np.pi * 26.7 * t) + 1e-3 * rng.standard_normal(len(t)) + 0.01 + 1e-4 * t
    p = welch_of(x)
    f, ref = scipy.signal.welch(x, FS, nperseg=2048)
    assert np.array_equal(p.f_hz, f)
    assert p.frames == (len(x) - 2048) // 1024 + 1
    assert np.max(np.abs(p.density / ref - 1)) < 1e-4  # float32 FFT
    assert p.resolution_hz == pytest.approx(0.390625) and p.enbw_hz == pytest.approx(1.5 * 0.390625)


def test_short_segment_is_one_zero_padded_window():
    x = np.random.default_rng(2).standard_normal(1500)
    p = welch_of(x)
    f, ref = scipy.signal.welch(x, FS, nperseg=1500, nfft=2048)
    assert p.frames == 1 and p.window_n == 1500 and len(p.f_hz) == 1025
    assert np.max(np.abs(p.density / ref - 1)) < 1e-4
    assert welch_of(x[:10]) is None


def test_peaks_frequency_amplitude_order():
    """Tones at the 1st, 2nd and 12th order and at a fixed 50 Hz: frequency within 0.02 Hz, amplitude within
    1 % (any position between bins), orders named; the 50 Hz tone is not an order."""
    sp = 1130.0
    fr = sp / 60.0
    tones = [(fr, 0.02), (2 * fr, 0.006), (12 * fr, 0.003), (50.0, 0.004)]
    t = np.arange(int(30 * FS)) / FS
    rng = np.random.default_rng(3)
    x = sum(a * np.sin(2 * np.pi * f * t + 0.3) for f, a in tones) + 1e-4 * rng.standard_normal(len(t))
    pks = spectrum.peaks(welch_of(x), sp, 2.0)
    assert len(pks) == 4
    by_f = sorted(pks, key=lambda p: p["f_hz"])
    for pk, (f, a) in zip(by_f, sorted(tones)):
        assert pk["f_hz"] == pytest.approx(f, abs=0.02)
        assert pk["amp_g"] == pytest.approx(a, rel=0.01)
        assert pk["rms_vel_mm_s"] == pytest.approx(a / math.sqrt(2) * 9806.65 / (2 * math.pi * f), rel=0.01)
    assert [p["integer_order"] for p in by_f] == [1, 2, None, 12]
    assert pks[0]["integer_order"] == 1  # strongest first


def resonant_sweep(mode="line", seg_s=12.0):
    """Orders 1 and 12 at every speed, and a torsional mode at 44.9 Hz excited by noise ('line'), a heavily
    damped one ('broad': a hump, not a line) or none."""
    rec = synth.sweep(range(300, 1700, 100), seg_s, amp_g=0.015, harmonics=((1, 1.0), (12, 0.2)), noise_g=5e-4,
                      drift_offset_g=0.01, seed=4)
    rec.resonances = {"line": [(44.9, 0.03, 0.004)], "broad": [(44.9, 0.4, 0.01)], "none": []}[mode]
    return rec


@pytest.mark.parametrize("mode", ["line", "broad", "none"])
def test_fixed_frequency_line_is_found_and_is_not_an_order(tmp_path, mode):
    """A lightly damped mode at 44.9 Hz shows up as one fixed-frequency line at 44.9 Hz across the speeds (and
    its peaks are not orders); a broad hump (damping ratio 0.4) or no mode gives no line."""
    with_mode = mode == "line"
    rec = resonant_sweep(mode)
    p = tmp_path / "rig.npy"
    synth.write_npy(p, rec)
    out = tmp_path / "out"
    assert main(["vib", "report", str(p), "--out", str(out), "--quiet", "--no-plot"]) == 0
    lab = json.loads((out / "table.json").read_text())["labels"]["rig"]
    lines = lab["fixed_lines"]
    if not with_mode:
        assert lines == []
        return
    assert len(lines) == 1, lines
    assert lines[0]["f_hz"] == pytest.approx(44.9, abs=0.2)
    assert lines[0]["n_speeds"] >= 10
    tagged = [pk for r in lab["rows"] for pk in r["peaks"] if pk["fixed_line_hz"] is not None]
    assert tagged and all(pk["integer_order"] is None for pk in tagged)
    # the orders are still orders
    assert all(r["peaks"][0]["integer_order"] == 1 for r in lab["rows"])


def test_correction_ratio_of_a_single_tone():
    """For one tone the ratio exact / trapezoid is 1 / (x/tan x)^2 for velocity and ^4 for displacement."""
    t = np.arange(int(40 * FS)) / FS
    f0 = 53.33
    p = welch_of(0.01 * np.sin(2 * np.pi * f0 * t))
    ch = Chain(ChainConfig())
    rv, rd = spectrum.correction(p, ch.hp, FS)
    g = float(spectrum.trapezoid_gain(f0, FS))
    assert rv == pytest.approx(g ** -2, rel=1e-5)
    assert rd == pytest.approx(g ** -4, rel=1e-5)
    assert spectrum.correction(None, ch.hp, FS) == (1.0, 1.0)


def test_fractional_orders_are_orders_not_fixed_lines(tmp_path):
    """A reducer's crank order Z/N = 40/121 and its sideband 2 + 40/121 at every speed: named as fractional
    orders (0.3306, 2.3306), their peaks tagged, and no fixed-frequency line."""
    z = 40 / 121
    rec = synth.sweep(range(400, 1700, 100), 12.0, amp_g=0.015, harmonics=((2, 1.0), (z, 0.3), (2 + z, 0.05)),
                      noise_g=5e-4, seed=5)
    p = tmp_path / "rv.npy"
    synth.write_npy(p, rec)
    out = tmp_path / "out"
    assert main(["vib", "report", str(p), "--out", str(out), "--quiet", "--no-plot"]) == 0
    lab = json.loads((out / "table.json").read_text())["labels"]["rv"]
    orders = [o["order"] for o in lab["fractional_orders"]]
    assert len(orders) == 2 and orders[0] == pytest.approx(z, abs=2e-3) and orders[1] == pytest.approx(2 + z, abs=2e-3)
    assert lab["fixed_lines"] == []
    for r in lab["rows"]:
        kinds = {(pk["integer_order"], pk["fractional_order"] is not None) for pk in r["peaks"][:3]}
        assert kinds == {(2, False), (None, True)}, r["speed_rpm"]
    assert "order 0.331" in (out / "table.md").read_text()
