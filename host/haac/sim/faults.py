"""Fault injection cases: each a FaultLink (haac.link.faults) setting with its expected
behaviour, and a lockstep run judged against it. tests/host/test_faults_sil.py runs them over
the in-process drive, tests/hil/test_faults.py over CAN (and writes the table of the note)."""

import time
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

from haac.errors import HaacError
from haac.link.faults import FaultLink
from haac.link.base import Link
from haac.run import runner
from haac.run.scenario import Scenario
from haac.run.base import columns, joints

# name: (FaultLink kwargs, expected behaviour, checker name)
SCENARIOS: dict[str, tuple[dict[str, Any], str, str]] = {
    "loss 1 %": (dict(loss=0.01), "tracks (RMS e within 1.5x + 1e-3 of the clean run), no fault", "degrades"),
    "loss 5 %": (dict(loss=0.05), "tracks (RMS e within 1.5x + 1e-3), no fault", "degrades"),
    "loss 10 %": (dict(loss=0.10), "tracks (RMS e within 1.5x + 1e-3), no fault", "degrades"),
    "burst 50 ms": (dict(burst=(150, 40)), "40 sets missing > 10-period watchdog: FAULT(CommTimeout), zero torque",
                    "fault:1"),
    "burst 10 ms": (dict(burst=(150, 8)), "8 sets missing < 10: no fault, tracking recovers", "degrades"),
    "duplicates 20 %": (dict(duplicate=0.2), "duplicates dropped: run identical to the clean run", "identical"),
    "reordered 20 %": (dict(reorder=0.2), "J2 before J1 inside a set: identical to the clean run", "identical"),
    "delayed 5 %": (dict(delay=0.05), "a late set is stale: counted as lost, tracking degrades gracefully",
                    "degrades"),
    "corrupted 2 %": (dict(corrupt=0.02), "dropped (range) or FAULT(SensorJump); torque bounded", "bounded"),
    "frozen sensor": (dict(freeze_from=150), "FAULT(SensorFrozen) after 20 identical moving sets", "fault:4"),
    "position jump 1 rad": (dict(jump_at=150), "FAULT(SensorJump) at once, zero torque", "fault:3"),
}


def run_scenario(name: str, make_link: Callable[[], Link], sc: Scenario,
                 clean: npt.NDArray[np.float64]) -> tuple[bool, str, dict[str, Any]]:
    """Run one scenario; returns (passed, observed text, details).

    Parameters
    ----------
    name : str
        A key of SCENARIOS.
    make_link : callable
        Gives a fresh base Link (with a drive in IDLE).
    sc : haac.run.scenario.Scenario
        The run.
    clean : numpy.ndarray
        The data of the same scenario without faults (for the comparisons).
    """
    kwargs, expected, check = SCENARIOS[name]
    link = FaultLink(make_link(), **kwargs)
    error = None
    data = None
    try:
        data, _ = runner.run(sc, link, progress=False, telem_decimation=8)
    except HaacError as e:
        error = str(e)
        # the frames the drive sent on its way to FAULT (bounded: on a bus
        # the heartbeat never stops)
        end = time.monotonic() + 2.0
        while time.monotonic() < end and (link.fault is None or link.fault_torque is None):
            if link.recv(0.2) is None and not hasattr(link.base, "bus"):
                break
    finally:
        link.close()
    c = link.counts
    inj = ", ".join(f"{v} {k}" for k, v in c.items() if v)
    half = len(clean) // 2

    col = {c: i for i, c in enumerate(columns(joints(clean.shape[1])))}
    err = [i for c, i in col.items() if c.startswith("e")]
    tau = [i for c, i in col.items() if c.startswith("tau")]
    q = [i for c, i in col.items() if c.startswith("q") and c.endswith("_rad") and not c.startswith("qd")]

    def rms(d: npt.NDArray[np.float64]) -> float:
        return float(np.max(np.sqrt(np.mean(d[half:, err] ** 2, axis=0))))

    if check.startswith("fault:"):
        want = int(check.split(":")[1])
        ok = error is not None and link.fault == want and link.fault_torque == (0.0, 0.0)
        obs = (f"FAULT code {link.fault}, torque {link.fault_torque}" if error else "no fault") + f" ({inj})"
    elif data is None:
        ok = check == "bounded" and link.fault == 3 and link.fault_torque == (0.0, 0.0)
        obs = f"stopped: fault {link.fault}, torque {link.fault_torque} ({inj})"
    elif check == "identical":
        ok = bool(np.array_equal(data[:, q], clean[:, q]))
        obs = f"{'identical' if ok else 'differs'} ({inj})"
    else:
        r, r0 = rms(data), rms(clean)
        peak, peak0 = float(np.max(np.abs(data[:, tau]))), float(np.max(np.abs(clean[:, tau])))
        ok = r <= 1.5 * r0 + 1e-3 and peak <= 1.5 * peak0
        if check == "bounded":
            ok = peak <= 1.5 * peak0
        obs = f"completed, RMS e {r:.2e} (clean {r0:.2e}), peak tau {peak:.0f} (clean {peak0:.0f}) N m ({inj})"
    return ok, obs, {"expected": expected, "error": error, "counts": c, "fault": link.fault}
