"""The sweep specification (SPEC.toml): what runs a sweep makes.

A run is a flat dict of inputs, keyed by the names below. ``[base]`` gives
fixed inputs, ``[grid]`` (or several ``[[grid]]`` tables, whose runs are
concatenated) lists values whose Cartesian product makes the grid points, and
``[random]`` draws ``runs`` samples from ``seed``; every sample is run at
every grid point with the same draws, so runs of one sample can be compared
(docs/sweeps.md). Every error names the table and the key.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from haac.errors import UsageError
from haac.plant.arm2 import P_TRUE, is_arm
from haac.proto.params import table as param_table
from haac.run.scenario import ADAPT_READINGS, CONTROLLERS, NUMERICS, PARAM, PRESETS, Scenario

MAX_RUNS = 10**6  # more than this needs --yes


@dataclass(frozen=True)
class Option:
    """An input key: its type, allowed values or range, and what it is."""

    kind: type            # str, int, float or bool
    choices: tuple = ()
    lo: float = -math.inf
    hi: float = math.inf
    help: str = ""


OPTIONS: dict[str, Option] = {
    "controller": Option(str, tuple(CONTROLLERS), help="haac, pdac or smac"),
    "disturbance": Option(int, (0, 1, 2, 3), help="0 none, 1 eq. (26), 2 eq. (27), 3 eq. (28)"),
    "duration_s": Option(float, lo=1e-3, hi=3600.0, help="simulated seconds"),
    "rate_hz": Option(float, lo=800.0, hi=10000.0, help="control rate"),
    "numeric": Option(str, NUMERICS, help="float or fixed"),
    "preset": Option(str, tuple(PRESETS), help="paper or production"),
    "adapt": Option(str, tuple(ADAPT_READINGS), help="reading of eq. (9): literal or gamma"),
    "substeps": Option(int, lo=1, hi=64, help="RK4 substeps per period"),
    "delay": Option(bool, help="one-period measurement delay"),
    "seed": Option(int, lo=0, hi=2**63 - 1, help="seed of the sensor noise"),
    "plant.p1_error_pct": Option(float, lo=-90.0, hi=900.0, help="error of the plant's p1, %"),
    "plant.p2_error_pct": Option(float, lo=-90.0, hi=900.0, help="error of the plant's p2, %"),
    "plant.p3_error_pct": Option(float, lo=-90.0, hi=900.0, help="error of the plant's p3, %"),
    "sensor.q_noise_rad": Option(float, lo=0.0, hi=1.0, help="std of the noise on q"),
    "sensor.qdot_noise_rad_s": Option(float, lo=0.0, hi=100.0, help="std of the noise on qdot"),
}
# param.NAME or param.NAME[I]: a controller parameter (haac sim --param NAME[I]=VALUE; I = 0 if omitted)
_PARAM_KEY = re.compile(r"^param\.([a-z0-9_]+)(?:\[(\d+)\])?$")
_SCENARIO_FIELDS = {"controller": "controller", "disturbance": "disturbance", "duration_s": "duration_s",
                    "rate_hz": "rate_hz", "numeric": "numeric", "preset": "preset", "adapt": "adapt",
                    "substeps": "substeps", "delay": "delay", "seed": "seed",
                    "sensor.q_noise_rad": "q_noise_rad", "sensor.qdot_noise_rad_s": "qdot_noise_rad_s"}
_PLANT_ERRORS = ("plant.p1_error_pct", "plant.p2_error_pct", "plant.p3_error_pct")
_DISTRIBUTIONS = ("uniform", "choice")


def option(key: str, where: str) -> Option:
    """The Option of an input key; UsageError naming ``where`` and the key if it is unknown.

    Parameters
    ----------
    key : str
        An input key: a name of OPTIONS, or ``param.NAME`` / ``param.NAME[I]``.
    where : str
        Where the key is, for the message ("SPEC: [base]").
    """
    if key in OPTIONS:
        return OPTIONS[key]
    m = _PARAM_KEY.match(key)
    if m:
        if m.group(1) not in PARAM:
            raise UsageError(f"{where} {key}: unknown parameter {m.group(1)!r} (names: {', '.join(PARAM)})")
        prm = param_table().by_name(m.group(1))
        if int(m.group(2) or 0) >= prm.count:
            raise UsageError(f"{where} {key}: index {m.group(2)} is outside 0..{prm.count - 1}")
        return Option(float, lo=prm.min, hi=prm.max, help=f"controller parameter {prm.name}")
    raise UsageError(f"{where} {key}: unknown option (options: {', '.join(OPTIONS)}, param.NAME[I])")


def check_value(key: str, opt: Option, v: Any, where: str) -> Any:
    """v as the option's type, checked; UsageError naming the key.

    Parameters
    ----------
    key : str
        The input key, for the message.
    opt : Option
        Its type, choices and range (`option`).
    v : object
        The value as TOML gave it.
    where : str
        Where the value is, for the message.
    """
    if opt.kind is bool:
        if not isinstance(v, bool):
            raise UsageError(f"{where} {key}: expected true or false, got {v!r}")
        return v
    if opt.kind is str:
        if not isinstance(v, str):
            raise UsageError(f"{where} {key}: expected a string, got {v!r}")
    elif opt.kind is int:
        if isinstance(v, bool) or not isinstance(v, int):
            raise UsageError(f"{where} {key}: expected an integer, got {v!r}")
    else:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise UsageError(f"{where} {key}: expected a number, got {v!r}")
        v = float(v)
        if not math.isfinite(v):
            raise UsageError(f"{where} {key}: {v!r} is not finite")
    if opt.choices and v not in opt.choices:
        raise UsageError(f"{where} {key}: {v!r} is not one of {', '.join(map(str, opt.choices))}")
    if opt.kind in (int, float) and not opt.lo <= v <= opt.hi:
        raise UsageError(f"{where} {key}: {v:g} is outside {opt.lo:g}..{opt.hi:g}")
    return v


def _flatten(table: dict, prefix: str = "", keep=lambda key, d: False) -> dict:
    out = {}
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and not keep(key, v):
            out.update(_flatten(v, key + ".", keep))
        else:
            out[key] = v
    return out


def _is_distribution(key: str, d: dict) -> bool:
    """A table in [random] is a distribution (not a table of keys) when its name is an input key
    or its keys are distribution names."""
    return key in OPTIONS or bool(_PARAM_KEY.match(key)) or key == "plant.p_error_pct" or \
        (bool(d) and set(d) <= set(_DISTRIBUTIONS))


@dataclass
class Distribution:
    """A [random] distribution: ``uniform`` (args lo, hi) or ``choice`` (args the values)."""

    kind: str        # uniform or choice
    args: tuple
    integer: bool = False  # uniform over the integers lo..hi


@dataclass
class Spec:
    """A parsed sweep specification."""

    path: str
    base: dict = field(default_factory=dict)
    grids: list = field(default_factory=list)      # [{key: [values]}]
    random_runs: int = 0                           # 0: no [random]
    random_seed: int = 0
    random: dict = field(default_factory=dict)     # {key: Distribution}, keys sorted at draw time
    title: str = ""

    # -- what the runs are ---------------------------------------------------
    @property
    def grid_points(self) -> int:
        """Points of the grids (1 without a grid)."""
        return sum(math.prod(len(v) for v in g.values()) for g in self.grids) if self.grids else 1

    @property
    def n_runs(self) -> int:
        """Runs: grid points x random samples."""
        return self.grid_points * max(1, self.random_runs)

    @property
    def grid_keys(self) -> list[str]:
        """Keys of the grids, in the order they first appear."""
        keys: list[str] = []
        for g in self.grids:
            keys += [k for k in g if k not in keys]
        return keys

    @property
    def random_keys(self) -> list[str]:
        """Keys drawn per sample: ``seed`` (with [random]) and the distributions' keys."""
        keys = sorted(self.random)
        return (["seed"] if self.random_runs else []) + keys

    @property
    def varying(self) -> list[str]:
        """Input keys that are columns of the table (grid keys, then drawn ones)."""
        out = list(self.grid_keys)
        out += [k for k in self.random_keys if k not in out]
        if "seed" not in out:
            out.append("seed")
        return out

    def points(self) -> Iterator[dict]:
        """Every grid point as {key: value}, grid after grid."""
        if not self.grids:
            yield {}
            return
        for g in self.grids:
            keys = list(g)
            for combo in itertools.product(*(g[k] for k in keys)):
                yield dict(zip(keys, combo))

    def draws(self, sample: int) -> dict:
        """The random inputs of one sample: the same for every grid point."""
        rng = np.random.default_rng([self.random_seed, sample])
        out: dict[str, Any] = {"seed": int(rng.integers(0, 2**63 - 1))}
        for key in sorted(self.random):
            out[key] = self._draw(key, rng)
        plant = [k for k in _PLANT_ERRORS if k in self.random]
        for _ in range(1000):
            errors = [out.get(k, self.base.get(k, 0.0)) for k in _PLANT_ERRORS]
            if is_arm(tuple(p * (1 + e / 100) for p, e in zip(P_TRUE, errors))) or not plant:
                return out
            for k in plant:  # no arm has this P (D(q) not positive definite): draw the plant again
                out[k] = self._draw(k, rng)
        raise UsageError(f"{self.path}: [random] plant errors: 1000 draws in a row are no arm's parameters")

    def _draw(self, key, rng):
        d = self.random[key]
        if d.kind == "uniform":
            lo, hi = d.args
            return int(rng.integers(lo, hi + 1)) if d.integer else float(rng.uniform(lo, hi))
        return d.args[int(rng.integers(0, len(d.args)))]

    def runs(self) -> Iterator[dict]:
        """Every run as {"run_id", "sample", "inputs"}; inputs is the whole flat dict of inputs."""
        samples = range(self.random_runs) if self.random_runs else [None]
        points = list(self.points()) if self.grid_points <= 100000 else None
        for s in samples:
            drawn = self.draws(s) if s is not None else {}
            for point in (points if points is not None else self.points()):
                inputs = {"seed": 0, **self.base, **point, **drawn}
                yield {"run_id": run_id(inputs), "sample": s, "inputs": inputs}


def run_id(inputs: dict) -> str:
    """A run's identity: a hash of all its inputs (a rerun finds its finished runs by it)."""
    text = json.dumps(inputs, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def scenario(inputs: dict) -> Scenario:
    """The Scenario of a run's inputs (what `haac sim` makes of the same options)."""
    kw = {field_: inputs[key] for key, field_ in _SCENARIO_FIELDS.items() if key in inputs}
    errors = tuple(float(inputs.get(k, 0.0)) for k in _PLANT_ERRORS)
    params = []
    for key in sorted(inputs):
        m = _PARAM_KEY.match(key)
        if m:
            params.append((m.group(1), int(m.group(2) or 0), float(inputs[key])))
    return Scenario(plant_error_pct=errors, params=params, **kw)


# -- parsing -------------------------------------------------------------------
def load(path: str | Path) -> Spec:
    """Read and check SPEC.toml; UsageError (one line, naming the key) if anything is wrong."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise UsageError(f"{path}: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise UsageError(f"{path}: not a text file") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise UsageError(f"{path}: not valid TOML: {e}") from None
    return parse(doc, str(path))


def parse(doc: dict, name: str = "SPEC") -> Spec:
    """Check a spec's TOML document; UsageError (one line, naming the key) if anything is wrong.

    Parameters
    ----------
    doc : dict
        The parsed TOML: [base], [grid] or [[grid]], [random], title.
    name : str
        The spec's name (its path) for the messages.
    """
    spec = Spec(path=name)
    for table in doc:
        if table not in ("base", "grid", "random", "title"):
            raise UsageError(f"{name}: [{table}]: unknown table (expected [base], [grid] or [[grid]], [random])")
    title = doc.get("title", "")
    if not isinstance(title, str):
        raise UsageError(f"{name}: title: expected a string")
    spec.title = title
    base = doc.get("base", {})
    if not isinstance(base, dict):
        raise UsageError(f"{name}: base: expected a table [base]")
    for key, v in _flatten(base).items():
        spec.base[key] = check_value(key, option(key, f"{name}: [base]"), v, f"{name}: [base]")
    grids = doc.get("grid", [])
    if isinstance(grids, dict):
        grids = [grids]
    if not isinstance(grids, list) or not all(isinstance(g, dict) for g in grids):
        raise UsageError(f"{name}: grid: expected a table [grid] or tables [[grid]]")
    for i, g in enumerate(grids):
        where = f"{name}: [grid]" if len(grids) == 1 else f"{name}: [[grid]] #{i + 1}"
        flat = _flatten(g)
        if not flat:
            raise UsageError(f"{where}: empty grid (give each key a list of values)")
        out = {}
        for key, values in flat.items():
            opt = option(key, where)
            if not isinstance(values, list):
                raise UsageError(f"{where} {key}: expected a list of values (one value belongs in [base])")
            if not values:
                raise UsageError(f"{where} {key}: empty list")
            vals = [check_value(key, opt, v, where) for v in values]
            if len(set(map(repr, vals))) != len(vals):
                raise UsageError(f"{where} {key}: a value is listed twice")
            out[key] = vals
        spec.grids.append(out)
    for g in spec.grids or [{}]:
        lists = [g.get(k, [spec.base.get(k, 0.0)]) for k in _PLANT_ERRORS]
        for errors in itertools.product(*lists):
            if not is_arm(tuple(p * (1 + e / 100) for p, e in zip(P_TRUE, errors))):
                raise UsageError(f"{name}: plant.p1/p2/p3_error_pct = {', '.join(f'{e:g}' for e in errors)}: "
                                 "p3^2 >= p1 p2, no arm has these parameters (D(q) not positive definite)")
    rnd = doc.get("random")
    if rnd is not None:
        _parse_random(spec, rnd, f"{name}: [random]")
    for key in spec.base:
        if key == "seed" and spec.random_runs:
            raise UsageError(f"{name}: [base] seed: with [random] each sample draws its own seed")
    for key in spec.grid_keys:
        if key in spec.random:
            raise UsageError(f"{name}: [random] {key}: also in [grid]")
        if key == "seed" and spec.random_runs:
            raise UsageError(f"{name}: [grid] seed: with [random] each sample draws its own seed")
    return spec


def _parse_random(spec: Spec, rnd: Any, where: str) -> None:
    if not isinstance(rnd, dict):
        raise UsageError(f"{where}: expected a table")
    flat = _flatten(rnd, keep=_is_distribution)
    runs = flat.pop("runs", None)
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise UsageError(f"{where} runs: expected the number of samples (an integer >= 1), got {runs!r}")
    seed = flat.pop("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise UsageError(f"{where} seed: expected an integer >= 0, got {seed!r}")
    spec.random_runs, spec.random_seed = runs, seed
    for key, v in flat.items():
        if key == "plant.p_error_pct":  # shorthand: each of p1, p2, p3 uniform in +-v %
            keys = list(_PLANT_ERRORS)
        else:
            keys = [key]
        for k in keys:
            opt = option(k, where if k == key else f"{where} {key} ->")
            if k == "seed":
                raise UsageError(f"{where} seed: is the seed of the draws (an integer), not a distribution")
            spec.random[k] = _distribution(k, opt, v, f"{where} {key}" if k != key else f"{where} {k}")
    if not spec.random:
        raise UsageError(f"{where}: no distribution (e.g. plant.p_error_pct = 20, "
                         f"delay = {{choice = [false, true]}})")


def _distribution(key: str, opt: Option, v: Any, where: str) -> Distribution:
    if isinstance(v, (int, float)) and not isinstance(v, bool) and key in _PLANT_ERRORS:
        x = float(v)
        if not 0.0 <= x <= 90.0:
            raise UsageError(f"{where}: {x:g}: expected a half-width 0..90 %")
        return Distribution("uniform", (-x, x))
    if not isinstance(v, dict) or len(v) != 1 or next(iter(v)) not in _DISTRIBUTIONS:
        raise UsageError(f"{where}: expected {{uniform = [lo, hi]}} or {{choice = [values]}}"
                         + (" or a half-width in %" if key in _PLANT_ERRORS else "") + f", got {v!r}")
    kind, args = next(iter(v.items()))
    if not isinstance(args, list) or not args:
        raise UsageError(f"{where}: {kind} needs a non-empty list")
    if kind == "uniform":
        if opt.kind not in (int, float):
            raise UsageError(f"{where}: uniform needs a numeric option (use choice)")
        if len(args) != 2:
            raise UsageError(f"{where}: uniform needs [lo, hi]")
        lo, hi = (check_value(key, opt, a, where) for a in args)
        if lo > hi:
            raise UsageError(f"{where}: uniform [lo, hi] with lo > hi")
        return Distribution("uniform", (lo, hi), opt.kind is int)
    return Distribution("choice", tuple(check_value(key, opt, a, where) for a in args))
