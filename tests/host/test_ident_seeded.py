"""haac ident seeded: case 3 from P-hat(0) = ident.json's P-hat next to P-hat(0) = 0."""

import csv
import json

import numpy as np
import pytest

from haac.ident import apply as applymod, seeded
from haac.link import SilLink
from haac.run import runner
from haac.run.base import columns

P = [11.6052, 3.9569, 5.1440]  # an identification's P-hat (docs/identification.md, section 1)


def _ident(tmp_path):
    f = tmp_path / "ident.json"
    f.write_text(json.dumps({"model": "arm2", "p_hat": P, "ci95_halfwidth": [0.0017, 0.0008, 0.001]}))
    return f


def test_seeded_runs_start_from_the_seed_and_projection_keeps_the_box():
    s = applymod.seed({"model": "arm2", "p_hat": P, "ci95_halfwidth": [0.0, 0.0, 0.0]})
    todo = dict(seeded.scenarios(s, duration_s=1.0))
    assert len(todo) == 13
    idx = {c: i for i, c in enumerate(columns(2))}
    ph = {}
    for key in ("haac-zero-gamma", "haac-seeded-gamma", "haac-projected-gamma"):
        sc = todo[key]
        data, _ = runner.run(sc, SilLink(sc), progress=False)
        ph[key] = data[:, [idx[f"phat{j + 1}"] for j in range(3)]]
    assert np.all(ph["haac-zero-gamma"][0] == 0.0)
    np.testing.assert_allclose(ph["haac-seeded-gamma"][0], P, rtol=1e-3)  # P-hat(0) is the seed
    lo, hi = np.array(s.p_min), np.array(s.p_max)
    # the first second's transient (e(0) = 1 rad) throws P-hat far out of the box unless it is projected
    inside = lambda x: np.all((x >= lo - 1e-4) & (x <= hi + 1e-4))
    assert not inside(ph["haac-seeded-gamma"]) and inside(ph["haac-projected-gamma"])
    assert not np.array_equal(ph["haac-seeded-gamma"], ph["haac-projected-gamma"])


def test_cli_writes_the_table_and_replaces_the_docs_block(cli, tmp_path):
    doc = tmp_path / "doc.md"
    doc.write_text(f"# before\n\n{seeded.DOCS_BEGIN}\nold table\n{seeded.DOCS_END}\n\n## after\n")
    out = tmp_path / "seeded"
    rc, so, se = cli("ident", "seeded", _ident(tmp_path), "--out", out, "--duration", "2", "--docs", doc, "--quiet")
    assert rc == 0, se
    res = json.loads((out / "seeded.json").read_text())
    assert set(res["claims"]) == {f"{rd}-{st}" for rd in ("literal", "gamma") for st in seeded.STARTS}
    assert set(res["claims"]["gamma-seeded"]) == {"C1", "C2", "C3"}
    rows = list(csv.DictReader((out / "seeded.csv").open()))
    assert len(rows) == 13 and rows[0].keys() == set(seeded.CSV_FIELDS)
    r = next(r for r in rows if (r["controller"], r["start"], r["reading"]) == ("haac", "projected", "gamma"))
    m = res["runs"]["haac-projected-gamma"]
    assert float(r["settle_time_s"]) == float(f"{m['settle_time_s']:.6g}")
    assert f"HAAC {m['settle_time_s']:.2f}," in res["claims"]["gamma-projected"]["C2"]["evidence"]
    assert m["scenario"]["params"][:2] == [["features", 0, 4.0], ["p_min", 0, P[0] - 0.2 * P[0]]]
    text = doc.read_text()
    md = (out / "seeded.md").read_text()
    assert text == f"# before\n\n{md}\n## after\n" and "old table" not in text
    assert "| gamma | HAAC | ident.json |" in md and "--duration 2" in md


def test_seeded_bad_input_is_one_line(cli, tmp_path):
    f = tmp_path / "ident.json"
    f.write_text(json.dumps({"model": "rig1", "p_hat": P, "ci95_halfwidth": P}))
    rc, _, se = cli("ident", "seeded", f, "--out", tmp_path / "never")
    assert rc == 2 and se.count("\n") == 1 and "apply seeds the arm's P-hat" in se, se
    assert not (tmp_path / "never").exists()


SPEC = """
title = "small"
[base]
duration_s = 1.5
rate_hz = 800
numeric = "float"
preset = "paper"
[[grid]]
controller = ["haac", "pdac"]
disturbance = [1]
adapt = ["gamma"]
[[grid]]
controller = ["smac"]
disturbance = [1]
[random]
runs = 50
seed = 5
plant.p_error_pct = 20
delay = { choice = [false, true] }
"""


def test_start_params_of_the_robustness_starts():
    from haac.plant.arm2 import plant_p
    s = applymod.seed({"model": "arm2", "p_hat": P, "ci95_halfwidth": [0.0, 0.0, 0.0]})
    assert seeded.start_params(s, "zero") == []
    assert seeded.start_params(s, "seeded") == s.params()
    assert seeded.start_params(s, "projected") == [("features", 0, 4.0)] + s.params()
    own = dict(((n, i), v) for n, i, v in seeded.start_params(s, "own", (10.0, -20.0, 5.0)))
    want = plant_p((10.0, -20.0, 5.0))
    for i in range(3):
        assert own[("p_hat0", i)] == pytest.approx(want[i])
        assert own[("p_min", i)] == pytest.approx(0.8 * want[i]) and own[("p_max", i)] == pytest.approx(1.2 * want[i])
    assert own[("features", 0)] == 4.0


def test_robustness_with_seeding_runs_every_start(tmp_path):
    spec = tmp_path / "small.toml"
    spec.write_text(SPEC)
    s = applymod.seed({"model": "arm2", "p_hat": P, "ci95_halfwidth": [0.0, 0.0, 0.0]})
    rows = seeded.robustness(s, samples=2, spec_path=str(spec), log=lambda m: None)
    assert set(rows) == set(seeded.ROB_STARTS)
    for st, r in rows.items():
        assert len(r) == 2 * 3  # per sample: HAAC, PD-AC, and the SM-AC run every start shares
        assert sum(x["controller"] == "smac" for x in r) == 2
    key = lambda x: (x["sample"], x["controller"])
    zero = {key(x): x for x in rows["zero"]}
    for st in ("seeded", "projected", "own"):
        for x in rows[st]:
            z = zero[key(x)]
            if x["controller"] == "smac":
                assert x is z or x == z
            else:  # the start changed the run
                assert x["rms_error_rad_1"] != z["rms_error_rad_1"], (st, key(x))
    summary = seeded.robustness_summary(rows)
    md = seeded.robustness_markdown(summary, 2, "cmd")
    assert md.startswith(seeded.ROB_BEGIN) and md.rstrip().endswith(seeded.ROB_END)
    line = next(x for x in md.splitlines() if x.startswith("| HAAC under (26) | gamma |"))
    assert line.count(" of 2 (") == len(seeded.ROB_STARTS)
    assert sum(f["runs"] for f in summary["own"]["failures"]) == 6
