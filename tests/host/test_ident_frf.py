"""haac ident frf: the rig's frequency response in SIL (docs/identification.md, part 2)."""

import json
import math

import numpy as np
import pytest

from haac.ident import frf
from haac.link import SilLink
from haac.plant.rig import RigParams


def test_multisine_excites_exactly_its_lines():
    r, lines = frf.multisine(800, 1.0 / 800, 2.0, 50.0, 10.0)
    spec = np.abs(np.fft.rfft(r))
    assert np.isclose(np.abs(r).max(), 10.0)
    assert lines[0] == 2 and lines[-1] == 50
    off = np.delete(spec, lines)
    assert off.max() < 1e-9 * spec[lines].min()
    assert spec[lines].max() / spec[lines].min() < 1 + 1e-9


def _run(p, periods=3):
    return frf.identify(p, SilLink, periods=periods, progress=False)


@pytest.fixture(scope="module")
def nominal():
    return _run(RigParams(), periods=4)  # 4 averaged: G's median error below 2 Hz 0.10, H1's 0.33


def test_torsional_mode_where_the_rig_model_puts_it(nominal):
    res, est = nominal
    p = RigParams()
    assert abs(res["modes_hz"][0] / p.torsional_hz - 1) < 0.02
    assert abs(res["antimodes_hz"][0] / (math.sqrt(p.k_nm_per_rad / p.j_arm_kgm2) / (2 * math.pi)) - 1) < 0.02
    assert abs(res["picked"]["mode_hz"] / p.torsional_hz - 1) < 0.02
    assert abs(res["damping"][0] / p.damping_ratio - 1) < 0.15
    for name in ("j1_kgm2", "j2_kgm2", "k_nm_per_rad"):
        assert abs(res["error_pct"][name]) < 3.0, name
    assert res["coherence_min"]["a2"] > 0.5


def test_reference_estimator_is_unbiased_where_h1_is_not(nominal):
    # below 2 Hz the loop's gain is high: H1 = S_uy / S_uu sees the feedback, G = S_ry / S_ru the plant
    res, est = nominal
    ft = res["fit"]
    f = est["f_hz"]
    low = f < 2.0
    mv, _ = frf.two_mass([ft[n] for n in frf.FIT_NAMES], 2 * math.pi * f[low], 1 / 800, 1000.0)
    g_err = np.abs(np.abs(est["g_v1"][low]) / np.abs(mv) - 1)
    h1_err = np.abs(np.abs(est["h1_v1"][low]) / np.abs(mv) - 1)
    assert np.median(g_err) < 0.15 < np.median(h1_err)


def test_halved_stiffness_moves_the_mode_by_one_over_root_two(nominal):
    res0, _ = nominal
    p = RigParams()
    res1, _ = _run(p.with_(k_nm_per_rad=p.k_nm_per_rad / 2))
    assert abs(res1["modes_hz"][0] / res0["modes_hz"][0] * math.sqrt(2) - 1) < 0.02
    assert abs(res1["modes_hz"][0] / (p.torsional_hz / math.sqrt(2)) - 1) < 0.02


def test_cli_writes_frf_json_csv_and_bode(cli, tmp_path):
    out = tmp_path / "frf"
    rc, so, se = cli("ident", "frf", "--out", out, "--periods", "2", "--rig-param", "damping_ratio=0.08", "--quiet")
    assert rc == 0, se
    res = json.loads((out / "frf.json").read_text())
    for key in ("modes_hz", "antimodes_hz", "damping", "fit"):
        assert key in res
    assert res["rig"]["damping_ratio"] == 0.08
    head = (out / "frf.csv").read_text().splitlines()[0].split(",")
    assert head[0] == "f_hz" and "coh_a2" in head
    assert (out / "bode.png").stat().st_size > 0


@pytest.mark.parametrize("args,reason", [
    (["--rig-param", "k=1"], "--rig-param k=1: expected NAME=VALUE with NAME one of"),
    (["--rig-param", "k_nm_per_rad=-1"], "k_nm_per_rad must be > 0"),
    (["--rig-param", "k_nm_per_rad=1e9"], "the torsional mode 2210 Hz is beyond what the rig model integrates"),
    (["--model", "arm2"], "this command identifies rig1"),
    (["--band", "1:0.5"], "--band: LO must be below HI"),
])
def test_frf_bad_input_is_one_line(cli, tmp_path, args, reason):
    out = tmp_path / "never"
    rc, _, se = cli("ident", "frf", "--out", out, "--link", "can", "--can", "nosuchcan0", *args)
    assert rc == 2 and se.count("\n") == 1 and reason in se, se
    assert not out.exists()


def test_hil_rig_takes_rig_param(tmp_path):
    # haac hil rig --rig-param: the same change of the rig as ident frf's (the stiffness halved)
    from haac.cli import main
    base = ["hil", "rig", "--link", "sil", "--controller", "pdac", "--speeds", "300", "--dwell", "0.5", "--quiet"]
    assert main(base + ["--out", str(tmp_path / "a")]) == 0
    assert main(base + ["--out", str(tmp_path / "b"), "--rig-param", "k_nm_per_rad=84224.8"]) == 0
    a = np.loadtxt(tmp_path / "a" / "pdac.csv", delimiter=",", skiprows=1)
    b = np.loadtxt(tmp_path / "b" / "pdac.csv", delimiter=",", skiprows=1)
    assert a.shape == b.shape and not np.allclose(a[:, 1], b[:, 1])  # the accelerometer sees another rig
    info = json.loads((tmp_path / "b" / "pdac.json").read_text())
    assert info["rig_params"]["k_nm_per_rad"] == 84224.8 and "rig_params" not in json.loads(
        (tmp_path / "a" / "pdac.json").read_text())


def test_hil_rig_bad_rig_param_is_one_line(cli, tmp_path):
    rc, _, se = cli("hil", "rig", "--link", "sil", "--controller", "pdac", "--out", tmp_path / "never",
                    "--rig-param", "stiffness=2")
    assert rc == 2 and se.count("\n") == 1 and "expected NAME=VALUE with NAME one of" in se, se
    assert not (tmp_path / "never").exists()
