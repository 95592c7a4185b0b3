"""``haac flash``: update drives over CAN with a signed image (docs/update.md)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from haac import image as im
from haac.errors import UsageError

if TYPE_CHECKING:
    from haac import flash as fl
    from haac import flash_canopen as flc

NAME = "flash"
HELP = "update drives over CAN with a signed image (DBC protocol or CANopen CiA 302-3), several in parallel"
DESCRIPTION = """Update the firmware of one or several drives on one CAN bus with IMAGE (a .himg file:
`haac image sign`, or build/<target>/haac-drive.himg). For each drive: ask which image runs
(FirmwareInfo), send the image linked for the other slot (the drive erases it first, then takes the
data in a window of acknowledgements; a transfer that stalls resumes where the drive stopped), let
the drive verify it (its SHA-256 read back must be the image's, the signature the drive's key,
the board its own, the version not older unless --allow-downgrade), reset it into the new image and
wait until that image reports its version, confirmed. The drive keeps its parameters, node-ID,
protocol and bit rate. Exit status 1 with the drive's reason when any drive refused or failed.
The power stage stays off meanwhile: a drive in Run refuses the update.
With --protocol canopen the same steps go through CiA 302-3's objects with the `canopen` package's
SDO block download (0x1F51 clear, 0x1F50 program data, 0x1F57 flash status, 0x1F56 the SHA-256
prefix, 0x1F51 start and confirm; docs/update.md "CANopen"); node-IDs 1..127 there."""


def _nodes(text: str) -> list[int]:
    out: list[int] = []
    try:
        for part in text.split(","):
            lo, _, hi = part.partition("-")
            out += list(range(int(lo), int(hi or lo) + 1))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected N, N-M or a comma list, got '{text}'") from None
    if not out or len(set(out)) != len(out):
        raise argparse.ArgumentTypeError(f"'{text}': no node, or a node twice")
    return out


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``haac flash`` on parser `p`."""
    p.add_argument("image", type=Path, metavar="IMAGE", help="the signed image (.himg)")
    p.add_argument("--node", type=int, metavar="N", help="the drive's node-ID (1..5 on the DBC protocol, 1..127 CANopen)")
    p.add_argument("--nodes", type=_nodes, metavar="LIST", help="several drives at once: 1-5, or 1,3,4")
    p.add_argument("--protocol", choices=["dbc", "canopen"], default="dbc",
                   help="dbc (default), or canopen: CiA 302-3 program download by SDO block transfer")
    p.add_argument("--can", default="vcan0", metavar="IFACE", help="CAN interface (default vcan0)")
    p.add_argument("--timeout", type=float, default=0.3, metavar="S",
                   help="CANopen: the SDO answer timeout, s (default 0.3, the canopen package's)")
    p.add_argument("--no-broadcast", action="store_true",
                   help="DBC, several nodes: one data stream per node instead of one UpdateGroupData stream for all "
                        "drives that take the same image (the default; docs/update.md \"The group transfer\")")
    p.add_argument("--allow-downgrade", action="store_true", help="accept an image older than the running one")
    p.add_argument("--json", metavar="FILE", type=Path, help="also write the result per node (times, resumes) as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    """Run ``haac flash`` with the parsed `args`; returns the exit status."""
    import can

    from haac import flash as fl
    from haac.link import socket_queue
    from haac.link.can import check_can_interface
    from haac.progress import Progress
    from haac.proto import layout

    if (args.node is None) == (args.nodes is None):
        raise UsageError("give --node N or --nodes LIST")
    nodes = [args.node] if args.node is not None else args.nodes
    for n in nodes:
        if args.protocol == "canopen":
            if not 1 <= n <= 127:
                raise UsageError(f"node {n}: a CANopen node-ID is 1..127")
            continue
        try:
            layout.check_node(n)
        except ValueError as e:
            raise UsageError(f"node {n}: {e}") from None
    try:
        images = im.parse(args.image.read_bytes())
    except OSError as e:
        raise UsageError(f"{args.image}: {e.strerror}") from None
    except im.ImageError as e:
        raise UsageError(f"{args.image}: {e}") from None
    if args.protocol == "canopen" and args.allow_downgrade and not all(i.flags & im.FLAG_ALLOW_DOWNGRADE
                                                                       for i in images):
        raise UsageError("--allow-downgrade over CANopen: CiA 302-3 has no flag for it; sign the image with "
                         "`haac image sign --allow-downgrade`")
    if not args.timeout > 0:
        raise UsageError(f"--timeout {args.timeout}: expected a time > 0 s")
    check_can_interface(args.can)
    if args.protocol == "canopen":
        return _run_canopen(args, nodes, images)
    updates = [fl.DbcUpdate(n, images, allow_downgrade=args.allow_downgrade) for n in nodes]
    bar = Progress(1, label=f"flash {args.image.name} -> node{'s' if len(nodes) > 1 else ''} "
                   + ",".join(map(str, nodes)), enabled=not args.quiet, delay_s=0.5)

    def progress(done: int, total: int) -> None:
        bar.total = max(total, 1)
        bar.update(done)

    t0 = time.monotonic()
    with can.Bus(interface="socketcan", channel=args.can, receive_own_messages=False) as bus:
        socket_queue.enlarge_receive_queue(bus)
        groups = fl.flash_dbc(bus, updates, progress, broadcast=len(nodes) > 1 and not args.no_broadcast)
        _say_drops(socket_queue.socket_drops(bus))
    bar.close()
    wire = sum(u.frames_sent for u in updates) + sum(g.frames_sent for g in groups)
    return _report(args, updates, time.monotonic() - t0, wire)


def _say_drops(dropped: int | None) -> None:
    """A line on stderr when the host's socket lost frames (a lost answer explains a resume or a time-out)."""
    if dropped:
        print(f"haac flash: the host's CAN socket dropped {dropped} frames (its receive queue was full)", file=sys.stderr)


def _report(args: argparse.Namespace, updates: Sequence[fl.DbcUpdate | flc.CanopenUpdate], wall: float,
            wire_frames: int | None = None) -> int:
    """One line per node, the JSON, and FlashError if any node failed (DBC: `wire_frames` data frames sent)."""
    from haac import flash as fl

    rows = []
    for u in updates:
        row = {"node": u.node, "ok": u.ok, "error": u.error,
               "before": u.before.text() if u.before else None, "after": u.info.text() if u.info else None,
               "bytes": len(u.payload), "resumes": u.resumes,
               "erase_s": round(u.t_data - u.t_start, 3) if u.t_data else None,
               "total_s": round(u.t_end - u.t_start, 3) if u.t_end else None}
        if isinstance(u, fl.DbcUpdate):  # the frames of the stream it took (a group's are shared)
            row.update({"stream": "group" if u.group_frames is not None else "node", "data_frames": u.stream_frames,
                        "group_size": u.group_size if u.group_frames is not None else 1})
        rows.append(row)
        if u.ok:
            print(f"node {u.node}: {row['before']} -> {row['after']} ({row['bytes']} B in {row['total_s']:.2f} s, "
                  f"{u.resumes} resumes" + (f", {row['data_frames']} data frames on the {row['stream']} stream"
                                            if "stream" in row else "") + ")")
        else:
            print(f"node {u.node}: FAILED: {u.error}")
    if args.json is not None:
        args.json.write_text(json.dumps({"image": str(args.image), "protocol": args.protocol, "wall_s": round(wall, 3),
                                         "data_frames_on_wire": wire_frames, "nodes": rows}, indent=1))
    failed = [u for u in updates if not u.ok]
    if failed:
        raise fl.FlashError("; ".join(u.error or f"node {u.node}: failed" for u in failed))
    return 0

def _run_canopen(args: argparse.Namespace, nodes: list[int], images: list[im.Image]) -> int:
    """``haac flash --protocol canopen``: one thread a node, the `canopen` package as the master."""
    import threading

    import canopen

    from haac import flash_canopen as flc
    from haac.link import socket_queue
    from haac.progress import Progress

    updates = [flc.CanopenUpdate(n, images, sdo_timeout_s=args.timeout) for n in nodes]
    bar = Progress(1, label=f"flash {args.image.name} -> node{'s' if len(nodes) > 1 else ''} "
                   + ",".join(map(str, nodes)) + " (CiA 302-3)", enabled=not args.quiet, delay_s=0.5)
    lock = threading.Lock()

    def progress(_: int) -> None:
        with lock:
            bar.total = max(sum(len(u.payload) for u in updates), 1)
            bar.update(sum(u.sent for u in updates))

    t0 = time.monotonic()
    od = flc.load_eds()
    network = canopen.Network()
    network.connect(interface="socketcan", channel=args.can, can_filters=flc.host_filters(nodes))
    socket_queue.enlarge_receive_queue(network.bus)
    notifier = network.notifier
    assert notifier is not None  # connected
    heard = flc.Heard()
    notifier.add_listener(heard)
    try:
        threads = [threading.Thread(target=flc.flash_canopen_node, args=(network, u, progress, od), daemon=True)
                   for u in updates]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        _say_drops(socket_queue.socket_drops(network.bus))
        for u in updates:
            if u.silent and u.error is not None:
                u.error += f" ({heard.text(u.node)})"
    finally:
        network.disconnect()
    bar.close()
    return _report(args, updates, time.monotonic() - t0)
