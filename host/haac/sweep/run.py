"""A sweep's rows: what identifies the code that made them (the metric columns are
haac.sim.metrics's).

The run itself is haac.sweep.worker.run_one.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path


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
        for rel in ("plant/__init__.py", "plant/base.py", "plant/arm2.py", "plant/rk4.py", "proto/frames.py",
                    "drive/sil.py", "run/base.py", "run/runner.py", "run/fast.py", "link/base.py", "link/sil.py",
                    "sim/metrics.py", "run/scenario.py", "jitable.py", "sweep/worker.py", "sweep/spec.py"):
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
