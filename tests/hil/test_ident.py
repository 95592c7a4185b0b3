"""haac ident dynamics and haac ident frf over vcan (--link can): the Linux drive process runs the
excitation, the host records and estimates, with the issue's checks as in SIL
(tests/host/test_ident.py, tests/host/test_ident_frf.py) but the shortest excitations that keep a
safe margin there (docs/identification.md, "Over vcan": the length table; the TCG guest runs about
60 ms per lockstep step). The dynamics' excitation is planned once in SIL (the optimisation takes
minutes under TCG): tests/hil/data/ident-excitation-1s.json is the excitation.json of
`haac ident dynamics --fundamental-hz 1 --periods 1 --cutoff-hz 10 --trim-s 0.25 --out DIR`."""

import json
import math
import time
from pathlib import Path

import numpy as np
import pytest

from haac.cli import main
from haac.plant.arm2 import P_TRUE
from haac.plant.rig import RigParams

EXCITATION = Path(__file__).with_name("data") / "ident-excitation-1s.json"
# the robustness sweep's sensor noise at the top of its ranges (sweeps/robustness.toml)
Q_NOISE, QDOT_NOISE = "1e-4", "2e-2"
FRF_LENGTH = ["--period-s", "0.5", "--periods", "1"]  # 0.5 s lines of 2 Hz, one averaged after one of transient


def _run(argv):
    t0 = time.perf_counter()
    rc = main(argv)
    return rc, time.perf_counter() - t0


def test_dynamics_over_can_recovers_the_paper_parameters_within_2_percent(iface, tmp_path):
    out = tmp_path / "dyn"
    rc, wall = _run(["ident", "dynamics", "--link", "can", "--can", iface, "--excitation", str(EXCITATION),
                     "--cutoff-hz", "10", "--trim-s", "0.25", "--q-noise", Q_NOISE, "--qdot-noise", QDOT_NOISE,
                     "--seed", "3", "--out", str(out), "--no-plots", "--quiet"])
    assert rc == 0
    res = json.loads((out / "ident.json").read_text())
    p = np.array(P_TRUE)
    err = (np.array(res["p_hat"]) - p) / p
    print(f"ident dynamics over {iface}: p_hat {res['p_hat']}, error {np.round(100 * err, 3)} %, "
          f"{res['run']['steps']} steps, lockstep {res['run']['wall_time_s']:.1f} s, command {wall:.1f} s")
    assert res["run"]["link"] == "can" and res["world"]["q_noise_rad"] == float(Q_NOISE)
    assert np.all(np.abs(err) < 0.02), err


def _frf(iface, out, *extra):
    rc, wall = _run(["ident", "frf", "--link", "can", "--can", iface, *FRF_LENGTH, "--out", str(out),
                     "--no-plots", "--quiet", *extra])
    assert rc == 0
    res = json.loads((out / "frf.json").read_text())
    print(f"ident frf over {iface} {' '.join(extra)}: mode {res['modes_hz'][0]:.3f} Hz (rig model "
          f"{res['rig']['mode_hz']:.3f}), {res['run']['steps']} steps, lockstep {res['run']['wall_time_s']:.1f} s, "
          f"command {wall:.1f} s")
    assert res["run"]["link"] == "can"
    return res


@pytest.fixture(scope="module")
def frf_nominal(iface, tmp_path_factory):
    return _frf(iface, tmp_path_factory.mktemp("frf") / "nominal")


def test_frf_over_can_finds_the_torsional_mode_within_2_percent(frf_nominal):
    p = RigParams()
    assert abs(frf_nominal["modes_hz"][0] / p.torsional_hz - 1) < 0.02


def test_frf_over_can_halved_stiffness_moves_the_mode_by_one_over_root_two(iface, tmp_path, frf_nominal):
    p = RigParams()
    res = _frf(iface, tmp_path / "half", "--rig-param", f"k_nm_per_rad={p.k_nm_per_rad / 2!r}")
    assert res["rig_params"]["k_nm_per_rad"] == p.k_nm_per_rad / 2
    assert abs(res["modes_hz"][0] / frf_nominal["modes_hz"][0] * math.sqrt(2) - 1) < 0.02
    assert abs(res["modes_hz"][0] / (p.torsional_hz / math.sqrt(2)) - 1) < 0.02
