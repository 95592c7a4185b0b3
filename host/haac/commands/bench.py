"""haac bench: benchmarks that print numbers (no pass/fail; docs/performance.md).

  haac bench sim   real-time factor of the 10 s case 3 SIL run (800 Hz, 4 RK4
                   substeps), where the time goes (each part timed alone) and
                   the compile time of the compiled loop
  haac bench sweep runs per minute of 10 s case 3 runs with 1 and 2 workers
  haac bench hil   lockstep steps per second over CAN; where vcan is native,
                   realtime round trip p50/p99/p99.9 and deadline misses
  haac bench vib   vibration chain throughput and peak memory (haac.vib.bench)
"""

import argparse
import json
import os
import time
from pathlib import Path
from types import ModuleType
from typing import Any, cast

import numpy as np

from haac.errors import UsageError
from haac.sim import metrics as metricsmod
from haac.run import runner
from haac.link import SilLink
from haac.run.scenario import Scenario

DESCRIPTION = __doc__


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``haac bench`` (sim, sweep, hil, vib).

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    sub = p.add_subparsers(dest="bench", metavar="WHAT", required=True, parser_class=type(p))
    s = sub.add_parser("sim", help="real-time factor of the SIL run, where the time goes, compile time",
                       description="Real-time factor (simulated s per wall s) of the paper's case 3 SIL run: "
                                   "HAAC, disturbance (26), the firmware's float core in the loop, the plant, "
                                   "compiled (haac.run.fast), on one thread. Goal 500x, stretch 1000x. Prints "
                                   "the figure, the Python loop's for comparison, the time of each part of the "
                                   "loop (plant, drive, frames, loop, setup), each timed alone over the run's "
                                   "own inputs, and the first-call compile time with and without the cache.")
    s.add_argument("--duration", type=float, default=10.0, metavar="S", help="simulated seconds (default 10)")
    s.add_argument("--rate", type=float, default=800.0, metavar="HZ", help="control rate, 800..10000 Hz (default 800)")
    s.add_argument("--substeps", type=int, default=4, metavar="N", help="RK4 substeps per period (default 4)")
    s.add_argument("--repeat", type=int, default=5, help="runs; the best is reported (default 5)")
    s.add_argument("--no-compile", action="store_true", help="skip the compile-time measurement (two processes)")
    s.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    s.add_argument("--docs", metavar="FILE", help="also write the report into its section of FILE "
                   "(docs/performance.md)")
    w = sub.add_parser("sweep", help="runs/min of 10 s case-3 runs with 1 and 2 workers",
                       description="Runs per minute of a sweep of 10 s case-3 SIL runs (haac.engine with the "
                                   "sweep's run function) with 1 and with 2 workers: steady (after each worker's "
                                   "start-up) and end to end. Goals: >= 1000 runs/min on 2 cores, scaling 1 -> 2 "
                                   "workers >= 1.8x.")
    w.add_argument("--runs", type=int, default=400, help="runs per worker count (default 400)")
    w.add_argument("--workers", default="1,2", metavar="N,M", help="worker counts (default 1,2)")
    w.add_argument("--repeat", type=int, default=2, help="measurements per worker count, alternating; the best "
                   "is reported (default 2)")
    w.add_argument("--scheduler", default=None, metavar="ADDRESS|local", help="Dask instead of the process pool")
    w.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    w.add_argument("--docs", metavar="FILE", help="also write the report into its section of FILE "
                   "(docs/performance.md)")
    h = sub.add_parser("hil", help="lockstep steps/s and realtime round trip over CAN",
                       description="Starts the firmware process on IFACE and measures lockstep steps per second; "
                                   "then, unless --no-realtime, a realtime run at 800 Hz: round-trip latency "
                                   "p50/p99/p99.9, jitter and deadline misses. Needs a CAN interface (run "
                                   "through hil/run-with-vcan where the kernel has none).")
    h.add_argument("--can", default="vcan0", metavar="IFACE", help="CAN interface (default vcan0)")
    h.add_argument("--lockstep-seconds", type=float, default=5.0, metavar="S",
                   help="simulated seconds of the lockstep run (default 5)")
    h.add_argument("--realtime-seconds", type=float, default=60.0, metavar="S",
                   help="wall-clock seconds of the realtime run at 800 Hz (default 60)")
    h.add_argument("--no-realtime", action="store_true", help="skip the realtime run")
    h.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    vibbench = _vib_bench()
    if vibbench is not None:
        v = sub.add_parser("vib", help="vibration chain: samples/s and peak memory (24 h synthetic recording)",
                           description="Throughput (samples/s) and peak memory of the vibration chain over a "
                                       "synthetic 24 h recording at 800 Hz: in memory, from .npy and from CSV. "
                                       "Target 20 M samples/s, goal 40 M. With --fleet: the fleet engine's "
                                       "samples/s with 1 and 2 workers (goal: 1.8x).")
        vibbench.add_arguments(v)
        v.set_defaults(_bench_run=vibbench.run)


class _Report:
    """print(), and the same lines kept for --docs."""

    def __init__(self) -> None:
        self.lines: list[str] = []

    def __call__(self, line: str = "") -> None:
        print(line)
        self.lines.append(line)


DOC_INTRO = {
    "sim": "The compiled SIL loop (host/haac/run/fast.py) on the paper's case 3. Each part is timed alone "
           "as a compiled replay over the run's own inputs (host/haac/sim/perf.py); the loop's own work is the "
           "rest. The machine is shared: the load average is printed with the figures.",
    "sweep": "Runs per minute of 10 s case-3 runs through haac.engine with the sweep's run function "
             "(docs/sweeps.md); steady = after each worker's start-up.",
}


def _vib_bench() -> ModuleType | None:
    """haac.vib.bench, or None where its dependencies are missing."""
    try:
        from haac.vib import bench
    except ImportError:
        return None
    return bench


def write_doc_section(path: str | Path, name: str, lines: list[str]) -> None:
    """Put the report between `<!-- begin: haac bench NAME -->` and its end marker in path
    (appended, under a heading, when the file has none; mk/perf_report.py keeps these sections).

    Parameters
    ----------
    path : str or pathlib.Path
        The Markdown file (created when missing).
    name : str
        The benchmark (a key of DOC_INTRO): ``sim`` or ``sweep``.
    lines : list of str
        The report's lines, as printed.
    """
    begin, end = f"<!-- begin: haac bench {name} -->", f"<!-- end: haac bench {name} -->"
    block = "\n".join([begin, "", DOC_INTRO[name], "", "```", f"$ haac bench {name}", *lines, "```", "", end])
    p = Path(path)
    text = p.read_text() if p.exists() else ""
    if begin in text and end in text:
        text = text[:text.index(begin)] + block + text[text.index(end) + len(end):]
    else:
        if "<!-- begin: haac bench" not in text:
            text = text.rstrip("\n") + "\n\n## Host simulation (haac bench sim, haac bench sweep)\n"
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    p.write_text(text if text.endswith("\n") else text + "\n")


def _load_note() -> tuple[float | None, str]:
    """The load average against the cores, and a warning when others use the machine."""
    try:
        load = os.getloadavg()[0]
    except OSError:
        return None, ""
    cores = os.cpu_count() or 1
    note = (f"load average {load:.2f} on {cores} cores" +
            (": the machine is busy, the numbers are pessimistic and noisy (measure when `uptime` is quiet)"
             if load > 0.5 else ": quiet"))
    return load, note


def bench_sim(args: argparse.Namespace) -> int:
    """``haac bench sim``: the real-time factor of both loops, where the time goes, compile time.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    if (not 0.1 <= args.duration <= 600 or not 800 <= args.rate <= 10000 or not 1 <= args.substeps <= 64
            or args.repeat < 1):
        raise UsageError("--duration 0.1..600 s, --rate 800..10000 Hz, --substeps 1..64, --repeat >= 1")
    from haac.sim import perf

    sc = Scenario(controller="haac", disturbance=1, duration_s=args.duration, rate_hz=args.rate,
                  substeps=args.substeps)
    load0, note = _load_note()
    _, info = runner.run(sc, SilLink(sc), progress=False)  # compiled, or loaded from the cache
    wall, cpu = perf._measure(lambda link: runner.run(sc, link, progress=False), args.repeat, lambda: SilLink(sc))
    py_wall, py_cpu = perf._measure(lambda link: runner.run(sc, link, progress=False, loop="python"), 1,
                                    lambda: SilLink(sc))
    parts = perf.time_parts(sc, repeat=args.repeat)
    steps = sc.steps
    named = {"plant: RK4, 4 evaluations of eq. (1) per substep (numba)": parts["plant"],
             "drive: sil_exchange, the firmware's step with its frame handling (C)": parts["drive"],
             "frames: encode 2 sensor frames, decode torque and telemetry (numba)": parts["frames"]}
    named["loop: queue, recording, the rest (loop total minus the parts)"] = tuple(
        max(0.0, parts["loop_total"][i] - sum(v[i] for v in named.values())) for i in (0, 1))
    named["setup: boot the SIL drive, configure it over frames, disable (Python)"] = parts["setup"]
    comp = perf.compile_times() if not args.no_compile else None
    load1, note1 = _load_note()
    rtf, rtf_cpu = sc.duration_s / wall, sc.duration_s / cpu
    res = {"real_time_factor": rtf, "real_time_factor_cpu": rtf_cpu, "wall_time_s": wall, "cpu_time_s": cpu,
           "simulated_s": sc.duration_s, "steps": steps, "rate_hz": sc.rate_hz, "substeps": sc.substeps,
           "loop": info["loop"], "goal": 500.0, "stretch": 1000.0,
           "python_loop_real_time_factor": sc.duration_s / py_wall,
           "python_loop_real_time_factor_cpu": sc.duration_s / py_cpu,
           "parts_wall_cpu_s": named, "compile": comp, "load_average": [load0, load1],
           "frames_from_drive_per_step": parts["frames_out_per_step"]}
    out = _Report()
    out(f"bench sim: case 3 (HAAC, disturbance 26, float core), {sc.duration_s:g} s at {sc.rate_hz:g} Hz, "
        f"{sc.substeps} RK4 substeps, one thread, {info['loop']} loop, best of {args.repeat}")
    out(f"  {note1 or note}")
    out(f"  real-time factor {rtf:.0f}x (wall {wall * 1e3:.1f} ms); {rtf_cpu:.0f}x in CPU time of this thread "
        f"({cpu * 1e3:.1f} ms: without the time other processes held the core)")
    best = max(rtf, rtf_cpu)
    out(f"  goal >= 500x: {'met' if rtf >= 500 else ('met in CPU time' if rtf_cpu >= 500 else 'MISSED')}; "
        f"stretch 1000x: {'met' if best >= 1000 else 'missed'}")
    out(f"  per step {wall / steps * 1e6:.2f} us wall, {cpu / steps * 1e6:.2f} us CPU; the Python loop (the "
        f"reference): {sc.duration_s / py_wall:.1f}x wall, {sc.duration_s / py_cpu:.1f}x CPU")
    total = sum(v[1] for v in named.values())
    out(f"  where the time goes (each part timed alone over this run's own inputs, best of {args.repeat}, CPU time; "
        f"{parts['frames_out_per_step']:.1f} frames from the drive per step):")
    for k, (w, c) in named.items():
        out(f"    {c / total * 100:5.1f} %  {c / steps * 1e6:6.3f} us/step  ({w / steps * 1e6:6.3f} wall)  {k}")
    if comp:
        e, c = comp["empty"], comp["cached"]
        out(f"  first call in a fresh process: compile {e['first_run_s']:.2f} s (empty cache), "
            f"{c['first_run_s']:.2f} s with the cache; importing the compiled loop (numba) {c['import_s']:.2f} s")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=2)
    if args.docs:
        write_doc_section(args.docs, "sim", out.lines)
    return 0


def bench_sweep(args: argparse.Namespace) -> int:
    """``haac bench sweep``: runs per second of a sweep on the local pool or a Dask cluster.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    from haac import engine
    from haac.sweep.worker import run_one
    from haac.sweep.spec import parse

    if args.runs < 10:
        raise UsageError("--runs: at least 10")
    try:
        counts = [int(x) for x in args.workers.split(",")]
    except ValueError:
        raise UsageError(f"--workers: a list of counts like 1,2, got {args.workers!r}") from None
    if not counts or any(c < 1 for c in counts):
        raise UsageError("--workers: counts >= 1")
    # 10 s case-3 runs, each with its own sensor-noise seed so that no two are the same
    spec = parse({"base": {"controller": "haac", "disturbance": 1, "duration_s": 10.0, "sensor.q_noise_rad": 1e-6},
                  "grid": {"seed": list(range(args.runs))}}, "bench")
    tasks = list(spec.runs())
    load0, note = _load_note()
    res = {"runs": args.runs, "duration_s": 10.0, "engine": args.scheduler or "process pool", "by_workers": {}}
    out = _Report()
    out(f"bench sweep: {args.runs} runs of case 3 (10 s, 800 Hz) per worker count, "
        f"engine {res['engine']}, runs/min, best of {args.repeat}")
    out(f"  {note}")
    if args.repeat < 1:
        raise UsageError("--repeat: at least 1")
    for _ in range(args.repeat):
        for w in counts:
            t0 = time.perf_counter()
            stamps = []
            cpu = []
            failed = 0
            for _i, r in engine.run_tasks(run_one, tasks, workers=w, scheduler=args.scheduler):
                stamps.append(time.perf_counter() - t0)
                if isinstance(r, BaseException):
                    failed += 1
                    continue
                done = cast(dict[str, Any], r)
                failed += done["row"]["error"] is not None
                cpu.append(done["cpu_s"])
            total = stamps[-1]
            warm = min(len(stamps) - 1, 4 * w)  # after each worker's start-up (fork, cache load)
            steady = (len(stamps) - warm) / (stamps[-1] - stamps[warm - 1]) * 60 if warm else len(stamps) / total * 60
            m = {"runs_per_min": steady, "end_to_end_runs_per_min": len(stamps) / total * 60,
                 "start_up_s": stamps[warm - 1] if warm else 0.0, "wall_s": total, "failed": failed,
                 "cpu_per_run_s": float(np.median(cpu[warm:] or cpu))}
            if w not in res["by_workers"] or steady > res["by_workers"][w]["runs_per_min"]:
                res["by_workers"][w] = m
    for w in counts:
        m = res["by_workers"][w]
        first = min(args.runs - 1, 4 * w)
        out(f"  {w} worker{'s' if w > 1 else ' '}: {m['runs_per_min']:7.0f} runs/min steady "
            f"({m['end_to_end_runs_per_min']:.0f} end to end over {m['wall_s']:.1f} s, the first {first} runs "
            f"incl. start-up {m['start_up_s']:.1f} s); {m['cpu_per_run_s'] * 1e3:.1f} ms CPU per run"
            + (f", {m['failed']} failed" if m["failed"] else ""))
    if 1 in res["by_workers"] and 2 in res["by_workers"]:
        r1, r2 = res["by_workers"][1]["runs_per_min"], res["by_workers"][2]["runs_per_min"]
        res["scaling_1_to_2"] = r2 / r1
        c1, c2 = res["by_workers"][1]["cpu_per_run_s"], res["by_workers"][2]["cpu_per_run_s"]
        res["cpu_per_run_1_to_2"] = c2 / c1
        out(f"  2 workers: {r2:.0f} runs/min (goal >= 1000: {'met' if r2 >= 1000 else 'MISSED'}); "
            f"scaling 1 -> 2: {r2 / r1:.2f}x (goal >= 1.8x: {'met' if r2 / r1 >= 1.8 else 'MISSED'})")
        out(f"  CPU time per run with 2 workers / with 1: {c2 / c1:.2f}"
            + (" (a run costs the same: what scaling misses of 2x are the cores other processes held)"
               if c2 / c1 < 1.1 else ""))
    load1, note1 = _load_note()
    res["load_average"] = [load0, load1]
    out(f"  after: {note1}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=2)
    if args.docs:
        write_doc_section(args.docs, "sweep", out.lines)
    return 0


def bench_hil(args: argparse.Namespace) -> int:
    """``haac bench hil``: the realtime HIL run's latencies and deadline misses over a CAN interface.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    from haac.link.can import CanLink, interface_exists
    from haac.hil.firmware import FirmwareProcess
    import os
    import tempfile
    if not interface_exists(args.can):
        raise UsageError(f"--can {args.can}: no such interface (run through hil/run-with-vcan)")
    where = os.environ.get("HAAC_VCAN", "native?")
    res = {"vcan": where}
    with tempfile.TemporaryDirectory() as tmp:
        sc = Scenario(duration_s=args.lockstep_seconds)
        link = CanLink(args.can)
        fw = FirmwareProcess(args.can, sync="sensor", comm_timeout=10, comm_timeout_wall=100000, log_path=f"{tmp}/fw.log")
        try:
            fw.wait_idle(link)
            data, info = runner.run(sc, link, progress=False)
        finally:
            fw.stop()
            link.close()
        res["lockstep_steps_per_s"] = sc.steps / info["wall_time_s"]
        print(f"bench hil ({where}): lockstep {res['lockstep_steps_per_s']:.0f} steps/s "
              f"({sc.steps} steps, {info['wall_time_s']:.2f} s, real-time factor "
              f"{sc.duration_s / info['wall_time_s']:.2f}x)")
        if not args.no_realtime:
            if where == "vm":
                print("  realtime: skipped inside the TCG guest (not a fair test; needs native vcan)")
            else:
                sc = Scenario(duration_s=args.realtime_seconds)
                link = CanLink(args.can)
                fw = FirmwareProcess(args.can, sync="sensor", comm_timeout=10, log_path=f"{tmp}/fw2.log")
                try:
                    fw.wait_idle(link)
                    data, info = runner.run(sc, link, progress=False, realtime=True)
                finally:
                    fw.stop()
                    link.close()
                rt = metricsmod.realtime_figures(info)["realtime"]
                res["realtime"] = rt
                r = rt["round_trip_us"]
                print(f"  realtime {args.realtime_seconds:g} s at 800 Hz: round trip p50 {r['p50']:.0f} us, "
                      f"p99 {r['p99']:.0f} us, p99.9 {r['p99_9']:.0f} us, max {r['max']:.0f} us; "
                      f"deadline misses {rt['deadline_misses']}; start jitter p99 "
                      f"{rt['start_jitter_us']['p99']:.0f} us (target: 0 misses, p99.9 < 300 us)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=2)
    return 0


def run(args: argparse.Namespace) -> int:
    """Run the benchmark the command line names.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    if args.bench == "sim":
        return bench_sim(args)
    if args.bench == "sweep":
        return bench_sweep(args)
    if args.bench == "hil":
        return bench_hil(args)
    return args._bench_run(args)
