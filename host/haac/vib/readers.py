"""Chunked readers of accelerometer recordings, with input validation.

One interface for every format: ``haac.vib.recording.open_reader(path, ...)``
returns a reader (a ``Reader``) whose ``blocks()`` yields ``Samples`` (a few hundred thousand samples at a
time, never the whole file) and whose ``segments`` maps each segment id to
its ``SegmentMeta`` (speed, first line, controller). This module has the
text and NumPy formats and the CAN frame decoder (``FrameDecoder``) that
every bus log goes through; ``haac.vib.formats`` has python-can's logs
(.asc, .blf, .trc), MDF4 and Parquet.

* ``csv``: a header line (optionally preceded by ``#`` comment lines), then
  rows with at least the columns ``t_s``, ``accel_g`` and ``speed_rpm`` in any
  order; other columns are ignored. ``t_s`` may be absent when ``fs_hz`` is
  given. Parsed in chunks of ``chunk_bytes`` with ``numpy.loadtxt``.
* ``candump``: a can-utils / python-can log, ``(1700000000.123456) vcan0
  140#...`` lines. AccelBatch frames (three samples each, Seq = index of the
  first) are decoded with the bit layout, scale and sign the DBC gives
  (cantools); SegmentInfo frames (decoded by cantools) give the motor speed
  of all samples after them. The sample rate is ``fs_hz`` or 800 Hz (the
  AccelBatch rate of the DBC); frame timestamps are reception times (in
  lock-step HIL not even real time) and are only checked to be
  non-decreasing.
* ``npy``: a structured NumPy array with fields named like the CSV columns,
  read in blocks of records (the fast path: no text parsing).

Every error is an ``InputError`` naming the file and the line (for ``npy``
the 1-based record number): missing columns, unparsable or short rows, empty
lines, NaN/inf, time that does not increase or is not uniform, samples with
an unknown speed (NaN, negative, or before the first SegmentInfo), lost or
reordered AccelBatch frames.

Hostile input (all errors, exit status 2, one line):

* binary files: gzip/zip/PNG/npy/UTF-16 recognised by their first bytes and
  named ("gzip-compressed data: decompress it first"), other binary data by
  NUL bytes or non-UTF-8 text in the header; a first line longer than
  ``MAX_LINE_BYTES`` (no line end: not a text recording) is rejected before it
  is read into memory, and so is any longer line;
* a CSV whose last line has no line end: the file was cut off in the middle of
  a row (a cut-off number still parses, so this is the only way to see it).
  A file cut exactly at a line end cannot be told from a shorter recording;
  it fails only when its last segment is then too short for the filter;
* implausible magnitudes: ``|accel_g| > ACCEL_LIMIT_G`` (1000 g: raw ADC
  counts or a unit like mm/s^2, and values whose squares would overflow),
  ``speed_rpm > SPEED_LIMIT_RPM`` (100000 rpm);
* a file that is replaced by a FIFO or a device, deleted, or unreadable
  between the command line check and the reading: opened without blocking and
  checked to be a regular file; read errors name the file.

Suspicious units are warnings (``Reader.warnings``, printed by ``haac vib
report`` and written into the report), not errors, because the values are
possible: acceleration beyond ``ACCEL_RANGE_G`` (+-2.048 g, the range of the
drive's accelerometer in the DBC's AccelBatch: m/s^2 instead of g gives 9.8
times larger values) and, in ``haac.vib.segments``, speeds whose rotation
frequency is below the high-pass cutoff (rad/s instead of rpm gives 9.5 times
smaller values). An acceleration in m/s^2 whose values stay within +-2.048
is not detectable (0.2 m/s^2 is as plausible as 0.2 g).
"""

import fcntl
import io
import math
import os
import stat
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO, ClassVar

import numpy as np
import numpy.typing as npt

from haac.proto.frames import ACCEL_NO_SAMPLE  # an AccelBatch slot without a sample
from haac.errors import InputError, UsageError
from haac.proto.codec import DBC_PATH, load_db

ACCEL_RATE_HZ = 800.0  # AccelBatch sample rate (DBC comment of message 0x140)
ACCEL_MSG = "AccelBatch"
SEGMENT_MSG = "SegmentInfo"
REQUIRED_COLUMNS = ("t_s", "accel_g", "speed_rpm")
F64 = npt.NDArray[np.float64]
CHUNK_BYTES = 8 << 20
NPY_BLOCK_ROWS = 1 << 18
TIME_TOL = 0.1        # each step within 10 % of 1/fs
RATE_TOL = 0.005      # elapsed time within 0.5 % (+2 samples) of n/fs
SPEED_TOL_RPM_MIN = 1e-9
ACCEL_LIMIT_G = 1000.0      # |accel_g| above: an error (not an acceleration in g)
ACCEL_RANGE_G = 2.048       # +-32768 x 6.25e-5 g: the drive's accelerometer (AccelBatch S0..S2 in the DBC)
SPEED_LIMIT_RPM = 100000.0  # speed_rpm above: an error (not a motor speed in rpm)
MAX_LINE_BYTES = 1 << 20    # a longer line is not a recording

_MAGIC = (
    (b"\x1f\x8b", "gzip-compressed data (decompress it first, e.g. with gunzip)"),
    (b"PK\x03\x04", "a ZIP archive (an .xlsx workbook? export it as CSV)"),
    (b"\x89PNG\r\n\x1a\n", "a PNG image"),
    (b"\x93NUMPY", "a NumPy .npy file (give it the .npy extension or use --format npy)"),
    (b"\xff\xfe", "UTF-16 text (save it as UTF-8)"),
    (b"\xfe\xff", "UTF-16 text (save it as UTF-8)"),
    (b"%PDF-", "a PDF document"),
    (b"PAR1", "a Parquet file (give it the .parquet extension or use --format parquet)"),
    (b"MDF     ", "an MDF measurement (give it the .mf4 extension or use --format mf4)"),
    (b"LOGG", "a Vector BLF log (give it the .blf extension or use --format canlog)"),
    (b"\x7fELF", "an executable"),
)


def sniff_binary(head: bytes) -> str | None:
    """What a file that starts with ``head`` is, if it is recognisably not text; else None."""
    for magic, what in _MAGIC:
        if head.startswith(magic):
            return what
    first = head.split(b"\n", 1)[0]
    if b"\0" in first:
        return "binary data (NUL bytes in the first line)"
    return None


def open_regular(path: str | os.PathLike[str]) -> BinaryIO:
    """Open ``path`` for reading without blocking on a FIFO and check it is a regular file.

    The command line check (``haac.vib.recording.open_reader``) and the reading happen at different
    times; in between the file may be deleted, replaced by a FIFO or a device, or
    made unreadable: each is an ``InputError`` here, never a hang or a traceback.
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        raise InputError(str(path), f"cannot read: {e.strerror or e}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise InputError(str(path), "not a regular file")
        fcntl.fcntl(fd, fcntl.F_SETFL, fcntl.fcntl(fd, fcntl.F_GETFL) & ~os.O_NONBLOCK)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def default_dbc_path() -> Path:
    """The package's DBC (haac.proto.DBC_PATH: firmware/proto/haac.dbc, as package data)."""
    return DBC_PATH


@dataclass
class SegmentMeta:
    """One constant-speed segment of one file."""

    seg: int
    speed_key: int          # speed in units of the speed step
    speed_rpm: float
    line: int               # first line (record) of the segment
    controller: str | None = None
    segment_no: int | None = None   # SegmentInfo.Segment (candump only)


@dataclass
class Samples:
    """A block of consecutive samples of one file."""

    accel_g: np.ndarray      # float64
    seg: np.ndarray          # int64 segment id per sample (non-decreasing)
    first_line: int          # line of sample 0 (CSV/npy: sample i is on first_line + i)
    lines: np.ndarray | None = None  # per-sample line (candump: three samples per line)

    def line(self, i: int) -> int:
        """The file line of sample `i`.

        Parameters
        ----------
        i : int
            Index in the block.
        """
        return int(self.lines[i]) if self.lines is not None else self.first_line + int(i)


@dataclass
class Reader:
    """A recording being read: its segments, sample rate and warnings, filled in as `blocks` reads
    (the base of each format's reader; haac.vib.recording.open_reader gives the right one)."""

    FORMAT: ClassVar[str]  # the format's name (haac.vib.recording.FORMATS)
    path: Path
    fs_hz: float | None = None
    speed_step_rpm: float = 0.1
    segments: dict = field(default_factory=dict)
    bytes_done: int = 0
    n_samples: int = 0
    fs_source: str = ""
    controllers: list = field(default_factory=list)
    info_extra: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    peak_accel_g: float = 0.0
    peak_line: int | None = None

    @property
    def size_bytes(self) -> int:
        """The file's size now (0 if it is gone): the progress bar's total."""
        try:
            return os.path.getsize(self.path)
        except OSError:
            return 0

    def error(self, message: str, line: int | None = None) -> InputError:
        """The InputError of this file, for the caller to raise.

        Parameters
        ----------
        message : str
            What is wrong.
        line : int, optional
            The file's line (record) it is on.
        """
        return InputError(str(self.path), message, line=line)

    def blocks(self) -> Iterator[Samples]:
        """The samples, block by block; read errors (EIO, a vanished file) become ``InputError``."""
        try:
            yield from self._blocks()
        except OSError as e:
            raise self.error(f"cannot read: {e.strerror or e}") from None

    def _blocks(self) -> Iterator[Samples]:
        """The format's reading (each reader's own)."""
        raise NotImplementedError

    def range_warnings(self) -> None:
        """Warnings about the units after a complete read (CSV and npy: the DBC bounds candump values)."""
        if self.peak_accel_g > ACCEL_RANGE_G:
            where = f"{self.path}:{self.peak_line}" if self.peak_line is not None else str(self.path)
            self.warnings.append(
                f"{where}: |accel_g| reaches {self.peak_accel_g:.4g}, beyond the +-{ACCEL_RANGE_G:g} g range of "
                "the drive's accelerometer (DBC AccelBatch): is accel_g really in g? (m/s^2 gives 9.8 times "
                "larger values)")

    def info(self) -> dict[str, Any]:
        """The file's entry in the report: format, sample rate and its source, samples, the format's extras."""
        d = {"format": self.FORMAT, "fs_hz": self.fs_hz, "fs_source": self.fs_source, "n_samples": self.n_samples}
        d.update(self.info_extra)
        return d


class StreamValidator:
    """Checks shared by the CSV and npy readers (time base, NaN, speed), chunk by chunk.

    Parameters
    ----------
    reader : Reader
        The file's reader: its errors, sample rate, segments and peak are the validator's.
    fs_given : bool
        The sample rate was given (--fs): t_s, if any, is checked against it instead of
        setting it.
    has_time : bool
        The file has a t_s column.
    """

    def __init__(self, reader: Reader, fs_given: bool, has_time: bool) -> None:
        self.r = reader
        self.fs_given = fs_given
        self.has_time = has_time
        self.t_prev: float | None = None
        self.t0: float | None = None
        self.n = 0
        self.key_prev: Any = None
        self.seg = -1
        self.rate_checked = False

    def check(self, t: F64 | None, a: F64, s: F64, first_line: int,
              names: Mapping[str, str]) -> npt.NDArray[np.int64]:
        """Validate one block; return the int64 segment id array.

        Parameters
        ----------
        t : numpy.ndarray or None
            The block's t_s, s (None when the file has none).
        a : numpy.ndarray
            Its accel_g, g.
        s : numpy.ndarray
            Its speed_rpm, rpm.
        first_line : int
            The file's line (record) of the block's first sample, for the errors.
        names : mapping of str to str
            The file's names of t_s, accel_g and speed_rpm, for the errors.

        Raises
        ------
        InputError
            The first bad sample of the block: NaN, an implausible value, time not uniform.
        """
        r = self.r
        n = len(a)
        bad = []  # (index, message)
        fin = np.isfinite(a)
        if not fin.all():
            i = int(np.argmin(fin))
            bad.append((i, f"{names['accel_g']} is {float(a[i])!r}: NaN/inf acceleration"))
        else:
            hi, lo = float(a.max()), float(a.min())  # two reductions, no temporary array
            peak = max(hi, -lo)
            if peak > ACCEL_LIMIT_G:
                i = int(np.argmax(np.abs(a) > ACCEL_LIMIT_G))
                bad.append((i, f"{names['accel_g']} = {float(a[i])!r}: implausible acceleration (|accel_g| > "
                               f"{ACCEL_LIMIT_G:g} g): not in g? (raw counts, mm/s^2, ...)"))
            elif peak > r.peak_accel_g:
                r.peak_accel_g = peak
                r.peak_line = first_line + int(np.argmax(a) if hi >= -lo else np.argmin(a))
        sok = np.isfinite(s) & (s >= 0)
        if not sok.all():
            i = int(np.argmin(sok))
            bad.append((i, f"unknown speed: {names['speed_rpm']} = {float(s[i])!r} (must be a finite number >= 0)"))
        elif float(s.max()) > SPEED_LIMIT_RPM:
            i = int(np.argmax(s > SPEED_LIMIT_RPM))
            bad.append((i, f"{names['speed_rpm']} = {float(s[i])!r}: implausible motor speed (> "
                           f"{SPEED_LIMIT_RPM:g} rpm): not in rpm?"))
        if self.has_time:
            assert t is not None  # the readers pass t_s when the file has it
            tf = np.isfinite(t)
            if not tf.all():
                i = int(np.argmin(tf))
                bad.append((i, f"{names['t_s']} is {float(t[i])!r}: NaN/inf time"))
            else:
                self._check_time(t, bad, first_line)
        if bad:
            i, msg = min(bad, key=lambda b: b[0])
            raise r.error(msg, first_line + i)
        key = np.rint(s / r.speed_step_rpm).astype(np.int64)
        prev = self.key_prev if self.key_prev is not None else key[0] - 1
        change = np.empty(n, dtype=bool)
        change[0] = key[0] != prev
        np.not_equal(key[1:], key[:-1], out=change[1:])
        starts = np.flatnonzero(change)
        for j in starts:
            self.seg += 1
            k = int(key[j])
            r.segments[self.seg] = SegmentMeta(self.seg, k, k * r.speed_step_rpm, first_line + int(j))
        seg = np.cumsum(change, dtype=np.int64)
        seg += self.seg - int(seg[-1])
        self.key_prev = key[-1]
        self.n += n
        return seg

    def _check_time(self, t: F64, bad: list[tuple[int, str]], first_line: int) -> None:
        r = self.r
        if self.t_prev is not None:
            tt = np.concatenate(([self.t_prev], t))
            off = 1  # d[j] is the step into sample j of this block
        else:
            tt = t
            off = 0
            self.t0 = float(t[0])
        d = np.diff(tt)
        self.t_prev = float(t[-1])
        if len(d) == 0:
            return  # a single sample so far
        nonpos = d <= 0
        if nonpos.any():
            j = int(np.argmax(nonpos))
            bad.append((j + 1 - off, f"time does not increase: t_s = {float(tt[j + 1])!r} after {float(tt[j])!r}"))
            return
        if not self.rate_checked:
            # Rate from the span of the first block (robust to t_s printed with few
            # decimals, unlike the median step); snapped to a whole number of Hz
            # when within 1e-4 of it, so 800 Hz is reported as 800, not 800.0064.
            head = d[:10000]
            med = float(np.median(head))
            if np.all(np.abs(head / med - 1.0) <= 0.25):
                rate = len(head) / float(np.sum(head))
            else:
                rate = 1.0 / med  # an outlier step: the check below names it
            if r.fs_hz is None:
                whole = round(rate)
                r.fs_hz = float(whole) if whole > 0 and abs(rate / whole - 1) < 1e-4 else float(f"{rate:.9g}")
            elif abs(rate / r.fs_hz - 1.0) > 0.01:
                bad.append((1 - off, f"t_s steps of {1 / rate:.6g} s imply {rate:.6g} Hz, but --fs is {r.fs_hz:g} Hz"))
                return
            self.rate_checked = True
        fs = r.fs_hz
        assert fs is not None and self.t0 is not None  # both set by the first block
        dev = np.abs(d * fs - 1.0) > TIME_TOL
        if dev.any():
            j = int(np.argmax(dev))
            bad.append((j + 1 - off, f"non-uniform time: step {d[j]:.6g} s after t_s = {float(tt[j])!r}, "
                                     f"expected {1 / fs:.6g} s (fs = {fs:.6g} Hz)"))
            return
        n_el = self.n + len(t) - 1  # steps since the first sample
        el = (float(t[-1]) - self.t0) * fs
        if abs(el - n_el) > RATE_TOL * n_el + 2:
            bad.append((len(t) - 1, f"sample rate drifts: {n_el} steps span {float(t[-1]) - self.t0:.6g} s, "
                                    f"expected {n_el / fs:.6g} s at {fs:.6g} Hz"))


class CsvReader(Reader):
    """Samples from a CSV file (accel_g, optional speed), read in chunks.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    fs_hz : float, optional
        The sample rate when the file has no time column.
    speed_step_rpm : float
        Resolution of the speed.
    chunk_bytes : int
        Bytes per read.
    """
    FORMAT = "csv"

    def __init__(self, path: str | os.PathLike[str], fs_hz: float | None = None, speed_step_rpm: float = 0.1,
                 chunk_bytes: int = CHUNK_BYTES) -> None:
        super().__init__(Path(path), fs_hz, speed_step_rpm)
        self.chunk_bytes = chunk_bytes
        self.fs_given = fs_hz is not None
        self.fs_source = "--fs" if self.fs_given else "t_s"

    def _header(self, f: BinaryIO) -> tuple[list[str], int]:
        head = f.read(4096)
        f.seek(0)
        what = sniff_binary(head)
        if what:
            raise self.error(f"not a CSV text file: {what}", 1)
        line_no = 0
        while True:
            raw = f.readline(MAX_LINE_BYTES + 1)
            if not raw:
                raise self.error("empty file: no header line", line_no + 1 if line_no else None)
            line_no += 1
            self.bytes_done += len(raw)
            if b"\r" in raw.rstrip(b"\r\n"):
                raise self.error("line ends are CR only (old Mac text format): convert them to LF or CRLF", line_no)
            if len(raw) > MAX_LINE_BYTES:
                raise self.error(f"line longer than {MAX_LINE_BYTES} bytes: not a CSV recording", line_no)
            if line_no == 1 and raw.startswith(b"\xef\xbb\xbf"):
                raw = raw[3:]  # UTF-8 byte order mark (spreadsheet exports)
            text = raw.strip()
            if not text or text.startswith(b"#"):
                continue
            try:
                cols = [c.strip() for c in text.decode("utf-8").split(",")]
            except UnicodeDecodeError:
                raise self.error("header is not UTF-8 text (binary data, or another encoding: save it as UTF-8)",
                                 line_no) from None
            return cols, line_no

    @staticmethod
    def _show(cols: Sequence[str], limit: int = 120) -> str:
        h = ",".join(cols)
        return h if len(h) <= limit else h[:limit] + "..."

    def _blocks(self) -> Iterator[Samples]:
        with open_regular(self.path) as f:
            cols, header_line = self._header(f)
            index = {}
            for i, c in enumerate(cols):
                if c in index:
                    raise self.error(f"duplicate column {c!r} in the header", header_line)
                index[c] = i
            need = [c for c in REQUIRED_COLUMNS if c != "t_s" or not self.fs_given]
            missing = [c for c in need if c not in index]
            if missing:
                hint = ""
                if len(cols) == 1:
                    for d, name in ((";", "';'"), ("\t", "tabs"), ("|", "'|'"), (" ", "spaces")):
                        if d in cols[0]:
                            hint = f"; the delimiter must be ',', this header is separated by {name}"
                            break
                raise self.error(f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                                 f"(header: {self._show(cols)}); need t_s,accel_g,speed_rpm"
                                 + ("" if self.fs_given else " (t_s may be left out with --fs)") + hint, header_line)
            has_time = "t_s" in index
            use = [c for c in REQUIRED_COLUMNS if c in index]
            usecols = tuple(index[c] for c in use)
            val = StreamValidator(self, self.fs_given, has_time)
            names = {c: c for c in REQUIRED_COLUMNS}
            line = header_line + 1
            leftover = b""
            eof = False
            while not eof:
                data = f.read(self.chunk_bytes)
                self.bytes_done += len(data)
                if not data:
                    eof = True
                    if not leftover.strip():
                        break
                    if not leftover.lstrip(b" \t").startswith((b"\n", b"\r")):
                        # By construction the leftover at the end holds no line end after its text.
                        raise self.error("the last line has no line end: the file is cut off in the middle of a row "
                                         "(truncated?); if the row is complete, add a newline", line)
                    chunk = leftover.rstrip(b"\r\n\t ") + b"\n"  # blank lines, then text: named by the parser
                    leftover = b""
                else:
                    buf = leftover + data
                    cut = buf.rfind(b"\n")
                    if cut < 0:
                        leftover = buf
                        if len(leftover) > MAX_LINE_BYTES:
                            raise self.error(f"line longer than {MAX_LINE_BYTES} bytes: not a CSV recording", line)
                        continue
                    chunk, leftover = buf[: cut + 1], buf[cut + 1:]
                    # Blank lines are allowed only at the very end: hold trailing
                    # ones back; if data follows, the next chunk starts with them.
                    body_end = len(chunk.rstrip(b"\r\n\t "))
                    if body_end == 0:
                        leftover = chunk + leftover
                        continue
                    nl = chunk.find(b"\n", body_end)
                    chunk, leftover = chunk[: nl + 1], chunk[nl + 1:] + leftover
                arr = self._parse(chunk, usecols, use, cols, line)
                nrow = arr.shape[0]
                if nrow == 0:
                    continue
                t = arr[:, use.index("t_s")] if has_time else None
                a = np.ascontiguousarray(arr[:, use.index("accel_g")])
                s = arr[:, use.index("speed_rpm")]
                seg = val.check(t, a, s, line, names)
                self.n_samples += nrow
                yield Samples(a, seg, line)
                line += nrow
            if self.n_samples == 0:
                raise self.error("no data rows after the header", header_line)
            if self.fs_hz is None:
                raise self.error("too few samples to infer the sample rate from t_s (give --fs)", header_line + 1)
            self.range_warnings()

    def _parse(self, chunk: bytes, usecols: Sequence[int], use: Any, cols: Sequence[str], line: int) -> F64:
        if b"\r" in chunk:
            chunk = chunk.replace(b"\r", b"")
        expected = chunk.count(b"\n")
        blank = chunk.startswith(b"\n") or b"\n\n" in chunk
        arr = None
        if not blank:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    arr = np.loadtxt(io.BytesIO(chunk), delimiter=",", comments=None, usecols=usecols,
                                     dtype=np.float64, ndmin=2)
            except ValueError:
                arr = None
        if arr is None or arr.shape[0] != expected:
            self._find_bad_line(chunk, usecols, use, cols, line)
            raise self.error("cannot parse this chunk (no single bad line found)", line)
        return arr

    def _find_bad_line(self, chunk: bytes, usecols: Sequence[int], use: Any, cols: Sequence[str],
                       line: int) -> None:
        """Slow path after a parse failure: name the first bad line and why."""
        need = max(usecols) + 1
        header = [c.encode("utf-8") for c in cols]
        for k, raw in enumerate(chunk.split(b"\n")[:-1]):
            if not raw.strip():
                raise self.error("empty line", line + k)
            fields = raw.split(b",")
            if [x.strip() for x in fields] == header:
                raise self.error("the header line again (files concatenated?)", line + k)
            if len(fields) < need:
                raise self.error(f"row has {len(fields)} field{'s' if len(fields) != 1 else ''}, "
                                 f"the header has {len(cols)}", line + k)
            for name, ci in zip(use, usecols):
                try:
                    float(fields[ci])
                except ValueError:
                    txt = fields[ci].decode("utf-8", "replace").strip()
                    if name == "speed_rpm" and not txt:
                        raise self.error("unknown speed: speed_rpm is empty", line + k) from None
                    if len(txt) > 40:
                        txt = txt[:40] + "..."
                    raise self.error(f"cannot parse {txt!r} as a number in column {name}", line + k) from None


class NpyReader(Reader):
    """Samples from a .npy array, read in blocks of rows.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    fs_hz : float, optional
        The sample rate.
    speed_step_rpm : float
        Resolution of the speed.
    block_rows : int
        Rows per read.
    """
    FORMAT = "npy"

    def __init__(self, path: str | os.PathLike[str], fs_hz: float | None = None, speed_step_rpm: float = 0.1,
                 block_rows: int = NPY_BLOCK_ROWS) -> None:
        super().__init__(Path(path), fs_hz, speed_step_rpm)
        self.block_rows = block_rows
        self.fs_given = fs_hz is not None
        self.fs_source = "--fs" if self.fs_given else "t_s"

    def _open(self) -> tuple[BinaryIO, Any, int]:
        """(file positioned at the data, dtype, record count) from the .npy header (no memory map:
        mapped pages would count as resident memory for the whole file)."""
        f = open_regular(self.path)
        try:
            head = f.read(8)
            f.seek(0)
            if not head:
                raise self.error("empty file")
            if not head.startswith(b"\x93NUMPY"):
                what = sniff_binary(head)
                if what is None and head and all(32 <= b < 127 or b in b"\t\r\n" for b in head):
                    what = "text (a CSV recording? give it the .csv extension or use --format csv)"
                raise self.error("not a .npy file" + (f": {what}" if what else " (no NumPy magic string)"))
            try:
                version = np.lib.format.read_magic(f)
                if version == (1, 0):
                    shape, fortran, dtype = np.lib.format.read_array_header_1_0(f)
                elif version in ((2, 0), (3, 0)):
                    shape, fortran, dtype = np.lib.format.read_array_header_2_0(f)
                else:
                    raise ValueError(f"unsupported .npy version {version}")
            except Exception as e:  # noqa: BLE001 - ValueError, SyntaxError, tokenize errors of a bad header
                raise self.error(f"not a readable .npy file: {type(e).__name__}: {e}") from None
            if dtype.names is None or len(shape) != 1 or dtype.hasobject:
                raise self.error("expected a 1-D structured array with fields t_s, accel_g, speed_rpm "
                                 f"(got dtype {dtype}, shape {shape})")
        except BaseException:
            f.close()
            raise
        return f, dtype, shape[0]

    def _blocks(self) -> Iterator[Samples]:
        f, dtype, total = self._open()
        with f:
            names = dtype.names
            need = [c for c in REQUIRED_COLUMNS if c != "t_s" or not self.fs_given]
            missing = [c for c in need if c not in names]
            if missing:
                raise self.error(f"missing field{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                                 f"(fields: {','.join(names)})")
            for c in REQUIRED_COLUMNS:
                if c in names:
                    ft = dtype.fields[c][0]
                    if ft.shape != () or ft.kind not in "iuf":
                        raise self.error(f"field {c} has dtype {ft}: expected a real number (int or float)")
            has_time = "t_s" in names
            val = StreamValidator(self, self.fs_given, has_time)
            if total == 0:
                raise self.error("no records")
            start = 0
            while start < total:
                k = min(self.block_rows, total - start)
                part = np.fromfile(f, dtype=dtype, count=k)
                if len(part) < k:
                    raise self.error(f"file ends after {start + len(part)} of {total} records", start + len(part) + 1)
                a = np.ascontiguousarray(part["accel_g"], dtype=np.float64)
                s = np.asarray(part["speed_rpm"], dtype=np.float64)
                t = np.asarray(part["t_s"], dtype=np.float64) if has_time else None
                seg = val.check(t, a, s, start + 1, {c: c for c in REQUIRED_COLUMNS})
                self.n_samples += k
                self.bytes_done += k * dtype.itemsize
                yield Samples(a, seg, start + 1)
                start += k
        if self.fs_hz is None:
            raise self.error("too few samples to infer the sample rate from t_s (give --fs)", 1)
        self.range_warnings()


class BatchDecoder:
    """Vectorised decoding of AccelBatch payloads with the DBC's bit layout.

    Every signal of the message must be little-endian (Intel) and integer;
    the layout (start bit, length, sign, scale, offset) comes from the DBC.
    """

    def __init__(self, db: Any) -> None:
        self.msg = db.get_message_by_name(ACCEL_MSG)
        self.frame_id = self.msg.frame_id
        self.length = self.msg.length
        self.fields = {}
        for sig in self.msg.signals:
            if sig.byte_order != "little_endian" or sig.is_float or self.length > 8:
                raise UsageError(f"{ACCEL_MSG}.{sig.name}: only little-endian integer signals in <= 8 bytes "
                                 "are supported by the vectorised decoder")
            self.fields[sig.name] = (sig.start, sig.length, sig.is_signed, float(sig.scale), float(sig.offset))
        for name in ("Seq", "S0", "S1", "S2"):
            if name not in self.fields:
                raise UsageError(f"{ACCEL_MSG} has no signal {name} in the DBC")
        self.seq_modulo = 1 << self.fields["Seq"][1]
        self.samples_per_frame = 3

    def raw(self, payload: npt.NDArray[np.uint64], name: str) -> npt.NDArray[Any]:
        """The raw values of signal `name` in 64-bit payloads.

        Parameters
        ----------
        payload : numpy.ndarray
            uint64 payloads.
        name : str
            The signal.
        """
        start, length, signed, _, _ = self.fields[name]
        v = (payload >> np.uint64(start)) & np.uint64((1 << length) - 1)
        v = v.astype(np.int64)
        if signed:
            v = np.where(v >= (1 << (length - 1)), v - (1 << length), v)
        return v

    def value(self, payload: npt.NDArray[np.uint64], name: str) -> npt.NDArray[Any]:
        """The physical values of signal `name` (raw * scale + offset).

        Parameters
        ----------
        payload : numpy.ndarray
            uint64 payloads.
        name : str
            The signal.
        """
        _, _, _, scale, offset = self.fields[name]
        return self.raw(payload, name) * scale + offset

    def decode(self, hexdata: str) -> tuple[npt.NDArray[Any], npt.NDArray[Any]]:
        """hexdata: one ASCII string of concatenated 8-byte payloads -> (seq, samples[n, 3])."""
        return self.decode_bytes(bytes.fromhex(hexdata))

    def decode_bytes(self, b: bytes, raw: bool = False) -> tuple[npt.NDArray[Any], npt.NDArray[Any]]:
        """Concatenated payloads -> (seq, samples[n, 3]).

        Parameters
        ----------
        b : bytes
            Payloads of the message's length, one after the other.
        raw : bool
            The samples raw (int64) instead of in g.
        """
        pad = np.zeros(len(b) // self.length * 8, dtype=np.uint8).reshape(-1, 8)
        pad[:, : self.length] = np.frombuffer(b, dtype=np.uint8).reshape(-1, self.length)
        payload = pad.view("<u8").ravel()
        seq = self.raw(payload, "Seq")
        get = self.raw if raw else self.value
        s = np.stack([get(payload, n) for n in ("S0", "S1", "S2")], axis=1)
        return seq, s


class FrameDecoder:
    """AccelBatch and SegmentInfo frames, in bus order, to ``Samples`` (shared by every bus-log format).

    A format's reader parses its own container (candump text, python-can's
    log formats, MDF4 bus logging) and hands each frame of the protocol to
    ``accel`` or ``segment_info`` with its position (line or record number)
    and timestamp; ``flush`` decodes what was collected in one vectorised step
    and checks the sequence numbers; ``finish`` after the last frame. Errors
    name the position, as the candump reader always did.

    Parameters
    ----------
    reader : Reader
        The log's reader: its errors, speed step and segments are the decoder's.
    db : cantools.database.can.Database
        The CAN database of AccelBatch and SegmentInfo.
    hex_payloads : bool
        `accel` gets payloads as ASCII hex (candump), decoded in one go in `flush`.
    """

    def __init__(self, reader: Reader, db: Any, hex_payloads: bool = False) -> None:
        self.r = reader
        self.dec = BatchDecoder(db)
        self.seg_msg = db.get_message_by_name(SEGMENT_MSG)
        self.controller_names = self.seg_msg.get_signal_by_name("Controller").choices or {}
        self.accel_id = self.dec.frame_id
        self.segment_id = self.seg_msg.frame_id
        self.hex = hex_payloads  # candump: payloads as ASCII hex, decoded in one go
        self.cur: tuple[int, int] | None = None  # (speed_key, segment_no)
        self.seg = -1
        self.controller: str | None = None
        self.last_seq: int | None = None
        self.partial_line: int | None = None  # the line of a batch with empty slots: the stream must end there
        self.last_ts: float | None = None
        self.first_ts: float | None = None
        self.n_frames = 0
        self.last_line: int | None = None
        self._data: list[Any] = []
        self._lines: list[int] = []
        self._segs: list[int] = []

    def _err(self, msg: str, line: int | None) -> InputError:
        return self.r.error(msg, line)

    def accel(self, line: int, ts: float, data: bytes | str, fd: bool = False, ts_text: str | None = None) -> None:
        """One AccelBatch frame.

        Parameters
        ----------
        line : int
            Its position in the log (line or record number), for the errors.
        ts : float
            Its timestamp, s.
        data : bytes or str
            Its payload (bytes, or ASCII hex with ``hex_payloads``).
        fd : bool
            It is a CAN FD frame (refused).
        ts_text : str, optional
            The timestamp as the log writes it, for the errors.
        """
        if fd:
            raise self._err(f"{ACCEL_MSG} as a CAN FD frame", line)
        n = len(data) // 2 if self.hex else len(data)
        if n != self.dec.length or (self.hex and len(data) % 2):
            raise self._err(f"{ACCEL_MSG} with {n} data bytes, the DBC says {self.dec.length}", line)
        if self.cur is None:
            raise self._err(f"unknown speed: {ACCEL_MSG} before the first {SEGMENT_MSG}", line)
        if not math.isfinite(ts):
            raise self._err(f"bad timestamp {ts_text if ts_text is not None else repr(ts)}", line)
        if self.last_ts is not None and ts < self.last_ts:
            raise self._err(f"time does not increase: timestamp {ts:.6f} after {self.last_ts:.6f}", line)
        self.last_ts = ts
        if self.first_ts is None:
            self.first_ts = ts
        self._data.append(data)
        self._lines.append(line)
        self._segs.append(self.seg)

    def segment_info(self, line: int, payload: bytes) -> None:
        """One SegmentInfo frame: a new segment when its speed or number changes.

        Parameters
        ----------
        line : int
            Its position in the log (line or record number); the segment starts after it.
        payload : bytes
            Its payload.
        """
        msg = self.seg_msg
        if len(payload) != msg.length:
            raise self._err(f"{SEGMENT_MSG} with {len(payload)} data bytes, the DBC says {msg.length}", line)
        try:
            m = msg.decode(bytes(payload), decode_choices=False)
        except Exception as e:  # noqa: BLE001 - cantools/ValueError
            raise self._err(f"cannot decode {SEGMENT_MSG}: {e}", line) from None
        speed = float(m["MotorSpeed"])
        if not math.isfinite(speed) or speed < 0:
            raise self._err(f"unknown speed: {SEGMENT_MSG}.MotorSpeed = {speed!r}", line)
        ctrl = str(self.controller_names.get(int(m["Controller"]), m["Controller"]))  # the DBC's value table
        if self.controller is None:
            self.controller = ctrl
            self.r.controllers.append(ctrl)
        elif ctrl != self.controller:
            raise self._err(f"controller changes from {self.controller} to {ctrl}: record one controller per file",
                            line)
        step = self.r.speed_step_rpm
        key = (int(round(speed / step)), int(m["Segment"]))
        if key != self.cur:
            self.cur = key
            self.seg += 1
            self.r.segments[self.seg] = SegmentMeta(self.seg, key[0], key[0] * step, line + 1, controller=ctrl,
                                                    segment_no=key[1])

    def flush(self) -> Samples | None:
        """The collected AccelBatch frames as Samples (None if there are none)."""
        if not self._data:
            return None
        fl: Any
        fseg: Any
        j: Any
        data, fl, fseg = self._data, self._lines, self._segs
        self._data, self._lines, self._segs = [], [], []
        if self.hex:
            try:
                payload = bytes.fromhex(b"".join(data).decode("ascii"))
            except ValueError:  # non-hex digits somewhere: name the line
                for h, ln in zip(data, fl):
                    try:
                        bytes.fromhex(h.decode("ascii"))
                    except ValueError:
                        raise self._err(f"{ACCEL_MSG} data is not hexadecimal: {h.decode('ascii', 'replace')!r}",
                                        ln) from None
                raise
        else:
            payload = b"".join(bytes(d) for d in data)
        seq, raw = self.dec.decode_bytes(payload, raw=True)
        fl = np.asarray(fl, dtype=np.int64)
        if self.partial_line is not None:
            raise self._err(f"{ACCEL_MSG} after the partial batch of line {self.partial_line}: samples lost",
                            int(fl[0]))
        # empty slots only at the end of the last batch (the drive flushes an open batch when sampling stops)
        full = raw != ACCEL_NO_SAMPLE
        gap = (full[:, 1:] & ~full[:, :-1]).any(axis=1)
        if gap.any():
            raise self._err(f"{ACCEL_MSG} with a sample after an empty slot (raw {ACCEL_NO_SAMPLE})",
                            int(fl[int(np.argmax(gap))]))
        partial = ~full[:-1].all(axis=1)
        if partial.any():
            j = int(np.argmax(partial))
            raise self._err(f"{ACCEL_MSG} after the partial batch of line {int(fl[j])}: samples lost", int(fl[j + 1]))
        if not full[-1].all():
            self.partial_line = int(fl[-1])
        scale = [(self.dec.fields[n][3], self.dec.fields[n][4]) for n in ("S0", "S1", "S2")]
        s = np.stack([raw[:, j] * k + off for j, (k, off) in enumerate(scale)], axis=1)  # as BatchDecoder.value
        mod = self.dec.seq_modulo
        exp_prev = np.empty(len(seq), dtype=np.int64)
        exp_prev[0] = (self.last_seq + 3) % mod if self.last_seq is not None else seq[0]
        exp_prev[1:] = (seq[:-1] + 3) % mod
        badseq = seq != exp_prev
        if badseq.any():
            j = int(np.argmax(badseq))
            raise self._err(f"{ACCEL_MSG} Seq {int(seq[j])}, expected {int(exp_prev[j])}: samples lost "
                            "or reordered (the time base would break)", int(fl[j]))
        self.last_seq = int(seq[-1])
        # The first frame of each segment (after a SegmentInfo) starts the segment's samples.
        fseg = np.asarray(fseg, dtype=np.int64)
        for j in np.flatnonzero(np.diff(fseg, prepend=fseg[0] - 1)):
            meta = self.r.segments[int(fseg[j])]
            if meta.line < int(fl[j]):
                meta.line = int(fl[j])
        self.n_frames += len(seq)
        keep = full.ravel()
        acc = s.ravel()[keep]
        self.r.n_samples += len(acc)
        return Samples(acc, np.repeat(fseg, 3)[keep], int(fl[0]), lines=np.repeat(fl, 3)[keep])

    def finish(self, last_line: int | None = None) -> None:
        """End of the log: the last block; no accelerometer frame at all is an error.

        Parameters
        ----------
        last_line : int, optional
            The log's last line, for the message.
        """
        r = self.r
        if r.n_samples == 0:
            raise r.error(f"no {ACCEL_MSG} frames in the log", last_line if last_line else None)
        first, last = self.first_ts, self.last_ts
        if self.n_frames > 1 and first is not None and last is not None and last > first:
            r.info_extra["timestamps_rate_hz"] = (self.n_frames - 1) * 3 / (last - first)
        if r.controllers:
            r.info_extra["controller"] = r.controllers[0]


class CandumpReader(Reader):
    """Samples from a candump log of AccelBatch and SegmentInfo frames (decoded by the DBC).

    Parameters
    ----------
    path : str or pathlib.Path
        The log.
    fs_hz : float, optional
        The sample rate (default the drive's).
    speed_step_rpm : float
        Resolution of the speed.
    dbc_path : str or pathlib.Path, optional
        Another DBC.
    chunk_lines : int
        Lines per read.
    """
    FORMAT = "candump"

    def __init__(self, path: str | os.PathLike[str], fs_hz: float | None = None, speed_step_rpm: float = 0.1,
                 dbc_path: str | Path | None = None, chunk_lines: int = 1 << 17) -> None:
        super().__init__(Path(path), fs_hz if fs_hz is not None else ACCEL_RATE_HZ, speed_step_rpm)
        self.fs_source = "--fs" if fs_hz is not None else "DBC AccelBatch rate"
        self.db = load_db(dbc_path)
        self.chunk_lines = chunk_lines

    def _blocks(self) -> Iterator[Samples]:
        fd = FrameDecoder(self, self.db, hex_payloads=True)
        accel_id, seg_id = fd.accel_id, fd.segment_id
        lineno = 0
        with open_regular(self.path) as f:
            what = sniff_binary(f.read(4096))
            if what:
                raise self.error(f"not a candump log: {what}", 1)
            f.seek(0)
            if len(f.readline(MAX_LINE_BYTES + 1)) > MAX_LINE_BYTES:
                raise self.error(f"line longer than {MAX_LINE_BYTES} bytes: not a candump log", 1)
            f.seek(0)
            while True:
                lines = f.readlines(self.chunk_lines * 48)
                if not lines:
                    break
                for raw in lines:
                    lineno += 1
                    self.bytes_done += len(raw)
                    parts = raw.split()
                    if not parts:
                        continue
                    if len(parts) < 3 or not (parts[0].startswith(b"(") and parts[0].endswith(b")")):
                        raise self.error("not a candump log line: expected '(timestamp) interface id#data'", lineno)
                    ident, sep, data = parts[2].partition(b"#")
                    if not sep:
                        raise self.error(f"not a CAN frame: {parts[2].decode('ascii', 'replace')!r}", lineno)
                    if len(ident) not in (3, 8) or ident.strip(b"0123456789abcdefABCDEF"):
                        raise self.error(f"bad CAN id {ident.decode('ascii', 'replace')!r} (candump: 3 hex digits, "
                                         "8 for an extended id)", lineno)
                    try:
                        fid = int(ident, 16)
                    except ValueError:
                        raise self.error(f"bad CAN id {ident.decode('ascii', 'replace')!r}", lineno) from None
                    if len(ident) == 8 or data[:1] in (b"R", b"r"):
                        continue  # extended id or remote frame: not ours
                    if fid == accel_id:
                        try:
                            ts = float(parts[0][1:-1])
                        except ValueError:
                            ts = math.nan
                        fd.accel(lineno, ts, data, fd=data.startswith(b"#"),
                                 ts_text=repr(parts[0].decode("ascii", "replace")))
                    elif fid == seg_id and not data.startswith(b"#"):
                        try:
                            payload = bytes.fromhex(data.decode("ascii"))
                        except ValueError:
                            raise self.error(f"{SEGMENT_MSG} data is not hexadecimal: "
                                             f"{data.decode('ascii', 'replace')!r}", lineno) from None
                        fd.segment_info(lineno, payload)
                block = fd.flush()
                if block is not None:
                    yield block
        fd.finish(lineno)
