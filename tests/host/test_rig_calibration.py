"""The rig's calibration (haac.calibration, `haac rig`): the superposition
algebra, the fit, the choice, the shipped result against the paper, that the
controller shapes the vibration, and the generated docs."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from haac import calibration as cal
from haac.cli import main
from haac.plant.rig import RigParams
from haac.vib.paper import PAPER_TABLE2

REPO = Path(__file__).resolve().parents[2]
NAMES = [c.name for c in cal.CANDIDATES]


def synthetic_basis(seed=3, n=2400):
    """Fourteen speeds; per speed a baseline and one tone per candidate, the
    tones' amplitudes varying with speed differently per candidate."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 800.0
    speeds = cal.SPEEDS_PDAC
    sig0, resp = [], [[] for _ in NAMES]
    for s, sp in enumerate(speeds):
        base = 1e-4 * rng.standard_normal(n)
        sig0.append((base, 0.1 * base))
        for i, c in enumerate(cal.CANDIDATES):
            f = (i + 2) * sp / 60.0
            amp = (1.0 + 0.5 * math.sin(0.4 * s * (i + 1))) / c.bound * 0.01
            tone = amp * np.sin(2 * math.pi * f * t + i)
            resp[i].append((tone, tone * 2.0 / (i + 1)))
    return cal.Basis(NAMES, speeds, sig0, resp), sig0, resp


def test_gram_form_equals_the_explicit_sum():
    b, sig0, resp = synthetic_basis()
    theta = {"te_crank_arcsec": 20.0, "ripple_2_nm": 3.0, "friction_pos": 0.1}
    acc, disp = b.rms(theta)
    for s in (0, 7, 13):
        x_a = sig0[s][0] + sum(v * resp[NAMES.index(k)][s][0] for k, v in theta.items())
        x_d = sig0[s][1] + sum(v * resp[NAMES.index(k)][s][1] for k, v in theta.items())
        assert acc[s] == pytest.approx(np.sqrt(np.mean(x_a ** 2)), rel=1e-12)
        assert disp[s] == pytest.approx(np.sqrt(np.mean(x_d ** 2)), rel=1e-12)
    r = b.row(theta)
    assert r["var_accel_g2"] == pytest.approx(np.var(acc, ddof=1), rel=1e-12)


def test_fit_reaches_a_reachable_row_and_drops_amplitudes_at_zero():
    b, _, _ = synthetic_basis()
    truth = {"te_crank_arcsec": 25.0, "te_mesh_arcsec": 4.0, "ripple_1_nm": 6.0, "friction_pos": 0.2}
    target = b.row(truth)
    f = cal.fit(b, list(truth), target=target)
    assert f["feasible"] and all(abs(v - 1) < 1e-6 for v in f["ratios"].values())
    assert f["extremity"] == pytest.approx(max(f["theta"][k] / cal.BY_NAME[k].bound for k in f["active"]))
    # an amplitude fitted at its lower bound is no part of the calibration
    f2 = cal.fit(b, ["te_crank_arcsec", "te_mesh_arcsec", "ripple_1_nm", "te_input_arcsec"],
                 target=b.row({"te_crank_arcsec": 25.0, "te_mesh_arcsec": 4.0, "ripple_1_nm": 6.0}))
    assert "te_input_arcsec" not in f2["active"]


def test_choose_the_sensible_fit_with_the_smallest_amplitudes():
    fits = [{"feasible": True, "extremity": 0.9, "active": ["a"]}, {"feasible": False, "extremity": 0.1, "active": ["b"]},
            {"feasible": True, "extremity": 0.5, "active": ["c"]}]
    assert cal.choose(fits)["active"] == ["c"]
    assert cal.choose([fits[1]]) is None


def test_shipped_agreement_rule():
    shipped = RigParams()
    theta = {c.name: getattr(shipped, c.name) for c in cal.CANDIDATES if getattr(shipped, c.name)}
    assert cal.shipped_agrees(theta, shipped)[0]
    off = dict(theta, te_crank_arcsec=theta["te_crank_arcsec"] * 1.05)
    assert not cal.shipped_agrees(off, shipped)[0]
    assert not cal.shipped_agrees(dict(theta, te_mesh_arcsec=1.0), shipped)[0]


def test_shipped_calibration_reproduces_pdac_row():
    """The shipped RigParams, PD-AC over 300-1600 rpm through the report: every
    number of the row within 25 % of the paper's (a full run, ~10 s)."""
    doc = cal.report_doc({"pdac": cal.record("pdac", RigParams(), cal.SPEEDS_PDAC)})
    row = cal.row_of(doc, "pdac")
    r = cal.ratios(row)
    assert cal.within(row), r
    assert doc["labels"]["pdac"]["summary"]["n_speeds"] == 14


def test_the_controller_shapes_the_vibration():
    """PD-AC with its derivative gain doubled moves the RMS acceleration and
    displacement at 1000 rpm by more than 20 %: the vibration goes through the loop."""
    sp = [1000.0]
    rms = {}
    for label, cp in (("nominal", ()), ("kd x2", (("kd", 0, 1100.0),))):
        (a, d), = cal.processed(cal.record("pdac", RigParams(), sp, ctrl_params=cp), sp)
        rms[label] = (np.sqrt(np.mean(a ** 2)), np.sqrt(np.mean(d ** 2)))
    for q in (0, 1):
        assert abs(rms["kd x2"][q] / rms["nominal"][q] - 1) > 0.2, rms


def test_docs_rig_md_has_the_parameter_table():
    """docs/rig.md's parameter table is `haac rig params` (so it cannot drift from RigParams)."""
    assert cal.params_table_md() in (REPO / "docs" / "rig.md").read_text()


def test_results_md_has_the_generated_c7_part():
    text = (REPO / "docs" / "results.md").read_text()
    block = cal.docs_block_of(text)
    assert block is not None and "claim C7" in block and "per speed" in block


def test_docs_block_replaced_and_kept(tmp_path):
    from haac.commands.paper import _keep_c7_block
    b1 = cal.DOCS_BEGIN + "\none\n" + cal.DOCS_END + "\n"
    b2 = cal.DOCS_BEGIN + "\ntwo\n" + cal.DOCS_END + "\n"
    t = cal.replace_docs_block("# head\n", b1)
    assert cal.docs_block_of(t) == b1 and t.startswith("# head\n")
    t2 = cal.replace_docs_block(t + "tail\n", b2)
    assert cal.docs_block_of(t2) == b2 and t2.endswith("tail\n") and "one" not in t2
    # `haac paper --docs` rewrites the file but keeps the block
    p = tmp_path / "results.md"
    p.write_text(t2)
    assert cal.docs_block_of(_keep_c7_block(p, "# new section III\n")) == b2


def test_rig_params_cli(capsys):
    assert main(["rig", "params", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["j_arm_kgm2"]["value"] == 56.65 and d["j_arm_kgm2"]["source"] == "paper, Table 1"
    assert all(v["source"] for v in d.values())
    assert d["te_crank_arcsec"]["source"].startswith("calibrated")
    assert main(["rig"]) == 2
