"""Recordings in the formats of CAN loggers and DAQ systems: python-can logs, MDF4, Parquet.

Each reader has the interface of ``haac.vib.readers`` (``blocks()`` of
``Samples``, ``segments``, ``info()``) and its validation; an error names the
file and the 1-based frame (bus logs) or record (tables) where the text
formats name a line.

* ``canlog``: the log formats python-can reads with ``can.LogReader``
  (Vector ASC ``.asc``, Vector BLF ``.blf``, PEAK TRC ``.trc``); every frame
  goes through the same decoder as a candump log (``readers.FrameDecoder``:
  AccelBatch and SegmentInfo through the DBC, sequence numbers checked).
  Extended-id, remote and error frames are not ours and are skipped.
* ``mf4``: ASAM MDF 4 through asammdf, in either layout a logger writes:
  decoded channels ``accel_g`` and ``speed_rpm`` in one channel group, with
  its master time (checked as ``t_s`` is: uniform, increasing), or raw CAN
  bus logging (the ASAM ``CAN_DataFrame`` channel group: ID, IDE,
  DataLength, DataBytes, timestamps), decoded through the DBC as the other
  bus logs. Read in chunks of records: bounded memory.
* ``parquet``: a table with columns ``t_s``, ``accel_g``, ``speed_rpm``
  (numbers, no nulls; others ignored), read in record batches through
  pyarrow, checked as the CSV is.
"""

import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from haac.errors import InputError
from haac.proto.codec import load_db
from haac.vib.readers import (ACCEL_RATE_HZ, NPY_BLOCK_ROWS, REQUIRED_COLUMNS, FrameDecoder, Reader, Samples,
                              StreamValidator, open_regular)

CANLOG_EXTENSIONS = (".asc", ".blf", ".trc")
FRAME_CHUNK = 1 << 17       # frames decoded at once
MDF_CHUNK = 1 << 18         # records read at once
MDF_DECODED = ("accel_g", "speed_rpm")
MDF_RAW = "CAN_DataFrame"


class CanLogReader(Reader):
    """A python-can log (``can.LogReader``: .asc, .blf, .trc) of the drive's bus.

    Parameters
    ----------
    path : str or os.PathLike
        The log; python-can picks its format by the extension.
    fs_hz : float, optional
        The sample rate, Hz (default the DBC's AccelBatch rate).
    speed_step_rpm : float
        Resolution of the speed, rpm: SegmentInfo speeds that round to the same multiple of it
        are one speed.
    dbc_path : str or pathlib.Path, optional
        Another DBC (default the package's).
    """

    FORMAT = "canlog"

    def __init__(self, path: str | os.PathLike[str], fs_hz: float | None = None, speed_step_rpm: float = 0.1,
                 dbc_path: str | Path | None = None) -> None:
        super().__init__(Path(path), fs_hz if fs_hz is not None else ACCEL_RATE_HZ, speed_step_rpm)
        self.fs_source = "--fs" if fs_hz is not None else "DBC AccelBatch rate"
        self.db = load_db(dbc_path)
        self.kind = self.path.suffix.lower().lstrip(".")

    def info(self) -> dict[str, Any]:
        """What the reader knows of the file, with its container."""
        d = super().info()
        d["container"] = self.kind
        return d

    def _messages(self) -> Any:
        import can

        if self.path.suffix.lower() not in CANLOG_EXTENSIONS:
            raise self.error(f"a python-can log needs the extension {', '.join(CANLOG_EXTENSIONS)} "
                             f"(python-can picks the format by it), got {self.path.suffix or 'none'!r}")
        open_regular(self.path).close()
        try:
            reader = can.LogReader(str(self.path))
        except Exception as e:  # noqa: BLE001 - python-can raises various errors for a bad header
            raise self.error(f"not a readable {self.kind.upper()} log: {type(e).__name__}: {e}") from None
        return reader

    def _blocks(self) -> Iterator[Samples]:
        fd = FrameDecoder(self, self.db)
        accel_id, seg_id = fd.accel_id, fd.segment_id
        reader = self._messages()
        n = 0
        it = iter(reader)
        try:
            while True:
                try:
                    msg = next(it)
                except StopIteration:
                    break
                except Exception as e:  # noqa: BLE001 - a corrupt record: python-can's parsers raise anything
                    raise self.error(f"cannot read the {self.kind.upper()} log after frame {n}: "
                                     f"{type(e).__name__}: {e}", n + 1) from None
                n += 1
                if msg.is_extended_id or msg.is_remote_frame or msg.is_error_frame:
                    continue
                fid = msg.arbitration_id
                if fid == accel_id:
                    fd.accel(n, float(msg.timestamp), bytes(msg.data), fd=bool(msg.is_fd))
                elif fid == seg_id and not msg.is_fd:
                    fd.segment_info(n, bytes(msg.data))
                if n % FRAME_CHUNK == 0:
                    block = fd.flush()
                    if block is not None:
                        yield block
        finally:
            stop = getattr(reader, "stop", None)
            if stop:
                stop()
        block = fd.flush()
        if block is not None:
            yield block
        self.bytes_done = self.size_bytes
        fd.finish(n)


def _open_mdf(reader: Reader) -> Any:
    from asammdf import MDF

    open_regular(reader.path).close()
    with open(reader.path, "rb") as f:
        head = f.read(8)
    if not head.startswith(b"MDF"):
        raise reader.error("not an MDF file (no 'MDF' identification block)")
    try:
        return MDF(str(reader.path))
    except Exception as e:  # noqa: BLE001 - asammdf raises many kinds of errors for a damaged file
        raise reader.error(f"not a readable MDF file: {type(e).__name__}: {e}") from None


class MdfReader(Reader):
    """An MDF4 measurement (asammdf): decoded channels accel_g / speed_rpm, or raw CAN bus logging.

    Parameters
    ----------
    path : str or os.PathLike
        The measurement (.mf4).
    fs_hz : float, optional
        The sample rate, Hz (default from the master time, or the DBC's for bus logging).
    speed_step_rpm : float
        Resolution of the speed, rpm.
    dbc_path : str or pathlib.Path, optional
        Another DBC for raw bus logging (default the package's).
    chunk : int
        Records read at once.
    """

    FORMAT = "mf4"

    def __init__(self, path: str | os.PathLike[str], fs_hz: float | None = None, speed_step_rpm: float = 0.1,
                 dbc_path: str | Path | None = None, chunk: int = MDF_CHUNK) -> None:
        super().__init__(Path(path), fs_hz, speed_step_rpm)
        self.fs_given = fs_hz is not None
        self.fs_source = "--fs" if self.fs_given else "master time"
        self.dbc_path = dbc_path
        self.chunk = chunk
        self.layout: str | None = None

    def info(self) -> dict[str, Any]:
        """What the reader knows of the file, with its channel layout."""
        d = super().info()
        d["layout"] = self.layout
        return d

    def _blocks(self) -> Iterator[Samples]:
        mdf = _open_mdf(self)
        try:
            where = {name: mdf.whereis(name) for name in MDF_DECODED}
            if all(where.values()):
                self.layout = "decoded channels"
                yield from self._decoded(mdf, where)
                return
            raw = sorted({g for g, _ in mdf.whereis(f"{MDF_RAW}.ID")})
            if raw:
                self.layout = "CAN bus logging"
                yield from self._raw(mdf, raw)
                return
            names = sorted(n for n in mdf.channels_db if not n.startswith("$"))
            shown = ", ".join(names[:12]) + (", ..." if len(names) > 12 else "")
            missing = [n for n in MDF_DECODED if not where[n]]
            raise self.error(f"no channel{'s' if len(missing) > 1 else ''} {', '.join(missing)} and no "
                             f"{MDF_RAW} bus logging (channels: {shown or 'none'})")
        finally:
            mdf.close()

    def _decoded(self, mdf: Any, where: dict[str, Any]) -> Iterator[Samples]:
        groups = {n: {g for g, _ in w} for n, w in where.items()}
        for n, gs in groups.items():
            if len(gs) > 1:
                raise self.error(f"channel {n} is in {len(gs)} channel groups ({', '.join(map(str, sorted(gs)))}): "
                                 "ambiguous")
        (ga,), (gs,) = groups["accel_g"], groups["speed_rpm"]
        if ga != gs:
            raise self.error(f"accel_g (group {ga}) and speed_rpm (group {gs}) are in different channel groups: "
                             "they need one master time")
        ia = where["accel_g"][0][1]
        isp = where["speed_rpm"][0][1]
        total = int(mdf.groups[ga].channel_group.cycles_nr)
        if total == 0:
            raise self.error("no records")
        val = StreamValidator(self, self.fs_given, True)
        names = {"t_s": "master time", "accel_g": "accel_g", "speed_rpm": "speed_rpm"}
        start = 0
        while start < total:
            k = min(self.chunk, total - start)
            try:
                sa = mdf.get("accel_g", ga, ia, record_offset=start, record_count=k, raw=False)
                ss = mdf.get("speed_rpm", gs, isp, record_offset=start, record_count=k, raw=False)
            except Exception as e:  # noqa: BLE001
                raise self.error(f"cannot read records {start + 1}-{start + k}: {type(e).__name__}: {e}",
                                 start + 1) from None
            a = _numbers(self, sa.samples, "accel_g", start)
            s = _numbers(self, ss.samples, "speed_rpm", start)
            t = np.asarray(sa.timestamps, dtype=np.float64)
            if not (len(a) == len(s) == len(t) == k):
                raise self.error(f"records {start + 1}-{start + k}: channels of different lengths", start + 1)
            seg = val.check(t, a, s, start + 1, names)
            self.n_samples += k
            self.bytes_done = int(self.size_bytes * (start + k) / total)
            yield Samples(a, seg, start + 1)
            start += k
        if self.fs_hz is None:
            raise self.error("too few samples to infer the sample rate from the master time (give --fs)", 1)
        self.range_warnings()

    def _raw(self, mdf: Any, groups: Any) -> Iterator[Samples]:
        nonempty = [g for g in groups if int(mdf.groups[g].channel_group.cycles_nr) > 0]
        if len(nonempty) > 1:
            raise self.error(f"{len(nonempty)} {MDF_RAW} channel groups (several buses?): record the drive's bus "
                             "in one")
        if self.fs_hz is None:
            self.fs_hz = ACCEL_RATE_HZ
            self.fs_source = "DBC AccelBatch rate"
        fd = FrameDecoder(self, load_db(self.dbc_path))
        if not nonempty:
            fd.finish(None)
            return
        g = nonempty[0]
        idx = {}
        for name in ("ID", "IDE", "DataLength", "DataBytes", "EDL"):
            w = [i for gi, i in mdf.whereis(f"{MDF_RAW}.{name}") if gi == g]
            idx[name] = w[0] if w else None
        for need in ("ID", "DataLength", "DataBytes"):
            if idx[need] is None:
                raise self.error(f"{MDF_RAW} group {g} has no {MDF_RAW}.{need} channel")
        total = int(mdf.groups[g].channel_group.cycles_nr)
        accel_id, seg_id = fd.accel_id, fd.segment_id
        start = 0
        while start < total:
            k = min(self.chunk, total - start)

            def get(name: str) -> Any:
                if idx[name] is None:
                    return None
                return mdf.get(f"{MDF_RAW}.{name}", g, idx[name], record_offset=start, record_count=k, raw=True)

            try:
                sid = get("ID")
                ids = np.asarray(sid.samples, dtype=np.int64)
                ts = np.asarray(sid.timestamps, dtype=np.float64)
                ide = get("IDE")
                ext = np.asarray(ide.samples, dtype=bool) if ide is not None else (ids > 0x7FF)
                ids = ids & 0x1FFFFFFF
                dlen = np.asarray(get("DataLength").samples, dtype=np.int64)
                data = np.asarray(get("DataBytes").samples, dtype=np.uint8)
                edl = get("EDL")
                fdf = np.asarray(edl.samples, dtype=bool) if edl is not None else np.zeros(k, dtype=bool)
            except Exception as e:  # noqa: BLE001
                raise self.error(f"cannot read frames {start + 1}-{start + k}: {type(e).__name__}: {e}",
                                 start + 1) from None
            data = data.reshape(k, -1)
            for j in np.flatnonzero(~ext & ((ids == accel_id) | (ids == seg_id))):
                n = start + int(j) + 1
                payload = data[j, :max(0, min(int(dlen[j]), data.shape[1]))].tobytes()
                if ids[j] == accel_id:
                    fd.accel(n, float(ts[j]), payload, fd=bool(fdf[j]))
                elif not fdf[j]:
                    fd.segment_info(n, payload)
            self.bytes_done = int(self.size_bytes * (start + k) / total)
            block = fd.flush()
            if block is not None:
                yield block
            start += k
        fd.finish(total)


def _numbers(reader: Reader, arr: npt.ArrayLike, name: str, start: int) -> npt.NDArray[np.float64]:
    arr = np.asarray(arr)
    if arr.dtype.kind not in "iuf" or arr.ndim != 1:
        raise reader.error(f"channel {name} has dtype {arr.dtype} (shape {arr.shape}): expected real numbers", start + 1)
    return np.ascontiguousarray(arr, dtype=np.float64)


class ParquetReader(Reader):
    """A Parquet table with t_s, accel_g, speed_rpm (pyarrow, record batches).

    Parameters
    ----------
    path : str or os.PathLike
        The table.
    fs_hz : float, optional
        The sample rate, Hz, when the table has no t_s column (checked against t_s if it has).
    speed_step_rpm : float
        Resolution of the speed, rpm.
    batch_rows : int
        Rows per record batch read.
    """

    FORMAT = "parquet"

    def __init__(self, path: str | os.PathLike[str], fs_hz: float | None = None, speed_step_rpm: float = 0.1,
                 batch_rows: int = NPY_BLOCK_ROWS) -> None:
        super().__init__(Path(path), fs_hz, speed_step_rpm)
        self.fs_given = fs_hz is not None
        self.fs_source = "--fs" if self.fs_given else "t_s"
        self.batch_rows = batch_rows

    def _blocks(self) -> Iterator[Samples]:
        import pyarrow as pa
        import pyarrow.parquet as pq

        f = open_regular(self.path)
        with f:
            head = f.read(4)
            if head != b"PAR1":
                raise self.error("not a Parquet file (no 'PAR1' magic)")
            f.seek(0)
            try:
                pf = pq.ParquetFile(f)
            except Exception as e:  # noqa: BLE001 - pyarrow raises ArrowInvalid, OSError, ...
                raise self.error(f"not a readable Parquet file: {type(e).__name__}: {e}") from None
            names = pf.schema_arrow.names
            need = [c for c in REQUIRED_COLUMNS if c != "t_s" or not self.fs_given]
            missing = [c for c in need if c not in names]
            if missing:
                raise self.error(f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                                 f"(columns: {','.join(names)}); need t_s,accel_g,speed_rpm")
            use = [c for c in REQUIRED_COLUMNS if c in names]
            for c in use:
                typ = pf.schema_arrow.field(c).type
                if not (pa.types.is_integer(typ) or pa.types.is_floating(typ)):
                    raise self.error(f"column {c} has type {typ}: expected numbers")
            total = pf.metadata.num_rows
            if total == 0:
                raise self.error("no records")
            val = StreamValidator(self, self.fs_given, "t_s" in use)
            start = 0
            try:
                batches = pf.iter_batches(batch_size=self.batch_rows, columns=use)
                for batch in batches:
                    k = batch.num_rows
                    cols = {}
                    for c in use:
                        col = batch.column(c)
                        if col.null_count:
                            i = int(np.argmax(np.asarray(col.is_null())))
                            raise self.error(f"{c} is null (missing value)", start + i + 1)
                        cols[c] = np.ascontiguousarray(col.to_numpy(zero_copy_only=False), dtype=np.float64)
                    seg = val.check(cols.get("t_s"), cols["accel_g"], cols["speed_rpm"], start + 1,
                                    {c: c for c in REQUIRED_COLUMNS})
                    self.n_samples += k
                    self.bytes_done = int(self.size_bytes * (start + k) / total)
                    yield Samples(cols["accel_g"], seg, start + 1)
                    start += k
            except InputError:
                raise
            except Exception as e:  # noqa: BLE001 - a damaged row group
                raise self.error(f"cannot read the records after {start}: {type(e).__name__}: {e}", start + 1) from None
        if self.fs_hz is None:
            raise self.error("too few samples to infer the sample rate from t_s (give --fs)", 1)
        self.range_warnings()


__all__ = ["CanLogReader", "MdfReader", "ParquetReader", "CANLOG_EXTENSIONS"]
