"""The compiled lockstep loop: plant, frames and the drive's C step in one
numba function.

It is the loop of haac.sim.runner for a plain ``SilLink``, step for step: the
same plant functions (haac.plant.arm2), the same frame codec (haac.drive.frames,
on integer views of the frame buffers), the same queue discipline as SilLink,
and the drive called through a ctypes function pointer to ``sil_exchange``
(haac.drive.sil.exchange_pointer) in nopython mode. It therefore produces the
same run to the bit (tests/host/test_fast_sil.py checks it for every
controller, backend and disturbance). Whatever does not fit (another link,
realtime, ``on_step``) runs the Python loop.

Compiled code is cached on disk (numba ``cache=True``, in __pycache__ next to
this file or in NUMBA_CACHE_DIR). numba checks only this file for changes, so
the compiled function closes over a hash of the sources it inlines: editing
the plant or the codec compiles it again.
"""

import hashlib
import time
from pathlib import Path

import numpy as np
from numba import njit
from numba.extending import register_jitable

from haac import jitable
from haac.drive import frames
from haac.drive.sil import SilDrive, exchange_pointer
from haac.errors import HaacError
from haac.plant import arm2
from haac.plant.arm2 import rk4
from haac.sim import runner
from haac.sim.runner import CHUNK, COLUMNS, HOST_COLUMNS, TELEMETRY_COLUMNS, desired, telemetry_words

for _fn in jitable.MARKED:
    register_jitable(_fn)

# outcome of a block of steps (status[0]); status[1] is the step
OK, E_RANGE, E_NO_TORQUE, E_LEFT_RUN, E_SEQ, E_FAULT, E_QUEUE = range(7)
QUEUE_RECORDS = 2048          # frames from the drive not yet read (SilLink's deque)
MAX_OUT = SilDrive.MAX_OUT    # records per sil_exchange call, as SilDrive.exchange
NCOL = len(COLUMNS)
NHOST, NTEL = len(HOST_COLUMNS), len(TELEMETRY_COLUMNS)

SENSOR_J1, SENSOR_J2 = frames.SENSOR_IDS
TORQUE_ID, DRIVE_FAULT_ID = frames.TORQUE_ID, frames.DRIVE_FAULT_ID
# the telemetry columns (haac.proto.telemetry_table): per column its frame id and float32 word
TEL_FID = np.array([fid for fid, cols in telemetry_words().items() for _ in cols], dtype=np.int64)
TEL_COL = np.array([c for cols in telemetry_words().values() for c, _ in cols], dtype=np.int64)
TEL_WORD = np.array([w for cols in telemetry_words().values() for _, w in cols], dtype=np.int64)


def _sources_hash():
    h = hashlib.sha256()
    for mod in (arm2, frames, runner, jitable):
        h.update(Path(mod.__file__).read_bytes())
    return h.hexdigest()


def _make_steps(sources):
    @njit(cache=True, nogil=True)
    def steps(fn, drive, k0, k1, h, delay, p1, p2, p3, printed, kind, substeps, x, tele, tel_fid, tel_col,
              tel_word, noise, queue, qs, inbuf, rows, status, bad):
        """Steps k0..k1-1. In/out state: x = (t, q1, q2, v1, v2, delayed q1, q2, v1, v2),
        tele = the telemetry columns' last values (the frame id, column and float32 word of each
        entry of tel_fid, tel_col, tel_word write them), queue (records id, dlc, word0, word1)
        with qs = (head, tail, tick pending, late torques, foreign frames). noise: (k1-k0, 4)
        or (0, 4). rows: (k1-k0, NCOL). status = (outcome, step, detail, detail); bad = the
        values that did not fit a sensor frame."""
        if len(sources) == 0:  # the hash is part of the cache key (see the module docstring)
            return
        qf = queue.view(np.float32)
        q_addr = queue.ctypes.data
        in_addr = inbuf.ctypes.data
        t, q1, q2, v1, v2 = x[0], x[1], x[2], x[3], x[4]
        m1, m2, m3, m4 = x[5], x[6], x[7], x[8]
        head, tail, tick, late, foreign = qs[0], qs[1], qs[2], qs[3], qs[4]
        pending = 0
        tau1 = 0.0
        tau2 = 0.0
        status[0] = OK
        for k in range(k0, k1):
            seq = k & 0xFF
            if delay:
                n1, n2, n3, n4 = m1, m2, m3, m4
                m1, m2, m3, m4 = q1, q2, v1, v2
            else:
                n1, n2, n3, n4 = q1, q2, v1, v2
            if noise.shape[0] > 0:
                i = k - k0
                n1, n2, n3, n4 = n1 + noise[i, 0], n2 + noise[i, 1], n3 + noise[i, 2], n4 + noise[i, 3]
            for j in range(2):
                qv, vv = (n1, n3) if j == 0 else (n2, n4)
                w0, w1, ok = frames.sensor_words(qv, vv, seq)
                if not ok:
                    status[0], status[1] = E_RANGE, k
                    bad[0], bad[1] = qv, vv
                    return
                inbuf[4 * j] = SENSOR_J1 if j == 0 else SENSOR_J2
                inbuf[4 * j + 1] = 8
                inbuf[4 * j + 2] = w0
                inbuf[4 * j + 3] = w1
            pending = 2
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
                    t1, t2, tseq, state, _s1, _s2, cfault = frames.torque_fields(np.int64(queue[r + 2]),
                                                                                np.int64(queue[r + 3]))
                    if state != 2 or cfault:
                        status[0], status[1], status[2], status[3] = E_LEFT_RUN, k, state, cfault
                        return
                    if tseq != seq:
                        if ((seq - tseq) & 0xFF) < 128:
                            late += 1
                            continue
                        status[0], status[1], status[2] = E_SEQ, k, tseq
                        return
                    tau1, tau2 = t1, t2
                    got = True
                elif fid == DRIVE_FAULT_ID:
                    status[0], status[1], status[2] = E_FAULT, k, queue[r + 2] & 0xFF
                    return
                else:
                    for c in range(tel_fid.shape[0]):
                        if tel_fid[c] == fid:
                            tele[tel_col[c]] = qf[r + 2 + tel_word[c]]
            tk = k * h
            d1, d2 = desired(tk)
            i = k - k0  # one store per column: no array view per step
            rows[i, 0], rows[i, 1], rows[i, 2], rows[i, 3], rows[i, 4] = tk, q1, q2, d1, d2
            rows[i, 5], rows[i, 6], rows[i, 7], rows[i, 8] = q1 - d1, q2 - d2, v1, v2
            rows[i, 9], rows[i, 10] = tau1, tau2
            for c in range(tele.shape[0]):
                rows[i, NHOST + c] = tele[c]
            t, q1, q2, v1, v2 = rk4(p1, p2, p3, printed, kind, substeps, t, q1, q2, v1, v2, tau1, tau2, h)
            tick = 1  # SilLink.advance: the pending frames went out with the last exchange
        x[0], x[1], x[2], x[3], x[4] = t, q1, q2, v1, v2
        x[5], x[6], x[7], x[8] = m1, m2, m3, m4
        qs[0], qs[1], qs[2], qs[3], qs[4] = head, tail, tick, late, foreign

    return steps


_steps = _make_steps(_sources_hash())
_loaded = False


def load():
    """Compile the loop, or load it from the cache (the first call's cost), with a call of no
    steps; later calls return at once."""
    global _loaded
    if not _loaded:
        u32 = np.zeros(8, dtype=np.uint32)
        _steps(exchange_pointer(), 0, 0, 0, 1e-3, False, 1.0, 1.0, 0.0, False, 0, 1, np.zeros(9), np.zeros(NTEL),
               TEL_FID, TEL_COL, TEL_WORD, np.zeros((0, 4)), u32, np.zeros(5, dtype=np.int64), u32, np.zeros((0, NCOL)),
               np.zeros(4, dtype=np.int64), np.zeros(2))
        _loaded = True


def _to_records(frames_in, queue):
    for i, (fid, data) in enumerate(frames_in):
        b = bytes(data).ljust(8, b"\0")
        queue[4 * i:4 * i + 4] = (fid, len(data), *np.frombuffer(b, dtype="<u4"))
    return len(frames_in)


def _from_records(queue, head, tail):
    raw = queue.tobytes()
    return [(int(queue[4 * i]), raw[16 * i + 8:16 * i + 8 + int(queue[4 * i + 1])]) for i in range(head, tail)]


def run_loop(sc, link, plant, noise, bar, step_timeout_s=2.0):
    """The loop of runner.run for a configured SilLink (compiled); returns (data, info) and
    leaves the link as the Python loop would (queued frames, a pending tick)."""
    if link.pending or link.tick_pending:
        raise HaacError("compiled loop: the link has unsent frames")
    n = sc.steps
    h = sc.h
    out = np.empty((n, NCOL))
    x = np.array([plant.t, *plant.q, *plant.qd, *plant.q, *plant.qd], dtype=np.float64)
    tele = np.zeros(NTEL)
    queue = np.zeros(4 * QUEUE_RECORDS, dtype=np.uint32)
    qs = np.zeros(5, dtype=np.int64)
    qs[1] = _to_records(link.queue, queue)
    link.queue.clear()
    inbuf = np.zeros(8, dtype=np.uint32)
    status = np.zeros(4, dtype=np.int64)
    bad = np.zeros(2)
    no_noise = np.zeros((0, 4))
    fn = exchange_pointer()
    drive = link.drive.ptr.value
    t0 = time.perf_counter()
    for k0 in range(0, n, CHUNK):
        k1 = min(n, k0 + CHUNK)
        nz = noise.block(k1 - k0) if noise is not None else no_noise
        _steps(fn, drive, k0, k1, h, sc.delay, plant.p1, plant.p2, plant.p3, plant.printed, plant.kind,
               plant.substeps, x, tele, TEL_FID, TEL_COL, TEL_WORD, nz, queue, qs, inbuf, out[k0:k1], status, bad)
        if status[0] != OK:
            _raise(status, bad, step_timeout_s)
        bar.update(k1)
    wall = time.perf_counter() - t0
    plant.t, plant.q, plant.qd = float(x[0]), [float(x[1]), float(x[2])], [float(x[3]), float(x[4])]
    link.queue.extend(_from_records(queue, int(qs[0]), int(qs[1])))
    link.tick_pending = bool(qs[2])
    info = {"wall_time_s": wall, "steps": n, "late_torques": int(qs[3]), "foreign_frames": int(qs[4]),
            "loop": "compiled"}
    return out, info


def _raise(status, bad, step_timeout_s):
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
