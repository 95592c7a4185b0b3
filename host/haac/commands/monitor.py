"""haac monitor: the drives on a bus, live in the browser (served on localhost)."""

import argparse

NAME = "monitor"
HELP = "a live view of the drives on a bus in the browser: state, faults, health, plots, parameters, recording"
DESCRIPTION = """Serve a page on http://127.0.0.1:PORT/ that shows every drive on the bus (state, fault,
health counters), plots chosen telemetry signals over the last 10 s at 20 Hz, reads and writes
parameters by name (the drive's Ack or refusal shown) and records every frame into Parquet (and
MDF4 when asammdf, the mdf extra, is installed) in --out. The page and its plotter are package
data: nothing is fetched from elsewhere. --sil runs the in-process drive on a virtual bus, in
RUN, to look at without hardware. Stop with Ctrl-C. docs/monitor.md."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``haac monitor``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    where = p.add_mutually_exclusive_group()
    where.add_argument("--can", metavar="IFACE", help="the CAN channel (vcan0, can0; default vcan0)")
    where.add_argument("--sil", action="store_true", help="the in-process drive in RUN on a virtual bus (a demo)")
    p.add_argument("--interface", default="socketcan",
                   help="python-can interface of --can: socketcan (default), virtual, ...")
    p.add_argument("--node", type=int, nargs="+", metavar="N", help="only these node-IDs (default: every one)")
    p.add_argument("--host", default="127.0.0.1", help="the address to serve on (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8765, help="the port (default 8765; 0: any free one)")
    p.add_argument("--out", default="out/monitor", metavar="DIR", help="where recordings go (default out/monitor)")
    p.add_argument("--window", type=float, default=10.0, metavar="S", help="plotted time span (default 10 s)")
    p.add_argument("--duration", type=float, metavar="S", help="stop after S seconds (default: at Ctrl-C)")


def run(args: argparse.Namespace) -> int:
    """``haac monitor``: serve until Ctrl-C (or --duration).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    import os
    import time

    import can

    from haac.errors import UsageError
    from haac.monitor import Monitor, MonitorServer
    from haac.proto import layout

    demo = None
    if args.sil:
        from haac.monitor.demo import SilDemo

        channel = f"haac-monitor-{os.getpid()}"
        demo = SilDemo(channel).start()
        bus = can.Bus(interface="virtual", channel=channel)
    else:
        try:
            bus = can.Bus(interface=args.interface, channel=args.can or "vcan0")
        except (can.CanError, OSError, ValueError, ImportError) as e:
            raise UsageError(f"cannot open {args.interface} channel {args.can or 'vcan0'}: {e}") from None
    try:
        try:
            monitor = Monitor(bus, nodes=args.node, window_s=args.window).start()
        except layout.LayoutError as e:
            raise UsageError(str(e)) from None
        server = MonitorServer(monitor, host=args.host, port=args.port, out=args.out)
        try:
            server.start()
        except OSError as e:
            raise UsageError(str(e)) from None
        print(f"haac monitor: {server.url} (nodes {', '.join(map(str, monitor.wanted))}); Ctrl-C stops", flush=True)
        try:
            end = None if args.duration is None else time.monotonic() + args.duration
            while end is None or time.monotonic() < end:
                time.sleep(0.2)
        except KeyboardInterrupt:
            pass
        server.stop()
        monitor.close()
        again = "" if demo is None else f"; the in-process drive was enabled again {demo.restarts} time(s)"
        print(f"haac monitor: {monitor.frames} frames from {len(monitor.nodes)} drive(s){again}")
    finally:
        bus.shutdown()
        if demo is not None:
            demo.close()
    return 0
