"""The compiled lockstep loop: plant, reference, frames and the drive's C step in one
numba function.

It is the loop of haac.run.runner for a plain ``SilLink``, step for step: the
same plant and reference functions (the ``@jitable`` kernels a
haac.plant.base.CompiledPlant and CompiledReference give), the same frame codec
(haac.proto.frames, on integer views of the frame buffers), the same queue
discipline as SilLink, and the drive called through a ctypes function pointer to
``sil_exchange`` (haac.drive.sil.exchange_pointer) in nopython mode. It therefore
produces the same run to the bit (tests/host/test_fast_sil.py checks it for every
controller, backend and disturbance). Whatever does not fit (another link,
realtime, ``on_step``, scheduled frames, a plant without a kernel) runs the Python
loop.

The loop is made once per kernel pair and number of joints (`load`): the plant's
``advance`` and the reference's function are constants of the compiled function, so
numba inlines them as it inlined the arm's functions when the loop knew only the arm.
Compiled code is cached on disk (numba ``cache=True``, in __pycache__ next to this
file or in NUMBA_CACHE_DIR). numba checks only this file for changes, so the
compiled function closes over a hash of the sources it inlines: editing the plant,
the reference or the codec compiles it again.
"""

from __future__ import annotations

import hashlib
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from numba import njit

from haac import jitable
from haac.drive.sil import SilDrive, exchange_pointer
from haac.errors import HaacError
from haac.link import SilLink
from haac.plant import rk4 as rk4mod
from haac.plant.base import CompiledPlant, CompiledReference
from haac.progress import Progress
from haac.proto import frames
from haac.run import base
from haac.run.base import CHUNK, TELEMETRY_COLUMNS, SensorNoise, columns, host_columns, telemetry_words
from haac.run.scenario import Scenario

jitable.register()

# outcome of a block of steps (status[0]); status[1] is the step
OK, E_RANGE, E_NO_TORQUE, E_LEFT_RUN, E_SEQ, E_FAULT, E_QUEUE = range(7)
QUEUE_RECORDS = 2048          # frames from the drive not yet read (SilLink's deque)
MAX_OUT = SilDrive.MAX_OUT    # records per sil_exchange call, as SilDrive.exchange
NTEL = len(TELEMETRY_COLUMNS)

SENSOR_IDS = np.array(frames.SENSOR_IDS, dtype=np.int64)
SENSOR_J1, SENSOR_J2 = frames.SENSOR_IDS
TORQUE_ID, DRIVE_FAULT_ID = frames.TORQUE_ID, frames.DRIVE_FAULT_ID
# the telemetry columns (haac.proto.telemetry_table): per column its frame id and float32 word
TEL_FID = np.array([fid for fid, cols in telemetry_words().items() for _ in cols], dtype=np.int64)
TEL_COL = np.array([c for cols in telemetry_words().values() for c, _ in cols], dtype=np.int64)
TEL_WORD = np.array([w for cols in telemetry_words().values() for _, w in cols], dtype=np.int64)

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
U32 = npt.NDArray[np.uint32]


def _sources_hash(*fns: Callable[..., Any]) -> str:
    h = hashlib.sha256()
    mods = {sys.modules[fn.__module__] for fn in fns} | {rk4mod, frames, base, jitable}
    for mod in sorted(mods, key=lambda m: m.__name__):
        h.update(Path(str(mod.__file__)).read_bytes())
    return h.hexdigest()


def _make_steps(nj: int, advance: Callable[..., None], reference: Callable[..., None], sources: str) -> Any:
    ncol = len(host_columns(nj))

    @njit(cache=True, nogil=True)
    def steps(fn: Any, drive: int, k0: int, k1: int, h: float, delay: bool, pargs: tuple[Any, ...],
              rargs: tuple[Any, ...], x: F64, mx: F64, tau: F64, d: F64, tele: F64, tel_fid: I64, tel_col: I64,
              tel_word: I64, noise: F64, queue: U32, qs: I64, inbuf: U32, rows: F64, status: I64,
              bad: F64) -> None:
        """Steps k0..k1-1. In/out state: x = the plant's state (PlantKernel.x: t, q, qdot, ...),
        mx = the delayed measurement (q, qdot), tau = the torques held, tele = the telemetry
        columns' last values (the frame id, column and float32 word of each entry of tel_fid,
        tel_col, tel_word write them), queue (records id, dlc, word0, word1) with qs = (head,
        tail, tick pending, late torques, foreign frames). d: the reference's output. noise:
        (k1-k0, 2 nj) or (0, 2 nj). rows: (k1-k0, columns). status = (outcome, step, detail,
        detail); bad = the values that did not fit a sensor frame."""
        if len(sources) == 0:  # the hash is part of the cache key (see the module docstring)
            return
        qf = queue.view(np.float32)
        q_addr = queue.ctypes.data
        in_addr = inbuf.ctypes.data
        head, tail, tick, late, foreign = qs[0], qs[1], qs[2], qs[3], qs[4]
        pending = 0
        status[0] = OK
        for k in range(k0, k1):
            seq = k & 0xFF
            i = k - k0
            for j in range(nj):
                qv = x[1 + j]
                vv = x[1 + nj + j]
                if delay:
                    qv, mx[j] = mx[j], qv
                    vv, mx[nj + j] = mx[nj + j], vv
                if noise.shape[0] > 0:
                    qv = qv + noise[i, j]
                    vv = vv + noise[i, nj + j]
                w0, w1, ok = frames.sensor_words(qv, vv, seq)
                if not ok:
                    status[0], status[1] = E_RANGE, k
                    bad[0], bad[1] = qv, vv
                    return
                inbuf[4 * j] = SENSOR_IDS[j]
                inbuf[4 * j + 1] = 8
                inbuf[4 * j + 2] = w0
                inbuf[4 * j + 3] = w1
            pending = nj
            got = False
            while not got:
                if head == tail and (pending or tick):  # SilLink.recv: flush when nothing is queued
                    head, tail = 0, 0
                    n = fn(drive, tick, in_addr, pending, q_addr, MAX_OUT)
                    tail = n
                    while n == MAX_OUT:
                        if tail + MAX_OUT > QUEUE_RECORDS:
                            status[0], status[1] = E_QUEUE, k
                            return
                        n = fn(drive, 0, in_addr, 0, q_addr + 16 * tail, MAX_OUT)
                        tail += n
                    pending = 0
                    tick = 0
                if head == tail:
                    status[0], status[1] = E_NO_TORQUE, k
                    return
                r = 4 * head
                head += 1
                fid = queue[r]
                if queue[r + 1] != 8:
                    foreign += 1  # not the drive's frame
                    continue
                if fid == TORQUE_ID:
                    # numba wants int64 here; in Python, np.int64 works as the int the codec takes
                    t1, t2, tseq, state, _s1, _s2, cfault = frames.torque_fields(np.int64(queue[r + 2]),  # type: ignore[arg-type]
                                                                                np.int64(queue[r + 3]))  # type: ignore[arg-type]
                    if state != 2 or cfault:
                        status[0], status[1], status[2], status[3] = E_LEFT_RUN, k, state, cfault
                        return
                    if tseq != seq:
                        if ((seq - tseq) & 0xFF) < 128:
                            late += 1
                            continue
                        status[0], status[1], status[2] = E_SEQ, k, tseq
                        return
                    tau[0] = t1
                    if nj > 1:
                        tau[1] = t2
                    got = True
                elif fid == DRIVE_FAULT_ID:
                    status[0], status[1], status[2] = E_FAULT, k, queue[r + 2] & 0xFF
                    return
                else:
                    for c in range(tel_fid.shape[0]):
                        if tel_fid[c] == fid:
                            tele[tel_col[c]] = qf[r + 2 + tel_word[c]]
            reference(rargs, k, h, d)
            rows[i, 0] = k * h  # one store per column: no array view per step
            for j in range(nj):
                qj = x[1 + j]
                rows[i, 1 + j] = qj
                rows[i, 1 + nj + j] = d[j]
                rows[i, 1 + 2 * nj + j] = qj - d[j]
                rows[i, 1 + 3 * nj + j] = x[1 + nj + j]
                rows[i, 1 + 4 * nj + j] = tau[j]
            for c in range(tele.shape[0]):
                rows[i, ncol + c] = tele[c]
            advance(x, pargs, tau, h)
            tick = 1  # SilLink.advance: the pending frames went out with the last exchange
        qs[0], qs[1], qs[2], qs[3], qs[4] = head, tail, tick, late, foreign

    return steps


_STEPS: dict[tuple[int, Callable[..., None], Callable[..., None]], Any] = {}


def load(plant: CompiledPlant, reference: CompiledReference) -> Any:
    """The compiled loop of this plant's and reference's kernels: made on the first call for
    them, compiled or loaded from the cache (the first call's cost) with a call of no steps.

    Parameters
    ----------
    plant : haac.plant.base.CompiledPlant
        The mechanism (its kernel is inlined).
    reference : haac.plant.base.CompiledReference
        What the drive tracks (its kernel is inlined).
    """
    kernel = plant.kernel()
    ref_fn, ref_args = reference.kernel()
    key = (plant.n, kernel.advance, ref_fn)
    steps = _STEPS.get(key)
    if steps is None:
        jitable.register()  # the kernels' modules may have been imported after this one
        nj = plant.n
        steps = _make_steps(nj, kernel.advance, ref_fn, _sources_hash(kernel.advance, ref_fn))
        u32 = np.zeros(8, dtype=np.uint32)
        steps(exchange_pointer(), 0, 0, 0, 1e-3, False, kernel.args, ref_args, kernel.x.copy(), np.zeros(2 * nj),
              np.zeros(nj), np.zeros(nj), np.zeros(NTEL), TEL_FID, TEL_COL, TEL_WORD, np.zeros((0, 2 * nj)), u32,
              np.zeros(5, dtype=np.int64), u32, np.zeros((0, len(columns(nj)))), np.zeros(4, dtype=np.int64),
              np.zeros(2))
        _STEPS[key] = steps
    return steps


def _to_records(frames_in: Any, queue: np.ndarray) -> int:
    for i, (fid, data) in enumerate(frames_in):
        b = bytes(data).ljust(8, b"\0")
        queue[4 * i:4 * i + 4] = (fid, len(data), *np.frombuffer(b, dtype="<u4"))
    return len(frames_in)


def _from_records(queue: np.ndarray, head: int, tail: int) -> list[tuple[int, bytes]]:
    raw = queue.tobytes()
    return [(int(queue[4 * i]), raw[16 * i + 8:16 * i + 8 + int(queue[4 * i + 1])]) for i in range(head, tail)]


def run_loop(steps: Any, sc: Scenario, link: SilLink, plant: CompiledPlant, reference: CompiledReference,
             noise: SensorNoise | None, bar: Progress, step_timeout_s: float = 2.0) -> tuple[np.ndarray, dict[str, Any]]:
    """The loop of runner.run for a configured SilLink (compiled by `load`); returns (data, info)
    and leaves the link and the plant as the Python loop would (queued frames, a pending tick).

    Parameters
    ----------
    steps : object
        The compiled loop `load` gave for this plant and reference.
    sc : haac.run.scenario.Scenario
        The run.
    link : haac.link.SilLink
        The in-process drive, configured (in RUN).
    plant : haac.plant.base.CompiledPlant
        The mechanism; left in its state after the last step.
    reference : haac.plant.base.CompiledReference
        What the drive tracks.
    noise : haac.run.base.SensorNoise or None
        Noise on the measurements, or none.
    bar : haac.progress.Progress
        The progress bar, updated per chunk of steps.
    step_timeout_s : float
        As runner.run's (the drive of a SilLink answers at once).
    """
    if link.pending or link.tick_pending:
        raise HaacError("compiled loop: the link has unsent frames")
    n = sc.steps
    h = sc.h
    nj = plant.n
    out = np.empty((n, len(columns(nj))))
    kernel = plant.kernel()
    ref_fn, ref_args = reference.kernel()
    x = kernel.x
    mx = np.array(x[1:1 + 2 * nj], dtype=np.float64)  # the first step reports the initial state
    tau = np.zeros(nj)
    d = np.zeros(nj)
    tele = np.zeros(NTEL)
    queue = np.zeros(4 * QUEUE_RECORDS, dtype=np.uint32)
    qs = np.zeros(5, dtype=np.int64)
    qs[1] = _to_records(link.queue, queue)
    link.queue.clear()
    inbuf = np.zeros(4 * len(frames.SENSOR_IDS), dtype=np.uint32)
    status = np.zeros(4, dtype=np.int64)
    bad = np.zeros(2)
    no_noise = np.zeros((0, 2 * nj))
    fn = exchange_pointer()
    drive = link.drive.ptr.value
    t0 = time.perf_counter()
    for k0 in range(0, n, CHUNK):
        k1 = min(n, k0 + CHUNK)
        nz = noise.block(k1 - k0) if noise is not None else no_noise
        steps(fn, drive, k0, k1, h, sc.delay, kernel.args, ref_args, x, mx, tau, d, tele, TEL_FID, TEL_COL,
              TEL_WORD, nz, queue, qs, inbuf, out[k0:k1], status, bad)
        if status[0] != OK:
            plant.set_state(x)
            _raise(status, bad, step_timeout_s)
        bar.update(k1)
    wall = time.perf_counter() - t0
    plant.set_state(x)
    link.queue.extend(_from_records(queue, int(qs[0]), int(qs[1])))
    link.tick_pending = bool(qs[2])
    info = {"wall_time_s": wall, "steps": n, "late_torques": int(qs[3]), "foreign_frames": int(qs[4]),
            "loop": "compiled"}
    return out, info


def _raise(status: np.ndarray, bad: np.ndarray, step_timeout_s: float) -> None:
    code, k = int(status[0]), int(status[1])
    if code == E_RANGE:
        raise ValueError(f"sensor value out of range: q={float(bad[0])} rad, qdot={float(bad[1])} rad/s")
    if code == E_NO_TORQUE:
        raise HaacError(f"step {k}: no torque from the drive within {step_timeout_s} s")
    if code == E_LEFT_RUN:
        raise HaacError(f"step {k}: drive left RUN (state {int(status[2])}, control fault {int(status[3])})")
    if code == E_SEQ:
        raise HaacError(f"step {k}: torque for sequence {int(status[2])}, expected {k & 0xFF}")
    if code == E_FAULT:
        raise HaacError(f"step {k}: the drive reported fault {int(status[2])} (detail in bus log)")
    raise HaacError(f"step {k}: more than {QUEUE_RECORDS} frames from the drive in one step")
