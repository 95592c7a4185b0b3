"""Per-speed rows, the Table 2 summary, and the report files.

Rows: per label (one or more files), per speed: the RMS over all the
segment samples at that speed that count (power-weighted: sqrt of the
summed squares over the summed sample count), acceleration in g and
displacement in mm. Summary: mean and variance of those per-speed RMS
values over the speeds (the Table 2 reading).

Files written (all through ``OutputDir``, so they appear together or not at all):
``table.md`` (human), ``table.csv`` (one summary row per label, Table 2),
``speeds.csv`` (one row per label and speed, Fig. 11 data), ``table.json``
(everything, including settings, band, excluded segments and the paper
comparison) and ``fig11.png``. No timestamps: the same input and options
give the same bytes.
"""

import csv
import io
import json
import math

import numpy as np

from haac.vib import paper
from haac.vib.chain import N, SS_ACC, SS_ACC_SPEC, SS_DISP, SS_DISP_SPEC

FORMAT = "haac-vib-report/1"
READING = ("Table 2 reading: RMS (effective value) of acceleration (g) and displacement (mm) per motor speed, "
           "then mean and variance of those per-speed RMS values across the speeds; variances in g^2 and mm^2")


def _f(x):
    """JSON-able float: None for NaN/inf."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def speed_rows(file_results, check_spectrum=False):
    groups = {}
    for fr in file_results:
        for seg in fr.segments:
            if seg.excluded is not None:
                continue
            g = groups.setdefault(seg.meta.speed_key, {"speed_rpm": seg.meta.speed_rpm, "sums": np.zeros(5),
                                                       "segments": 0, "dur": 0.0})
            g["sums"] = g["sums"] + seg.sums
            g["segments"] += 1
            g["dur"] += seg.sums[N] / fr.cfg.fs_hz
    rows = []
    for key in sorted(groups):
        g = groups[key]
        s = g["sums"]
        row = {
            "speed_rpm": round(g["speed_rpm"], 6),
            "rms_accel_g": float(np.sqrt(s[SS_ACC] / s[N])),
            "rms_disp_mm": float(np.sqrt(s[SS_DISP] / s[N])),
            "n_rms_samples": int(s[N]),
            "rms_duration_s": round(float(g["dur"]), 6),
            "segments": g["segments"],
        }
        if check_spectrum:
            row["rms_accel_g_spectrum"] = float(np.sqrt(s[SS_ACC_SPEC] / s[N]))
            row["rms_disp_mm_spectrum"] = float(np.sqrt(s[SS_DISP_SPEC] / s[N]))
        rows.append(row)
    return rows


def summarize(rows, ddof=1):
    n = len(rows)
    out = {"n_speeds": n, "speed_min_rpm": None, "speed_max_rpm": None, "mean_accel_g": None,
           "var_accel_g2": None, "mean_disp_mm": None, "var_disp_mm2": None, "variance_ddof": ddof}
    if n == 0:
        return out
    a = np.array([r["rms_accel_g"] for r in rows])
    d = np.array([r["rms_disp_mm"] for r in rows])
    out["speed_min_rpm"] = rows[0]["speed_rpm"]
    out["speed_max_rpm"] = rows[-1]["speed_rpm"]
    out["mean_accel_g"] = float(a.mean())
    out["mean_disp_mm"] = float(d.mean())
    if n > ddof:
        out["var_accel_g2"] = float(a.var(ddof=ddof))
        out["var_disp_mm2"] = float(d.var(ddof=ddof))
    return out


def build(labelled, template_cfg, *, ddof=1, speed_step_rpm=0.1, speed_range=None, compare_paper=False,
          paper_pdac=None, paper_haac=None):
    """The report document (what table.json holds).

    ``labelled``: dict label -> list of FileResult, in command-line order.
    """
    labels = {}
    controllers = {}
    for label, frs in labelled.items():
        rows = speed_rows(frs, template_cfg.check_spectrum)
        files = []
        excluded = []
        ctrls = []
        for fr in frs:
            info = dict(fr.reader_info)
            info["path"] = fr.path
            info["fs_hz"] = _f(fr.cfg.fs_hz) if fr.cfg is not None else _f(info.get("fs_hz"))
            if fr.cfg is not None:
                info["band_hz"] = [fr.cfg.highpass_hz, fr.cfg.fs_hz / 2]
                info["edge_s"] = fr.cfg.edge_n / fr.cfg.fs_hz
            files.append({k: info[k] for k in sorted(info)})
            if fr.controller:
                ctrls.append(fr.controller)
            for seg in fr.segments:
                if seg.excluded is not None:
                    excluded.append({"path": fr.path, "line": seg.meta.line, "speed_rpm": round(seg.meta.speed_rpm, 6),
                                     "n_samples": seg.n_samples, "reason": seg.excluded})
        ctrl = ctrls[0] if ctrls and all(c == ctrls[0] for c in ctrls) else None
        controllers[label] = ctrl
        labels[label] = {"files": files, "controller": ctrl, "rows": rows, "summary": summarize(rows, ddof),
                         "excluded": excluded}
    cfgd = template_cfg.as_dict()
    cfgd.pop("fs_hz")
    band = template_cfg.band()
    band.pop("upper_hz")
    band["upper"] = "fs/2 (Nyquist; no low-pass): see files[].band_hz"
    doc = {
        "format": FORMAT,
        "reading": READING,
        "settings": dict(cfgd, band=band, variance_ddof=ddof, speed_step_rpm=speed_step_rpm,
                         speed_range_rpm=list(speed_range) if speed_range else None,
                         units={"rms_accel_g": "g (9.80665 m/s^2)", "rms_disp_mm": "mm", "var_accel_g2": "g^2",
                                "var_disp_mm2": "mm^2", "speed_rpm": "motor rpm"}),
        "labels": labels,
    }
    warns = [w for frs in labelled.values() for fr in frs for w in getattr(fr, "warnings", [])]
    if warns:
        doc["warnings"] = warns
    if compare_paper:
        roles = paper.assign_roles(list(labels), controllers, paper_pdac, paper_haac)
        summaries = {lab: v["summary"] for lab, v in labels.items()}
        common = None
        per_speed = None
        if roles["pdac"] and roles["haac"]:
            rp = {r["speed_rpm"]: r for r in labels[roles["pdac"]]["rows"]}
            rh = {r["speed_rpm"]: r for r in labels[roles["haac"]]["rows"]}
            both = sorted(set(rp) & set(rh))
            common = (summarize([rp[s] for s in both], ddof), summarize([rh[s] for s in both], ddof), both)
            per_speed = (labels[roles["pdac"]]["rows"], labels[roles["haac"]]["rows"])
        doc["paper"] = paper.compare(summaries, roles, common, per_speed)
    return doc


# -- rendering ---------------------------------------------------------------

def _g(x, digits=4):
    if x is None:
        return "n/a"
    if x == 0:
        return "0"
    return f"{x:.{digits}g}"


def _pct(a, b):
    if a is None or b is None or b == 0:
        return "n/a"
    return f"{(a / b - 1) * 100:+.2f} %"


def render_md(doc):
    s = doc["settings"]
    b = s["band"]
    out = io.StringIO()
    w = out.write
    w("# Vibration report\n\n")
    w(f"{doc['reading']}.\n\n")
    w("Chain per segment: drop the first {settle:g} s (settling); per processing window linear detrend, "
      "Butterworth high-pass order {order} at {hp:g} Hz applied zero-phase (forward and backward), "
      "{integ} integration to velocity and displacement with the high-pass repeated before each integration "
      "and after the last; the first and last {edge:g} s of each segment are trimmed (filter edges) before RMS.\n\n"
      .format(settle=s["settle_s"], order=s["order"], hp=s["highpass_hz"], edge=s["edge_s"],
              integ="trapezoid" if s["integration"] == "trapezoid" else "frequency-domain (exact 1/(j 2 pi f))"))
    w(f"Band: {b['note']}. Variance: ddof = {s['variance_ddof']} "
      f"({'n - 1, sample variance' if s['variance_ddof'] == 1 else 'n, population variance'}).\n\n")
    labels = doc["labels"]
    names = list(labels)
    w("## Table 2 (computed)\n\n")
    w("| | " + " | ".join(names) + " |\n")
    w("|---|" + "---|" * len(names) + "\n")

    def srow(title, key, unit=""):
        vals = []
        for n in names:
            v = labels[n]["summary"][key]
            vals.append(_g(v) + unit if v is not None else "n/a")
        w(f"| {title} | " + " | ".join(vals) + " |\n")

    spd = []
    for n in names:
        sm = labels[n]["summary"]
        spd.append(f"{_g(sm['speed_min_rpm'])}-{_g(sm['speed_max_rpm'])} rpm ({sm['n_speeds']} speeds)"
                   if sm["n_speeds"] else "no speeds")
    w("| Speed of motor | " + " | ".join(spd) + " |\n")
    ctl = [labels[n]["controller"] or "-" for n in names]
    w("| Controller (recording) | " + " | ".join(ctl) + " |\n")
    srow("Average acceleration (g)", "mean_accel_g")
    srow("Average displacement (mm)", "mean_disp_mm")
    srow("Variance of acceleration (g^2)", "var_accel_g2")
    srow("Variance of displacement (mm^2)", "var_disp_mm2")
    w("\n")
    if doc.get("warnings"):
        w("## Warnings\n\n")
        for line in doc["warnings"]:
            w(f"- {line}\n")
        w("\n")
    if "paper" in doc:
        _render_paper(w, doc["paper"])
    w("## Per speed (Fig. 11 data)\n\n")
    spec = s["check_spectrum"]
    for n in names:
        lab = labels[n]
        w(f"### {n}\n\n")
        w("Files: " + ", ".join(f"`{f['path']}` ({f['format']}, {_g(f['fs_hz'], 6)} Hz)" for f in lab["files"]) + "\n\n")
        if not lab["rows"]:
            w("No segment counts (see excluded).\n\n")
        else:
            head = "| speed (rpm) | RMS accel (g) | RMS disp (mm) | RMS time (s) | segments |"
            sep = "|---:|---:|---:|---:|---:|"
            if spec:
                head += " spectrum accel (g) | dev | spectrum disp (mm) | dev |"
                sep += "---:|---:|---:|---:|"
            w(head + "\n" + sep + "\n")
            for r in lab["rows"]:
                line = (f"| {_g(r['speed_rpm'], 6)} | {_g(r['rms_accel_g'])} | {_g(r['rms_disp_mm'])} | "
                        f"{r['rms_duration_s']:.1f} | {r['segments']} |")
                if spec:
                    line += (f" {_g(r['rms_accel_g_spectrum'])} | {_pct(r['rms_accel_g'], r['rms_accel_g_spectrum'])} |"
                             f" {_g(r['rms_disp_mm_spectrum'])} | {_pct(r['rms_disp_mm'], r['rms_disp_mm_spectrum'])} |")
                w(line + "\n")
            w("\n")
        if lab["excluded"]:
            w("Excluded segments:\n\n")
            for e in lab["excluded"]:
                w(f"- `{e['path']}` line {e['line']}: {_g(e['speed_rpm'], 6)} rpm, {e['n_samples']} samples: "
                  f"{e['reason']}\n")
            w("\n")
    if spec:
        w("Spectrum columns: band-limited RMS from a Hann-windowed periodogram of the detrended, unfiltered "
          "signal over [high-pass cutoff, fs/2] (Parseval), displacement weighted by 1/(2 pi f)^4; "
          "dev = chain / spectrum - 1.\n")
    return out.getvalue()


def _render_paper(w, p):
    w("## Paper comparison (Table 2, claim C7)\n\n")
    w(f"Reading: {p['reading']}.\n\n")
    w("| | " + " | ".join(f"{r['controller']} paper | {r['controller']} computed ({r['label'] or 'no label'})"
                            for r in p["rows"]) + " |\n")
    w("|---|" + "---|---|" * len(p["rows"]) + "\n")
    titles = {"mean_accel_g": "Average acceleration (g)", "mean_disp_mm": "Average displacement (mm)",
              "var_accel_g2": "Variance of acceleration (g^2)", "var_disp_mm2": "Variance of displacement (mm^2)"}
    cells = []
    for r in p["rows"]:
        pp = r["paper"]
        c = r["computed"]
        cells.append((f"{_g(pp['speed_min_rpm'])}-{_g(pp['speed_max_rpm'])} rpm",
                      f"{_g(c['speed_min_rpm'])}-{_g(c['speed_max_rpm'])} rpm" if c and c["n_speeds"] else "n/a"))
    w("| Speed of motor | " + " | ".join(f"{a} | {b}" for a, b in cells) + " |\n")
    for key in ("mean_accel_g", "mean_disp_mm", "var_accel_g2", "var_disp_mm2"):
        vals = []
        for r in p["rows"]:
            c = r["computed"]
            vals.append(f"{_g(r['paper'][key], 5)} | " + (_g(c[key], 5) if c else "n/a"))
        w(f"| {titles[key]} | " + " | ".join(vals) + " |\n")
    w("\n")
    for r in p["rows"]:
        if r["computed"] is not None and not r.get("speed_range_matches_paper", True):
            w(f"Note: {r['controller']} computed over a different speed range than the paper's "
              f"{_g(r['paper']['speed_min_rpm'])}-{_g(r['paper']['speed_max_rpm'])} rpm.\n\n")
    w(paper.render_c7_md(p["c7"]))
    m = p["means_statement"]
    if m["computed_pdac_smaller_accel"] is not None:
        w(f"- Text statement ({m['text']}): computed acceleration "
          f"{'agrees' if m['computed_pdac_smaller_accel'] else 'disagrees'}, displacement "
          f"{'agrees' if m['computed_pdac_smaller_disp'] else 'disagrees'}.\n")
    w("\n")


def _num(x):
    return "" if x is None else repr(float(x)) if isinstance(x, float) else str(x)


def render_table_csv(doc):
    out = io.StringIO()
    wr = csv.writer(out, lineterminator="\n")
    cols = ["label", "controller", "n_speeds", "speed_min_rpm", "speed_max_rpm", "mean_accel_g", "var_accel_g2",
            "mean_disp_mm", "var_disp_mm2", "variance_ddof"]
    wr.writerow(cols)
    for lab, v in doc["labels"].items():
        s = v["summary"]
        wr.writerow([lab, v["controller"] or "", *(_num(s[c]) for c in cols[2:])])
    return out.getvalue()


def render_speeds_csv(doc):
    out = io.StringIO()
    wr = csv.writer(out, lineterminator="\n")
    spec = doc["settings"]["check_spectrum"]
    cols = ["speed_rpm", "rms_accel_g", "rms_disp_mm", "n_rms_samples", "rms_duration_s", "segments"]
    if spec:
        cols += ["rms_accel_g_spectrum", "rms_disp_mm_spectrum"]
    wr.writerow(["label", *cols])
    for lab, v in doc["labels"].items():
        for r in v["rows"]:
            wr.writerow([lab, *(_num(r[c]) for c in cols)])
    return out.getvalue()


def render_json(doc):
    def clean(o):
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        if isinstance(o, (float, np.floating)):
            return _f(o)
        if isinstance(o, np.integer):
            return int(o)
        return o

    return json.dumps(clean(doc), indent=2, sort_keys=False, allow_nan=False) + "\n"


def plot(doc, path):
    """Fig. 11 style: RMS acceleration and displacement vs motor speed, one line per label."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 6.0), dpi=100)
    ax_a, ax_d = fig.subplots(2, 1, sharex=True)
    markers = "osD^v<>ph*"
    for i, (lab, v) in enumerate(doc["labels"].items()):
        rows = v["rows"]
        if not rows:
            continue
        sp = [r["speed_rpm"] for r in rows]
        m = markers[i % len(markers)]
        ax_a.plot(sp, [r["rms_accel_g"] for r in rows], marker=m, label=lab)
        ax_d.plot(sp, [r["rms_disp_mm"] for r in rows], marker=m, label=lab)
        sm = v["summary"]
        color = ax_a.lines[-1].get_color()
        ax_a.axhline(sm["mean_accel_g"], color=color, linestyle=":", linewidth=0.8)
        ax_d.axhline(sm["mean_disp_mm"], color=color, linestyle=":", linewidth=0.8)
    s = doc["settings"]
    ax_a.set_ylabel("RMS acceleration (g)")
    ax_d.set_ylabel("RMS displacement (mm)")
    ax_d.set_xlabel("motor speed (rpm)")
    ax_a.set_title(f"Torsional vibration per speed (high-pass {s['highpass_hz']:g} Hz, order {s['order']}, "
                   f"zero-phase; dotted: mean)", fontsize=9)
    for ax in (ax_a, ax_d):
        ax.grid(True, linewidth=0.5, alpha=0.5)
        if ax.lines:
            ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, format="png", metadata={"Software": None})
    plt.close("all")


def write(out, doc, with_plot=True):
    """Write every report file into an ``OutputDir``."""
    out.file("table.md").write_text(render_md(doc), encoding="utf-8")
    out.file("table.csv").write_text(render_table_csv(doc), encoding="utf-8")
    out.file("speeds.csv").write_text(render_speeds_csv(doc), encoding="utf-8")
    out.file("table.json").write_text(render_json(doc), encoding="utf-8")
    if with_plot:
        plot(doc, out.file("fig11.png"))
