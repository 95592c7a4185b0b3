"""Protocol constants come only from haac.proto: outside it, no module of the package writes
a frame identifier of the DBC as a hexadecimal literal, or a table of a DBC value table's
numbers by name (``{"haac": 0, "pdac": 1}``, ``{0: "HAAC", ...}``, ``{"kf": 12, ...}``); they import haac.proto.frames
(whose tables tests/host/test_protocol.py checks against the DBC)."""

import ast
import re
from pathlib import Path

from haac.proto import load_db

PACKAGE = Path(__file__).resolve().parents[2] / "host" / "haac"
# modules that write another protocol's numbers, which no DBC message is
OTHER_PROTOCOL = {"hil/canopen_master.py": "CANopen COB-ID bases (CiA 301: EMCY 0x80 + node)",
                  "flash_canopen.py": "CiA 302-3's program control values (0x80: confirm)"}


def _norm(name):
    return re.sub(r"[^a-z0-9]", "", str(name).lower())


def dbc_facts():
    db = load_db()
    ids = {m.frame_id for m in db.messages}
    tables = [{(_norm(k), v) for v, k in s.choices.items()} for m in db.messages for s in m.signals if s.choices]
    return ids, tables


def violations(rel, text, ids, tables):
    out = []
    tree = ast.parse(text)
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and type(node.value) is int and node.value in ids:
            src = ast.get_source_segment(text, node) or ""
            if src.lower().startswith("0x"):
                out.append(f"{rel}:{node.lineno}: frame id {src} (use haac.proto.frames)")
        elif isinstance(node, ast.Dict) and len(node.keys) >= 2:
            pairs = set()
            for k, v in zip(node.keys, node.values, strict=True):
                if isinstance(k, ast.Constant) and isinstance(v, ast.Constant):
                    if type(k.value) is int and isinstance(v.value, str):
                        k, v = v, k  # {0: "HAAC", ...}
                    if isinstance(k.value, str) and type(v.value) is int:
                        pairs.add((_norm(k.value), v.value))
            if any(len(pairs & t) >= 2 for t in tables):
                out.append(f"{rel}:{node.lineno}: a DBC value table retyped (use haac.proto.frames)")
    return out


def package_violations():
    ids, tables = dbc_facts()
    found = []
    for f in sorted(PACKAGE.rglob("*.py")):
        rel = f.relative_to(PACKAGE).as_posix()
        if rel.startswith("proto/") or rel in OTHER_PROTOCOL:
            continue
        found += violations(rel, f.read_text(), ids, tables)
    return found


def test_protocol_constants_only_in_haac_proto():
    assert package_violations() == []


def test_the_check_sees_a_retyped_constant():
    ids, tables = dbc_facts()
    assert violations("x.py", "TORQUE_ID = 0x110\n", ids, tables)
    assert violations("x.py", 'CONTROLLERS = {"haac": 0, "pdac": 1, "smac": 2}\n', ids, tables)
    assert violations("x.py", 'PARAM = {"period_us": 1, "kf": 12}\n', ids, tables)
    assert violations("x.py", 'NAMES = {0: "HAAC", 1: "PDAC", 2: "SMAC"}\n', ids, tables)
    assert not violations("x.py", 'MODELS = {"arm2": 0, "arm2-printed": 1, "rig1": 2}\nN = 256\n', ids, tables)
