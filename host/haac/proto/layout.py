"""The DBC protocol's identifiers per node: a base plus the node-ID.

haac.dbc holds node 1's identifiers (the drive's since its first release, so
node 1's frames and recorded logs stay as they were) and two global
attributes: NodeIdStride and NodeIdMax. A message of node N has the
identifier

    base + N * NodeIdStride,   base = node 1's identifier - NodeIdStride,

for N = 1..NodeIdMax. A message with the attribute NodeIndependent = 1
(UpdateGroupData, the data several drives take at once) keeps its one
identifier for every node; it must collide with no node's. The stride is the smallest multiple of 4 that keeps
every identifier of every node distinct and inside 11 bits for the most
nodes (5 at 0x2C); a multiple of 4 keeps the receive blocks aligned (the
sensor pair on 2, Command..ParamGet on 4), so an MCU filters each block of
any node with one mask. docs/protocol.md gives the table. Everything here is
derived from the DBC, so the layout has one source:

    python -m haac.proto.layout                 writes firmware/proto/gen/haac_layout.h (make proto)
    python -m haac.proto.layout --node N -o F   a DBC of node N (to decode its bus logs)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cantools
from cantools.database.can import Database, Message

from haac.proto.codec import DBC_PATH, load_db

REPO = Path(__file__).resolve().parents[3]
LAYOUT_H = REPO / "firmware" / "proto" / "gen" / "haac_layout.h"
ID_MAX = 0x7FF


class LayoutError(ValueError):
    """The DBC does not describe a per-node layout, or a node outside it."""


def _attr(db: Database, name: str) -> int:
    attrs = getattr(db.dbc, "attributes", {}) if db.dbc is not None else {}
    if name not in attrs:
        raise LayoutError(f"haac.dbc has no {name} attribute")
    return int(attrs[name].value)


def node_stride(db: Database | None = None) -> int:
    """Identifier distance between two consecutive nodes (NodeIdStride)."""
    return _attr(db or load_db(), "NodeIdStride")


def node_max(db: Database | None = None) -> int:
    """The largest node-ID of the layout (NodeIdMax)."""
    return _attr(db or load_db(), "NodeIdMax")


def node_independent(m: Message) -> bool:
    """Whether message `m` has one identifier for every node (its BO_ attribute NodeIndependent = 1).

    Parameters
    ----------
    m : Message
        A message of the DBC.
    """
    attrs = getattr(m.dbc, "attributes", {}) if m.dbc is not None else {}
    return "NodeIndependent" in attrs and int(attrs["NodeIndependent"].value) == 1


def message_id(m: Message, node: int, stride: int) -> int:
    """Message `m`'s identifier on node N: node 1's moved by the stride, unless it is node-independent.

    Parameters
    ----------
    m : Message
        A message of the DBC.
    node : int
        Node-ID.
    stride : int
        NodeIdStride.
    """
    return m.frame_id if node_independent(m) else to_node(m.frame_id, node, stride)


def check_node(node: int, db: Database | None = None) -> int:
    """node if it is a node of the layout, else LayoutError.

    Parameters
    ----------
    node : int
        Node-ID.
    db : Database, optional
        The DBC (default haac.dbc).
    """
    top = node_max(db)
    if not 1 <= int(node) <= top:
        raise LayoutError(f"node {node} outside 1..{top} (the DBC protocol's nodes, NodeIdMax)")
    return int(node)


def bases(db: Database | None = None) -> dict[str, int]:
    """{message name: base identifier} of the per-node messages; checks the layout: every
    identifier of every node 1..NodeIdMax (and each node-independent one, once) distinct and at
    most 0x7FF."""
    db = db or load_db()
    stride, top = node_stride(db), node_max(db)
    seen: dict[int, tuple[str, int]] = {}
    for m in db.messages:
        for n in range(1, top + 1) if not node_independent(m) else (0,):
            fid = message_id(m, max(n, 1), stride)
            who = f"{m.name} of node {n}" if n else f"{m.name} (every node's)"
            if fid > ID_MAX:
                raise LayoutError(f"{who} (0x{fid:X}) is not an 11-bit identifier")
            if fid in seen:
                other = seen[fid]
                theirs = f"{other[0]} of node {other[1]}" if other[1] else f"{other[0]} (every node's)"
                raise LayoutError(f"{who} and {theirs} share 0x{fid:03X}")
            seen[fid] = (m.name, n)
    return {m.name: m.frame_id - stride for m in db.messages if not node_independent(m)}


def independent_ids(db: Database | None = None) -> dict[str, int]:
    """{message name: identifier} of the node-independent messages (the same on every node).

    Parameters
    ----------
    db : Database, optional
        The DBC (default haac.dbc).
    """
    db = db or load_db()
    return {m.name: m.frame_id for m in db.messages if node_independent(m)}


def frame_id(name_or_id: str | int, node: int, db: Database | None = None) -> int:
    """The identifier of a message for node N.

    Parameters
    ----------
    name_or_id : str or int
        The message's name, or its node-1 identifier.
    node : int
        Node-ID, 1..NodeIdMax.
    db : Database, optional
        The DBC (default haac.dbc).
    """
    db = db or load_db()
    check_node(node, db)
    m = db.get_message_by_name(name_or_id) if isinstance(name_or_id, str) else db.get_message_by_frame_id(int(name_or_id))
    return message_id(m, node, node_stride(db))


def to_node(fid: int, node: int, stride: int) -> int:
    """A node-1 identifier moved to node N (the wire's); for a message that may be
    node-independent use :func:`message_id`.

    Parameters
    ----------
    fid : int
        Node-1 identifier.
    node : int
        Node-ID.
    stride : int
        NodeIdStride.
    """
    return fid + (node - 1) * stride


def node_maps(node: int, db: Database | None = None) -> tuple[dict[int, int], frozenset[int]]:
    """For a host talking to node N: {wire identifier: node-1 identifier} of
    node N's messages, and the identifiers of every other node's messages.

    Parameters
    ----------
    node : int
        Node-ID.
    db : Database, optional
        The DBC (default haac.dbc).
    """
    db = db or load_db()
    check_node(node, db)
    stride, top = node_stride(db), node_max(db)
    own = {message_id(m, node, stride): m.frame_id for m in db.messages}
    others = frozenset(to_node(m.frame_id, n, stride) for m in db.messages if not node_independent(m)
                       for n in range(1, top + 1) if n != node)
    return own, others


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
    check_node(node, db)
    stride = node_stride(db)
    for m in db.messages:
        m.frame_id = message_id(m, node, stride)
    return db.as_dbc_string()


def render_header(db: Database | None = None) -> str:
    """firmware/proto/gen/haac_layout.h: the stride, the largest node, the ID macro, the bases."""
    db = db or load_db()
    b = bases(db)
    L = ["/*", " * haac_layout.h - the DBC protocol's identifiers per node: base + node * stride.",
         " * Generated from firmware/proto/haac.dbc (attributes NodeIdStride, NodeIdMax) by",
         " * `make gen` (host/haac/proto/layout.py); do not edit. The DBC's identifiers are node 1's.", " */",
         "#ifndef HAAC_LAYOUT_H", "#define HAAC_LAYOUT_H", "",
         "#include <stdint.h>", "",
         f"#define HAAC_CAN_NODE_STRIDE 0x{node_stride(db):02X}u",
         f"#define HAAC_CAN_NODE_MAX {node_max(db)}u", "",
         "/* The offset of node n's identifiers from node 1's (HAAC_CAN_*_FRAME_ID). */",
         "#define HAAC_CAN_NODE_OFFSET(n) (((uint32_t)(n) - 1u) * HAAC_CAN_NODE_STRIDE)", "",
         "/* bases */"]
    for name, base in sorted(b.items(), key=lambda kv: kv[1]):
        L.append(f"#define HAAC_CAN_{_c(name)}_BASE 0x{base:03X}u")
    per_node = sorted((m for m in db.messages if not node_independent(m)), key=lambda m: m.frame_id)
    ids = [m.frame_id for m in per_node]
    ind = sorted(independent_ids(db).values())
    L += ["", "/* node 1's identifiers of every per-node message */", f"#define HAAC_CAN_MESSAGE_COUNT {len(ids)}u",
          "#define HAAC_CAN_MESSAGE_IDS {" + ", ".join(f"0x{i:03X}u" for i in ids) + "}"]
    L += ["", "/* the node-independent identifiers (NodeIndependent = 1): the same on every node, never offset */",
          f"#define HAAC_CAN_INDEPENDENT_COUNT {len(ind)}u",
          "#define HAAC_CAN_INDEPENDENT_IDS {" + ", ".join(f"0x{i:03X}u" for i in ind) + "}"]
    L += ["", "/* The node (1..HAAC_CAN_NODE_MAX) whose message id is, or 0 for an id of no node. */",
          "static inline uint32_t haac_can_node_of(uint32_t id)", "{", "    uint32_t n;", "",
          "    for (n = 1u; n <= HAAC_CAN_NODE_MAX; n++) {", "        switch (id - HAAC_CAN_NODE_OFFSET(n)) {"]
    L += [f"        case 0x{m.frame_id:03X}u: /* {m.name} */" for m in per_node]
    L += ["            return n;", "        default: break;", "        }", "    }", "    return 0u;", "}", "",
          "#endif /* HAAC_LAYOUT_H */", ""]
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
