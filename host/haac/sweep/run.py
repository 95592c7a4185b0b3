"""A sweep's rows: metric columns, and what identifies the code that made them.

The run itself is haac.sweep.worker.run_one.
"""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path


# metrics.json entries that become columns: name -> number of values (1: a scalar)
METRICS = {
    "rms_error_rad": 2, "max_abs_error_second_half_rad": 2, "settle_time_s": 1, "peak_torque_nm": 2,
    "torque_tv_per_s": 2, "torque_chatter_nm": 2, "p_hat_final": 3, "p_hat_abs_error_second_half": 3,
    "max_abs_error_last_2s_rad": 2,
}


def metric_columns() -> list[str]:
    """The metric columns of runs.parquet, in order (``name`` or ``name_1``, ``name_2``, ...)."""
    out = []
    for name, n in METRICS.items():
        out += [name] if n == 1 else [f"{name}_{j + 1}" for j in range(n)]
    return out


def flatten_metrics(m: dict | None) -> dict:
    """metrics.json entries as columns (NaN for a run that failed)."""
    out: dict[str, float] = {}
    for name, n in METRICS.items():
        if n == 1:
            out[name] = float(m[name]) if m is not None else math.nan
        else:
            out.update({f"{name}_{j + 1}": float(m[name][j]) if m is not None else math.nan for j in range(n)})
    return out


def unflatten_metrics(row: dict) -> dict:
    """A row's metric columns back as metrics.json entries (lists per joint/parameter)."""
    out = {}
    for name, n in METRICS.items():
        out[name] = row[name] if n == 1 else [row[f"{name}_{j + 1}"] for j in range(n)]
    return out


_fingerprint = None


def fingerprint() -> str:
    """What makes a run's numbers: the SIL library and the host sources that simulate and
    measure. Workers with another fingerprint would give other rows; the sweep refuses them."""
    global _fingerprint
    if _fingerprint is None:
        from haac.drive import sil
        h = hashlib.sha256()
        h.update(Path(sil.build(sil.LIB_PATH)).read_bytes())
        pkg = Path(__file__).resolve().parents[1]
        for rel in ("plant/arm2.py", "plant/rk4.py", "proto/frames.py", "drive/sil.py", "run/runner.py", "run/fast.py",
                    "link/base.py", "link/sil.py", "sim/metrics.py", "run/scenario.py", "jitable.py",
                    "sweep/worker.py", "sweep/spec.py"):
            h.update((pkg / rel).read_bytes())
        _fingerprint = h.hexdigest()[:16]
    return _fingerprint


def worker_name() -> str:
    """The Dask worker's address, or host and pid of a pool worker (for error messages)."""
    try:
        from distributed import get_worker
        return get_worker().address
    except (ImportError, ValueError):
        return f"{os.uname().nodename} pid {os.getpid()}"
