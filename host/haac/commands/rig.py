"""``haac rig``: the section IV test rig's parameters and its calibration."""

import argparse
import json
from pathlib import Path

from haac.errors import HaacError, UsageError
from haac.outdir import OutputDir, check_writable_parent

DESCRIPTION = ("The simulated joint test rig of section IV (docs/rig.md). 'params' prints its parameters with "
               "units and sources (the table of docs/rig.md); 'calibrate' fits the free excitation amplitudes to "
               "PD-AC's row of Table 2, checks that the shipped defaults are that fit, predicts HAAC's row and "
               "decides claim C7.")

CALIBRATE_DESCRIPTION = """Fit the rig's free excitation amplitudes (transmission error, torque ripple,
position-dependent friction) so that PD-AC's row of Table 2 (mean and variance of the per-speed RMS
acceleration and displacement over 300-1600 rpm) comes within 25 % of the paper's; every four of the
candidates are fitted by superposition of PD-AC runs, the sensible fits kept, the one with the
smallest amplitudes chosen. Then full runs of the shipped parameters (RigParams' defaults):
PD-AC 300-1600 rpm and HAAC 600-1600 rpm through the vibration report, HAAC's row as a prediction,
and claim C7 decided three ways (the paper's ranges, the common speeds, per speed).

--ensemble evaluates every sensible calibration, --sensitivity scales each calibrated (and a few
chosen) parameters by 0.5 and 1.5; each costs full runs of both controllers (minutes).

Writes DIR/calibration.md and DIR/calibration.json; --docs FILE replaces the generated C7 part of
FILE (docs/results.md). Exit status 1 with --check when the shipped defaults are not the fit or
PD-AC's full run is not within the tolerance."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``haac rig`` (params, calibrate) on parser `p`."""
    sub = p.add_subparsers(dest="rig_what", metavar="{params,calibrate}", parser_class=type(p))
    pp = sub.add_parser("params", help="print the rig's parameters, units and sources",
                        description="Print the rig's parameters (RigParams) with units and sources: a Markdown "
                        "table (the one in docs/rig.md) or JSON.")
    pp.add_argument("--json", action="store_true", help="JSON instead of Markdown")
    c = sub.add_parser("calibrate", help="fit the excitation amplitudes to PD-AC's Table 2 row; predict HAAC's; C7",
                       description=CALIBRATE_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    c.add_argument("--out", required=True, metavar="DIR", help="output directory")
    c.add_argument("--ensemble", action="store_true", help="also evaluate every sensible calibration")
    c.add_argument("--sensitivity", action="store_true", help="also the +-50 %% sweep of the parameters")
    c.add_argument("--docs", metavar="FILE", help="replace the generated C7 part of FILE (e.g. docs/results.md)")
    c.add_argument("--check", action="store_true",
                   help="exit 1 unless the shipped defaults are the fit and PD-AC is within the tolerance")
    c.add_argument("--quiet", action="store_true", help="no progress output")


def run(args: argparse.Namespace) -> int:
    """Run ``haac rig`` with the parsed `args`; returns the exit status."""
    what = getattr(args, "rig_what", None)
    if what == "params":
        return _params(args)
    if what == "calibrate":
        return _calibrate(args)
    raise UsageError("expected a sub-command: params or calibrate (see haac rig --help)")


def _params(args: argparse.Namespace) -> int:
    from dataclasses import fields

    from haac import calibration
    from haac.plant.rig import RigParams

    if args.json:
        p = RigParams()
        print(json.dumps({f.name: dict(f.metadata, value=getattr(p, f.name)) for f in fields(RigParams)}, indent=2))
    else:
        print(calibration.params_table_md(), end="")
    return 0


def _calibrate(args: argparse.Namespace) -> int:
    from haac import calibration
    from haac.progress import Progress

    check_writable_parent(args.out)
    if args.docs is not None and not Path(args.docs).is_file():
        raise UsageError(f"--docs {args.docs}: no such file")
    total = calibration.runs_needed(args.ensemble, args.sensitivity)
    bar = Progress(total, "rig calibrate (runs)", enabled=not args.quiet, delay_s=0.0)
    done = [0]

    def step() -> None:
        done[0] += 1
        bar.update(done[0])

    def plan(n: int) -> None:
        bar.total = n

    try:
        doc = calibration.calibrate(with_ensemble=args.ensemble, with_sensitivity=args.sensitivity, progress=step,
                                    plan=plan)
        bar.update(bar.total)
    finally:
        bar.close()
    md = calibration.render_md(doc)
    with OutputDir(args.out) as out:
        out.file("calibration.md").write_text(md, encoding="utf-8")
        out.file("calibration.json").write_text(_json(doc), encoding="utf-8")
    if args.docs:
        path = Path(args.docs)
        text = calibration.replace_docs_block(path.read_text(encoding="utf-8"), calibration.render_docs_block(doc))
        tmp = path.with_name(f".{path.name}.tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    ev = doc["evaluation"]
    if not args.quiet:
        ch = doc["chosen"]
        print("fit: " + (", ".join(f"{k} = {v:.4g}" for k, v in ch["theta"].items()) if ch else "none sensible")
              + f"; shipped defaults {'agree' if doc['shipped_agrees'] else 'DIFFER'}")
        for role, title in (("pdac", "PD-AC calibrated"), ("haac", "HAAC predicted")):
            r, q = ev[role], ev[f"{role}_ratios"]
            print(f"{title}: mean accel {r['mean_accel_g']:.4g} g ({q['mean_accel_g']:.3f}), var accel "
                  f"{r['var_accel_g2']:.4g} g^2 ({q['var_accel_g2']:.3f}), mean disp {r['mean_disp_mm']:.4g} mm "
                  f"({q['mean_disp_mm']:.3f}), var disp {r['var_disp_mm2']:.4g} mm^2 ({q['var_disp_mm2']:.3f})"
                  " (ratio to the paper)")
        v = ev["verdicts"]
        print(f"claim C7: paper ranges {v['paper_ranges']}, common speeds {v['common_speeds']}, "
              f"per speed {v['per_speed']}")
        if "deciding" in doc:
            print(calibration.deciding_text(doc["deciding"]))
        print(f"report: {Path(args.out) / 'calibration.md'}")
    if args.check:
        if not doc["shipped_agrees"]:
            raise HaacError("the shipped rig defaults are not this calibration (see calibration.md)")
        if not ev["pdac_within"]:
            raise HaacError("PD-AC's full run is not within the tolerance of the paper's row (see calibration.md)")
    return 0


def _json(doc: object) -> str:
    import math

    def clean(o: object) -> object:
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        if isinstance(o, float):
            return o if math.isfinite(o) else None
        return o

    return json.dumps(clean(doc), indent=2, allow_nan=False) + "\n"
