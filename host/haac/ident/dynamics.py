"""``haac ident dynamics``: plan the excitation, check it, let the drive run it, estimate P.

Everything that can be refused is refused before the drive moves (`check`): an excitation
outside the joint's limits, one that does not start at rest, one whose regressor cannot
determine P (too short, too few harmonics).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from haac.errors import UsageError
from haac.ident import estimate as estmod
from haac.ident import excitation as exmod
from haac.ident import model as modelmod
from haac.ident import record
from haac.plant.arm2 import plant_p
from haac.proto import frames
from haac.run.scenario import Scenario

MODELS = ("arm2", "arm2-printed")  # what ident dynamics identifies (the rig: ident frf)


def planned_rows(exc: exmod.Excitation, model: str, s: estmod.Settings, h: float) -> np.ndarray:
    """The regressor rows the estimator will keep, of the desired motion: (K, n, m).

    Parameters
    ----------
    exc : Excitation
        The planned excitation.
    model : str
        The drive's model.
    s : haac.ident.estimate.Settings
        The estimator's settings (trim, decimation).
    h : float
        The control period, s.
    """
    n_steps = int(round(exc.duration_s / h))
    trim = int(round(s.trim_s / h))
    keep = np.arange(trim, n_steps - 1 - trim, s.step(h))
    t = (keep + 0.5) * h
    q, qd, qdd = exc.evaluate(t)
    return modelmod.regressor(model, q, qd, qd, qdd)


def check_length(duration_s: float, model: str, s: estmod.Settings, h: float) -> None:
    """UsageError if `duration_s` of data leave no more regressor rows than parameters after the
    filter's edges and decimation, whatever the excitation (checked before one is optimised).

    Parameters
    ----------
    duration_s : float
        The excitation's length.
    model : str
        The drive's model.
    s : haac.ident.estimate.Settings
        The estimator's settings.
    h : float
        The control period, s.
    """
    info = modelmod.INFO[model]
    n_steps = int(round(duration_s / h))
    trim = int(round(s.trim_s / h))
    rows = len(range(trim, n_steps - 1 - trim, s.step(h))) * info.n
    if rows <= info.m:
        raise UsageError(f"too little data for the regressor's rank: {duration_s:g} s of excitation give "
                         f"{rows} regressor rows after the filter's edges ({s.trim_s:g} s each end) and decimation, "
                         f"{info.m} parameters need more than {info.m}")


def check(exc: exmod.Excitation, limits: exmod.Limits, model: str, s: estmod.Settings, h: float) -> None:
    """UsageError (one line, the reasons) if the drive must not run `exc`: outside the limits, not
    starting at rest, or a regressor of less than full rank over the data the estimator keeps.

    Parameters
    ----------
    exc : Excitation
        The excitation.
    limits : Limits
        The joints' limits.
    model : str
        The drive's model.
    s : haac.ident.estimate.Settings
        The estimator's settings.
    h : float
        The control period, s.
    """
    info = modelmod.INFO[model]
    if exc.n != info.n:
        raise UsageError(f"the excitation has {exc.n} joints, model {model} {info.n}")
    if exc.harmonics > exmod.HARMONICS_MAX:
        raise UsageError(f"the excitation has {exc.harmonics} harmonics, the drive runs at most "
                         f"{exmod.HARMONICS_MAX}")
    if not (0 < exc.fundamental_hz <= 100):
        raise UsageError(f"the excitation's fundamental {exc.fundamental_hz:g} Hz is outside 0..100 Hz")
    bad = exmod.violations(exc, limits, model)
    if bad:
        raise UsageError("excitation outside the limits: " + "; ".join(bad))
    phi = planned_rows(exc, model, s, h)
    rows = phi.shape[0] * phi.shape[1]
    need = info.m
    if rows <= need:
        raise UsageError(f"too little data for the regressor's rank: {exc.duration_s:g} s of excitation give "
                         f"{rows} regressor rows after the filter's edges ({s.trim_s:g} s each end) and decimation, "
                         f"{need} parameters need more than {need}")
    A = phi.reshape(-1, info.m)
    sv = np.linalg.svd(A, compute_uv=False)
    rank = int(np.sum(sv > sv[0] * 1e-9)) if sv[0] > 0 else 0
    if rank < need:
        raise UsageError(f"too little data for the regressor's rank: the excitation's regressor has rank {rank} < "
                         f"{need} ({', '.join(info.params)} not all determined): use more harmonics or periods")
    cond = float(sv[0] / sv[-1])
    if cond > exmod.COND_MAX:
        raise UsageError(f"the excitation's regressor has condition number {cond:.3g} > {exmod.COND_MAX:g}: it "
                         "hardly determines P; optimise one (leave out --excitation) or widen the limits")


def world(model: str, controller: str, rate_hz: float, numeric: str, duration_s: float, plant_error_pct=(0, 0, 0),
          q_noise_rad: float = 0.0, qdot_noise_rad_s: float = 0.0, seed: int = 0, delay: bool = False,
          adapt: str = "literal", params=()) -> Scenario:
    """The Scenario of an identification run: no external disturbance, the simulated world's
    departures as given.

    Parameters
    ----------
    model : str
        The drive's model (one of MODELS).
    controller : str
        The control law that tracks the excitation.
    rate_hz : float
        The control rate, Hz.
    numeric : str
        "float" or "fixed".
    duration_s : float
        Length of the run, s.
    plant_error_pct : sequence of float
        Errors of the simulated plant's parameters, %.
    q_noise_rad : float
        Position sensor noise (RMS), rad.
    qdot_noise_rad_s : float
        Velocity sensor noise (RMS), rad/s.
    seed : int
        Seed of the noise.
    delay : bool
        One period of measurement delay.
    adapt : str
        The reading of eq. (9), "literal" or "gamma".
    params : sequence of (str, int, float)
        Controller parameters (name, index, value).
    """
    return Scenario(controller=controller, disturbance=0, duration_s=duration_s, rate_hz=rate_hz, numeric=numeric,
                    preset="paper", model=model, adapt=adapt, delay=delay, params=list(params),
                    plant_error_pct=tuple(plant_error_pct), q_noise_rad=q_noise_rad,
                    qdot_noise_rad_s=qdot_noise_rad_s, seed=seed)


def drive_params(sc: Scenario, limits: exmod.Limits) -> list:
    """The scenario's parameters, and input limits that stop the drive (zero torque) if the joint
    leaves its range by more than 0.5 rad or runs at twice its speed limit.

    Parameters
    ----------
    sc : Scenario
        The run.
    limits : Limits
        The joints' limits.

    Returns
    -------
    list of (int, int, float)
        (ParamId, index, value) for ParamSet.
    """
    q_lim = max(max(abs(x) for x in limits.q_min_rad), max(abs(x) for x in limits.q_max_rad)) + 0.5
    return sc.param_frames() + [(frames.PARAM["q_limit_rad"], 0, float(q_lim)),
                                (frames.PARAM["qdot_limit_rad_s"], 0, 2.0 * max(limits.qdot_max_rad_s))]


def run(exc: exmod.Excitation, sc: Scenario, limits: exmod.Limits, link, progress: bool = True):
    """Let the drive on `link` run `exc` in the world of `sc`; returns the Recording.

    Parameters
    ----------
    exc : Excitation
        The excitation (sent as float32 trajectory fields).
    sc : Scenario
        The world and the drive's settings.
    limits : Limits
        The joints' limits (`drive_params`).
    link : Link
        The drive.
    progress : bool
        Show a progress bar.
    """
    from haac import link as linkmod

    e = exc.as_float32()
    q0, _, _ = e.evaluate([0.0])
    source = record.ArmSource(sc, q0[0])
    record.configure(link, sc.controller, sc.preset, drive_params(sc, limits), e.traj_fields())
    rec = record.lockstep(link, source, sc.steps, sc.h, progress=progress, label="ident dynamics")
    linkmod.command(link, frames.CMD_DISABLE)
    return rec


def run_sil(exc, sc, limits, progress=True):
    """`run` on the in-process drive.

    Parameters
    ----------
    exc, sc, limits, progress
        As for `run`.
    """
    from haac.link import SilLink
    rec = run(exc, sc, limits, SilLink(sc), progress)
    rec.info["link"] = "sil"
    return rec


def run_can(exc, sc, limits, iface, out, progress=True):
    """`run` on the drive process (build/host-gcc/haac-drive) over the CAN interface `iface`;
    DIR/bus.log and DIR/firmware.log.

    Parameters
    ----------
    exc, sc, limits, progress
        As for `run`.
    iface : str
        The CAN interface.
    out : OutputDir
        Where bus.log and firmware.log go.
    """
    from haac.hil.firmware import on_firmware
    rec, link = on_firmware(iface, out, lambda link: run(exc, sc, limits, link, progress),
                            controller=sc.controller, numeric=sc.numeric, preset=sc.preset, rate_hz=sc.rate_hz,
                            model=sc.model, comm_timeout=10, comm_timeout_wall=4000)
    rec.info.update(link="can", interface=iface, frames_sent=link.sent, frames_received=link.received)
    return rec


def result(model: str, exc, limits, sc, rec, est, s: estmod.Settings) -> dict:
    """ident.json: the estimate, its intervals and quality, the excitation and the world.

    Parameters
    ----------
    model : str
        The drive's model.
    exc : Excitation
        The excitation that ran.
    limits : Limits
        The joints' limits.
    sc : Scenario
        The run's world.
    rec : Recording
        What the drive measured and applied.
    est : Estimate
        The estimate from `rec`.
    s : haac.ident.estimate.Settings
        The estimator's settings.
    """
    info = modelmod.INFO[model]
    cons = estmod.consistency(model, est.p_hat, limits)
    half = (est.ci95[:, 1] - est.ci95[:, 0]) / 2
    out = {
        "model": model,
        "params": list(info.params),
        "units": list(info.units),
        "p_hat": [float(x) for x in est.p_hat],
        "ci95": [[float(lo), float(hi)] for lo, hi in est.ci95],
        "ci95_halfwidth": [float(x) for x in half],
        "cond": est.cond,
        "residual_rms_nm": [float(x) for x in est.residual_rms_nm],
        "sigma_nm": [float(x) for x in est.sigma_nm],
        "rows": est.rows,
        "dof": est.dof,
        "consistency": cons,
        "p_nominal": list(info.nominal),
        "excitation": exc.as_dict(),
        "excitation_cond_planned": exmod.condition(exc, model),
        "limits": limits.as_dict(),
        "estimator": {"cutoff_hz": s.cutoff_hz, "order": s.order, "trim_s": s.trim_s, "decimate": s.step(rec.h),
                      "weighted": s.weighted, "velocity": s.velocity},
        "run": {"controller": sc.controller, "preset": sc.preset, "numeric": sc.numeric, "rate_hz": sc.rate_hz,
                "steps": rec.info.get("steps"), "wall_time_s": rec.info.get("wall_time_s"),
                "link": rec.info.get("link")},
        "world": {"plant_error_pct": list(sc.plant_error_pct), "q_noise_rad": sc.q_noise_rad,
                  "qdot_noise_rad_s": sc.qdot_noise_rad_s, "seed": sc.seed, "delay": sc.delay,
                  "p_plant": list(plant_p(sc.plant_error_pct))},
    }
    out["plant_within_ci95"] = estmod.within(est, plant_p(sc.plant_error_pct))
    out["error_vs_plant_pct"] = estmod.relative_error_pct(est.p_hat, plant_p(sc.plant_error_pct))
    err = rec.q_true_rad - exc.as_float32().evaluate(rec.t_s)[0]
    out["tracking_rms_rad"] = None if np.isnan(err).any() else [float(x) for x in np.sqrt(np.mean(err ** 2, axis=0))]
    return out


def markdown(res: dict) -> str:
    """ident.md: the estimate as a table."""
    L = [f"# Identification of {res['model']}", "",
         f"Excitation: {res['excitation']['harmonics']} harmonics of {res['excitation']['fundamental_hz']:g} Hz, "
         f"{res['excitation']['periods']} periods ({res['excitation']['duration_s']:g} s); planned cond "
         f"{res['excitation_cond_planned']:.3g}, measured cond {res['cond']:.3g}; {res['rows']} regressor rows; "
         f"residual RMS {', '.join(f'{x:.3g}' for x in res['residual_rms_nm'])} N m.", "",
         "| parameter | P-hat | 95 % interval | plant (simulated) | error |", "|---|---:|---|---:|---:|"]
    for j, name in enumerate(res["params"]):
        lo, hi = res["ci95"][j]
        L.append(f"| {name} ({res['units'][j]}) | {res['p_hat'][j]:.4f} | [{lo:.4f}, {hi:.4f}] | "
                 f"{res['world']['p_plant'][j]:.4f} | {res['error_vs_plant_pct'][j]:+.3f} % |")
    c = res["consistency"]
    L += ["", f"D(q; P-hat) positive definite over the workspace: {c['positive_definite_workspace']} (smallest "
          f"eigenvalue {c['min_eig_kgm2']:.4g} kg m^2 at q = {np.round(c['at_q_rad'], 3).tolist()} rad)."]
    return "\n".join(L) + "\n"


def figures(out, exc, rec, est, res) -> None:
    """excitation.png (planned and measured motion) and fit.png (torque and residual).

    Parameters
    ----------
    out : OutputDir
        Where the images go.
    exc : Excitation
        The excitation.
    rec : Recording
        The run.
    est : Estimate
        The estimate (its rows and P-hat).
    res : dict
        ident.json's content (`result`).
    """
    from matplotlib.figure import Figure

    e = exc.as_float32()
    t = rec.t_s
    q, qd, qdd = e.evaluate(t)
    n = e.n
    fig = Figure(figsize=(10, 7))
    ax = fig.subplots(3, n, sharex=True, squeeze=False)
    for j in range(n):
        ax[0, j].plot(t, q[:, j], "k--", lw=1, label="excitation")
        ax[0, j].plot(t, rec.q_rad[:, j], lw=0.8, label="measured")
        ax[0, j].set_ylabel(f"q{j + 1} (rad)")
        ax[1, j].plot(t, qd[:, j], "k--", lw=1)
        ax[1, j].plot(t, rec.qdot_rad_s[:, j], lw=0.5)
        ax[1, j].set_ylabel(f"q{j + 1}' (rad/s)")
        ax[2, j].plot(t, qdd[:, j], "k--", lw=1)
        ax[2, j].set_ylabel(f"q{j + 1}'' (rad/s^2)")
        ax[2, j].set_xlabel("t (s)")
        ax[0, j].set_title(f"joint {j + 1}")
    ax[0, 0].legend(fontsize=8, loc="upper right")
    fig.suptitle(f"excitation: {e.harmonics} harmonics of {e.fundamental_hz:g} Hz, cond {res['cond']:.3g}")
    fig.tight_layout()
    fig.savefig(out.file("excitation.png"), dpi=100)
    pred = np.einsum("knm,m->kn", est.phi, est.p_hat)
    fig = Figure(figsize=(10, 6))
    ax = fig.subplots(2, n, sharex=True, squeeze=False)
    for j in range(n):
        ax[0, j].plot(est.t_s, est.tau[:, j], lw=1, label="applied (filtered)")
        ax[0, j].plot(est.t_s, pred[:, j], "--", lw=1, label="Phi P-hat")
        ax[0, j].set_ylabel(f"tau{j + 1} (N m)")
        ax[0, j].set_title(f"joint {j + 1}")
        ax[1, j].plot(est.t_s, est.tau[:, j] - pred[:, j], lw=0.8)
        ax[1, j].set_ylabel("residual (N m)")
        ax[1, j].set_xlabel("t (s)")
    ax[0, 0].legend(fontsize=8, loc="upper right")
    fig.suptitle("P-hat = " + ", ".join(f"{x:.4f}" for x in est.p_hat))
    fig.tight_layout()
    fig.savefig(out.file("fit.png"), dpi=100)


def write(out, res: dict, rec, est, exc, plots: bool = True) -> None:
    """ident.json, ident.md, excitation.json, recording.csv and the figures into OutputDir out.

    Parameters
    ----------
    out : OutputDir
        Where the files go.
    res : dict
        ident.json's content (`result`).
    rec : Recording
        The run (recording.csv).
    est : Estimate
        The estimate.
    exc : Excitation
        The excitation (excitation.json).
    plots : bool
        Also draw the figures.
    """
    with open(out.file("ident.json"), "w") as f:
        json.dump(res, f, indent=2)
        f.write("\n")
    with open(out.file("excitation.json"), "w") as f:
        json.dump(exc.as_dict(), f, indent=2)
        f.write("\n")
    Path(out.file("ident.md")).write_text(markdown(res))
    n = rec.q_rad.shape[1]
    cols = ["t_s"] + [f"q{j + 1}_rad" for j in range(n)] + [f"qdot{j + 1}_rad_s" for j in range(n)] + \
        [f"tau{j + 1}_nm" for j in range(n)]
    np.savetxt(out.file("recording.csv"), np.column_stack([rec.t_s, rec.q_rad, rec.qdot_rad_s, rec.tau_nm]),
               delimiter=",", header=",".join(cols), comments="", fmt="%.9g")
    if plots:
        figures(out, exc, rec, est, res)


def load_excitation(path: str) -> exmod.Excitation:
    """An excitation from FILE (excitation.json, or an ident.json with one); UsageError if not."""
    try:
        d = json.loads(Path(path).read_text())
        if "excitation" in d:
            d = d["excitation"]
        exc = exmod.Excitation.from_dict(d)
    except OSError as e:
        raise UsageError(f"--excitation {path}: {e.strerror}") from None
    except (ValueError, KeyError, TypeError) as e:
        raise UsageError(f"--excitation {path}: not an excitation ({type(e).__name__}: {e})") from None
    if exc.a.shape != exc.b.shape or exc.q0.shape != (exc.n,) or not all(
            np.all(np.isfinite(x)) for x in (exc.a, exc.b, exc.q0)) or not math.isfinite(exc.fundamental_hz):
        raise UsageError(f"--excitation {path}: the coefficients' shapes do not match or are not finite")
    return exc
