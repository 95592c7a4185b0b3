"""``haac vib fleet`` (haac.vib.fleet over haac.engine): many recordings, trends, failures, Dask.

Two joints, three days each; j2's vibration grows by half each day (a zone
change), and one recording is broken. The local process pool and a Dask
LocalCluster with two workers give the same fleet.parquet; the broken file is
listed with its one-line error and the others are analysed.
"""

import json
import os

import pyarrow.parquet as pq
import pytest

from haac.cli import main
from haac.vib import synth

DAYS = ("2026-12-01", "2026-12-02", "2026-12-03")
SPEEDS = [300, 900, 1500]


@pytest.fixture(scope="module")
def fleet_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("fleet") / "in"
    d.mkdir()
    for j, base in (("j1", 0.010), ("j2", 0.015)):
        for k, day in enumerate(DAYS):
            amp = base * (1 + 0.5 * k) if j == "j2" else base
            synth.write_npy(d / f"{j}_{day}.npy", synth.sweep(SPEEDS, 9.0, amp_g=amp, noise_g=1e-4, seed=k))
    (d / "j1_2026-12-04.csv").write_text("t_s,accel_g\n0,1\n")
    (d / "notes.txt").write_text("not a recording\n")
    return d


def fleet(fleet_dir, out, *extra):
    return main(["vib", "fleet", str(fleet_dir), "--out", str(out), "--quiet", *extra])


@pytest.fixture(scope="module")
def local_run(fleet_dir):
    out = fleet_dir.parent / "out-local"
    assert fleet(fleet_dir, out, "--workers", "2") == 0
    return out


def test_fleet_outputs_trends_zone_changes_and_failures(local_run, capsys):
    out = local_run
    assert sorted(os.listdir(out)) == ["fig-trend.png", "fleet.json", "fleet.parquet", "summary.md"]
    t = pq.read_table(out / "fleet.parquet").to_pylist()
    good = [r for r in t if r["error"] is None]
    bad = [r for r in t if r["error"] is not None]
    assert len(good) == 6 * len(SPEEDS) and len(bad) == 1
    assert bad[0]["speed_rpm"] is None and "missing column speed_rpm" in bad[0]["error"]
    assert {(r["joint"], r["date"]) for r in good} == {(j, d) for j in ("j1", "j2") for d in DAYS}
    # j2 grows by 50 % then 33 %: its zone at 300 rpm goes C -> D, the worst zone C -> D
    j2 = {(r["date"], r["speed_rpm"]): r for r in good if r["joint"] == "j2"}
    assert j2[(DAYS[1], 300.0)]["rms_velocity_mm_s"] / j2[(DAYS[0], 300.0)]["rms_velocity_mm_s"] == pytest.approx(
        1.5, rel=1e-3)
    assert (j2[(DAYS[0], 300.0)]["zone"], j2[(DAYS[1], 300.0)]["zone"]) == ("C", "D")
    md = (out / "summary.md").read_text()
    assert "# Fleet summary: 7 recordings, 2 joints, 1 failed" in md
    assert "worst zone C -> D; 300 rpm C->D" in md
    assert "+50.0 % at 300 rpm" in md
    assert "j1_2026-12-04.csv" in md.split("## Failed recordings")[1]
    doc = json.loads((out / "fleet.json").read_text())
    assert len(doc["recordings"]) == 7 and doc["settings"]["severity"]["class"] == "I"


def test_fleet_on_a_dask_local_cluster_equals_the_process_pool(fleet_dir, local_run):
    out = fleet_dir.parent / "out-dask"
    assert fleet(fleet_dir, out, "--scheduler", "local", "--workers", "2") == 0
    assert pq.read_table(out / "fleet.parquet").equals(pq.read_table(local_run / "fleet.parquet"))
    assert (out / "summary.md").read_text() == (local_run / "summary.md").read_text()


def test_manifest_labels(fleet_dir, tmp_path):
    man = tmp_path / "m.csv"
    man.write_text("path,joint,date\n" + "".join(f"{fleet_dir}/j1_{d}.npy,axis-1,{i}\n" for i, d in enumerate(DAYS)))
    out = tmp_path / "out"
    assert main(["vib", "fleet", "--manifest", str(man), "--out", str(out), "--quiet", "--workers", "1"]) == 0
    t = pq.read_table(out / "fleet.parquet").to_pylist()
    assert {r["joint"] for r in t} == {"axis-1"} and sorted({r["date"] for r in t}) == ["0", "1", "2"]


def test_fleet_usage_errors(tmp_path, capsys):
    assert main(["vib", "fleet", "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "no recordings" in capsys.readouterr().err
    assert main(["vib", "fleet", str(tmp_path), "--out", str(tmp_path / "o"), "--pattern", "(", "--quiet"]) == 2
    assert "--pattern" in capsys.readouterr().err
