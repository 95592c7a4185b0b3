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
    """The drive refuses the configuration (a q-ddot filter above Nyquist, which only the drive's
    cross-check sees): exit 1, the existing output directory keeps exactly its old content,
    no temporary left."""
    out = tmp_path / "o"
    out.mkdir()
    (out / "keep.txt").write_text("old")
    code, _, err = cli("sim", "--out", out, "--duration", "0.5", "--param", "qddot_filter_hz=1000", "--quiet")
    assert code == 1
    assert "refused" in err and len(err.strip().splitlines()) == 1
    assert sorted(os.listdir(out)) == ["keep.txt"]
    assert (out / "keep.txt").read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["o"]


@pytest.mark.parametrize("model, joints", [("rig1", 1), ("arm2", 2)])
def test_sim_summary_has_one_value_per_joint(cli, tmp_path, model, joints):
    """The summary line of a one-joint model as of the arm: one rms error and peak torque each."""
    code, stdout, err = cli("sim", "--out", tmp_path / "run", "--duration", "0.1", "--no-plots",
                            "--model", model)
    assert code == 0, err
    rms = stdout.split("rms error ")[1].split(" rad;")[0].split(", ")
    peak = stdout.split("peak torque ")[1].split(" N m;")[0].split(", ")
    assert (len(rms), len(peak)) == (joints, joints), stdout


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


def test_version_is_the_package_version(cli):
    from importlib.metadata import version
    code, out, _ = cli("--version")
    assert code == 0 and out.strip() == f"haac {version('haac')}"


def test_top_level_help_imports_no_command_and_no_heavy_module():
    """`haac --help` lists every command without importing one (docs/performance.md: its time is
    measured by mk/bench_startup.py, not here)."""
    import subprocess
    import sys
    probe = ("import sys, contextlib, io\nfrom haac.cli import main\n"
             "with contextlib.redirect_stdout(io.StringIO()) as out:\n"
             "    try:\n        main(['--help'])\n    except SystemExit:\n        pass\n"
             "print(sorted(m for m in sys.modules if m.split('.')[0] in ('numpy', 'matplotlib', 'can', 'cantools', "
             "'scipy') or m.startswith('haac.commands.')))\n"
             "from haac.commands import COMMANDS\nprint(all(f'    {n}' in out.getvalue() for n in COMMANDS))\n")
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split("\n")[:2] == ["[]", "True"], r.stdout


def test_every_command_module_imports_and_defines_its_arguments():
    import argparse
    from haac.cli import build_parser
    from haac.commands import COMMANDS
    for name in COMMANDS:
        parser = build_parser([name])
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        assert callable(sub.choices[name].get_default("_run")), name
        assert all(sub.choices[other].get_default("_run") is None for other in COMMANDS if other != name)


def test_a_command_that_fails_to_import_fails_loudly(monkeypatch, capsys):
    """A broken command is an error naming it, not a command missing from the help."""
    import sys
    from haac.cli import main
    monkeypatch.setitem(sys.modules, "haac.commands.bench", None)  # its import now raises ImportError
    assert main(["bench", "sim"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("haac bench: error: cannot load the command: ModuleNotFoundError") and err.count("\n") == 1
    with pytest.raises(SystemExit):
        main(["--help"])
    assert "    bench " in capsys.readouterr().out
    from haac.cli import CommandImportError
    with pytest.raises(CommandImportError) as e:
        main(["--debug", "bench", "sim"])
    assert isinstance(e.value.__cause__, ModuleNotFoundError)


@pytest.mark.parametrize("bad", [
    ["sim", "--rate", "0"], ["sim", "--rate", "1e9"], ["sim", "--rate", "nan"],
    ["vib", "--fs", "0"], ["vib", "--fs", "1e12"],
])
def test_bench_bad_rates_exit_2_one_line(cli, bad):
    code, _, err = cli("bench", *bad, "--repeat", "1") if bad[0] == "sim" else cli("bench", *bad, "--hours", "0.01")
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1, err
    assert "internal error" not in err
