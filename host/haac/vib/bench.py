"""``haac bench vib``: throughput and peak memory of the vibration chain.

Runs a synthetic recording (default 24 h at 800 Hz = 69.12 M samples, a
300-1600 rpm sweep of 14 equal segments, drift and noise) through the same
code as ``haac vib report`` (readers, segmentation, chain, report rows), each
case in a fresh child process pinned to one thread, and reports:

* ``memory``: samples generated on the fly and fed to the segmenter; the
  generation time is measured and subtracted: processing throughput only;
* ``npy``: a structured ``.npy`` file (memory-mapped, the fast path);
* ``csv``: a CSV file of fixed-width rows (31 bytes each, 2.1 GB for 24 h).

Per case: the time spent reading and parsing (inside the reader), the time
spent processing (segmentation + chain + spectra), samples/s of each and end
to end (after the imports and after loading numba's compiled chain, whose
time is reported as ``kernels_load_s``: a second or two once, per process),
and the child's peak RSS (VmHWM, else ``ru_maxrss``) with its peak after the imports. The
files are written to a temporary directory (``--tmpdir``, default /tmp) and
removed afterwards. Target: >= 20 M samples/s processing on one core, peak
RSS < 500 MB.

``--fleet``: the fleet engine instead (``haac vib fleet``'s code path): N
recordings of H hours each (``--fleet-recordings``, ``--fleet-hours``;
default 8 x 1 h, 23 M samples) as .npy files, analysed with 1 and with 2
workers of the local process pool (``--scheduler local``: a Dask
LocalCluster); samples/s by wall clock of each, and the scaling 2 / 1
(goal >= 1.8x). The pool's start (numba's code loaded in each worker) is
inside the time, as a user would see it. The workers' CPU time (local pool:
``RUSAGE_CHILDREN``) over the wall time says how many cores they really had:
on a machine shared with other jobs the second worker may get much less than
a core, and the scaling shows it.

Usage: ``haac bench vib [--hours H] [--cases memory,npy,csv] [--out DIR]``,
``haac bench vib --fleet [--fleet-recordings N] [--fleet-hours H]``
(``haac.commands.bench`` delegates here; ``python -m haac.vib.bench`` is the same).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING, Any, cast

import numpy as np

if TYPE_CHECKING:
    from haac.errors import InputError
    from haac.vib.readers import Samples
    from haac.vib.synth import Recording

SPEEDS = tuple(range(300, 1700, 100))
CASES = ("memory", "npy", "csv")
TARGET_SAMPLES_S = 20e6
GOAL_SAMPLES_S = 40e6
TARGET_PEAK_MB = 500.0
GOAL_FLEET_SCALING = 1.8


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``haac bench vib``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser.
    """
    parser.add_argument("--hours", type=float, default=24.0, help="recording length (default 24 h)")
    parser.add_argument("--cases", default=",".join(CASES),
                        help="comma-separated subset of memory,npy,csv (default all)")
    parser.add_argument("--fs", type=float, default=800.0, help="sample rate (default 800 Hz)")
    parser.add_argument("--tmpdir", default=None, help="where the temporary files go (default: the system's)")
    parser.add_argument("--out", default=None, metavar="DIR", help="also write bench_vib.json there")
    parser.add_argument("--repeat", type=int, default=1, help="runs per case; the fastest is reported")
    parser.add_argument("--quiet", action="store_true", help="only the final numbers")
    parser.add_argument("--fleet", action="store_true",
                        help="benchmark the fleet engine: samples/s with 1 and 2 workers, and the scaling")
    parser.add_argument("--fleet-recordings", type=int, default=8, metavar="N",
                        help="--fleet: recordings (default 8)")
    parser.add_argument("--fleet-hours", type=float, default=1.0, metavar="H",
                        help="--fleet: hours per recording (default 1)")
    parser.add_argument("--scheduler", default=None, metavar="local|ADDRESS",
                        help="--fleet: run on Dask instead of the local process pool")
    parser.add_argument("--child", default=None, help=argparse.SUPPRESS)
    parser.add_argument("--path", default=None, help=argparse.SUPPRESS)


def recording(hours: float, fs_hz: float) -> Recording:
    """A synthetic recording of `hours` over the benchmark's speeds.

    Parameters
    ----------
    hours : float
        Its length.
    fs_hz : float
        Its sample rate.
    """
    from haac.vib import synth

    seg_s = hours * 3600.0 / len(SPEEDS)
    return synth.sweep(SPEEDS, seg_s, amp_g=lambda s: 0.008 + 6e-6 * s, harmonics=((1, 1.0), (2, 0.3)),
                       fs_hz=fs_hz, noise_g=1e-4, drift_offset_g=0.01, drift_slope_g_s=1e-7,
                       drift_step_g=0.003, drift_tau_s=600.0, seed=7)


class _SynthReader:
    """A reader over a synthetic recording, generated block by block."""

    FORMAT = "memory"

    def __init__(self, rec: Recording, block_n: int = 1 << 18) -> None:
        from haac.vib.readers import SegmentMeta

        self.rec = rec
        self.block_n = block_n
        self.path = "<synthetic>"
        self.fs_hz = rec.fs_hz
        self.bytes_done = 0
        self.n_samples = 0
        self.segments = {i: SegmentMeta(i, int(round(s.speed_rpm * 10)), float(s.speed_rpm), 0)
                         for i, s in enumerate(rec.segments)}

    def error(self, message: str, line: int | None = None) -> InputError:
        from haac.errors import InputError

        return InputError(self.path, message, line)

    def info(self) -> dict[str, Any]:
        return {"format": self.FORMAT, "fs_hz": self.fs_hz, "n_samples": self.n_samples}

    def blocks(self) -> Iterator[Samples]:
        from haac.vib.readers import Samples

        for i, seg in enumerate(self.rec.segments):
            one = type(self.rec)(self.rec.fs_hz, [seg], self.rec.drift_offset_g, self.rec.drift_slope_g_s,
                                 self.rec.drift_step_g, self.rec.drift_tau_s, self.rec.noise_g, self.rec.seed + i)
            for _t, a, _s in one.blocks(self.block_n):
                self.n_samples += len(a)
                yield Samples(a, np.full(len(a), i, dtype=np.int64), 0)


class _Timed:
    """Wraps a reader; accumulates the time spent inside its block generator."""

    def __init__(self, reader: Any) -> None:
        self._r = reader
        self.read_s = 0.0
        self.read_cpu_s = 0.0

    def __getattr__(self, name: str) -> Any:
        return getattr(self._r, name)

    def blocks(self) -> Iterator[Samples]:
        it = self._r.blocks()
        while True:
            t0 = time.perf_counter()
            c0 = time.process_time()
            try:
                b = next(it)
            except StopIteration:
                self.read_s += time.perf_counter() - t0
                self.read_cpu_s += time.process_time() - c0
                return
            self.read_s += time.perf_counter() - t0
            self.read_cpu_s += time.process_time() - c0
            yield b


def _rss_mb() -> float:
    """Peak resident set of this process in MB.

    /proc/self/status VmHWM (Linux) belongs to this process's own address
    space; ``ru_maxrss`` is kept across execve and so would report the parent's
    resident size at fork time when that was larger.
    """
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except (OSError, ValueError, IndexError):
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _child(case: str, path: str | None, hours: float, fs_hz: float) -> int:
    """Run one case in this (child) process; print one JSON line."""
    from haac.vib import report
    from haac.vib.chain import ChainConfig, tune_allocator
    from haac.vib.recording import open_reader
    from haac.vib.segments import analyse

    import scipy.fft  # noqa: F401 - imports before the baseline RSS
    import scipy.signal  # noqa: F401

    tuned = tune_allocator()
    rss_imports = _rss_mb()
    from haac.vib import kernels

    k0 = time.perf_counter()
    kernels.warm()  # numba's compiled chain loaded (compiled on a first run) before the clock: like the imports
    kernels_s = time.perf_counter() - k0
    reader: Any
    if case == "memory":
        reader = _SynthReader(recording(hours, fs_hz))
    else:
        reader = open_reader(cast(str, path), case)
    timed: Any = _Timed(reader)
    t0 = time.perf_counter()
    c0 = time.process_time()
    fr = analyse(timed, ChainConfig(fs_hz=fs_hz))
    total = time.perf_counter() - t0
    total_cpu = time.process_time() - c0
    rows = report.speed_rows([fr])
    n = reader.n_samples
    proc = total - timed.read_s
    proc_cpu = total_cpu - timed.read_cpu_s
    out = {
        "case": case, "n_samples": n, "total_s": total, "read_s": timed.read_s, "process_s": proc,
        "total_cpu_s": total_cpu, "read_cpu_s": timed.read_cpu_s, "process_cpu_s": proc_cpu,
        "samples_per_s_end_to_end": n / total, "samples_per_s_process": n / proc,
        "samples_per_s_process_cpu": n / proc_cpu,
        "samples_per_s_read": n / timed.read_s if case != "memory" else None,
        "samples_per_s_read_cpu": n / timed.read_cpu_s if case != "memory" else None,
        "generate_s": timed.read_s if case == "memory" else None,
        "peak_rss_mb": _rss_mb(), "rss_after_imports_mb": rss_imports, "allocator_tuned": tuned,
        "kernels_load_s": kernels_s,
        "n_speeds": len(rows), "rms_accel_g_300rpm": rows[0]["rms_accel_g"] if rows else None,
    }
    print(json.dumps(out))
    return 0


def _run_child(case: str, path: str | None, args: argparse.Namespace) -> dict[str, Any]:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    cmd = [sys.executable, "-m", "haac.vib.bench", "--child", case, "--hours", repr(args.hours),
           "--fs", repr(args.fs)]
    if path:
        cmd += ["--path", path]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"bench child {case} failed: {p.stderr.strip().splitlines()[-1] if p.stderr else p.returncode}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def run(args: argparse.Namespace) -> int:
    """Run the benchmark cases and print their throughput.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    from haac.errors import UsageError
    from haac.vib import synth
    from haac.vib.chain import ChainConfig

    if args.child:
        return _child(args.child, args.path, args.hours, args.fs)
    if args.fleet:
        return run_fleet(args)
    cases = [c.strip() for c in args.cases.split(",") if c.strip()]
    bad = [c for c in cases if c not in CASES]
    if bad or not cases:
        raise UsageError(f"--cases: unknown {', '.join(bad) or '(none)'}; choose from {', '.join(CASES)}")
    if not (args.hours > 0):
        raise UsageError("--hours must be > 0")
    ChainConfig(fs_hz=args.fs).validate()  # a bad --fs is the chain's one-line error, before any child runs
    if args.out:
        from haac.outdir import check_writable_parent

        check_writable_parent(args.out)
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, file=sys.stderr, flush=True))
    rec = recording(args.hours, args.fs)
    results = {"hours": args.hours, "fs_hz": args.fs, "n_samples": rec.n_samples, "speeds_rpm": list(SPEEDS),
               "cpu": _cpu_name(), "loadavg_before": list(os.getloadavg()), "cases": {}}
    tmp = tempfile.mkdtemp(prefix="haac-bench-vib-", dir=args.tmpdir)
    try:
        for case in cases:
            path = None
            if case != "memory":
                path = os.path.join(tmp, f"rec.{case}")
                t0 = time.perf_counter()
                say(f"bench vib: writing {rec.n_samples / 1e6:.2f} M samples to {path} ...")
                if case == "npy":
                    synth.write_npy(path, rec)
                else:
                    synth.write_csv(path, rec, fixed=True)
                say(f"bench vib: wrote {os.path.getsize(path) / 1e9:.2f} GB in {time.perf_counter() - t0:.1f} s")
            best: dict[str, Any] | None = None
            for _ in range(max(args.repeat, 1)):
                say(f"bench vib: case {case} ...")
                r = _run_child(case, path, args)
                if best is None or r["total_s"] < best["total_s"]:
                    best = r
            assert best is not None  # at least one repeat
            if path:
                best["file_bytes"] = os.path.getsize(path)
                os.remove(path)
            results["cases"][case] = best
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    results["loadavg_after"] = list(os.getloadavg())
    results["verdict"] = _verdict(results)
    _print(results)
    if args.out:
        from haac.outdir import OutputDir

        with OutputDir(args.out) as out:
            out.file("bench_vib.json").write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    return 0


def run_fleet(args: argparse.Namespace) -> int:
    """``--fleet``: the same recordings with 1 and 2 workers of the fleet engine."""
    from dataclasses import replace

    from haac.errors import UsageError
    from haac.vib import fleet, synth
    from haac.vib.chain import ChainConfig

    if args.fleet_recordings < 2 or not args.fleet_hours > 0:
        raise UsageError("--fleet-recordings must be >= 2 and --fleet-hours > 0")
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, file=sys.stderr, flush=True))
    tmp = tempfile.mkdtemp(prefix="haac-bench-fleet-", dir=args.tmpdir)
    res = {"recordings": args.fleet_recordings, "hours_each": args.fleet_hours, "fs_hz": args.fs,
           "engine": args.scheduler or "local process pool", "cpu": _cpu_name(), "cpus": os.cpu_count(),
           "loadavg_before": list(os.getloadavg()), "runs": {}}
    try:
        tasks, n = [], 0
        for i in range(args.fleet_recordings):
            rec = recording(args.fleet_hours, args.fs)
            rec.seed = 7 + i
            path = os.path.join(tmp, f"j{i % 4}_day{i // 4:03d}.npy")
            synth.write_npy(path, rec)
            n += rec.n_samples
            tasks.append(fleet.Task(path, f"j{i % 4}", f"day{i // 4:03d}", "auto", None, 0.1, None,
                                    replace(ChainConfig(), fs_hz=args.fs), None, "error", "I", None))
        say(f"bench vib --fleet: {len(tasks)} recordings, {n / 1e6:.1f} M samples in {tmp}")
        for workers in (1, 2):
            say(f"bench vib --fleet: {workers} worker(s) ...")
            r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            out = fleet.run(tasks, workers=workers, scheduler=args.scheduler)
            wall = time.perf_counter() - t0
            r1 = resource.getrusage(resource.RUSAGE_CHILDREN)  # the pool's workers, joined at its shutdown
            cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
            bad = [r["error"] for r in out if r["error"]]
            if bad:
                raise RuntimeError(f"fleet bench: {bad[0]}")
            res["runs"][str(workers)] = {"wall_s": wall, "samples_per_s": n / wall, "workers_cpu_s": cpu,
                                         "cores_used": cpu / wall if wall > 0 else None}
        res["n_samples"] = n
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    res["loadavg_after"] = list(os.getloadavg())
    one, two = res["runs"]["1"]["samples_per_s"], res["runs"]["2"]["samples_per_s"]
    res["scaling"] = two / one
    res["scaling_goal_met"] = res["scaling"] >= GOAL_FLEET_SCALING
    print(f"haac bench vib --fleet: {res['recordings']} recordings x {res['hours_each']:g} h at {res['fs_hz']:g} Hz = "
          f"{n / 1e6:.2f} M samples, {res['engine']}, {res['cpus']} cpus ({res['cpu'] or 'cpu?'})")
    for w, r in res["runs"].items():
        used = "" if not r["workers_cpu_s"] else (f", workers' CPU {r['workers_cpu_s']:.2f} s = "
                                                   f"{r['cores_used']:.2f} cores busy of {w}")
        print(f"  {w} worker{'s' if w != '1' else ''}: {r['wall_s']:7.2f} s wall, {r['samples_per_s'] / 1e6:6.2f} M "
              f"samples/s{used}")
    la = res["loadavg_before"][0], res["loadavg_after"][0]
    print(f"  scaling 2/1: {res['scaling']:.2f}x (goal >= {GOAL_FLEET_SCALING:g}x: "
          f"{'met' if res['scaling_goal_met'] else 'NOT met'}); load average before/after {la[0]:.2f} / {la[1]:.2f}"
          + ("  (busy machine: the second worker competes with other jobs)" if max(la) > 0.5 else ""))
    if args.out:
        from haac.outdir import OutputDir

        with OutputDir(args.out) as o:
            o.file("bench_vib_fleet.json").write_text(json.dumps(res, indent=2) + "\n", encoding="utf-8")
    return 0


def _verdict(res: dict[str, Any]) -> dict[str, Any]:
    # CPU time of the child: "one core" throughput, robust to other load on the machine
    proc = [c["samples_per_s_process_cpu"] for c in res["cases"].values()]
    peak = [c["peak_rss_mb"] for c in res["cases"].values()]
    return {
        "process_samples_per_s_min": min(proc),
        "process_target_met": min(proc) >= TARGET_SAMPLES_S,
        "process_goal_met": min(proc) >= GOAL_SAMPLES_S,
        "peak_rss_mb_max": max(peak),
        "memory_target_met": max(peak) < TARGET_PEAK_MB,
    }


def _cpu_name() -> str | None:
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


def _print(res: dict[str, Any]) -> None:
    print(f"haac bench vib: {res['hours']:g} h at {res['fs_hz']:g} Hz = {res['n_samples'] / 1e6:.2f} M samples, "
          f"{len(res['speeds_rpm'])} speeds, one core ({res['cpu'] or 'cpu?'})")
    print("wall-clock seconds; MS/s = million samples per second (cpu: per CPU second of the child)")
    print(f"{'case':<8} {'total s':>8} {'read s':>8} {'proc s':>8} {'read MS/s':>10} {'proc MS/s':>10} "
          f"{'proc cpu':>9} {'e2e MS/s':>9} {'peak MB':>8} {'imports MB':>10} {'jit load s':>10}")
    for name, c in res["cases"].items():
        rd = "-" if c["samples_per_s_read"] is None else f"{c['samples_per_s_read'] / 1e6:.2f}"
        print(f"{name:<8} {c['total_s']:8.2f} {c['read_s']:8.2f} {c['process_s']:8.2f} {rd:>10} "
              f"{c['samples_per_s_process'] / 1e6:10.2f} {c['samples_per_s_process_cpu'] / 1e6:9.2f} "
              f"{c['samples_per_s_end_to_end'] / 1e6:9.2f} {c['peak_rss_mb']:8.1f} {c['rss_after_imports_mb']:10.1f} "
              f"{c.get('kernels_load_s', 0.0):10.2f}")
    la = res.get("loadavg_before")
    if la:
        print(f"load average before/after: {la[0]:.2f} / {res['loadavg_after'][0]:.2f} on {os.cpu_count()} cpus"
              + ("  (busy machine: numbers are pessimistic)" if max(la[0], res['loadavg_after'][0]) > 0.5 else ""))
    v = res["verdict"]
    print(f"processing (CPU time): {v['process_samples_per_s_min'] / 1e6:.2f} M samples/s (target >= "
          f"{TARGET_SAMPLES_S / 1e6:g}: {'met' if v['process_target_met'] else 'NOT met'}; goal >= "
          f"{GOAL_SAMPLES_S / 1e6:g}: {'met' if v['process_goal_met'] else 'NOT met'}); peak RSS "
          f"{v['peak_rss_mb_max']:.1f} MB (target < {TARGET_PEAK_MB:g}: {'met' if v['memory_target_met'] else 'NOT met'})")
    if "memory" in res["cases"]:
        print("  (memory: 'read s' is the synthetic generation time, excluded from processing)")


def main(argv: Sequence[str] | None = None) -> int:
    """``haac bench vib`` as a program of its own.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default: sys.argv).

    Returns
    -------
    int
        The exit status.
    """
    from haac.errors import HaacError

    p = argparse.ArgumentParser(prog="haac bench vib", description=__doc__.split("\n\n")[0])
    add_arguments(p)
    args = p.parse_args(argv)
    try:
        return run(args)
    except HaacError as e:
        print(f"haac bench vib: error: {e}", file=sys.stderr)
        return e.exit_code


if __name__ == "__main__":
    raise SystemExit(main())
