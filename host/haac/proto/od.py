"""The CANopen object dictionary from its one source, firmware/proto/haac_od.toml
(and the controller parameters' table, firmware/proto/haac_params.toml: objects 0x2100 + ParamId).

    python -m haac.proto.od            (make gen) writes
        firmware/proto/gen/haac_od.h, firmware/proto/gen/haac_od.c   the firmware's tables
        firmware/proto/haac_drive.eds                                 the EDS (CiA 306)
        docs/canopen-od.md                                            the object reference

``load()`` gives the dictionary as Python objects (entries in index order);
tests/host/test_canopen_od.py regenerates everything into a temporary
directory and fails if a committed file differs.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from haac.proto import params as params_table
from haac.proto import registry
from haac.proto.files import generator_main, write_if_changed

REPO = Path(__file__).resolve().parents[3]
OD_SOURCE = REPO / "firmware" / "proto" / "haac_od.toml"
GEN_DIR = REPO / "firmware" / "proto" / "gen"
EDS_PATH = REPO / "firmware" / "proto" / "haac_drive.eds"
DOC_PATH = REPO / "docs" / "canopen-od.md"

# CiA 301 data types: code, bytes on the bus, C storage type, EDS name
TYPES = {
    "BOOLEAN": (0x01, 1, "uint8_t"),
    "INTEGER8": (0x02, 1, "int8_t"),
    "INTEGER16": (0x03, 2, "int16_t"),
    "INTEGER32": (0x04, 4, "int32_t"),
    "UNSIGNED8": (0x05, 1, "uint8_t"),
    "UNSIGNED16": (0x06, 2, "uint16_t"),
    "UNSIGNED32": (0x07, 4, "uint32_t"),
    "REAL32": (0x08, 4, "float"),
    "VISIBLE_STRING": (0x09, 0, "char"),
    "OCTET_STRING": (0x0A, 0, "uint8_t"),
    "INTEGER24": (0x10, 3, "int32_t"),
    "UNSIGNED24": (0x16, 3, "uint32_t"),
    "DOMAIN": (0x0F, 0, "uint8_t"),     # streamed through the application (co_node_domain)
}
SIGNED = {"INTEGER8", "INTEGER16", "INTEGER24", "INTEGER32"}
STRINGS = {"VISIBLE_STRING", "OCTET_STRING"}
ACCESS = ("const", "ro", "wo", "rw")
# the node-ID, the protocol and the bit rate: stored with the communication set, kept by a restore,
# loaded from a record of another parameter table, written by LSS store configuration
LSS_OBJECTS = (0x2000, 0x2001, 0x2005)
# bit rates (kbit/s) of CiA 305's table, in its order, and the EDS's [DeviceInfo] keys
LSS_BIT_RATES = (1000, 800, 500, 250, 125, 50, 20, 10)


class OdError(ValueError):
    """The OD source is inconsistent (the message says where)."""


@dataclass
class Entry:
    """One sub-index: what the firmware table and the EDS say about it."""
    index: int
    sub: int
    name: str
    type: str
    access: str
    loc: str                      # ram | rom | inline | app
    pdo: str | None = None        # "t" | "r"
    store: str | None = None      # "comm" | "app"
    hook: bool = False
    default: Any = None           # int, float, str, ("nodeid", add) or None
    value: Any = None             # const objects
    min: int | None = None
    max: int | None = None
    size: int = 0                 # bytes on the bus (strings: capacity)
    ram_path: str | None = None   # offsetof() designator in haac_od_ram_t
    rom_field: str | None = None  # field of haac_od_rom_t
    unit: str | None = None
    desc: str | None = None

    @property
    def code(self) -> int:
        """The CiA 301 data type code (0x0007 UNSIGNED32, ...)."""
        return TYPES[self.type][0]

    @property
    def ctype(self) -> str:
        """The C type of the value."""
        return TYPES[self.type][2]


@dataclass
class Object:
    """One object (index): a var, an array or a record, and its sub-indices."""

    index: int
    name: str
    kind: str                     # var | array | record
    c: str
    entries: list[Entry] = field(default_factory=list)
    desc: str | None = None
    source: str | None = None     # "result.FIELD": the drive writes the step's result into it


@dataclass
class Dictionary:
    """The whole dictionary as haac_od.toml gives it, ready for the generators."""

    device: dict[str, Any]
    store: dict[str, Any]
    objects: list[Object]
    ram_decls: list[str]          # C declarations of haac_od_ram_t's fields
    ram_types: list[str]          # struct types the fields use
    rom_decls: list[tuple[str, str]]  # (declaration, initialiser)
    joints: int
    params: int
    first_app: str | None         # first field of haac_od_ram_t outside 0x1000-0x1FFF

    @property
    def entries(self) -> list[Entry]:
        """Every sub-index of every object, in order."""
        return [e for o in self.objects for e in o.entries]


def _num(v: Any, where: str) -> int | float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise OdError(f"{where}: expected a number, got {v!r}")
    return v


def _default(v: Any, where: str) -> Any:
    """A default as stored: int/float/str, or ("nodeid", offset) for $NODEID+x."""
    if isinstance(v, str) and v.startswith("$NODEID"):
        rest = v[len("$NODEID"):].replace(" ", "")
        if rest == "":
            return ("nodeid", 0)
        if not rest.startswith("+"):
            raise OdError(f"{where}: only $NODEID+offset is supported, got {v!r}")
        return ("nodeid", int(rest[1:], 0))
    return v


def _pick(v: Any, i: int, n: int, where: str) -> Any:
    """Instance i of n of a value given once or as a list of n."""
    if isinstance(v, list):
        if len(v) != n:
            raise OdError(f"{where}: {len(v)} values for {n} instances")
        return v[i]
    return v


def _length(v: Any, joints: int, params: int, where: str) -> int:
    if v == "joints":
        return joints
    if v == "params":
        return params
    if isinstance(v, int) and 1 <= v <= 254:
        return v
    raise OdError(f"{where}: length must be 1..254, 'joints' or 'params', got {v!r}")


def _check_value(e: Entry, v: Any, where: str) -> None:
    if e.type in STRINGS:
        if not isinstance(v, str):
            raise OdError(f"{where}: a string object needs a string value")
        if len(v.encode()) > e.size:
            raise OdError(f"{where}: {v!r} is longer than the object ({e.size} bytes)")
        return
    if isinstance(v, tuple):
        return
    if e.type == "REAL32":
        _num(v, where)
        return
    if not isinstance(v, int) or isinstance(v, bool):
        raise OdError(f"{where}: expected an integer, got {v!r}")
    bits = TYPES[e.type][1] * 8
    lo, hi = (-(1 << (bits - 1)), (1 << (bits - 1)) - 1) if e.type in SIGNED else (0, (1 << bits) - 1)
    if e.type == "BOOLEAN":
        lo, hi = 0, 1
    if not lo <= v <= hi:
        raise OdError(f"{where}: {v} does not fit {e.type}")


def _entry(index: int, sub: int, spec: dict[str, Any], defaults: dict[str, Any], where: str,
           device: dict[str, Any]) -> Entry:
    """An Entry from a spec dict (object or sub) with inherited defaults."""
    s = {**defaults, **spec}
    t = s.get("type")
    if t not in TYPES:
        raise OdError(f"{where}: unknown type {t!r}")
    access = s.get("access")
    if access not in ACCESS:
        raise OdError(f"{where}: access must be one of {ACCESS}, got {access!r}")
    loc = s.get("loc", "rom" if access == "const" else "ram")
    if loc not in ("ram", "rom", "app"):
        raise OdError(f"{where}: loc must be ram, rom or app")
    if access == "const" and loc != "rom":
        raise OdError(f"{where}: a const object has its value in the table (loc rom)")
    if access != "const" and loc == "rom":
        raise OdError(f"{where}: only const objects live in ROM")
    size = TYPES[t][1]
    if t == "DOMAIN" and (loc != "app" or s.get("pdo") or s.get("store") or "default" in s):
        raise OdError(f"{where}: a DOMAIN lives in the application (loc app), is neither mapped, stored nor "
                      "given a default")
    if t in STRINGS:
        size = s.get("size") or (len(str(s.get("value", "")).encode()) if access == "const" else 0)
        if not 1 <= size <= 64:
            raise OdError(f"{where}: a string needs a size of 1..64 bytes")
    e = Entry(index=index, sub=sub, name=s["name"], type=t, access=access, loc=loc, pdo=s.get("pdo"),
              store=s.get("store"), hook=bool(s.get("hook", False)), min=s.get("min"), max=s.get("max"),
              size=size, unit=s.get("unit"), desc=_registry_lists(s.get("desc")))
    if e.pdo not in (None, "t", "r"):
        raise OdError(f"{where}: pdo must be 't' or 'r'")
    if e.pdo == "r" and "w" not in access:
        raise OdError(f"{where}: an RPDO-mappable object must be writable")
    if e.pdo and (loc != "ram" or t in STRINGS):
        raise OdError(f"{where}: only numeric RAM objects can be mapped")
    if e.store not in (None, "comm", "app"):
        raise OdError(f"{where}: store must be comm or app")
    if e.store and access != "rw":
        raise OdError(f"{where}: only read-write objects are stored")
    if e.store == "comm" and not 0x1000 <= index <= 0x1FFF and index not in LSS_OBJECTS:
        raise OdError(f"{where}: communication parameters are 0x1000-0x1FFF (and the node-ID, protocol, bit rate)")
    if access == "const":
        v = s.get("value")
        if isinstance(v, str) and v.startswith("device."):
            v = device[v[len("device."):]]
        if v is None:
            raise OdError(f"{where}: a const object needs a value")
        _check_value(e, v, where)
        e.value = v
    elif loc == "ram":
        if "default" not in s:
            raise OdError(f"{where}: a RAM object needs a default")
        e.default = _default(s["default"], where)
        if not isinstance(e.default, list):
            _check_value(e, e.default, where)
    for lim in ("min", "max"):
        v = getattr(e, lim)
        if v is not None:
            if e.type in STRINGS or e.type == "REAL32":
                raise OdError(f"{where}: limits are for integer objects")
            _check_value(e, v, where)
    return e


def _source(spec: dict[str, Any], kind: str, count: int, where: str) -> str | None:
    """The object's `source` ("result.FIELD"), checked for its form; haac.proto.trace checks the field."""
    v = spec.get("source")
    if v is None:
        return None
    if not isinstance(v, str) or re.fullmatch(r"result\.[a-z_][a-z0-9_]*", v) is None:
        raise OdError(f"{where}: source must be \"result.FIELD\" (a field of [result] in haac_telemetry.toml), "
                      f"not {v!r}")
    if kind not in ("var", "array") or count != 1 or spec.get("access") != "ro" or spec.get("loc", "ram") != "ram":
        raise OdError(f"{where}: an object with a source is one read-only var or array in RAM (the drive writes it)")
    return v


def load(path: str | Path = OD_SOURCE) -> Dictionary:
    """Parse and check the OD source; entries sorted by (index, sub)."""
    with open(path, "rb") as f:
        src = tomllib.load(f)
    device = src["device"]
    joints, params = int(device["joints"]), int(device["params"])
    objects: list[Object] = []
    ram_decls: list[str] = []
    ram_types: list[str] = []
    rom_decls: list[tuple[str, str]] = []

    specs = list(src.get("object", []))
    first_app = None
    if "param" in src:
        raise OdError("the controller parameters come from haac_params.toml, not [[param]] here")
    table = params_table.load()
    if (table.joints, table.n_params) != (joints, params):
        raise OdError(f"device.joints, params ({joints}, {params}) differ from haac_params.toml's [sizes] "
                      f"({table.joints}, {table.n_params})")
    for prm in table.params:
        spec = {"index": 0x2100 + prm.id, "name": prm.dbc_name, "c": "param_" + prm.name, "type": "REAL32",
                "access": "rw", "loc": "app", "store": "app", "hook": True, "unit": prm.unit or None,
                "desc": f"ParamId {prm.id} ({prm.dbc_name}), as ParamSet"}
        if prm.count > 1:
            spec.update(kind="array", length=prm.dim)
        specs.append(spec)
    for t in src.get("traj", []):
        specs.append({"index": 0x2200 + t["field"], "name": "Trajectory " + t["name"], "c": t["c"], "kind": "array",
                      "length": joints, "type": "REAL32", "access": "rw", "loc": "app",
                      "store": "app" if t.get("store", True) else None,
                      "hook": True, "unit": t.get("unit"), "desc": f"TrajSet.Field {t['field']} per joint"})

    def c_literal(e: Entry, v: Any) -> str:
        if e.type == "REAL32":
            return f"{float(v)!r}f"
        if e.type in STRINGS:
            return '"' + str(v).replace('"', '\\"') + '"'
        if e.type in SIGNED:
            return f"{v}"
        return f"0x{v:X}u" if v > 9 else f"{v}u"

    for spec in specs:
        where = f"object 0x{spec['index']:04X} ({spec.get('name')})"
        kind = spec.get("kind", "var")
        count = spec.get("count", 1)
        step = spec.get("index_step", 1)
        c = spec.get("c")
        if not c or not c.isidentifier():
            raise OdError(f"{where}: needs a C name (c)")
        common = {k: spec[k] for k in ("type", "access", "pdo", "store", "loc", "hook", "default", "value", "min",
                                       "max", "size", "unit", "desc") if k in spec}
        ram_fields: list[str] = []      # fields of the per-instance struct
        for i in range(count):
            index = spec["index"] + i * step
            name = spec["name"].replace("{n}", str(i + 1))
            if count > 1 and "{n}" not in spec["name"]:
                name = f"{name} axis {i + 1}"
            desc = spec.get("desc", "").replace("{n}", str(i + 1)) or None
            obj = Object(index=index, name=name, kind=kind, c=c if count == 1 else f"{c}{i + 1}", desc=desc,
                         source=_source(spec, kind, count, where))
            at = f"{c}[{i}]" if count > 1 else c
            if kind == "var":
                e = _entry(index, 0, {"name": name, **common}, {}, where, device)
                e.desc = desc
                if isinstance(e.default, list):
                    e.default = _default(_pick(e.default, i, count, where), where)
                    _check_value(e, e.default, where)
                if e.loc == "ram":
                    e.ram_path = at
                    if i == 0:
                        arr = f"[{count}]" if count > 1 else ""
                        strsz = f"[{e.size}]" if e.type in STRINGS else ""
                        ram_decls.append(f"{e.ctype} {c}{arr}{strsz};")
                elif e.loc == "rom":
                    e.rom_field = obj.c
                    strsz = f"[{e.size + 1}]" if e.type in STRINGS else ""
                    rom_decls.append((f"{e.ctype} {obj.c}{strsz};", c_literal(e, e.value)))
                obj.entries.append(e)
            elif kind == "array" or (kind == "record" and "length" in spec):
                # an array, or a record of `length` entries of one type (a PDO mapping: CiA 301
                # defines it as a RECORD, sub 0 the number of mapped objects)
                n = _length(spec.get("length"), joints, params, where)
                sub0_access = spec.get("sub0_access", "const")
                sub_names = spec.get("sub_names", [])
                sub0 = Entry(index=index, sub=0, name="Highest sub-index supported" if sub0_access == "const"
                             else spec.get("sub0_name", "Number of entries"), type="UNSIGNED8",
                             access=sub0_access, loc="inline" if sub0_access == "const" else "ram",
                             store=spec.get("store") if sub0_access == "rw" else None,
                             hook=sub0_access == "rw" and bool(spec.get("hook")), value=n, size=1,
                             max=n if sub0_access == "rw" else None, min=0 if sub0_access == "rw" else None)
                elems = _pick(spec.get("default"), i, count, where) if "default" in spec else None
                if sub0_access == "rw":
                    sub0.default = spec.get("sub0_default", len(elems) if isinstance(elems, list) else n)
                    sub0.ram_path = f"{at}.count"
                    if i == 0:
                        ram_fields.append("uint8_t count;")
                obj.entries.append(sub0)
                pattern = spec.get("sub_name", name + " {k}")
                for k in range(n):
                    ename = sub_names[k] if k < len(sub_names) else pattern.replace("{k}", str(k + 1))
                    espec = {kk: vv for kk, vv in common.items() if kk != "default"}
                    if espec.get("loc", "ram") == "ram" and espec.get("access") != "const":
                        espec["default"] = 0
                    e = _entry(index, k + 1, {"name": ename, **espec}, {}, where, device)
                    if e.loc == "ram":
                        if isinstance(elems, list):
                            e.default = elems[k] if k < len(elems) else 0
                        else:
                            e.default = _default(elems, where)
                        _check_value(e, e.default, where)
                        e.ram_path = f"{at}.value[{k}]"
                    elif e.loc == "rom":
                        raise OdError(f"{where}: const arrays are not supported")
                    obj.entries.append(e)
                if any(e.loc == "ram" for e in obj.entries[1:]) and i == 0:
                    t = obj.entries[1]
                    strsz = f"[{t.size}]" if t.type in STRINGS else ""
                    ram_fields.append(f"{t.ctype} value[{n}]{strsz};")
            elif kind == "record":
                subs = spec.get("subs", [])
                top = max(s["sub"] for s in subs)
                obj.entries.append(Entry(index=index, sub=0, name="Highest sub-index supported", type="UNSIGNED8",
                                         access="const", loc="inline", value=top, size=1))
                for s in subs:
                    swhere = f"{where} sub {s['sub']}"
                    sc = s.get("c")
                    if not sc or not sc.isidentifier():
                        raise OdError(f"{swhere}: needs a C name (c)")
                    e = _entry(index, s["sub"], s, {}, swhere, device)
                    if isinstance(e.default, list):
                        e.default = _default(_pick(e.default, i, count, swhere), swhere)
                        _check_value(e, e.default, swhere)
                    if e.loc == "ram":
                        e.ram_path = f"{at}.{sc}"
                        if i == 0:
                            strsz = f"[{e.size}]" if e.type in STRINGS else ""
                            ram_fields.append(f"{e.ctype} {sc}{strsz};")
                    elif e.loc == "rom":
                        e.rom_field = f"{obj.c}_{sc}"
                        strsz = f"[{e.size + 1}]" if e.type in STRINGS else ""
                        rom_decls.append((f"{e.ctype} {e.rom_field}{strsz};", c_literal(e, e.value)))
                    obj.entries.append(e)
            else:
                raise OdError(f"{where}: kind must be var, array or record")
            for e in obj.entries:
                if e.loc == "inline" and not 0 <= e.value <= 0xFFFF:
                    raise OdError(f"{where}: an inline constant must fit 16 bits")
            objects.append(obj)
        if spec["index"] >= 0x2000 and first_app is None and (ram_fields or any(
                e.loc == "ram" for o in objects[-count:] for e in o.entries)):
            first_app = c
        elif spec["index"] < 0x2000 and first_app is not None and any(
                e.loc == "ram" for o in objects[-count:] for e in o.entries):
            raise OdError(f"{where}: communication objects come before the others in the source")
        if ram_fields:
            tname = f"haac_od_{c}_t"
            ram_types.append("typedef struct {\n" + "".join(f"    {f}\n" for f in ram_fields) + f"}} {tname};")
            arr = f"[{count}]" if count > 1 else ""
            ram_decls.append(f"{tname} {c}{arr};")

    objects.sort(key=lambda o: o.index)
    seen = set()
    for o in objects:
        if o.index in seen:
            raise OdError(f"object 0x{o.index:04X} is defined twice")
        seen.add(o.index)
        subs = [e.sub for e in o.entries]
        if len(subs) != len(set(subs)):
            raise OdError(f"object 0x{o.index:04X}: a sub-index is defined twice")
    return Dictionary(device=device, store=src.get("store", {}), objects=objects, ram_decls=ram_decls,
                      ram_types=ram_types, rom_decls=rom_decls, joints=joints, params=params, first_app=first_app)


# ------------------------------------------------------------------ C tables

HEADER_NOTE = ("Generated from firmware/proto/haac_od.toml by `make gen` (host/haac/proto/od.py);\n"
               " * do not edit: tests/host/test_canopen_od.py fails when it is stale.")


def _flags(e: Entry) -> str:
    f = []
    if e.access in ("const", "ro", "rw"):
        f.append("CO_F_READ")
    if e.access in ("wo", "rw"):
        f.append("CO_F_WRITE")
    if e.pdo == "t":
        f.append("CO_F_TPDO")
    if e.pdo == "r":
        f.append("CO_F_RPDO")
    if e.store == "comm":
        f.append("CO_F_STORE_COMM")
    if e.store == "app":
        f.append("CO_F_STORE_APP")
    if e.hook:
        f.append("CO_F_HOOK")
    if isinstance(e.default, tuple) and e.index < 0x2000:
        f.append("CO_F_NODEID")
    return " | ".join(f) if f else "0u"


def _macro(o: Object) -> str:
    return "HAAC_OD_" + o.c.upper()


def _c_default(e: Entry) -> str:
    v = e.default
    if isinstance(v, tuple):
        return f"(uint32_t)node_id + 0x{v[1]:X}u" if v[1] else "node_id"
    if e.type == "REAL32":
        return f"{float(v)!r}f"
    if e.type in SIGNED:
        return f"{v}"
    return f"0x{v:X}u" if v >= 0x10000 else f"{v}u"


def bit_rates(od: Dictionary) -> list[int]:
    """The bit rates (kbit/s) of ``[device] baud_rates_kbit``, fastest first; each one of CiA 305's table."""
    rates = sorted(set(od.device["baud_rates_kbit"]), reverse=True)
    bad = [r for r in rates if r not in LSS_BIT_RATES]
    if bad or not rates:
        raise OdError(f"device.baud_rates_kbit: {bad or 'none'} (CiA 305's rates: {LSS_BIT_RATES})")
    return rates


def pdo_counts(od: Dictionary) -> tuple[int, int]:
    """(RPDOs, TPDOs): the communication parameter objects 0x1400-0x15FF and 0x1800-0x19FF, each with its
    mapping object; checked against ``[device] nr_of_rx_pdo, nr_of_tx_pdo``."""
    idx = {o.index for o in od.objects}
    rx = [i for i in idx if 0x1400 <= i <= 0x15FF]
    tx = [i for i in idx if 0x1800 <= i <= 0x19FF]
    for comm in rx + tx:
        if comm + 0x200 not in idx:
            raise OdError(f"object 0x{comm:04X}: a PDO communication parameter without its mapping 0x{comm + 0x200:04X}")
    counts = (len(rx), len(tx))
    if counts != (od.device["nr_of_rx_pdo"], od.device["nr_of_tx_pdo"]):
        raise OdError(f"device.nr_of_rx_pdo, nr_of_tx_pdo {od.device['nr_of_rx_pdo'], od.device['nr_of_tx_pdo']} "
                      f"differ from the dictionary's PDOs {counts}")
    return counts


def render_c(od: Dictionary) -> tuple[str, str]:
    """firmware/proto/gen/haac_od.h and haac_od.c: (header, source)."""
    entries = od.entries
    limits: list[tuple[int, int]] = []
    for e in entries:
        if e.min is not None or e.max is not None:
            bits = TYPES[e.type][1] * 8
            lo = e.min if e.min is not None else (-(1 << (bits - 1)) if e.type in SIGNED else 0)
            hi = e.max if e.max is not None else ((1 << (bits - 1)) - 1 if e.type in SIGNED else (1 << bits) - 1)
            if (lo, hi) not in limits:
                limits.append((lo, hi))
    n_store = sum(1 for e in entries if e.store)
    h = [f"/*\n * haac_od.h - the drive's CANopen object dictionary.\n * {HEADER_NOTE}\n */",
         "#ifndef HAAC_OD_H", "#define HAAC_OD_H", "", "#include <stdint.h>", '#include "haac_config.h"',
         '#include "co_od.h"', "",
         f"#if HAAC_MAX_JOINTS != {od.joints} || HAAC_MAX_PARAMS != {od.params}",
         f'#error "haac_od.toml is made for {od.joints} joints and {od.params} parameters (device.joints, params)"',
         "#endif", "",
         f"#define HAAC_OD_ENTRY_COUNT {len(entries)}u",
         f"#define HAAC_OD_STORED_COUNT {n_store}u",
         f"#define HAAC_OD_STORE_FORMAT {int(od.store.get('format_version', 1))}u",
         f"#define HAAC_OD_VENDOR_ID 0x{od.device['vendor_number']:08X}u",
         f"#define HAAC_OD_PRODUCT_CODE 0x{od.device['product_number']:08X}u",
         f"#define HAAC_OD_REVISION 0x{od.device['revision_number']:08X}u",
         "/* the bit rates (kbit/s) the drive takes (LSS, 0x2005): [DeviceInfo] BaudRate_* of the EDS */",
         f"#define HAAC_OD_BIT_RATES_KBIT {{{', '.join(f'{r}u' for r in bit_rates(od))}}}",
         f"#define HAAC_OD_BIT_RATE_COUNT {len(bit_rates(od))}u",
         f"#define HAAC_OD_RPDO_COUNT {pdo_counts(od)[0]}u",
         f"#define HAAC_OD_TPDO_COUNT {pdo_counts(od)[1]}u", "",
         "/* object indices */"]
    for o in od.objects:
        h.append(f"#define {_macro(o)} 0x{o.index:04X}u /* {o.kind.upper()} */")
    h += ["", *od.ram_types, "", "/* The dictionary's variables (caller-owned: one per node). */",
          "typedef struct {", *[f"    {d}" for d in od.ram_decls], "} haac_od_ram_t;", "",
          "/* Its constants. */", "typedef struct {", *[f"    {d}" for d, _ in od.rom_decls], "} haac_od_rom_t;",
          "", "extern const co_od_def_t haac_od;", "",
          "/* Areas of haac_od_defaults: the communication profile (0x1000-0x1FFF) and the rest. */",
          "#define HAAC_OD_AREA_COMM 1u", "#define HAAC_OD_AREA_APP 2u", "",
          "/* The variables of the areas to their defaults, COB-IDs relative to node_id (1..127). */",
          "void haac_od_defaults(haac_od_ram_t *ram, uint8_t node_id, unsigned areas);", "",
          "#endif /* HAAC_OD_H */", ""]
    c = [f"/*\n * haac_od.c - the drive's CANopen object dictionary: table, limits, defaults.\n * {HEADER_NOTE}\n */",
         "#include <stddef.h>", "#include <string.h>", '#include "haac_od.h"', "",
         "static const haac_od_rom_t rom = {", *[f"    {init}," for _, init in od.rom_decls], "};", ""]
    c.append("static const co_od_limit_t limits[] = {")
    c.append("    {0, 0}, /* 0: no limit */")
    for lo, hi in limits:
        c.append(f"    {{{lo}LL, {hi}LL}},")
    c += ["};", "", "static const co_od_entry_t entries[HAAC_OD_ENTRY_COUNT] = {"]
    for e in entries:
        if e.loc == "ram":
            loc, off = "CO_LOC_RAM", f"(uint16_t)offsetof(haac_od_ram_t, {e.ram_path})"
        elif e.loc == "rom":
            loc, off = "CO_LOC_ROM", f"(uint16_t)offsetof(haac_od_rom_t, {e.rom_field})"
        elif e.loc == "inline":
            loc, off = "CO_LOC_INLINE", f"{e.value}u"
        else:
            loc, off = "CO_LOC_APP", "0u"
        lim = 0
        if e.min is not None or e.max is not None:
            bits = TYPES[e.type][1] * 8
            lo = e.min if e.min is not None else (-(1 << (bits - 1)) if e.type in SIGNED else 0)
            hi = e.max if e.max is not None else ((1 << (bits - 1)) - 1 if e.type in SIGNED else (1 << bits) - 1)
            lim = limits.index((lo, hi)) + 1
        c.append(f"    {{0x{e.index:04X}u, 0x{e.sub:02X}u, 0x{e.code:02X}u, {_flags(e)}, {loc}, {e.size}u, {lim}u, "
                 f"{off}}}, /* {e.name} */")
    c += ["};", "",
          "const co_od_def_t haac_od = {entries, HAAC_OD_ENTRY_COUNT, limits, &rom, sizeof(haac_od_ram_t)};", "",
          "void haac_od_defaults(haac_od_ram_t *ram, uint8_t node_id, unsigned areas)", "{"]
    split = f"offsetof(haac_od_ram_t, {od.first_app})"
    areas: list[tuple[str, Callable[[Entry], bool], str]] = [
        ("HAAC_OD_AREA_COMM", lambda e: e.index < 0x2000, f"memset(ram, 0, {split});"),
        ("HAAC_OD_AREA_APP", lambda e: e.index >= 0x2000,
         f"memset((uint8_t *)ram + {split}, 0, sizeof *ram - {split});")]
    for area, test, clear in areas:
        c += [f"    if ((areas & {area}) != 0u) {{", f"        {clear}"]
        for e in entries:
            if e.loc != "ram" or not test(e):
                continue
            v = e.default
            if v in (0, 0.0, "") or v is None:
                continue
            if e.type in STRINGS:
                c.append(f"        memcpy(ram->{e.ram_path}, \"{v}\", {len(v.encode())}u);")
            elif e.type in ("UNSIGNED8", "INTEGER8", "UNSIGNED16", "INTEGER16", "BOOLEAN") and isinstance(v, tuple):
                c.append(f"        ram->{e.ram_path} = ({e.ctype})({_c_default(e)});")
            else:
                c.append(f"        ram->{e.ram_path} = {_c_default(e)};")
        c += ["    }"]
    c += ["}", ""]
    return "\n".join(h), "\n".join(c)


# ------------------------------------------------------------------- the EDS

def _eds_access(e: Entry) -> str:
    if e.access == "rw" and e.pdo == "r":
        return "rww"
    if e.access == "rw" and e.pdo == "t":
        return "rwr"
    return e.access


def _eds_value(e: Entry, v: Any) -> str:
    if isinstance(v, tuple):
        return f"$NODEID+0x{v[1]:X}" if v[1] else "$NODEID+0"
    if e.type in STRINGS:
        return str(v)
    if e.type == "REAL32":
        return repr(float(v))
    if e.type in SIGNED or v < 10:
        return str(v)
    return f"0x{v:0{TYPES[e.type][1] * 2}X}"


def render_eds(od: Dictionary) -> str:
    """firmware/proto/haac_drive.eds (CiA 306)."""
    d = od.device
    mandatory = [o for o in od.objects if o.index in (0x1000, 0x1001, 0x1018)]
    optional = [o for o in od.objects if o not in mandatory and (o.index < 0x2000 or o.index >= 0x6000)]
    manufacturer = [o for o in od.objects if 0x2000 <= o.index < 0x6000]
    L = ["; EDS of the HAAC joint drive (CiA 306 v1.3 format).",
         "; Generated from firmware/proto/haac_od.toml by `make gen`; do not edit.", "",
         "[FileInfo]", "FileName=haac_drive.eds", f"FileVersion={d['eds_file_version']}", "FileRevision=0",
         "EDSVersion=4.0", "Description=HAAC joint drive: CiA 301 slave with CiA 402 (CSP, CST), two axes",
         "CreationTime=12:00PM", "CreationDate=12-17-2026", "CreatedBy=host/haac/proto/od.py",
         "ModificationTime=12:00PM", "ModificationDate=12-17-2026", "ModifiedBy=host/haac/proto/od.py", "",
         "[DeviceInfo]", f"VendorName={d['vendor_name']}", f"VendorNumber=0x{d['vendor_number']:08X}",
         f"ProductName={d['product_name']}", f"ProductNumber=0x{d['product_number']:08X}",
         f"RevisionNumber=0x{d['revision_number']:08X}", f"OrderCode={d['order_code']}"]
    for rate in sorted(LSS_BIT_RATES):
        L.append(f"BaudRate_{rate}={1 if rate in bit_rates(od) else 0}")
    L += ["SimpleBootUpMaster=0", "SimpleBootUpSlave=1", "Granularity=8", "DynamicChannelsSupported=0",
          "GroupMessaging=0", f"NrOfRXPDO={pdo_counts(od)[0]}", f"NrOfTXPDO={pdo_counts(od)[1]}",
          f"LSS_Supported={1 if d.get('lss') else 0}", "", "[DummyUsage]"]
    for t in range(1, 8):
        L.append(f"Dummy{t:04X}=0")
    L += ["", "[Comments]", "Lines=4",
          "Line1=Position unit 2^-16 rad, velocity unit 2^-16 rad/s, torque 0x6071/0x6077 per mille of 0x6076.",
          "Line2=Axis 2 at +0x800; one state machine (0x6040/0x6041) for both axes: HAAC couples the joints.",
          "Line3=SDO server: expedited, segmented and block transfer (CRC), both directions; LSS slave with "
          "fastscan; a bit rate set by LSS or 0x2005 applies at the next reset.",
          "Line4=docs/canopen.md describes the state map, the PDO set and the choices.", ""]
    for title, objs in (("MandatoryObjects", mandatory), ("OptionalObjects", optional),
                        ("ManufacturerObjects", manufacturer)):
        L += [f"[{title}]", f"SupportedObjects={len(objs)}"]
        L += [f"{i + 1}=0x{o.index:04X}" for i, o in enumerate(objs)]
        L.append("")
    for o in od.objects:
        sec = f"{o.index:04X}"
        if o.kind == "var":
            L += [f"[{sec}]", *_eds_var(o.entries[0], o.name), ""]
        else:
            L += [f"[{sec}]", f"ParameterName={o.name}", f"ObjectType={'0x8' if o.kind == 'array' else '0x9'}",
                  f"SubNumber={len(o.entries)}", ""]
            for e in o.entries:
                L += [f"[{sec}sub{e.sub:X}]", *_eds_var(e, e.name), ""]
    return "\n".join(L)


def _registry_lists(desc: str | None) -> str | None:
    """A description with {laws}, {models} and {presets} replaced by the registry's lists
    (firmware/proto/haac_registry.toml): "0 HAAC, 1 PD-AC, 2 SM-AC"."""
    if desc is None:
        return None
    r = registry.table()
    lists = {"{laws}": ", ".join(f"{x.id} {x.label}" for x in r.laws),
             "{models}": ", ".join(f"{x.id} {x.name}" for x in r.models),
             "{presets}": ", ".join(f"{x.id} {x.name}" for x in r.presets)}
    for key, text in lists.items():
        desc = desc.replace(key, text)
    return desc


def _eds_var(e: Entry, name: str) -> list[str]:
    out = [f"ParameterName={name}", "ObjectType=0x7", f"DataType=0x{e.code:04X}", f"AccessType={_eds_access(e)}"]
    if e.type == "DOMAIN":
        return [*out, "PDOMapping=0"]  # a DOMAIN has no default value (CiA 306)
    if e.access == "const" or e.loc == "inline":
        out.append(f"DefaultValue={_eds_value(e, e.value)}")
    elif e.default is not None:
        out.append(f"DefaultValue={_eds_value(e, e.default)}")
    if e.min is not None:
        out.append(f"LowLimit={_eds_value(e, e.min)}")
    if e.max is not None:
        out.append(f"HighLimit={_eds_value(e, e.max)}")
    out.append(f"PDOMapping={1 if e.pdo else 0}")
    return out


# --------------------------------------------------------------- the reference

def render_doc(od: Dictionary) -> str:
    """docs/canopen-od.md."""
    L = ["# CANopen object dictionary", "",
         "Generated from `firmware/proto/haac_od.toml` by `make gen`; do not edit by hand. The same source "
         "makes the firmware's tables (`firmware/proto/gen/haac_od.{h,c}`) and the EDS "
         "(`firmware/proto/haac_drive.eds`); docs/canopen.md explains the choices.", "",
         "Access: const, ro, wo, rw. PDO: T mappable into a TPDO, R into an RPDO. Stored: by 0x1010 "
         "(comm = sub 2, app = sub 3, both sub 1). Where: RAM (the dictionary's variables), ROM (constants), "
         "app (read and written by the drive application: controller and trajectory parameters, store commands).",
         "", "| index | sub | name | type | access | PDO | stored | where | default | unit | notes |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for o in od.objects:
        for e in o.entries:
            dv = e.value if e.access == "const" or e.loc == "inline" else e.default
            dv = "" if dv is None else _eds_value(e, dv)
            name = o.name if (o.kind == "var" or e.sub == 0 and o.kind != "var") else e.name
            if o.kind != "var" and e.sub == 0:
                name = f"**{o.name}**: {e.name}"
            notes = (o.desc if (o.kind == "var" or e.sub == 0) else (e.desc if e.desc != o.desc else "")) or ""
            L.append(f"| 0x{o.index:04X} | {e.sub} | {name} | {e.type} | {e.access} | {(e.pdo or '').upper()} | "
                     f"{e.store or ''} | {e.loc.replace('inline', 'ROM').replace('rom', 'ROM').replace('ram', 'RAM')}"
                     f" | {dv} | {e.unit or ''} | {notes.replace('|', '/')} |")
    return "\n".join(L) + "\n"


def generate(out_gen: str | Path = GEN_DIR, out_eds: str | Path = EDS_PATH, out_doc: str | Path = DOC_PATH,
             source: str | Path = OD_SOURCE) -> list[Path]:
    """Write the four outputs (atomically); returns their paths.

    Parameters
    ----------
    out_gen : str or Path
        Directory of haac_od.h and haac_od.c.
    out_eds : str or Path
        The EDS.
    out_doc : str or Path
        The object reference (Markdown).
    source : str or Path
        The dictionary's source (haac_od.toml).
    """
    od = load(source)
    hdr, src = render_c(od)
    out_gen = Path(out_gen)
    out_gen.mkdir(parents=True, exist_ok=True)
    files = [(out_gen / "haac_od.h", hdr), (out_gen / "haac_od.c", src), (Path(out_eds), render_eds(od)),
             (Path(out_doc), render_doc(od))]
    for p, text in files:
        write_if_changed(p, text)
    return [p for p, _ in files]


def main(argv: list[str] | None = None) -> int:
    """python -m haac.proto.od (make gen): write every generated file; returns the exit status."""
    return generator_main(argv, "python -m haac.proto.od   (writes the tables, the EDS and docs/canopen-od.md)",
                          generate, errors=(OdError,), source="haac_od.toml")


if __name__ == "__main__":
    raise SystemExit(main())
