"""The controller parameters from their one table, firmware/proto/haac_params.toml.

    python -m haac.proto.params        (make gen) writes
        firmware/proto/gen/ctrl_params_gen.h       the ParamId enum and ctrl_params_t
        firmware/proto/gen/ctrl_params_table.inc   ctrl_params.c's table (dimension, type, range, default)
        firmware/proto/gen/ctrl_cfg_fields.h       the converted parameters' fields of ctrl_cfg_t
        firmware/proto/gen/ctrl_cfg_convert.h      their conversion (ctrl_cfg_init, once per backend)
        firmware/proto/haac.dbc                    its ParamId value tables and ranges (only those lines)

``load()`` gives the table as Python objects; the host checks ``--param`` with ``check()``
and names a parameter in errors with ``label()``. docs/protocol.md takes its parameter section
from ``doc_section()`` (make gen) and the CANopen dictionary (haac.proto.od) its
objects 0x2100 + id. tests/host/test_params.py regenerates everything and fails if a committed
file differs. The table is package data (``haac/proto/haac_params.toml``, in a checkout a link
to the firmware's file), read through importlib.resources.
"""

from __future__ import annotations

import math
import re
import tomllib
import zlib
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

from haac.proto.files import generator_main, write_if_changed

PARAMS_RESOURCE = resources.files("haac.proto") / "haac_params.toml"
PARAMS_PATH = Path(str(PARAMS_RESOURCE))
REPO = Path(__file__).resolve().parents[3]
GEN_DIR = REPO / "firmware" / "proto" / "gen"
DBC_PATH = REPO / "firmware" / "proto" / "haac.dbc"
HEADER = "ctrl_params_gen.h"
TABLE = "ctrl_params_table.inc"
CFG_FIELDS = "ctrl_cfg_fields.h"
CFG_CONVERT = "ctrl_cfg_convert.h"

DIMS = ("scalar", "joints", "params")
TYPES = {"f32": "float", "u32": "uint32_t"}
# how ctrl_cfg_init converts a parameter into the backend's ctrl_cfg_t: the field's C type
CONVERSIONS = {"num": "num_t", "copy": "uint32_t", "per_step": "num_gain_t", "none": ""}
Q16_MAX = 32768.0  # every value must be representable in Q16.16
NOTE = ("Generated from firmware/proto/haac_params.toml by `make gen` (host/haac/proto/params.py);\n"
        " * do not edit: tests/host/test_params.py fails when it is stale.")


class ParamsError(ValueError):
    """The parameter table is inconsistent (the message says where)."""


@dataclass(frozen=True)
class Param:
    """One controller parameter, as one row of the table."""

    id: int
    name: str          # ctrl_params_t field, `--param` name
    dim: str           # scalar | joints | params
    type: str          # f32 | u32
    min: float
    max: float
    default: float
    unit: str
    desc: str
    count: int         # elements (1, joints or params)
    to: str            # num | copy | per_step | none: the conversion into ctrl_cfg_t
    cfg: str           # the ctrl_cfg_t field ("" for to = none)

    @property
    def enum(self) -> str:
        """The C enumerator (PARAM_PERIOD_US)."""
        return "PARAM_" + self.name.upper()

    @property
    def dbc_name(self) -> str:
        """The value of the DBC's ParamId table (PeriodUs)."""
        return "".join(p.capitalize() for p in self.name.split("_"))


@dataclass(frozen=True)
class Table:
    """The whole table: the parameters in id order and the array sizes they are made for."""

    params: tuple[Param, ...]
    joints: int
    n_params: int

    def by_name(self, name: str) -> Param:
        """The parameter called ``name``; KeyError if there is none."""
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(name)

    def by_id(self, pid: int) -> Param:
        """The parameter with ParamId ``pid``; KeyError if there is none."""
        for p in self.params:
            if p.id == pid:
                return p
        raise KeyError(pid)

    @property
    def names(self) -> list[str]:
        """The names in id order."""
        return [p.name for p in self.params]

    @property
    def layout_id(self) -> int:
        """The layout as one byte, 1..255: CRC-32 of the sizes and each row's id, name, dim and type.

        What a stored record of the parameters depends on; ranges, defaults, conversions and
        documentation are left out (a stored value is checked against the range when loaded).
        0 never occurs: records written before the id existed hold 0 there.
        """
        text = f"joints {self.joints} params {self.n_params}\n" + "".join(
            f"{p.id} {p.name} {p.dim} {p.type}\n" for p in self.params)
        return zlib.crc32(text.encode()) % 255 + 1


def _number(v: object, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ParamsError(f"{where}: expected a finite number, got {v!r}")
    return float(v)


def load(path: str | Path | None = None) -> Table:
    """Parse and check the table.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        Another table; by default the package's own.

    Raises
    ------
    ParamsError
        A row is incomplete or inconsistent (ids not 1..N in order, a duplicate name, a range
        outside Q16.16, a default outside its range, ...).
    """
    text = Path(path).read_bytes() if path is not None else PARAMS_RESOURCE.read_bytes()
    src = tomllib.loads(text.decode())
    sizes = src.get("sizes", {})
    joints, n_params = int(sizes.get("joints", 0)), int(sizes.get("params", 0))
    if joints < 1 or n_params < 1:
        raise ParamsError("[sizes]: joints and params (HAAC_MAX_JOINTS, HAAC_MAX_PARAMS) are needed")
    out: list[Param] = []
    for k, row in enumerate(src.get("param", [])):
        where = f"param {row.get('name', k + 1)!r}"
        unknown = set(row) - {"id", "name", "dim", "type", "min", "max", "default", "unit", "desc", "to", "cfg"}
        if unknown:
            raise ParamsError(f"{where}: unknown keys {sorted(unknown)}")
        name = row.get("name")
        if not isinstance(name, str) or not re.fullmatch(r"[a-z][a-z0-9_]*", name):
            raise ParamsError(f"{where}: name must be a C identifier in lower case")
        if row.get("id") != k + 1:
            raise ParamsError(f"{where}: ids are 1, 2, ... in order; expected {k + 1}, got {row.get('id')!r}")
        dim = row.get("dim", "scalar")
        if dim not in DIMS:
            raise ParamsError(f"{where}: dim must be one of {DIMS}")
        typ = row.get("type", "f32")
        if typ not in TYPES:
            raise ParamsError(f"{where}: type must be one of {tuple(TYPES)}")
        lo, hi = _number(row.get("min"), f"{where} min"), _number(row.get("max"), f"{where} max")
        dflt = _number(row.get("default", 0), f"{where} default")
        if not -Q16_MAX < lo <= hi < Q16_MAX:
            raise ParamsError(f"{where}: need -32768 < min <= max < 32768 (Q16.16), got {lo:g}..{hi:g}")
        if not lo <= dflt <= hi:
            raise ParamsError(f"{where}: default {dflt:g} is outside {lo:g}..{hi:g}")
        if typ == "u32" and not (lo >= 0 and all(float(v).is_integer() for v in (lo, hi, dflt))):
            raise ParamsError(f"{where}: a u32 parameter needs integral, non-negative min, max and default")
        if any(p.name == name for p in out):
            raise ParamsError(f"{where}: defined twice")
        to = row.get("to", "copy" if typ == "u32" else "num")
        if to not in CONVERSIONS:
            raise ParamsError(f"{where}: to must be one of {tuple(CONVERSIONS)}")
        if (to == "copy") != (typ == "u32") and to != "none":
            raise ParamsError(f"{where}: to = {to!r} does not fit type {typ!r} (u32: copy; f32: num or per_step)")
        cfg = row.get("cfg", name if to != "none" else "")
        if to == "none" and cfg:
            raise ParamsError(f"{where}: to = 'none' has no ctrl_cfg_t field (cfg)")
        if to != "none" and (not isinstance(cfg, str) or not re.fullmatch(r"[a-z][a-z0-9_]*", cfg)):
            raise ParamsError(f"{where}: cfg must be a C identifier in lower case")
        if cfg and any(p.cfg == cfg for p in out):
            raise ParamsError(f"{where}: ctrl_cfg_t field {cfg!r} defined twice")
        count = {"scalar": 1, "joints": joints, "params": n_params}[dim]
        out.append(Param(id=k + 1, name=name, dim=dim, type=typ, min=lo, max=hi, default=dflt,
                         unit=str(row.get("unit", "")), desc=str(row.get("desc", "")), count=count,
                         to=to, cfg=cfg))
    if not out:
        raise ParamsError("no [[param]] rows")
    return Table(params=tuple(out), joints=joints, n_params=n_params)


@lru_cache(maxsize=1)
def table() -> Table:
    """The package's table, loaded once."""
    return load()


def label(pid: int, index: int) -> str:
    """How errors name a parameter element: ``kf[1]`` (``99[1]`` if the id is unknown).

    Parameters
    ----------
    pid : int
        The ParamId.
    index : int
        The element (joint or model parameter; 0 for a scalar).
    """
    try:
        return f"{table().by_id(pid).name}[{index}]"
    except KeyError:
        return f"{pid}[{index}]"


def check(name: str, index: int, value: float) -> Param:
    """The parameter of a host-side override, checked as ctrl_params_set checks it.

    Parameters
    ----------
    name : str
        The parameter's name (the table's ``name``, as ``--param`` takes it).
    index : int
        The element.
    value : float
        The value to set.

    Raises
    ------
    ValueError
        Unknown name, index outside the parameter's elements, a value that is not finite,
        outside the parameter's range or (u32) not integral. The message names the parameter
        and its range: ``kappa2_source[0] = 2: outside 0..1``.
    """
    t = table()
    try:
        p = t.by_name(name)
    except KeyError:
        raise ValueError(f"unknown parameter {name!r} (names: {', '.join(t.names)})") from None
    what = f"{name}[{index}] = {value:g}"
    if not 0 <= index < p.count:
        raise ValueError(f"{what}: index outside 0..{p.count - 1} ({p.name} has {p.count} "
                         f"{'element' if p.count == 1 else 'elements'})")
    if not math.isfinite(value):
        raise ValueError(f"{what}: not a finite number")
    if not p.min <= value <= p.max:
        raise ValueError(f"{what}: outside {p.min:g}..{p.max:g}{' ' + p.unit if p.unit else ''}")
    if p.type == "u32" and not float(value).is_integer():
        raise ValueError(f"{what}: {p.name} is an integer")
    return p


# ------------------------------------------------------------------ the C side

def _c_float(v: float) -> str:
    return f"{float(v)!r}f"


def render_header(t: Table) -> str:
    """firmware/proto/gen/ctrl_params_gen.h: the ParamId enum and ctrl_params_t."""
    width = max(len(f"{TYPES[p.type]} {p.name}{_c_dim(p)};") for p in t.params)
    L = ["/*", " * ctrl_params_gen.h - the controller parameters: their identifiers and ctrl_params_t.",
         f" * {NOTE}", " * Included by ctrl_params.h, which defines ctrl_kind_t and includes model_info.h.", " */",
         "#ifndef HAAC_CTRL_PARAMS_GEN_H", "#define HAAC_CTRL_PARAMS_GEN_H", "",
         "/* Parameter identifiers for ctrl_params_set/get (protocol values: ParamSet.ParamId). */",
         "typedef enum {"]
    L += [f"    {p.enum} = {p.id}," for p in t.params]
    L += [f"    PARAM_ID_MAX = {t.params[-1].id}", "} ctrl_param_id_t;", "",
          "/* The layout of the parameters (sizes; id, name, dimension and type of each) as one byte,",
          " * 1..255: the store keeps it in its record and loads no record of another layout. */",
          f"#define CTRL_PARAMS_LAYOUT_ID 0x{t.layout_id:02X}u", "",
          "/* A controller's whole configuration, in SI units (the unit ends each name). */",
          "typedef struct {", "    ctrl_kind_t kind;", "    model_id_t model;"]
    for p in t.params:
        decl = f"{TYPES[p.type]} {p.name}{_c_dim(p)};"
        note = f"{p.desc} [{p.unit}]" if p.unit else p.desc
        L.append(f"    {decl:<{width}} /* {note.replace('*/', '* /')} */")
    L += ["} ctrl_params_t;", "", "#endif /* HAAC_CTRL_PARAMS_GEN_H */", ""]
    return "\n".join(L)


def _c_dim(p: Param) -> str:
    return {"scalar": "", "joints": "[HAAC_MAX_JOINTS]", "params": "[HAAC_MAX_PARAMS]"}[p.dim]


def render_table(t: Table) -> str:
    """firmware/proto/gen/ctrl_params_table.inc: the rows of ctrl_params.c's param_table."""
    L = ["/*", " * ctrl_params_table.inc - rows of param_table in ctrl_params.c:",
         " * {id, dimension, stored as uint32_t, offset, min, max, default}.", f" * {NOTE}", " */"]
    for p in t.params:
        L.append(f"{{{p.enum}, DIM_{p.dim.upper()}, {1 if p.type == 'u32' else 0}u, "
                 f"(uint16_t)offsetof(ctrl_params_t, {p.name}), {_c_float(p.min)}, {_c_float(p.max)}, "
                 f"{_c_float(p.default)}}},")
    return "\n".join(L) + "\n"


def render_cfg_fields(t: Table) -> str:
    """firmware/proto/gen/ctrl_cfg_fields.h: the fields of ctrl_cfg_t converted from the table."""
    rows = [p for p in t.params if p.to != "none"]
    width = max(len(f"{CONVERSIONS[p.to]} {p.cfg}{_c_dim(p)};") for p in rows)
    L = ["/*", " * ctrl_cfg_fields.h - the fields of ctrl_cfg_t (ctrl.h) converted one to one from",
         " * ctrl_params_t by ctrl_cfg_convert.h, in the backend's types.",
         f" * {NOTE}", " */", "#ifndef HAAC_CTRL_CFG_FIELDS_H", "#define HAAC_CTRL_CFG_FIELDS_H", "",
         "/* Expanded inside ctrl_cfg_t, where num.h has defined num_t and num_gain_t. */",
         "#define CTRL_CFG_PARAM_FIELDS \\"]
    for p in rows:
        decl = f"{CONVERSIONS[p.to]} {p.cfg}{_c_dim(p)};"
        what = {"num": p.name, "copy": p.name, "per_step": f"period x {p.name}"}[p.to]
        L.append(f"    {decl:<{width}} /* {what} */ \\")
    L[-1] = L[-1][:-2]
    L += ["", "#endif /* HAAC_CTRL_CFG_FIELDS_H */", ""]
    return "\n".join(L)


def _convert(p: Param, ix: str) -> list[str]:
    src, dst = f"p->{p.name}{ix}", f"cfg->{p.cfg}{ix}"
    if p.to == "num":
        return [f"{dst} = num_from_float({src});"]
    if p.to == "copy":
        return [f"{dst} = {src};"]
    return [f"if (num_gain_make(h * {src}, &{dst}) != HAAC_OK) {{", "    return HAAC_EINVAL;", "}"]


CONVERT_FUNCS = (("scalar", "ctrl_cfg_convert_scalars", "the scalars"),
                 ("joints", "ctrl_cfg_convert_joint", "element i of the per-joint rows"),
                 ("params", "ctrl_cfg_convert_param", "element i of the per-model-parameter rows"))


def render_cfg_convert(t: Table) -> str:
    """firmware/proto/gen/ctrl_cfg_convert.h: the one-to-one conversions, per dimension."""
    rows = [p for p in t.params if p.to != "none"]
    L = ["/*", " * ctrl_cfg_convert.h - the parameters of ctrl_params_t converted one to one into",
         " * ctrl_cfg_t; included by ctrl_common.c, whose ctrl_cfg_init calls them (once per backend:",
         " * the scalars, and in its loops over the joints and the model parameters, element i).",
         f" * {NOTE}",
         " * to = \"num\": num_from_float; \"copy\": the integer; \"per_step\": num_gain_make(h x value),",
         " * HAAC_EINVAL where the backend cannot represent it. What no row converts one to one",
         " * (to = \"none\") ctrl_cfg_init derives by hand. h: the period (s).", " */",
         "#ifndef HAAC_CTRL_CFG_CONVERT_H", "#define HAAC_CTRL_CFG_CONVERT_H"]
    for dim, func, what in CONVERT_FUNCS:
        mine = [p for p in rows if p.dim == dim]
        ix = "" if dim == "scalar" else ", uint32_t i"
        L += ["", f"/* {what[0].upper() + what[1:]}: HAAC_OK, or HAAC_EINVAL (a per-step gain out of range). */",
              f"static haac_err_t {func}(ctrl_cfg_t *cfg, const ctrl_params_t *p, float h{ix})", "{"]
        if not any(p.to == "per_step" for p in mine):
            L.append("    (void)h;")
        if not mine:
            L += ["    (void)cfg;", "    (void)p;"] + (["    (void)i;"] if ix else [])
        for p in mine:
            L += [f"    {line}" for line in _convert(p, "" if dim == "scalar" else "[i]")]
        L += ["    return HAAC_OK;", "}"]
    L += ["", "#endif /* HAAC_CTRL_CFG_CONVERT_H */", ""]
    return "\n".join(L)


# ------------------------------------------------------------------- the DBC

_SG_PARAM_ID = re.compile(r"^( SG_ ParamId : \S+ \(1,0\) \[)-?\d+\|-?\d+(\] .*)$", re.M)
_VAL_PARAM_ID = re.compile(r"^(VAL_ \d+ ParamId) .*;$", re.M)


def render_dbc(t: Table, dbc: str) -> str:
    """The DBC text with its ParamId ranges and value tables from the table; nothing else changes.

    Parameters
    ----------
    t : Table
        The parameter table.
    dbc : str
        The DBC's current text.

    Raises
    ------
    ParamsError
        The DBC has no ParamId signal or no ParamId value table to rewrite.
    """
    lo, hi = t.params[0].id, t.params[-1].id
    out, n_sig = _SG_PARAM_ID.subn(lambda m: f"{m.group(1)}{lo}|{hi}{m.group(2)}", dbc)
    values = " ".join(f'{p.id} "{p.dbc_name}"' for p in t.params)
    out, n_val = _VAL_PARAM_ID.subn(lambda m: f"{m.group(1)} {values} ;", out)
    if n_sig == 0 or n_val != n_sig:
        raise ParamsError(f"the DBC has {n_sig} ParamId signals and {n_val} ParamId value tables")
    return out


# ------------------------------------------------------------------- the docs

def doc_section(t: Table | None = None) -> list[str]:
    """The "Controller parameters" section of docs/protocol.md (Markdown lines)."""
    t = t or table()
    L = ["## Controller parameters", "",
         "ParamSet and ParamGet address a parameter by ParamId and an element by Index (joint or "
         "model parameter; scalars take 0). Generated from `firmware/proto/haac_params.toml`, the one table "
         "of them: it also makes the C enum and `ctrl_params_t` (`firmware/proto/gen/ctrl_params_gen.h`), "
         "the firmware's range checks, the conversion into each numeric backend's `ctrl_cfg_t`, the layout id "
         "of the stored record, the ParamId value tables above, the host's `--param` checks and the "
         "CANopen objects 0x2100 + ParamId. A value outside its range is refused with ERange; "
         "`ctrl_params_check` adds cross-checks (p_min <= p_max, the q-ddot filter below Nyquist). "
         "Defaults marked \"preset\" depend on the controller or the model (`ctrl_params_preset`).", "",
         "| ParamId | DBC | `--param` | elements | type | range | default | unit | what |",
         "|---|---|---|---|---|---|---|---|---|"]
    for p in t.params:
        elems = {"scalar": "1", "joints": f"joints ({p.count})", "params": f"model parameters ({p.count})"}[p.dim]
        dflt = "preset" if "preset:" in p.desc else f"{p.default:g}"
        desc = p.desc.replace("|", "\\|")
        L.append(f"| {p.id} | {p.dbc_name} | {p.name} | {elems} | {p.type} | {p.min:g} .. {p.max:g} | {dflt} | "
                 f"{p.unit} | {desc} |")
    return L + [""]


# ------------------------------------------------------------------ writing

def outputs(t: Table, dbc_text: str) -> dict[str, str]:
    """Every generated text by its path relative to the repository.

    Parameters
    ----------
    t : Table
        The parameter table.
    dbc_text : str
        The DBC's current text (its ParamId lines are rewritten).
    """
    gen = GEN_DIR.relative_to(REPO)
    return {str(gen / HEADER): render_header(t), str(gen / TABLE): render_table(t),
            str(gen / CFG_FIELDS): render_cfg_fields(t), str(gen / CFG_CONVERT): render_cfg_convert(t),
            str(DBC_PATH.relative_to(REPO)): render_dbc(t, dbc_text)}


def generate(root: str | Path = REPO, source: str | Path | None = None) -> list[Path]:
    """Write the generated files under ``root`` (atomically); returns the paths written.

    Parameters
    ----------
    root : str or pathlib.Path
        The repository (the DBC is read from, and rewritten in, its firmware/proto).
    source : str or pathlib.Path, optional
        The table; by default the package's own.
    """
    root = Path(root)
    t = load(source)
    dbc = root / DBC_PATH.relative_to(REPO)
    written = []
    for rel, text in outputs(t, dbc.read_text()).items():
        if write_if_changed(root / rel, text):
            written.append(root / rel)
    return written


def main(argv: list[str] | None = None) -> int:
    """python -m haac.proto.params (make gen): write every generated file; returns the exit status."""
    return generator_main(argv, "python -m haac.proto.params   (writes ctrl_params_gen.h, ctrl_params_table.inc, "
                          "ctrl_cfg_fields.h, ctrl_cfg_convert.h and the DBC's ParamId part)", generate,
                          errors=(ParamsError,), source="haac_params.toml")


if __name__ == "__main__":
    raise SystemExit(main())
