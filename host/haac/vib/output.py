"""Writing a vibration report (haac.vib.report's document) into an OutputDir: table.md,
table.csv, speeds.csv, peaks.csv, psd.csv, table.json, the figures and report.html
(haac.vib.html)."""

from __future__ import annotations

from typing import Any

from haac.outdir import OutputDir
from haac.vib import html, report


def write(out: OutputDir, doc: dict[str, Any], with_plot: bool = True) -> None:
    """Write every report file into an ``OutputDir`` (the figures with matplotlib, imported here).

    Parameters
    ----------
    out : OutputDir
        Where the files go.
    doc : dict
        The report's document (haac.vib.report.build).
    with_plot : bool
        Also draw the figures (as files and inside report.html).
    """
    from haac.vib import figures

    out.file("table.md").write_text(report.render_md(doc), encoding="utf-8")
    out.file("table.csv").write_text(report.render_table_csv(doc), encoding="utf-8")
    out.file("speeds.csv").write_text(report.render_speeds_csv(doc), encoding="utf-8")
    out.file("peaks.csv").write_text(report.render_peaks_csv(doc), encoding="utf-8")
    out.file("psd.csv").write_text(report.render_psd_csv(doc), encoding="utf-8")
    out.file("table.json").write_text(report.render_json(doc), encoding="utf-8")
    figs = figures.render_all(doc) if with_plot else {}
    for name, png in figs.items():
        out.file(name).write_bytes(png)
    out.file("report.html").write_text(html.render(doc, figs), encoding="utf-8")
