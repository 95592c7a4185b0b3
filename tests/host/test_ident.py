"""haac ident dynamics: the regressor, the excitation, the estimate in SIL (docs/identification.md)."""

import json
from pathlib import Path

import numpy as np
import pytest

from haac.ident import dynamics, estimate, excitation as exmod, model as modelmod, record
from haac.plant.arm2 import P_TRUE, Arm2Plant, plant_p

# the robustness sweep's sensor noise at the top of its ranges (sweeps/robustness.toml)
Q_NOISE, QDOT_NOISE = 1e-4, 2e-2
REPO = Path(__file__).resolve().parents[2]


def _states(n, seed=3):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-3, 3, (n, 2)), rng.uniform(-4, 4, (n, 2)), rng.uniform(-4, 4, (n, 2)),
            rng.uniform(-30, 30, (n, 2)))


@pytest.mark.parametrize("model", ["arm2", "arm2-printed"])
def test_regressor_is_the_plants_inverse_dynamics(model):
    # tau = Phi(q, q', q', a) P, fed to the plant's own equations (haac.plant.arm2, written apart),
    # gives back a
    q, qd, _, a = _states(200)
    plant = Arm2Plant(disturbance=0, gravity="printed" if model == "arm2-printed" else "corrected")
    tau = np.einsum("knm,m->kn", modelmod.regressor(model, q, qd, qd, a), P_TRUE)
    back = np.array([plant.accel(0.0, *q[k], *qd[k], *tau[k]) for k in range(len(q))])
    np.testing.assert_allclose(back, a, atol=1e-9 * 30)


@pytest.mark.parametrize("numeric,tol", [("f32", 2e-4), ("q16", 3e-3)])
@pytest.mark.parametrize("model", ["arm2", "arm2-printed", "rig1"])
def test_regressor_equals_the_firmwares(model, numeric, tol):
    q, qd, v, a = _states(300, seed=11)
    n = modelmod.INFO[model].n
    q, qd, v, a = (x[:, :n].astype(np.float32).astype(float) for x in (q, qd, v, a))
    ours = modelmod.regressor(model, q, qd, v, a)
    fw = modelmod.firmware_regressor(model, q, qd, v, a, numeric)
    assert np.abs(ours - fw).max() <= tol * np.maximum(1.0, np.abs(ours)).max()


@pytest.fixture(scope="module")
def planned():
    lim = exmod.default_limits("arm2")
    return exmod.optimize("arm2", lim, 0.2, 5, periods=4, starts=1), lim  # the CLI's default: 4 starts


def test_optimised_excitation_within_limits_and_well_conditioned(planned):
    exc, lim = planned
    assert exmod.violations(exc, lim, "arm2") == []
    assert exc.cond < 1.5
    # the starts it improves on: a random series scaled into the limits is far worse
    rng = np.random.default_rng(0)
    a = rng.standard_normal((2, 5)) * 0.3
    a -= a.mean(axis=1, keepdims=True)
    b = np.zeros((2, 5))
    rnd = exmod.Excitation(0.2, a, b, np.zeros(2))
    assert exmod.condition(rnd, "arm2") > 3 * exc.cond
    q, qd, qdd = exc.as_float32().evaluate([0.0])
    assert np.abs(qd).max() < 1e-5 and np.abs(qdd).max() < 1e-4


def test_violations_name_what_leaves_the_limits(planned):
    exc, lim = planned
    big = exmod.Excitation(exc.fundamental_hz, 3 * exc.a, 3 * exc.b, exc.q0)
    text = " ".join(exmod.violations(big, lim, "arm2"))
    assert "outside its limits" in text and "|q'|" in text
    slow = exmod.Limits(lim.q_min_rad, lim.q_max_rad, lim.qdot_max_rad_s, (3.0, 3.0))
    assert any("|q''|" in v for v in exmod.violations(exc, slow, "arm2"))
    moving = exmod.Excitation(exc.fundamental_hz, exc.a + 0.1, exc.b, exc.q0)
    assert any("does not start at rest" in v for v in exmod.violations(moving, lim, "arm2"))


def _ident(exc, lim, plant_error=(0.0, 0.0, 0.0), seed=1):
    sc = dynamics.world("arm2", "haac", 800.0, "float", exc.duration_s, plant_error, Q_NOISE, QDOT_NOISE, seed)
    s = estimate.Settings()
    dynamics.check(exc, lim, "arm2", s, sc.h)
    rec = dynamics.run_sil(exc, sc, lim, progress=False)
    est = estimate.identify(rec, "arm2", s)
    return sc, rec, est


@pytest.fixture(scope="module")
def nominal(planned):
    exc, lim = planned
    return _ident(exc, lim, seed=7)


def test_paper_parameters_recovered_within_2_percent(nominal, planned):
    sc, rec, est = nominal
    err = np.abs(est.p_hat - np.array(P_TRUE)) / np.array(P_TRUE)
    assert np.all(err < 0.02), err
    # the intervals are informative (well below the 2 %) and the residual is the noise's size
    assert np.all((est.ci95[:, 1] - est.ci95[:, 0]) / 2 / est.p_hat < 0.005)
    assert np.all(est.residual_rms_nm < 2.0)
    # the drive ran the planned motion: after HAAC's first period it tracks it to a few 0.01 rad
    exc, _ = planned
    k = int(round(exc.period_s / rec.h))
    e = rec.q_true_rad[k:] - exc.as_float32().evaluate(rec.t_s[k:])[0]
    assert np.sqrt(np.mean(e ** 2)) < 0.03
    assert estimate.consistency("arm2", est.p_hat, exmod.default_limits("arm2"))["positive_definite_workspace"]


def test_wrong_regressor_or_misaligned_data_misses(nominal):
    # the checks can fail: the printed paper's gravity (cos q2 for cos q1) on the arm's data misses P,
    # the torque recorded 4 control periods (5 ms) late shows in the residual
    sc, rec, est = nominal
    s = estimate.Settings()
    wrong = estimate.identify(rec, "arm2-printed", s)
    assert np.abs(wrong.p_hat - np.array(P_TRUE)).max() / min(P_TRUE) > 0.02
    assert np.all(wrong.residual_rms_nm > 5 * est.residual_rms_nm)
    late = record.Recording(rec.h, rec.q_rad, rec.qdot_rad_s, np.roll(rec.tau_nm, 4, axis=0), rec.q_true_rad,
                            rec.qdot_true_rad_s)
    shifted = estimate.identify(late, "arm2", s)
    assert np.all(shifted.residual_rms_nm > 3 * est.residual_rms_nm)


def test_estimate_follows_the_perturbed_plant(planned):
    exc, lim = planned
    pe = (15.0, -12.0, 10.0)
    sc, _, est = _ident(exc, lim, pe, seed=8)
    plant = np.array(plant_p(sc.plant_error_pct))
    assert np.all(np.abs(est.p_hat - plant) / plant < 0.02)
    assert np.all(np.abs(est.p_hat - np.array(P_TRUE)) / np.array(P_TRUE) > 0.08)


def test_least_squares_refuses_too_few_rows():
    phi = modelmod.regressor("arm2", np.zeros((5, 2)), np.zeros((5, 2)), np.zeros((5, 2)), np.zeros((5, 2)))
    from haac.errors import HaacError
    with pytest.raises(HaacError, match="rank"):
        estimate.least_squares(phi, np.zeros((5, 2)))


def test_consistency_flags_an_impossible_estimate():
    lim = exmod.default_limits("arm2")
    assert not estimate.consistency("arm2", [1.0, 1.0, 2.0], lim)["positive_definite_workspace"]
    assert estimate.consistency("arm2", P_TRUE, lim)["positive_definite_all_q"]


# ---- the command ---------------------------------------------------------------------------

def test_cli_writes_ident_json(cli, tmp_path, planned):
    exc, _ = planned
    f = tmp_path / "exc.json"
    exc.periods = 2
    f.write_text(json.dumps(exc.as_dict()))
    out = tmp_path / "id"
    rc, so, se = cli("ident", "dynamics", "--model", "arm2", "--link", "sil", "--out", out, "--excitation", f,
                     "--q-noise", Q_NOISE, "--qdot-noise", QDOT_NOISE, "--plant-error-pct=-10,5,0", "--quiet")
    assert rc == 0, se
    res = json.loads((out / "ident.json").read_text())
    for key in ("model", "p_hat", "ci95", "cond", "residual_rms_nm"):
        assert key in res
    assert res["model"] == "arm2" and len(res["ci95"]) == 3
    assert max(abs(x) for x in res["error_vs_plant_pct"]) < 2.0
    assert res["world"]["plant_error_pct"] == [-10.0, 5.0, 0.0]
    for name in ("fit.png", "excitation.png", "recording.csv", "ident.md", "excitation.json"):
        assert (out / name).stat().st_size > 0


def test_cli_estimates_from_a_recording(cli, tmp_path, nominal, planned):
    # the CSV the command writes, read back: the same estimate as from the run in memory
    sc, rec, est = nominal
    exc, _ = planned
    d = tmp_path / "run"
    d.mkdir()
    cols = np.column_stack([rec.t_s, rec.q_rad, rec.qdot_rad_s, rec.tau_nm])
    np.savetxt(d / "recording.csv", cols, delimiter=",", comments="", fmt="%.9g",
               header="t_s,q1_rad,q2_rad,qdot1_rad_s,qdot2_rad_s,tau1_nm,tau2_nm")
    (d / "excitation.json").write_text(json.dumps(exc.as_dict()))
    out = tmp_path / "again"
    rc, _, se = cli("ident", "dyn", "--recording", d / "recording.csv", "--out", out, "--no-plots", "--quiet")
    assert rc == 0, se
    res = json.loads((out / "ident.json").read_text())
    np.testing.assert_allclose(res["p_hat"], est.p_hat, rtol=1e-6)
    assert res["run"]["link"] == "recording" and res["tracking_rms_rad"] is None
    (d / "bad.csv").write_text("t_s,q1_rad\n0,0\n")
    rc, _, se = cli("ident", "dyn", "--recording", d / "bad.csv", "--excitation", d / "excitation.json", "--out",
                    tmp_path / "never")
    _one_line_exit_2(rc, se)
    assert "expected the columns" in se


def test_one_second_excitation_with_a_short_trim(cli, tmp_path):
    # the HIL test's excitation (tests/hil/test_ident.py) in SIL: 1 s, refused with the default 1 s trim
    exc = REPO / "tests" / "hil" / "data" / "ident-excitation-1s.json"
    out = tmp_path / "short"
    args = ("ident", "dynamics", "--excitation", exc, "--cutoff-hz", "10", "--q-noise", Q_NOISE, "--qdot-noise",
            QDOT_NOISE, "--seed", "3", "--no-plots", "--quiet", "--out", out)
    rc, _, se = cli(*args)
    _one_line_exit_2(rc, se)
    assert "too little data" in se
    rc, _, se = cli(*args, "--trim-s", "0.25")
    assert rc == 0, se
    res = json.loads((out / "ident.json").read_text())
    assert res["estimator"]["trim_s"] == 0.25 and res["run"]["steps"] == 800
    assert max(abs(x) for x in res["error_vs_plant_pct"]) < 2.0


def _one_line_exit_2(rc, se):
    assert rc == 2
    assert se.count("\n") == 1 and se.startswith("haac ident: error: ")


@pytest.mark.parametrize("args,reason", [
    (["--model", "arm3"], "the drive runs no such model (it runs arm2, arm2-printed, rig1)"),
    (["--model", "rig1"], "this command identifies arm2, arm2-printed"),
    (["--harmonics", "1"], "too little data for the regressor's rank: with 1 harmonic(s) that start at rest"),
    (["--fundamental-hz", "0.5", "--periods", "1", "--harmonics", "2"], "too little data for the regressor's rank"),
    (["--q-range=-0.01:0.01", "--harmonics", "2", "--starts", "1"], "the limits leave no excitation that determines P"),
    (["--starts", "0"], "--starts: 0 is outside 1..100"),
    (["--fundamental-hz", "1", "--periods", "1"], "after the filter's edges (1 s each end)"),
    (["--trim-s=-0.5"], "--trim-s: -0.5 is outside 0..60"),
])
def test_bad_input_is_one_line_exit_2_before_anything_moves(cli, tmp_path, args, reason):
    out = tmp_path / "never"
    rc, _, se = cli("ident", "dynamics", "--out", out, "--link", "can", "--can", "nosuchcan0", "--quiet", *args)
    _one_line_exit_2(rc, se)
    assert reason in se
    assert not out.exists()  # refused before the output, the interface and the drive


def test_excitation_outside_the_limits_is_refused(cli, tmp_path, planned):
    exc, _ = planned
    f = tmp_path / "fast.json"
    f.write_text(json.dumps(exmod.Excitation(exc.fundamental_hz, 2 * exc.a, 2 * exc.b, exc.q0).as_dict()))
    out = tmp_path / "never"
    rc, _, se = cli("ident", "dynamics", "--out", out, "--excitation", f, "--link", "can", "--can", "nosuchcan0")
    _one_line_exit_2(rc, se)
    assert "excitation outside the limits: joint" in se
    assert not out.exists()
