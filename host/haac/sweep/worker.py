"""One run of a sweep, as a worker executes it: inputs in, a table row out.

``run_one`` is the function haac.engine sends to the local pool and to Dask
workers alike. It makes exactly the run `haac sim` makes of the same options
(same Scenario, same loop, same metrics), so a row equals that run's
metrics.json (tests/host/test_sweep.py).

Importing this module loads the compiled loop (numba's first call: its typing
context and the cached machine code, about a second): the process pool's
server imports it once before it forks the workers, so they start warm, and a
Dask worker pays it once, at its first task.
"""

from __future__ import annotations

import time

from haac.errors import HaacError, one_line
from haac.sim import metrics as metricsmod
from haac.run import runner
from haac.link import SilLink
from haac.run.scenario import Scenario
from haac.sim.metrics import flatten_metrics
from haac.sweep.run import fingerprint, worker_name
from haac.sweep.spec import scenario


def run_one(task: dict) -> dict:
    """Run one task ({"run_id", "sample", "inputs"}); returns {"row", "fingerprint", "worker",
    "cpu_s"} (cpu_s: the CPU time of the run, for haac bench sweep).
    A run that fails (the drive faults, a value leaves the protocol's range) is a row with
    its error and NaN metrics, not an exception."""
    t0, c0 = time.perf_counter(), time.thread_time()
    sc = scenario(task["inputs"])
    error = None
    m = None
    try:
        data, info = runner.run(sc, SilLink(sc), progress=False)
        m = metricsmod.compute(data, info, sc)
    except (HaacError, ValueError) as e:
        error = one_line(f"{type(e).__name__}: {e}")
    row = {"run_id": task["run_id"], "sample": task["sample"], **flatten_metrics(m),
           "wall_time_s": time.perf_counter() - t0, "error": error}
    return {"row": row, "fingerprint": fingerprint(), "worker": worker_name(), "cpu_s": time.thread_time() - c0}


def _warm_up() -> None:
    sc = Scenario(duration_s=0.0025)
    runner.run(sc, SilLink(sc), progress=False)
    fingerprint()


_warm_up()
