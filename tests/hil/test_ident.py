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


def _seed_read(iface, node, timeout_s=20.0):
    """PHat0, PMin, PMax of the drive over vcan, asked until it answers (a process boots slowly in the guest)."""
    import can

    from haac.drive import Drive
    from haac.drive.device import DriveError

    end = time.monotonic() + timeout_s
    with can.Bus(interface="socketcan", channel=iface) as bus:
        d = Drive(bus, node=node, timeout_s=2.0)
        while True:
            try:
                return {name: [d.get(name, i) for i in range(3)] for name in ("PHat0", "PMin", "PMax")}
            except DriveError:
                if time.monotonic() > end:
                    raise


def test_apply_over_can_is_stored_and_there_after_a_restart(iface, tmp_path):
    """`haac ident apply` against the Linux drive with a store file: PHat0 and the box written by
    ParamSet and stored; the drive process stopped and started again on the same file has them."""
    from haac.hil.firmware import FirmwareProcess

    p_hat, half = [11.71, 3.912, 5.2013], [0.0017, 0.30, 0.001]
    ident = tmp_path / "ident.json"
    ident.write_text(json.dumps({"model": "arm2", "p_hat": p_hat, "ci95_halfwidth": half}))
    store = tmp_path / "drive.store"

    def start():
        return FirmwareProcess(iface, sync="tick", protocol="dbc", node_id=2, store=store,
                               log_path=tmp_path / "fw.log", extra=("--watchdog-ms", "5000"))

    fw = start()
    try:
        assert _seed_read(iface, 2)["PHat0"] == [0.0, 0.0, 0.0]
        assert main(["ident", "apply", str(ident), "--node", "2", "--can", iface]) == 0
    finally:
        fw.stop()
    fw = start()
    try:
        back = _seed_read(iface, 2)
    finally:
        fw.stop()
    w = np.maximum(0.2 * np.abs(p_hat), 3 * np.array(half))
    np.testing.assert_allclose(back["PHat0"], p_hat, rtol=1e-6)
    np.testing.assert_allclose(back["PMin"], np.array(p_hat) - w, rtol=1e-6)
    np.testing.assert_allclose(back["PMax"], np.array(p_hat) + w, rtol=1e-6)
