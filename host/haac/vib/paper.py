"""The paper's Table 2 and claim C7, next to computed numbers.

Table 2 (section IV) gives, per controller, the "average" and "variance" of
the torsional vibration acceleration (g) and displacement (mm). The reading
used here, the one that fits the numbers: the RMS ("effective value") per
motor speed, then the mean and the variance of those per-speed RMS values
across the speeds of the controller's range. The variances are then in g^2
and mm^2 (std of 0.0045 g around a mean of 0.0149 g, plausible for a curve
like Fig. 11; a pooled-signal reading is inconsistent, its RMS would have to
exceed its mean |a|). The paper does not say whether the variance divides by
n or n - 1; the default here is n - 1 (MATLAB's ``var``), ``--ddof 0`` the other.

Claim C7: HAAC gives a smaller variance of acceleration and of displacement
than PD-AC. Decided three ways (docs/vibration.md):

* over the paper's speed ranges (each label over all its speeds; the paper's
  PD-AC range starts at 300 rpm, HAAC's at 600 rpm): reproduced when both
  variances of the HAAC label are smaller than those of the PD-AC label;
* the same over the speeds both labels have (600-1600 rpm for the paper's
  ranges), so the ranges do not decide it;
* per speed, over the common speeds: the sign of the difference of the RMS
  values (HAAC - PD-AC) at each speed, and how many speeds favour each
  controller; reproduced when HAAC's RMS is smaller at more than half of
  the common speeds, for acceleration and for displacement.

Which label is which: ``--paper-pdac LABEL`` / ``--paper-haac LABEL`` if given;
else the controller a candump log's SegmentInfo names (PDAC / HAAC); else a
label containing "pdac", "pd-ac" or "pd_ac" (any case) is PD-AC and one
containing "haac" is HAAC. Two candidates for one role is an error.
"""

import math
from collections.abc import Mapping, Sequence
from typing import Any

from haac.errors import UsageError

PAPER_TABLE2 = {
    "pdac": {"controller": "PD-AC", "speed_min_rpm": 300.0, "speed_max_rpm": 1600.0,
             "mean_accel_g": 0.0149, "mean_disp_mm": 0.0413, "var_accel_g2": 2.0019e-5, "var_disp_mm2": 2.2591e-4},
    "haac": {"controller": "HAAC", "speed_min_rpm": 600.0, "speed_max_rpm": 1600.0,
             "mean_accel_g": 0.0162, "mean_disp_mm": 0.0471, "var_accel_g2": 1.7118e-5, "var_disp_mm2": 1.1835e-4},
}
QUANTITIES = ("mean_accel_g", "var_accel_g2", "mean_disp_mm", "var_disp_mm2")
ROLE_NAMES = {"pdac": "PD-AC", "haac": "HAAC"}
_CONTROLLER_ROLE = {"PDAC": "pdac", "HAAC": "haac"}


def role_of_label(label: str) -> str | None:
    """The controller a recording's label names ("haac", "pdac", ...), or None.

    Parameters
    ----------
    label : str
        The label.
    """
    low = label.lower()
    if any(k in low for k in ("pdac", "pd-ac", "pd_ac")):
        return "pdac"
    if "haac" in low:
        return "haac"
    return None


def assign_roles(labels: Sequence[str], controllers: Mapping[str, str | None], pdac: str | None = None,
                 haac: str | None = None) -> dict[str, str | None]:
    """{'pdac': label | None, 'haac': label | None}.

    Parameters
    ----------
    labels : sequence of str
        The label names, in order.
    controllers : mapping of str to str or None
        Label -> the controller its recording names (SegmentInfo: "PDAC", "HAAC"), or None.
    pdac, haac : str, optional
        Explicit choices (--paper-pdac, --paper-haac); the other role is then picked among
        the other labels.

    Raises
    ------
    UsageError
        An explicit choice names no label, both name the same one, or several labels look
        like one role.
    """
    roles = {"pdac": pdac, "haac": haac}
    for role, lab in roles.items():
        if lab is not None and lab not in labels:
            raise UsageError(f"--paper-{role} {lab!r}: no such label (labels: {', '.join(labels)})")
    if pdac is not None and pdac == haac:
        raise UsageError("--paper-pdac and --paper-haac name the same label")
    for role in ("pdac", "haac"):
        if roles[role] is not None:
            continue
        taken = set(v for v in roles.values() if v is not None)
        by_ctrl = [lab for lab in labels if _CONTROLLER_ROLE.get(controllers.get(lab) or "") == role and lab not in taken]
        cands = by_ctrl or [lab for lab in labels if role_of_label(lab) == role and lab not in taken]
        if len(cands) > 1:
            raise UsageError(f"several labels look like {ROLE_NAMES[role]} ({', '.join(cands)}): "
                             f"choose one with --paper-{role} LABEL")
        roles[role] = cands[0] if cands else None
    return roles


def _lt(a: float | None, b: float | None) -> bool | None:
    if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)):
        return None
    return a < b


def c7_verdict(pd: dict[str, Any] | None, ha: dict[str, Any] | None) -> dict[str, Any]:
    """Verdict of C7 from two summaries (dicts with var_accel_g2, var_disp_mm2).

    Parameters
    ----------
    pd : dict or None
        PD-AC's summary (None: no PD-AC label, undecided).
    ha : dict or None
        HAAC's summary (None: no HAAC label, undecided).

    Returns
    -------
    dict
        ``status`` ("reproduced", "not reproduced", "undecided"), the two variances of each
        controller and whether HAAC's is smaller, or a ``reason``.
    """
    if pd is None or ha is None:
        return {"status": "undecided", "reason": "needs both a PD-AC and a HAAC label"}
    acc = _lt(ha.get("var_accel_g2"), pd.get("var_accel_g2"))
    disp = _lt(ha.get("var_disp_mm2"), pd.get("var_disp_mm2"))
    out: dict[str, Any] = {
        "var_accel_g2": {"haac": ha.get("var_accel_g2"), "pdac": pd.get("var_accel_g2"), "haac_smaller": acc},
        "var_disp_mm2": {"haac": ha.get("var_disp_mm2"), "pdac": pd.get("var_disp_mm2"), "haac_smaller": disp},
    }
    if acc is None or disp is None:
        out["status"] = "undecided"
        out["reason"] = "a variance is undefined (fewer than two speeds?)"
    else:
        out["status"] = "reproduced" if (acc and disp) else "not reproduced"
    return out


def c7_per_speed(rows_pdac: Sequence[dict[str, Any]], rows_haac: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Verdict of C7 speed by speed over the speeds both row lists have.

    Per speed: the differences HAAC - PD-AC and which controller has the smaller RMS;
    overall: the counts, reproduced when HAAC is smaller at more than half of the common
    speeds in both quantities.

    Parameters
    ----------
    rows_pdac, rows_haac : sequence of dict
        The per-speed rows of the PD-AC and the HAAC label (dicts with speed_rpm,
        rms_accel_g, rms_disp_mm).
    """
    rp = {r["speed_rpm"]: r for r in rows_pdac or []}
    rh = {r["speed_rpm"]: r for r in rows_haac or []}
    speeds = sorted(set(rp) & set(rh))
    if not speeds:
        return {"status": "undecided", "reason": "no speed common to both labels", "speeds_rpm": [], "rows": []}
    rows = []
    count = {q: {"haac": 0, "pdac": 0, "tie": 0} for q in ("accel", "disp")}
    for sp in speeds:
        row = {"speed_rpm": sp}
        for q, key in (("accel", "rms_accel_g"), ("disp", "rms_disp_mm")):
            d = rh[sp][key] - rp[sp][key]
            better = "haac" if d < 0 else "pdac" if d > 0 else "tie"
            count[q][better] += 1
            row[f"{q}_haac_minus_pdac"] = d
            row[f"{q}_relative"] = d / rp[sp][key] if rp[sp][key] else None
            row[f"{q}_smaller"] = better
        rows.append(row)
    n = len(speeds)
    acc = count["accel"]["haac"] * 2 > n
    disp = count["disp"]["haac"] * 2 > n
    largest = {q: max((abs(r[f"{q}_relative"]) for r in rows if r[f"{q}_relative"] is not None), default=None)
               for q in ("accel", "disp")}
    return {"status": "reproduced" if acc and disp else "not reproduced", "speeds_rpm": speeds,
            "n_speeds": n, "accel": count["accel"], "disp": count["disp"],
            "haac_smaller_at_most_speeds": {"accel": acc, "disp": disp},
            "largest_relative_difference": largest, "rows": rows}


def c7_three_ways(c7: dict[str, Any]) -> dict[str, str | None]:
    """{'paper_ranges', 'common_speeds', 'per_speed'} -> status (None when absent)."""
    return {"paper_ranges": (c7.get("computed") or {}).get("status"),
            "common_speeds": (c7.get("computed_common_speeds") or {}).get("status"),
            "per_speed": (c7.get("computed_per_speed") or {}).get("status")}


def compare(summaries: Mapping[Any, dict[str, Any]], roles: dict[str, str | None],
            common: tuple[dict[str, Any], dict[str, Any], list[float]] | None = None,
            per_speed: tuple[Sequence[dict[str, Any]], Sequence[dict[str, Any]]] | None = None) -> dict[str, Any]:
    """The comparison block of table.json.

    Parameters
    ----------
    summaries : mapping of str to dict
        Label -> summary dict (speed range, means and variances of the per-speed RMS).
    roles : dict
        {'pdac': label | None, 'haac': label | None}, as `assign_roles` gives them.
    common : tuple, optional
        (summary_pdac, summary_haac, speeds) restricted to the speeds (rpm) both labels have.
    per_speed : tuple, optional
        (rows_pdac, rows_haac), the per-speed rows of the two labels (`c7_per_speed`).
    """
    rows = []
    for role in ("pdac", "haac"):
        lab = roles.get(role)
        paper = PAPER_TABLE2[role]
        comp = summaries.get(lab) if lab is not None else None
        row = {"role": role, "controller": paper["controller"], "label": lab,
               "paper": dict(paper), "computed": None, "ratio_computed_to_paper": None}
        if comp is not None:
            row["computed"] = {k: comp.get(k) for k in ("speed_min_rpm", "speed_max_rpm", "n_speeds", *QUANTITIES)}
            row["ratio_computed_to_paper"] = {
                k: (comp[k] / paper[k] if comp.get(k) is not None and math.isfinite(comp[k]) else None)
                for k in QUANTITIES}
            row["speed_range_matches_paper"] = (comp.get("speed_min_rpm") == paper["speed_min_rpm"]
                                                and comp.get("speed_max_rpm") == paper["speed_max_rpm"])
        rows.append(row)
    pd = summaries.get(roles.get("pdac")) if roles.get("pdac") else None
    ha = summaries.get(roles.get("haac")) if roles.get("haac") else None
    out: dict[str, Any] = {
        "reading": "RMS per speed, then mean and variance of the per-speed RMS values across speeds; "
                   "variances in g^2 and mm^2",
        "roles": roles,
        "rows": rows,
        "c7": {"claim": "HAAC gives a smaller variance of acceleration and displacement than PD-AC",
               "paper": c7_verdict(PAPER_TABLE2["pdac"], PAPER_TABLE2["haac"]),
               "computed": c7_verdict(pd, ha)},
        "means_statement": {
            "text": "the paper also states that PD-AC's average acceleration and displacement are smaller than HAAC's",
            "computed_pdac_smaller_accel": _lt(pd.get("mean_accel_g"), ha.get("mean_accel_g")) if pd and ha else None,
            "computed_pdac_smaller_disp": _lt(pd.get("mean_disp_mm"), ha.get("mean_disp_mm")) if pd and ha else None,
        },
    }
    if common is not None:
        cpd, cha, speeds = common
        out["c7"]["computed_common_speeds"] = dict(c7_verdict(cpd, cha), speeds_rpm=speeds)
    if per_speed is not None:
        out["c7"]["computed_per_speed"] = c7_per_speed(*per_speed)
    out["c7"]["verdicts"] = c7_three_ways(out["c7"])
    return out


def _g(x: float | None, digits: int = 5) -> str:
    return "n/a" if x is None else f"{x:.{digits}g}"


def _pct(x: float | None, sign: bool = False) -> str:
    return "n/a" if x is None else f"{x * 100:{'+' if sign else ''}.1f} %"


def render_c7_md(c7: dict[str, Any]) -> str:
    """The C7 lines of table.md: the paper's own numbers, then the three ways."""
    lines = [f"Claim C7 ({c7['claim']}):", ""]
    titles = (("paper", "paper's numbers"), ("computed", "computed, over each label's speeds (the paper's ranges)"),
              ("computed_common_speeds", "computed, common speeds only"))
    for key, title in titles:
        v = c7.get(key)
        if v is None:
            continue
        extra = ""
        if key == "computed_common_speeds":
            sp = v["speeds_rpm"]
            extra = f" ({_g(sp[0], 4)}-{_g(sp[-1], 4)} rpm, {len(sp)} speeds)" if sp else " (no common speeds)"
        line = f"- {title}{extra}: **{v['status'].upper()}**"
        if "var_accel_g2" in v:
            va, vd = v["var_accel_g2"], v["var_disp_mm2"]

            def word(b: bool | None) -> str:
                return "smaller" if b else "not smaller" if b is not None else "n/a"
            line += (f": var accel HAAC {_g(va['haac'])} vs PD-AC {_g(va['pdac'])} g^2 ({word(va['haac_smaller'])}),"
                     f" var disp HAAC {_g(vd['haac'])} vs PD-AC {_g(vd['pdac'])} mm^2 ({word(vd['haac_smaller'])})")
        if v.get("reason"):
            line += f" ({v['reason']})"
        lines.append(line)
    ps = c7.get("computed_per_speed")
    if ps is not None:
        line = f"- computed, per speed: **{ps['status'].upper()}**"
        if ps["speeds_rpm"]:
            a, d = ps["accel"], ps["disp"]
            big = ps["largest_relative_difference"]
            line += (f": of {ps['n_speeds']} common speeds, HAAC has the smaller RMS acceleration at {a['haac']} "
                     f"(PD-AC at {a['pdac']}{', ties ' + str(a['tie']) if a['tie'] else ''}) and the smaller RMS "
                     f"displacement at {d['haac']} (PD-AC at {d['pdac']}{', ties ' + str(d['tie']) if d['tie'] else ''});"
                     f" largest difference {_pct(big['accel'])} (acceleration), {_pct(big['disp'])} (displacement)")
        else:
            line += f" ({ps['reason']})"
        lines.append(line)
        if ps["rows"]:
            lines += ["", "| speed (rpm) | accel HAAC - PD-AC (g) | relative | smaller | disp HAAC - PD-AC (mm) | "
                      "relative | smaller |", "|---:|---:|---:|---|---:|---:|---|"]
            names = {"haac": "HAAC", "pdac": "PD-AC", "tie": "tie"}
            for r in ps["rows"]:
                lines.append(f"| {_g(r['speed_rpm'], 6)} | {r['accel_haac_minus_pdac']:+.3e} | {_pct(r['accel_relative'], True)} | "
                             f"{names[r['accel_smaller']]} | {r['disp_haac_minus_pdac']:+.3e} | "
                             f"{_pct(r['disp_relative'], True)} | {names[r['disp_smaller']]} |")
            lines.append("")
    return "\n".join(lines) + "\n"
