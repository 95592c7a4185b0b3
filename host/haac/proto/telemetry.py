"""The telemetry table from its one source, firmware/proto/haac_telemetry.toml.

    python -m haac.proto.telemetry      (make telemetry) writes
        firmware/proto/gen/haac_telem.h, firmware/proto/gen/haac_telem.c   the drive's send list
        host/haac/proto/telemetry_table.py                                 the frames, run.csv's columns

The table names, per telemetry frame, where each signal's value comes from
(the step's result or the drive's state) and which signals run.csv records;
the frames' layouts are the DBC's, read here with cantools. ``load()`` gives
the table checked against the DBC; tests/host/test_telemetry.py regenerates
everything into a temporary directory and fails if a committed file differs.
The run loops read the generated module, which needs neither cantools nor the
TOML file at run time.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from haac.proto.files import generator_main

REPO = Path(__file__).resolve().parents[3]
SOURCE = REPO / "firmware" / "proto" / "haac_telemetry.toml"
DBC = REPO / "firmware" / "proto" / "haac.dbc"
GEN_DIR = REPO / "firmware" / "proto" / "gen"
PY_PATH = Path(__file__).resolve().with_name("telemetry_table.py")
C_NAME = "haac_telem"

_SOURCE_RE = re.compile(r"^(result|drive)\.([a-z_][a-z0-9_]*)(?:\[(\d+)\])?$")


class TelemetryError(ValueError):
    """The telemetry table is inconsistent, or disagrees with the DBC (the message says where)."""


@dataclass(frozen=True)
class Signal:
    """One signal of a telemetry frame and what fills it."""
    name: str          # the DBC's
    c_field: str       # its field in the message's haac_can_*_t
    c_type: str        # its C type there
    is_float: bool
    start: int         # first bit (little-endian)
    source: str        # "result" (ctrl_result_t) | "drive" (haac_telem_drive_t)
    field: str
    index: int | None  # element of an array field
    bound: str         # the array's length (a C constant), "" for a scalar

    @property
    def c_source(self) -> str:
        """The C expression of the value in the generated code (`r`: the result, `drv`: the drive's fields)."""
        base = f"{'r' if self.source == 'result' else 'drv'}->{self.field}"
        return base if self.index is None else f"{base}[{self.index}]"


@dataclass(frozen=True)
class Frame:
    """One frame of a telemetry step."""
    message: str
    frame_id: int
    length: int
    c_name: str        # the message's name in haac_can.h (telem_s, ...)
    signals: tuple[Signal, ...]
    canopen: bool = True  # its result signals each have a dictionary object (haac.proto.trace checks)


@dataclass(frozen=True)
class Column:
    """One telemetry column of run.csv: a float32 signal, as the run loops read it."""
    name: str
    message: str
    signal: str
    frame_id: int
    word: int          # the signal's 32-bit word of the payload (0: bytes 0-3, 1: bytes 4-7)


@dataclass(frozen=True)
class Table:
    """The telemetry table, checked against the DBC."""
    decimation: int
    frames: tuple[Frame, ...]
    columns: tuple[Column, ...]
    drive_fields: tuple[tuple[str, str], ...]   # (name, C type) of haac_telem_drive_t, first use order
    result: tuple[tuple[str, str], ...] = ()    # [result]: (field, its length as a C constant, "" a scalar)


def _c_type(sig: Any) -> str:
    """The C type cantools' generated code gives the signal."""
    if sig.is_float:
        return "float" if sig.length == 32 else "double"
    bits = next(b for b in (8, 16, 32, 64) if sig.length <= b)
    return f"{'' if sig.is_signed else 'u'}int{bits}_t"


def load(path: str | Path = SOURCE, dbc: str | Path = DBC) -> Table:
    """The table of `path`, checked against the DBC `dbc`.

    Parameters
    ----------
    path : str or pathlib.Path
        The table (haac_telemetry.toml).
    dbc : str or pathlib.Path
        The DBC whose messages it names.

    Raises
    ------
    TelemetryError
        A name the DBC does not have, a signal without a source or with two, a source the
        table does not allow, a drive field of two types, a run.csv column that is not a
        float32 on a 32-bit word.
    """
    from cantools.database.can.c_source import camel_to_snake_case

    from haac.proto.codec import load_db

    with open(path, "rb") as f:
        src = tomllib.load(f)
    db = load_db(dbc)
    where = Path(path).name
    decimation = src.get("rate", {}).get("decimation")
    if not isinstance(decimation, int) or decimation < 1:
        raise TelemetryError(f"{where}: rate.decimation must be an integer >= 1, not {decimation!r}")
    result: dict[str, str] = src.get("result", {})
    frames: list[Frame] = []
    drive: dict[str, str] = {}
    for i, spec in enumerate(src.get("frame", [])):
        name = spec.get("message")
        try:
            msg = db.get_message_by_name(name)
        except KeyError:
            raise TelemetryError(f"{where}: frame {i + 1}: the DBC has no message {name!r}") from None
        if name in (fr.message for fr in frames):
            raise TelemetryError(f"{where}: {name} is listed twice")
        given: dict[str, str] = dict(spec.get("signals", {}))
        sigs = []
        for s in msg.signals:
            text = given.pop(s.name, None)
            if text is None:
                raise TelemetryError(f"{where}: {name}.{s.name} has no source (every signal of a frame needs one)")
            m = _SOURCE_RE.match(text)
            if m is None:
                raise TelemetryError(f"{where}: {name}.{s.name}: {text!r} is not result.FIELD[i] or drive.FIELD")
            kind, fld, idx = m.group(1), m.group(2), m.group(3)
            ctype = _c_type(s)
            bound = ""
            if kind == "result":
                if fld not in result:
                    raise TelemetryError(f"{where}: {name}.{s.name}: result.{fld} is not in [result] "
                                         f"({', '.join(result)})")
                bound = result[fld]
                if bool(bound) != (idx is not None):
                    raise TelemetryError(f"{where}: {name}.{s.name}: result.{fld} is "
                                         f"{'an array: give an index' if bound else 'a scalar: no index'}")
            else:
                if idx is not None:
                    raise TelemetryError(f"{where}: {name}.{s.name}: drive fields are scalars")
                if drive.setdefault(fld, ctype) != ctype:
                    raise TelemetryError(f"{where}: {name}.{s.name}: drive.{fld} is {drive[fld]} elsewhere, "
                                         f"{ctype} here")
            sigs.append(Signal(s.name, camel_to_snake_case(s.name), ctype, bool(s.is_float), s.start, kind, fld,
                               None if idx is None else int(idx), bound))
        if given:
            raise TelemetryError(f"{where}: {name} has no signal {', '.join(sorted(given))} in the DBC")
        canopen = spec.get("canopen", True)
        if not isinstance(canopen, bool):
            raise TelemetryError(f"{where}: {name}: canopen must be true or false")
        frames.append(Frame(name, msg.frame_id, msg.length, camel_to_snake_case(name), tuple(sigs), canopen))
    if not frames:
        raise TelemetryError(f"{where}: no [[frame]]")
    by_name = {fr.message: fr for fr in frames}
    columns = []
    for col, ref in src.get("run_csv", {}).items():
        msg_name, _, sig_name = str(ref).partition(".")
        fr = by_name.get(msg_name)
        sig = next((s for s in fr.signals if s.name == sig_name), None) if fr is not None else None
        if fr is None or sig is None:
            raise TelemetryError(f"{where}: run_csv.{col}: {ref!r} is not a signal of a telemetry frame")
        if not (sig.is_float and sig.c_type == "float" and sig.start % 32 == 0):
            raise TelemetryError(f"{where}: run_csv.{col}: {ref} is not a float32 on bit 0 or 32 "
                                 "(the run loops read telemetry columns as float32 words)")
        columns.append(Column(col, msg_name, sig_name, fr.frame_id, sig.start // 32))
    return Table(decimation, tuple(frames), tuple(columns), tuple(drive.items()), tuple(result.items()))


PACK = "uint8_t haac_telem_pack(uint32_t i, const ctrl_result_t *r, const haac_telem_drive_t *drv, uint8_t *data)"
UNPACK = ("int haac_telem_unpack(uint32_t i, const uint8_t *data, uint8_t len, ctrl_result_t *r, "
          "haac_telem_drive_t *drv)")
HEADER_NOTE = ("Generated from firmware/proto/haac_telemetry.toml and firmware/proto/haac.dbc by\n"
               " * `make gen` (host/haac/proto/telemetry.py); do not edit.")


def _guarded(sig: Signal, line: str) -> list[str]:
    if sig.index is None or sig.index == 0:
        return [line]
    return [f"#if {sig.bound} > {sig.index}", line, "#endif"]


def render_c(t: Table) -> tuple[str, str]:
    """(haac_telem.h, haac_telem.c) of the table."""
    guard = "HAAC_TELEM_H"
    max_len = max(fr.length for fr in t.frames)
    h = ["/*", f" * {C_NAME}.h - the telemetry the drive sends per streamed control step.", " *",
         f" * {HEADER_NOTE}", " *",
         " * Every TelemDecimation steps the drive sends frame 0 .. HAAC_TELEM_FRAME_COUNT - 1,",
         " * in this order, before the step's Torque. Each signal comes from the step's",
         " * result (ctrl_result_t) or from the drive's state (haac_telem_drive_t).", " */",
         f"#ifndef {guard}", f"#define {guard}", "", "#include <stdint.h>", '#include "ctrl_backend.h"', "",
         "/* Frames of one telemetry step, and the longest payload. */",
         f"#define HAAC_TELEM_FRAME_COUNT {len(t.frames)}u", f"#define HAAC_TELEM_MAX_LENGTH {max_len}u", "",
         "/* The values taken from the drive's state, not from the step's result. */", "typedef struct {"]
    h += [f"    {ctype} {name};" for name, ctype in t.drive_fields]
    h += ["} haac_telem_drive_t;", "", "typedef struct {", "    uint32_t frame_id;", "    uint8_t length;",
          "} haac_telem_frame_t;", "", "/* The frames in send order: "
          + ", ".join(fr.message for fr in t.frames) + ". */",
          "extern const haac_telem_frame_t haac_telem_frames[HAAC_TELEM_FRAME_COUNT];", "",
          "/* Frame i's payload (haac_telem_frames[i].length bytes) into data from the step's",
          " * result r and the drive's fields drv. Returns the length, or 0 if i >= HAAC_TELEM_FRAME_COUNT. */",
          f"{PACK};",
          "", "/* Frame i's len-byte payload back into the fields of r and drv that it carries (the",
          " * others untouched). Returns 0, or -1 for a wrong index or length. */",
          f"{UNPACK};", "", f"#endif /* {guard} */", ""]
    c = ["/*", f" * {C_NAME}.c - the telemetry send list (see {C_NAME}.h).", " *", f" * {HEADER_NOTE}", " */",
         "#include <string.h>", f'#include "{C_NAME}.h"', '#include "haac_can.h"', "",
         "const haac_telem_frame_t haac_telem_frames[HAAC_TELEM_FRAME_COUNT] = {"]
    c += [f"    {{HAAC_CAN_{fr.c_name.upper()}_FRAME_ID, HAAC_CAN_{fr.c_name.upper()}_LENGTH}}, /* {fr.message} */"
          for fr in t.frames]
    c += ["};", ""]
    for fr in t.frames:
        length = f"HAAC_CAN_{fr.c_name.upper()}_LENGTH"
        c += [f"static uint8_t pack_{fr.c_name}(const ctrl_result_t *r, const haac_telem_drive_t *drv, uint8_t *data)",
              "{", f"    struct haac_can_{fr.c_name}_t m;", "", "    memset(&m, 0, sizeof m);"]
        for s in fr.signals:
            val = s.c_source if s.is_float else f"({s.c_type}){s.c_source}"
            c += _guarded(s, f"    m.{s.c_field} = {val};")
        if not any(s.source == "result" for s in fr.signals):
            c += ["    (void)r;"]
        if not any(s.source == "drive" for s in fr.signals):
            c += ["    (void)drv;"]
        c += [f"    (void)haac_can_{fr.c_name}_pack(data, &m, {length});", f"    return {length};", "}", "",
              f"static int unpack_{fr.c_name}(const uint8_t *data, uint8_t len, ctrl_result_t *r, "
              "haac_telem_drive_t *drv)", "{", f"    struct haac_can_{fr.c_name}_t m;", "",
              f"    if (len != {length} || haac_can_{fr.c_name}_unpack(&m, data, len) != 0) {{",
              "        return -1;", "    }"]
        for s in fr.signals:
            c += _guarded(s, f"    {s.c_source} = m.{s.c_field};")
        if not any(s.source == "result" for s in fr.signals):
            c += ["    (void)r;"]
        if not any(s.source == "drive" for s in fr.signals):
            c += ["    (void)drv;"]
        c += ["    return 0;", "}", ""]
    c += [PACK, "{", "    switch (i) {"]
    c += [f"    case {i}u: return pack_{fr.c_name}(r, drv, data);" for i, fr in enumerate(t.frames)]
    c += ["    default: return 0u;", "    }", "}", "",
          UNPACK, "{", "    switch (i) {"]
    c += [f"    case {i}u: return unpack_{fr.c_name}(data, len, r, drv);" for i, fr in enumerate(t.frames)]
    c += ["    default: return -1;", "    }", "}", ""]
    return "\n".join(h), "\n".join(c)


def render_py(t: Table) -> str:
    """host/haac/proto/telemetry_table.py of the table."""
    L = ['"""The telemetry frames and run.csv\'s telemetry columns.', "",
         "Generated from firmware/proto/haac_telemetry.toml and firmware/proto/haac.dbc by `make gen`",
         '(haac.proto.telemetry); do not edit. Plain data: the run loops import it without cantools."""', "",
         "# the frames of one telemetry step, in send order: (message, frame id, length)", "FRAMES = ("]
    L += [f'    ("{fr.message}", 0x{fr.frame_id:03X}, {fr.length}),' for fr in t.frames]
    L += [")", "FRAME_IDS = tuple(f[1] for f in FRAMES)", "",
          "# run.csv's telemetry columns, in order: (column, frame id, float32 word of the payload)", "COLUMNS = ("]
    L += [f'    ("{c.name}", 0x{c.frame_id:03X}, {c.word}),  # {c.message}.{c.signal}' for c in t.columns]
    L += [")", "", "# the decimation the bus-load tables count the frames at (docs/protocol.md)",
          f"DECIMATION_BUS_LOAD = {t.decimation}", ""]
    return "\n".join(L)


def generate(out_gen: str | Path = GEN_DIR, out_py: str | Path = PY_PATH, source: str | Path = SOURCE,
             dbc: str | Path = DBC) -> list[Path]:
    """Write haac_telem.{h,c} into out_gen and the Python table to out_py; returns their paths.

    Parameters
    ----------
    out_gen : str or pathlib.Path
        The directory of the generated C (created).
    out_py : str or pathlib.Path
        The generated Python module.
    source : str or pathlib.Path
        The table (haac_telemetry.toml).
    dbc : str or pathlib.Path
        The DBC.
    """
    t = load(source, dbc)
    out_gen = Path(out_gen)
    out_gen.mkdir(parents=True, exist_ok=True)
    h, c = render_c(t)
    paths = [out_gen / f"{C_NAME}.h", out_gen / f"{C_NAME}.c", Path(out_py)]
    for p, text in zip(paths, (h, c, render_py(t))):
        p.write_text(text)
    return paths


def main(argv: list[str] | None = None) -> int:
    """``python -m haac.proto.telemetry [GEN_DIR PY_FILE]``; returns the exit status."""
    return generator_main(argv, "python -m haac.proto.telemetry [GEN_DIR PY_FILE]", generate, nargs=(0, 2),
                          errors=(TelemetryError,))


if __name__ == "__main__":
    raise SystemExit(main())
