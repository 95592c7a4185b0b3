"""haac ident frf: the rig's frequency response in SIL (docs/identification.md, part 2)."""

import json
import math

import numpy as np
import pytest

from haac.ident import frf
from haac.link import SilLink
from haac.plant.rig import RigParams


def test_chirp_sweeps_its_lines_and_repeats():
    r = frf.chirp(800, 4, 100, 10.0)
    assert np.isclose(np.abs(r).max(), 10.0, rtol=1e-3)
    spec = np.abs(np.fft.rfft(np.tile(r, 3))) ** 2
    assert spec[3 * 4:3 * 100 + 1].sum() > 0.95 * spec.sum()  # the power on the band's lines
    assert spec[np.arange(len(spec)) % 3 != 0].max() < 1e-12 * spec.max()  # and only on whole-period lines
    lines = frf.excited_lines(r, 4, 100)
    assert lines[0] >= 4 and lines[-1] <= 100 and len(lines) > 0.9 * 97
    # the phase is the firmware's integer one: floor(2^32 frac(lo n / N + (hi - lo) n^2 / (2 N^2)))
    n = np.array([0, 1, 399, 799])
    want = [int((2 * 4 * int(k) * 800 + 96 * int(k) ** 2) % (2 * 800 ** 2) * 2 ** 32 // (2 * 800 ** 2)) for k in n]
    assert frf.chirp_phase_q32(n, 800, 4, 100).tolist() == want


class _Still:
    """The rig at rest, for the drive's torque alone."""
    n = 1

    def read(self, k):
        return (0.0,), (0.0,)

    def truth(self):
        return (0.0,), (0.0,)

    def step(self, tau, h):
        pass

    def extra_frames(self, k):
        return []

    def on_frame(self, fid, data):
        pass


def _torque(link, seq, q=0.0):
    from haac.proto import frames
    link.send(frames.SENSOR_IDS[0], frames.encode_sensor(q, 0.0, seq))
    got = None
    while (f := link.recv(0.2)) is not None:
        if f[0] == frames.TORQUE_ID:
            got = frames.decode_torque(f[1])
    link.advance()
    return got


def test_the_drive_adds_the_chirp_the_host_computes_and_leaving_run_disarms_it():
    # PD-AC with every gain and P-hat zero: the drive's torque is its excitation alone
    from haac import link as linkmod
    from haac.errors import HaacError
    from haac.ident import record
    from haac.proto import frames
    from haac.run.scenario import Scenario
    zero = [("kp", 0, 0.0), ("kd", 0, 0.0)] + [(n, j, 0.0) for n in ("adapt_gain", "p_hat0") for j in range(4)]
    sc = Scenario(controller="pdac", model="rig1", rate_hz=800, duration_s=1, params=zero)
    link = SilLink(sc)
    exc = (400, 3, 60, 50.0)
    with pytest.raises(HaacError, match="ERange"):  # the amplitude limit (TRAJ_EXC_AMP_MAX_NM)
        record.configure(link, "pdac", sc.preset, sc.param_frames(), frf.exc_fields(400, 3, 60, 1001.0))
    record.configure(link, "pdac", sc.preset, sc.param_frames(), frf.exc_fields(*exc))
    rec = record.lockstep(link, _Still(), 600, 1 / 800, progress=False)
    r = np.tile(frf.chirp(*exc), 2)[:600]
    assert np.abs(rec.tau_nm[:, 0] - r).max() <= 2.0 ** -9 + 1e-6  # the Torque frame's rounding
    with pytest.raises(HaacError, match="EState"):  # not while running
        linkmod.traj_set(link, 0, frames.TRAJ_EXC_AMP, 10.0)
    t = _torque(link, 600 & 0xFF, q=5.0)  # a position jump: FAULT(SensorJump)
    assert t[3] == 3 and t[0] == 0.0
    assert _torque(link, 601 & 0xFF) is None  # no torque in FAULT
    linkmod.command(link, frames.CMD_CLEAR_FAULT)
    linkmod.command(link, frames.CMD_ENABLE)
    assert [_torque(link, k)[0] for k in range(3)] == [0.0] * 3  # the fault disarmed it
    linkmod.command(link, frames.CMD_DISABLE)
    linkmod.traj_set(link, 0, frames.TRAJ_EXC_AMP, exc[3])
    linkmod.command(link, frames.CMD_ENABLE)
    again = [_torque(link, k)[0] for k in range(3)]  # armed again: from k = 0
    assert np.abs(np.array(again) - r[:3]).max() <= 2.0 ** -9 + 1e-6 and again[1] != 0.0
    linkmod.command(link, frames.CMD_DISABLE)
    linkmod.command(link, frames.CMD_ENABLE)
    assert [_torque(link, k)[0] for k in range(3)] == [0.0] * 3  # Disable disarmed it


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
