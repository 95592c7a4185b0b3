"""``trace.html``: a trace (or the post-mortem record) as one self-contained page.

The data, the style and the plotter (the live view's, haac/web/static/plot.js, read
through importlib.resources) are inside the file; its Content-Security-Policy lets it load
nothing, so it opens offline and can be mailed as it is. One chart per channel (min and max of
a bin together), the trigger marked by a dashed line.
"""

from __future__ import annotations

import json
import math
from html import escape
from typing import TYPE_CHECKING, Any

from haac.web import static

if TYPE_CHECKING:
    from haac.drive.trace import Trace

_CSP = "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'"
_CSS = """body { font-family: sans-serif; margin: 1em auto; max-width: 1200px; color: #222; font-size: 14px; }
h1 { font-size: 1.4em; } table { border-collapse: collapse; font-size: 0.9em; margin-bottom: 1em; }
th, td { border: 1px solid #bbb; padding: 0.15em 0.5em; text-align: left; } th { background: #eceff1; }
canvas { box-sizing: border-box; width: 100%; height: 190px; display: block; margin: 0.4em 0; border: 1px solid #ddd; }"""
_SCRIPT = """(function () {
  const d = JSON.parse(document.getElementById("trace-data").textContent);
  const charts = {}, order = [];
  d.columns.forEach((c, i) => {
    const base = c.replace(/\\.(min|max)$/, "");
    if (!charts[base]) { charts[base] = []; order.push(base); }
    charts[base].push(i);
  });
  const area = document.getElementById("charts"), drawn = {};
  for (const base of order) {
    const c = document.createElement("canvas");
    c.id = "plot-" + base;
    area.appendChild(c);
    const p = new HaacPlot(c, {title: base, xlabel: "t - t(trigger), s"});
    for (const i of charts[base]) {
      const t = [], v = [];
      d.t_s.forEach((x, r) => { if (d.values[i][r] !== null) { t.push(x); v.push(d.values[i][r]); } });
      p.add(d.columns[i], t, v);
    }
    if (d.trigger_index !== null) p.marks.push({x: d.t_s[d.trigger_index], color: "#d00"});
    p.draw();
    drawn[base] = {series: p.series.length, points: p.series.reduce((a, s) => a + s.t.length, 0)};
  }
  window.haacTrace = {charts: drawn, records: d.t_s.length};
  document.body.setAttribute("data-drawn", JSON.stringify(drawn));
})();"""


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def render(trace: Trace, title: str | None = None) -> str:
    """The page of `trace` as a string.

    Parameters
    ----------
    trace : haac.drive.trace.Trace
        The decoded capture or post-mortem record.
    title : str, optional
        The page's heading; by default what the trace is and its size.

    Returns
    -------
    str
        The whole HTML document.
    """
    kind = "post-mortem record" if trace.header.get("post_mortem") else "trace"
    title = title or f"haac {kind}: {len(trace.t_s)} records x {len(trace.columns)} columns"
    data: dict[str, Any] = {
        "columns": list(trace.columns), "t_s": [_num(t) for t in trace.t_s],
        "values": [[_num(v) for v in trace.values[:, i]] for i in range(len(trace.columns))],
        "trigger_index": trace.trigger_index}
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    rows = "".join(f"<tr><th>{escape(str(k))}</th><td>{escape(str(v))}</td></tr>" for k, v in trace.header.items()
                   if not isinstance(v, (list, dict)))
    plot_js = static("plot.js").decode("utf-8").replace("</", "<\\/")
    return "\n".join([
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f'<meta http-equiv="Content-Security-Policy" content="{_CSP}">',
        f"<title>{escape(title)}</title>", f"<style>{_CSS}</style></head><body>",
        f"<h1>{escape(title)}</h1>",
        f"<table><tbody>{rows}<tr><th>trigger record</th><td>{trace.trigger_index}</td></tr></tbody></table>",
        '<div id="charts"></div>',
        f'<script type="application/json" id="trace-data">{payload}</script>',
        f"<script>{plot_js}</script>", f"<script>{_SCRIPT}</script>", "</body></html>", ""])
