"""Writing recordings as Parquet (pyarrow) or MDF4 (asammdf), block by block.

A recording is a sequence of blocks ``(t_s, accel_g, speed_rpm[, segment])``
(``synth.Recording.blocks``, or one block of a rig run). Both formats hold
the columns ``haac vib report`` reads back (``haac.vib.formats``):

* Parquet: columns t_s, accel_g, speed_rpm (float64) and segment (int32)
  when given; one row group per block, zstd compression;
* MDF4 (4.10): one channel group with the master time t_s (s) and the
  channels accel_g (g), speed_rpm (rpm) and segment; compressed data blocks.

``write_recording`` writes a rig run's array ``[t_s, accel_g, speed_rpm,
segment]`` in the format of ``haac hil rig --format``. Files are written
where they are asked for: callers write into an ``OutputDir``.
"""

import os
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]

FORMATS = {"parquet": ".parquet", "mf4": ".mf4"}


def _arrays(block: Sequence[Any]) -> tuple[F64, F64, F64, npt.NDArray[np.int32] | None]:
    t, a, s = (np.ascontiguousarray(x, dtype=np.float64) for x in block[:3])
    seg = np.ascontiguousarray(block[3], dtype=np.int32) if len(block) > 3 and block[3] is not None else None
    return t, a, s, seg


def write_parquet(path: str | os.PathLike[str], blocks: Iterable[Sequence[Any]]) -> None:
    """Blocks of (t_s, accel_g, speed_rpm[, segment]) to a Parquet file.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    blocks : iterable of sequence
        (t_s, accel_g, speed_rpm[, segment]) arrays (s, g, rpm), one row group each.

    Raises
    ------
    ValueError
        No blocks.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    writer = None
    try:
        for block in blocks:
            t, a, s, seg = _arrays(block)
            cols: dict[str, npt.NDArray[Any]] = {"t_s": t, "accel_g": a, "speed_rpm": s}
            if seg is not None:
                cols["segment"] = seg
            table = pa.table(cols)
            if writer is None:
                writer = pq.ParquetWriter(str(path), table.schema, compression="zstd")
            writer.write_table(table)
    finally:
        if writer is not None:
            writer.close()
    if writer is None:
        raise ValueError("no samples to write")


def write_mf4(path: str | os.PathLike[str], blocks: Iterable[Sequence[Any]]) -> None:
    """Blocks of (t_s, accel_g, speed_rpm[, segment]) to an MDF4 file (decoded channels).

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    blocks : iterable of sequence
        (t_s, accel_g, speed_rpm[, segment]) arrays (s, g, rpm); t_s is the master time.

    Raises
    ------
    ValueError
        No blocks.
    """
    from asammdf import MDF, Signal

    mdf = MDF(version="4.10")
    first = True
    try:
        for block in blocks:
            t, a, s, seg = _arrays(block)
            if first:
                sigs = [Signal(a, t, name="accel_g", unit="g", comment="circumferential acceleration"),
                        Signal(s, t, name="speed_rpm", unit="rpm", comment="motor speed")]
                if seg is not None:
                    sigs.append(Signal(seg, t, name="segment", comment="constant-speed segment"))
                mdf.append(sigs, comment="haac recording")
                first = False
            else:
                cols = [(a, None), (s, None)] + ([(seg, None)] if seg is not None else [])
                mdf.extend(0, [(t, None), *cols])
        if first:
            raise ValueError("no samples to write")
        mdf.save(str(path), overwrite=True, compression=2)
    finally:
        mdf.close()


def write_recording(path: str | os.PathLike[str], rec: npt.ArrayLike, fmt: str) -> None:
    """A rig run's array [t_s, accel_g, speed_rpm, segment] as ``fmt`` ('parquet' or 'mf4').

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    rec : array_like
        The recording, one row per sample: t_s, accel_g, speed_rpm, segment
        (haac.sim.rig.run_rig).
    fmt : {"parquet", "mf4"}
        The format.
    """
    rec = np.asarray(rec)
    block = (rec[:, 0], rec[:, 1], rec[:, 2], rec[:, 3].astype(np.int32))
    if fmt == "parquet":
        write_parquet(path, [block])
    elif fmt == "mf4":
        write_mf4(path, [block])
    else:
        raise ValueError(f"unknown recording format {fmt!r}")
