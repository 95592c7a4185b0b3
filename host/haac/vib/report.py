"""Per-speed rows, the Table 2 summary, severity zones, spectra, and the report files.

Rows: per label (one or more files), per speed: the RMS over all the
segment samples at that speed that count (power-weighted: sqrt of the
summed squares over the summed sample count) of the acceleration (g), the
velocity (mm/s) and the displacement (mm); the severity zone of the
velocity; the Welch PSD pooled over the segments (frame-weighted) and its
largest peaks with their orders. Summary: mean and variance of the per-speed
RMS values over the speeds (the Table 2 reading), the largest velocity and
the worst zone. Per label, the fixed-frequency lines of its spectra.

Files written (all through ``OutputDir``, so they appear together or not at all):
``table.md`` (human), ``table.csv`` (one summary row per label, Table 2),
``speeds.csv`` (one row per label and speed, Fig. 11 data, velocity and
zone), ``peaks.csv`` (the peaks per speed), ``psd.csv`` (the spectra),
``table.json`` (everything, including settings, band, excluded segments and
the paper comparison), ``report.html`` (one self-contained page) and the
figures ``fig11.png``, ``fig-severity.png``, ``fig-psd.png``,
``fig-campbell.png``. No timestamps: the same input and options give the
same bytes.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any, SupportsFloat

import numpy as np

from haac.vib import paper, severity, spectrum
from haac.vib.chain import N, SS_ACC, SS_ACC_SPEC, SS_DISP, SS_DISP_SPEC, SS_VEL, SS_VEL_SPEC

FORMAT = "haac-vib-report/2"
READING = ("Table 2 reading: RMS (effective value) of acceleration (g) and displacement (mm) per motor speed, "
           "then mean and variance of those per-speed RMS values across the speeds; variances in g^2 and mm^2")
N_PEAKS_MD = 3  # peaks per speed in table.md (table.json and peaks.csv have spectrum.N_PEAKS)


def _f(x: SupportsFloat | None) -> float | None:
    """JSON-able float: None for NaN/inf."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def speed_rows(file_results: Iterable[Any], check_spectrum: bool = False, limits: Sequence[float] | None = None,
               n_peaks: int = spectrum.N_PEAKS, psds: list[Any] | None = None) -> list[dict[str, Any]]:
    """Per-speed rows of one label (sorted by speed), plain JSON-able dicts.

    Parameters
    ----------
    file_results : iterable of FileResult
        The label's recordings (haac.vib.segments.analyse); excluded segments do not count.
    check_spectrum : bool
        Add the Parseval cross-check's RMS values (``*_spectrum``) to each row.
    limits : sequence of float, optional
        The zone boundaries A/B, B/C, C/D, mm/s (default those of the default class).
    n_peaks : int
        Spectral peaks per speed.
    psds : list, optional
        If given, each row's pooled PSD (``spectrum.Psd`` or None) is appended to it, in the
        rows' order.
    """
    limits = limits or severity.limits_for()["limits_mm_s"]
    groups: dict[Any, dict[str, Any]] = {}
    for fr in file_results:
        for seg in fr.segments:
            if seg.excluded is not None:
                continue
            g = groups.setdefault(seg.meta.speed_key, {"speed_rpm": seg.meta.speed_rpm, "sums": np.zeros(len(seg.sums)),
                                                       "corr": np.zeros(2), "segments": 0, "dur": 0.0, "psds": [],
                                                       "cfg": fr.cfg})
            g["sums"] = g["sums"] + seg.sums
            g["corr"] += (seg.sums[SS_VEL] * seg.corr_vel, seg.sums[SS_DISP] * seg.corr_disp)
            g["segments"] += 1
            g["dur"] += seg.sums[N] / fr.cfg.fs_hz
            g["psds"].append(seg.psd)
    rows = []
    for key in sorted(groups):
        g = groups[key]
        s = g["sums"]
        cfg = g["cfg"]
        corrected = cfg.integration == "corrected"
        vel = float(np.sqrt((g["corr"][0] if corrected else s[SS_VEL]) / s[N]))
        disp = float(np.sqrt((g["corr"][1] if corrected else s[SS_DISP]) / s[N]))
        psd = spectrum.pooled(g["psds"])
        row = {
            "speed_rpm": round(g["speed_rpm"], 6),
            "rms_accel_g": float(np.sqrt(s[SS_ACC] / s[N])),
            "rms_velocity_mm_s": vel,
            "rms_disp_mm": disp,
            "zone": severity.zone(vel, limits),
            "n_rms_samples": int(s[N]),
            "rms_duration_s": round(float(g["dur"]), 6),
            "segments": g["segments"],
        }
        if corrected:
            row["rms_velocity_mm_s_trapezoid"] = float(np.sqrt(s[SS_VEL] / s[N]))
            row["rms_disp_mm_trapezoid"] = float(np.sqrt(s[SS_DISP] / s[N]))
        if check_spectrum:
            row["rms_accel_g_spectrum"] = float(np.sqrt(s[SS_ACC_SPEC] / s[N]))
            row["rms_velocity_mm_s_spectrum"] = float(np.sqrt(s[SS_VEL_SPEC] / s[N]))
            row["rms_disp_mm_spectrum"] = float(np.sqrt(s[SS_DISP_SPEC] / s[N]))
        if psd is not None:
            row["psd_frames"] = psd.frames
            row["psd_resolution_hz"] = psd.window_resolution_hz
            row["peaks"] = spectrum.peaks(psd, row["speed_rpm"], cfg.highpass_hz, n=n_peaks)
        else:
            row["psd_frames"] = 0
            row["psd_resolution_hz"] = None
            row["peaks"] = []
        if psds is not None:
            psds.append(psd)
        rows.append(row)
    return rows


def summarize(rows: Sequence[Mapping[str, Any]], ddof: int = 1) -> dict[str, Any]:
    """Table 2's columns over the speeds of one recording.

    Parameters
    ----------
    rows : list of dict
        One per speed.
    ddof : int
        Delta degrees of freedom of the variances.
    """
    n = len(rows)
    out: dict[str, Any] = {
        "n_speeds": n, "speed_min_rpm": None, "speed_max_rpm": None, "mean_accel_g": None, "var_accel_g2": None,
        "mean_disp_mm": None, "var_disp_mm2": None, "variance_ddof": ddof, "mean_velocity_mm_s": None,
        "max_velocity_mm_s": None, "max_velocity_speed_rpm": None, "worst_zone": None}
    if n == 0:
        return out
    a = np.array([r["rms_accel_g"] for r in rows])
    d = np.array([r["rms_disp_mm"] for r in rows])
    v = np.array([r["rms_velocity_mm_s"] for r in rows])
    out["speed_min_rpm"] = rows[0]["speed_rpm"]
    out["speed_max_rpm"] = rows[-1]["speed_rpm"]
    out["mean_accel_g"] = float(a.mean())
    out["mean_disp_mm"] = float(d.mean())
    if n > ddof:
        out["var_accel_g2"] = float(a.var(ddof=ddof))
        out["var_disp_mm2"] = float(d.var(ddof=ddof))
    i = int(np.argmax(v))
    out["mean_velocity_mm_s"] = float(v.mean())
    out["max_velocity_mm_s"] = float(v[i])
    out["max_velocity_speed_rpm"] = rows[i]["speed_rpm"]
    out["worst_zone"] = severity.worst(r["zone"] for r in rows)
    return out


def _tag_lines(rows: Iterable[Mapping[str, Any]], lines: Sequence[Mapping[str, Any]],
               locked: Sequence[Mapping[str, Any]] = ()) -> None:
    """Mark each peak that is not an integer order but a recurring fractional order or on a fixed line."""
    for r in rows:
        res = r["psd_resolution_hz"] or 0.0
        f_rot = r["speed_rpm"] / 60.0
        for pk in r["peaks"]:
            pk["fractional_order"] = None
            pk["fixed_line_hz"] = None
            if pk["integer_order"] is None and f_rot > 0:
                for o in locked:
                    if abs(pk["order"] - o["order"]) <= max(res / f_rot, 1e-9):
                        pk["fractional_order"] = o["order"]
                        break
            if pk["integer_order"] is None and pk["fractional_order"] is None:
                for ln in lines:
                    if abs(pk["f_hz"] - ln["f_hz"]) <= max(2 * res, 0.05 * ln["f_hz"]):
                        pk["fixed_line_hz"] = ln["f_hz"]
                        break


def build(labelled: Mapping[str, Sequence[Any]], template_cfg: Any, *, ddof: int = 1, speed_step_rpm: float = 0.1,
          speed_range: tuple[float, float] | None = None, compare_paper: bool = False,
          paper_pdac: str | None = None, paper_haac: str | None = None,
          machine_class: str = severity.DEFAULT_CLASS, zone_limits: Sequence[float] | None = None) -> dict[str, Any]:
    """The report document (what table.json holds; ``_spectra`` holds the PSDs, not written to it).

    Parameters
    ----------
    labelled : mapping of str to sequence of FileResult
        Label -> its recordings' results, in command-line order.
    template_cfg : ChainConfig
        The chain's settings (the sample rate is each file's).
    ddof : int
        Delta degrees of freedom of the variances (1: n - 1, MATLAB's ``var``).
    speed_step_rpm : float
        The speed resolution the readers used, rpm (recorded in the settings).
    speed_range : tuple of float, optional
        The (lo, hi) rpm range the segments were selected by (recorded in the settings).
    compare_paper : bool
        Add the comparison with the paper's Table 2 and claim C7 (``paper``).
    paper_pdac, paper_haac : str, optional
        The labels that are PD-AC and HAAC (default: haac.vib.paper.assign_roles decides).
    machine_class : str
        The machine class of the severity zones (a key of haac.vib.severity.CLASSES).
    zone_limits : sequence of float, optional
        Explicit zone boundaries A/B, B/C, C/D, mm/s, instead of the class's.
    """
    sev = severity.limits_for(machine_class, zone_limits)
    labels: dict[str, dict[str, Any]] = {}
    spectra = {}
    controllers = {}
    for label, frs in labelled.items():
        psds: list[Any] = []
        rows = speed_rows(frs, template_cfg.check_spectrum, sev["limits_mm_s"], psds=psds)
        spectra[label] = psds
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
        locked = spectrum.speed_locked_orders([(r["speed_rpm"], p, r["peaks"]) for r, p in zip(rows, psds)])
        lines = spectrum.fixed_lines([(r["speed_rpm"], p) for r, p in zip(rows, psds)], template_cfg.highpass_hz,
                                     orders=[o["order"] for o in locked])
        _tag_lines(rows, lines, locked)
        labels[label] = {"files": files, "controller": ctrl, "rows": rows, "summary": summarize(rows, ddof),
                         "fractional_orders": locked, "fixed_lines": lines, "excluded": excluded}
    cfgd = template_cfg.as_dict()
    for k in ("fs_hz", "psd_nperseg", "psd_resolution_hz"):
        cfgd.pop(k)
    band = template_cfg.band()
    band.pop("upper_hz")
    band["upper"] = "fs/2 (Nyquist; no low-pass): see files[].band_hz"
    fss = sorted({f["fs_hz"] for lab in labels.values() for f in lab["files"] if f["fs_hz"]})
    fs_max = fss[-1] if fss else template_cfg.fs_hz
    sev = dict(sev, band_hz=[template_cfg.highpass_hz, fs_max / 2], standard_band_hz=list(severity.STANDARD_BAND_HZ),
               band_limited=True, zones=dict(severity.ZONE_MEANING),
               note=f"band-limited: velocity RMS over {template_cfg.highpass_hz:g}-{fs_max / 2:g} Hz (the chain's "
                    f"band), not the standard's {severity.STANDARD_BAND_HZ[0]:g}-{severity.STANDARD_BAND_HZ[1]:g} Hz; "
                    "zones in the manner of ISO 10816-1 / ISO 20816-1, measured on the joint's accelerometer")
    nper = sorted({fr.cfg.psd_nperseg for frs in labelled.values() for fr in frs if fr.cfg is not None}) or [
        template_cfg.psd_nperseg]
    psd_settings = {"method": "Welch (scipy.signal.welch scaling)", "window": "hann", "overlap": 0.5,
                    "detrend": "constant (per segment)", "nperseg": nper[-1] if len(nper) == 1 else nper,
                    "resolution_hz": fs_max / nper[-1], "enbw_hz": 1.5 * fs_max / nper[-1],
                    "scaling": "density, one-sided, g^2/Hz", "samples": "each segment after --settle-s",
                    "requested_resolution_hz": template_cfg.psd_resolution_hz,
                    "peaks": {"per_speed": spectrum.N_PEAKS, "lobe_bins": spectrum.LOBE,
                              "floor_factor": spectrum.PEAK_FLOOR,
                              "order": "f / (rpm / 60); an integer order within one bin of the window's resolution"}}
    doc = {
        "format": FORMAT,
        "reading": READING,
        "settings": dict(cfgd, band=band, variance_ddof=ddof, speed_step_rpm=speed_step_rpm,
                         speed_range_rpm=list(speed_range) if speed_range else None,
                         severity=sev, psd=psd_settings,
                         units={"rms_accel_g": "g (9.80665 m/s^2)", "rms_velocity_mm_s": "mm/s",
                                "rms_disp_mm": "mm", "var_accel_g2": "g^2", "var_disp_mm2": "mm^2",
                                "speed_rpm": "motor rpm", "psd": "g^2/Hz", "amp_g": "g (peak of the equivalent sine)"}),
        "labels": labels,
        "_spectra": spectra,  # label -> the rows' Psd objects (psd.csv, figures); not in table.json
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

def fmt_g(x: float | None, digits: int = 4) -> str:
    """`x` to `digits` significant digits for the tables; "n/a" for None.

    Parameters
    ----------
    x : float or None
        The number.
    digits : int
        Significant digits.
    """
    if x is None:
        return "n/a"
    if x == 0:
        return "0"
    return f"{x:.{digits}g}"


def fmt_pct(a: float | None, b: float | None) -> str:
    """a relative to b as a signed percentage ("+1.23 %"); "n/a" without both.

    Parameters
    ----------
    a : float or None
        The value.
    b : float or None
        The reference ("n/a" also when it is 0).
    """
    if a is None or b is None or b == 0:
        return "n/a"
    return f"{(a / b - 1) * 100:+.2f} %"


def integration_text(name: str) -> str:
    """The sentence of the report that names integration `name`.

    Parameters
    ----------
    name : str
        "trapezoid" or "corrected".
    """
    return {"trapezoid": "trapezoid integration",
            "corrected": "trapezoid integration, corrected (its loss x/tan(x), x = pi f / fs, removed per segment with the "
                         "exact-to-trapezoid power ratio over the segment's spectrum)",
            "spectral": "frequency-domain integration (exact 1/(j 2 pi f))"}[name]


def severity_text(s: Mapping[str, Any]) -> str:
    """The report's sentence on the severity zones.

    Parameters
    ----------
    s : dict
        The report's settings.
    """
    sev = s["severity"]
    lim = sev["limits_mm_s"]
    return (f"Severity: zones A-D of the velocity RMS in the manner of ISO 10816-1 / ISO 20816-1, machine class "
            f"{sev['class']} ({sev['description']}): A/B {lim[0]:g}, B/C {lim[1]:g}, C/D {lim[2]:g} mm/s "
            f"(source: {sev['source']}). **Band-limited**: {sev['band_hz'][0]:g}-{sev['band_hz'][1]:g} Hz, the "
            f"standard's band is {sev['standard_band_hz'][0]:g}-{sev['standard_band_hz'][1]:g} Hz; measured on the "
            "joint's accelerometer, not on a bearing housing.")


def psd_text(s: Mapping[str, Any]) -> str:
    """The report's sentence on the spectra.

    Parameters
    ----------
    s : dict
        The report's settings.
    """
    p = s["psd"]
    return (f"Spectra: Welch PSD per speed segment (after settling), Hann window, {p['nperseg']} samples "
            f"({p['resolution_hz']:.3g} Hz resolution, ENBW {p['enbw_hz']:.3g} Hz), 50 % overlap, mean removed per "
            f"segment, one-sided density in g^2/Hz. Peaks: local maxima over +-{p['peaks']['lobe_bins']} bins at least "
            f"{p['peaks']['floor_factor']:g} x the median density; amplitude of the equivalent sine from the power in "
            "those bins, order = f / (rpm / 60).")


def peak_kind(pk: Mapping[str, Any]) -> str:
    """What a spectral peak is ("order 3", "fractional order 2.5", ...).

    Parameters
    ----------
    pk : dict
        The peak.
    """
    if pk["integer_order"] is not None:
        return f"order {pk['integer_order']}"
    if pk.get("fractional_order") is not None:
        return f"order {pk['fractional_order']:.3g}"
    if pk.get("fixed_line_hz") is not None:
        return f"fixed line {pk['fixed_line_hz']:.3g} Hz"
    return "-"


def render_md(doc: Mapping[str, Any]) -> str:
    """The report as Markdown.

    Parameters
    ----------
    doc : dict
        The report.
    """
    s = doc["settings"]
    b = s["band"]
    out = io.StringIO()
    w = out.write
    w("# Vibration report\n\n")
    w(f"{doc['reading']}.\n\n")
    w("Chain per segment: drop the first {settle:g} s (settling); per processing window linear detrend, "
      "Butterworth high-pass order {order} at {hp:g} Hz applied zero-phase (forward and backward), "
      "{integ} to velocity and displacement with the high-pass repeated before each integration "
      "and after the last; the first and last {edge:g} s of each segment are trimmed (filter edges) before RMS.\n\n"
      .format(settle=s["settle_s"], order=s["order"], hp=s["highpass_hz"], edge=s["edge_s"],
              integ=integration_text(s["integration"])))
    w(f"Band: {b['note']}. Variance: ddof = {s['variance_ddof']} "
      f"({'n - 1, sample variance' if s['variance_ddof'] == 1 else 'n, population variance'}).\n\n")
    w(severity_text(s) + "\n\n")
    w(psd_text(s) + "\n\n")
    labels = doc["labels"]
    names = list(labels)
    w("## Table 2 (computed)\n\n")
    w("| | " + " | ".join(names) + " |\n")
    w("|---|" + "---|" * len(names) + "\n")

    def srow(title: str, key: str, unit: str = "") -> None:
        vals = []
        for n in names:
            v = labels[n]["summary"][key]
            vals.append(fmt_g(v) + unit if v is not None else "n/a")
        w(f"| {title} | " + " | ".join(vals) + " |\n")

    spd = []
    for n in names:
        sm = labels[n]["summary"]
        spd.append(f"{fmt_g(sm['speed_min_rpm'])}-{fmt_g(sm['speed_max_rpm'])} rpm ({sm['n_speeds']} speeds)"
                   if sm["n_speeds"] else "no speeds")
    w("| Speed of motor | " + " | ".join(spd) + " |\n")
    ctl = [labels[n]["controller"] or "-" for n in names]
    w("| Controller (recording) | " + " | ".join(ctl) + " |\n")
    srow("Average acceleration (g)", "mean_accel_g")
    srow("Average displacement (mm)", "mean_disp_mm")
    srow("Variance of acceleration (g^2)", "var_accel_g2")
    srow("Variance of displacement (mm^2)", "var_disp_mm2")
    srow("Average velocity (mm/s, band-limited)", "mean_velocity_mm_s")
    mx = []
    for n in names:
        sm = labels[n]["summary"]
        mx.append(f"{fmt_g(sm['max_velocity_mm_s'])} at {fmt_g(sm['max_velocity_speed_rpm'])} rpm"
                  if sm["max_velocity_mm_s"] is not None else "n/a")
    w("| Largest velocity (mm/s, band-limited) | " + " | ".join(mx) + " |\n")
    w(f"| Worst zone (class {s['severity']['class']}) | "
      + " | ".join(labels[n]["summary"]["worst_zone"] or "n/a" for n in names) + " |\n")
    w("\n")
    if doc.get("warnings"):
        w("## Warnings\n\n")
        for line in doc["warnings"]:
            w(f"- {line}\n")
        w("\n")
    if "paper" in doc:
        _render_paper(w, doc["paper"])
    w("## Per speed (Fig. 11 data, velocity and zone)\n\n")
    spec = s["check_spectrum"]
    corrected = s["integration"] == "corrected"
    for n in names:
        lab = labels[n]
        w(f"### {n}\n\n")
        w("Files: " + ", ".join(f"`{f['path']}` ({f['format']}, {fmt_g(f['fs_hz'], 6)} Hz)" for f in lab["files"]) + "\n\n")
        if not lab["rows"]:
            w("No segment counts (see excluded).\n\n")
        else:
            head = "| speed (rpm) | RMS accel (g) | RMS velocity (mm/s) | zone | RMS disp (mm) |"
            sep = "|---:|---:|---:|:---:|---:|"
            if corrected:
                head += " trapezoid disp (mm) | trapezoid bias |"
                sep += "---:|---:|"
            head += " RMS time (s) | segments |"
            sep += "---:|---:|"
            if spec:
                head += " spectrum accel (g) | dev | spectrum velocity (mm/s) | dev | spectrum disp (mm) | dev |"
                sep += "---:|---:|---:|---:|---:|---:|"
            w(head + "\n" + sep + "\n")
            for r in lab["rows"]:
                line = (f"| {fmt_g(r['speed_rpm'], 6)} | {fmt_g(r['rms_accel_g'])} | {fmt_g(r['rms_velocity_mm_s'])} | "
                        f"{r['zone']} | {fmt_g(r['rms_disp_mm'])} |")
                if corrected:
                    line += f" {fmt_g(r['rms_disp_mm_trapezoid'])} | {fmt_pct(r['rms_disp_mm_trapezoid'], r['rms_disp_mm'])} |"
                line += f" {r['rms_duration_s']:.1f} | {r['segments']} |"
                if spec:
                    line += (f" {fmt_g(r['rms_accel_g_spectrum'])} | {fmt_pct(r['rms_accel_g'], r['rms_accel_g_spectrum'])} |"
                             f" {fmt_g(r['rms_velocity_mm_s_spectrum'])} |"
                             f" {fmt_pct(r['rms_velocity_mm_s'], r['rms_velocity_mm_s_spectrum'])} |"
                             f" {fmt_g(r['rms_disp_mm_spectrum'])} | {fmt_pct(r['rms_disp_mm'], r['rms_disp_mm_spectrum'])} |")
                w(line + "\n")
            w("\n")
            _render_peaks(w, lab)
        if lab["excluded"]:
            w("Excluded segments:\n\n")
            for e in lab["excluded"]:
                w(f"- `{e['path']}` line {e['line']}: {fmt_g(e['speed_rpm'], 6)} rpm, {e['n_samples']} samples: "
                  f"{e['reason']}\n")
            w("\n")
    if corrected:
        w("Trapezoid columns: the same chain without the correction (as tools that integrate with the trapezoid "
          "rule report it); bias = trapezoid / corrected - 1.\n\n")
    if spec:
        w("Spectrum columns: band-limited RMS from a Hann-windowed periodogram of the detrended, unfiltered "
          "signal over [high-pass cutoff, fs/2] (Parseval), velocity weighted by 1/(2 pi f)^2 and displacement by "
          "1/(2 pi f)^4; dev = chain / spectrum - 1.\n")
    return out.getvalue()


def _render_peaks(w: Callable[[str], object], lab: Mapping[str, Any]) -> None:
    w(f"Largest peaks per speed (of {spectrum.N_PEAKS} in table.json / peaks.csv):\n\n")
    w("| speed (rpm) | f (Hz) | amplitude (g) | velocity (mm/s RMS) | order | kind |\n|---:|---:|---:|---:|---:|:---|\n")
    for r in lab["rows"]:
        for pk in r["peaks"][:N_PEAKS_MD]:
            w(f"| {fmt_g(r['speed_rpm'], 6)} | {pk['f_hz']:.2f} | {fmt_g(pk['amp_g'])} | {fmt_g(pk['rms_vel_mm_s'])} | "
              f"{pk['order']:.2f} | {peak_kind(pk)} |\n")
    w("\n")
    if lab.get("fractional_orders"):
        w("Fractional orders (peaks at the same non-integer order at several speeds: turn with the motor, e.g. a "
          "reducer's crank or pin orders): " + ", ".join(f"{o['order']:.4g} ({o['n_speeds']} speeds)"
                                                         for o in lab["fractional_orders"]) + "\n\n")
    if lab["fixed_lines"]:
        w("Fixed-frequency lines (not orders: a resonance or an excitation that does not turn with the motor):\n\n")
        for ln in lab["fixed_lines"]:
            w(f"- {ln['f_hz']:.2f} Hz, {ln['height_db']:.1f} dB over the floor, at {ln['n_speeds']} speeds\n")
        w("\n")
    else:
        w("Fixed-frequency lines: none found (every line that stands out of the spectra follows an order).\n\n")
def _render_paper(w: Callable[[str], object], p: Mapping[str, Any]) -> None:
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
        cells.append((f"{fmt_g(pp['speed_min_rpm'])}-{fmt_g(pp['speed_max_rpm'])} rpm",
                      f"{fmt_g(c['speed_min_rpm'])}-{fmt_g(c['speed_max_rpm'])} rpm" if c and c["n_speeds"] else "n/a"))
    w("| Speed of motor | " + " | ".join(f"{a} | {b}" for a, b in cells) + " |\n")
    for key in ("mean_accel_g", "mean_disp_mm", "var_accel_g2", "var_disp_mm2"):
        vals = []
        for r in p["rows"]:
            c = r["computed"]
            vals.append(f"{fmt_g(r['paper'][key], 5)} | " + (fmt_g(c[key], 5) if c else "n/a"))
        w(f"| {titles[key]} | " + " | ".join(vals) + " |\n")
    w("\n")
    for r in p["rows"]:
        if r["computed"] is not None and not r.get("speed_range_matches_paper", True):
            w(f"Note: {r['controller']} computed over a different speed range than the paper's "
              f"{fmt_g(r['paper']['speed_min_rpm'])}-{fmt_g(r['paper']['speed_max_rpm'])} rpm.\n\n")
    w(paper.render_c7_md(p["c7"]))
    m = p["means_statement"]
    if m["computed_pdac_smaller_accel"] is not None:
        w(f"- Text statement ({m['text']}): computed acceleration "
          f"{'agrees' if m['computed_pdac_smaller_accel'] else 'disagrees'}, displacement "
          f"{'agrees' if m['computed_pdac_smaller_disp'] else 'disagrees'}.\n")
    w("\n")


def _num(x: object) -> str:
    return "" if x is None else repr(float(x)) if isinstance(x, float) else str(x)


def render_table_csv(doc: Mapping[str, Any]) -> str:
    """Table 2 as CSV.

    Parameters
    ----------
    doc : dict
        The report.
    """
    out = io.StringIO()
    wr = csv.writer(out, lineterminator="\n")
    cols = ["label", "controller", "n_speeds", "speed_min_rpm", "speed_max_rpm", "mean_accel_g", "var_accel_g2",
            "mean_disp_mm", "var_disp_mm2", "variance_ddof", "mean_velocity_mm_s", "max_velocity_mm_s",
            "max_velocity_speed_rpm", "worst_zone"]
    wr.writerow(cols)
    for lab, v in doc["labels"].items():
        s = v["summary"]
        wr.writerow([lab, v["controller"] or "", *(_num(s[c]) for c in cols[2:])])
    return out.getvalue()


def speed_columns(doc: Mapping[str, Any]) -> list[str]:
    """The columns of speeds.csv for the report's settings.

    Parameters
    ----------
    doc : dict
        The report.
    """
    cols = ["speed_rpm", "rms_accel_g", "rms_velocity_mm_s", "zone", "rms_disp_mm", "n_rms_samples", "rms_duration_s",
            "segments"]
    if doc["settings"]["integration"] == "corrected":
        cols += ["rms_velocity_mm_s_trapezoid", "rms_disp_mm_trapezoid"]
    if doc["settings"]["check_spectrum"]:
        cols += ["rms_accel_g_spectrum", "rms_velocity_mm_s_spectrum", "rms_disp_mm_spectrum"]
    return cols


def render_speeds_csv(doc: Mapping[str, Any]) -> str:
    """The per-speed rows as CSV.

    Parameters
    ----------
    doc : dict
        The report.
    """
    out = io.StringIO()
    wr = csv.writer(out, lineterminator="\n")
    cols = speed_columns(doc)
    wr.writerow(["label", *cols])
    for lab, v in doc["labels"].items():
        for r in v["rows"]:
            wr.writerow([lab, *(_num(r[c]) for c in cols)])
    return out.getvalue()


PEAK_COLUMNS = ["f_hz", "amp_g", "rms_g", "rms_vel_mm_s", "order", "integer_order", "fractional_order", "fixed_line_hz",
                "density_g2_hz"]


def render_peaks_csv(doc: Mapping[str, Any]) -> str:
    """The spectral peaks as CSV.

    Parameters
    ----------
    doc : dict
        The report.
    """
    out = io.StringIO()
    wr = csv.writer(out, lineterminator="\n")
    wr.writerow(["label", "speed_rpm", "rank", *PEAK_COLUMNS])
    for lab, v in doc["labels"].items():
        for r in v["rows"]:
            for i, pk in enumerate(r["peaks"], 1):
                wr.writerow([lab, _num(r["speed_rpm"]), i, *(_num(pk.get(c)) for c in PEAK_COLUMNS)])
    return out.getvalue()


def render_psd_csv(doc: Mapping[str, Any]) -> str:
    """Long format: label, speed_rpm, f_hz, psd_g2_hz (the Campbell diagram's data)."""
    out = io.StringIO()
    out.write("label,speed_rpm,f_hz,psd_g2_hz\n")
    for lab, v in doc["labels"].items():
        q = lab.replace('"', '""')
        q = f'"{q}"' if any(c in lab for c in ',"\n\r') else lab
        for r, p in zip(v["rows"], doc["_spectra"][lab]):
            if p is None:
                continue
            sp = _num(r["speed_rpm"])
            out.write("".join(f"{q},{sp},{f!r},{d!r}\n" for f, d in zip(p.f_hz.tolist(), p.density.tolist())))
    return out.getvalue()


def public(o: object) -> Any:
    """The document without the private ('_') keys, with JSON-able numbers."""
    if isinstance(o, dict):
        return {k: public(v) for k, v in o.items() if not (isinstance(k, str) and k.startswith("_"))}
    if isinstance(o, (list, tuple)):
        return [public(v) for v in o]
    if isinstance(o, (float, np.floating)):
        return _f(o)
    if isinstance(o, np.integer):
        return int(o)
    return o


def render_json(doc: Mapping[str, Any]) -> str:
    """The report as JSON text.

    Parameters
    ----------
    doc : dict
        The report.
    """
    return json.dumps(public(doc), indent=2, sort_keys=False, allow_nan=False) + "\n"
