"""The host package as users install it: the wheel built from this checkout,
installed into a fresh virtual environment in a temporary directory, run from
outside the tree (no source tree, no build/ to fall back on).

The fresh environment gets its third-party packages from this checkout's
.venv through a .pth file: a directory of links to the distributions that the
wheel's requirements pull in (without extras), nothing else. So a command that
imports a package the wheel does not declare fails here as it would for a user;
no network, and pip still checks the wheel's pinned requirements against them.
"""

import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

from haac.vib import synth

REPO = Path(__file__).resolve().parents[2]


def run(cmd, **kw):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    assert r.returncode == 0, f"{cmd}: exit {r.returncode}\n{r.stdout}\n{r.stderr}"
    return r.stdout


def declared_closure(requirements):
    """The installed distributions that `requirements` (Requires-Dist lines) pull in, transitively,
    without extras: what `pip install haac` installs."""
    from importlib import metadata

    from packaging.requirements import Requirement

    todo, found = list(requirements), {}
    while todo:
        req = Requirement(todo.pop())
        if req.marker is not None and not req.marker.evaluate({"extra": ""}):
            continue
        key = req.name.lower().replace("_", "-")
        if key in found:
            continue
        found[key] = dist = metadata.distribution(req.name)
        todo += dist.requires or []
    return found


def link_distributions(dists, deps):
    """Links in `deps` to the top-level files and directories of `dists` (their .dist-info too)."""
    site = Path(sysconfig.get_paths()["purelib"]).resolve()
    for dist in dists.values():
        for f in dist.files or []:
            path = Path(dist.locate_file(f)).resolve()
            if not path.is_relative_to(site):
                continue  # scripts in bin/
            top = path.relative_to(site).parts[0]
            if top.endswith(".pth") or top == "__pycache__":
                continue
            if not (deps / top).exists():
                (deps / top).symlink_to(site / top)


@pytest.fixture(scope="module")
def venv(tmp_path_factory):
    """A fresh venv with the wheel installed and only what the wheel declares:
    (its bin directory, a clean environment, a work dir)."""
    from importlib import metadata

    tmp = tmp_path_factory.mktemp("install")
    wheels = tmp / "wheels"
    run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "--no-index",
         REPO / "host", "-w", wheels])
    (wheel,) = wheels.glob("haac-*.whl")
    with zipfile.ZipFile(wheel) as z:
        (meta,) = [n for n in z.namelist() if n.endswith(".dist-info/METADATA")]
        requires = metadata.PathDistribution(zipfile.Path(z, meta.rsplit("/", 1)[0] + "/")).requires or []
    deps = tmp / "deps"
    deps.mkdir()
    link_distributions(declared_closure(requires), deps)
    env_dir = tmp / "venv"
    run([sys.executable, "-m", "venv", "--without-pip", env_dir])
    target_site = Path(run([env_dir / "bin" / "python", "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).strip())
    (target_site / "haac-test-deps.pth").write_text(f"{deps}\n")
    run([sys.executable, "-m", "pip", "--python", env_dir / "bin" / "python", "install", "-q", "--no-index",
         "--no-cache-dir", wheel])
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "HAAC_", "VIRTUAL_ENV"))}
    env.update(MPLBACKEND="Agg", MPLCONFIGDIR=str(tmp / "mpl"))
    work = tmp / "work"
    work.mkdir()
    return env_dir / "bin", env, work


def test_the_installed_package_is_the_wheel_with_its_data(venv):
    bin_dir, env, work = venv
    out = run([bin_dir / "python", "-c", "import importlib.metadata as m, haac, haac.drive.native as n, "
               "haac.proto as p, haac.sim.robustness as r; print(m.version('haac')); print(haac.__file__); "
               "print(n.locate(n.SIL_LIB)); print(n.locate(n.DRIVE_BIN)); print(len(p.load_db().messages)); "
               "print(r.SPEC); import haac.sweep as s; print(s.load(r.SPEC).random_runs); "
               "import canopen, haac.hil.canopen_master as cm; print(cm.EDS_PATH); "
               "print(hex(canopen.import_od(str(cm.EDS_PATH)).device_information.product_number))"],
              cwd=work, env=env).splitlines()
    version, init, lib, drive, n_messages, spec, spec_runs, eds, product = out
    prefix = str(bin_dir.parent)
    assert init.startswith(prefix) and lib.startswith(prefix) and drive.startswith(prefix), out
    assert int(n_messages) >= 18
    assert spec.startswith(prefix) and int(spec_runs) > 0, out
    assert eds.startswith(prefix) and not Path(eds).is_symlink() and product == "0x48414143", out  # 'HAAC'
    assert run([bin_dir / "haac", "--version"], cwd=work, env=env).strip() == f"haac {version}"


def test_sim_and_vib_report_run_outside_the_tree(venv):
    bin_dir, env, work = venv
    run([bin_dir / "haac", "sim", "--duration", "1", "--param", "kf[1]=150", "--quiet", "--out", work / "sim"],
        cwd=work, env=env)
    assert len((work / "sim" / "run.csv").read_text().splitlines()) == 801
    assert (work / "sim" / "tracking.png").stat().st_size > 0
    rec = synth.sweep([600, 900], 9.0, amp_g=0.02, noise_g=1e-4)
    synth.write_csv(work / "haac.csv", rec)
    run([bin_dir / "haac", "vib", "report", "haac.csv", "--out", "vib"], cwd=work, env=env)
    assert "| 600 " in (work / "vib" / "table.md").read_text()


def test_a_missing_library_is_one_line_naming_the_variable(venv):
    bin_dir, env, work = venv
    r = subprocess.run([bin_dir / "haac", "sim", "--duration", "0.1", "--quiet", "--out", work / "x"], cwd=work,
                       env={**env, "HAAC_SIL_LIB": str(work / "nosuch.so")}, capture_output=True, text=True)
    assert r.returncode == 1
    assert r.stderr.strip() == f"haac sim: error: HAAC_SIL_LIB={work / 'nosuch.so'}: no such file (the in-process " \
                               "drive library it should name)"


def test_every_command_loads_from_the_wheel(venv):
    from haac.commands import COMMANDS

    bin_dir, env, work = venv
    for name in COMMANDS:
        assert "usage: haac " in run([bin_dir / "haac", name, "--help"], cwd=work, env=env), name


def test_an_optional_package_not_installed_is_named_in_one_line(venv, tmp_path):
    from haac.vib import writers

    bin_dir, env, work = venv
    writers.write_mf4(tmp_path / "rec.mf4", synth.sweep([600], 3.0, amp_g=0.02, noise_g=1e-4).blocks())
    r = subprocess.run([bin_dir / "haac", "vib", "report", tmp_path / "rec.mf4", "--out", work / "mdf"], cwd=work,
                       env=env, capture_output=True, text=True)
    assert (r.returncode, r.stderr) == (1, "haac vib: error: needs the optional package 'asammdf': "
                                           "pip install 'haac[mdf]'\n"), r
