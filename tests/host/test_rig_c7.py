"""Claim C7 decided three ways (haac.vib.paper): the per-speed verdict, and
the three verdicts in `haac vib report`'s table.json and table.md."""

import json

import pytest

from haac.cli import main
from haac.vib import synth
from haac.vib.paper import c7_per_speed, c7_three_ways, compare, render_c7_md

SEG_S = 9.0


def rows(values, speeds=range(600, 1700, 100)):
    return [{"speed_rpm": float(s), "rms_accel_g": a, "rms_disp_mm": d} for s, (a, d) in zip(speeds, values)]


def test_per_speed_counts_signs_and_majority():
    pd = rows([(0.02, 0.05)] * 11)
    ha = rows([(0.01, 0.06)] * 5 + [(0.03, 0.04)] * 6)  # accel smaller at 5 of 11, disp at 6 of 11
    v = c7_per_speed(pd, ha)
    assert v["n_speeds"] == 11 and v["speeds_rpm"][0] == 600.0 and v["speeds_rpm"][-1] == 1600.0
    assert v["accel"] == {"haac": 5, "pdac": 6, "tie": 0} and v["disp"] == {"haac": 6, "pdac": 5, "tie": 0}
    assert v["status"] == "not reproduced"  # accel favours HAAC at 5 of 11 only
    assert v["rows"][0]["accel_haac_minus_pdac"] == pytest.approx(-0.01)
    assert v["rows"][0]["accel_relative"] == pytest.approx(-0.5) and v["rows"][0]["accel_smaller"] == "haac"
    assert v["rows"][-1]["disp_smaller"] == "haac"
    assert v["largest_relative_difference"]["accel"] == pytest.approx(0.5)
    ha_better = rows([(0.01, 0.04)] * 6 + [(0.03, 0.06)] * 5)
    assert c7_per_speed(pd, ha_better)["status"] == "reproduced"


def test_per_speed_uses_only_common_speeds_and_ties():
    pd = rows([(0.02, 0.05)] * 14, range(300, 1700, 100))
    ha = rows([(0.02, 0.04)] * 11)
    v = c7_per_speed(pd, ha)
    assert v["n_speeds"] == 11 and v["accel"]["tie"] == 11 and v["status"] == "not reproduced"
    assert c7_per_speed(pd, rows([(0.01, 0.01)], [2000]))["status"] == "undecided"
    # exactly half of the speeds is no majority
    half = c7_per_speed(rows([(0.02, 0.05)] * 10), rows([(0.01, 0.04)] * 5 + [(0.03, 0.06)] * 5))
    assert half["accel"]["haac"] == 5 and half["n_speeds"] == 10 and half["status"] == "not reproduced"
    assert c7_per_speed(None, ha)["status"] == "undecided"


def test_compare_gives_three_verdicts_and_markdown():
    s = {"speed_min_rpm": 600.0, "speed_max_rpm": 1600.0, "n_speeds": 11, "mean_accel_g": 0.015,
         "var_accel_g2": 2e-5, "mean_disp_mm": 0.04, "var_disp_mm2": 2e-4}
    pd, ha = rows([(0.02, 0.05)] * 11), rows([(0.01, 0.04)] * 11)
    c = compare({"p": s, "h": dict(s, var_accel_g2=1e-5, var_disp_mm2=1e-4)}, {"pdac": "p", "haac": "h"},
                common=(s, dict(s, var_accel_g2=3e-5), [600.0]), per_speed=(pd, ha))
    assert c["c7"]["verdicts"] == {"paper_ranges": "reproduced", "common_speeds": "not reproduced",
                                   "per_speed": "reproduced"}
    assert c7_three_ways(c["c7"]) == c["c7"]["verdicts"]
    md = render_c7_md(c["c7"])
    assert "per speed: **REPRODUCED**: of 11 common speeds, HAAC has the smaller RMS acceleration at 11" in md
    assert "| 600 | -1.000e-02 | -50.0 % | HAAC |" in md
    assert compare({}, {"pdac": None, "haac": None})["c7"]["verdicts"]["per_speed"] is None


def test_report_writes_the_three_verdicts(tmp_path):
    """`haac vib report --compare-paper`: PD-AC over 300-1600, HAAC over 600-1600,
    HAAC lower than PD-AC at every common speed but rising more steeply: the
    three ways disagree, and table.json and table.md carry all three."""
    pd, ha = tmp_path / "pdac.csv", tmp_path / "haac.csv"
    synth.write_csv(pd, synth.sweep(range(300, 1700, 100), SEG_S, amp_g=lambda s: 0.02, noise_g=1e-4))
    synth.write_csv(ha, synth.sweep(range(600, 1700, 100), SEG_S, amp_g=lambda s: 0.002 + 1e-5 * s, noise_g=1e-4))
    out = tmp_path / "out"
    assert main(["vib", "report", str(pd), str(ha), "--out", str(out), "--compare-paper", "--no-plot"]) == 0
    c7 = json.loads((out / "table.json").read_text())["paper"]["c7"]
    assert c7["verdicts"] == {"paper_ranges": "not reproduced", "common_speeds": "not reproduced",
                              "per_speed": "reproduced"}
    ps = c7["computed_per_speed"]
    assert ps["n_speeds"] == 11 and ps["accel"]["haac"] == 11
    md = (out / "table.md").read_text()
    assert "computed, per speed: **REPRODUCED**" in md and "computed, common speeds only" in md
    assert "computed, over each label's speeds (the paper's ranges): **NOT REPRODUCED**" in md
