"""Hostile input to `haac vib report`, `haac sim` and `haac hil`, through the real CLI.

Every failure must be: a non-zero exit status (2 for bad arguments or input
data, 1 for a failure at run time: haac/errors.py), exactly one line on
stderr naming the file (and line), nothing on stdout, no output created or
the previous output untouched (bytes and mtimes), and no temporary directory
(`.NAME.tmp-*`, beside or inside the output directory) left behind.

How the CLI runs: each case is a separate process running ``haac.cli.main``
with its own stdin/stdout/stderr and exit status, forked from a server that
has already imported the package (``python -m haac`` spends 1.3-3 s importing
numpy, scipy, matplotlib and cantools; forking brings the ~100 cases of this
file under a minute). ``test_fork_server_equals_python_m_haac`` checks that a
forked run gives the same exit status, stdout and stderr as ``python -m
haac``; ``HAAC_HOSTILE_SUBPROCESS=1`` runs every case with a fresh interpreter
instead (slow). A few cases install a *hook* before ``main`` runs, in the child
only, to do what cannot be timed from outside: delete a file or swap it for a
FIFO between the command-line check and the reading, drop the capability that
lets root read a chmod-000 file, or cap the address space.

Mounting a tmpfs (the full-disk cases) needs root; without it those cases are
skipped, saying so.
"""

import dataclasses
import errno
import gzip
import json
import os
import re
import select
import signal
import struct
import subprocess
import sys
import tempfile
import time
import unicodedata
import zlib
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from haac.errors import HaacError, UsageError
from haac.outdir import OutputDir
from haac.vib import synth

REPO = Path(__file__).resolve().parents[2]
OLD_MTIME_NS = 1_600_000_000 * 10**9  # previous outputs are back-dated: a rewrite would show
SEG_N = 7200                          # samples per segment of the base recording (9 s at 800 Hz: the minimum)
ERROR_PREFIX = ("haac vib: error: ", "haac vib report: error: ", "haac sim: error: ", "haac hil: error: ",
                "haac hil rig: error: ")

# -- the CLI, forked from a warm server --------------------------------------------------------------

_CHILD = r"""
def _haac_child(req):
    import os, sys, traceback
    rc = 1
    try:
        os.chdir(req["cwd"])
        for fd, name, flags in ((0, os.devnull, os.O_RDONLY), (1, req["stdout"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC),
                                (2, req["stderr"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC)):
            f = os.open(name, flags, 0o600)
            os.dup2(f, fd)
            os.close(f)
        os.environ.update(req["env"])
        if req["hook"]:
            exec(compile(req["hook"], "<hook>", "exec"), {"__name__": "__hook__"})
        from haac.cli import main
        sys.argv = ["haac", *req["argv"]]
        try:
            rc = main(req["argv"])
        except SystemExit as e:  # argparse, as `raise SystemExit(main())` in haac/__main__.py
            rc = e.code
        if rc is None:
            rc = 0
        elif not isinstance(rc, int):
            print(rc, file=sys.stderr)
            rc = 1
    except BaseException:
        traceback.print_exc()
        rc = 1
    finally:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        except BaseException:
            rc = 120
        os._exit(rc & 0xFF)
"""

_SERVER = _CHILD + r"""
import json, os, sys
proto_in = os.fdopen(os.dup(0), "rb", buffering=0)
proto_out = os.dup(1)
null = os.open(os.devnull, os.O_RDWR)
os.dup2(null, 0)
os.dup2(2, 1)
from haac.cli import build_parser
build_parser()                                         # every command module, as `python -m haac` imports
import haac.vib.report, haac.vib.segments, haac.vib.readers, haac.outdir, haac.progress  # noqa: imported late
import haac.proto.codec, matplotlib.pyplot  # noqa
import haac.vib.kernels; haac.vib.kernels.warm()       # compiled chain loaded once, as a long-running process has it
os.write(proto_out, b"ready\n")
buf = b""
while True:
    while b"\n" not in buf:
        chunk = proto_in.read(65536)
        if not chunk:
            os._exit(0)
        buf += chunk
    line, buf = buf.split(b"\n", 1)
    req = json.loads(line)
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:
        os.close(proto_out)
        proto_in.close()
        _haac_child(req)
    os.write(proto_out, (json.dumps({"pid": pid}) + "\n").encode())
    _, status = os.waitpid(pid, 0)
    os.write(proto_out, (json.dumps({"code": os.waitstatus_to_exitcode(status)}) + "\n").encode())
"""


@dataclass
class Result:
    code: int
    out: str
    err: str
    timed_out: bool = False


class ForkCli:
    def __init__(self):
        env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
        self.io = tempfile.TemporaryDirectory(prefix="haac-hostile-io-")
        self.proc = subprocess.Popen([sys.executable, "-c", _SERVER], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     bufsize=0, cwd=REPO, env=env)
        self.buf = b""
        if self._line(120) != "ready":
            raise RuntimeError("the haac fork server did not start")

    def _line(self, timeout):
        end = time.monotonic() + timeout
        fd = self.proc.stdout.fileno()
        while b"\n" not in self.buf:
            left = end - time.monotonic()
            if left <= 0 or not select.select([fd], [], [], left)[0]:
                return None
            chunk = os.read(fd, 65536)
            if not chunk:
                raise RuntimeError("the haac fork server died")
            self.buf += chunk
        line, self.buf = self.buf.split(b"\n", 1)
        return line.decode()

    def __call__(self, *argv, cwd, hook=None, env=None, timeout=60):
        out = os.path.join(self.io.name, "stdout")
        err = os.path.join(self.io.name, "stderr")
        req = {"argv": [str(a) for a in argv], "cwd": str(cwd), "hook": hook, "env": env or {},
               "stdout": out, "stderr": err}
        self.proc.stdin.write((json.dumps(req) + "\n").encode())
        pid = json.loads(self._line(60))["pid"]
        line = self._line(timeout)
        timed_out = line is None
        if timed_out:
            os.kill(pid, signal.SIGKILL)
            line = self._line(60)
        code = json.loads(line)["code"]
        return Result(code, Path(out).read_text(errors="backslashreplace"),
                      Path(err).read_text(errors="backslashreplace"), timed_out)

    def close(self):
        self.proc.stdin.close()
        self.proc.wait(10)
        self.io.cleanup()


class SubprocessCli:
    """The slow reference: a fresh interpreter per case (HAAC_HOSTILE_SUBPROCESS=1)."""

    def __call__(self, *argv, cwd, hook=None, env=None, timeout=60):
        argv = [str(a) for a in argv]
        if hook is None:
            cmd = [sys.executable, "-m", "haac", *argv]
        else:
            with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
                json.dump({"argv": argv, "cwd": str(cwd), "hook": hook, "env": {}, "stdout": "/dev/stdout",
                           "stderr": "/dev/stderr"}, f)
            cmd = [sys.executable, "-c", _CHILD + "\nimport json, sys\n_haac_child(json.load(open(sys.argv[1])))",
                   f.name]
        try:
            r = subprocess.run(cmd, capture_output=True, cwd=cwd, timeout=timeout, env=dict(os.environ, **(env or {})))
            return Result(r.returncode, r.stdout.decode(errors="backslashreplace"),
                          r.stderr.decode(errors="backslashreplace"))
        except subprocess.TimeoutExpired as e:
            return Result(-9, (e.stdout or b"").decode(errors="replace"), (e.stderr or b"").decode(errors="replace"),
                          True)

    def close(self):
        pass


@pytest.fixture(scope="module")
def haac():
    cli = SubprocessCli() if os.environ.get("HAAC_HOSTILE_SUBPROCESS") else ForkCli()
    yield cli
    cli.close()


# -- checks ---------------------------------------------------------------------------------------------

def snapshot(root):
    """{relative path: (kind, bytes, mtime_ns)} of everything under root (None if it does not exist)."""
    root = Path(root)
    if not os.path.lexists(root):
        return None
    snap = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            rel = str(p.relative_to(root))
            if p.is_dir():
                snap[rel] = ("dir", None, None)
            else:
                st = p.lstat()
                snap[rel] = ("file", p.read_bytes(), st.st_mtime_ns)
    return snap


def old_output(out):
    """A previous report in ``out``: files the failed run must leave exactly as they are."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "table.md").write_text("# the previous report\n")
    (out / "fig11.png").write_bytes(b"\x89PNG old" + bytes(range(256)) * 4)
    (out / "notes").mkdir(exist_ok=True)
    (out / "notes" / "keep.txt").write_text("mine\n")
    for p in (out / "table.md", out / "fig11.png", out / "notes" / "keep.txt"):
        os.utime(p, ns=(OLD_MTIME_NS, OLD_MTIME_NS))
    return snapshot(out)


def temporaries(*dirs):
    found = []
    for d in dirs:
        d = Path(d)
        if d.is_dir():
            found += [str(d / n) for n in os.listdir(d) if ".tmp-" in n]
    return found


PROGRESS_LINE = re.compile(r"^[^\n]*: \d{1,3}%\n", re.M)


def without_progress(err):
    """stderr without the progress lines a run prints (off a terminal) once it has taken 1.5 s."""
    return PROGRESS_LINE.sub("", err)


def assert_fails(r, code, *mentions, where=None):
    """Exit ``code``, one line on stderr starting with ``haac CMD: error: [where: ]``, nothing on stdout.

    Progress lines before the error are allowed: on a loaded machine a run may pass the
    progress bar's delay before it fails.
    """
    assert not r.timed_out, "the command hung"
    assert r.code == code, f"exit {r.code}, expected {code}; stderr: {r.err!r}"
    r = dataclasses.replace(r, err=without_progress(r.err))
    assert r.err.endswith("\n") and r.err.count("\n") == 1, f"stderr is not one line: {r.err!r}"
    assert not any(unicodedata.category(c) in ("Cc", "Zl", "Zp") for c in r.err[:-1]), f"control characters: {r.err!r}"
    assert r.err.startswith(ERROR_PREFIX), r.err
    assert "Traceback" not in r.err and "internal error" not in r.err, r.err
    if where is not None:
        assert r.err.split("error: ", 1)[1].startswith(f"{where}: "), f"expected '{where}: ...', got {r.err!r}"
    for m in mentions:
        assert m in r.err, f"{m!r} not in {r.err!r}"
    assert r.out == "", f"partial output on stdout: {r.out!r}"


@contextmanager
def tmpfs(path, size="64k"):
    """A small tmpfs mounted on ``path`` (root only; skips with the reason otherwise)."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs (full disk) needs root")
    path.mkdir(parents=True, exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size},mode=0755", "tmpfs", str(path)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {r.stderr.strip() or r.returncode}")
    try:
        yield path
    finally:
        for _ in range(20):
            if subprocess.run(["umount", str(path)], capture_output=True).returncode == 0:
                break
            time.sleep(0.1)
        else:
            subprocess.run(["umount", "-l", str(path)], capture_output=True)


def fill(fs_root, leave_bytes):
    """Fill the file system of ``fs_root`` to leave about ``leave_bytes`` free."""
    st = os.statvfs(fs_root)
    free = st.f_bavail * st.f_frsize
    n = max(free - leave_bytes, 0) // 4096 * 4096
    (Path(fs_root) / "filler").write_bytes(b"\xaa" * n)
    st = os.statvfs(fs_root)
    assert st.f_bavail * st.f_frsize <= leave_bytes + 4096


# -- recordings -----------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def base(tmp_path_factory):
    """good.csv / good.log / good.npy (300 and 400 rpm, 9 s each: exactly the minimum segment) and arrays."""
    import cantools

    from haac.vib.readers import default_dbc_path

    d = tmp_path_factory.mktemp("base")
    rec = synth.sweep([300, 400], 9.0, amp_g=0.02, noise_g=1e-4)
    synth.write_csv(d / "good.csv", rec)
    synth.write_npy(d / "good.npy", rec)
    db = cantools.database.load_file(str(default_dbc_path()))
    synth.write_candump(d / "good.log", rec, db, controller=1)
    t, a, s = (np.concatenate(x) for x in zip(*rec.blocks(1 << 30)))
    return {"dir": d, "csv": (d / "good.csv").read_bytes(), "log": (d / "good.log").read_bytes(),
            "npy": (d / "good.npy").read_bytes(), "t": t, "a": a, "s": s, "db": db}


def csv_text(t, a, s, header="t_s,accel_g,speed_rpm"):
    return header + "\n" + "".join(f"{ti:.6f},{ai:.9g},{si:.9g}\n" for ti, ai, si in zip(t, a, s))


def tiny_png():
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(b"\x00\x00")) + chunk(b"IEND", b""))


def line_of(data, offset):
    return data.count(b"\n", 0, offset) + 1


def _random_text_free(seed):
    """Random bytes without NUL and CR (so the UTF-8 check, not the NUL or CR-only rule, is what rejects them)."""
    return np.random.default_rng(seed).bytes(20000).replace(b"\x00", b"\x01").replace(b"\r", b"\x02")


def _cut_midrow(b):
    cut = b.index(b"\n", len(b) * 3 // 4) + 12  # inside the time stamp of a row of the 400 rpm segment
    return b[:cut], line_of(b, cut)


def _cut_in_last_number(b):
    """'...,0400.0\\n' -> '...,0400': still a number, so only the missing line end shows the cut."""
    return b[:-3], line_of(b, len(b) - 3)


def _cut_at_line_end(b):
    return b[: b.index(b"\n", len(b) * 3 // 4) + 1], 2 + SEG_N  # the 400 rpm segment (from line 7202) too short


def _with_row(b, row, text):
    lines = b.split(b"\n")
    lines[row] = text
    return b"\n".join(lines)


def _nul_in_row(b):
    lines = b.split(b"\n")
    lines[100] = lines[100][:20] + b"\x00\x00" + lines[100][20:]
    return b"\n".join(lines), 101


def _repeated_header(b):
    lines = b.split(b"\n")
    lines.insert(5000, lines[0])
    return b"\n".join(lines), 5001


CSV_CASES = {
    # name: (builder(base) -> bytes, or (bytes, line) with "calc"; expected line or None; message fragments)
    "truncated_mid_row": (lambda B: _cut_midrow(B["csv"]), "calc", ["no line end", "truncated"]),
    "truncated_inside_last_number": (lambda B: _cut_in_last_number(B["csv"]), "calc", ["no line end"]),
    "truncated_at_a_line_end": (lambda B: _cut_at_line_end(B["csv"]), "calc", ["segment at 400 rpm", "too few"]),
    "random_bytes": (lambda B: _random_text_free(7), 1, ["header is not UTF-8 text"]),
    "random_bytes_with_nul": (lambda B: b"\x00" + np.random.default_rng(8).bytes(20000), 1,
                              ["not a CSV text file", "NUL"]),
    "png": (lambda B: tiny_png(), 1, ["not a CSV text file: a PNG image"]),
    "gzip": (lambda B: gzip.compress(B["csv"], mtime=0), 1, ["gzip-compressed", "decompress"]),
    "zip_xlsx": (lambda B: b"PK\x03\x04" + bytes(100), 1, ["ZIP archive"]),
    "nul_bytes_in_a_row": (lambda B: _nul_in_row(B["csv"]), "calc", ["cannot parse", "\\x00"]),
    "only_nul_bytes": (lambda B: bytes(4096), 1, ["NUL"]),
    "accel_1e308": (lambda B: _with_row(B["csv"], 5000, b"00006.248750,1e308,0300.0"), 5001,
                    ["implausible acceleration", "1e+308"]),
    "accel_inf": (lambda B: _with_row(B["csv"], 5000, b"00006.248750,inf,0300.0"), 5001, ["NaN/inf acceleration"]),
    "accel_1e30_g": (lambda B: (csv_text(B["t"], B["a"] * 1e30, B["s"]).encode(),
                                2 + int(np.argmax(np.abs(B["a"]) * 1e30 > 1000))), "calc",
                     ["implausible acceleration", "not in g"]),
    "accel_raw_adc_counts": (lambda B: csv_text(B["t"], np.rint(B["a"] / 6.25e-5) + 2048, B["s"]).encode(), 2,
                             ["implausible acceleration", "raw counts"]),
    "speed_1e308": (lambda B: _with_row(B["csv"], 9000, b"00011.248750,+0.0072449,1e308"), 9001,
                    ["implausible motor speed"]),
    "time_1e308": (lambda B: csv_text(1e308 + B["t"], B["a"], B["s"]).encode(), 3, ["time does not increase"]),
    "empty_file": (lambda B: b"", None, ["empty file"]),
    "header_only": (lambda B: b"t_s,accel_g,speed_rpm\n", 1, ["no data rows"]),
    "header_line_repeated": (lambda B: _repeated_header(B["csv"]), "calc", ["the header line again"]),
    "duplicate_column": (lambda B: b"t_s,accel_g,accel_g,speed_rpm\n0,0,0,300\n", 1, ["duplicate column 'accel_g'"]),
    "semicolon_delimiter": (lambda B: B["csv"].replace(b",", b";"), 1, ["missing columns", "separated by ';'"]),
    "tab_delimiter": (lambda B: B["csv"].replace(b",", b"\t"), 1, ["separated by tabs", "t_s\\taccel_g"]),
    "decimal_comma": (lambda B: B["csv"].replace(b",", b";").replace(b".", b","), 1, ["separated by ';'"]),
    "latin1_header": (lambda B: "t_s,accel_g,speed_rpm,Geräusch\n".encode("latin-1") + B["csv"].split(b"\n", 1)[1],
                      1, ["not UTF-8"]),
    "utf16": (lambda B: B["csv"][:4000].decode().encode("utf-16"), 1, ["UTF-16"]),
    "cr_only_line_ends": (lambda B: B["csv"].replace(b"\n", b"\r"), 1, ["CR only"]),
    "two_mib_first_line": (lambda B: b"t" * (2 << 20), 1, ["line longer than"]),
}


def _build(builder, line, B):
    made = builder(B)
    data, calc = made if isinstance(made, tuple) else (made, None)
    return data, calc if line == "calc" else line


@pytest.mark.parametrize("name", sorted(CSV_CASES))
def test_vib_report_hostile_csv(haac, base, tmp_path, name):
    """A good file first, then the hostile one: exit 2, one line naming file:line, the old report untouched."""
    builder, line, fragments = CSV_CASES[name]
    data, line = _build(builder, line, base)
    (tmp_path / "good.csv").write_bytes(base["csv"])
    (tmp_path / "bad.csv").write_bytes(data)
    before = old_output(tmp_path / "out")
    r = haac("vib", "report", "good.csv", "bad.csv", "--out", "out", "--no-plot", cwd=tmp_path)
    assert_fails(r, 2, *fragments, where="bad.csv" if line is None else f"bad.csv:{line}")
    assert snapshot(tmp_path / "out") == before
    assert temporaries(tmp_path, tmp_path / "out") == []


def test_vib_report_file_name_with_a_newline(haac, base, tmp_path):
    """A control character in a file name cannot make a second line: it is escaped."""
    name = "bad\nname\x1b[31m.csv"
    (tmp_path / name).write_bytes(base["csv"][:-3])
    r = haac("vib", "report", name, "--out", "out", cwd=tmp_path)
    assert_fails(r, 2, "bad\\nname\\x1b[31m.csv:", "no line end")
    assert not (tmp_path / "out").exists() and temporaries(tmp_path) == []


# -- wrong units: what is an error, what a warning, what cannot be seen ---------------------------------

def test_speed_in_rad_per_s_is_a_warning(haac, base, tmp_path):
    """rad/s instead of rpm: 300/400 rpm read as 31.4/41.9 rpm, rotating below the 2 Hz high-pass. The
    values are possible (a slow run), so it is a warning, printed once after the report is written and kept
    in table.md/table.json; the report itself is complete."""
    (tmp_path / "rads.csv").write_text(csv_text(base["t"], base["a"], base["s"] * 2 * np.pi / 60))
    r = haac("vib", "report", "rads.csv", "--out", "out", "--no-plot", cwd=tmp_path)
    assert r.code == 0, r.err
    assert r.err.count("\n") == 1 and r.err.startswith("haac vib: warning: rads.csv: 2 of 2 counted segments")
    assert "rad/s" in r.err and "report: out/table.md" in r.out
    doc = json.loads((tmp_path / "out" / "table.json").read_text())
    assert len(doc["warnings"]) == 1 and "rad/s" in doc["warnings"][0]
    assert "## Warnings" in (tmp_path / "out" / "table.md").read_text()


def test_accel_in_m_s2_beyond_the_sensor_range_is_a_warning(haac, base, tmp_path):
    """m/s^2 instead of g for a 0.5 g vibration: 4.9 'g', beyond the +-2.048 g of the drive's accelerometer."""
    a = base["a"] / 0.02 * 0.5 * 9.80665
    (tmp_path / "ms2.csv").write_text(csv_text(base["t"], a, base["s"]))
    r = haac("vib", "report", "ms2.csv", "--out", "out", "--no-plot", "--quiet", cwd=tmp_path)
    assert r.code == 0, r.err
    peak_line = 2 + int(np.argmax(np.abs(a)))
    assert r.err.count("\n") == 1 and r.err.startswith(f"haac vib: warning: ms2.csv:{peak_line}: |accel_g| reaches")
    assert "m/s^2" in r.err and r.out == ""


def test_accel_in_m_s2_within_the_sensor_range_cannot_be_detected(haac, base, tmp_path):
    """The documented limit: 0.02 g in m/s^2 is 0.196, as plausible in g as 0.02. No error, no warning."""
    (tmp_path / "ms2.csv").write_text(csv_text(base["t"], base["a"] * 9.80665, base["s"]))
    r = haac("vib", "report", "ms2.csv", "--out", "out", "--no-plot", "--quiet", cwd=tmp_path)
    assert (r.code, r.err, r.out) == (0, "", "")


def test_accel_range_constant_is_the_dbc_range(base):
    from haac.vib.readers import ACCEL_RANGE_G

    sig = base["db"].get_message_by_name("AccelBatch").get_signal_by_name("S0")
    assert sig.is_signed and ACCEL_RANGE_G == pytest.approx(2 ** (sig.length - 1) * sig.scale)


def test_utf8_byte_order_mark_is_accepted(haac, base, tmp_path):
    (tmp_path / "bom.csv").write_bytes(b"\xef\xbb\xbf" + base["csv"])
    r = haac("vib", "report", "bom.csv", "--out", "out", "--no-plot", "--quiet", cwd=tmp_path)
    assert (r.code, r.err) == (0, "")


# -- candump logs and npy -------------------------------------------------------------------------------

def _log_edit(B, fn):
    lines = B["log"].split(b"\n")
    return fn(lines)


def _set(lines, i, text):
    lines[i] = text(lines[i]) if callable(text) else text
    return b"\n".join(lines)


LOG_CASES = {
    "corrupted_line": (lambda L: _set(L, 3000, lambda x: x[:20] + b"\xff\x00garbage"), 3001,
                       ["not a candump log line"]),
    "non_hex_data": (lambda L: _set(L, 3000, lambda x: x[:30] + b"ZZ" + x[32:]), 3001, ["not hexadecimal"]),
    "nul_data": (lambda L: _set(L, 3000, lambda x: x.split(b"#")[0] + b"#" + bytes(16)), 3001,
                 ["not hexadecimal", "\\x00"]),
    "accel_wrong_dlc": (lambda L: _set(L, 3000, lambda x: x[:-4]), 3001, ["AccelBatch with 6 data bytes"]),
    "segmentinfo_wrong_dlc": (lambda L: _set(L, 0, lambda x: x + b"FFFFFFFF"), 1, ["SegmentInfo with 8 data bytes"]),
    "segmentinfo_short": (lambda L: _set(L, 0, lambda x: x[:-4]), 1, ["SegmentInfo with 2 data bytes"]),
    "four_digit_can_id": (lambda L: _set(L, 3000, lambda x: x.replace(b" 140#", b" 1400#")), 3001, ["bad CAN id"]),
    "negative_can_id": (lambda L: _set(L, 3000, lambda x: x.replace(b" 140#", b" -40#")), 3001, ["bad CAN id"]),
    "nan_timestamp": (lambda L: _set(L, 3000, lambda x: b"(nan)" + x.split(b")", 1)[1]), 3001, ["bad timestamp"]),
    "inf_timestamp": (lambda L: _set(L, 3000, lambda x: b"(inf)" + x.split(b")", 1)[1]), 3001, ["bad timestamp"]),
    "truncated_mid_line": (lambda L: b"\n".join(L[:3000] + [L[3000][:30]]), 3001, ["AccelBatch with 0 data bytes"]),
    "lost_frame": (lambda L: b"\n".join(L[:3000] + L[3001:]), 3001, ["samples lost"]),
    "png": (lambda L: tiny_png(), 1, ["not a candump log: a PNG image"]),
    "gzip": (lambda L: gzip.compress(b"\n".join(L), mtime=0), 1, ["gzip-compressed"]),
    "empty": (lambda L: b"", None, ["no AccelBatch frames"]),
}


@pytest.mark.parametrize("name", sorted(LOG_CASES))
def test_vib_report_hostile_candump(haac, base, tmp_path, name):
    fn, line, fragments = LOG_CASES[name]
    (tmp_path / "bad.log").write_bytes(_log_edit(base, fn))
    r = haac("vib", "report", "bad.log", "--out", "out", "--no-plot", cwd=tmp_path)
    assert_fails(r, 2, *fragments, where="bad.log" if line is None else f"bad.log:{line}")
    assert not (tmp_path / "out").exists() and temporaries(tmp_path) == []


def test_candump_unknown_ids_and_other_traffic_are_ignored(haac, base, tmp_path):
    """A bus log holds all traffic: frames of other ids (any DLC, even empty), extended ids and remote frames
    are not errors. (A remote frame *replacing* an AccelBatch is: see lost_frame.)"""
    lines = base["log"].split(b"\n")
    extra = [b"(1700000000.100000) vcan0 7FF#0011223344556677", b"(1700000000.100000) vcan0 123#",
             b"(1700000000.100000) vcan0 12345678#00", b"(1700000000.100000) vcan0 140#R"]
    (tmp_path / "bus.log").write_bytes(b"\n".join(lines[:100] + extra + lines[100:]))
    r = haac("vib", "report", "bus.log", "--out", "out", "--no-plot", "--quiet", cwd=tmp_path)
    assert (r.code, r.err) == (0, "")


def _npy_with(dtype, n=100):
    import io

    arr = np.zeros(n, dtype=dtype)
    buf = io.BytesIO()
    np.save(buf, arr)
    return buf.getvalue()


NPY_CASES = {
    "truncated": (lambda B: B["npy"][: len(B["npy"]) // 2 + 5], "file ends after"),
    "header_garbage": (lambda B: B["npy"][:10] + b"{'descr': <lambda>" + B["npy"][28:], "not a readable .npy file"),
    "string_field": (lambda B: _npy_with([("t_s", "f8"), ("accel_g", "S8"), ("speed_rpm", "f8")]),
                     "expected a real number"),
    "complex_field": (lambda B: _npy_with([("t_s", "f8"), ("accel_g", "c16"), ("speed_rpm", "f8")]),
                      "expected a real number"),
    "plain_2d_array": (lambda B: _npy_with(("f8", (3,))), "structured array"),
    "csv_named_npy": (lambda B: B["csv"], "not a .npy file: text"),
    "empty": (lambda B: b"", "empty file"),
}


@pytest.mark.parametrize("name", sorted(NPY_CASES))
def test_vib_report_hostile_npy(haac, base, tmp_path, name):
    fn, fragment = NPY_CASES[name]
    (tmp_path / "bad.npy").write_bytes(fn(base))
    r = haac("vib", "report", "bad.npy", "--out", "out", "--no-plot", cwd=tmp_path)
    assert_fails(r, 2, fragment)
    assert r.err.startswith("haac vib: error: bad.npy")
    assert not (tmp_path / "out").exists() and temporaries(tmp_path) == []


# -- files that are not files, or stop being files ------------------------------------------------------

def test_directory_given_as_a_file(haac, tmp_path):
    (tmp_path / "rec.csv").mkdir()
    r = haac("vib", "report", "rec.csv", "--out", "out", cwd=tmp_path)
    assert_fails(r, 2, "not a regular file", where="rec.csv")
    assert not (tmp_path / "out").exists()


def test_fifo_given_as_a_file_does_not_hang(haac, tmp_path):
    os.mkfifo(tmp_path / "rec.csv")
    r = haac("vib", "report", "rec.csv", "--out", "out", cwd=tmp_path, timeout=30)
    assert_fails(r, 2, "not a regular file", where="rec.csv")
    assert not (tmp_path / "out").exists()


def test_missing_file(haac, tmp_path):
    r = haac("vib", "report", "nosuch.csv", "--out", "out", cwd=tmp_path)
    assert_fails(r, 2, "no such file", where="nosuch.csv")


_VANISH = r"""
import os
import haac.vib.recording as recording
_open_reader = recording.open_reader
def open_reader(path, *a, **kw):
    r = _open_reader(path, *a, **kw)
    if os.path.basename(str(path)) == "second.csv":
        os.unlink(path)          # after the command-line check, before the file is read
        {then}
    return r
recording.open_reader = open_reader
"""


@pytest.mark.parametrize("then,message", [("pass", "cannot read: No such file or directory"),
                                          ("os.mkfifo(path)", "not a regular file")],
                         ids=["deleted", "replaced_by_a_fifo"])
def test_file_disappears_between_listing_and_reading(haac, base, tmp_path, then, message):
    """Both files pass the command-line check; the second is deleted (or swapped for a FIFO, which a plain
    open() would block on forever) while the first is being read."""
    (tmp_path / "first.csv").write_bytes(base["csv"])
    (tmp_path / "second.csv").write_bytes(base["csv"])
    before = old_output(tmp_path / "out")
    r = haac("vib", "report", "first.csv", "second.csv", "--out", "out", "--no-plot", cwd=tmp_path,
             hook=_VANISH.replace("{then}", then), timeout=30)
    assert_fails(r, 2, message, where="second.csv")
    assert snapshot(tmp_path / "out") == before and temporaries(tmp_path, tmp_path / "out") == []


_DROP_DAC = r"""
import ctypes, os
libc = ctypes.CDLL(None, use_errno=True)
class Header(ctypes.Structure):
    _fields_ = [("version", ctypes.c_uint32), ("pid", ctypes.c_int)]
class Data(ctypes.Structure):
    _fields_ = [("effective", ctypes.c_uint32), ("permitted", ctypes.c_uint32), ("inheritable", ctypes.c_uint32)]
hdr, data = Header(0x20080522, 0), (Data * 2)()
if libc.capget(ctypes.byref(hdr), data) != 0:
    os._exit(77)
drop = ~((1 << 1) | (1 << 2))  # CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH
data[0].effective &= drop; data[0].permitted &= drop; data[0].inheritable &= drop
if libc.capset(ctypes.byref(hdr), data) != 0:
    os._exit(77)
try:
    open("locked.csv", "rb").close()
    os._exit(78)             # still readable (an LSM, a user namespace, ...): cannot test
except PermissionError:
    pass
"""


def test_unreadable_file(haac, base, tmp_path):
    """chmod 000. Root reads anything (CAP_DAC_OVERRIDE), so as root the capability is dropped in the child."""
    p = tmp_path / "locked.csv"
    p.write_bytes(base["csv"])
    p.chmod(0)
    hook = _DROP_DAC if os.geteuid() == 0 else None
    r = haac("vib", "report", "locked.csv", "--out", "out", cwd=tmp_path, hook=hook)
    if r.code in (77, 78):
        pytest.skip("cannot drop CAP_DAC_OVERRIDE here: root reads a chmod-000 file")
    assert_fails(r, 2, "not readable", where="locked.csv")
    assert not (tmp_path / "out").exists()


# -- the output directory ---------------------------------------------------------------------------------

@pytest.mark.parametrize("cmd", [["vib", "report", "good.csv", "--no-plot"],
                                 ["sim", "--duration", "0.2", "--no-plots"]], ids=["vib", "sim"])
@pytest.mark.parametrize("out,message", [("afile/sub", "afile is not a directory"),
                                         ("afile", "exists and is not a directory"),
                                         ("afile/x/y", "afile is not a directory"),
                                         ("", "empty path")],
                         ids=["inside_a_file", "is_a_file", "deep_inside_a_file", "empty"])
def test_output_dir_that_cannot_be_a_directory(haac, base, tmp_path, cmd, out, message):
    (tmp_path / "good.csv").write_bytes(base["csv"])
    (tmp_path / "afile").write_text("precious\n")
    os.utime(tmp_path / "afile", ns=(OLD_MTIME_NS, OLD_MTIME_NS))
    before = snapshot(tmp_path)
    r = haac(*cmd, "--out", out, cwd=tmp_path)
    assert_fails(r, 2, message)
    assert snapshot(tmp_path) == before


def test_full_disk_parent_png_fails_midway(haac, base, tmp_path):
    """The parent of DIR is a full tmpfs: the text files fit, fig11.png does not. Exit 1, one line, DIR
    keeps its previous files (bytes and mtimes), no temporary anywhere."""
    (tmp_path / "good.csv").write_bytes(base["csv"])
    with tmpfs(tmp_path / "fs") as fs:
        before = old_output(fs / "out")
        fill(fs, 24 << 10)
        r = haac("vib", "report", "good.csv", "--out", "fs/out", cwd=tmp_path)
        assert_fails(r, 1, "No space left on device", "nothing was changed", where="fs/out")
        assert snapshot(fs / "out") == before
        assert temporaries(fs, fs / "out") == []


def test_full_disk_new_dir_and_its_parents_are_not_created(haac, base, tmp_path):
    (tmp_path / "good.csv").write_bytes(base["csv"])
    with tmpfs(tmp_path / "fs") as fs:
        fill(fs, 4 << 10)
        r = haac("vib", "report", "good.csv", "--out", "fs/a/b/out", "--no-plot", cwd=tmp_path)
        assert_fails(r, 1, "No space left on device", where="fs/a/b/out")
        assert sorted(os.listdir(fs)) == ["filler"]


def test_full_disk_output_dir_is_the_mount_point(haac, base, tmp_path):
    (tmp_path / "good.csv").write_bytes(base["csv"])
    with tmpfs(tmp_path / "out") as out:
        before = old_output(out)
        fill(out, 8 << 10)
        before["filler"] = snapshot(out)["filler"]
        r = haac("vib", "report", "good.csv", "--out", "out", "--no-plot", cwd=tmp_path)
        assert_fails(r, 1, "No space left on device", where="out")
        assert snapshot(out) == before and temporaries(tmp_path, out) == []


def test_output_dir_that_is_a_mount_point_with_room_works(haac, base, tmp_path):
    """Not hostile, but what the full-disk handling must not break: DIR on another file system than its
    parent (formerly 'Invalid cross-device link'). Old files not rewritten are kept, untouched."""
    (tmp_path / "good.csv").write_bytes(base["csv"])
    with tmpfs(tmp_path / "out", size="4m") as out:
        before = old_output(out)
        r = haac("vib", "report", "good.csv", "--out", "out", "--quiet", cwd=tmp_path)
        assert (r.code, r.err) == (0, "")
        after = snapshot(out)
        assert after["notes/keep.txt"] == before["notes/keep.txt"]
        assert after["table.md"] != before["table.md"] and after["fig11.png"][1].startswith(b"\x89PNG\r\n")
        assert sorted(os.listdir(out)) == ["fig-campbell.png", "fig-psd.png", "fig-severity.png", "fig11.png", "notes",
                                           "peaks.csv", "psd.csv", "report.html", "speeds.csv", "table.csv",
                                           "table.json", "table.md"]


def test_sim_full_disk_png_fails_midway(haac, tmp_path):
    """run.csv and metrics.json fit on the 64 KiB tmpfs, the first figure does not."""
    with tmpfs(tmp_path / "fs") as fs:
        before = old_output(fs / "out")
        r = haac("sim", "--duration", "0.2", "--out", "fs/out", cwd=tmp_path)
        assert_fails(r, 1, "No space left on device", where="fs/out")
        assert snapshot(fs / "out") == before and temporaries(fs, fs / "out") == []


def test_sim_full_disk_csv_fails_midway(haac, tmp_path):
    with tmpfs(tmp_path / "fs") as fs:
        fill(fs, 8 << 10)
        r = haac("sim", "--duration", "0.2", "--no-plots", "--out", "fs/out", cwd=tmp_path)
        assert_fails(r, 1, "No space left on device", where="fs/out")
        assert sorted(os.listdir(fs)) == ["filler"]


def test_hil_rig_full_disk(haac, tmp_path):
    """`haac hil rig --link sil` (no CAN needed) writing its recording onto a full tmpfs."""
    with tmpfs(tmp_path / "fs") as fs:
        before = old_output(fs / "out")
        fill(fs, 4 << 10)
        r = haac("hil", "rig", "--controller", "haac", "--link", "sil", "--speeds", "300", "--dwell", "0.5",
                 "--out", "fs/out", cwd=tmp_path)
        assert_fails(r, 1, "No space left on device", where="fs/out")
        assert snapshot(fs / "out") == before and temporaries(fs, fs / "out") == []


# -- OutputDir's commit phase (in-process: faults injected into os.replace / os.link) ----------------------

def _new_report(out):
    with OutputDir(out) as o:
        for name in ("table.md", "table.csv", "fig11.png", "notes/keep.txt", "sub/new.txt"):
            o.file(name).write_text(f"new {name}\n")


@pytest.mark.parametrize("no_hard_links", [False, True], ids=["hard_links", "no_hard_links"])
@pytest.mark.parametrize("fail_at", [1, 3, 5])
def test_outputdir_failure_while_replacing_restores_everything(tmp_path, monkeypatch, fail_at, no_hard_links):
    import haac.outdir as od

    out = tmp_path / "out"
    before = old_output(out)
    calls = {"n": 0}
    real_replace = os.replace

    def replace(src, dst):
        if ".tmp-" in str(src) and ".old-" not in str(src):  # the commit's replace, not the rollback's
            calls["n"] += 1
            if calls["n"] == fail_at:
                raise OSError(errno.ENOSPC, "No space left on device")
        return real_replace(src, dst)

    monkeypatch.setattr(od.os, "replace", replace)
    if no_hard_links:
        def link(*a, **kw):
            raise OSError(errno.EPERM, "Operation not permitted")
        monkeypatch.setattr(od.os, "link", link)
    with pytest.raises(HaacError) as e:
        _new_report(out)
    assert not isinstance(e.value, UsageError) and e.value.exit_code == 1
    assert "No space left on device" in str(e.value) and "nothing was changed" in str(e.value)
    assert snapshot(out) == before
    assert temporaries(tmp_path, out) == []


def test_outputdir_interrupt_while_replacing_restores_everything(tmp_path, monkeypatch):
    import haac.outdir as od

    out = tmp_path / "out"
    before = old_output(out)
    real_replace = os.replace
    calls = {"n": 0}

    def replace(src, dst):
        if ".old-" not in str(src):
            calls["n"] += 1
            if calls["n"] == 2:
                raise KeyboardInterrupt
        return real_replace(src, dst)

    monkeypatch.setattr(od.os, "replace", replace)
    with pytest.raises(KeyboardInterrupt):
        _new_report(out)
    assert snapshot(out) == before and temporaries(tmp_path, out) == []


def test_outputdir_disk_full_in_the_body_and_conflicts(tmp_path):
    out = tmp_path / "a" / "b" / "out"
    with pytest.raises(HaacError, match="No space left on device; nothing was changed"):
        with OutputDir(out) as o:
            o.file("x").write_text("partial")
            raise OSError(errno.ENOSPC, "No space left on device")
    assert os.listdir(tmp_path) == []  # the parents made for it are gone too
    old = tmp_path / "old"
    before = old_output(old)
    (old / "sub").write_text("a file where the new report has a directory")
    before = snapshot(old)
    with pytest.raises(HaacError, match="exists and is not a directory; nothing was changed"):
        _new_report(old)
    assert snapshot(old) == before and temporaries(tmp_path, old) == []


def test_outputdir_success_modes_and_kept_files(tmp_path):
    umask = os.umask(0o022)
    os.umask(umask)
    out = tmp_path / "new"
    _new_report(out)
    assert (out.stat().st_mode & 0o777) == 0o777 & ~umask  # not mkdtemp's 0700
    old = tmp_path / "old"
    before = old_output(old)
    (old / "mine.txt").write_text("not written by the run")
    old.chmod(0o751)
    _new_report(old)
    assert (old.stat().st_mode & 0o777) == 0o751
    assert (old / "mine.txt").read_text() == "not written by the run"
    assert (old / "table.md").read_text() == "new table.md\n" and snapshot(old)["table.md"] != before["table.md"]
    assert temporaries(tmp_path, old, out) == []


# -- sim / hil arguments ------------------------------------------------------------------------------------

SIM_BAD = [
    ["--duration", "nan"], ["--duration", "inf"], ["--duration", "-inf"], ["--duration", "-1"],
    ["--duration", "1e9"], ["--duration", "1e-300"], ["--rate", "1e9"], ["--rate", "nan"], ["--substeps", "1e9"],
    ["--substeps", "-1"], ["--param", "kf=nan"], ["--param", "kf=inf"], ["--param", "kf=1e308"],
    ["--param", "kf=-1e7"], ["--param", "kf[9]=1"], ["--param", "kf[99999999999999999999]=1"], ["--param", "=1"],
    ["--param", "kf"], ["--param", "kf=abc"], ["--param", "KF=1"], ["--param", "kf=1\n2"], ["--param", ""],
    ["--disturbance", "1e9"], ["--controller", "\x1b[2J"],  # (argv cannot hold a NUL byte)
]


@pytest.mark.parametrize("bad", SIM_BAD, ids=lambda b: " ".join(b).replace("\n", "\\n").replace("\x1b", "ESC"))
def test_sim_bad_arguments(haac, tmp_path, bad):
    r = haac("sim", "--duration", "0.2", "--no-plots", *bad, "--out", "out", cwd=tmp_path)
    assert_fails(r, 2)
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("bad", [["--duration", "nan"], ["--param", "kf=inf"], ["--comm-timeout", "-1"]],
                         ids=lambda b: " ".join(b))
def test_hil_bad_arguments(haac, tmp_path, bad):
    r = haac("hil", "--can", "nosuch0", "--duration", "0.2", *bad, "--out", "out", cwd=tmp_path)
    assert_fails(r, 2)
    assert os.listdir(tmp_path) == []


def test_hil_nonexistent_can_interface(haac, tmp_path):
    r = haac("hil", "--can", "nosuch0", "--duration", "0.2", "--out", "out", cwd=tmp_path)
    assert_fails(r, 2, "--can nosuch0: no such interface")
    assert os.listdir(tmp_path) == []
    before = old_output(tmp_path / "out")
    r = haac("hil", "--can", "nosuch0", "--duration", "0.2", "--out", "out", cwd=tmp_path)
    assert_fails(r, 2, "no such interface")
    assert snapshot(tmp_path / "out") == before


@pytest.mark.parametrize("iface", ["", "lo"], ids=["empty", "lo_not_can"])
def test_hil_can_interface_that_is_not_a_can_interface(haac, tmp_path, iface):
    r = haac("hil", "--can", iface, "--duration", "0.2", "--no-plots", "--out", "out", cwd=tmp_path)
    assert_fails(r, 2, "CAN")
    assert os.listdir(tmp_path) == []


RIG = ["hil", "rig", "--controller", "haac", "--link", "sil", "--out", "out"]


@pytest.mark.parametrize("bad", [
    ["--speeds", ""], ["--speeds", "1600:300:100"], ["--speeds", "0"], ["--speeds", "300,0"], ["--speeds", "1e9"],
    ["--speeds", "abc"], ["--speeds", "300,,600"], ["--speeds", "nan:1600:100"], ["--speeds", "300:1600:nan"],
    ["--speeds", "300:1600:0"], ["--speeds", "300:1600:-100"], ["--speeds", "-300"],
    ["--dwell", "nan"], ["--dwell", "inf"], ["--dwell", "-1"], ["--dwell", "0"], ["--dwell", "1e9"],
    ["--dwell", "abc"], ["--dwell", ""], ["--seed", "x"],
], ids=lambda b: " ".join(b) or "empty")
def test_hil_rig_bad_arguments(haac, tmp_path, bad):
    r = haac(*RIG, *bad, cwd=tmp_path, timeout=30)
    assert_fails(r, 2)
    assert os.listdir(tmp_path) == []


def test_hil_rig_infinite_speed_range(haac, tmp_path):
    r = haac(*RIG, "--speeds", "300:inf:100", cwd=tmp_path, timeout=30)
    assert_fails(r, 2, "--speeds")
    assert os.listdir(tmp_path) == []


_ADDRESS_SPACE_CAP = r"""
import resource
with open("/proc/self/status") as f:
    vm = next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmSize:"))
resource.setrlimit(resource.RLIMIT_AS, (vm + (256 << 20), resource.RLIM_INFINITY))
"""


def test_hil_rig_absurd_number_of_speeds(haac, tmp_path):
    r = haac(*RIG, "--speeds", "300:1600:1e-300", cwd=tmp_path, hook=_ADDRESS_SPACE_CAP, timeout=30)
    assert_fails(r, 2, "--speeds")
    assert os.listdir(tmp_path) == []


# -- vib report arguments -------------------------------------------------------------------------------------

@pytest.mark.parametrize("bad", [
    ["--speed-step", "1e-300"], ["--speed-step", "1e300"], ["--speed-step", "nan"], ["--settle-s", "1e308"],
    ["--edge-s", "1e308"], ["--edge-s", "nan"], ["--block-s", "1e308"], ["--block-s", "1e5"],
    ["--min-rms-s", "1e308"], ["--highpass-hz", "1e-300"], ["--highpass-hz", "nan"], ["--fs", "1e9"],
    ["--fs", "inf"], ["--fs", "-800"], ["--order", "99999999999999999999"], ["--speed-range", "0:inf"],
    ["--label", "=x"], ["--dbc", "/nonexistent.dbc", "good.log"],
], ids=lambda b: " ".join(b))
def test_vib_report_bad_arguments(haac, base, tmp_path, bad):
    (tmp_path / "good.csv").write_bytes(base["csv"])
    (tmp_path / "good.log").write_bytes(base["log"])
    files = [] if bad[-1] == "good.log" else ["good.csv"]
    r = haac("vib", "report", *files, *bad, "--out", "out", "--no-plot", cwd=tmp_path)
    assert_fails(r, 2)
    assert sorted(os.listdir(tmp_path)) == ["good.csv", "good.log"]


# -- the harness itself ---------------------------------------------------------------------------------------

def test_fork_server_equals_python_m_haac(haac, base, tmp_path):
    """A forked run is the real CLI: same exit status, stdout and stderr as `python -m haac`."""
    (tmp_path / "bad.csv").write_bytes(base["csv"][:-3])
    for argv in (["vib", "report", "bad.csv", "--out", "out"], ["sim", "--duration", "nan", "--out", "out"]):
        forked = haac(*argv, cwd=tmp_path)
        r = subprocess.run([sys.executable, "-m", "haac", *argv], capture_output=True, text=True, cwd=tmp_path)
        assert (forked.code, forked.out, without_progress(forked.err)) == \
            (r.returncode, r.stdout, without_progress(r.stderr))
