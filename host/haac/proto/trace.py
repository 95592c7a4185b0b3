"""What the drive's trace can sample, from the telemetry table and the object dictionary.

    python -m haac.proto.trace      (make trace; part of make proto) writes
        firmware/proto/gen/haac_trace.h, firmware/proto/gen/haac_trace.c
        firmware/proto/gen/haac_od_telem.h   the writes of the step's result into the dictionary

A channel's source is one 32-bit number (docs/trace.md):

    1 .. N                   signal k of the telemetry table (haac_telemetry.toml, in frame order)
    index << 8 | sub         a dictionary object kept in the node's RAM (a number of at most 32 bits)
    0xFFFF0001               k, the trajectory step of the control step

The generated C gives the drive the raw word of telemetry signal k from the step's result and
the drive's fields, every source's type (how a trigger compares it) and its scale (physical =
raw x scale: the DBC's, or 2^-n for a dictionary unit of "2^-n ..."). The host resolves names with
``resolve`` (``S1``, ``TelemS.S1``, ``0x6064.0``, ``position_actual1``, ``k``) against the same
tables, before it sends anything. tests/host/test_trace_gen.py fails when a generated file is stale.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from haac.proto import od as od_table
from haac.proto import telemetry
from haac.proto.files import generator_main

REPO = Path(__file__).resolve().parents[3]
GEN_DIR = REPO / "firmware" / "proto" / "gen"
C_NAME = "haac_trace"
OD_TELEM_H = "haac_od_telem.h"
_BOUNDS = {"HAAC_MAX_JOINTS": "joints", "HAAC_MAX_PARAMS": "params"}

STEP_K = 0xFFFF0001
TYPES = ("f32", "i32", "u32")  # trace_type_t: TRACE_T_F32, _I32, _U32
_POW2_UNIT = re.compile(r"^2\^-(\d+)\s*(.*)$")


class UnknownSource(KeyError):
    """A channel or trigger name that neither the telemetry table nor the dictionary has."""

    def __str__(self) -> str:
        return str(self.args[0])


@dataclass(frozen=True)
class Source:
    """One thing a trace channel can sample.

    Attributes
    ----------
    id : int
        The source number the drive takes (TraceChannel.Source, object 0x2500).
    name : str
        Its canonical name: the DBC signal, ``0xIIII.S`` with the dictionary's C name, or ``k``.
    type : {"f32", "i32", "u32"}
        How the raw word reads.
    scale : float
        Physical value = raw x scale.
    unit : str
        The physical value's unit ("" when none).
    """

    id: int
    name: str
    type: str
    scale: float
    unit: str


def _od_scale(unit: str | None) -> tuple[float, str]:
    """(scale, unit of the physical value) of a dictionary unit such as "2^-16 rad"."""
    if not unit:
        return 1.0, ""
    m = _POW2_UNIT.match(unit.strip())
    if m:
        return 2.0 ** -int(m.group(1)), m.group(2)
    return 1.0, unit


@lru_cache(maxsize=1)
def _tables() -> tuple[tuple[telemetry.Signal, ...], dict[str, Source], dict[str, Source]]:
    """(telemetry signals in source order, names -> sources, aliases -> sources)."""
    from haac.proto.codec import load_db

    table = telemetry.load()
    db = load_db()
    signals = tuple(s for fr in table.frames for s in fr.signals)
    by_name: dict[str, Source] = {}
    alias: dict[str, Source] = {}
    for k, (fr, s) in enumerate(((fr, s) for fr in table.frames for s in fr.signals), start=1):
        dbc_sig = db.get_message_by_name(fr.message).get_signal_by_name(s.name)
        typ = "f32" if s.is_float else ("i32" if s.c_type.startswith("int") else "u32")
        src = Source(k, s.name, typ, float(dbc_sig.scale), dbc_sig.unit or "")
        by_name[s.name] = src
        alias[f"{fr.message}.{s.name}"] = src
    d = od_table.load()
    for o in d.objects:
        for e in o.entries:
            if e.loc != "ram" or e.type in od_table.STRINGS or e.size > 4:
                continue
            scale, unit = _od_scale(e.unit)
            typ = "f32" if e.type == "REAL32" else ("i32" if e.type in od_table.SIGNED else "u32")
            sid = e.index << 8 | e.sub
            name = f"0x{e.index:04X}.{e.sub}"
            src = Source(sid, name, typ, scale, unit)
            by_name[name] = src
            alias[f"0x{e.index:04x}.{e.sub}"] = src
            alias[f"0x{e.index:04X}:{e.sub}"] = src
            if o.kind == "var":
                alias[o.c] = src
                alias[f"0x{e.index:04X}"] = src
                alias[f"0x{e.index:04x}"] = src
            else:
                alias[f"{o.c}.{e.sub}"] = src
                alias[f"{o.c}[{e.sub}]"] = src
                if e.ram_path:
                    alias[f"{o.c}.{e.ram_path.rsplit('.', 1)[-1]}"] = src
    k_src = Source(STEP_K, "k", "u32", 1.0, "steps")
    by_name["k"] = k_src
    return signals, by_name, alias


def sources() -> dict[str, Source]:
    """Every source by its canonical name."""
    return dict(_tables()[1])


def resolve(name: str) -> Source:
    """The source a channel or trigger name means.

    Parameters
    ----------
    name : str
        A telemetry signal (``S1``, ``TelemS.S1``), a dictionary object (``0x6064.0``, ``0x6041``,
        ``position_actual1``, ``statusword``), or ``k``.

    Raises
    ------
    UnknownSource
        Neither table has it (the message lists what there is).
    """
    _, by_name, alias = _tables()
    src = by_name.get(name) or alias.get(name)
    if src is None:
        telem = ", ".join(n for n, s in by_name.items() if s.id < 0x100)
        raise UnknownSource(f"unknown channel {name!r}: not a telemetry signal ({telem}), a dictionary object "
                            "in RAM (0xIIII.S or its name, e.g. position_actual1, docs/canopen-od.md) or k")
    return src


def by_id(source_id: int) -> Source | None:
    """The source of number `source_id` (as a drive's header gives it), or None."""
    for s in _tables()[1].values():
        if s.id == source_id:
            return s
    return None


HEADER_NOTE = ("Generated from firmware/proto/haac_telemetry.toml, firmware/proto/haac.dbc and\n"
               " * firmware/proto/haac_od.toml by `make trace` (host/haac/proto/trace.py); do not edit.")


def render_c() -> tuple[str, str]:
    """(haac_trace.h, haac_trace.c)."""
    signals, by_name, _ = _tables()
    telem = [s for s in by_name.values() if s.id < 0x100]
    od_scales = sorted({(s.id, s.scale) for s in by_name.values() if 0x100 <= s.id < STEP_K and s.scale != 1.0})
    h = ["/*", f" * {C_NAME}.h - what the trace samples: the telemetry table's signals and the",
         " * dictionary's scales (docs/trace.md).", " *", f" * {HEADER_NOTE}", " */",
         "#ifndef HAAC_TRACE_GEN_H", "#define HAAC_TRACE_GEN_H", "", "#include <stdint.h>",
         '#include "ctrl_backend.h"', '#include "gen/haac_telem.h"', "",
         "/* Telemetry signals 1 .. HAAC_TRACE_TELEM_COUNT: "
         + ", ".join(s.name for s in telem) + ". */",
         f"#define HAAC_TRACE_TELEM_COUNT {len(telem)}u", "#define HAAC_TRACE_SOURCE_K 0xFFFF0001u", "",
         "typedef struct {", "    uint8_t type;  /* trace_type_t */", "    float scale;   /* physical = raw x scale */",
         "} haac_trace_signal_t;", "",
         "/* Signal k's type and scale at [k - 1]. */",
         "extern const haac_trace_signal_t haac_trace_signals[HAAC_TRACE_TELEM_COUNT];", "",
         "/* The raw word of telemetry signal k (1..HAAC_TRACE_TELEM_COUNT) of the step with result r",
         " * and the drive's fields drv (as the telemetry frame would carry it); 0 for another k. */",
         "uint32_t haac_trace_telem(uint32_t k, const ctrl_result_t *r, const haac_telem_drive_t *drv);", "",
         "/* The scale of the raw value of dictionary source index << 8 | sub (its unit \"2^-n ...\"), else 1. */",
         "float haac_trace_od_scale(uint32_t source);", "", "#endif /* HAAC_TRACE_GEN_H */", ""]
    c = ["/*", f" * {C_NAME}.c - see {C_NAME}.h.", " *", f" * {HEADER_NOTE}", " */", "#include <string.h>",
         f'#include "gen/{C_NAME}.h"', "",
         "const haac_trace_signal_t haac_trace_signals[HAAC_TRACE_TELEM_COUNT] = {"]
    c += [f"    {{{TYPES.index(s.type)}u, {s.scale!r}f}}, /* {s.id} {s.name} */" for s in telem]
    c += ["};", "", "static uint32_t bits_of(float f)", "{", "    uint32_t w;", "    memcpy(&w, &f, sizeof w);",
          "    return w;", "}", "",
          "uint32_t haac_trace_telem(uint32_t k, const ctrl_result_t *r, const haac_telem_drive_t *drv)", "{",
          "    switch (k) {"]
    for k, s in enumerate(signals, start=1):
        expr = s.c_source
        if s.is_float:
            val = f"bits_of({expr})"
        elif s.c_type.startswith("int"):
            val = f"(uint32_t)(int32_t)({s.c_type}){expr}"
        else:
            val = f"(uint32_t)({s.c_type}){expr}"
        line = f"    case {k}u: return {val};"
        if s.index not in (None, 0):
            c += [f"#if {s.bound} > {s.index}", line, "#endif"]
        else:
            c.append(line)
    c += ["    default:", "        (void)r;", "        (void)drv;", "        return 0u;", "    }", "}", "",
          "float haac_trace_od_scale(uint32_t source)", "{", "    switch (source) {"]
    c += [f"    case 0x{i:06X}u: return {sc!r}f; /* 0x{i >> 8:04X}.{i & 0xFF} */" for i, sc in od_scales]
    c += ["    default: return 1.0f;", "    }", "}", ""]
    return "\n".join(h), "\n".join(c)


def od_sources(table: telemetry.Table, d: od_table.Dictionary) -> list[tuple[od_table.Object, str, str]]:
    """The dictionary objects that take the step's result: (object, its result field, the field's length).

    Parameters
    ----------
    table : haac.proto.telemetry.Table
        The telemetry table (its [result] fields and its frames).
    d : haac.proto.od.Dictionary
        The dictionary (its objects' `source`).

    Raises
    ------
    haac.proto.telemetry.TelemetryError
        A frame's result signal whose field no object takes (unless the frame says canopen = false), an
        object's field that is not in [result], or an object whose length is not the field's.
    """
    result = dict(table.result)
    out: list[tuple[od_table.Object, str, str]] = []
    for o in d.objects:
        if o.source is None:
            continue
        fld = o.source.partition(".")[2]
        where = f"haac_od.toml: object 0x{o.index:04X} ({o.name})"
        if fld not in result:
            raise telemetry.TelemetryError(f"{where}: source {o.source} is not a field of haac_telemetry.toml's "
                                           f"[result] ({', '.join(result)})")
        bound = result[fld]
        n = len([e for e in o.entries if e.sub > 0]) if o.kind == "array" else 0
        want = getattr(d, _BOUNDS[bound]) if bound else 0
        if n != want:
            raise telemetry.TelemetryError(f"{where}: result.{fld} has {want or 'no'} elements "
                                           f"({bound or 'a scalar'}), the object {n or 'none (a var)'}")
        out.append((o, fld, bound))
    taken = {fld for _, fld, _ in out}
    for fr in table.frames:
        for s in fr.signals:
            if fr.canopen and s.source == "result" and s.field not in taken:
                raise telemetry.TelemetryError(
                    f"haac_telemetry.toml: {fr.message}.{s.name} takes result.{s.field}, which no CANopen object "
                    f"takes: give its object in haac_od.toml source = \"result.{s.field}\" (the drive then writes "
                    f"it), or the frame canopen = false")
    return out


def render_od_telem(table: telemetry.Table | None = None, d: od_table.Dictionary | None = None) -> str:
    """haac_od_telem.h: the write of the step's result into the objects that take it, and their list.

    Parameters
    ----------
    table : haac.proto.telemetry.Table, optional
        The telemetry table (default: the committed one).
    d : haac.proto.od.Dictionary, optional
        The dictionary (default: the committed one).
    """
    srcs = od_sources(table or telemetry.load(), d or od_table.load())
    writes: list[str] = []
    rows: list[str] = []
    for o, fld, _ in srcs:
        for e in o.entries:
            if o.kind == "array" and e.sub == 0:
                continue
            elem = f"{fld}[{e.sub - 1}]" if o.kind == "array" else fld
            writes.append(f"    ram->{e.ram_path} = r->{elem};")
            rows.append(f"        {{0x{e.index:04X}u, {e.sub}u, (uint16_t)offsetof(ctrl_result_t, {elem})}},")
    return "\n".join([
        "/*", f" * {OD_TELEM_H} - the dictionary objects that take the step's result (haac_od.toml's",
        " * `source`): drive_canopen.c's output writes them; tests/unit/test_drive_canopen.c reads the list.", " *",
        " * Generated from firmware/proto/haac_od.toml and firmware/proto/haac_telemetry.toml by `make gen`",
        " * (host/haac/proto/trace.py); do not edit.", " */",
        "#ifndef HAAC_OD_TELEM_H", "#define HAAC_OD_TELEM_H", "", "#include <stddef.h>", "#include <stdint.h>",
        '#include "ctrl_backend.h"', '#include "gen/haac_od.h"', "",
        f"#define HAAC_OD_TELEM_COUNT {len(rows)}u", "",
        "typedef struct {", "    uint16_t index;", "    uint8_t sub;",
        "    uint16_t result_offset; /* its value's byte offset in ctrl_result_t */", "} haac_od_telem_t;", "",
        "/* Writes the step's result r into the objects that take it. */",
        "static inline void haac_od_telem_write(haac_od_ram_t *ram, const ctrl_result_t *r)", "{",
        *writes, "}", "",
        "/* The HAAC_OD_TELEM_COUNT sub-indices haac_od_telem_write fills. */",
        "static inline const haac_od_telem_t *haac_od_telem_list(void)", "{",
        "    static const haac_od_telem_t list[HAAC_OD_TELEM_COUNT] = {", *rows, "    };", "    return list;", "}",
        "", "#endif /* HAAC_OD_TELEM_H */", ""])


def generate(out_gen: str | Path = GEN_DIR) -> list[Path]:
    """Write haac_trace.{h,c} and haac_od_telem.h into out_gen; returns their paths."""
    out_gen = Path(out_gen)
    out_gen.mkdir(parents=True, exist_ok=True)
    h, c = render_c()
    paths = [out_gen / f"{C_NAME}.h", out_gen / f"{C_NAME}.c", out_gen / OD_TELEM_H]
    for p, text in zip(paths, (h, c, render_od_telem())):
        p.write_text(text)
    return paths


def main(argv: list[str] | None = None) -> int:
    """``python -m haac.proto.trace [GEN_DIR]``; returns the exit status."""
    return generator_main(argv, "python -m haac.proto.trace [GEN_DIR]", generate, nargs=(0, 1))


if __name__ == "__main__":
    raise SystemExit(main())
