"""haac ident: identify the joint with the drive (docs/identification.md)."""

from __future__ import annotations

import argparse
import re
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from haac.commands.common import positive_float
from haac.errors import HaacError, UsageError

if TYPE_CHECKING:
    from haac.ident.excitation import Limits
    from haac.ident.apply import Seed
    from haac.link.base import Link
    from haac.run.scenario import Scenario

NAME = "ident"
HELP = "identify the joint: dynamic parameters for HAAC's P-hat(0), the rig's frequency response"
DESCRIPTION = """Identify the joint with the drive (docs/identification.md).

dynamics: the drive runs an optimised Fourier-series excitation; P is estimated by weighted least
squares over the regressor rows (DIR/ident.json: p_hat, ci95, cond, residual_rms_nm; figures).
apply:    write P-hat to a drive as PHat0 with the projection box PMin/PMax around it, and store them.
frf:      the drive adds its chirp excitation to its torque while it holds the section IV rig on
          its ramp; the frequency response from the torque to the motor
          velocity and to the load acceleration (H1 and the reference-based estimator, coherence),
          the torsional mode and antiresonance and a two-mass fit (DIR/frf.json, frf.csv, bode.png)."""


def _floats(text: str, n: int, what: str, lo: float, hi: float) -> tuple:
    parts = text.split(",")
    if len(parts) == 1:
        parts = parts * n
    if len(parts) != n:
        raise UsageError(f"{what}: expected one value or {n} (one per joint), got {text!r}")
    return tuple(positive_float(lo, hi, what)(x) for x in parts)


def _ranges(text: str, n: int) -> tuple[tuple, tuple]:
    parts = text.split(",")
    if len(parts) == 1:
        parts = parts * n
    if len(parts) != n:
        raise UsageError(f"--q-range: expected LO:HI or {n} of them (one per joint), got {text!r}")
    lo, hi = [], []
    for p in parts:
        m = re.fullmatch(r"\s*([-+0-9.eE]+)\s*:\s*([-+0-9.eE]+)\s*", p)
        if not m:
            raise UsageError(f"--q-range: expected LO:HI in rad, got {p!r}")
        a, b = (positive_float(-1000, 1000, "--q-range")(x) for x in m.groups())
        if not a < b:
            raise UsageError(f"--q-range {p}: LO must be below HI")
        lo.append(a)
        hi.append(b)
    return tuple(lo), tuple(hi)


def _world_arguments(p: argparse.ArgumentParser) -> None:
    w = p.add_argument_group("the simulated world (SIL and the HIL plant)")
    w.add_argument("--plant-error-pct", default="0,0,0", metavar="P1,P2,P3",
                   help="errors of the plant's p1, p2, p3 in %% (the simulated arm has P (1 + P/100)), as the "
                        "robustness sweep perturbs it; a negative first value as --plant-error-pct=-10,0,0")
    w.add_argument("--q-noise", default="0", metavar="RAD", help="white noise on each measured q (std, default 0)")
    w.add_argument("--qdot-noise", default="0", metavar="RAD_S",
                   help="white noise on each measured q' (std, default 0)")
    w.add_argument("--seed", default="0", metavar="N", help="seed of the noise (default 0)")
    w.add_argument("--delay", action="store_true", help="one period of measurement delay")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``haac ident``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    sub = p.add_subparsers(dest="ident_what", metavar="dynamics|apply|seeded|frf", parser_class=type(p))
    d = sub.add_parser("dynamics", aliases=["dyn"], help="the dynamic parameters P from an optimised excitation",
                       description="Plan an excitation (a Fourier series per joint, its coefficients optimised for "
                       "the condition number of the stacked regressor, within the joint's limits), check it, let "
                       "the drive run it, and estimate P by weighted least squares. Writes DIR/ident.json, "
                       "ident.md, excitation.json, recording.csv, excitation.png and fit.png.")
    d.add_argument("--model", default="arm2", help="the drive's model (default arm2)")
    d.add_argument("--link", default="sil", choices=["sil", "can"],
                   help="sil: the drive in-process (default); can: the drive process on --can")
    d.add_argument("--can", default="vcan0", metavar="IFACE", help="CAN interface (default vcan0)")
    d.add_argument("--out", required=True, metavar="DIR", help="output directory")
    d.add_argument("--controller", default="haac", choices=["haac", "pdac"],
                   help="the law that tracks the excitation (default haac, P-hat(0) = 0)")
    d.add_argument("--numeric", default="float", choices=["float", "fixed"], help="numeric backend (default float)")
    d.add_argument("--rate", default="800", metavar="HZ", help="control rate (default 800)")
    e = d.add_argument_group("excitation")
    e.add_argument("--excitation", metavar="FILE", help="run this excitation (excitation.json or ident.json) "
                   "instead of optimising one")
    e.add_argument("--recording", metavar="CSV", help="estimate from this recording (a recording.csv of an earlier "
                   "run) instead of running the drive; the excitation is --excitation or the excitation.json beside it")
    e.add_argument("--fundamental-hz", default="0.2", metavar="F", help="fundamental of the series (default 0.2)")
    e.add_argument("--harmonics", default="5", metavar="L", help="harmonics per joint, 1..5 (default 5)")
    e.add_argument("--periods", default="4", metavar="N", help="periods the drive runs (default 4)")
    e.add_argument("--starts", default="4", metavar="N", help="random starts of the optimisation (default 4)")
    e.add_argument("--q-range", default="-1.2:1.2", metavar="LO:HI[,LO:HI]", help="position limits, rad "
                   "(default -1.2:1.2 per joint)")
    e.add_argument("--qdot-max", default=None, metavar="V[,V]", help="velocity limit, rad/s (default 2 pi)")
    e.add_argument("--qddot-max", default=None, metavar="A[,A]", help="acceleration limit, rad/s^2 (default 4 pi^2)")
    s = d.add_argument_group("estimator")
    s.add_argument("--cutoff-hz", default="5", metavar="HZ", help="zero-phase low-pass cut-off (default 5)")
    s.add_argument("--trim-s", default="1", metavar="S", help="seconds of data dropped at each end, the filter's "
                   "edges (default 1; a few / cut-off suffice, e.g. 0.25 at 10 Hz for a 1 s excitation)")
    s.add_argument("--velocity", default="position", choices=["position", "drive"],
                   help="q' from the filtered q differentiated (default) or the drive's q' filtered")
    s.add_argument("--ols", action="store_true", help="ordinary instead of weighted least squares")
    _world_arguments(d)
    d.add_argument("--no-plots", action="store_true", help="skip the figures")
    d.add_argument("--quiet", action="store_true", help="no progress output")

    a = sub.add_parser("apply", help="write P-hat to the drive as PHat0 with PMin/PMax around it, and store them",
                       description="Write ident.json's P-hat to the drive on --can (node N) as PHat0, the "
                       "projection box PMin/PMax = P-hat -/+ max(MARGIN % of |P-hat|, 3 x the 95 % half-width), "
                       "and store them (Command Store: loaded at the drive's next boot). The drive must be idle. "
                       "A later SelectController loads its preset's values again.")
    a.add_argument("ident_json", metavar="IDENT.JSON")
    a.add_argument("--node", type=int, default=1, metavar="N", help="the drive's node-ID (default 1)")
    a.add_argument("--can", default="vcan0", metavar="IFACE", help="CAN interface (default vcan0)")
    a.add_argument("--margin-pct", default="20", metavar="PCT", help="half-width of the box in %% of |P-hat| "
                   "(default 20)")
    a.add_argument("--no-store", action="store_true", help="write the parameters but do not store them")

    c = sub.add_parser("seeded", help="case 3 with HAAC and PD-AC seeded from ident.json against P-hat(0) = 0",
                       description="Run the paper's case 3 (disturbance (26), paper preset) in SIL with HAAC and PD-AC "
                       "from P-hat(0) = 0 and seeded from ident.json (PHat0 and the box PMin/PMax of haac ident "
                       "apply), both readings of eq. (9), and SM-AC once: settle time, peak torque and tracking "
                       "error side by side, claims C1-C3 for every start. Writes DIR/seeded.json, seeded.csv and "
                       "seeded.md.")
    c.add_argument("ident_json", metavar="IDENT.JSON")
    c.add_argument("--out", required=True, metavar="DIR", help="output directory")
    c.add_argument("--duration", default="10", metavar="S", help="seconds per run (default 10, the paper's)")
    c.add_argument("--margin-pct", default="20", metavar="PCT", help="the box's half-width as haac ident apply's "
                   "(default 20)")
    c.add_argument("--docs", metavar="FILE", help="also replace the generated block of FILE (e.g. "
                   "docs/identification.md) with the table")
    r = c.add_argument_group("robustness beyond the paper")
    r.add_argument("--robustness", action="store_true", help="instead, the robustness sweep of haac paper "
                   "--robustness (sweeps/robustness.toml) from P-hat(0) = 0, ident.json, ident.json with projection "
                   "and each sample's own plant with projection: faulted runs and the claims' fractions "
                   "(DIR/robustness-seeded.json, .csv, .md)")
    r.add_argument("--samples", default="100", metavar="N", help="its first N samples (default 100)")
    r.add_argument("--workers", default="1", metavar="N", help="processes (default 1)")
    c.add_argument("--quiet", action="store_true", help="no progress output")

    f = sub.add_parser("frf", help="the section IV rig's frequency response, its torsional mode and a two-mass fit",
                       description="While the drive holds the rig on its ramp, it adds its own excitation to its "
                       "torque at every control step: a periodic linear chirp (TrajSet ExcAmpNm, ExcPeriodSteps, "
                       "ExcLineLo, ExcLineHi), limited in amplitude and stopped on any fault. From the torque to the motor velocity (encoder) "
                       "and to the load acceleration (accelerometer): H1 = S_uy/S_uu and the reference-based "
                       "G = S_ry/S_ru (unbiased in closed loop), coherence; the mode and antiresonance picked from "
                       "G and a two-mass fit. Writes DIR/frf.json (modes_hz, antimodes_hz, damping, fit), frf.csv "
                       "and bode.png.")
    f.add_argument("--model", default="rig1", help="the drive's model (only rig1)")
    f.add_argument("--link", default="sil", choices=["sil", "can"],
                   help="sil: the drive in-process (default); can: the drive process on --can")
    f.add_argument("--can", default="vcan0", metavar="IFACE", help="CAN interface (default vcan0)")
    f.add_argument("--out", required=True, metavar="DIR", help="output directory")
    f.add_argument("--controller", default="pdac", choices=["pdac", "haac"],
                   help="the law that holds the rig (default pdac)")
    f.add_argument("--rig-param", action="append", metavar="NAME=VALUE",
                   help="change a rig parameter (haac rig params lists them); repeatable")
    f.add_argument("--band", default="1:120", metavar="LO:HI", help="the chirp's band, Hz (default 1:120)")
    f.add_argument("--peak-nm", default="60", metavar="NM", help="the chirp's amplitude (default 60 N m)")
    f.add_argument("--period-s", default="4", metavar="S",
                   help="the chirp's period, the frequency resolution's inverse (default 4 s)")
    f.add_argument("--periods", default="6", metavar="N", help="periods averaged, after one of transient (default 6)")
    f.add_argument("--rpm", default="300", metavar="RPM", help="the motor speed the drive holds (default 300)")
    f.add_argument("--no-plots", action="store_true", help="skip the figure")
    f.add_argument("--quiet", action="store_true", help="no progress output")



def _limits(args: argparse.Namespace, model: str) -> Limits:
    from haac.ident import excitation as exmod
    n = 2 if model.startswith("arm2") else 1
    base = exmod.default_limits(model)
    lo, hi = _ranges(args.q_range, n)
    v = _floats(args.qdot_max, n, "--qdot-max", 1e-3, 1000) if args.qdot_max else base.qdot_max_rad_s
    acc = _floats(args.qddot_max, n, "--qddot-max", 1e-3, 20000) if args.qddot_max else base.qddot_max_rad_s2
    return exmod.Limits(lo, hi, v, acc)


def _int(text: str, lo: int, hi: int, what: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise UsageError(f"{what}: not an integer: {text!r}") from None
    if not lo <= v <= hi:
        raise UsageError(f"{what}: {v} is outside {lo}..{hi}")
    return v


def world_from_args(args: argparse.Namespace, model: str, duration_s: float, controller: str = "haac",
                    rate_hz: float = 800.0, numeric: str = "float") -> Scenario:
    """The simulated world of the options (--plant-error-pct, noise, seed, delay) as a Scenario.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (the world's options).
    model : str
        The drive's model (a key of haac.plant.PLANTS).
    duration_s : float
        Length of the run.
    controller : str
        The controller the drive runs.
    rate_hz : float
        The control rate.
    numeric : str
        The numeric backend (``float`` or ``fixed``).
    """
    from haac.ident import dynamics
    from haac.plant.arm2 import P_TRUE, is_arm

    parts = args.plant_error_pct.split(",")
    if len(parts) != 3:
        raise UsageError(f"--plant-error-pct: expected three percentages P1,P2,P3, got {args.plant_error_pct!r}")
    pe = tuple(positive_float(-90.0, 900.0, "--plant-error-pct")(x) for x in parts)
    if not is_arm(tuple(p * (1 + e / 100) for p, e in zip(P_TRUE, pe))):
        raise UsageError(f"--plant-error-pct {args.plant_error_pct}: p3^2 >= p1 p2, no arm has these parameters")
    qn = positive_float(0.0, 1.0, "--q-noise")(args.q_noise)
    vn = positive_float(0.0, 100.0, "--qdot-noise")(args.qdot_noise)
    seed = _int(args.seed, 0, 2 ** 63 - 1, "--seed")
    return dynamics.world(model, controller, rate_hz, numeric, duration_s, pe, qn, vn, seed, args.delay)


def run_dynamics(args: argparse.Namespace) -> int:
    """``haac ident dynamics``."""
    from haac.ident import dynamics, estimate, excitation as exmod, model as modelmod
    from haac.outdir import OutputDir, check_writable_parent

    info = modelmod.model_info(args.model, dynamics.MODELS)
    rate = positive_float(800.0, 10000.0, "--rate")(args.rate)
    limits = _limits(args, info.name)
    settings = estimate.Settings(cutoff_hz=positive_float(0.1, 100.0, "--cutoff-hz")(args.cutoff_hz),
                                 trim_s=positive_float(0.0, 60.0, "--trim-s")(args.trim_s),
                                 weighted=not args.ols, velocity=args.velocity)
    if settings.cutoff_hz >= rate / 2:
        raise UsageError(f"--cutoff-hz {settings.cutoff_hz:g}: below the Nyquist frequency {rate / 2:g} Hz")
    log = (lambda s: None) if args.quiet else print
    if args.recording and not args.excitation:
        args.excitation = str(Path(args.recording).with_name("excitation.json"))
    if args.excitation:
        exc = dynamics.load_excitation(args.excitation)
        if args.periods != "4":
            exc.periods = _int(args.periods, 1, 1000, "--periods")
    else:
        f = positive_float(0.001, 100.0, "--fundamental-hz")(args.fundamental_hz)
        L = _int(args.harmonics, 1, exmod.HARMONICS_MAX, "--harmonics")
        periods = _int(args.periods, 1, 1000, "--periods")
        starts = _int(args.starts, 1, 100, "--starts")
        dynamics.check_length(periods / f, info.name, settings, 1.0 / rate)  # before the optimisation's seconds
        log(f"ident: optimising the excitation ({L} harmonics of {f:g} Hz within the limits)")
        exc = exmod.optimize(info.name, limits, f, L, periods, starts=starts)
    rec = None
    if args.recording:
        from haac.ident import record
        rec = record.load_recording(args.recording)
        if rec.q_rad.shape[1] != info.n:
            raise UsageError(f"--recording {args.recording}: {rec.q_rad.shape[1]} joints, model {info.name} {info.n}")
        rate = 1.0 / rec.h
    sc = world_from_args(args, info.name, exc.duration_s, args.controller, rate, args.numeric)
    dynamics.check(exc, limits, info.name, settings, sc.h)   # before anything moves
    if rec is None and args.link == "can":
        from haac.link.can import check_can_interface
        check_can_interface(args.can)
    check_writable_parent(args.out)
    log(f"ident: excitation of {exc.duration_s:g} s ({exc.periods} periods of {exc.period_s:g} s), planned cond "
        f"{exmod.condition(exc, info.name):.3g}; the drive runs it ({args.link})")
    with OutputDir(args.out) as out:
        if rec is not None:
            log(f"ident: estimating from {args.recording} ({len(rec.tau_nm)} steps of {rec.h * 1e3:g} ms)")
        elif args.link == "sil":
            rec = dynamics.run_sil(exc, sc, limits, progress=not args.quiet)
        else:
            rec = dynamics.run_can(exc, sc, limits, args.can, out, progress=not args.quiet)
        est = estimate.identify(rec, info.name, settings)
        res = dynamics.result(info.name, exc, limits, sc, rec, est, settings)
        dynamics.write(out, res, rec, est, exc, plots=not args.no_plots)
    if not args.quiet:
        for j, name in enumerate(res["params"]):
            lo, hi = res["ci95"][j]
            log(f"  {name} = {res['p_hat'][j]:.4f} [{lo:.4f}, {hi:.4f}] {res['units'][j]}")
        log(f"  cond {res['cond']:.3g}, residual RMS {', '.join(f'{x:.3g}' for x in res['residual_rms_nm'])} N m, "
            f"D positive definite over the workspace: {res['consistency']['positive_definite_workspace']} -> "
            f"{args.out}/ident.json")
    if not res["consistency"]["positive_definite_workspace"]:
        raise HaacError("the estimate is not physically consistent: D(q; P-hat) is not positive definite over the "
                        "workspace (see ident.json)")
    return 0


def run_apply(args: argparse.Namespace) -> int:
    """``haac ident apply``."""
    from haac.ident import apply as applymod

    res = applymod.read_ident(args.ident_json)
    margin = positive_float(0.0, 1000.0, "--margin-pct")(args.margin_pct)
    s = applymod.seed(res, margin, args.ident_json)
    from haac.proto import layout
    try:
        layout.check_node(args.node)
    except ValueError as e:
        raise UsageError(f"--node: {e}") from None
    import can

    from haac.drive import Drive
    from haac.link.can import check_can_interface

    check_can_interface(args.can)
    bus = can.Bus(interface="socketcan", channel=args.can)
    try:
        drive = Drive(bus, node=args.node)
        seq = applymod.write(drive, s, store=not args.no_store)
        from haac.drive.device import DriveError
        try:
            back = applymod.read(drive, len(s.p_hat0))
        except DriveError as e:
            raise HaacError(f"node {args.node}: {e}") from None
    finally:
        bus.shutdown()
    print(f"node {args.node}: " + "; ".join(f"{name} = {', '.join(f'{x:.5g}' for x in back[name])}"
                                             for name in applymod.NAMES)
          + ("" if seq is None else f"; stored (record {seq})"))
    return 0


def run_seeded(args: argparse.Namespace) -> int:
    """``haac ident seeded``."""
    from haac.ident import apply as applymod, seeded
    from haac.outdir import OutputDir, check_writable_parent
    from haac.sim.output import write_json

    s = applymod.seed(applymod.read_ident(args.ident_json),
                      positive_float(0.0, 1000.0, "--margin-pct")(args.margin_pct), args.ident_json)
    duration = positive_float(1.0, 600.0, "--duration")(args.duration)
    if args.docs and not Path(args.docs).is_file():
        raise UsageError(f"--docs {args.docs}: no such file")
    check_writable_parent(args.out)
    log = (lambda m: None) if args.quiet else print
    if args.robustness:
        return _run_seeded_robustness(args, s, log)
    runs = seeded.run_all(s, duration, log=log)
    verdicts = seeded.judge(runs)
    cmd = f"haac ident seeded {args.ident_json} --out DIR" + ("" if duration == 10.0 else f" --duration {duration:g}")
    if args.margin_pct != "20":
        cmd += f" --margin-pct {args.margin_pct}"
    md = seeded.markdown(s, runs, verdicts, cmd + (f" --docs {args.docs}" if args.docs else ""))
    table = seeded.rows(runs)
    with OutputDir(args.out) as out:
        write_json(out.file("seeded.json"), {"seed": s.as_dict(), "ident_json": str(args.ident_json),
                                             "runs": runs, "claims": verdicts, "rows": table})
        Path(out.file("seeded.csv")).write_text(seeded.to_csv(table))
        Path(out.file("seeded.md")).write_text(md)
    if args.docs:
        doc = Path(args.docs)
        doc.write_text(seeded.replace_block(doc.read_text(), md))
    for k, v in verdicts.items():
        log(f"  {k}: " + ", ".join(f"{c} {'holds' if v[c]['holds'] else 'does not hold'}" for c in seeded.CLAIMS))
    log(f"report: {Path(args.out) / 'seeded.md'}")
    return 0


def _run_seeded_robustness(args: argparse.Namespace, s: Seed, log: Callable[[str], None]) -> int:
    import csv
    import time

    from haac.ident import seeded
    from haac.outdir import OutputDir
    from haac.sim.output import write_json

    samples = _int(args.samples, 1, 300, "--samples")
    workers = _int(args.workers, 1, 64, "--workers")
    t0 = time.perf_counter()
    rows = seeded.robustness(s, samples, workers, log=log)
    wall = time.perf_counter() - t0
    summary = seeded.robustness_summary(rows)
    cmd = f"haac ident seeded {args.ident_json} --robustness --samples {samples} --out DIR" + \
        (f" --docs {args.docs}" if args.docs else "")
    md = seeded.robustness_markdown(summary, samples, cmd)
    with OutputDir(args.out) as out:
        write_json(out.file("robustness-seeded.json"), {"seed": s.as_dict(), "samples": samples,
                                                        "wall_time_s": wall, "starts": summary})
        flat = [r for st in rows for r in rows[st] if r["start"] in (st, "*")]
        keys = sorted({k for r in flat for k in r})
        with open(out.file("robustness-seeded.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=keys, lineterminator="\n")
            w.writeheader()
            seen = set()
            for r in flat:
                key = (r["start"], r["sample"], r["controller"], r["disturbance"], r.get("adapt"))
                if key not in seen:
                    seen.add(key)
                    w.writerow(r)
        Path(out.file("robustness-seeded.md")).write_text(md)
    if args.docs:
        doc = Path(args.docs)
        doc.write_text(seeded.replace_between(doc.read_text(), seeded.ROB_BEGIN, seeded.ROB_END, md))
    log(md)
    log(f"{sum(len(v) for v in rows.values())} rows in {wall:.0f} s -> {Path(args.out) / 'robustness-seeded.md'}")
    return 0


def run_frf(args: argparse.Namespace) -> int:
    """``haac ident frf``."""
    from haac.ident.frf import identify, rig_params, write
    from haac.outdir import OutputDir, check_writable_parent

    if args.model != "rig1":
        from haac.ident.model import model_info
        model_info(args.model, ("rig1",))
    p = rig_params(args.rig_param)
    band = args.band.split(":")
    if len(band) != 2:
        raise UsageError(f"--band: expected LO:HI in Hz, got {args.band!r}")
    lo, hi = (positive_float(0.01, 399.0, "--band")(x) for x in band)
    if not lo < hi:
        raise UsageError("--band: LO must be below HI")
    peak = positive_float(0.1, 400.0, "--peak-nm")(args.peak_nm)
    period = positive_float(0.5, 60.0, "--period-s")(args.period_s)
    periods = int(positive_float(1, 1000, "--periods")(args.periods))
    rpm = positive_float(1.0, 6000.0, "--rpm")(args.rpm)
    if args.link == "can":
        from haac.link.can import check_can_interface
        check_can_interface(args.can)
    check_writable_parent(args.out)
    log = (lambda s: None) if args.quiet else print
    with OutputDir(args.out) as out:
        if args.link == "sil":
            from haac.link import SilLink
            res, est = identify(p, SilLink, args.controller, rpm, period, periods, (lo, hi), peak,
                                progress=not args.quiet)
        else:
            from haac.hil.firmware import on_firmware

            def go(link: Link) -> tuple[dict[str, Any], dict[str, Any]]:
                return identify(p, lambda sc: link, args.controller, rpm, period, periods, (lo, hi), peak,
                                progress=not args.quiet)
            (res, est), _ = on_firmware(args.can, out, go, controller=args.controller, numeric="float",
                                        preset="paper", rate_hz=800.0, model="rig1", comm_timeout=10,
                                        comm_timeout_wall=4000)
        res["run"]["link"] = args.link
        write(out, res, est, plots=not args.no_plots)
    ft, tr = res["fit"], res["rig"]
    log(f"  torsional mode {ft['mode_hz']:.3f} Hz (rig model {tr['mode_hz']:.3f}, {res['error_pct']['mode_hz']:+.2f} %), "
        f"antiresonance {ft['antimode_hz']:.3f} Hz ({tr['antimode_hz']:.3f}), damping {ft['damping_ratio']:.4f} "
        f"({tr['damping_ratio']:.4f})")
    log(f"  fit: J1 {ft['j1_kgm2']:.4g}, J2 {ft['j2_kgm2']:.4g} kg m^2, k {ft['k_nm_per_rad']:.4g} N m/rad -> "
        f"{Path(args.out) / 'frf.json'}")
    return 0


def run(args: argparse.Namespace) -> int:
    """``haac ident``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        The exit status.
    """
    what = getattr(args, "ident_what", None)
    if what in ("dynamics", "dyn"):
        return run_dynamics(args)
    if what == "apply":
        return run_apply(args)
    if what == "seeded":
        return run_seeded(args)
    if what == "frf":
        return run_frf(args)
    raise UsageError("expected a subcommand: dynamics, apply, seeded or frf (haac ident --help)")
