"""Claims over a Monte-Carlo sweep: the interval, the grouping by sample and reading, failures."""

import math

import pytest

from haac.sim import robustness
from haac.sim.metrics import metric_columns


def test_wilson_interval():
    lo, hi = robustness.wilson(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-4) and hi == pytest.approx(0.9433, abs=1e-4)
    assert robustness.wilson(0, 20)[0] == 0.0 and robustness.wilson(20, 20)[1] == 1.0
    assert all(math.isnan(x) for x in robustness.wilson(0, 0))


def row(sample, controller, disturbance, adapt, delay=False, error=None, **m):
    r = {c: 1.0 for c in metric_columns()}
    r.update({"sample": sample, "controller": controller, "disturbance": disturbance, "adapt": adapt,
              "delay": delay, "error": error, "settle_time_s": 5.0, "peak_torque_nm_1": 100.0,
              "peak_torque_nm_2": 100.0, "max_abs_error_last_2s_rad_1": 0.001, "max_abs_error_last_2s_rad_2": 0.001})
    r.update(m)
    return r


def sample(i, haac_rms_literal, haac_rms_gamma, delay=False, pdac_error=None):
    out = []
    for rd, rms in (("literal", haac_rms_literal), ("gamma", haac_rms_gamma)):
        for d in (1, 2, 3):
            out.append(row(i, "haac", d, rd, delay, rms_error_rad_1=rms, rms_error_rad_2=rms))
        out.append(row(i, "pdac", 1, rd, delay, pdac_error, rms_error_rad_1=0.5, rms_error_rad_2=0.5))
    out.append(row(i, "smac", 1, None, delay, rms_error_rad_1=0.5, rms_error_rad_2=0.5))
    return out


def test_claims_are_judged_per_sample_and_reading():
    rows = sample(0, 0.1, 0.9) + sample(1, 0.1, 0.1, delay=True) + sample(2, 0.9, 0.1, delay=True) + \
        sample(3, 0.1, 0.1, pdac_error="HaacError: step 3: the drive reported fault 3") + sample(4, 0.9, 0.1)
    res = robustness.judge_table(rows)
    lit, gam = res["literal"]["C1"], res["gamma"]["C1"]
    assert (lit["holds"], lit["n"], lit["failed"]) == (2, 4, 1)   # samples 0, 1 hold; 3 has a failed PD-AC
    assert (gam["holds"], gam["n"], gam["failed"]) == (3, 4, 1)   # samples 1, 2, 4
    assert lit["fraction"] == pytest.approx(0.5) and lit["ci95"] == list(robustness.wilson(2, 4))
    assert res["literal"]["C6"]["n"] == 5 and res["literal"]["C6"]["failed"] == 0  # C6 does not need PD-AC
    by = res["literal"]["by_delay"]
    assert by["True"]["C1"]["holds"] == 1 and by["True"]["C1"]["n"] == 2
    assert by["False"]["C1"]["holds"] == 1 and by["False"]["C1"]["n"] == 2 and by["False"]["C1"]["failed"] == 1
    fails = {(f["controller"], f["adapt"]): f for f in robustness.failures(rows)}
    assert fails[("pdac", "literal")]["failed"] == 1 and fails[("haac", "gamma")]["failed"] == 0
    md = robustness.markdown(res, "spec", 5, "runs.parquet", "haac paper --robustness", robustness.failures(rows))
    lo, hi = robustness.wilson(3, 4)
    assert f"| C1 | 0.50 [0.15, 0.85] (1 failed) | 0.75 [{lo:.2f}, {hi:.2f}] (1 failed) |" in md


def test_robustness_command_end_to_end(tmp_path, cli):
    spec = tmp_path / "r.toml"
    spec.write_text("""
[base]
duration_s = 3
[[grid]]
controller = ["haac"]
disturbance = [1, 2, 3]
adapt = ["literal", "gamma"]
[[grid]]
controller = ["pdac"]
disturbance = [1]
adapt = ["literal", "gamma"]
[[grid]]
controller = ["smac"]
disturbance = [1]
[random]
runs = 3
seed = 4
plant.p_error_pct = 5
""")
    rc, out, err = cli("paper", "--robustness", spec, "--out", tmp_path / "o", "--workers", "2", "--quiet")
    assert rc == 0, err
    md = (tmp_path / "o" / "robustness.md").read_text()
    lines = [ln for ln in md.splitlines() if ln.startswith("| C")]
    assert len(lines) >= 6 and all(ln.count("[") == 2 for ln in lines[:6])
    assert (tmp_path / "o" / "sweep" / "runs.parquet").exists()
    rc, out, err = cli("paper", "--robustness", spec, "--samples", "5", "--out", tmp_path / "o", "--quiet")
    assert rc == 0, err
    assert "Fraction of the 5 samples" in (tmp_path / "o" / "robustness.md").read_text()
    # a table made by other code is kept aside and the study runs again
    import pyarrow.parquet as pq
    t = tmp_path / "o" / "sweep" / "runs.parquet"
    pq.write_table(pq.read_table(t).replace_schema_metadata({"haac_fingerprint": "e" * 16}), t)
    rc, out, err = cli("paper", "--robustness", spec, "--samples", "5", "--out", tmp_path / "o")
    assert rc == 0, err
    assert "kept as runs-eeeeeeeeeeeeeeee.parquet" in out
    assert (tmp_path / "o" / "sweep" / "runs-eeeeeeeeeeeeeeee.parquet").exists()
    assert pq.read_table(t).num_rows == 5 * 9
