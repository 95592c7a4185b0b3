"""Reproduction of the paper's section III: cases 1-4, claims C1-C6.

Every case runs with both numeric backends and under both readings of eq. (9)
(the adaptation gain Gamma^-1 = 0.2 as printed, or Gamma = 5). SM-AC does not
adapt, so it runs once per backend. The claims are decided by numbers from
metrics.json, with the thresholds written next to each claim.
"""

import json
import math
from collections.abc import Callable
from typing import Any

from haac.outdir import OutputDir

from haac.sim import metrics as metricsmod
from haac.run import runner
from haac.sim import output, plots
from haac.link import SilLink
from haac.run.scenario import Scenario

READINGS = ("literal", "gamma")
NUMERICS = ("float", "fixed")

CLAIMS = {
    "C1": "HAAC has smaller tracking errors than PD-AC and SM-AC",
    "C2": "HAAC errors converge faster than PD-AC and SM-AC",
    "C3": "the peak torque of PD-AC is about twice that of HAAC",
    "C4": "SM-AC chatters severely; HAAC's super-twisting term removes most of it",
    "C5": "HAAC estimates p1 better than PD-AC",
    "C6": "HAAC stays robust under disturbances (26)-(28): errors end in a small neighbourhood of zero",
}
THRESHOLDS = {
    "C1": "RMS error over the second half, both joints: HAAC below PD-AC and below SM-AC",
    "C2": "settle time (last |e| > 0.01 rad): HAAC below PD-AC and below SM-AC",
    "C3": "max |tau| PD-AC / HAAC within 1.5..2.5",
    "C4": "torque chatter (mean |second difference|) SM-AC >= 10x HAAC, and HAAC <= 2x PD-AC",
    "C5": "mean |p1-hat - p1| over the second half: HAAC below PD-AC",
    "C6": "max |e| over the last 2 s below 0.01 rad for (26), (27), (28)",
}


def scenarios(duration_s: float = 10.0, rate_hz: float = 800.0) -> list[tuple[int, str, Scenario]]:
    """(case, key, Scenario) of every run.

    Parameters
    ----------
    duration_s : float
        Length of each run, s.
    rate_hz : float
        The control rate, Hz.

    Returns
    -------
    list of (int, str, Scenario)
        The paper's case (1-4), the run's key (``"haac-d1-float-literal"``, ...) and its
        scenario, for both numerics and both readings of eq. (9).
    """
    out = []
    for num in NUMERICS:
        for rd in READINGS:
            for case, ctrl in ((1, "pdac"), (3, "haac")):
                out.append((case, f"{ctrl}-d1-{num}-{rd}",
                            Scenario(controller=ctrl, disturbance=1, numeric=num, adapt=rd,
                                     duration_s=duration_s, rate_hz=rate_hz)))
            for d in (2, 3):
                out.append((4, f"haac-d{d}-{num}-{rd}",
                            Scenario(controller="haac", disturbance=d, numeric=num, adapt=rd,
                                     duration_s=duration_s, rate_hz=rate_hz)))
        out.append((2, f"smac-d1-{num}",
                    Scenario(controller="smac", disturbance=1, numeric=num, duration_s=duration_s,
                             rate_hz=rate_hz)))
    return out


def judge(runs: dict[str, dict[str, Any]], num: str, rd: str) -> dict[str, tuple[bool, str]]:
    """Claims C1-C6 for one backend and one reading: {claim: (ok, evidence)}.

    Parameters
    ----------
    runs : dict
        The runs by key, as `run_all` returns them (each with its ``"metrics"``).
    num : str
        The numeric backend, one of NUMERICS.
    rd : str
        The reading of eq. (9), one of READINGS.
    """
    m = {k: v["metrics"] for k, v in runs.items()}
    hk = f"haac-d1-{num}-{rd}"
    return judge_metrics(m[hk], m[f"pdac-d1-{num}-{rd}"], m[f"smac-d1-{num}"], m[f"haac-d2-{num}-{rd}"],
                         m[f"haac-d3-{num}-{rd}"])


def judge_metrics(H: dict[str, Any], P: dict[str, Any], S: dict[str, Any], H2: dict[str, Any],
                  H3: dict[str, Any]) -> dict[str, tuple[bool, str]]:
    """Claims C1-C6 from the metrics (haac.sim.metrics) of HAAC, PD-AC and SM-AC under (26)
    and of HAAC under (27) and (28): {claim: (ok, evidence)}.

    Parameters
    ----------
    H, P, S : dict
        The metrics of HAAC, PD-AC and SM-AC under disturbance (26).
    H2, H3 : dict
        The metrics of HAAC under disturbances (27) and (28).
    """
    res = {}
    rh, rp, rs = H["rms_error_rad"], P["rms_error_rad"], S["rms_error_rad"]
    ok = all(rh[j] < rp[j] and rh[j] < rs[j] for j in range(2))
    res["C1"] = (ok, f"RMS e (rad) HAAC {rh[0]:.2e}/{rh[1]:.2e}, PD-AC {rp[0]:.2e}/{rp[1]:.2e}, "
                     f"SM-AC {rs[0]:.2e}/{rs[1]:.2e}")
    th, tp, ts = H["settle_time_s"], P["settle_time_s"], S["settle_time_s"]
    res["C2"] = (th < tp and th < ts, f"settle (s) HAAC {th:.2f}, PD-AC {tp:.2f}, SM-AC {ts:.2f}")
    ph, pp = max(H["peak_torque_nm"]), max(P["peak_torque_nm"])
    ratio = pp / ph if ph > 0 else math.inf
    res["C3"] = (1.5 <= ratio <= 2.5, f"peak |tau| PD-AC {pp:.0f} N m / HAAC {ph:.0f} N m = {ratio:.2f}")
    ch, cp, cs = (sum(x["torque_chatter_nm"]) for x in (H, P, S))
    res["C4"] = (cs >= 10 * ch and ch <= 2 * cp,
                 f"chatter (N m) SM-AC {cs:.3g}, HAAC {ch:.3g}, PD-AC {cp:.3g} (SM-AC/HAAC "
                 f"{cs / ch if ch > 0 else math.inf:.0f}x); "
                 f"TV/s SM-AC {sum(S['torque_tv_per_s']):.0f}, HAAC {sum(H['torque_tv_per_s']):.0f}")
    eh, ep = H["p_hat_abs_error_second_half"][0], P["p_hat_abs_error_second_half"][0]
    res["C5"] = (eh < ep, f"mean |p1-hat - p1| HAAC {eh:.3f}, PD-AC {ep:.3f} (final HAAC "
                          f"{H['p_hat_final'][0]:.3f}, PD-AC {P['p_hat_final'][0]:.3f}, true {H['p_true'][0]:g})")
    tails = [max(x["max_abs_error_last_2s_rad"]) for x in (H, H2, H3)]
    res["C6"] = (all(x < 0.01 for x in tails),
                 "max |e| last 2 s (rad): " + ", ".join(f"({25 + d}) {x:.2e}" for d, x in zip((1, 2, 3), tails)))
    return res


def run_all(duration_s: float = 10.0, rate_hz: float = 800.0, progress: bool = True,
            log: Callable[[str], object] = print) -> dict[str, dict[str, Any]]:
    """Every run of the paper's section III (each case and controller), in order.

    Parameters
    ----------
    duration_s, rate_hz : float
        Length of each run and control rate.
    progress : bool
        Show a progress bar per run.
    log : callable
        Where the one line per run goes.

    Returns
    -------
    dict
        The runs by case and controller.
    """
    runs: dict[str, dict[str, Any]] = {}
    todo = scenarios(duration_s, rate_hz)
    for i, (case, key, sc) in enumerate(todo):
        log(f"[{i + 1}/{len(todo)}] case {case}: {key}")
        data, info = runner.run(sc, SilLink(sc), progress=progress)
        m = metricsmod.compute(data, info, sc)
        m["case"] = case
        m["link"] = "sil"
        runs[key] = {"case": case, "scenario": sc, "data": data, "metrics": m}
    return runs


def _fmt_pair(v: Any, f: str = "{:.2e}") -> str:
    return " / ".join(f.format(x) for x in v)


def report(runs: dict[str, dict[str, Any]], out: OutputDir,
           images: bool = True) -> tuple[str, dict[str, Any]]:
    """Write report.md, summary.json, per-run outputs and the figures into out.

    Parameters
    ----------
    runs : dict
        Every run, as `run_all` returns them.
    out : OutputDir
        Where the files go.
    images : bool
        Also draw the figures in the style of Figs. 4-9.

    Returns
    -------
    tuple of (str, dict)
        The text of report.md and the summary of summary.json.
    """
    verdicts = {f"{num}-{rd}": judge(runs, num, rd) for num in NUMERICS for rd in READINGS}
    for key, r in runs.items():
        output.write_csv(out.file(f"runs/{key}/run.csv"), r["data"])
        output.write_json(out.file(f"runs/{key}/metrics.json"), r["metrics"])
    figs: list[str] = []
    if images:
        for num in NUMERICS:
            for rd in READINGS:
                tag = f"{num}-{rd}"
                sel = {c.upper().replace("PDAC", "PD-AC").replace("SMAC", "SM-AC"):
                       runs[f"{c}-d1-{num}-{rd}" if c != "smac" else f"smac-d1-{num}"]["data"]
                       for c in ("pdac", "smac", "haac")}
                plots.errors(sel, out.file(f"fig4-errors-{tag}.png"), f"Fig. 4 style: position errors ({tag})")
                plots.params({k: v for k, v in sel.items() if k != "SM-AC"}, out.file(f"fig5-params-{tag}.png"),
                             f"Fig. 5 style: parameter estimates ({tag})")
                for fig, c in ((6, "pdac"), (8, "haac")):
                    plots.torques(runs[f"{c}-d1-{num}-{rd}"]["data"], out.file(f"fig{fig}-torque-{c}-{tag}.png"),
                                  f"Fig. {fig} style: control torques, {c.upper()} ({tag})")
                dist = {f"({25 + d})": runs[f"haac-d{d}-{num}-{rd}" if d != 1 else f"haac-d1-{num}-{rd}"]["data"]
                        for d in (1, 2, 3)}
                plots.errors(dist, out.file(f"fig9-disturbances-{tag}.png"),
                             f"Fig. 9 style: HAAC position errors under disturbances ({tag})")
                figs += [f"fig4-errors-{tag}.png", f"fig5-params-{tag}.png", f"fig6-torque-pdac-{tag}.png",
                         f"fig8-torque-haac-{tag}.png", f"fig9-disturbances-{tag}.png"]
            plots.torques(runs[f"smac-d1-{num}"]["data"], out.file(f"fig7-torque-smac-{num}.png"),
                          f"Fig. 7 style: control torques, SM-AC ({num})")
            figs.append(f"fig7-torque-smac-{num}.png")
    score = {rd: sum(ok for num in NUMERICS for ok, _ in verdicts[f"{num}-{rd}"].values()) for rd in READINGS}
    md = _markdown(runs, verdicts, score, figs if images else [])
    with open(out.file("report.md"), "w") as f:
        f.write(md)
    summary = {
        "claims": {k: {c: {"reproduced": ok, "evidence": ev} for c, (ok, ev) in v.items()} for k, v in verdicts.items()},
        "claims_reproduced_per_reading": score,
        "runs": {k: r["metrics"] for k, r in runs.items()},
    }
    output.write_json(out.file("summary.json"), summary)
    return md, summary


def _markdown(runs: dict[str, dict[str, Any]], verdicts: dict[str, dict[str, tuple[bool, str]]],
              score: dict[str, int], figs: list[str]) -> str:
    L = ["# Reproduction of section III (cases 1-4)", "",
         "Generated by `haac paper` (`make demo` runs it); do not edit by hand. Plant: the 2-link arm of "
         "eq. (1) with the true parameters, RK4 with 4 substeps per period, zero-order hold. Controller: the "
         "firmware's C code in the loop, exchanging the same CAN frames as a HIL run, 800 Hz, paper preset "
         "(no protections), P-hat(0) = 0. Disturbance (25) = (26) unless stated.", "",
         "Readings of eq. (9): **literal** = P-hat' = -Gamma^-1 Phi^T s with Gamma = diag(5,5,5) "
         "(gain 0.2); **gamma** = gain Gamma = 5. Backends: **float** (f32) and **fixed** (Q16.16).", "",
         "## Runs", "",
         "| run | case | RMS e 2nd half (rad) | settle (s) | peak tau (N m) | TV/s (N m/s) | chatter (N m) | P-hat final |",
         "|---|---|---|---|---|---|---|---|"]
    for key, r in runs.items():
        m = r["metrics"]
        L.append(f"| {key} | {r['case']} | {_fmt_pair(m['rms_error_rad'])} | {m['settle_time_s']:.2f} | "
                 f"{_fmt_pair(m['peak_torque_nm'], '{:.0f}')} | {_fmt_pair(m['torque_tv_per_s'], '{:.0f}')} | "
                 f"{_fmt_pair(m['torque_chatter_nm'], '{:.3f}')} | {_fmt_pair(m['p_hat_final'], '{:.3f}')} |")
    L += ["", "(true P = 11.605 / 3.957 / 5.144 kg m^2)", "", "## Claims", ""]
    for c, text in CLAIMS.items():
        L.append(f"- **{c}** {text}. Decided by: {THRESHOLDS[c]}.")
    L += ["", "| claim | " + " | ".join(verdicts) + " |", "|---|" + "---|" * len(verdicts)]
    for c in CLAIMS:
        L.append(f"| {c} | " + " | ".join(("reproduced" if verdicts[k][c][0] else "**not reproduced**")
                                          for k in verdicts) + " |")
    L += ["", "Evidence:", ""]
    for k, v in verdicts.items():
        L.append(f"*{k}*")
        L.append("")
        for c, (ok, ev) in v.items():
            L.append(f"- {c} {'reproduced' if ok else 'NOT reproduced'}: {ev}")
        L.append("")
    best = max(score, key=score.__getitem__)
    L += ["## Which reading of eq. (9) fits the paper better", "",
          f"Claims reproduced (of {len(CLAIMS)} per backend, two backends): " +
          ", ".join(f"{rd} {n}" for rd, n in score.items()) + ". "
          f"The **{best}** reading reproduces more of the paper's statements"
          + (" (a tie: neither fits better by this count)." if len(set(score.values())) == 1 else "."), ""]
    if figs:
        L += ["## Figures", ""] + [f"![{f}]({f})" for f in figs] + [""]
    return "\n".join(L)


def dumps(summary: dict[str, Any]) -> str:
    """The summary as sorted, indented JSON text.

    Parameters
    ----------
    summary : dict
        The paper's summary.
    """
    return json.dumps(summary, indent=2, sort_keys=True)
