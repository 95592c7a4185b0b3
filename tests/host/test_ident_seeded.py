"""haac ident seeded: case 3 from P-hat(0) = ident.json's P-hat next to P-hat(0) = 0."""

import csv
import json

import numpy as np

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
