"""``haac vib``: vibration reports from accelerometer recordings (paper section IV)."""

import argparse
import math
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from haac.errors import UsageError, one_line

if TYPE_CHECKING:
    from haac.vib.chain import ChainConfig

DESCRIPTION = ("Vibration processing of the RV reducer's torsional acceleration. Sub-commands: "
               "'report' turns recordings into Table 2 / Fig. 11 style tables and a plot.")

REPORT_DESCRIPTION = """\
Read accelerometer recordings, split them into constant-speed segments and
compute per speed the RMS ("effective value") of the acceleration (g) and of
the displacement (mm) obtained by integration; then, per label, the mean and
variance of those per-speed RMS values across speeds, as in Table 2 of the
paper (variances in g^2 and mm^2).

Inputs (format from the extension, or --format):
  .csv      header, then columns t_s, accel_g, speed_rpm (any order; other
            columns ignored; t_s may be absent with --fs). Uniform sampling:
            the rate is inferred from t_s (or --fs, checked against t_s).
  .log      candump log ('(ts) iface 140#...'): AccelBatch frames decoded
            through the DBC, speeds from SegmentInfo frames; rate --fs or 800 Hz.
  .npy      structured array with fields t_s, accel_g, speed_rpm (fast path).
  .asc .blf .trc
            python-can's log formats (Vector ASC/BLF, PEAK TRC, can.LogReader),
            decoded through the DBC like a candump log.
  .mf4      MDF4 (asammdf): channels accel_g and speed_rpm with their master
            time, or raw CAN bus logging (CAN_DataFrame) decoded through the DBC.
  .parquet  columns t_s, accel_g, speed_rpm (pyarrow).

Chain per segment: drop --settle-s; linear detrend; zero-phase Butterworth
high-pass (--order, --highpass-hz; forward+backward); integrate to velocity
(mm/s) and displacement (trapezoid, high-pass before each integration and
after the last; by default the trapezoid's known loss x/tan(x) is removed
with the segment's spectrum: --integration); trim --edge-s at both ends;
RMS. Segments at 0 rpm are excluded.

Severity: the velocity RMS per speed and its zone A-D in the manner of ISO
10816-1 / 20816-1 (--machine-class, default I; --zone-limits), band-limited
to the chain's band (2-400 Hz at 800 Hz; the standard's is 10-1000 Hz).
Spectra: a Welch PSD per speed segment (Hann, --psd-resolution, 50 %
overlap), its largest peaks with frequency, amplitude and order
f / (rpm / 60), the fixed-frequency lines that are not orders (a resonance),
and a Campbell diagram.

Labels: each file's label is its name without extension, unless
--label NAME=FILE names it; files with the same --label are pooled (rows per
speed over all of them). Several labels appear side by side.

Paper comparison (--compare-paper): the paper's Table 2 next to the
computed numbers and the verdict of claim C7 (HAAC has a smaller variance
of acceleration and displacement than PD-AC). Which label is PD-AC/HAAC:
--paper-pdac/--paper-haac LABEL; else the controller named by a candump
log's SegmentInfo; else a label containing 'pdac' (or 'pd-ac', 'pd_ac') is
PD-AC and one containing 'haac' is HAAC, e.g. --label pdac=run1.csv
--label haac=run2.csv.

Outputs in --out DIR: table.md, table.csv (Table 2 per label), speeds.csv
(per speed), peaks.csv, psd.csv, table.json, report.html (one page, figures
inside), fig11.png, fig-severity.png, fig-psd.png, fig-campbell.png; all or
nothing. Bad input gives one line
'file:line: message' and exit status 2; a failure to write (disk full) one
line and exit status 1, and DIR keeps its previous files.

Hostile input: binary files (gzip, zip, PNG, NUL bytes, not UTF-8), a CSV
whose last line has no line end (cut off mid-row), |accel_g| > 1000 g or
speed_rpm > 100000 rpm (wrong units, raw counts) are errors. Warnings (on
stderr after the report is written, and in table.md/table.json): |accel_g|
beyond the +-2.048 g range of the drive's accelerometer (m/s^2 instead of
g?) and counted speeds whose rotation frequency rpm/60 is below
--highpass-hz (rad/s instead of rpm?). An acceleration in m/s^2 that stays
within +-2.048 is not detectable; nor is a CSV cut exactly at a line end
(unless its last segment becomes too short).
"""


FLEET_DESCRIPTION = """\
Analyse many recordings at once (say every joint of a cell, every day) with
the chain of 'haac vib report', one worker per recording: local processes
(--workers N, default the cores) or Dask (--scheduler local starts a
LocalCluster; --scheduler HOST:PORT uses a running 'dask scheduler' whose
workers have this package installed).

Joint and date of each recording: --manifest CSV (columns path, joint and
optionally date; paths relative to the manifest), else --pattern on the file
name (default: JOINT_DATE.ext such as j3_2026-12-01.csv), else the file name
is the joint. Directories among PATH are read for recordings (not recursive).

Outputs in --out DIR: fleet.parquet (one row per recording and speed with
acceleration, velocity, displacement, zone and the strongest peak; failed
recordings as one row with the error), fleet.json, summary.md (per joint the
velocity trend over the recordings, the zone changes, the recordings that
changed most, the failed recordings) and fig-trend.png. A recording that
fails to read is listed with its one-line error (also on stderr) and does
not stop the others; the exit status is 0 when the fleet was written.
"""


def _speed_range(text: str) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LO:HI in rpm, got {text!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo <= hi):
        raise argparse.ArgumentTypeError(f"expected 0 <= LO <= HI, got {text!r}")
    return (lo, hi)


def _edge(text: str) -> float | None:
    if text == "auto":
        return None
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds or 'auto', got {text!r}") from None
    return v


def _limits(text: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected three numbers AB,BC,CD in mm/s, got {text!r}") from None
    if len(vals) != 3 or not all(math.isfinite(v) and v > 0 for v in vals) or not vals[0] < vals[1] < vals[2]:
        raise argparse.ArgumentTypeError(f"expected three increasing positive numbers AB,BC,CD, got {text!r}")
    return vals


def _label(text: str) -> tuple[str, str]:
    name, sep, path = text.partition("=")
    if not sep or not name.strip() or not path:
        raise argparse.ArgumentTypeError(f"expected NAME=FILE, got {text!r}")
    return (name.strip(), path)


def _input_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--format", choices=["auto", "csv", "candump", "npy", "canlog", "mf4", "parquet"], default="auto",
                   help="input format of all files (default: from the extension / content)")
    p.add_argument("--fs", type=float, default=None, metavar="HZ",
                   help="sample rate; CSV/npy: checked against t_s (default: inferred from t_s); "
                        "candump: default 800 Hz (the DBC's AccelBatch rate)")
    p.add_argument("--dbc", default=None, metavar="PATH", help="CAN database for bus logs "
                   "(default: firmware/proto/haac.dbc of this source tree)")


def _chain_options(p: argparse.ArgumentParser) -> argparse._ArgumentGroup:
    g = p.add_argument_group("signal chain")
    g.add_argument("--highpass-hz", type=float, default=2.0, metavar="HZ",
                   help="Butterworth high-pass cutoff per pass (default 2 Hz; 300 rpm = 5 Hz)")
    g.add_argument("--order", type=int, default=4, help="Butterworth order per pass (default 4; zero-phase doubles it)")
    g.add_argument("--integration", choices=["corrected", "trapezoid", "spectral"], default="corrected",
                   help="corrected (default: the trapezoid chain with its known loss x/tan(x), x = pi f/fs, "
                        "removed per segment over the segment's spectrum), trapezoid (as is: -2.9%% displacement "
                        "at 53 Hz, 800 Hz) or spectral (divide the spectrum by j 2 pi f; exact, slow)")
    g.add_argument("--settle-s", type=float, default=1.0, metavar="S",
                   help="dropped at the start of each segment (default 1 s)")
    g.add_argument("--edge-s", type=_edge, default=None, metavar="S|auto",
                   help="filter edge trimmed at both ends of a segment and used as window overlap "
                        "(default auto = 1.5 * order / highpass = 3 s)")
    g.add_argument("--min-rms-s", type=float, default=2.0, metavar="S",
                   help="shortest RMS time a segment must leave after settle and edges (default 2 s)")
    g.add_argument("--block-s", type=float, default=None, metavar="S",
                   help="RMS block per processing window (default 524288 samples = 655 s at 800 Hz); "
                        "bounds the memory")
    g.add_argument("--check-spectrum", action="store_true",
                   help="add band-limited RMS from the spectrum (Parseval) per speed as a cross-check")
    g.add_argument("--psd-resolution", type=float, default=0.5, metavar="HZ",
                   help="Welch spectra: segments of the shortest power of two with fs/n <= HZ (default 0.5 Hz: "
                        "2048 samples = 0.39 Hz at 800 Hz), Hann, 50%% overlap")
    z = p.add_argument_group("severity")
    z.add_argument("--machine-class", choices=["I", "II", "III", "IV"], default="I",
                   help="zone boundaries of ISO 10816-1 Annex B: I small machines up to 15 kW (default: the "
                        "joint's ~1 kW servo; A/B 0.71, B/C 1.8, C/D 4.5 mm/s), II 15-75 kW, III large rigid, "
                        "IV large soft foundations")
    z.add_argument("--zone-limits", type=_limits, default=None, metavar="AB,BC,CD",
                   help="explicit zone boundaries in mm/s RMS (another part of the standard, a site rule); "
                        "overrides --machine-class")
    s = p.add_argument_group("speeds and statistics")
    s.add_argument("--speed-step", type=float, default=0.1, metavar="RPM",
                   help="speeds are rounded to this step before splitting segments (default 0.1 rpm)")
    s.add_argument("--speed-range", type=_speed_range, default=None, metavar="LO:HI",
                   help="only segments with LO <= speed <= HI rpm count (default: all but 0 rpm)")
    s.add_argument("--short-segments", choices=["error", "skip"], default="error",
                   help="a segment too short for the filter: reject the file (default) or skip it "
                        "(listed as excluded)")
    return s


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The subcommands of ``haac vib`` (report, fleet, validate) and their options.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser.
    """
    sub = parser.add_subparsers(dest="vib_command", metavar="SUBCOMMAND", parser_class=type(parser))
    p = sub.add_parser("report", help="Table 2 / Fig. 11 style report from recordings",
                       description=REPORT_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("files", nargs="*", metavar="FILE",
                   help="recordings (.csv, candump .log, .npy, .asc/.blf/.trc, .mf4, .parquet)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created; files replaced)")
    p.add_argument("--label", action="append", default=[], type=_label, metavar="NAME=FILE",
                   help="label of FILE (default: its name without extension); repeatable; FILE is added if "
                        "not among FILES")
    _input_options(p)
    s = _chain_options(p)
    s.add_argument("--ddof", type=int, choices=[0, 1], default=1,
                   help="variance across speeds divides by n - ddof (default 1: sample variance, MATLAB var)")
    c = p.add_argument_group("paper")
    c.add_argument("--compare-paper", action="store_true",
                   help="add the paper's Table 2 and the verdict of claim C7")
    c.add_argument("--paper-pdac", metavar="LABEL", help="the label that is PD-AC (see above)")
    c.add_argument("--paper-haac", metavar="LABEL", help="the label that is HAAC")
    p.add_argument("--no-plot", action="store_true", help="no figures (report.html has the tables only)")
    p.add_argument("--quiet", action="store_true", help="no progress and no summary on stdout")
    p.set_defaults(_vib_run=run_report)
    f = sub.add_parser("fleet", help="many recordings (joints x days): fleet.parquet, trends, zone changes",
                       description=FLEET_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    f.add_argument("paths", nargs="*", metavar="PATH", help="recordings, or directories of recordings")
    f.add_argument("--out", required=True, metavar="DIR", help="output directory (created; files replaced)")
    f.add_argument("--manifest", metavar="CSV", help="recordings and labels: columns path, joint[, date]")
    f.add_argument("--pattern", metavar="REGEX", default=None,
                   help="joint and date from the file name: named groups (?P<joint>...) and (?P<date>...) "
                        "(default: JOINT_DATE.ext, e.g. j3_2026-12-01.csv)")
    f.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes (default: the cores); with --scheduler local, the LocalCluster's")
    f.add_argument("--scheduler", metavar="ADDRESS|local", default=None,
                   help="run on Dask: 'local' starts a LocalCluster, an address (HOST:PORT) names a running "
                        "scheduler (default: a local process pool)")
    f.add_argument("--quiet", action="store_true", help="no progress and no summary on stdout")
    _input_options(f)
    _chain_options(f)
    f.set_defaults(_vib_run=run_fleet)
    v = sub.add_parser("validate", help="the chain against analytic sines, per speed (velocity, displacement bias)",
                       description="Synthetic sines at the first and second order of every speed 300-1600 rpm "
                                   "(with drift, without noise) through the report's chain: velocity against "
                                   "v = a g0 / (2 pi f), displacement before (trapezoid) and after (corrected) "
                                   "and with the spectral integrator. Writes validation.md and validation.json.")
    v.add_argument("--out", metavar="DIR", help="output directory (validation.md, validation.json)")
    v.add_argument("--docs", metavar="FILE", help="also replace the generated block of FILE (docs/vibration.md)")
    v.set_defaults(_vib_run=run_validate)
    parser.set_defaults(_vib_parser=parser)


def run(args: argparse.Namespace) -> int:
    """Run the ``haac vib`` subcommand the command line names (its help without one).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    fn = getattr(args, "_vib_run", None)
    if fn is None:
        args._vib_parser.print_help(sys.stderr)
        return 2
    return fn(args)


def _files_and_labels(args: argparse.Namespace) -> list[tuple[str, str]]:
    """[(label, path)] in command-line order; explicit labels may pool files."""
    order: list[list[str | None]] = []
    seen: dict[str, int] = {}
    for f in args.files:
        key = os.path.realpath(f)
        if key in seen:
            raise UsageError(f"{f}: given twice")
        seen[key] = len(order)
        order.append([None, f])
    for name, f in args.label:
        key = os.path.realpath(f)
        if key in seen:
            i = seen[key]
            if order[i][0] is not None and order[i][0] != name:
                raise UsageError(f"{f}: two labels ({order[i][0]}, {name})")
            order[i][0] = name
        else:
            seen[key] = len(order)
            order.append([name, f])
    if not order:
        raise UsageError("no input files")
    explicit = {name for name, _ in args.label}
    out: list[tuple[str, str]] = []
    stems: dict[str, str] = {}
    for name, f in order:
        assert f is not None
        if name is None:
            name = Path(f).stem
            if name in explicit:
                raise UsageError(f"{f}: its default label {name!r} is also given with --label; label it explicitly")
            if name in stems:
                raise UsageError(f"{f} and {stems[name]} would both be labelled {name!r}: use --label NAME=FILE")
            stems[name] = f
        out.append((name, f))
    return out


def _template(args: argparse.Namespace) -> "ChainConfig":
    from haac.vib.chain import ChainConfig

    if not (math.isfinite(args.speed_step) and 1e-6 <= args.speed_step <= 1000):
        raise UsageError(f"--speed-step must be in 1e-06..1000 rpm, got {args.speed_step:g}")
    if args.fs is not None and not (math.isfinite(args.fs) and args.fs > 0):
        raise UsageError(f"--fs must be > 0, got {args.fs:g}")
    template = ChainConfig(fs_hz=args.fs or 800.0, highpass_hz=args.highpass_hz, order=args.order,
                           integration=args.integration, edge_s=args.edge_s, settle_s=args.settle_s,
                           min_rms_s=args.min_rms_s, block_s=args.block_s, check_spectrum=args.check_spectrum,
                           psd_resolution_hz=args.psd_resolution)
    template.validate()
    return template


def run_report(args: argparse.Namespace) -> int:
    """``haac vib report``: Table 2 / Fig. 11 style report of recordings.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    from haac.outdir import OutputDir, check_writable_parent
    from haac.progress import Progress
    from haac.vib import kernels, report
    from haac.vib.chain import tune_allocator
    from haac.vib.recording import open_reader
    from haac.vib.segments import analyse

    pairs = _files_and_labels(args)
    template = _template(args)
    if (args.paper_pdac or args.paper_haac) and not args.compare_paper:
        raise UsageError("--paper-pdac/--paper-haac need --compare-paper")
    check_writable_parent(args.out)
    tune_allocator()
    kernels.warm(args.order)  # compiled code loaded (or compiled once) before the progress clock starts

    readers = [(label, open_reader(f, args.format, args.fs, args.speed_step, args.dbc)) for label, f in pairs]
    total = sum(r.size_bytes for _, r in readers)
    prog = Progress(total, "haac vib report", enabled=not args.quiet)
    done_before = 0
    labelled: dict[str, list[Any]] = {}
    try:
        for label, r in readers:
            base = done_before
            fr = analyse(r, template, speed_range=args.speed_range, short=args.short_segments,
                         progress=lambda b, base=base: prog.update(base + b))  # type: ignore[misc]
            done_before += r.size_bytes
            labelled.setdefault(label, []).append(fr)
    finally:
        prog.close()
    doc = report.build(labelled, template, ddof=args.ddof, speed_step_rpm=args.speed_step,
                       speed_range=args.speed_range, compare_paper=args.compare_paper,
                       paper_pdac=args.paper_pdac, paper_haac=args.paper_haac,
                       machine_class=args.machine_class, zone_limits=args.zone_limits)
    with OutputDir(args.out) as out:
        from haac.vib import output

        output.write(out, doc, with_plot=not args.no_plot)
    for w in doc.get("warnings", []):  # after the report is written: a failure stays one line
        print(f"haac vib: warning: {one_line(w)}", file=sys.stderr)
    if not args.quiet:
        _summary(doc, args.out)
    return 0


def run_fleet(args: argparse.Namespace) -> int:
    """``haac vib fleet``: many recordings, one summary per joint and trend plots.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    from haac.outdir import OutputDir, check_writable_parent
    from haac.progress import Progress
    from haac.vib import fleet

    template = _template(args)
    if args.manifest:
        if args.pattern:
            raise UsageError("--manifest and --pattern: give one of them")
        entries = fleet.read_manifest(args.manifest) + [(p, *fleet.label(p, fleet.compile_pattern(
            fleet.DEFAULT_PATTERN))) for p in fleet.expand(args.paths)]
    else:
        pattern = fleet.compile_pattern(args.pattern or fleet.DEFAULT_PATTERN)
        entries = [(p, *fleet.label(p, pattern)) for p in fleet.expand(args.paths)]
    if not entries:
        raise UsageError("no recordings (give PATH... or --manifest)")
    seen = {}
    for p, _, _ in entries:
        key = os.path.realpath(p)
        if key in seen:
            raise UsageError(f"{p}: given twice")
        seen[key] = p
    check_writable_parent(args.out)
    tasks = [fleet.Task(p, j, d, args.format, args.fs, args.speed_step, args.dbc, template, args.speed_range,
                        args.short_segments, args.machine_class, args.zone_limits) for p, j, d in entries]
    prog = Progress(len(tasks), "haac vib fleet", enabled=not args.quiet)
    try:
        results = fleet.run(tasks, workers=args.workers, scheduler=args.scheduler,
                            progress=lambda done, total: prog.update(done))
    finally:
        prog.close()
    settings = fleet.settings_of(template, args.machine_class, args.zone_limits)
    with OutputDir(args.out) as out:
        fleet.write(out, results, settings)
    failed = [r for r in results if r["error"]]
    for r in failed:
        print(f"haac vib fleet: failed: {r['error']}", file=sys.stderr)
    if not args.quiet:
        print(f"fleet: {len(results) - len(failed)} of {len(results)} recordings analysed"
              f"{f', {len(failed)} failed' if failed else ''} -> {args.out}/summary.md")
    return 0


def run_validate(args: argparse.Namespace) -> int:
    """``haac vib validate``: the chain against synthetic recordings of known RMS.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    from haac.outdir import OutputDir, check_writable_parent
    from haac.vib import kernels, validate

    if not args.out and not args.docs:
        raise UsageError("give --out DIR and/or --docs FILE")
    if args.out:
        check_writable_parent(args.out)
    kernels.warm()
    res = validate.run_all()
    md = validate.render_md(res)
    if args.out:
        with OutputDir(args.out) as out:
            validate.write(out, res)
    if args.docs:
        validate.replace_block(args.docs, md)
    print(next(line for line in md.splitlines() if line.startswith("Above 6 Hz")))
    return 0


def _summary(doc: dict[str, Any], out: str | Path) -> None:
    for lab, v in doc["labels"].items():
        s = v["summary"]
        if not s["n_speeds"]:
            print(f"{lab}: no speed counts")
            continue
        va = "n/a" if s["var_accel_g2"] is None else f"{s['var_accel_g2']:.4g}"
        vd = "n/a" if s["var_disp_mm2"] is None else f"{s['var_disp_mm2']:.4g}"
        print(f"{lab}: {s['n_speeds']} speeds {s['speed_min_rpm']:g}-{s['speed_max_rpm']:g} rpm, "
              f"mean accel {s['mean_accel_g']:.4g} g (var {va} g^2), mean disp {s['mean_disp_mm']:.4g} mm "
              f"(var {vd} mm^2)")
    if "paper" in doc:
        c = doc["paper"]["c7"]["computed"]
        print(f"claim C7: {c['status']}")
    print(f"report: {out}/table.md")
