"""Claims C1-C6 beyond the paper: how often each holds over a Monte-Carlo sweep.

The sweep (sweeps/robustness.toml) runs, for every random sample (plant
parameter errors, sensor noise, delay), the five runs that decide the claims
for one reading of eq. (9): HAAC, PD-AC and SM-AC under (26), HAAC under (27)
and (28), all with that sample's draws. Each sample is judged with the
thresholds of the reproduction (haac.sim.paper.judge_metrics); the table gives
the fraction of samples in which a claim holds, with a 95 % Wilson interval.
A sample with a failed run (the drive faulted) is left out of the claims that
need that run, and counted.
"""

from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from haac.errors import UsageError
from haac.outdir import OutputDir
from haac.plant.arm2 import P_TRUE
from haac.sim.paper import CLAIMS, READINGS, THRESHOLDS, judge_metrics
from haac.sim.metrics import unflatten_metrics

if TYPE_CHECKING:
    from haac.sweep.spec import Spec

SPEC = Path(str(resources.files("haac.sim") / "robustness.toml")).resolve()  # sweeps/robustness.toml in a checkout
Z95 = 1.959963984540054
# the runs a claim needs: H = HAAC (26), P = PD-AC (26), S = SM-AC (26), H2/H3 = HAAC (27)/(28)
NEEDS = {"C1": ("H", "P", "S"), "C2": ("H", "P", "S"), "C3": ("H", "P"), "C4": ("H", "P", "S"), "C5": ("H", "P"),
         "C6": ("H", "H2", "H3")}
ROLES = {"H": ("haac", 1), "P": ("pdac", 1), "S": ("smac", 1), "H2": ("haac", 2), "H3": ("haac", 3)}


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a fraction k/n (95 % by default).

    Parameters
    ----------
    k : int
        Successes.
    n : int
        Trials; (nan, nan) for none.
    z : float
        The normal quantile of the confidence (Z95 for 95 %).

    Returns
    -------
    tuple of float
        (low, high), within 0..1.
    """
    if n == 0:
        return math.nan, math.nan
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def _metrics(row: dict) -> dict | None:
    if row.get("error") is not None:
        return None
    m = unflatten_metrics(row)
    m["p_true"] = [p * (1 + (row.get(f"plant.p{j + 1}_error_pct") or 0.0) / 100) for j, p in enumerate(P_TRUE)]
    return m


def judge_table(rows: list[dict], split: str | None = "delay") -> dict:
    """{reading: {claim: {holds, n, failed, fraction, ci}}} (and per value of ``split``).

    Parameters
    ----------
    rows : list of dict
        The sweep's runs (rows of runs.parquet): controller, disturbance, adapt, sample,
        error and the flattened metrics.
    split : str or None
        A column of the rows to count apart per value of, too (under ``"by_" + split``); None
        for no split.

    Raises
    ------
    UsageError
        No rows.
    """
    samples: dict[int, dict] = {}
    for r in rows:
        ctrl, dist = r["controller"], r["disturbance"]
        rd = r.get("adapt") or "literal"
        samples.setdefault(r["sample"], {})[(ctrl, dist, "-" if ctrl == "smac" else rd)] = r
    if not samples:
        raise UsageError("the robustness table has no runs")
    res: dict = {}
    for rd in READINGS:
        res[rd] = _count(samples, rd, None, None)
        if split:
            values = sorted({r.get(split) for s in samples.values() for r in s.values()}, key=str)
            res[rd]["by_" + split] = {str(v): _count(samples, rd, split, v) for v in values}
    return res


def failures(rows: list[dict]) -> list[dict]:
    """Per run of a sample (controller, disturbance, reading): runs, failed, with and without
    delay, and the most common error."""
    out: dict = {}
    for r in rows:
        key = (r["controller"], r["disturbance"], "-" if r["controller"] == "smac" else (r.get("adapt") or "literal"))
        e = out.setdefault(key, {"runs": 0, "failed": 0, "failed_delay": 0, "runs_delay": 0, "errors": {}})
        e["runs"] += 1
        e["runs_delay"] += bool(r.get("delay"))
        if r.get("error"):
            e["failed"] += 1
            e["failed_delay"] += bool(r.get("delay"))
            kind = r["error"].split(": ", 1)[-1]
            kind = kind.split(": ", 1)[-1] if kind.startswith("step ") else kind
            e["errors"][kind] = e["errors"].get(kind, 0) + 1
    return [{"controller": c, "disturbance": d, "adapt": a, **v} for (c, d, a), v in sorted(out.items())]


def _count(samples: dict, rd: str, split: str | None, value: object) -> dict:
    counts: dict[str, dict[str, Any]] = {c: {"holds": 0, "n": 0, "failed": 0, "incomplete": 0} for c in CLAIMS}
    for runs in samples.values():
        pick = {}
        for role, (ctrl, dist) in ROLES.items():
            pick[role] = runs.get((ctrl, dist, "-" if ctrl == "smac" else rd))
        if split is not None and any(r is not None and r.get(split) != value for r in pick.values()):
            continue
        m = {role: (_metrics(r) if r is not None else None) for role, r in pick.items()}
        # a run a claim does not need may be missing or failed: stand in H's metrics for it
        ok_m: dict[str, Any] = {role: (v if v is not None else m["H"]) for role, v in m.items()}
        verdict = judge_metrics(ok_m["H"], ok_m["P"], ok_m["S"], ok_m["H2"], ok_m["H3"]) if m["H"] else None
        for c in CLAIMS:
            if any(pick[x] is None for x in NEEDS[c]):
                counts[c]["incomplete"] += 1
            elif any(m[x] is None for x in NEEDS[c]):
                counts[c]["failed"] += 1
            else:
                assert verdict is not None  # every claim needs H's run
                counts[c]["n"] += 1
                counts[c]["holds"] += bool(verdict[c][0])
    for c, v in counts.items():
        v["fraction"] = v["holds"] / v["n"] if v["n"] else math.nan
        v["ci95"] = list(wilson(v["holds"], v["n"]))
    return counts


def _cell(v: dict) -> str:
    if not v["n"]:
        return "no runs"
    lo, hi = v["ci95"]
    s = f"{v['fraction']:.2f} [{lo:.2f}, {hi:.2f}]"
    if v["failed"]:
        s += f" ({v['failed']} failed)"
    return s


def markdown(res: dict, spec_doc: str, n_samples: int, table_path: str, cmd: str, fails: list | None = None) -> str:
    """robustness.md: the claims, the fraction of samples in which each holds per reading (and
    by delay), and the runs that failed.

    Parameters
    ----------
    res : dict
        The counts of `judge_table`.
    spec_doc : str
        The paragraph that describes the sweep (`spec_description`).
    n_samples : int
        The number of random samples of the sweep.
    table_path : str
        Where the runs' table is, as the text names it.
    cmd : str
        The command that generated the file, as the text names it.
    fails : list of dict or None
        The failed runs of `failures`; None or empty for no such table.

    Returns
    -------
    str
        The Markdown text, ending in a newline.
    """
    L = ["# Robustness of claims C1-C6 beyond the paper", "",
         f"Generated by `{cmd}`; do not edit by hand. The runs are in `{table_path}`.", "",
         spec_doc, "",
         "Each sample draws one perturbed world and runs, for each reading of eq. (9), the five runs that "
         "decide the claims (HAAC, PD-AC, SM-AC under (26); HAAC under (27) and (28)) in it. A claim is "
         "judged per sample with the thresholds of the reproduction (`docs/results.md`):", ""]
    for c, text in CLAIMS.items():
        L.append(f"- **{c}** {text}. Decided by: {THRESHOLDS[c]}.")
    L += ["", f"Fraction of the {n_samples} samples in which the claim holds, 95 % Wilson interval in "
          "brackets (samples where a run the claim needs failed are counted apart).", "",
          "| claim | " + " | ".join(f"{rd} reading" for rd in res) + " |", "|---|" + "---|" * len(res)]
    for c in CLAIMS:
        L.append(f"| {c} | " + " | ".join(_cell(res[rd][c]) for rd in res) + " |")
    first = next(iter(res.values()))
    splits = [k for k in first if k.startswith("by_")]
    for sk in splits:
        name = sk[3:]
        values = list(first[sk])
        L += ["", f"By {name}:", "",
              "| claim | " + " | ".join(f"{rd}, {name} = {v}" for rd in res for v in values) + " |",
              "|---|" + "---|" * (len(res) * len(values))]
        for c in CLAIMS:
            L.append(f"| {c} | " + " | ".join(_cell(res[rd][sk][v][c]) for rd in res for v in values) + " |")
    if fails:
        names = {"haac": "HAAC", "pdac": "PD-AC", "smac": "SM-AC"}
        L += ["", "Runs that failed (the drive faulted, so the run has no metrics):", "",
              "| run | reading | failed | of which with delay | most common error |", "|---|---|---|---|---|"]
        for f in fails:
            common = max(f["errors"], key=f["errors"].get) if f["errors"] else "-"
            L.append(f"| {names.get(f['controller'], f['controller'])} under ({25 + f['disturbance']}) | "
                     f"{f['adapt']} | {f['failed']} of {f['runs']} | {f['failed_delay']} of {f['runs_delay']} | "
                     f"{common} |")
        L += ["", "Fault 3 is the drive's sensor plausibility check (docs/design.md): the measured motion "
              "jumped further than the last velocity explains, which is how a loop that has gone unstable at "
              "the sample rate shows on the drive."]
    return "\n".join(L) + "\n"


def spec_description(spec: Spec) -> str:
    """One paragraph saying what the spec draws per sample and what it fixes."""
    draws = "; ".join(f"`{k}` {d.kind} {json.dumps(list(d.args))}" for k, d in sorted(spec.random.items()))
    fixed = ", ".join(f"{k} = {json.dumps(v)}" for k, v in spec.base.items())
    path = Path(spec.path).resolve()
    try:
        path = path.relative_to(SPEC.parents[1])
    except ValueError:
        pass
    return (f"Spec `{path}`: {spec.random_runs} samples from seed {spec.random_seed}; per sample: {draws}; "
            f"the sensor noise's own seed. Fixed: {fixed}.")


def write(out: OutputDir, res: dict, md: str) -> None:
    """robustness.md and robustness.json into the OutputDir out.

    Parameters
    ----------
    out : OutputDir
        Where the files go.
    res : dict
        What robustness.json holds (the claims' counts, the failures, ...).
    md : str
        The text of robustness.md (`markdown`).
    """
    with open(out.file("robustness.md"), "w") as f:
        f.write(md)
    with open(out.file("robustness.json"), "w") as f:
        json.dump(res, f, indent=2, sort_keys=True)
        f.write("\n")
