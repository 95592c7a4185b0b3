"""The control laws, their presets and the plant models from their one registry,
firmware/proto/haac_registry.toml.

    python -m haac.proto.registry      (part of make gen) writes
        firmware/proto/gen/registry.h                 ctrl_kind_t, ctrl_preset_t, model_id_t, the names
        firmware/proto/gen/registry_names.h           the backend suffixes of the laws' steps and the models
        firmware/proto/gen/registry_laws.h            the laws' prototypes
        firmware/proto/gen/registry_law_cases.inc     ctrl_step's dispatch
        firmware/proto/gen/registry_models.h          the model objects
        firmware/proto/gen/registry_model_cases.inc   model_by_id's cases
        firmware/proto/gen/registry_model_info.inc    the model catalogue's rows
        firmware/proto/gen/registry_presets.inc       the presets' values
        firmware/proto/gen/registry.mk                the law and model sources of the build
        firmware/proto/gen/registry_stack_hints.txt   the laws' indirect calls, for make stack
        firmware/proto/haac.dbc                       the Controller value tables and ranges (only those lines)

The host reads the same file as package data (``haac/proto/haac_registry.toml``, in a checkout a
link to the firmware's): ``controllers()``, ``presets()`` and ``models()`` (name -> protocol value)
are haac.proto.frames' CONTROLLERS, PRESETS and MODELS, which the scenarios and the CLI's choices
take; ``labels()`` names the laws in reports; ``table()`` gives the whole registry (a model's
joints and parameters, a law's presets). tests/host/test_registry.py
regenerates everything and fails if a committed file differs.
"""

from __future__ import annotations

import hashlib
import re
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

from haac.proto import params as params_table
from haac.proto.files import generator_main, write_if_changed

REGISTRY_RESOURCE = resources.files("haac.proto") / "haac_registry.toml"
REPO = Path(__file__).resolve().parents[3]
GEN_DIR = REPO / "firmware" / "proto" / "gen"
CORE_DIR = REPO / "firmware" / "core"
DBC_PATH = REPO / "firmware" / "proto" / "haac.dbc"
NOTE = ("Generated from firmware/proto/haac_registry.toml by `make gen` (host/haac/proto/registry.py);\n"
        " * do not edit: tests/host/test_registry.py fails when it is stale.")
BACKENDS = ("f32", "q16")
# what every law reads (ctrl_law_tmpl.h, ctrl_common.c): a law's `params` lists the others
COMMON_PARAMS = ("period_us", "features", "q_limit_rad", "qdot_limit_rad_s", "qddot_limit_rad_s2", "lambda",
                 "p_hat0", "torque_max_nm")
_NAME = re.compile(r"[a-z][a-z0-9]*")
_MODEL_NAME = re.compile(r"[a-z][a-z0-9]*(?:-[a-z0-9]+)*")
_PLANT_REF = re.compile(r"haac\.plant\.[a-z0-9_.]+:[A-Za-z_][A-Za-z0-9_]*")
_NOMINAL = re.compile(r"^(?:(?P<k>[0-9.eE+-]+) x )?nominal$")


class RegistryError(ValueError):
    """The registry is inconsistent (the message says where)."""


@dataclass(frozen=True)
class Preset:
    """A parameter preset: SelectController's Value, --preset."""

    id: int
    name: str
    desc: str

    @property
    def enum(self) -> str:
        """The C enumerator (CTRL_PRESET_PAPER)."""
        return "CTRL_PRESET_" + self.name.upper()


@dataclass(frozen=True)
class Value:
    """A value a preset sets: ``value`` into every element of parameter ``param``, or with
    ``of_nominal`` ``value`` times the model's catalogue P (a per-model-parameter row)."""

    param: str
    value: float
    of_nominal: bool


@dataclass(frozen=True)
class Law:
    """A control law, as one row of the registry."""

    id: int
    name: str
    dbc: str
    label: str
    desc: str
    params: tuple[str, ...]
    presets: tuple[tuple[str, tuple[Value, ...]], ...]  # (preset name, its values), in preset order

    @property
    def enum(self) -> str:
        """The C enumerator (CTRL_HAAC)."""
        return "CTRL_" + self.name.upper()

    @property
    def step(self) -> str:
        """The public step (haac_step)."""
        return f"{self.name}_step"

    @property
    def source(self) -> str:
        """Its file in firmware/core (ctrl_haac.c): the step and the law's two instances."""
        return f"ctrl_{self.name}.c"

    @property
    def template(self) -> str:
        """Its template in firmware/core (ctrl_haac_law.h)."""
        return f"ctrl_{self.name}_law.h"

    def preset(self, name: str) -> tuple[Value, ...] | None:
        """The values of preset ``name``, or None if the law has no such preset."""
        return dict(self.presets).get(name)


@dataclass(frozen=True)
class Model:
    """A plant model, as one row of the registry."""

    id: int
    name: str
    source: str
    functions: str
    joints: int
    params: int
    desc: str
    p_nominal: tuple[float, ...]
    inertia_min_kgm2: tuple[float, ...]
    torque_rated_nm: tuple[float, ...]
    overrides: tuple[Value, ...]
    plant: str  # the host's plant row, "module:ATTR" (haac.plant.PLANTS)

    @property
    def c(self) -> str:
        """The C name (arm2_printed)."""
        return self.name.replace("-", "_")

    @property
    def enum(self) -> str:
        """The C enumerator (MODEL_ARM2_PRINTED)."""
        return "MODEL_" + self.c.upper()

    @property
    def object(self) -> str:
        """The model object of its source (model_arm2_printed)."""
        return f"model_{self.c}"


@dataclass(frozen=True)
class Registry:
    """The presets, the laws and the models, each in id order."""

    presets: tuple[Preset, ...]
    laws: tuple[Law, ...]
    models: tuple[Model, ...]
    sha256: str = ""  # of the registry's text: the build compares it with the file's (registry.mk)

    def law(self, name: str) -> Law:
        """The law called ``name``; KeyError if there is none."""
        for law in self.laws:
            if law.name == name:
                return law
        raise KeyError(name)

    def model(self, name: str) -> Model:
        """The model called ``name``; KeyError if there is none."""
        for m in self.models:
            if m.name == name:
                return m
        raise KeyError(name)


def _ids(rows: list[dict[str, object]], what: str) -> None:
    for k, row in enumerate(rows):
        if row.get("id") != k:
            raise RegistryError(f"{what} {row.get('name', k)!r}: ids are 0, 1, ... in order; expected {k}, "
                                f"got {row.get('id')!r}")


def _keys(row: dict[str, object], allowed: set[str], where: str) -> None:
    unknown = set(row) - allowed
    if unknown:
        raise RegistryError(f"{where}: unknown keys {sorted(unknown)}")


def _text(row: dict[str, object], key: str, where: str, default: str | None = None) -> str:
    v = row.get(key, default)
    if not isinstance(v, str):
        raise RegistryError(f"{where}: {key} must be a string")
    return v


def _floats(v: object, n: int, where: str) -> tuple[float, ...]:
    if not isinstance(v, list) or len(v) != n or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
        raise RegistryError(f"{where}: expected a list of {n} numbers, got {v!r}")
    return tuple(float(x) for x in v)


def _values(spec: object, where: str, pt: params_table.Table, allowed: set[str] | None) -> tuple[Value, ...]:
    """The values of a preset or of a model's overrides, checked against the parameter table."""
    if not isinstance(spec, dict):
        raise RegistryError(f"{where}: expected a table of parameter = value")
    out = []
    for name, v in spec.items():
        try:
            p = pt.by_name(name)
        except KeyError:
            raise RegistryError(f"{where}: {name!r} is not a parameter of haac_params.toml") from None
        if allowed is not None and name not in allowed:
            raise RegistryError(f"{where}: {name!r} is not among the law's params nor read by every law")
        if isinstance(v, str):
            m = _NOMINAL.match(v)
            if m is None or p.dim != "params":
                raise RegistryError(f"{where}: {name} = {v!r}: a string is 'nominal' or 'K x nominal', "
                                    "for a per-model-parameter row only")
            try:
                k = float(m.group("k") or 1.0)
            except ValueError:
                raise RegistryError(f"{where}: {name} = {v!r}: K is not a number") from None
            out.append(Value(name, k, True))
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise RegistryError(f"{where}: {name} = {v!r}: expected a number or 'K x nominal'")
        if not p.min <= v <= p.max or (p.type == "u32" and not float(v).is_integer()):
            raise RegistryError(f"{where}: {name} = {v!r} is outside the parameter's {p.min:g}..{p.max:g}")
        out.append(Value(name, float(v), False))
    return tuple(out)


def load(path: str | Path | None = None, params: params_table.Table | None = None) -> Registry:
    """Parse and check the registry.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        Another registry; by default the package's own.
    params : haac.proto.params.Table, optional
        The parameter table the laws and presets name (default: the package's).

    Raises
    ------
    RegistryError
        A row is incomplete or inconsistent: ids not 0..N-1 in order, a duplicate name, a law's
        parameter or preset value the parameter table does not have, a model larger than the
        build's arrays, a catalogue of the wrong length, ...
    """
    text = Path(path).read_bytes() if path is not None else REGISTRY_RESOURCE.read_bytes()
    src = tomllib.loads(text.decode())
    pt = params or params_table.table()
    _keys(src, {"preset", "law", "model"}, "the registry")
    rows_p, rows_l, rows_m = src.get("preset", []), src.get("law", []), src.get("model", [])
    if not rows_p or not rows_l or not rows_m:
        raise RegistryError("the registry needs [[preset]], [[law]] and [[model]] rows")
    for rows, what in ((rows_p, "preset"), (rows_l, "law"), (rows_m, "model")):
        _ids(rows, what)
        names = [r.get("name") for r in rows]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise RegistryError(f"{what} {sorted(map(str, dup))[0]!r} defined twice")
    presets = []
    for row in rows_p:
        where = f"preset {row.get('name')!r}"
        _keys(row, {"id", "name", "desc"}, where)
        name = _text(row, "name", where)
        if not _NAME.fullmatch(name):
            raise RegistryError(f"{where}: name must be a C identifier in lower case, without '_'")
        presets.append(Preset(int(row["id"]), name, _text(row, "desc", where, "")))
    preset_names = [p.name for p in presets]
    laws = []
    for row in rows_l:
        where = f"law {row.get('name')!r}"
        _keys(row, {"id", "name", "dbc", "label", "desc", "params", "presets"}, where)
        name = _text(row, "name", where)
        if not _NAME.fullmatch(name):
            raise RegistryError(f"{where}: name must be a C identifier in lower case, without '_'")
        lp = row.get("params", [])
        if not isinstance(lp, list) or not all(isinstance(x, str) for x in lp):
            raise RegistryError(f"{where}: params must be a list of parameter names")
        for x in lp:
            if x not in pt.names:
                raise RegistryError(f"{where}: params: {x!r} is not a parameter of haac_params.toml")
            if x in COMMON_PARAMS:
                raise RegistryError(f"{where}: params: every law reads {x!r}; list only the law's own")
        spec = row.get("presets", {})
        if not isinstance(spec, dict):
            raise RegistryError(f"{where}: presets must be a table: presets.<preset> = {{...}}")
        for pn in spec:
            if pn not in preset_names:
                raise RegistryError(f"{where}: presets.{pn}: no such preset (presets: {', '.join(preset_names)})")
        if not spec:
            raise RegistryError(f"{where} has no presets, so the drive refuses it at every configuration: give its "
                                f"[[law]] row in firmware/proto/haac_registry.toml presets.<preset> = {{...}} "
                                f"({', '.join(preset_names)})")
        allowed = set(lp) | set(COMMON_PARAMS)
        lpresets = tuple((pn, _values(spec[pn], f"{where} presets.{pn}", pt, allowed))
                         for pn in preset_names if pn in spec)
        dbc = _text(row, "dbc", where, name.upper())
        if not re.fullmatch(r"[A-Za-z][A-Za-z0-9]*", dbc):
            raise RegistryError(f"{where}: dbc must be a DBC value name (letters and digits)")
        laws.append(Law(id=int(row["id"]), name=name, dbc=dbc, label=_text(row, "label", where, dbc),
                        desc=_text(row, "desc", where, ""), params=tuple(lp), presets=lpresets))
    models = []
    for row in rows_m:
        where = f"model {row.get('name')!r}"
        _keys(row, {"id", "name", "source", "functions", "joints", "params", "desc", "p_nominal",
                    "inertia_min_kgm2", "torque_rated_nm", "overrides", "plant"}, where)
        name = _text(row, "name", where)
        if not _MODEL_NAME.fullmatch(name):
            raise RegistryError(f"{where}: name must be lower case letters, digits and '-'")
        c = name.replace("-", "_")
        source = _text(row, "source", where)
        if not re.fullmatch(r"model_[a-z0-9_]+\.c", source):
            raise RegistryError(f"{where}: source must be a file model_*.c of firmware/core")
        n, m = row.get("joints"), row.get("params")
        if not isinstance(n, int) or not 1 <= n <= pt.joints:
            raise RegistryError(f"{where}: joints must be 1..{pt.joints} (HAAC_MAX_JOINTS)")
        if not isinstance(m, int) or not 1 <= m <= pt.n_params:
            raise RegistryError(f"{where}: params must be 1..{pt.n_params} (HAAC_MAX_PARAMS)")
        overrides = _values(row.get("overrides", {}), f"{where} overrides", pt, None)
        plant = _text(row, "plant", where)
        if not _PLANT_REF.fullmatch(plant):
            raise RegistryError(f"{where}: plant must be \"haac.plant.<module>:<ROW>\", got {plant!r}")
        models.append(Model(id=int(row["id"]), name=name, source=source,
                            functions=_text(row, "functions", where, c), joints=n, params=m,
                            desc=_text(row, "desc", where, ""),
                            p_nominal=_floats(row.get("p_nominal"), m, f"{where} p_nominal"),
                            inertia_min_kgm2=_floats(row.get("inertia_min_kgm2"), n, f"{where} inertia_min_kgm2"),
                            torque_rated_nm=_floats(row.get("torque_rated_nm"), n, f"{where} torque_rated_nm"),
                            overrides=overrides, plant=plant))
    return Registry(presets=tuple(presets), laws=tuple(laws), models=tuple(models),
                    sha256=hashlib.sha256(text).hexdigest())


@lru_cache(maxsize=1)
def table() -> Registry:
    """The package's registry, loaded once."""
    return load()


def controllers() -> dict[str, int]:
    """The laws by name: their protocol values (frames.CONTROLLERS, --controller's choices)."""
    return {law.name: law.id for law in table().laws}


def presets() -> dict[str, int]:
    """The presets by name: their protocol values (frames.PRESETS, --preset's choices)."""
    return {p.name: p.id for p in table().presets}


def law_presets() -> dict[str, tuple[str, ...]]:
    """The presets each law has, by law name (the drive refuses any other at configuration)."""
    return {law.name: tuple(n for n, _ in law.presets) for law in table().laws}


def plants() -> dict[str, str]:
    """The models by name: their host plant rows, "module:ATTR" (haac.plant.PLANTS)."""
    return {m.name: m.plant for m in table().models}


def models() -> dict[str, int]:
    """The models by name: their protocol values (frames.MODELS, --model's choices)."""
    return {m.name: m.id for m in table().models}


def labels() -> dict[str, str]:
    """How reports name each law (``{"pdac": "PD-AC", ...}``)."""
    return {law.name: law.label for law in table().laws}


# ------------------------------------------------------------------ the C side

def _c_float(v: float) -> str:
    return f"{float(v)!r}f"


def _comment(s: str) -> str:
    return s.replace("*/", "* /")


def _head(name: str, *what: str) -> list[str]:
    return ["/*", f" * {name} - {what[0]}", *(f" * {w}" for w in what[1:]), f" * {NOTE}", " */"]


def _names_list(names: list[str], sep: str, last: str) -> str:
    return names[0] if len(names) == 1 else sep.join(names[:-1]) + last + names[-1]


def render_header(r: Registry) -> str:
    """gen/registry.h: the enums of laws, presets and models, and their names."""
    L = _head("registry.h", "the control laws, the presets and the plant models: identifiers, names.")
    L += ["#ifndef HAAC_REGISTRY_H", "#define HAAC_REGISTRY_H", "",
          "/* The control laws (the protocol's Controller values, SelectController's Arg). */", "typedef enum {"]
    L += [f"    {law.enum} = {law.id}, /* {_comment(law.desc)} */" for law in r.laws]
    L += [f"    CTRL_KIND_COUNT = {len(r.laws)}", "} ctrl_kind_t;", "",
          "/* The parameter presets (SelectController's Value); a law has the ones its row lists. */",
          "typedef enum {"]
    L += [f"    {p.enum} = {p.id}, /* {_comment(p.desc)} */" for p in r.presets]
    L += [f"    CTRL_PRESET_COUNT = {len(r.presets)}", "} ctrl_preset_t;", "",
          "/* The plant models (0x2010 sub 2). */", "typedef enum {"]
    L += [f"    {m.enum} = {m.id}, /* {_comment(m.desc)} */" for m in r.models]
    L += [f"    MODEL_COUNT = {len(r.models)}", "} model_id_t;", "",
          "/* The names, by identifier (initialisers of const char *const arrays), and as --help lists them. */"]
    for macro, names in (("CTRL_KIND", [law.name for law in r.laws]), ("CTRL_PRESET", [p.name for p in r.presets]),
                         ("MODEL", [m.name for m in r.models])):
        L += [f"#define {macro}_NAMES {{{', '.join(f'{chr(34)}{n}{chr(34)}' for n in names)}}}",
              f'#define {macro}_NAMES_HELP "{" | ".join(names)}"',
              f'#define {macro}_NAMES_TEXT "{_names_list(names, ", ", " or ")}"']
    L += ["", "#endif /* HAAC_REGISTRY_H */", ""]
    return "\n".join(L)


def render_names(r: Registry) -> str:
    """gen/registry_names.h: the backend suffix of each law's step and each model object."""
    L = _head("registry_names.h", "the laws' steps and the model objects with the backend's suffix",
              "(names.h includes it, after NUM_SUFFIX).")
    L += ["#ifndef HAAC_REGISTRY_NAMES_H", "#define HAAC_REGISTRY_NAMES_H", ""]
    L += [f"#define {law.step} NUM_SUFFIX({law.step})" for law in r.laws]
    L += [f"#define {m.object} NUM_SUFFIX({m.object})" for m in r.models]
    L += ["", "#endif /* HAAC_REGISTRY_NAMES_H */", ""]
    return "\n".join(L)


def render_laws(r: Registry) -> str:
    """gen/registry_laws.h: the prototypes of the laws' steps (ctrl.h includes it)."""
    L = _head("registry_laws.h", "the public step of each law (ctrl_<name>.c), error contract of ctrl.h.")
    L += ["#ifndef HAAC_REGISTRY_LAWS_H", "#define HAAC_REGISTRY_LAWS_H", ""]
    for law in r.laws:
        L += [f"/* {_comment(law.desc)} ({law.source}) */",
              f"haac_err_t {law.step}(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out);"]
    L += ["", "#endif /* HAAC_REGISTRY_LAWS_H */", ""]
    return "\n".join(L)


def render_law_cases(r: Registry) -> str:
    """gen/registry_law_cases.inc: the cases of ctrl_step's switch (ctrl_common.c)."""
    L = _head("registry_law_cases.inc", "ctrl_step's cases, one per law (inside its switch).")
    L += [f"case {law.enum}: return {law.step}(cfg, st, in, out);" for law in r.laws]
    return "\n".join(L) + "\n"


def render_models(r: Registry) -> str:
    """gen/registry_models.h: the model objects (model.h includes it)."""
    L = _head("registry_models.h", "the model objects, one per model (model.h).")
    L += ["#ifndef HAAC_REGISTRY_MODELS_H", "#define HAAC_REGISTRY_MODELS_H", ""]
    L += [f"extern const haac_model_t {m.object}; /* {_comment(m.desc)} ({m.source}) */" for m in r.models]
    L += ["", "#endif /* HAAC_REGISTRY_MODELS_H */", ""]
    return "\n".join(L)


def render_model_cases(r: Registry) -> str:
    """gen/registry_model_cases.inc: the cases of model_by_id's switch (models.c)."""
    L = _head("registry_model_cases.inc", "model_by_id's cases, one per model (inside its switch).")
    L += [f"case {m.enum}: return &{m.object};" for m in r.models]
    return "\n".join(L) + "\n"


def _c_floats(xs: tuple[float, ...]) -> str:
    return "{" + ", ".join(_c_float(x) for x in xs) + "}"


def render_model_info(r: Registry) -> str:
    """gen/registry_model_info.inc: the rows of model_info_table (model_info.c)."""
    L = _head("registry_model_info.inc", "the rows of model_info_table (model_info.c), by model_id_t:",
              "{name, n, m, p_nominal, inertia_min_kgm2, torque_rated_nm}.")
    for m in r.models:
        L.append(f'{{"{m.name}", {m.joints}, {m.params}, {_c_floats(m.p_nominal)}, '
                 f'{_c_floats(m.inertia_min_kgm2)}, {_c_floats(m.torque_rated_nm)}}},')
    return "\n".join(L) + "\n"


def render_presets(r: Registry, pt: params_table.Table | None = None) -> str:
    """gen/registry_presets.inc: which presets each law has and the values the presets set
    (ctrl_params.c).

    Parameters
    ----------
    r : Registry
        The registry.
    pt : haac.proto.params.Table, optional
        The parameter table (default: the package's).
    """
    pt = pt or params_table.table()
    L = _head("registry_presets.inc", "the presets: which ones each law has, and what they set",
              "(ctrl_params.c, which defines preset_value_t and PRESET_ANY).")
    L += ["", "/* The presets each law has, by ctrl_kind_t (bit ctrl_preset_t): a law without the one asked",
          " * for is refused (HAAC_EINVAL). */", "static const uint8_t law_presets[CTRL_KIND_COUNT] = {"]
    for law in r.laws:
        mask = sum(1 << p.id for p in r.presets if law.preset(p.name) is not None)
        have = ", ".join(n for n, _ in law.presets) or "none"
        L.append(f"    0x{mask:02X}u, /* {law.name}: {have} */")
    L += ["};", "",
          "/* The values the presets set, applied in this order after the defaults and the model's catalogue",
          " * values: the models' overrides (every preset), then each law's preset. Rows:",
          " * {law, model, preset, parameter (| PRESET_NOMINAL: value x the model's p_nominal), value}. */",
          "static const preset_value_t preset_values[] = {"]
    rows = []
    for m in r.models:
        rows += [("PRESET_ANY", m.enum, "PRESET_ANY", v, f"{m.name}") for v in m.overrides]
    for law in r.laws:
        for pn, values in law.presets:
            p = next(x for x in r.presets if x.name == pn)
            rows += [(law.enum, "PRESET_ANY", p.enum, v, f"{law.name} {pn}") for v in values]
    for lw, md, pr, v, what in rows:
        pid = pt.by_name(v.param).enum + (" | PRESET_NOMINAL" if v.of_nominal else "")
        L.append(f"    {{{lw}, {md}, {pr}, {pid}, {_c_float(v.value)}}}, /* {what} */")
    if not rows:
        L.append("    {PRESET_ANY, PRESET_ANY, PRESET_ANY, 0u, 0.0f}, /* none (an empty array is not C) */")
    L += ["};", ""]
    return "\n".join(L)


def render_mk(r: Registry) -> str:
    """gen/registry.mk: the law and model sources of firmware/core, compiled per backend, and what
    mk/check_registry.sh checks before a build (the registry's digest, each row's pieces)."""
    sources = list(dict.fromkeys(m.source for m in r.models))
    return "\n".join([
        "# registry.mk - the laws' and the models' sources (firmware/core), compiled once per backend.",
        "# Generated from firmware/proto/haac_registry.toml by `make gen` (host/haac/proto/registry.py);",
        "# do not edit: tests/host/test_registry.py fails when it is stale. mk/sources.mk includes it",
        "# and checks with mk/check_registry.sh that the registry is still this one (its SHA-256) and that",
        "# every row has its files and every law template or model file its row.",
        f"REGISTRY_SHA256 := {r.sha256}",
        f"REGISTRY_MODEL_SRC := {' '.join(sources)}",
        f"REGISTRY_LAW_SRC := {' '.join(law.source for law in r.laws)}",
        f"REGISTRY_LAWS := {' '.join(law.name for law in r.laws)}",
        f"REGISTRY_MODELS := {' '.join(f'{m.object}={m.source}' for m in r.models)}", ""])


def render_stack_hints(r: Registry) -> str:
    """gen/registry_stack_hints.txt: what each law's indirect call reaches, for mk/stack_usage.py."""
    funcs = list(dict.fromkeys(f"{m.functions}_{f}" for m in r.models for f in ("regressor", "dcg")))
    L = ["# registry_stack_hints.txt - targets of the laws' indirect calls in the drive images, for",
         "# mk/stack_usage.py (with mk/stack_hints.txt). Generated from firmware/proto/haac_registry.toml by",
         "# `make gen` (host/haac/proto/registry.py); do not edit: tests/host/test_registry.py fails when it",
         "# is stale. A law's step calls the model through its table (model.h): every model's regressor,",
         "# and the D, C, G matrices (listed too, to stay conservative)."]
    L += [f"{law.step}_{b}: {' '.join(funcs)}" for b in BACKENDS for law in r.laws]
    return "\n".join(L) + "\n"


# ------------------------------------------------------------------- the DBC

_SG_CONTROLLER = re.compile(r"^( SG_ Controller : \d+\|(\d+)@1\+ \(1,0\) \[)-?\d+\|-?\d+(\] .*)$", re.M)
_VAL_CONTROLLER = re.compile(r"^(VAL_ \d+ Controller) .*;$", re.M)


def render_dbc(r: Registry, dbc: str) -> str:
    """The DBC text with its Controller ranges and value tables from the laws; nothing else changes.

    Parameters
    ----------
    r : Registry
        The registry.
    dbc : str
        The DBC's current text.

    Raises
    ------
    RegistryError
        The DBC has no Controller signal or value table to rewrite, or a Controller signal is too
        narrow for the laws' ids.
    """
    hi = r.laws[-1].id

    def sig(m: re.Match[str]) -> str:
        if hi >= 1 << int(m.group(2)):
            raise RegistryError(f"a Controller signal of {m.group(2)} bits cannot carry law id {hi}")
        return f"{m.group(1)}0|{hi}{m.group(3)}"

    out, n_sig = _SG_CONTROLLER.subn(sig, dbc)
    values = " ".join(f'{law.id} "{law.dbc}"' for law in r.laws)
    out, n_val = _VAL_CONTROLLER.subn(lambda m: f"{m.group(1)} {values} ;", out)
    if n_sig == 0 or n_val != n_sig:
        raise RegistryError(f"the DBC has {n_sig} Controller signals and {n_val} Controller value tables")
    return out


# ------------------------------------------------------------------ writing

FILES = ("registry.h", "registry_names.h", "registry_laws.h", "registry_law_cases.inc", "registry_models.h",
         "registry_model_cases.inc", "registry_model_info.inc", "registry_presets.inc", "registry.mk",
         "registry_stack_hints.txt")


def outputs(r: Registry, dbc_text: str, pt: params_table.Table | None = None) -> dict[str, str]:
    """Every generated text by its path relative to the repository.

    Parameters
    ----------
    r : Registry
        The registry.
    dbc_text : str
        The DBC's current text (its Controller lines are rewritten).
    pt : haac.proto.params.Table, optional
        The parameter table (default: the package's).
    """
    gen = GEN_DIR.relative_to(REPO)
    texts = (render_header(r), render_names(r), render_laws(r), render_law_cases(r), render_models(r),
             render_model_cases(r), render_model_info(r), render_presets(r, pt), render_mk(r),
             render_stack_hints(r))
    out = {str(gen / f): t for f, t in zip(FILES, texts, strict=True)}
    out[str(DBC_PATH.relative_to(REPO))] = render_dbc(r, dbc_text)
    return out


def check_sources(r: Registry, core: Path = CORE_DIR) -> None:
    """Raise RegistryError naming the first law or model whose source file is missing, or the first
    law template or model file that no row names.

    Parameters
    ----------
    r : Registry
        The registry.
    core : pathlib.Path
        firmware/core.
    """
    for law in r.laws:
        for f in (law.source, law.template):
            if not (core / f).is_file():
                raise RegistryError(f"law {law.name!r}: firmware/core/{f} is missing")
    for m in r.models:
        if not (core / m.source).is_file():
            raise RegistryError(f"model {m.name!r}: firmware/core/{m.source} is missing")
    # the other way: a template or a model file without its row would never be compiled
    for path in sorted(core.glob("ctrl_*_law.h")):
        if path.name[len("ctrl_"):-len("_law.h")] not in {law.name for law in r.laws}:
            raise RegistryError(f"firmware/core/{path.name} has no [[law]] row")
    for path in sorted(core.glob("model_*.c")):
        if path.name not in {"model_info.c", "model_eval.c"} and path.name not in {m.source for m in r.models}:
            raise RegistryError(f"firmware/core/{path.name} has no [[model]] row")


def generate(root: str | Path = REPO, source: str | Path | None = None) -> list[Path]:
    """Write the generated files under ``root`` (atomically); returns the paths written.

    Parameters
    ----------
    root : str or pathlib.Path
        The repository (the DBC is read from, and rewritten in, its firmware/proto).
    source : str or pathlib.Path, optional
        The registry; by default the package's own.
    """
    root = Path(root)
    r = load(source)
    check_sources(r, root / CORE_DIR.relative_to(REPO))
    dbc = root / DBC_PATH.relative_to(REPO)
    written = []
    for rel, text in outputs(r, dbc.read_text()).items():
        if write_if_changed(root / rel, text):
            written.append(root / rel)
    return written


def main(argv: list[str] | None = None) -> int:
    """python -m haac.proto.registry (make gen): write every generated file; returns the exit status."""
    return generator_main(argv, "python -m haac.proto.registry   (writes firmware/proto/gen/registry* and the DBC's "
                          "Controller lines)", generate, errors=(RegistryError,), source="haac_registry.toml")


if __name__ == "__main__":
    raise SystemExit(main())
