"""The haac command line: help, one-line errors, exit codes, no partial output."""

import os

import pytest


@pytest.mark.parametrize("args", [["--help"], ["sim", "--help"], ["paper", "--help"]])
def test_help(cli, args):
    code, out, err = cli(*args)
    assert code == 0
    assert "usage:" in out


@pytest.mark.parametrize("bad", [
    ["--rate", "100"], ["--rate", "20000"], ["--duration", "abc"], ["--duration", "0"],
    ["--controller", "pid"], ["--disturbance", "9"], ["--substeps", "0"], ["--param", "nosuch=1"],
    ["--param", "kf=x"], ["--numeric", "double"],
])
def test_bad_arguments_exit_2_one_line(cli, tmp_path, bad):
    out = tmp_path / "o"
    code, _, err = cli("sim", "--out", out, *bad)
    assert code == 2
    assert len(err.strip().splitlines()) == 1, err
    assert "error" in err
    assert not out.exists()


def test_missing_out_is_a_usage_error(cli):
    code, _, err = cli("sim")
    assert code == 2 and "--out" in err


def test_unwritable_output_fails_before_the_run(cli, tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    code, _, err = cli("sim", "--out", f / "sub", "--duration", "0.1")
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    assert f.read_text() == "x"


def test_failed_run_leaves_nothing_partial(cli, tmp_path):
    """The drive refuses a parameter (kf must be >= 0): exit 1, the existing
    output directory keeps exactly its old content, no temporary left."""
    out = tmp_path / "o"
    out.mkdir()
    (out / "keep.txt").write_text("old")
    code, _, err = cli("sim", "--out", out, "--duration", "0.5", "--param", "kf=-5", "--quiet")
    assert code == 1
    assert "refused" in err and len(err.strip().splitlines()) == 1
    assert sorted(os.listdir(out)) == ["keep.txt"]
    assert (out / "keep.txt").read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["o"]


def test_sim_writes_outputs(cli, tmp_path):
    out = tmp_path / "run"
    code, stdout, err = cli("sim", "--out", out, "--duration", "1", "--quiet", "--controller", "smac")
    assert code == 0, err
    names = sorted(os.listdir(out))
    assert names == ["errors.png", "metrics.json", "params.png", "run.csv", "torques.png", "tracking.png"]
    import json
    m = json.loads((out / "metrics.json").read_text())
    for key in ("rms_error_rad", "settle_time_s", "peak_torque_nm", "torque_tv_per_s", "p_hat_final",
                "wall_time_s"):
        assert key in m
    lines = (out / "run.csv").read_text().splitlines()
    assert lines[0].startswith("t_s,q1_rad,q2_rad")
    assert len(lines) == 801
