"""``haac flash``: update drives over CAN with a signed image (docs/update.md)."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from haac import image as im
from haac.errors import UsageError

NAME = "flash"
HELP = "update drives over CAN with a signed image (DBC protocol), several in parallel"
DESCRIPTION = """Update the firmware of one or several drives on one CAN bus with IMAGE (a .himg file:
`haac image sign`, or build/<target>/haac-drive.himg). For each drive: ask which image runs
(FirmwareInfo), send the image linked for the other slot (the drive erases it first, then takes the
data in a window of acknowledgements; a transfer that stalls resumes where the drive stopped), let
the drive verify it (its SHA-256 read back must be the image's, the signature the drive's key,
the board its own, the version not older unless --allow-downgrade), reset it into the new image and
wait until that image reports its version, confirmed. The drive keeps its parameters, node-ID,
protocol and bit rate. Exit status 1 with the drive's reason when any drive refused or failed.
The power stage stays off meanwhile: a drive in Run refuses the update."""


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
    p.add_argument("--node", type=int, metavar="N", help="the drive's node-ID (1..5 on the DBC protocol)")
    p.add_argument("--nodes", type=_nodes, metavar="LIST", help="several drives at once: 1-5, or 1,3,4")
    p.add_argument("--protocol", choices=["dbc", "canopen"], default="dbc",
                   help="dbc (default); canopen (CiA 302-3) is not implemented yet")
    p.add_argument("--can", default="vcan0", metavar="IFACE", help="CAN interface (default vcan0)")
    p.add_argument("--allow-downgrade", action="store_true", help="accept an image older than the running one")
    p.add_argument("--json", metavar="FILE", type=Path, help="also write the result per node (times, resumes) as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    """Run ``haac flash`` with the parsed `args`; returns the exit status."""
    import can

    from haac import flash as fl
    from haac.link.can import check_can_interface
    from haac.progress import Progress
    from haac.proto import layout

    if (args.node is None) == (args.nodes is None):
        raise UsageError("give --node N or --nodes LIST")
    nodes = [args.node] if args.node is not None else args.nodes
    if args.protocol == "canopen":
        raise UsageError("--protocol canopen: CiA 302-3 program download is not implemented yet (docs/update.md)")
    for n in nodes:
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
    check_can_interface(args.can)
    updates = [fl.DbcUpdate(n, images, allow_downgrade=args.allow_downgrade) for n in nodes]
    bar = Progress(1, label=f"flash {args.image.name} -> node{'s' if len(nodes) > 1 else ''} "
                   + ",".join(map(str, nodes)), enabled=not args.quiet, delay_s=0.5)

    def progress(done: int, total: int) -> None:
        bar.total = max(total, 1)
        bar.update(done)

    t0 = time.monotonic()
    with can.Bus(interface="socketcan", channel=args.can, receive_own_messages=False) as bus:
        fl.flash_dbc(bus, updates, progress)
    bar.close()
    wall = time.monotonic() - t0
    rows = []
    for u in updates:
        row = {"node": u.node, "ok": u.phase == fl.Phase.DONE, "error": u.error,
               "before": u.before.text() if u.before else None, "after": u.info.text() if u.info else None,
               "bytes": len(u.payload), "resumes": u.resumes,
               "erase_s": round(u.t_data - u.t_start, 3) if u.t_data else None,
               "transfer_s": None, "total_s": round(u.t_end - u.t_start, 3) if u.t_end else None}
        rows.append(row)
        if row["ok"]:
            print(f"node {u.node}: {row['before']} -> {row['after']} ({row['bytes']} B in {row['total_s']:.2f} s, "
                  f"{u.resumes} resumes)")
        else:
            print(f"node {u.node}: FAILED: {u.error}")
    if args.json is not None:
        args.json.write_text(json.dumps({"image": str(args.image), "wall_s": round(wall, 3), "nodes": rows}, indent=1))
    failed = [u for u in updates if u.phase != fl.Phase.DONE]
    if failed:
        raise fl.FlashError("; ".join(u.error or f"node {u.node}: failed" for u in failed))
    return 0
