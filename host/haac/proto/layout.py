"""The DBC protocol's identifiers per node: a base plus the node-ID.

haac.dbc describes node 1 and says how many low bits of an identifier are
the node-ID (the global attribute NodeIdBits): a message of node N has the
identifier base + N, base = the DBC's identifier - 1. Everything here is
derived from that, so the layout has one source:

    python -m haac.proto.layout                 writes firmware/proto/gen/haac_layout.h (make proto)
    python -m haac.proto.layout --node N -o F   a DBC of node N (to decode its bus logs)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cantools
from cantools.database.can import Database

from haac.proto.codec import DBC_PATH, load_db

REPO = Path(__file__).resolve().parents[3]
LAYOUT_H = REPO / "firmware" / "proto" / "gen" / "haac_layout.h"


class LayoutError(ValueError):
    """The DBC does not describe a per-node layout."""


def node_bits(db: Database | None = None) -> int:
    """Low bits of an identifier that are the node-ID (NodeIdBits); LayoutError without it."""
    db = db or load_db()
    attrs = getattr(db.dbc, "attributes", {}) if db.dbc is not None else {}
    if "NodeIdBits" not in attrs:
        raise LayoutError("haac.dbc has no NodeIdBits attribute")
    return int(attrs["NodeIdBits"].value)


def node_max(db: Database | None = None) -> int:
    """The largest node-ID of the layout."""
    return (1 << node_bits(db)) - 1


def bases(db: Database | None = None) -> dict[str, int]:
    """{message name: base identifier}; checks the layout (every DBC id is of
    node 1, bases distinct)."""
    db = db or load_db()
    bits = node_bits(db)
    mask = (1 << bits) - 1
    out = {}
    for m in db.messages:
        if m.frame_id & mask != 1:
            raise LayoutError(f"{m.name} (0x{m.frame_id:03X}) is not an identifier of node 1")
        out[m.name] = m.frame_id - 1
    if len(set(out.values())) != len(out):
        raise LayoutError("two messages share a base")
    return out


def frame_id(name_or_id: str | int, node: int, db: Database | None = None) -> int:
    """The identifier of a message for node N.

    Parameters
    ----------
    name_or_id : str or int
        The message's name, or its node-1 identifier.
    node : int
        Node-ID, 1..node_max.
    db : Database, optional
        The DBC (default haac.dbc).
    """
    db = db or load_db()
    if not 1 <= node <= node_max(db):
        raise LayoutError(f"node {node} outside 1..{node_max(db)}")
    fid = db.get_message_by_name(name_or_id).frame_id if isinstance(name_or_id, str) else int(name_or_id)
    return fid - 1 + node


def to_node(fid: int, node: int, bits: int) -> int:
    """A node-1 identifier moved to node N (the wire's).

    Parameters
    ----------
    fid : int
        Node-1 identifier.
    node : int
        Node-ID.
    bits : int
        NodeIdBits.
    """
    return (fid & ~((1 << bits) - 1)) | node


def from_node(fid: int, node: int, bits: int) -> int | None:
    """The node-1 identifier of a frame of node N, or None for another node's.

    Parameters
    ----------
    fid : int
        Identifier on the wire.
    node : int
        Node-ID.
    bits : int
        NodeIdBits.
    """
    mask = (1 << bits) - 1
    return (fid & ~mask) | 1 if fid & mask == node else None


def dbc_for_node(node: int, path: str | Path = DBC_PATH) -> str:
    """A DBC with every identifier of node N (for decoding its bus logs).

    Parameters
    ----------
    node : int
        Node-ID.
    path : str or Path
        The node-1 DBC (default haac.dbc).
    """
    db = cantools.database.load_file(str(path))
    if not isinstance(db, Database):
        raise LayoutError(f"{path} is not a CAN database")
    bits = node_bits(db)
    if not 1 <= node <= (1 << bits) - 1:
        raise LayoutError(f"node {node} outside 1..{(1 << bits) - 1}")
    for m in db.messages:
        m.frame_id = to_node(m.frame_id, node, bits)
    return db.as_dbc_string()


def render_header(db: Database | None = None) -> str:
    """firmware/proto/gen/haac_layout.h: the node bits, the ID macros, the bases."""
    db = db or load_db()
    bits = node_bits(db)
    b = bases(db)
    L = ["/*", " * haac_layout.h - the DBC protocol's identifiers per node: base + node-ID.",
         " * Generated from firmware/proto/haac.dbc (attribute NodeIdBits) by `make proto`",
         " * (host/haac/proto/layout.py); do not edit. The DBC's identifiers are node 1's.", " */",
         "#ifndef HAAC_LAYOUT_H", "#define HAAC_LAYOUT_H", "",
         f"#define HAAC_CAN_NODE_BITS {bits}u", f"#define HAAC_CAN_NODE_MAX {(1 << bits) - 1}u",
         f"#define HAAC_CAN_NODE_MASK 0x{(1 << bits) - 1:02X}u", "",
         "/* The identifier of a message (its HAAC_CAN_*_FRAME_ID, node 1's) for node n. */",
         "#define HAAC_CAN_ID(frame_id, n) (((frame_id) & ~HAAC_CAN_NODE_MASK) | (uint32_t)(n))", "",
         "/* The node-1 identifier of id (0 if id is not of node n). */",
         "#define HAAC_CAN_NODE1_ID(id, n) \\",
         "    ((((id) & HAAC_CAN_NODE_MASK) == (uint32_t)(n)) ? (((id) & ~HAAC_CAN_NODE_MASK) | 1u) : 0u)", "",
         "/* bases */"]
    for name, base in sorted(b.items(), key=lambda kv: kv[1]):
        L.append(f"#define HAAC_CAN_{_c(name)}_BASE 0x{base:03X}u")
    L += ["", "#endif /* HAAC_LAYOUT_H */", ""]
    return "\n".join(L)


def _c(name: str) -> str:
    out = ""
    for i, ch in enumerate(name):
        if ch.isupper() and i and (not name[i - 1].isupper() or (i + 1 < len(name) and name[i + 1].islower())):
            out += "_"
        out += ch.upper()
    return out


def main(argv: list[str] | None = None) -> int:
    """python -m haac.proto.layout: the C header, or with --node a DBC of that node."""
    ap = argparse.ArgumentParser(prog="python -m haac.proto.layout", description=__doc__.split("\n\n")[0])
    ap.add_argument("--node", type=int, help="write the DBC of this node instead of the C header")
    ap.add_argument("-o", "--out", help="output file (default: firmware/proto/gen/haac_layout.h, or stdout)")
    a = ap.parse_args(argv)
    try:
        if a.node is not None:
            text = dbc_for_node(a.node)
            if a.out:
                Path(a.out).write_text(text)
            else:
                sys.stdout.write(text)
            return 0
        out = Path(a.out) if a.out else LAYOUT_H
        out.write_text(render_header())
        print(f"generated {out}")
    except LayoutError as e:
        print(f"haac.dbc: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
