"""haac hil: a hardware-in-the-loop run over a SocketCAN interface."""

import argparse
import json
from typing import TYPE_CHECKING, Any

import numpy as np

from haac.commands.common import add_scenario_arguments, scenario_from_args
from haac.errors import HaacError, UsageError
from haac.link.can import CanLink, check_can_interface
from haac.hil.firmware import FirmwareProcess, on_firmware
from haac.outdir import OutputDir, check_writable_parent
from haac.proto.frames import CONTROLLERS
from haac.sim import metrics as metricsmod
from haac.run import runner
from haac.sim import output

if TYPE_CHECKING:
    from haac.plant.rig import RigPlant
    from haac.run.scenario import Scenario

DESCRIPTION = """Start the drive firmware (build/host-gcc/haac-drive) on a SocketCAN interface, run the
plant against it with python-can and stop both. Writes the same run.csv / metrics.json / figures
as `haac sim`, plus DIR/bus.log (the whole bus, candump log format) and DIR/firmware.log.
lockstep: the plant waits for each torque (deterministic: equals `haac sim` to the bit);
realtime: the plant runs on the wall clock, the metrics carry round trip, jitter and misses.
Where the kernel has no CAN, run it through hil/run-with-vcan (a QEMU guest with vcan)."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``haac hil`` (and of ``haac hil rig``).

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    add_scenario_arguments(p)
    p.add_argument("--mode", choices=["lockstep", "realtime"], default="lockstep", help="default lockstep")
    p.add_argument("--protocol", choices=["dbc", "canopen"], default="dbc",
                   help="dbc: the drive's own protocol (firmware/proto/haac.dbc, default); canopen: CiA 301/402 "
                        "with the canopen package as master, CSP with SYNC per step (lockstep only)")
    p.add_argument("--node", type=int, default=1, metavar="N",
                   help="the drive's node-ID (default 1): 1..127 with CANopen, 1..5 with the DBC protocol, whose "
                        "identifiers are node 1's plus (N-1) x 0x2C (docs/protocol.md)")
    p.add_argument("--can", default="vcan0", metavar="IFACE", help="CAN interface (default vcan0)")
    p.add_argument("--comm-timeout", type=int, default=None, metavar="N",
                   help="drive watchdog, periods without sensor data (default 10; in lockstep the wall-clock "
                        "limit is 4000 periods, the sequence numbers keep the 10)")
    p.add_argument("--out", metavar="DIR", help="output directory (required)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    sub = p.add_subparsers(dest="hil_what", metavar="rig", parser_class=type(p))
    r = sub.add_parser("rig", help="the section IV joint test rig at constant motor speeds (a recording)",
                       description="Run the joint test rig (section IV) with the drive at constant motor-speed "
                       "segments and write DIR/<controller>.csv (t_s, accel_g, speed_rpm, segment: the input of "
                       "`haac vib report`), DIR/<controller>.json, DIR/bus.log and DIR/firmware.log.")
    r.add_argument("--controller", choices=list(CONTROLLERS), required=True,
                   help="control law on the rig (the paper compares pdac and haac)")
    r.add_argument("--speeds", default="300:1600:100", metavar="START:STOP:STEP",
                   help="motor speeds in rpm, inclusive range or comma list (default 300:1600:100)")
    r.add_argument("--dwell", type=float, default=10.0, metavar="S", help="seconds per speed (default 10)")
    r.add_argument("--numeric", choices=["float", "fixed"], default="float",
                   help="numeric backend of the controller (default float)")
    r.add_argument("--link", choices=["can", "sil"], default="can",
                   help="can: the firmware process on --can (default); sil: the drive in-process")
    r.add_argument("--seed", type=int, default=1, help="noise seed of the plant (default 1)")
    r.add_argument("--rig-param", action="append", metavar="NAME=VALUE",
                   help="change a rig parameter (haac rig params lists them; e.g. k_nm_per_rad=84224.8); repeatable")
    r.add_argument("--can", default="vcan0", metavar="IFACE", help="CAN interface (default vcan0)")
    r.add_argument("--out", required=True, metavar="DIR", help="output directory")
    r.add_argument("--format", choices=["csv", "mf4", "parquet"], default="csv",
                   help="recording format: csv (default), mf4 (MDF4 channels accel_g, speed_rpm, segment) or "
                        "parquet (columns t_s, accel_g, speed_rpm, segment); all read by `haac vib report`")
    r.add_argument("--quiet", action="store_true", help="no progress bar")


def lockstep_step_timeout_s(wall_periods: int | None, rate_hz: float) -> float:
    """How long the plant waits for one torque: twice the drive's wall-clock
    watchdog (the drive faults first, and its fault is what the run reports),
    at least 2 s. A TCG guest on a loaded host stalls for seconds.

    Parameters
    ----------
    wall_periods : int or None
        The drive's wall-clock communication timeout in periods; None: it has none (2 s).
    rate_hz : float
        The control rate.
    """
    if wall_periods is None:
        return 2.0
    return max(2.0, 2.0 * wall_periods / rate_hz)


def run_hil(sc: "Scenario", iface: str, out: OutputDir, mode: str = "lockstep", comm_timeout: int | None = None,
            progress: bool = True, telem_decimation: int | None = None,
            node: int = 1) -> tuple[np.ndarray, dict[str, Any]]:
    """One HIL run writing bus.log / firmware.log into out; returns (data, metrics).

    Parameters
    ----------
    sc : haac.run.scenario.Scenario
        The run.
    iface : str
        The SocketCAN interface the drive process and the plant share.
    out : haac.outdir.OutputDir
        Where the logs go.
    mode : str
        ``lockstep`` (the plant waits for each torque) or ``realtime``.
    comm_timeout : int, optional
        The drive's communication timeout in missing periods (default 10).
    progress : bool
        Show a progress bar.
    telem_decimation : int, optional
        Telemetry every n-th step (default: as runner.run chooses).
    node : int
        The drive's node-ID (the DBC protocol's layout; 1 leaves the drive's default).
    """
    if comm_timeout is None:
        comm_timeout = 10
    # lockstep: the plant may run slower than real time (a TCG guest); the
    # sequence-number rule still trips after comm_timeout missing periods
    wall = None if mode == "realtime" else 4000
    step_timeout_s = lockstep_step_timeout_s(wall, sc.rate_hz)
    (data, info), link = on_firmware(
        iface, out, lambda link: runner.run(sc, link, progress=progress, realtime=mode == "realtime",
                                            telem_decimation=telem_decimation, step_timeout_s=step_timeout_s,
                                            configure_fn=runner.configure_with_drive),
        controller=sc.controller, numeric=sc.numeric, preset=sc.preset, rate_hz=sc.rate_hz, model=sc.model,
        comm_timeout=comm_timeout, comm_timeout_wall=wall, **({"node_id": node} if node != 1 else {}))
    m = metricsmod.compute(data, info, sc)
    m.update(link="can", interface=iface, mode=mode, frames_sent=link.sent, frames_received=link.received)
    return data, m


def run_rig_cmd(args: argparse.Namespace) -> int:
    """``haac hil rig``: the section IV rig run (in-process drive), its recording and summary.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    from haac.sim import rig
    from haac.link import SilLink
    from haac.run.scenario import Scenario
    try:
        speeds = rig.parse_speeds(args.speeds)
    except ValueError as e:
        raise UsageError(f"--{e}") from None
    if not 0.5 <= args.dwell <= 3600:
        raise UsageError("--dwell: expected 0.5..3600 s")
    from haac.ident.frf import rig_params
    from haac.plant.rig import RigPlant
    params = rig_params(args.rig_param)

    def plant() -> "RigPlant | None":
        return RigPlant(params, substeps=4, seed=args.seed, period_s=Scenario().h) if args.rig_param else None
    if args.link == "can":
        check_can_interface(args.can)
    check_writable_parent(args.out)
    with OutputDir(args.out) as out:
        if args.link == "sil":
            link = SilLink(Scenario(controller=args.controller, model="rig1", numeric=args.numeric))
            rec, info = rig.run_rig(args.controller, speeds, args.dwell, link, numeric=args.numeric, seed=args.seed,
                                    progress=not args.quiet, plant=plant())
        else:
            (rec, info), _ = on_firmware(
                args.can, out, lambda link: rig.run_rig(args.controller, speeds, args.dwell, link,
                                                        numeric=args.numeric, seed=args.seed,
                                                        progress=not args.quiet, plant=plant()),
                controller=args.controller, numeric=args.numeric, model="rig1", comm_timeout=10,
                comm_timeout_wall=100000)
        info["link"] = args.link
        if args.rig_param:
            info["rig_params"] = params.as_dict()
        name = f"{args.controller}.{args.format}"
        if args.format == "csv":
            rig.write_recording(out.file(name), rec)
        else:
            from haac.vib import writers
            writers.write_recording(out.file(name), rec, args.format)
        with open(out.file(f"{args.controller}.json"), "w") as f:
            json.dump(info, f, indent=2)
    if not args.quiet:
        print(f"rig {args.controller}: {len(speeds)} speeds x {args.dwell:g} s, {info['samples_received']} samples "
              f"({info['samples_lost']} lost, {info['samples_duplicated']} duplicated) -> "
              f"{args.out}/{name}")
    if info["samples_lost"] or info["samples_duplicated"]:
        raise HaacError(f"{info['samples_lost']} accelerometer samples lost, {info['samples_duplicated']} duplicated")
    return 0


def run(args: argparse.Namespace) -> int:
    """``haac hil``: a run of the drive process over a SocketCAN interface (or ``haac hil rig``).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    if getattr(args, "hil_what", None) == "rig":
        return run_rig_cmd(args)
    if not args.out:
        raise UsageError("--out DIR is required")
    sc = scenario_from_args(args)
    if args.comm_timeout is not None and not 1 <= args.comm_timeout <= 1000000:
        raise UsageError("--comm-timeout: expected 1..1000000")
    if not 1 <= args.node <= 127:
        raise UsageError("--node: expected 1..127")
    if args.protocol == "dbc":
        from haac.proto import layout
        if args.node > layout.node_max():
            raise UsageError(f"--node: the DBC protocol addresses nodes 1..{layout.node_max()} "
                             f"(haac.dbc's NodeIdMax); use --protocol canopen for more")
    if args.protocol == "canopen" and args.mode != "lockstep":
        raise UsageError("--protocol canopen runs in lockstep (the master sends SYNC once per step)")
    check_can_interface(args.can)
    check_writable_parent(args.out)
    with OutputDir(args.out) as out:
        if args.protocol == "canopen":
            from haac.hil.canopen_master import run_canopen_hil
            data, m, _ = run_canopen_hil(sc, args.can, out, node_id=args.node,
                                         comm_timeout=args.comm_timeout or 10, progress=not args.quiet)
        else:
            data, m = run_hil(sc, args.can, out, args.mode, args.comm_timeout, progress=not args.quiet,
                              node=args.node)
        output.write_run(out, data, m, plot=not args.no_plots, title=f"{sc.label()} HIL {args.mode}")
    if not args.quiet:
        rt = m.get("realtime")
        extra = (f"; round trip p50 {rt['round_trip_us']['p50']:.0f} us, p99.9 {rt['round_trip_us']['p99_9']:.0f} us, "
                 f"{rt['deadline_misses']} misses") if rt and rt["round_trip_us"]["p50"] is not None else ""
        print(f"{sc.label()} HIL {args.mode} on {args.can}: rms error {m['rms_error_rad'][0]:.3g}, "
              f"{m['rms_error_rad'][1]:.3g} rad{extra} -> {args.out}")
    return 0


def dumps(m: dict[str, Any]) -> str:
    """The metrics as indented JSON text.

    Parameters
    ----------
    m : dict
        The metrics.
    """
    return json.dumps(m, indent=2)
