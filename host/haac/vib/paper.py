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
than PD-AC. Reproduced when both computed variances of the HAAC label are
smaller than those of the PD-AC label.

Which label is which: ``--paper-pdac LABEL`` / ``--paper-haac LABEL`` if given;
else the controller a candump log's SegmentInfo names (PDAC / HAAC); else a
label containing "pdac", "pd-ac" or "pd_ac" (any case) is PD-AC and one
containing "haac" is HAAC. Two candidates for one role is an error.
"""

import math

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


def role_of_label(label):
    low = label.lower()
    if any(k in low for k in ("pdac", "pd-ac", "pd_ac")):
        return "pdac"
    if "haac" in low:
        return "haac"
    return None


def assign_roles(labels, controllers, pdac=None, haac=None):
    """{'pdac': label | None, 'haac': label | None}.

    ``labels``: label names in order; ``controllers``: label -> controller
    named by the recording (or None); ``pdac``/``haac``: explicit choices.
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


def _lt(a, b):
    if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)):
        return None
    return a < b


def c7_verdict(pd, ha):
    """Verdict of C7 from two summaries (dicts with var_accel_g2, var_disp_mm2)."""
    if pd is None or ha is None:
        return {"status": "undecided", "reason": "needs both a PD-AC and a HAAC label"}
    acc = _lt(ha.get("var_accel_g2"), pd.get("var_accel_g2"))
    disp = _lt(ha.get("var_disp_mm2"), pd.get("var_disp_mm2"))
    out = {
        "var_accel_g2": {"haac": ha.get("var_accel_g2"), "pdac": pd.get("var_accel_g2"), "haac_smaller": acc},
        "var_disp_mm2": {"haac": ha.get("var_disp_mm2"), "pdac": pd.get("var_disp_mm2"), "haac_smaller": disp},
    }
    if acc is None or disp is None:
        out["status"] = "undecided"
        out["reason"] = "a variance is undefined (fewer than two speeds?)"
    else:
        out["status"] = "reproduced" if (acc and disp) else "not reproduced"
    return out


def compare(summaries, roles, common=None):
    """The comparison block of table.json.

    ``summaries``: label -> summary dict; ``common``: optional (summary_pdac,
    summary_haac, speeds) restricted to the speeds both labels have.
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
    out = {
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
    return out
