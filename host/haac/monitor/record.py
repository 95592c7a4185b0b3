"""The monitor's recordings: every decoded frame into Parquet, and MDF4 when asammdf is installed.

The Parquet file is one long table, a row per signal of a frame: ``t_s`` (monitor time of its
receipt), ``node``, ``message``, ``signal``, ``value`` (physical). The MDF4 file (the ``mdf``
extra) has a channel group per node and message, a channel per signal named
``n<node>.<message>.<signal>``.
"""

from __future__ import annotations

import importlib.util
import time
from collections.abc import Sequence
from pathlib import Path

Row = tuple[float, int, str, dict[str, float]]


def have_mdf() -> bool:
    """asammdf (the ``mdf`` extra) is installed."""
    return importlib.util.find_spec("asammdf") is not None


def write(rows: Sequence[Row], out: str | Path, stem: str | None = None, mdf: bool | None = None) -> list[Path]:
    """Write a recording into directory `out`.

    Parameters
    ----------
    rows : sequence of (t_s, node, message, {signal: value})
        The frames (`haac.monitor.core.Recorder.stop`).
    out : str or pathlib.Path
        The directory (created if missing).
    stem : str, optional
        The files' name without suffix; by default ``monitor-YYYYmmdd-HHMMSS``.
    mdf : bool, optional
        Also write MDF4; by default when asammdf is installed.

    Returns
    -------
    list of pathlib.Path
        The files written (Parquet first).
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    stem = stem or time.strftime("monitor-%Y%m%d-%H%M%S")
    t, node, message, signal, value = [], [], [], [], []
    for ts, n, m, values in rows:
        for k, x in values.items():
            t.append(ts)
            node.append(n)
            message.append(m)
            signal.append(k)
            value.append(float(x))
    table = pa.table({"t_s": pa.array(t, pa.float64()), "node": pa.array(node, pa.int16()),
                      "message": pa.array(message, pa.string()).dictionary_encode(),
                      "signal": pa.array(signal, pa.string()).dictionary_encode(),
                      "value": pa.array(value, pa.float64())})
    paths = [out / f"{stem}.parquet"]
    pq.write_table(table, paths[0])
    if mdf is None:
        mdf = have_mdf()
    if mdf:
        paths.append(_write_mdf(rows, out / f"{stem}.mf4"))
    return paths


def _write_mdf(rows: Sequence[Row], path: Path) -> Path:
    import numpy as np
    from asammdf import MDF, Signal

    groups: dict[tuple[int, str], list[tuple[float, dict[str, float]]]] = {}
    for ts, n, m, values in rows:
        groups.setdefault((n, m), []).append((ts, values))
    mdf = MDF(version="4.10")
    for (n, m), frames in sorted(groups.items()):
        stamps = np.array([f[0] for f in frames], dtype=np.float64)
        names = list(frames[0][1])
        sigs = [Signal(np.array([f[1].get(k, np.nan) for f in frames], dtype=np.float64), stamps,
                       name=f"n{n}.{m}.{k}") for k in names]
        if sigs:
            mdf.append(sigs, comment=f"node {n} {m}")
    mdf.save(path, overwrite=True)
    return path
