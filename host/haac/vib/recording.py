"""Opening a recording: its format (``detect_format``, from the extension or the first bytes)
and the reader for it (``open_reader``): haac.vib.readers for CSV, candump logs and NumPy,
haac.vib.formats for python-can's logs, MDF4 and Parquet."""

from __future__ import annotations

import os
from pathlib import Path

from haac.errors import InputError, UsageError
from haac.vib import formats, readers

FORMATS = ("csv", "candump", "npy", "canlog", "mf4", "parquet")
EXTENSIONS = {".csv": "csv", ".npy": "npy", ".log": "candump", ".candump": "candump", ".asc": "canlog",
               ".blf": "canlog", ".trc": "canlog", ".mf4": "mf4", ".mdf": "mf4", ".parquet": "parquet",
               ".pq": "parquet"}


def detect_format(path: str | Path) -> str:
    """The format of `path` from its extension, else from its first bytes.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    """
    p = Path(path)
    fmt = EXTENSIONS.get(p.suffix.lower())
    if fmt:
        return fmt
    with readers.open_regular(p) as f:
        head = f.read(256)
    if head.startswith(b"\x93NUMPY"):
        return "npy"
    if head.startswith(b"MDF"):
        return "mf4"
    if head.startswith(b"PAR1"):
        return "parquet"
    if head.lstrip().startswith(b"("):
        return "candump"
    return "csv"


def open_reader(path: str | Path, fmt: str = "auto", fs_hz: float | None = None, speed_step_rpm: float = 0.1,
                dbc_path: str | Path | None = None) -> readers.Reader:
    """A reader of the recording `path`; a missing or unreadable file is an InputError.

    Parameters
    ----------
    path : str or pathlib.Path
        The recording.
    fmt : str
        Its format, or "auto".
    fs_hz : float, optional
        The sample rate where the file has none.
    speed_step_rpm : float
        Resolution of the speed.
    dbc_path : str or pathlib.Path, optional
        Another DBC for candump logs.
    """
    if not os.path.isfile(path):
        raise InputError(str(path), "no such file" if not os.path.exists(path) else "not a regular file")
    if not os.access(path, os.R_OK):
        raise InputError(str(path), "not readable")
    if fmt == "auto":
        fmt = detect_format(path)
    if fmt == "csv":
        return readers.CsvReader(path, fs_hz, speed_step_rpm)
    if fmt == "npy":
        return readers.NpyReader(path, fs_hz, speed_step_rpm)
    if fmt == "candump":
        return readers.CandumpReader(path, fs_hz, speed_step_rpm, dbc_path)
    if fmt in ("canlog", "mf4", "parquet"):
        if fmt == "canlog":
            return formats.CanLogReader(path, fs_hz, speed_step_rpm, dbc_path)
        if fmt == "mf4":
            return formats.MdfReader(path, fs_hz, speed_step_rpm, dbc_path)
        return formats.ParquetReader(path, fs_hz, speed_step_rpm)
    raise UsageError(f"unknown input format {fmt!r} ({', '.join(FORMATS)})")
