"""haac scope: a capture of the drive's trace buffer, or its post-mortem record, into files."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from haac.drive.trace import Trace, Trigger

NAME = "scope"
HELP = ("capture signals in the drive at the control rate (or its post-mortem record) into CSV, JSON, Parquet, "
        "PNG and a self-contained HTML page")
DESCRIPTION = """Set up the drive's trace (channels by name: telemetry signals such as S1, dictionary
objects such as 0x6064.0, k), arm it, wait until the capture is done and read it out over the
DBC protocol, or with --protocol canopen by the canopen package's SDO client (0x200A, 0x2009;
docs/trace.md). With --sil the in-process drive runs, enabled and stepped by this
command (sensors at rest); with --can IFACE the drive on that bus steps on its own sensors.
Writes DIR/trace.csv, trace.json, trace.parquet, trace.png and trace.html (one page, the data
and its plotter inside, opens offline). Names are checked against the DBC
and the dictionary before anything is sent; a refusal is one line and exit status 2."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``haac scope``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    where = p.add_mutually_exclusive_group()
    where.add_argument("--sil", action="store_true", help="the in-process drive (the default)")
    where.add_argument("--can", metavar="IFACE", help="a SocketCAN interface (vcan0)")
    p.add_argument("--interface", default="socketcan", metavar="NAME",
                   help="python-can interface of --can (default socketcan; virtual for tests)")
    p.add_argument("--protocol", choices=("dbc", "canopen"), default="dbc",
                   help="dbc (default) or canopen: the setup written to 0x200A and the readout by SDO block "
                   "upload of 0x2009 (the canopen package's SDO client; --can only, the drive stepped by its master)")
    p.add_argument("--node", type=int, default=1, help="the drive's node-ID (default 1)")
    p.add_argument("--channels", default="k,S1,S2", help="comma-separated names, 1..8 (default k,S1,S2)")
    p.add_argument("--trigger", default="immediate",
                   help="immediate | fault | emcy | sync:N | level|edge:CHANNEL:rising|falling|either:LEVEL")
    p.add_argument("--pre", type=int, default=0, metavar="PCT", help="pre-trigger part, 0..100 %% (default 0)")
    p.add_argument("--decimation", type=int, default=1, help="one record per N control steps (default 1)")
    p.add_argument("--minmax", action="store_true", help="min and max of each bin instead of one sample")
    p.add_argument("--post-mortem", action="store_true", help="read the post-mortem record instead of a capture")
    p.add_argument("--timeout", type=float, default=1.0, metavar="S", help="answer timeout (default 1 s)")
    p.add_argument("--wait", type=float, default=60.0, metavar="S",
                   help="--protocol canopen: how long the capture may take to be done (default 60 s)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--no-plot", action="store_true", help="skip trace.png (trace.html is always written)")


def run(args: argparse.Namespace) -> int:
    """``haac scope``: capture (or the post-mortem record) into DIR.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    import time

    from haac.drive import Drive
    from haac.drive import trace as tr
    from haac.errors import UsageError
    from haac.outdir import check_writable_parent

    channels = [c.strip() for c in args.channels.split(",") if c.strip()]
    trigger = tr.parse_trigger(args.trigger)
    check_writable_parent(args.out)
    if args.protocol == "canopen":
        if not args.can:
            raise UsageError("--protocol canopen: a drive on --can IFACE (the in-process drive of --sil is DBC)")
        if not 1 <= args.node <= 127:
            raise UsageError(f"--node {args.node}: a CANopen node-ID is 1..127")
        if not args.post_mortem:
            tr.plan(channels, trigger, args.pre, args.decimation)  # the names checked before the bus is opened
        return _canopen(args, channels, trigger)
    if args.can:
        import can

        bus = can.Bus(interface=args.interface, channel=args.can)
    else:
        from haac.drive.silbus import SilBus

        bus = SilBus()
    try:
        drive = Drive(bus, node=args.node, timeout_s=args.timeout)
        client = tr.TraceClient(drive)
        t0 = time.monotonic()
        if args.post_mortem:
            buf = client.read("post-mortem")
        else:
            step = None
            if not args.can:
                drive.enable()
                q, qd = [0.0, 0.0], [0.0, 0.0]

                def step() -> None:
                    drive.step(q, qd)
            client.setup(channels, trigger, args.pre, args.decimation, args.minmax)
            client.wait_done(step)
            t0 = time.monotonic()
            buf = client.read("capture")
        read_s = time.monotonic() - t0
        trace = tr.decode(buf)
    finally:
        bus.shutdown()
    return _write(args, trace, f"{'post-mortem record' if args.post_mortem else 'trace'}",
                  f", trigger at {trace.trigger_index}", len(buf), read_s)


def _write(args: argparse.Namespace, trace: Trace, what: str, extra: str, n_bytes: int, read_s: float) -> int:
    """The trace's files into ``args.out`` and its one-line summary; exit status 0."""
    from haac.outdir import OutputDir

    with OutputDir(args.out) as out:
        trace.write(out.file("trace.csv").parent, plot=not args.no_plot)
    print(f"{what}: {len(trace.t_s)} records x {len(trace.columns)} columns{extra}; {n_bytes} bytes read in "
          f"{read_s:.2f} s -> {args.out}")
    return 0


def _canopen(args: argparse.Namespace, channels: list[str], trigger: Trigger) -> int:
    """A capture (or the post-mortem record) of CANopen node ``args.node`` on ``args.can`` by the canopen
    package's SDO client: the setup written to 0x200A, armed, polled until done while the drive's master
    steps it, then the block upload of 0x2009 sub 1 (sub 2: the post-mortem record), into ``args.out``."""
    import time

    import canopen

    from haac.drive import trace as tr
    from haac.proto.od import EDS_PATH

    network = canopen.Network()
    network.connect(interface=args.interface, channel=args.can)
    try:
        node = network.add_node(canopen.RemoteNode(args.node, str(EDS_PATH)))
        node.sdo.RESPONSE_TIMEOUT = args.timeout
        buffer = "post-mortem" if args.post_mortem else "capture"
        if not args.post_mortem:
            tr.setup_canopen(node.sdo, channels, trigger, args.pre, args.decimation, args.minmax)
            tr.wait_canopen(node.sdo, args.wait)
        t0 = time.monotonic()
        buf = tr.read_canopen(node.sdo, buffer)
        read_s = time.monotonic() - t0
    finally:
        network.disconnect()
    trace = tr.decode(buf)
    sub = tr.OD_SUBS[buffer]
    return _write(args, trace, f"{'post-mortem record' if args.post_mortem else 'trace'} (CANopen node {args.node}, "
                  f"SDO block upload of 0x{tr.OD_INDEX:04X} sub {sub})",
                  "" if args.post_mortem else f", trigger at {trace.trigger_index}", len(buf), read_s)
