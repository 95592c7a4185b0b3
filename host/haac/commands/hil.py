"""haac hil: a hardware-in-the-loop run over a SocketCAN interface."""

import json

from haac.commands.common import add_scenario_arguments, scenario_from_args
from haac.errors import HaacError, UsageError
from haac.hil.canlink import CanLink, interface_exists
from haac.hil.firmware import FirmwareProcess
from haac.outdir import OutputDir, check_writable_parent
from haac.sim import metrics as metricsmod
from haac.sim import output, runner

NAME = "hil"
HELP = "run the firmware process against the plant over a CAN interface (lockstep or realtime)"
DESCRIPTION = """Start the drive firmware (build/host-gcc/haac-drive) on a SocketCAN interface, run the
plant against it with python-can and stop both. Writes the same run.csv / metrics.json / figures
as `haac sim`, plus DIR/bus.log (the whole bus, candump log format) and DIR/firmware.log.
lockstep: the plant waits for each torque (deterministic: equals `haac sim` to the bit);
realtime: the plant runs on the wall clock, the metrics carry round trip, jitter and misses.
Where the kernel has no CAN, run it through hil/run-with-vcan (a QEMU guest with vcan)."""


def add_arguments(p):
    add_scenario_arguments(p)
    p.add_argument("--mode", choices=["lockstep", "realtime"], default="lockstep", help="default lockstep")
    p.add_argument("--can", default="vcan0", metavar="IFACE", help="CAN interface (default vcan0)")
    p.add_argument("--comm-timeout", type=int, default=None, metavar="N",
                   help="drive watchdog, periods without sensor data (default 10 realtime, 2000 lockstep)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def run_hil(sc, iface, out, mode="lockstep", comm_timeout=None, progress=True):
    """One HIL run writing bus.log / firmware.log into out; returns (data, metrics)."""
    if comm_timeout is None:
        comm_timeout = 10 if mode == "realtime" else 2000
    link = CanLink(iface, out.file("bus.log"))
    fw = FirmwareProcess(iface, controller=sc.controller, numeric=sc.numeric, preset=sc.preset,
                         rate_hz=sc.rate_hz, sync="sensor", comm_timeout=comm_timeout,
                         log_path=out.file("firmware.log"))
    try:
        fw.wait_idle(link)
        data, info = runner.run(sc, link, progress=progress, realtime=mode == "realtime")
        link.drain(0.05)
    finally:
        status = fw.stop()
        link.close()
    if status != 0:
        raise HaacError(f"the drive process exited with status {status} (see {out.path}/firmware.log)")
    m = metricsmod.compute(data, info, sc)
    m.update(link="can", interface=iface, mode=mode, frames_sent=link.sent, frames_received=link.received)
    return data, m


def run(args):
    sc = scenario_from_args(args)
    if not interface_exists(args.can):
        raise UsageError(f"--can {args.can}: no such interface (create it with `ip link add dev {args.can} "
                         f"type vcan`, or run `hil/run-with-vcan -- haac hil ...`)")
    if args.comm_timeout is not None and not 1 <= args.comm_timeout <= 1000000:
        raise UsageError("--comm-timeout: expected 1..1000000")
    check_writable_parent(args.out)
    with OutputDir(args.out) as out:
        data, m = run_hil(sc, args.can, out, args.mode, args.comm_timeout, progress=not args.quiet)
        output.write_run(out, data, m, plot=not args.no_plots, title=f"{sc.label()} HIL {args.mode}")
    if not args.quiet:
        rt = m.get("realtime")
        extra = (f"; round trip p50 {rt['round_trip_us']['p50']:.0f} us, p99.9 {rt['round_trip_us']['p99_9']:.0f} us, "
                 f"{rt['deadline_misses']} misses") if rt and rt["round_trip_us"]["p50"] is not None else ""
        print(f"{sc.label()} HIL {args.mode} on {args.can}: rms error {m['rms_error_rad'][0]:.3g}, "
              f"{m['rms_error_rad'][1]:.3g} rad{extra} -> {args.out}")
    return 0


def dumps(m):
    return json.dumps(m, indent=2)
