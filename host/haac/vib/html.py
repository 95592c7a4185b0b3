"""``report.html``: the report as one self-contained page.

Everything is inside the file: the style sheet, the tables, and the figures
as ``data:image/png;base64`` URIs; no script, no font or link to fetch, so
it opens offline and can be mailed as it is. The zone of every speed is a
coloured cell (the colours of ``figures.ZONE_COLORS``).
"""

from __future__ import annotations

import base64
from collections.abc import Iterable, Mapping, Sequence
from html import escape
from typing import Any

from haac.vib import report, severity
from haac.vib.figures import ZONE_COLORS

CSS = """
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1100px; color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { font-size: 1.3em; border-bottom: 1px solid #ccc; margin-top: 1.6em; }
h3 { font-size: 1.1em; }
table { border-collapse: collapse; margin: 0.6em 0 1.2em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.55em; text-align: right; }
th { background: #eceff1; } td.l, th.l { text-align: left; }
td.zone { font-weight: bold; text-align: center; color: #111; }
p.note { font-size: 0.9em; color: #444; }
img { max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }
.warn { color: #b71c1c; }
"""


def _zone_cell(z: str | None) -> str:
    if not z:
        return '<td class="zone">n/a</td>'
    return f'<td class="zone zone-{z}" style="background:{ZONE_COLORS[z]}" title="{escape(severity.ZONE_MEANING[z])}">{z}</td>'


def _table(head: Sequence[str], rows: Iterable[Sequence[object]], left: int = 1) -> str:
    out = ["<table><thead><tr>"]
    out += [f'<th class="l">{escape(h)}</th>' if i < left else f"<th>{escape(h)}</th>" for i, h in enumerate(head)]
    out.append("</tr></thead><tbody>")
    for r in rows:
        out.append("<tr>")
        for i, c in enumerate(r):
            if isinstance(c, str) and c.startswith("<td"):
                out.append(c)
            else:
                cls = ' class="l"' if i < left else ""
                out.append(f"<td{cls}>{escape(str(c))}</td>")
        out.append("</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def _img(figs: Mapping[str, bytes], name: str, alt: str) -> str:
    png = figs.get(name)
    if not png:
        return ""
    data = base64.b64encode(png).decode("ascii")
    return f'<figure><img src="data:image/png;base64,{data}" alt="{escape(alt)}" id="{escape(name)}"></figure>'


def render(doc: Mapping[str, Any], figs: Mapping[str, bytes]) -> str:
    """The page as a string.

    Parameters
    ----------
    doc : mapping
        The report's document (haac.vib.report.build).
    figs : mapping of str to bytes
        {file name: PNG bytes} of the figures (haac.vib.figures.render_all); may be empty:
        no figures.
    """
    g = report.fmt_g
    s = doc["settings"]
    sev = s["severity"]
    labels = doc["labels"]
    names = list(labels)
    h = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
         "<title>Vibration report</title>", f"<style>{CSS}</style></head><body>", "<h1>Vibration report</h1>"]
    h.append(f'<p class="note">{escape(doc["reading"])}. Integration: {escape(report.integration_text(s["integration"]))}; '
             f'high-pass {s["highpass_hz"]:g} Hz, order {s["order"]}, zero-phase; settle {s["settle_s"]:g} s, '
             f'edges {s["edge_s"]:g} s.</p>')
    h.append(f'<p class="note">{escape(report.severity_text(s).replace("**", ""))}</p>')
    h.append(f'<p class="note">{escape(report.psd_text(s))}</p>')
    lim = sev["limits_mm_s"]
    h.append("<h2>Severity zones</h2>")
    h.append(_table(["zone", "velocity RMS (mm/s)", "meaning"], [
        (_zone_cell(z), rng, severity.ZONE_MEANING[z]) for z, rng in
        zip("ABCD", (f"< {lim[0]:g}", f"{lim[0]:g} - {lim[1]:g}", f"{lim[1]:g} - {lim[2]:g}", f">= {lim[2]:g}"))],
        left=0))
    h.append("<h2>Table 2 (computed)</h2>")
    rows = []
    for title, key in (("Average acceleration (g)", "mean_accel_g"), ("Average displacement (mm)", "mean_disp_mm"),
                       ("Variance of acceleration (g^2)", "var_accel_g2"),
                       ("Variance of displacement (mm^2)", "var_disp_mm2"),
                       ("Average velocity (mm/s, band-limited)", "mean_velocity_mm_s"),
                       ("Largest velocity (mm/s, band-limited)", "max_velocity_mm_s")):
        rows.append([title, *(g(labels[n]["summary"][key]) for n in names)])
    rows.insert(0, ["Speed of motor", *(f"{g(labels[n]['summary']['speed_min_rpm'])}-"
                                        f"{g(labels[n]['summary']['speed_max_rpm'])} rpm" for n in names)])
    rows.insert(1, ["Controller (recording)", *(labels[n]["controller"] or "-" for n in names)])
    rows.append([f"Worst zone (class {sev['class']})", *(_zone_cell(labels[n]["summary"]["worst_zone"]) for n in names)])
    h.append(_table(["", *names], rows))
    if "paper" in doc:
        c7 = doc["paper"]["c7"]
        h.append("<h2>Paper comparison (claim C7)</h2><ul>")
        for key, title in (("paper", "paper's numbers"), ("computed", "computed, over each label's speeds"),
                           ("computed_common_speeds", "computed, common speeds only"),
                           ("computed_per_speed", "computed, per speed")):
            v = c7.get(key)
            if v is not None:
                h.append(f"<li>{escape(title)}: <b>{escape(v['status'].upper())}</b></li>")
        h.append(f"</ul><p class=\"note\">{escape(c7['claim'])}; details in table.md and table.json.</p>")
    if doc.get("warnings"):
        h.append("<h2>Warnings</h2><ul>" + "".join(f'<li class="warn">{escape(w)}</li>' for w in doc["warnings"]) + "</ul>")
    h.append("<h2>Figures</h2>")
    h.append(_img(figs, "fig-severity.png", "velocity RMS per speed over the zones"))
    h.append(_img(figs, "fig11.png", "RMS acceleration and displacement per speed (Fig. 11 style)"))
    h.append(_img(figs, "fig-campbell.png", "Campbell diagram"))
    h.append(_img(figs, "fig-psd.png", "Welch PSD per speed"))
    corrected = s["integration"] == "corrected"
    for n in names:
        lab = labels[n]
        h.append(f"<h2>{escape(n)}: per speed</h2>")
        h.append('<p class="note">Files: ' + ", ".join(escape(f"{f['path']} ({f['format']}, {g(f['fs_hz'], 6)} Hz)")
                                                   for f in lab["files"]) + "</p>")
        if not lab["rows"]:
            h.append("<p>No segment counts.</p>")
            continue
        head = ["speed (rpm)", "RMS accel (g)", "RMS velocity (mm/s)", "zone", "RMS disp (mm)"]
        if corrected:
            head += ["trapezoid disp (mm)", "trapezoid bias"]
        head += ["RMS time (s)", "segments"]
        body = []
        for r in lab["rows"]:
            row = [g(r["speed_rpm"], 6), g(r["rms_accel_g"]), g(r["rms_velocity_mm_s"]), _zone_cell(r["zone"]),
                   g(r["rms_disp_mm"])]
            if corrected:
                row += [g(r["rms_disp_mm_trapezoid"]), report.fmt_pct(r["rms_disp_mm_trapezoid"], r["rms_disp_mm"])]
            row += [f"{r['rms_duration_s']:.1f}", r["segments"]]
            body.append(row)
        h.append(_table(head, body, left=0))
        h.append(f"<h3>{escape(n)}: largest peaks</h3>")
        body = [[g(r["speed_rpm"], 6), f"{pk['f_hz']:.2f}", g(pk["amp_g"]), g(pk["rms_vel_mm_s"]), f"{pk['order']:.2f}",
                 report.peak_kind(pk)] for r in lab["rows"] for pk in r["peaks"][:report.N_PEAKS_MD]]
        h.append(_table(["speed (rpm)", "f (Hz)", "amplitude (g)", "velocity (mm/s RMS)", "order", "kind"], body,
                        left=0))
        if lab.get("fractional_orders"):
            h.append("<p>Fractional orders: " + ", ".join(escape(f"{o['order']:.4g} ({o['n_speeds']} speeds)")
                                                          for o in lab["fractional_orders"]) + "</p>")
        if lab["fixed_lines"]:
            h.append("<p>Fixed-frequency lines (not orders): " + ", ".join(
                escape(f"{ln['f_hz']:.2f} Hz ({ln['height_db']:.1f} dB over the floor, {ln['n_speeds']} speeds)")
                for ln in lab["fixed_lines"]) + "</p>")
        if lab["excluded"]:
            h.append("<p>Excluded segments:</p><ul>" + "".join(
                f"<li>{escape(str(e['path']))} line {e['line']}: {g(e['speed_rpm'], 6)} rpm: {escape(e['reason'])}</li>"
                for e in lab["excluded"]) + "</ul>")
    h.append("</body></html>\n")
    return "\n".join(h)
