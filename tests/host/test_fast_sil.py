"""The compiled loop (haac.run.fast) gives the Python loop's run to the bit."""

import os

import numpy as np
import pytest

from haac.errors import HaacError, UsageError
from haac.link.faults import FaultLink
from haac.run import runner
from haac.link import SilLink
from haac.run.scenario import Scenario

pytest.importorskip("numba")


def both(sc, **kw):
    out = {}
    for loop in ("python", "compiled"):
        link = SilLink(sc)
        data, info = runner.run(sc, link, progress=False, loop=loop, **kw)
        assert info["loop"] == loop
        out[loop] = (data, info, link.drive.stats(), list(link.queue), link.tick_pending)
    return out


def assert_same(out):
    (a, ia, sa, qa, ta), (b, ib, sb, qb, tb) = out["python"], out["compiled"]
    assert a.shape == b.shape
    assert np.array_equal(a, b), f"largest difference {np.max(np.abs(a - b)):.3g}"
    assert a.tobytes() == b.tobytes()  # to the bit, signed zeros included
    assert (ia["late_torques"], ia["foreign_frames"]) == (ib["late_torques"], ib["foreign_frames"])
    assert sa == sb  # the drive saw the same traffic (counters of every frame and check)
    assert (qa, ta) == (qb, tb)  # and the link is left in the same state


@pytest.mark.parametrize("numeric", ["float", "fixed"])
@pytest.mark.parametrize("controller", ["haac", "pdac", "smac"])
@pytest.mark.parametrize("dist", [1, 2, 3])
def test_bit_identical(controller, numeric, dist):
    assert_same(both(Scenario(controller=controller, numeric=numeric, disturbance=dist, duration_s=2.0)))


@pytest.mark.parametrize("kw", [
    {"delay": True},
    {"q_noise_rad": 2e-4, "qdot_noise_rad_s": 5e-3, "seed": 7, "delay": True},
    {"plant_error_pct": (20.0, -15.0, 10.0), "adapt": "gamma", "disturbance": 3},
    {"preset": "production", "model": "arm2-printed", "substeps": 2, "disturbance": 0},
    {"rate_hz": 2000.0, "params": [("kf", 1, 150.0)], "controller": "pdac"},
], ids=["delay", "noise", "plant-error", "printed-production", "rate-param"])
def test_bit_identical_options(kw):
    # 1.5 s at 800 Hz spans two blocks of haac.run.base.CHUNK steps (the noise is drawn per block)
    assert_same(both(Scenario(duration_s=1.5 if kw.get("rate_hz", 800) == 800 else 2.5, **kw)))


def test_telemetry_decimation_and_reuse_of_the_link():
    out = both(Scenario(duration_s=0.5), telem_decimation=8)
    assert_same(out)


def test_noise_changes_the_run_and_the_seed_reproduces_it():
    sc = Scenario(duration_s=0.5, q_noise_rad=1e-4, seed=3)
    a, _ = runner.run(sc, SilLink(sc), progress=False)
    b, _ = runner.run(sc, SilLink(sc), progress=False)
    c, _ = runner.run(Scenario(duration_s=0.5), SilLink(Scenario(duration_s=0.5)), progress=False)
    d, _ = runner.run(Scenario(duration_s=0.5, q_noise_rad=1e-4, seed=4), SilLink(sc), progress=False)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c) and not np.array_equal(a, d)


@pytest.mark.parametrize("kw, match", [
    ({"params": [("kf", 0, 1000.0), ("kf", 1, 1000.0)], "delay": True}, "step 7: the drive reported fault 3"),
    ({"qdot_noise_rad_s": 1000.0, "seed": 1}, "sensor value out of range"),
], ids=["drive-fault", "sensor-range"])
def test_a_run_that_fails_fails_the_same_way(kw, match):
    """HAAC with a tenfold gain and a delayed measurement trips the drive's plausibility
    check; noise beyond the Qdot range cannot be encoded: both loops stop with the same error."""
    sc = Scenario(duration_s=1.0, **kw)
    errs = []
    for loop in ("python", "compiled"):
        with pytest.raises((HaacError, ValueError), match=match) as e:
            runner.run(sc, SilLink(sc), progress=False, loop=loop)
        errs.append((type(e.value), str(e.value)))
    assert errs[0] == errs[1]


def test_where_the_compiled_loop_does_not_apply():
    sc = Scenario(duration_s=0.1)
    with pytest.raises(UsageError, match="only for a lockstep run over SilLink"):
        runner.run(sc, FaultLink(SilLink(sc)), progress=False, loop="compiled")
    with pytest.raises(UsageError, match="only for a lockstep run"):
        runner.run(sc, SilLink(sc), progress=False, loop="compiled", on_step=lambda k: None)
    _, info = runner.run(sc, SilLink(sc), progress=False, on_step=lambda k: None)
    assert info["loop"] == "python"
    _, info = runner.run(sc, FaultLink(SilLink(sc)), progress=False)
    assert info["loop"] == "python"
    _, info = runner.run(sc, SilLink(sc), progress=False)
    assert info["loop"] == "compiled"
    with pytest.raises(UsageError, match="loop"):
        runner.run(sc, SilLink(sc), progress=False, loop="jit")


def test_without_numba_the_python_loop_runs(tmp_path):
    """The fallback: where numba cannot be imported, auto runs the Python loop and compiled is
    a clear error."""
    import subprocess
    import sys
    code = ("import sys; sys.modules['numba'] = None\n"
            "from haac.run import runner\nfrom haac.link import SilLink\nfrom haac.run.scenario import Scenario\n"
            "from haac.errors import UsageError\n"
            "sc = Scenario(duration_s=0.05)\n"
            "data, info = runner.run(sc, SilLink(sc), progress=False)\n"
            "print(info['loop'], len(data))\n"
            "try:\n    runner.run(sc, SilLink(sc), progress=False, loop='compiled')\n"
            "except UsageError as e:\n    print(e)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.splitlines() == ["python 40", "loop compiled: numba is not installed or has no writable "
                                     "cache directory (NUMBA_CACHE_DIR)"]
    # no place for numba's cache (the read-only tree of the HIL guest): the Python loop, numba not imported
    ro = tmp_path / "ro"
    ro.mkdir()
    mounted = False
    if os.geteuid() == 0:  # root writes anywhere but on a read-only file system
        mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=4k", "tmpfs", str(ro)],
                                 capture_output=True).returncode == 0
        if not mounted:
            pytest.skip("cannot mount a read-only tmpfs here")
    else:
        ro.chmod(0o555)
    code = ("import sys\nfrom haac.run import runner\nfrom haac.link import SilLink\n"
            "from haac.run.scenario import Scenario\n"
            "sc = Scenario(duration_s=0.05)\ndata, info = runner.run(sc, SilLink(sc), progress=False)\n"
            "print(info['loop'], 'numba' in sys.modules)\n")
    try:
        env = dict(os.environ, NUMBA_CACHE_DIR=str(ro / "cache"))
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    finally:
        if mounted:
            subprocess.run(["umount", str(ro)], capture_output=True)
        else:
            ro.chmod(0o755)
    assert r.stdout.split() == ["python", "False"]
