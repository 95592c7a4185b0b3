"""haac sweep: the spec, one row = one `haac sim` run, resuming, Ctrl-C, Dask."""

import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

import haac.sweep as sweepmod
from haac import sweep
from haac.errors import HaacError, UsageError
from haac.sim.metrics import metric_columns
from haac.sweep.spec import load, parse

from conftest import REPO

SMALL = {"base": {"duration_s": 1.0},
         "grid": {"controller": ["haac", "pdac"], "param.kf": [150.0, 250.0]},
         "random": {"runs": 2, "seed": 5, "plant": {"p_error_pct": 10},
                    "sensor.q_noise_rad": {"uniform": [0.0, 1e-4]}, "delay": {"choice": [False, True]}}}


def rows(path):
    t = pq.read_table(path).to_pylist()
    return {r["run_id"]: {k: v for k, v in r.items() if k != "wall_time_s"} for r in t}


def same(a, b):
    assert a.keys() == b.keys()
    for k in a:
        for c in a[k]:
            x, y = a[k][c], b[k][c]
            assert x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y)), (k, c, x, y)


# -- the spec -------------------------------------------------------------------
def test_runs_are_the_grid_times_the_samples_with_shared_draws():
    s = parse(SMALL)
    runs = list(s.runs())
    assert s.n_runs == len(runs) == 8
    assert len({r["run_id"] for r in runs}) == 8
    for sample in (0, 1):
        draws = [{k: v for k, v in r["inputs"].items() if k.startswith(("plant.", "sensor.")) or k in ("delay", "seed")}
                 for r in runs if r["sample"] == sample]
        assert all(d == draws[0] for d in draws)  # every grid point sees the sample's draws
        assert all(abs(draws[0][f"plant.p{j}_error_pct"]) <= 10 for j in (1, 2, 3))
    assert [r["run_id"] for r in parse(SMALL).runs()] == [r["run_id"] for r in runs]  # from the seed alone
    other = dict(SMALL, random={**SMALL["random"], "seed": 6})
    assert {r["run_id"] for r in parse(other).runs()}.isdisjoint(r["run_id"] for r in runs)


def test_plant_draws_are_always_an_arm():
    """+-20 % on each of p1, p2, p3 can give p3^2 >= p1 p2 (about 2 % of the draws): those are
    drawn again, since no arm has them."""
    from haac.plant.arm2 import is_arm
    s = parse({"random": {"runs": 2000, "seed": 3, "plant.p_error_pct": 20}})
    worst = 0.0
    for i in range(s.random_runs):
        d = s.draws(i)
        p = [x * (1 + d[f"plant.p{j + 1}_error_pct"] / 100) for j, x in enumerate((11.6052, 3.9570, 5.1441))]
        assert is_arm(p)
        worst = max(worst, p[2] ** 2 / (p[0] * p[1]))
    assert worst > 0.95  # the draws do reach the edge


def test_several_grid_tables_are_concatenated():
    s = parse({"grid": [{"controller": ["haac"], "disturbance": [1, 2]}, {"controller": ["smac"]}]})
    assert s.n_runs == 3
    assert [r["inputs"].get("disturbance") for r in s.runs()] == [1, 2, None]


@pytest.mark.parametrize("doc, match", [
    ({"grid": {"controler": ["haac"]}}, r"\[grid\] controler: unknown option"),
    ({"grid": {"param.kff": [1.0]}}, r"\[grid\] param.kff: unknown parameter 'kff'"),
    ({"grid": {"param.kf[9]": [1.0]}}, r"\[grid\] param.kf\[9\]: index 9 is outside 0..1"),
    ({"grid": {}}, r"\[grid\]: empty grid"),
    ({"grid": {"disturbance": []}}, r"\[grid\] disturbance: empty list"),
    ({"grid": {"disturbance": 1}}, r"\[grid\] disturbance: expected a list of values"),
    ({"grid": {"disturbance": ["1"]}}, r"\[grid\] disturbance: expected an integer, got '1'"),
    ({"grid": {"disturbance": [7]}}, r"\[grid\] disturbance: 7 is not one of 0, 1, 2, 3"),
    ({"base": {"rate_hz": "fast"}}, r"\[base\] rate_hz: expected a number, got 'fast'"),
    ({"base": {"rate_hz": 100}}, r"\[base\] rate_hz: 100 is outside 800..10000"),
    ({"base": {"delay": 1}}, r"\[base\] delay: expected true or false"),
    ({"base": {"controller": "lqr"}}, r"\[base\] controller: 'lqr' is not one of haac, pdac, smac"),
    ({"grid": {"seed": [1, 1]}}, r"\[grid\] seed: a value is listed twice"),
    ({"grids": {}}, r"\[grids\]: unknown table"),
    ({"random": {"seed": 1, "delay": {"choice": [True]}}}, r"\[random\] runs: expected the number of samples"),
    ({"random": {"runs": 3}}, r"\[random\]: no distribution"),
    ({"random": {"runs": 3, "delay": {"normal": [0, 1]}}}, r"\[random\] delay: expected \{uniform"),
    ({"random": {"runs": 3, "delay": {"uniform": [0, 1]}}}, r"\[random\] delay: uniform needs a numeric option"),
    ({"random": {"runs": 3, "plant.p_error_pct": 95}}, r"\[random\] plant.p_error_pct: 95: expected a half-width"),
    ({"random": {"runs": 3, "sensor.q_noise_rad": {"uniform": [0.1, 0.0]}}}, r"lo > hi"),
    ({"grid": {"delay": [True]}, "random": {"runs": 3, "delay": {"choice": [True]}}},
     r"\[random\] delay: also in \[grid\]"),
    ({"base": {"seed": 3}, "random": {"runs": 3, "delay": {"choice": [True]}}},
     r"\[base\] seed: with \[random\] each sample draws its own seed"),
    ({"base": {"plant.p3_error_pct": 30.0}, "grid": {"plant.p1_error_pct": [0.0, -30.0]}},
     r"plant.p1/p2/p3_error_pct = -30, 0, 30: p3\^2 >= p1 p2, no arm"),
])
def test_bad_specs_are_one_line_errors_naming_the_key(doc, match):
    with pytest.raises(UsageError, match=match) as e:
        parse(doc, "s.toml")
    assert "\n" not in str(e.value) and str(e.value).startswith("s.toml: ")


def test_bad_spec_files_through_the_cli(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[grid]\ncontroller = [\"haac\"\n")
    rc, out, err = cli("sweep", bad, "--out", tmp_path / "o")
    assert rc == 2 and err.count("\n") == 1 and "not valid TOML" in err
    big = tmp_path / "big.toml"
    vals = ", ".join(str(100.0 + i) for i in range(101))
    big.write_text(f"[grid]\nparam.kf = [{vals}]\n\"param.kf[1]\" = [{vals}]\nparam.kappa1 = [{vals}]\n")
    rc, out, err = cli("sweep", big, "--out", tmp_path / "o")
    assert rc == 2 and err.strip().endswith("1,030,301 runs: more than 10^6 need --yes"), err
    rc, out, err = cli("sweep", tmp_path / "missing.toml", "--out", tmp_path / "o")
    assert rc == 2 and "missing.toml" in err and err.count("\n") == 1
    rc, out, err = cli("sweep", REPO / "sweeps" / "robustness.toml", "--out", tmp_path / "o", "--workers", "0")
    assert rc == 2 and "--workers: 0 is outside" in err


def test_the_shipped_spec_loads():
    s = load(REPO / "sweeps" / "robustness.toml")
    assert s.random_runs >= 100 and s.grid_points == 9
    assert {r["inputs"]["controller"] for r in s.runs()} == {"haac", "pdac", "smac"}


# -- running ----------------------------------------------------------------------
def test_a_row_is_the_haac_sim_run_of_the_same_inputs(tmp_path, cli):
    spec = parse(SMALL, "small")
    sweep.sweep(spec, tmp_path / "sw", workers=2, progress=False, log=lambda s: None)
    table = pq.read_table(tmp_path / "sw" / "runs.parquet").to_pylist()
    assert len(table) == 8 and all(r["error"] is None for r in table)
    row = next(r for r in table if r["controller"] == "pdac" and r["delay"])
    args = ["sim", "--controller", row["controller"], "--duration", "1", "--param", f"kf={row['param.kf']!r}",
            f"--plant-error={row['plant.p1_error_pct']!r},{row['plant.p2_error_pct']!r},{row['plant.p3_error_pct']!r}",
            "--q-noise", repr(row["sensor.q_noise_rad"]), "--seed", str(row["seed"]), "--delay",
            "--out", tmp_path / "sim", "--no-plots", "--quiet"]
    rc, out, err = cli(*args)
    assert rc == 0, err
    m = json.loads((tmp_path / "sim" / "metrics.json").read_text())
    for col in metric_columns():
        name, _, j = col.rpartition("_")
        want = m[col] if col in m else m[name][int(j) - 1]
        assert row[col] == want, (col, row[col], want)
    s = (tmp_path / "sw" / "summary.md").read_text()
    assert "| controller | param.kf | runs | failed |" in s
    assert (tmp_path / "sw" / "heatmaps.png").stat().st_size > 1000


def test_rerun_skips_finished_runs_and_extends_a_grid(tmp_path):
    small = {"base": {"duration_s": 0.5}, "grid": {"disturbance": [0, 1, 2]}}
    log = []
    s1 = sweep.sweep(parse(small, "a"), tmp_path / "sw", workers=1, progress=False, log=log.append)
    first = rows(tmp_path / "sw" / "runs.parquet")
    s2 = sweep.sweep(parse(small, "a"), tmp_path / "sw", workers=1, progress=False, log=log.append)
    assert s1["runs_this_call"] == 3 and s2["runs_this_call"] == 0 and "3 of 3 runs already" in log[-1]
    bigger = {"base": {"duration_s": 0.5}, "grid": {"disturbance": [0, 1, 2, 3]}}
    s3 = sweep.sweep(parse(bigger, "b"), tmp_path / "sw", workers=1, progress=False, log=log.append)
    assert s3["runs_this_call"] == 1
    after = rows(tmp_path / "sw" / "runs.parquet")
    assert len(after) == 4 and all(after[k] == v for k, v in first.items())
    with pytest.raises(UsageError, match="holds 4 runs that c does not make"):
        sweep.sweep(parse({"base": {"duration_s": 0.25}, "grid": {"disturbance": [3]}}, "c"), tmp_path / "sw",
                    workers=1, progress=False, log=log.append)


def test_failed_runs_are_rows_with_their_error(tmp_path):
    doc = {"base": {"duration_s": 0.5, "delay": True},
           "grid": [{"param.kf": [200.0], "param.kf[1]": [200.0]}, {"param.kf": [1000.0], "param.kf[1]": [1000.0]}]}
    sweep.sweep(parse(doc, "f"), tmp_path / "sw", workers=1, progress=False, log=lambda s: None)
    t = pq.read_table(tmp_path / "sw" / "runs.parquet").to_pylist()
    bad = [r for r in t if r["error"]]
    assert len(t) == 2 and len(bad) == 1 and bad[0]["param.kf"] == 1000.0
    assert "the drive reported fault 3" in bad[0]["error"] and math.isnan(bad[0]["rms_error_rad_1"])


def test_a_worker_with_other_sources_is_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(sweepmod, "fingerprint", lambda: "0" * 16)
    with pytest.raises(HaacError, match="its SIL library or haac sources differ"):
        sweep.sweep(parse({"base": {"duration_s": 0.1}}, "x"), tmp_path / "sw", workers=1, progress=False,
                    log=lambda s: None)
    assert pq.read_table(tmp_path / "sw" / "runs.parquet").num_rows == 0  # a valid, empty table


def test_a_table_of_another_build_is_not_resumed(tmp_path):
    spec = parse({"base": {"duration_s": 0.1}}, "x")
    sweep.sweep(spec, tmp_path, workers=1, progress=False, log=lambda s: None)
    t = pq.read_table(tmp_path / "runs.parquet")
    pq.write_table(t.replace_schema_metadata({"haac_fingerprint": "f" * 16}), tmp_path / "runs.parquet")
    with pytest.raises(UsageError, match="made by another build .*fingerprint f{16}, now "):
        sweep.sweep(spec, tmp_path, workers=1, progress=False, log=lambda s: None)


def test_ctrl_c_leaves_a_valid_table_and_the_rerun_completes_it(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text("[base]\nduration_s = 1.0\n[grid]\nseed = [" + ", ".join(map(str, range(600))) + "]\n"
                    "[base.sensor]\nq_noise_rad = 1e-5\n")
    table = tmp_path / "sw" / "runs.parquet"
    cmd = [sys.executable, "-m", "haac", "sweep", str(spec), "--out", str(tmp_path / "sw"), "--workers", "2"]
    # SIGINT at its default in the child: a suite started in the background (a shell's `&`) ignores it,
    # and Python then never raises KeyboardInterrupt
    p = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 300
    while not table.exists() and time.monotonic() < deadline and p.poll() is None:
        time.sleep(0.05)
    os.kill(p.pid, signal.SIGINT)  # the sweep this test started
    out, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "interrupted" in err
    m = re.search(r"sweep: interrupted; (\d+) runs in", out)
    part = rows(table)
    assert m and int(m.group(1)) == len(part) and 0 < len(part) < 600  # every run it had is on disk
    subprocess.run(cmd, cwd=REPO, check=True, capture_output=True)
    full = rows(table)
    assert len(full) == 600
    assert all(full[k] == v for k, v in part.items())


# -- Dask --------------------------------------------------------------------------
DASK_SPEC = {"base": {"duration_s": 1.0},
             "grid": {"controller": ["haac", "smac"], "disturbance": [1, 3]},
             "random": {"runs": 6, "seed": 2, "plant.p_error_pct": 10, "delay": {"choice": [False, True]}}}


@pytest.fixture(scope="module")
def pool_table(tmp_path_factory):
    d = tmp_path_factory.mktemp("pool")
    sweep.sweep(parse(DASK_SPEC, "d"), d, workers=2, progress=False, log=lambda s: None)
    return rows(d / "runs.parquet")


def test_local_cluster_gives_the_pool_table(tmp_path, pool_table):
    pytest.importorskip("distributed")
    sweep.sweep(parse(DASK_SPEC, "d"), tmp_path, workers=2, scheduler="local", progress=False, log=lambda s: None)
    same(rows(tmp_path / "runs.parquet"), pool_table)


def test_a_worker_killed_mid_sweep_loses_no_row_and_its_runs_are_redone(tmp_path, pool_table):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40) as cluster, distributed.Client(cluster) as client:
        pids = list(client.run(os.getpid).values())
        seen = {}
        on_disk = {}

        def on_row(row):
            seen[row["run_id"]] = {k: v for k, v in row.items() if k != "wall_time_s"}
            if len(seen) == 3:
                on_disk.update(rows(tmp_path / "runs.parquet"))
                os.kill(pids[0], signal.SIGKILL)  # a worker process of the cluster this test started

        sweep.sweep(parse(DASK_SPEC, "d"), tmp_path, scheduler=cluster.scheduler_address, progress=False,
                    log=lambda s: None, checkpoint_s=0.0, on_row=on_row)
    final = rows(tmp_path / "runs.parquet")
    assert 1 <= len(on_disk) <= 3 < len(pool_table)
    for k, v in list(on_disk.items()) + list(seen.items()):
        assert final[k] == v  # no finished row lost or changed
    same(final, pool_table)  # and every run is there: those of the dead worker were redone


DASK_SPEC_TOML = """[base]
duration_s = 1.0
[grid]
controller = ["haac", "smac"]
disturbance = [1, 3]
[random]
runs = 6
seed = 2
"plant.p_error_pct" = 10
delay = {choice = [false, true]}
"""


def test_dask_scheduler_and_workers_started_as_documented(tmp_path, cli, pool_table):
    """Beyond one machine: a `dask scheduler` and a `dask worker --nworkers 2 --nthreads 1`
    process (the commands of docs/sweeps.md, here on loopback, started elsewhere than the
    checkout) and `haac sweep --scheduler tcp://...` give the pool's table, computed there."""
    distributed = pytest.importorskip("distributed")
    dask = Path(sys.executable).with_name("dask")
    info = tmp_path / "scheduler.json"
    spec = tmp_path / "d.toml"
    spec.write_text(DASK_SPEC_TOML)
    env = {k: v for k, v in os.environ.items() if not k.startswith("DASK_")}
    procs = []

    def start(*args):
        with open(tmp_path / f"{args[0]}.log", "w") as log:
            procs.append(subprocess.Popen([str(dask), *args], cwd=tmp_path, env=env, start_new_session=True,
                                          stdout=subprocess.DEVNULL, stderr=log))

    try:
        start("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file", str(info))
        deadline = time.monotonic() + 120
        address = None
        while address is None and time.monotonic() < deadline and procs[0].poll() is None:
            time.sleep(0.1)
            try:
                address = json.loads(info.read_text())["address"]
            except (OSError, ValueError, KeyError):
                pass  # not written yet, or not whole yet
        assert address, (tmp_path / "scheduler.log").read_text()
        start("worker", address, "--nworkers", "2", "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard")
        with distributed.Client(address, timeout=30, set_as_default=False) as client:
            client.wait_for_workers(2, timeout=120)
            rc, out, err = cli("sweep", spec, "--out", tmp_path / "sw", "--scheduler", address, "--quiet")
            assert rc == 0, err

            def finished(dask_scheduler):  # tasks of sweeps (keys haac-...) done on that cluster
                return sum(tp.state_counts["memory"] for name, tp in dask_scheduler.task_prefixes.items()
                           if name.startswith("haac"))

            done = client.run_on_scheduler(finished)
        assert done >= len(pool_table)
        same(rows(tmp_path / "sw" / "runs.parquet"), pool_table)
    finally:
        for p in reversed(procs):
            _end_group(p)


def _end_group(p, grace_s=30.0):
    """End the process group p leads (a process this test started, and its children)."""
    try:
        os.killpg(p.pid, signal.SIGTERM)
        deadline = time.monotonic() + grace_s
        while time.monotonic() < deadline:
            p.poll()
            os.killpg(p.pid, 0)  # ProcessLookupError once no process of the group is left
            time.sleep(0.1)
        os.killpg(p.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    p.wait()
