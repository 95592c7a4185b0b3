"""Where the time of a compiled SIL run goes (haac bench sim).

A profiler misattributes a loop of many tiny calls, so each part of the
compiled loop is timed alone, as a compiled replay over the inputs it saw in
a real run: the plant over the run's torques, the drive (``sil_exchange``)
over the run's sensor frames, the frame codec over the run's frames. The loop's
own work (queue, recording, branches) is the total minus the parts. The
Python setup of a run (boot the SIL drive, configure it over frames, disable
it) is timed apart. And the first call's compile time, with an empty and with
a filled cache, in fresh processes.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from typing import Any, cast

import numpy as np
import numpy.typing as npt
from numba import njit

from haac.progress import Progress
from haac.proto import frames
from haac.drive.sil import exchange_pointer
from haac.plant.arm2 import Arm2Plant, rk4
from haac.plant.base import CompiledPlant, CompiledReference
from haac.run import fast, runner
from haac.link import SilLink
from haac.run.base import columns
from haac.run.runner import configure
from haac.run.scenario import Scenario

_C = {c: i for i, c in enumerate(columns(2))}  # the arm's run (the benchmark is case 3)

F64 = npt.NDArray[np.float64]
U32 = npt.NDArray[np.uint32]


@njit(cache=True)
def _plant(p1: float, p2: float, p3: float, printed: bool, kind: int, substeps: int, h: float, x0: F64,
           tau: F64) -> float:
    t, q1, q2, v1, v2 = x0[0], x0[1], x0[2], x0[3], x0[4]
    for k in range(tau.shape[0]):
        t, q1, q2, v1, v2 = rk4(p1, p2, p3, printed, kind, substeps, t, q1, q2, v1, v2, tau[k, 0], tau[k, 1], h)
    return q1 + q2


@njit(cache=True)
def _codec_encode(meas: F64, words: U32) -> None:
    for k in range(meas.shape[0]):
        w0, w1, ok = frames.sensor_words(meas[k, 0], meas[k, 2], k & 0xFF)
        words[k, 0], words[k, 1] = w0, w1
        w0, w1, ok = frames.sensor_words(meas[k, 1], meas[k, 3], k & 0xFF)
        words[k, 2], words[k, 3] = w0, w1


@njit(cache=True)
def _codec_decode(recs: U32) -> float:
    qf = recs.view(np.float32)
    acc = 0.0
    for i in range(recs.shape[0] // 4):
        r = 4 * i
        if recs[r] == fast.TORQUE_ID:
            t1, t2, _seq, _st, _a, _b, _f = frames.torque_fields(np.int64(recs[r + 2]),  # type: ignore[arg-type]
                                                                 np.int64(recs[r + 3]))  # type: ignore[arg-type]
            acc += t1 + t2
        else:
            acc += qf[r + 2] + qf[r + 3]
    return acc


@njit(cache=True)
def _drive(fn: Any, drive: int, words: U32, out: U32, keep: U32, n_keep: npt.NDArray[np.int64]) -> None:
    """The run's exchanges: tick (from step 1), SensorJ1/J2, all frames out. keep: copy
    the output records there (n_keep[0] of them) unless it is empty."""
    inbuf = np.zeros(8, dtype=np.uint32)
    in_addr = inbuf.ctypes.data
    out_addr = out.ctypes.data
    m = 0
    for k in range(words.shape[0]):
        inbuf[0], inbuf[1], inbuf[2], inbuf[3] = fast.SENSOR_J1, 8, words[k, 0], words[k, 1]
        inbuf[4], inbuf[5], inbuf[6], inbuf[7] = fast.SENSOR_J2, 8, words[k, 2], words[k, 3]
        n = fn(drive, 1 if k > 0 else 0, in_addr, 2, out_addr, fast.MAX_OUT)
        while True:
            if keep.shape[0] > 0:
                for j in range(4 * n):
                    keep[4 * m + j] = out[j]
                m += n
            if n < fast.MAX_OUT:
                break
            n = fn(drive, 0, in_addr, 0, out_addr, fast.MAX_OUT)
    n_keep[0] = m


def _measure(work: Callable[[Any], object], repeat: int,
             setup: Callable[[], Any] = lambda: None) -> tuple[float, float]:
    """Best (wall, CPU) seconds of work(setup()) over repeat tries; setup is not timed. CPU time
    (of this thread) leaves out the time other processes held the core."""
    wall: float | None = None
    cpu: float | None = None
    for _ in range(repeat):
        arg = setup()
        w0, c0 = time.perf_counter(), time.thread_time()
        work(arg)
        w, c = time.perf_counter() - w0, time.thread_time() - c0
        wall = w if wall is None else min(wall, w)
        cpu = c if cpu is None else min(cpu, c)
    assert wall is not None and cpu is not None, "repeat must be at least 1"
    return wall, cpu


def time_parts(sc: Scenario, repeat: int = 5) -> dict[str, Any]:
    """{part: (wall s, CPU s)} for the whole run, best of repeat: plant, drive, frames, the
    compiled loop in total (loop_total) and the Python setup.

    Parameters
    ----------
    sc : Scenario
        The run to time (an arm2 run: the plant's replay is the arm's).
    repeat : int
        Tries per part, >= 1; the best is kept.

    Returns
    -------
    dict
        (wall s, CPU s) under "plant", "drive", "frames", "loop_total" and "setup", and
        "frames_out_per_step", the drive's frames per step.
    """
    data, _ = runner.run(sc, SilLink(sc), progress=False, loop="compiled")
    n = len(data)
    plant = cast(Arm2Plant, runner.make_plant(sc))
    x0 = np.array([0.0, *plant.q, *plant.qd])
    tau = np.ascontiguousarray(data[:, [_C["tau1_nm"], _C["tau2_nm"]]])
    meas = np.ascontiguousarray(data[:, [_C["q1_rad"], _C["q2_rad"], _C["qdot1_rad_s"], _C["qdot2_rad_s"]]])
    words = np.zeros((n, 4), dtype=np.uint32)
    out = np.zeros(4 * fast.MAX_OUT, dtype=np.uint32)
    n_keep = np.zeros(1, dtype=np.int64)
    fn = exchange_pointer()

    def configured() -> SilLink:
        lk = SilLink(sc)
        configure(lk, sc, 1)
        return lk

    # the frames the drive sends in this run, for the decoder
    _codec_encode(meas, words)
    lk = configured()
    keep = np.zeros(4 * 16 * n, dtype=np.uint32)
    _drive(fn, cast(int, lk.drive.ptr.value), words, out, keep, n_keep)
    recs = keep[:4 * int(n_keep[0])].copy()
    none = np.zeros(0, dtype=np.uint32)
    res: dict[str, Any] = {
        "plant": _measure(lambda _: _plant(plant.p1, plant.p2, plant.p3, plant.printed, plant.kind, plant.substeps,
                                           sc.h, x0, tau), repeat),
        "drive": _measure(lambda lk: _drive(fn, cast(int, lk.drive.ptr.value), words, out, none, n_keep), repeat,
                          configured),
        "frames": _measure(lambda _: (_codec_encode(meas, words), _codec_decode(recs)), repeat),
        "loop_total": _measure(lambda lk: _compiled_run(sc, lk), repeat, configured),
        "setup": _measure(lambda _: runner.linkmod.command(configured(), runner.CMD_DISABLE), repeat),
        "frames_out_per_step": len(recs) / 4 / n,
    }
    return res


def _compiled_run(sc: Scenario, link: SilLink) -> tuple[np.ndarray, dict[str, Any]]:
    """The compiled loop alone over a configured link (no configuration, no disable)."""
    p, ref = cast(CompiledPlant, runner.make_plant(sc)), cast(CompiledReference, runner.make_reference(sc))
    return fast.run_loop(fast.load(p, ref), sc, link, p, ref, None, Progress(sc.steps, enabled=False))


_COMPILE_PROBE = r"""
import json, time
t0 = time.perf_counter()
from haac.run import fast, runner
from haac.link import SilLink
from haac.run.scenario import Scenario
t1 = time.perf_counter()
sc = Scenario(duration_s=0.01)
runner.run(sc, SilLink(sc), progress=False, loop="compiled")
t2 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "first_run_s": t2 - t1}))
"""


def compile_times() -> dict[str, dict[str, float]]:
    """First-call times in fresh processes: with an empty numba cache (compiles) and again
    with the cache it filled; {"empty": {...}, "cached": {...}}."""
    out: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory(prefix="haac-numba-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for what in ("empty", "cached"):
            r = subprocess.run([sys.executable, "-c", _COMPILE_PROBE], capture_output=True, text=True, env=env)
            if r.returncode != 0:
                raise RuntimeError(r.stderr.strip().splitlines()[-1] if r.stderr.strip() else "probe failed")
            out[what] = json.loads(r.stdout.strip().splitlines()[-1])
    return out
