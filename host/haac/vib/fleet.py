"""``haac vib fleet``: many recordings (every joint of a cell, every day) at once, and their trends.

Each recording is analysed on its own, by a worker of ``haac.engine`` (local
processes, or Dask with ``--scheduler``), with the chain and severity settings
of ``haac vib report``: per speed the RMS of acceleration, velocity and
displacement, the zone, the strongest peak; per recording the largest
velocity, the worst zone and the fixed-frequency lines. A recording that
fails to read gives its one-line error instead; the others go on.

Labels: each recording has a joint and a date (any sortable text). From
``--manifest CSV`` (columns ``path`` and ``joint``, optional ``date``; paths
relative to the manifest), else from ``--pattern`` (a regular expression
with the named groups ``joint`` and ``date``, searched in the file name;
default ``DEFAULT_PATTERN``, e.g. ``j3_2026-12-01.csv``), else the joint is
the file's name without extension and the date empty. Within a joint the
recordings are ordered by date, then by path.

Outputs in ``--out DIR`` (all or nothing):

* ``fleet.parquet``: one row per recording and speed with every metric and
  the zone (``speed_rpm`` null and ``error`` set for a recording that failed);
* ``fleet.json``: settings, per recording its summary, lines and error;
* ``summary.md``: per joint the trend of the velocity RMS over the
  recordings, the zone changes, and the recordings that changed most
  (largest change of a speed's velocity RMS against the joint's previous
  recording), then the failed recordings;
* ``fig-trend.png``: per joint, the largest velocity RMS of each recording
  over the zone bands.
"""

from __future__ import annotations

import csv
import json
import os
import re
from dataclasses import dataclass, replace
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from haac.errors import HaacError, UsageError, one_line

if TYPE_CHECKING:
    from haac.outdir import OutputDir
    from haac.vib.chain import ChainConfig

DEFAULT_PATTERN = r"(?P<joint>[^_/]+)_(?P<date>[^/]+?)(\.[^./]*)?$"
EXTENSIONS = (".csv", ".npy", ".log", ".candump", ".asc", ".blf", ".trc", ".mf4", ".parquet")
N_CHANGED = 5  # recordings listed as "changed most" per joint


@dataclass(frozen=True)
class Task:
    """One recording to analyse (picklable: goes to a worker)."""

    path: str
    joint: str
    date: str
    fmt: str
    fs_hz: float | None
    speed_step_rpm: float
    dbc: str | None
    cfg: ChainConfig       # the chain's template
    speed_range: tuple | None
    short: str
    machine_class: str
    zone_limits: tuple | None


def analyse_one(task: Task) -> dict[str, Any]:
    """Worker: one recording -> a small, picklable result dict (never raises for bad input)."""
    from haac.vib import kernels, report
    from haac.vib.recording import open_reader
    from haac.vib.segments import analyse

    res: dict[str, Any] = {"path": task.path, "joint": task.joint, "date": task.date, "error": None}
    try:
        kernels.warm(task.cfg.order)
        reader = open_reader(task.path, task.fmt, task.fs_hz, task.speed_step_rpm, task.dbc)
        fr = analyse(reader, task.cfg, speed_range=task.speed_range, short=task.short)
        doc = report.build({task.joint: [fr]}, replace(task.cfg, fs_hz=fr.cfg.fs_hz), speed_range=task.speed_range,
                           machine_class=task.machine_class, zone_limits=task.zone_limits)
    except (HaacError, OSError, ValueError, MemoryError) as e:
        res["error"] = one_line(str(e) if isinstance(e, HaacError) else f"{task.path}: {type(e).__name__}: {e}")
        return res
    lab = doc["labels"][task.joint]
    rows = []
    for r in lab["rows"]:
        pk = r["peaks"][0] if r["peaks"] else None
        rows.append({k: r[k] for k in ("speed_rpm", "rms_accel_g", "rms_velocity_mm_s", "rms_disp_mm", "zone",
                                        "n_rms_samples", "segments")}
                    | {"peak_f_hz": pk["f_hz"] if pk else None, "peak_amp_g": pk["amp_g"] if pk else None,
                       "peak_order": pk["order"] if pk else None,
                       "peak_integer_order": pk["integer_order"] if pk else None})
    res.update(rows=rows, summary=report.public(lab["summary"]), fixed_lines=lab["fixed_lines"],
               fs_hz=fr.cfg.fs_hz, n_samples=reader.n_samples, format=reader.FORMAT,
               controller=lab["controller"], warnings=fr.warnings, severity=doc["settings"]["severity"])
    return res


# -- inputs -----------------------------------------------------------------------------------------------

def expand(paths: Iterable[str]) -> list[str]:
    """Files as given; a directory gives its recordings (by extension), sorted, not recursive."""
    out = []
    for p in paths:
        if os.path.isdir(p):
            found = sorted(str(Path(p) / n) for n in os.listdir(p) if Path(n).suffix.lower() in EXTENSIONS
                           and os.path.isfile(Path(p) / n))
            if not found:
                raise UsageError(f"{p}: a directory without recordings ({', '.join(EXTENSIONS)})")
            out += found
        else:
            out.append(p)
    return out


def read_manifest(path: str) -> list[tuple[str, str, str]]:
    """[(path, joint, date)] from a manifest CSV (paths relative to its directory)."""
    base = Path(path).parent
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except (OSError, UnicodeDecodeError) as e:
        raise UsageError(f"{path}: cannot read the manifest: {e}") from None
    if not rows or "path" not in rows[0] or "joint" not in rows[0]:
        raise UsageError(f"{path}: a manifest needs the columns path and joint (optional: date)")
    out = []
    for i, r in enumerate(rows, 2):
        if not (r.get("path") or "").strip() or not (r.get("joint") or "").strip():
            raise UsageError(f"{path}:{i}: empty path or joint")
        p = Path(r["path"].strip())
        out.append((str(p if p.is_absolute() else base / p), r["joint"].strip(), (r.get("date") or "").strip()))
    return out


def label(path: str, pattern: re.Pattern[str]) -> tuple[str, str]:
    """(joint, date) of a file name by the pattern; (stem, '') when it does not match.

    Parameters
    ----------
    path : str
        The recording; only its file name is searched.
    pattern : re.Pattern
        A regular expression with the named groups ``joint`` and ``date`` (`DEFAULT_PATTERN`).
    """
    m = pattern.search(Path(path).name)
    if m and m.groupdict().get("joint"):
        return m.group("joint"), (m.groupdict().get("date") or "")
    return Path(path).stem, ""


# -- the run ----------------------------------------------------------------------------------------------

def run(tasks: Sequence[Task], *, workers: int | None = None, scheduler: str | None = None,
        progress: Callable[[int, int | None], None] | None = None) -> list[dict[str, Any]]:
    """Results in the order of ``tasks`` (errors of the engine itself become the recording's error).

    Parameters
    ----------
    tasks : sequence of Task
        The recordings to analyse.
    workers : int, optional
        Worker processes (default: the machine's cores; haac.engine.run_tasks).
    scheduler : str, optional
        None for the local process pool, ``"local"`` for a Dask LocalCluster, else a Dask
        scheduler's address.
    progress : callable, optional
        Called as ``progress(done, total)`` after each finished recording.

    Returns
    -------
    list of dict
        One result of `analyse_one` per task.
    """
    from haac.engine import run_tasks

    results: list[Any] = [None] * len(tasks)
    for i, res in run_tasks(analyse_one, tasks, workers=workers, scheduler=scheduler, progress=progress):
        if isinstance(res, BaseException):
            res = {"path": tasks[i].path, "joint": tasks[i].joint, "date": tasks[i].date,
                   "error": one_line(f"{tasks[i].path}: {type(res).__name__}: {res}")}
        results[i] = res
    return results


def ordered(results: Iterable[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """Results grouped by joint (sorted), each joint's recordings by date then path."""
    joints: dict[str, list[dict[str, Any]]] = {}
    for r in results:
        joints.setdefault(r["joint"], []).append(r)
    return {j: sorted(rs, key=lambda r: (r["date"], r["path"])) for j, rs in sorted(joints.items())}


def changes(recs: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per recording after the first (that did not fail): the largest relative change of a speed's velocity
    RMS against the joint's previous good recording, and the zone changes."""
    out = []
    prev = None
    for r in recs:
        if r["error"]:
            continue
        if prev is not None:
            a = {x["speed_rpm"]: x for x in prev["rows"]}
            best = None
            zones = []
            for x in r["rows"]:
                p = a.get(x["speed_rpm"])
                if p is None or not p["rms_velocity_mm_s"]:
                    continue
                rel = x["rms_velocity_mm_s"] / p["rms_velocity_mm_s"] - 1
                if best is None or abs(rel) > abs(best[1]):
                    best = (x["speed_rpm"], rel)
                if x["zone"] != p["zone"]:
                    zones.append((x["speed_rpm"], p["zone"], x["zone"]))
            out.append({"rec": r, "prev": prev, "max_change": best, "zone_changes": zones,
                        "worst_zone_change": (prev["summary"]["worst_zone"], r["summary"]["worst_zone"])
                        if prev["summary"]["worst_zone"] != r["summary"]["worst_zone"] else None})
        prev = r
    return out


def _fmt(x: float | None, d: int = 4) -> str:
    return "n/a" if x is None else f"{x:.{d}g}"


def render_summary(results: Sequence[dict[str, Any]], settings: dict[str, Any]) -> str:
    """The fleet summary as Markdown.

    Parameters
    ----------
    results : list of dict
        One per recording.
    settings : dict
        The chain and severity settings.
    """
    from haac.vib import report

    joints = ordered(results)
    failed = [r for r in results if r["error"]]
    sev = settings["severity"]
    lim = sev["limits_mm_s"]
    w = [f"# Fleet summary: {len(results)} recordings, {len(joints)} joints"
         + (f", {len(failed)} failed" if failed else ""), ""]
    w.append(f"Velocity RMS per speed, band-limited ({settings['band']}), zones of class {sev['class']} "
             f"(A/B {lim[0]:g}, B/C {lim[1]:g}, C/D {lim[2]:g} mm/s; {sev['source']}). Integration: "
             f"{report.integration_text(settings['integration'])}. Data: fleet.parquet (one row per recording "
             "and speed), fleet.json; figure: fig-trend.png.")
    w.append("")
    for joint, recs in joints.items():
        w += [f"## {joint}", "", "Trend (recordings by date):", "",
              "| date | recording | speeds | largest velocity (mm/s) | at (rpm) | mean velocity (mm/s) | worst zone | "
              "change of largest |", "|---|---|---:|---:|---:|---:|:---:|---:|"]
        prev_max = None
        for r in recs:
            if r["error"]:
                w.append(f"| {r['date'] or '-'} | `{r['path']}` | failed | | | | | |")
                continue
            s = r["summary"]
            ch = "" if prev_max in (None, 0) or s["max_velocity_mm_s"] is None else \
                f"{(s['max_velocity_mm_s'] / prev_max - 1) * 100:+.1f} %"
            w.append(f"| {r['date'] or '-'} | `{r['path']}` | {s['n_speeds']} | {_fmt(s['max_velocity_mm_s'])} | "
                     f"{_fmt(s['max_velocity_speed_rpm'], 6)} | {_fmt(s['mean_velocity_mm_s'])} | "
                     f"{s['worst_zone'] or 'n/a'} | {ch} |")
            prev_max = s["max_velocity_mm_s"]
        w.append("")
        chs = changes(recs)
        zc = [c for c in chs if c["zone_changes"] or c["worst_zone_change"]]
        w.append("Zone changes:")
        w.append("")
        if not zc:
            w.append("- none")
        for c in zc:
            parts = [f"{sp:g} rpm {a}->{b}" for sp, a, b in c["zone_changes"]]
            wz = c["worst_zone_change"]
            head = f"worst zone {wz[0]} -> {wz[1]}; " if wz else ""
            w.append(f"- {c['rec']['date'] or '-'} `{c['rec']['path']}` (after {c['prev']['date'] or '-'}): {head}"
                     + ", ".join(parts))
        w.append("")
        top = sorted((c for c in chs if c["max_change"]), key=lambda c: -abs(c["max_change"][1]))[:N_CHANGED]
        w.append("Recordings that changed most (largest change of one speed's velocity RMS against the previous "
                 "recording):")
        w.append("")
        if not top:
            w.append("- none (fewer than two good recordings)")
        for c in top:
            sp, rel = c["max_change"]
            w.append(f"- {c['rec']['date'] or '-'} `{c['rec']['path']}`: {rel * 100:+.1f} % at {sp:g} rpm "
                     f"(after {c['prev']['date'] or '-'})")
        w.append("")
    w.append("## Failed recordings")
    w.append("")
    if not failed:
        w.append("- none")
    for r in failed:
        w.append(f"- `{r['path']}` ({r['joint']}, {r['date'] or '-'}): {r['error']}")
    w.append("")
    return "\n".join(w)


COLUMNS = ("joint", "date", "path", "format", "fs_hz", "speed_rpm", "rms_accel_g", "rms_velocity_mm_s", "rms_disp_mm",
           "zone", "n_rms_samples", "segments", "peak_f_hz", "peak_amp_g", "peak_order", "peak_integer_order",
           "worst_zone", "error")


def table(results: Sequence[dict[str, Any]]) -> Any:
    """fleet.parquet's table (pyarrow), one row per recording and speed; a failed recording is one row."""
    import pyarrow as pa

    cols: dict[str, list[Any]] = {c: [] for c in COLUMNS}
    for r in sorted(results, key=lambda r: (r["joint"], r["date"], r["path"])):
        rows = r.get("rows") or [None]
        for x in rows:
            for c in COLUMNS:
                if c in ("joint", "date", "path", "error"):
                    v = r[c]
                elif c in ("format", "fs_hz"):
                    v = r.get(c)
                elif c == "worst_zone":
                    v = (r.get("summary") or {}).get("worst_zone")
                else:
                    v = x.get(c) if x else None
                cols[c].append(v)
    types = {"joint": pa.string(), "date": pa.string(), "path": pa.string(), "format": pa.string(),
             "fs_hz": pa.float64(), "speed_rpm": pa.float64(), "rms_accel_g": pa.float64(),
             "rms_velocity_mm_s": pa.float64(), "rms_disp_mm": pa.float64(), "zone": pa.string(),
             "n_rms_samples": pa.int64(), "segments": pa.int32(), "peak_f_hz": pa.float64(), "peak_amp_g": pa.float64(),
             "peak_order": pa.float64(), "peak_integer_order": pa.int32(), "worst_zone": pa.string(),
             "error": pa.string()}
    return pa.table({c: pa.array(cols[c], type=types[c]) for c in COLUMNS})


def trend_figure(results: Sequence[dict[str, Any]], settings: dict[str, Any]) -> bytes:
    """The trend of each joint's worst velocity RMS as a PNG (bytes).

    Parameters
    ----------
    results : list of dict
        One per recording.
    settings : dict
        The chain and severity settings.
    """
    from haac.vib.figures import ZONE_COLORS, _figure, _png

    joints = {j: [r for r in rs if not r["error"] and r["summary"]["max_velocity_mm_s"] is not None]
              for j, rs in ordered(results).items()}
    lim = settings["severity"]["limits_mm_s"]
    fig = _figure(8.0, 4.5)
    ax = fig.subplots()
    vmax = max([r["summary"]["max_velocity_mm_s"] for rs in joints.values() for r in rs] + [lim[1]])
    top = max(1.25 * vmax, 1.1 * lim[1])
    edges = [0.0, *lim, max(top, lim[2] * 1.1)]
    for z, lo, hi in zip("ABCD", edges[:-1], edges[1:]):
        ax.axhspan(lo, hi, color=ZONE_COLORS[z], alpha=0.2, linewidth=0)
    labels = sorted({(r["date"], r["path"]) for rs in joints.values() for r in rs})
    pos = {k: i for i, k in enumerate(labels)}
    for j, rs in joints.items():
        ax.plot([pos[(r["date"], r["path"])] for r in rs], [r["summary"]["max_velocity_mm_s"] for r in rs],
                marker="o", label=j)
    ticks = [d or Path(p).stem for d, p in labels]
    step = max(1, len(ticks) // 12)
    ax.set_xticks(range(0, len(ticks), step))
    ax.set_xticklabels(ticks[::step], rotation=30, ha="right", fontsize=7)
    ax.set_ylim(0, top)
    ax.set_ylabel("largest velocity RMS over the speeds (mm/s)")
    ax.set_title(f"Velocity trend per joint (class {settings['severity']['class']} zones, band-limited)", fontsize=9)
    ax.grid(True, linewidth=0.5, alpha=0.5)
    if ax.lines:
        ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    return _png(fig)


def settings_of(cfg: ChainConfig, machine_class: str, zone_limits: tuple[float, ...] | None) -> dict[str, Any]:
    """The settings that go into the fleet's outputs.

    Parameters
    ----------
    cfg : haac.vib.chain.ChainConfig
        The chain.
    machine_class : str
        The severity class.
    zone_limits : str or None
        Zone limits given instead of the class's.
    """
    from haac.vib import severity

    sev = severity.limits_for(machine_class, zone_limits)
    return {"chain": cfg.as_dict(), "integration": cfg.integration, "severity": sev,
            "band": f"{cfg.highpass_hz:g} Hz to fs/2"}


def write(out: OutputDir, results: Sequence[dict[str, Any]], settings: dict[str, Any]) -> None:
    """Write the fleet's table (Parquet, CSV), summary and plots into `out`.

    Parameters
    ----------
    out : haac.outdir.OutputDir
        The output directory.
    results : list of dict
        One per recording.
    settings : dict
        The chain and severity settings.
    """
    import pyarrow.parquet as pq

    pq.write_table(table(results), str(out.file("fleet.parquet")), compression="zstd")
    doc = {"format": "haac-vib-fleet/1", "settings": settings,
           "recordings": [{k: v for k, v in r.items() if k != "rows"} for r in results]}
    out.file("fleet.json").write_text(json.dumps(doc, indent=2, allow_nan=False,
                                                 default=lambda o: None) + "\n", encoding="utf-8")
    out.file("summary.md").write_text(render_summary(results, settings), encoding="utf-8")
    out.file("fig-trend.png").write_bytes(trend_figure(results, settings))


def compile_pattern(text: str) -> re.Pattern[str]:
    """The regular expression of `text`; a bad one is a UsageError.

    Parameters
    ----------
    text : str
        The pattern.
    """
    try:
        p = re.compile(text)
    except re.error as e:
        raise UsageError(f"--pattern: not a regular expression: {e}") from None
    if "joint" not in p.groupindex:
        raise UsageError("--pattern needs a named group (?P<joint>...) (and optionally (?P<date>...))")
    return p


__all__ = ["Task", "analyse_one", "run", "write", "expand", "read_manifest", "label"]
