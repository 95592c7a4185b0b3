"""haac bench: benchmarks that print numbers (no pass/fail; docs/performance.md).

  haac bench sim   real-time factor of the 10 s case 3 SIL run (800 Hz, 4 RK4
                   substeps), and where the time goes (cProfile)
  haac bench hil   lockstep steps per second over CAN; where vcan is native,
                   realtime round trip p50/p99/p99.9 and deadline misses
  haac bench vib   vibration chain throughput and peak memory (haac.vib.bench)
"""

import cProfile
import io
import json
import pstats
import time

from haac.errors import UsageError
from haac.sim import metrics as metricsmod
from haac.sim import runner
from haac.sim.link import SilLink
from haac.sim.scenario import Scenario

NAME = "bench"
HELP = "benchmarks that print numbers: sim (real-time factor), hil (CAN round trip), vib (throughput)"
DESCRIPTION = __doc__


def add_arguments(p):
    sub = p.add_subparsers(dest="bench", metavar="WHAT", required=True, parser_class=type(p))
    s = sub.add_parser("sim", help="real-time factor of the SIL run",
                       description="Real-time factor (simulated s per wall s) of the paper's case 3 SIL run: "
                                   "HAAC, disturbance (26), the firmware's float core in the loop, the Python "
                                   "plant. Target 100x on one core. Prints the figure and a cProfile split "
                                   "(plant, ctypes, frames, loop).")
    s.add_argument("--duration", type=float, default=10.0, metavar="S", help="simulated seconds (default 10)")
    s.add_argument("--rate", type=float, default=800.0, metavar="HZ", help="control rate (default 800 Hz)")
    s.add_argument("--substeps", type=int, default=4, metavar="N", help="RK4 substeps per period (default 4)")
    s.add_argument("--repeat", type=int, default=3, help="runs; the best is reported (default 3)")
    s.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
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
    try:
        from haac.vib import bench as vibbench
    except ImportError:
        vibbench = None
    if vibbench is not None:
        v = sub.add_parser("vib", help="vibration chain: samples/s and peak memory (24 h synthetic recording)",
                           description="Throughput (samples/s) and peak memory of the vibration chain over a "
                                       "synthetic 24 h recording at 800 Hz: in memory, from .npy and from CSV. "
                                       "Target 20 M samples/s, goal 40 M. With --fleet: the fleet engine's "
                                       "samples/s with 1 and 2 workers (goal: 1.8x).")
        vibbench.add_arguments(v)
        v.set_defaults(_bench_run=vibbench.run)


def bench_sim(args):
    if not 0.1 <= args.duration <= 600 or not 1 <= args.substeps <= 64 or args.repeat < 1:
        raise UsageError("duration 0.1..600 s, substeps 1..64, repeat >= 1")
    sc = Scenario(controller="haac", disturbance=1, duration_s=args.duration, rate_hz=args.rate,
                  substeps=args.substeps)
    best = None
    for _ in range(args.repeat):
        link = SilLink(sc)
        t0 = time.perf_counter()
        data, info = runner.run(sc, link, progress=False)
        wall = time.perf_counter() - t0
        best = wall if best is None else min(best, wall)
    rtf = sc.duration_s / best
    prof = cProfile.Profile()
    link = SilLink(sc)
    prof.enable()
    runner.run(sc, link, progress=False)
    prof.disable()
    st = pstats.Stats(prof)
    total = sum(v[2] for v in st.stats.values())
    groups = {"plant (RK4, haac.plant)": 0.0, "drive (ctypes call into the firmware)": 0.0,
              "frame encode/decode (haac.drive.frames)": 0.0, "loop, recording, rest": 0.0}
    for (fn, _line, name), v in st.stats.items():
        tt = v[2]
        if "plant" in fn:
            groups["plant (RK4, haac.plant)"] += tt
        elif "drive/sil.py" in fn or name in ("exchange",):
            groups["drive (ctypes call into the firmware)"] += tt
        elif "frames.py" in fn:
            groups["frame encode/decode (haac.drive.frames)"] += tt
        else:
            groups["loop, recording, rest"] += tt
    out = io.StringIO()
    st.stream = out
    st.sort_stats("tottime").print_stats(8)
    res = {"real_time_factor": rtf, "wall_time_s": best, "simulated_s": sc.duration_s, "steps": sc.steps,
           "rate_hz": sc.rate_hz, "substeps": sc.substeps, "target": 100.0,
           "profile_share": {k: v / total for k, v in groups.items()}}
    print(f"bench sim: case 3 (HAAC, disturbance 26), {sc.duration_s:g} s at {sc.rate_hz:g} Hz, "
          f"{sc.substeps} RK4 substeps, best of {args.repeat}")
    print(f"  wall {best:.3f} s -> real-time factor {rtf:.1f}x  (target >= 100x: "
          f"{'met' if rtf >= 100 else 'MISSED'})")
    print(f"  per step {best / sc.steps * 1e6:.1f} us")
    print("  where the time goes (cProfile, self time):")
    for k, v in res["profile_share"].items():
        print(f"    {v * 100:5.1f} %  {k}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=2)
    return 0


def bench_hil(args):
    from haac.hil.canlink import CanLink, interface_exists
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


def run(args):
    if args.bench == "sim":
        return bench_sim(args)
    if args.bench == "hil":
        return bench_hil(args)
    return args._bench_run(args)
