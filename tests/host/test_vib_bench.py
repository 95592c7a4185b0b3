"""``haac bench vib`` runs end to end on a short recording (a smoke test, not a timed test)."""

import json
import math

from haac.vib import bench


def test_bench_small(tmp_path, capsys):
    out = tmp_path / "b"
    args = ["--hours", "0.05", "--cases", "memory,npy", "--out", str(out), "--quiet", "--tmpdir", str(tmp_path)]
    assert bench.main(args) == 0
    text = capsys.readouterr().out
    assert "processing (CPU time)" in text and "peak RSS" in text
    res = json.loads((out / "bench_vib.json").read_text())
    n = int(round(0.05 * 3600 / 14 * 800)) * 14
    assert res["n_samples"] == n
    for case in ("memory", "npy"):
        c = res["cases"][case]
        assert c["n_samples"] == n and c["n_speeds"] == 14
        assert c["peak_rss_mb"] >= c["rss_after_imports_mb"] > 0
        # the chain really ran: 300 rpm row against the synthetic signal's analytic RMS (noise included)
        a = 0.008 + 6e-6 * 300
        expected = math.sqrt((a ** 2 + (0.3 * a) ** 2) / 2 + 1e-4 ** 2)
        assert abs(c["rms_accel_g_300rpm"] / expected - 1) < 0.005
    assert set(res["verdict"]) == {"process_samples_per_s_min", "process_target_met", "process_goal_met",
                                   "peak_rss_mb_max", "memory_target_met"}
    assert [p.name for p in tmp_path.iterdir()] == ["b"]  # temporary files removed


def test_bench_fleet_small(tmp_path, capsys):
    out = tmp_path / "f"
    args = ["--fleet", "--fleet-recordings", "2", "--fleet-hours", "0.05", "--out", str(out), "--quiet",
            "--tmpdir", str(tmp_path)]
    assert bench.main(args) == 0
    assert "scaling 2/1" in capsys.readouterr().out
    res = json.loads((out / "bench_vib_fleet.json").read_text())
    assert set(res["runs"]) == {"1", "2"} and res["n_samples"] == 2 * int(round(0.05 * 3600 / 14 * 800)) * 14
    assert res["scaling"] == res["runs"]["2"]["samples_per_s"] / res["runs"]["1"]["samples_per_s"]
    assert [p.name for p in tmp_path.iterdir()] == ["f"]
