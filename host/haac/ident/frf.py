"""``haac ident frf``: the frequency response of the section IV rig (docs/identification.md, part 2).

The drive holds the rig on its ramp (PD-AC by default) and adds its own excitation to its torque at
every control step: a periodic linear chirp r (firmware/core/excite.h, set by the TrajSet fields
ExcAmpNm, ExcPeriodSteps, ExcLineLo and ExcLineHi), whose amplitude the drive limits and which it
stops on any fault. The host computes r exactly as the drive does (the phase is an integer), records
the drive's torque u, the motor velocity the encoder gives the drive and the accelerometer's load
acceleration, and estimates per spectral line, with scipy.signal.csd/welch over whole periods
(boxcar window, no leakage):

- H1 = S_uy / S_uu (the open-loop estimator, biased in closed loop: the feedback correlates u
  with the measurement noise);
- G = S_ry / S_ru (the reference-based estimator: r is uncorrelated with the noise, so the
  ratio is the plant's response however the loop is closed), with the coherences of r with u
  and with y.

The torsional mode and antiresonance are picked from G (parabolic interpolation of the log
magnitude), and a two-mass model (J1, J2, k, c, b1, b2, with the known zero-order hold, the
encoder's backward difference and the current loop's lag) is fitted to both responses by
scipy.optimize.least_squares; its mode sqrt(k / mu) is compared with the rig's.
"""

from __future__ import annotations

import json
import math
from dataclasses import fields
from pathlib import Path

import numpy as np

from haac.errors import HaacError, UsageError
from haac.ident import record
from haac.plant.rig import G_MPS2, RigParams, RigPlant
from haac.proto import frames
from haac.run.scenario import Scenario

FIT_NAMES = ("j1_kgm2", "j2_kgm2", "k_nm_per_rad", "c_nms", "b1_nms", "b2_nms")


def chirp_phase_q32(n: np.ndarray, period_steps: int, line_lo: int, line_hi: int) -> np.ndarray:
    """The phase of the drive's chirp at steps n (< period_steps) in turns times 2^32, as
    firmware/core/excite.h computes it: floor(2^32 frac(P / D)), D = 2 N^2,
    P = 2 lo n N + (hi - lo) n^2 (exact integers).

    Parameters
    ----------
    n : numpy.ndarray
        Steps within the period, 0..period_steps-1.
    period_steps : int
        The chirp's period N, control steps.
    line_lo, line_hi : int
        The first and last line swept, cycles per period.

    Returns
    -------
    numpy.ndarray
        The phases, uint64 (turns x 2^32, below 2^32).
    """
    nn = np.asarray(n, dtype=np.int64)
    big_n = int(period_steps)
    d = 2 * big_n * big_n
    p = (2 * int(line_lo) * nn * big_n + (int(line_hi) - int(line_lo)) * nn * nn) % d
    return ((p.astype(np.uint64) << np.uint64(32)) // np.uint64(d)).astype(np.uint64)


def chirp(period_steps: int, line_lo: int, line_hi: int, amp_nm: float) -> np.ndarray:
    """One period of the drive's excitation r (firmware/core/excite.h): amp sin(2 pi phi(n)), the
    frequency sweeping from line_lo to line_hi cycles per period; the reference of the estimator.

    Parameters
    ----------
    period_steps : int
        The period, control steps.
    line_lo, line_hi : int
        The first and last line swept, cycles per period.
    amp_nm : float
        The amplitude, N m.

    Returns
    -------
    numpy.ndarray
        r, one value per step of the period, N m.
    """
    ph = chirp_phase_q32(np.arange(period_steps), period_steps, line_lo, line_hi)
    return amp_nm * np.sin(2.0 * np.pi * (ph.astype(np.float64) / 4294967296.0))


def chirp_lines(period_s: float, h: float, f_lo_hz: float, f_hi_hz: float) -> tuple[int, int, int]:
    """(period_steps, line_lo, line_hi) of a chirp over [f_lo, f_hi] with period period_s at h.

    Parameters
    ----------
    period_s : float
        The chirp's period, s (the lines' spacing is 1 / period_s).
    h : float
        The control period, s.
    f_lo_hz, f_hi_hz : float
        The band, Hz.

    Raises
    ------
    UsageError
        The band holds fewer than two lines below Nyquist, or the period is not 2..32768 steps.
    """
    n = int(round(period_s / h))
    if not 2 <= n <= EXC_PERIOD_MAX:
        raise UsageError(f"--period-s {period_s:g}: {n} control steps, the drive's excitation takes 2.."
                         f"{EXC_PERIOD_MAX}")
    df = 1.0 / (n * h)
    lo, hi = max(1, int(math.ceil(f_lo_hz / df - 1e-9))), int(math.floor(f_hi_hz / df + 1e-9))
    if hi - lo < 1 or 2 * hi >= n:
        raise UsageError(f"--band {f_lo_hz:g}:{f_hi_hz:g}: fewer than two lines of {df:g} Hz below Nyquist")
    return n, lo, hi


def excited_lines(r: np.ndarray, line_lo: int, line_hi: int, rel: float = 0.25) -> np.ndarray:
    """The DFT bins of one period r within [line_lo, line_hi] whose magnitude is at least `rel` of the
    band's median (the chirp's spectrum ripples at the band's edges).

    Parameters
    ----------
    r : numpy.ndarray
        One period of the excitation.
    line_lo, line_hi : int
        The band swept, DFT bins.
    rel : float, default 0.25
        The least magnitude kept, relative to the band's median.
    """
    mag = np.abs(np.fft.rfft(r))
    band = np.arange(line_lo, line_hi + 1)
    return band[mag[band] >= rel * np.median(mag[band])]


EXC_PERIOD_MAX = 32768  # TRAJ_EXC_PERIOD_MAX (firmware/core/traj_params.h)


class RigSource:
    """The rig as the drive sees it: the drive's torque (its law plus its excitation) is the
    plant's input u; records u and the load acceleration (from the accelerometer, g -> rad/s^2).

    Parameters
    ----------
    plant : RigPlant
        The rig.
    steps : int
        The run's steps (the length of the records).
    """
    n = 1

    def __init__(self, plant: RigPlant, steps: int) -> None:
        self.plant = plant
        self.k = 0
        self.u = np.zeros(steps)
        self.a2 = np.zeros(steps)

    def read(self, k: int):
        """(q, q') of the encoder at step k, and the accelerometer's sample of that instant."""
        q, qd = self.plant.encoder()
        self.a2[k] = self.plant.accel_g() * G_MPS2 / self.plant.p.sensor_radius_m
        return (q,), (qd,)

    def truth(self):
        """The plant's (th1, w1) at the last read."""
        x = self.plant.x
        return (x[0],), (x[2],)

    def step(self, tau, h: float) -> None:
        """The drive's torque, for h seconds.

        Parameters
        ----------
        tau : float
            The drive's torque, N m.
        h : float
            The control period, s.
        """
        u = float(tau)
        self.u[self.k] = u
        self.plant.step((u,), h)
        self.k += 1

    def extra_frames(self, k: int) -> list:
        """None (the accelerometer is read directly, not through the drive's sampler)."""
        return []

    def on_frame(self, fid: int, data: bytes) -> None:
        """Frames besides the torque (ignored).

        Parameters
        ----------
        fid : int
            Its identifier.
        data : bytes
            Its payload.
        """


def rig_params(items) -> RigParams:
    """RigParams with NAME=VALUE overrides; UsageError naming a bad one."""
    names = {f.name: f for f in fields(RigParams)}
    kw = {}
    for it in items or ():
        name, sep, value = it.partition("=")
        if not sep or name not in names:
            raise UsageError(f"--rig-param {it}: expected NAME=VALUE with NAME one of {', '.join(names)}")
        try:
            v = float(value)
        except ValueError:
            raise UsageError(f"--rig-param {it}: {value!r} is not a number") from None
        kw[name] = int(v) if names[name].type in (int, "int") else v
    try:
        p = RigParams().with_(**kw)
    except ValueError as e:
        raise UsageError(f"--rig-param: {e}") from None
    top = SUBSTEP_RATE_HZ * RK4_OMEGA_H / (2 * math.pi)
    if not p.torsional_hz < top:
        raise UsageError(f"--rig-param: the torsional mode {p.torsional_hz:.4g} Hz is beyond what the rig model "
                         f"integrates stably (RK4 at {SUBSTEP_RATE_HZ:g} Hz: below {top:.0f} Hz)")
    return p


SUBSTEP_RATE_HZ = 800.0 * 4  # the rig model's integration rate: 800 Hz, 4 RK4 substeps
RK4_OMEGA_H = 2.0  # omega h of the fastest mode, inside RK4's stability limit on the imaginary axis (2.83)


def exc_fields(period_steps: int, line_lo: int, line_hi: int, amp_nm: float) -> list:
    """TrajSet (joint, field, value) of joint 1's excitation; the amplitude last (the drive refuses
    an amplitude without a valid period and lines).

    Parameters
    ----------
    period_steps : int
        The chirp's period, control steps.
    line_lo, line_hi : int
        The first and last line swept, cycles per period.
    amp_nm : float
        The amplitude, N m.
    """
    return [(0, frames.TRAJ_EXC_PERIOD, float(period_steps)), (0, frames.TRAJ_EXC_LO, float(line_lo)),
            (0, frames.TRAJ_EXC_HI, float(line_hi)), (0, frames.TRAJ_EXC_AMP, float(amp_nm))]


def run(plant: RigPlant, exc: tuple[int, int, int, float], periods: int, link, controller: str = "pdac",
        rpm: float = 300.0, progress: bool = True) -> dict:
    """Let the drive on `link` hold the rig on its ramp at `rpm` (motor) and add its excitation
    exc = (period_steps, line_lo, line_hi, amp_nm) for `periods` periods; returns the arrays r (the
    drive's excitation, computed as it does), u (the drive's torque), v1 (encoder velocity), a2
    (load acceleration). The drive disarms the excitation when it leaves RUN.

    Parameters
    ----------
    plant : RigPlant
        The rig (its period is the control period).
    exc : tuple of (int, int, int, float)
        The excitation: period_steps, line_lo, line_hi, amp_nm.
    periods : int
        Periods of the excitation to run.
    link : Link
        The drive.
    controller : str, default "pdac"
        The control law that holds the ramp.
    rpm : float, default 300.0
        The ramp's motor speed, rpm.
    progress : bool, default True
        Show a progress bar.
    """
    from haac import link as linkmod
    from haac.sim.rig import joint_rate

    n = exc[0]
    sc = Scenario(controller=controller, model="rig1", rate_hz=1.0 / plant.period_s,
                  duration_s=periods * n * plant.period_s)
    w = joint_rate(rpm, plant.p.ratio)
    traj = [(j, fid, 0.0) for j in (0, 1) for fid in (frames.TRAJ_AMP, frames.TRAJ_FREQ, frames.TRAJ_PHASE,
                                                     frames.TRAJ_OFFSET, frames.TRAJ_RATE, frames.TRAJ_EXC_AMP)]
    traj.append((0, frames.TRAJ_RATE, w))
    traj += exc_fields(*exc)
    steps = periods * n
    src = RigSource(plant, steps)
    record.configure(link, controller, sc.preset, sc.param_frames(), traj)
    rec = record.lockstep(link, src, steps, plant.period_s, progress=progress, label="ident frf")
    linkmod.command(link, frames.CMD_DISABLE)  # leaving RUN disarms the excitation (as a fault does)
    r = chirp(*exc)
    return {"r": np.tile(r, periods), "u": src.u, "v1": rec.qdot_rad_s[:, 0], "a2": src.a2,
            "tau": rec.tau_nm[:, 0], "wall_time_s": rec.info["wall_time_s"], "h": plant.period_s}


def estimate(data: dict, period_steps: int, lines: np.ndarray, skip_periods: int = 1) -> dict:
    """H1 and the reference-based G of u -> v1 and u -> a2 on the excited lines, and the
    coherences, over whole periods after `skip_periods` (the transient).

    Parameters
    ----------
    data : dict
        The run's arrays (`run`): r, u, v1, a2, h.
    period_steps : int
        The excitation's period, steps (the Welch segment).
    lines : numpy.ndarray
        The excited DFT bins (`excited_lines`).
    skip_periods : int
        Periods left out at the start.
    """
    from scipy.signal import csd, welch

    fs = 1.0 / data["h"]
    s0 = skip_periods * period_steps
    r, u = data["r"][s0:], data["u"][s0:]
    if len(r) < period_steps:
        raise HaacError("frf: no whole period after the transient")
    kw = dict(fs=fs, window="boxcar", nperseg=period_steps, noverlap=0, detrend="constant")
    f, s_rr = welch(r, **kw)
    s_rr = s_rr[lines]
    s_uu = welch(u, **kw)[1][lines]
    s_ru = csd(r, u, **kw)[1][lines]
    out = {"f_hz": f[lines]}
    for name in ("v1", "a2"):
        y = data[name][s0:]
        s_yy = welch(y, **kw)[1][lines]
        s_ry = csd(r, y, **kw)[1][lines]
        s_uy = csd(u, y, **kw)[1][lines]
        out[f"h1_{name}"] = s_uy / s_uu
        out[f"g_{name}"] = s_ry / s_ru
        out[f"coh_{name}"] = np.abs(s_ry) ** 2 / (s_rr * s_yy)
        out[f"cohuy_{name}"] = np.abs(s_uy) ** 2 / (s_uu * s_yy)
    out["coh_u"] = np.abs(s_ru) ** 2 / (s_rr * s_uu)
    return out


def two_mass(theta, w, h: float, current_bw_hz: float):
    """(u -> v1, u -> a2) of the two-mass model theta = (J1, J2, k, c, b1, b2) at w (rad/s), with
    the zero-order hold, the encoder's backward difference (v1 only) and the current loop.

    Parameters
    ----------
    theta : sequence of float
        (J1, J2 kg m^2, k N m/rad, c N m s/rad, b1, b2 N m s/rad).
    w : numpy.ndarray
        Angular frequencies, rad/s.
    h : float
        The control period, s.
    current_bw_hz : float
        The current loop's bandwidth (first-order lag), Hz.
    """
    j1, j2, k, c, b1, b2 = theta
    s = 1j * w
    z = c + k / s
    y = j2 * s + b2
    v1 = 1.0 / (j1 * s + b1 + z * y / (y + z))
    a2 = s * z / (y + z) * v1
    hold = (1 - np.exp(-s * h)) / (s * h)
    lag = 1.0 / (1.0 + s / (2 * math.pi * current_bw_hz))
    return v1 * hold * lag * hold, a2 * hold * lag


def _peak(f, mag, i):
    """The parabolic interpolation of log |H| around line i: (f, |H|)."""
    if i <= 0 or i >= len(f) - 1:
        return float(f[i]), float(mag[i])
    y0, y1, y2 = np.log(mag[i - 1:i + 2])
    d = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    df = f[1] - f[0]
    return float(f[i] + d * df), float(np.exp(y1 - 0.25 * (y0 - y2) * d))


def modes(est: dict, kind: str = "g") -> dict:
    """The torsional mode (largest |G| of u -> a2) and the antiresonance (smallest |G| of u -> v1
    below the mode), interpolated.

    Parameters
    ----------
    est : dict
        The estimate (`estimate`).
    kind : {"g", "h1"}
        Pick them from G, or from H1.
    """
    f = est["f_hz"]
    ma = np.abs(est[f"{kind}_a2"])
    i = int(np.argmax(ma))
    fm, _ = _peak(f, ma, i)
    mv = np.abs(est[f"{kind}_v1"])
    j = int(np.argmin(mv[:max(i, 2)]))
    fa, _ = _peak(f, 1.0 / mv, j)
    return {"mode_hz": fm, "antimode_hz": fa}


def fit(est: dict, h: float, current_bw_hz: float, f_max_hz: float, coh_min: float = 0.5) -> dict:
    """The two-mass model fitted to G (both responses) on the lines below f_max with coherence
    above coh_min: relative complex residuals, log parameters, started from the picked modes and
    the low-frequency mass line.

    Parameters
    ----------
    est : dict
        The estimate (`estimate`).
    h : float
        The control period, s.
    current_bw_hz : float
        The current loop's bandwidth, Hz.
    f_max_hz : float
        The highest line fitted, Hz.
    coh_min : float
        The least coherence r-y (of both responses) of a line fitted.
    """
    from scipy.optimize import least_squares

    f = est["f_hz"]
    keep = (f <= f_max_hz) & (est["coh_v1"] > coh_min) & (est["coh_a2"] > coh_min)
    if keep.sum() < 8:
        raise HaacError(f"frf: only {int(keep.sum())} lines below {f_max_hz:g} Hz with coherence > {coh_min:g}")
    w = 2 * math.pi * f[keep]
    gv, ga = est["g_v1"][keep], est["g_a2"][keep]
    pm = modes(est)
    wr, wa = 2 * math.pi * pm["mode_hz"], 2 * math.pi * pm["antimode_hz"]
    low = w < 0.5 * wa
    jt = float(np.median(1.0 / (np.abs(gv[low]) * w[low]))) if low.any() else float(1.0 / (np.abs(gv[0]) * w[0]))
    j1 = jt * wa ** 2 / wr ** 2
    j2 = max(jt - j1, 1e-3 * jt)
    k = j2 * wa ** 2
    mu = j1 * j2 / (j1 + j2)
    x0 = np.log([j1, j2, k, 2 * 0.05 * math.sqrt(k * mu), 1e-3 * jt * wa, 1e-3 * jt * wa])

    def resid(x):
        mv, ma = two_mass(np.exp(x), w, h, current_bw_hz)
        e = np.concatenate([(mv - gv) / np.abs(gv), (ma - ga) / np.abs(ga)])
        return np.concatenate([e.real, e.imag])

    res = least_squares(resid, x0, method="trf", x_scale=1.0, max_nfev=2000)
    th = np.exp(res.x)
    j1, j2, k, c, b1, b2 = (float(x) for x in th)
    mu = j1 * j2 / (j1 + j2)
    return {"j1_kgm2": j1, "j2_kgm2": j2, "k_nm_per_rad": k, "c_nms": c, "b1_nms": b1, "b2_nms": b2,
            "mode_hz": math.sqrt(k / mu) / (2 * math.pi), "antimode_hz": math.sqrt(k / j2) / (2 * math.pi),
            "damping_ratio": c / (2 * math.sqrt(k * mu)),
            "residual_rms": float(np.sqrt(np.mean(res.fun ** 2))), "lines": int(keep.sum()),
            "f_max_hz": f_max_hz}


def rig_truth(p: RigParams) -> dict:
    """The rig model's values the fit estimates."""
    j1, j2, k = p.j1, p.j_arm_kgm2, p.k_nm_per_rad
    return {"j1_kgm2": j1, "j2_kgm2": j2, "k_nm_per_rad": k, "c_nms": p.c_nms, "b1_nms": p.b1_nms,
            "b2_nms": p.b2_nms, "mode_hz": p.torsional_hz, "antimode_hz": math.sqrt(k / j2) / (2 * math.pi),
            "damping_ratio": p.damping_ratio}


def bode(path: str, est: dict, ft: dict, h: float, current_bw_hz: float) -> None:
    """bode.png: |G|, phase and coherence of both responses, H1 and the fit beside G.

    Parameters
    ----------
    path : str
        The image.
    est : dict
        The estimate (`estimate`).
    ft : dict
        The fit (`fit`).
    h : float
        The control period, s.
    current_bw_hz : float
        The current loop's bandwidth, Hz.
    """
    from matplotlib.figure import Figure

    f = est["f_hz"]
    mv, ma = two_mass([ft[n] for n in FIT_NAMES], 2 * math.pi * f, h, current_bw_hz)
    fig = Figure(figsize=(11, 8))
    ax = fig.subplots(3, 2, sharex=True)
    for col, (name, model, unit) in enumerate((("v1", mv, "rad/s / N m"), ("a2", ma, "rad/s^2 / N m"))):
        g, h1 = est[f"g_{name}"], est[f"h1_{name}"]
        ax[0, col].loglog(f, np.abs(g), lw=1.2, label="G = S_ry / S_ru")
        ax[0, col].loglog(f, np.abs(h1), lw=0.8, alpha=0.7, label="H1 = S_uy / S_uu")
        ax[0, col].loglog(f, np.abs(model), "k--", lw=0.8, label="two-mass fit")
        ax[0, col].set_ylabel(f"|H| ({unit})")
        span = np.abs(np.concatenate([g, model]))
        span = span[np.isfinite(span) & (span > 0)]
        if len(span):  # the range of G and the fit: a near-zero H1 line would add decades of ticks
            ax[0, col].set_ylim(span.min() / 3, span.max() * 3)
        ax[1, col].semilogx(f, np.degrees(np.unwrap(np.angle(g))), lw=1.2)
        ax[1, col].semilogx(f, np.degrees(np.unwrap(np.angle(model))), "k--", lw=0.8)
        ax[1, col].set_ylabel("phase (deg)")
        ax[2, col].semilogx(f, est[f"coh_{name}"], lw=1)
        ax[2, col].set_ylabel("coherence r-y")
        ax[2, col].set_ylim(0, 1.05)
        ax[2, col].set_xlabel("f (Hz)")
        for a in ax[:, col]:
            a.axvline(ft["mode_hz"], color="r", lw=0.6, ls=":")
            a.axvline(ft["antimode_hz"], color="g", lw=0.6, ls=":")
    ax[0, 0].set_title("torque -> motor velocity (encoder)")
    ax[0, 1].set_title("torque -> load acceleration (accelerometer)")
    ax[0, 0].legend(fontsize=8)
    fig.suptitle(f"rig FRF: mode {ft['mode_hz']:.2f} Hz, antimode {ft['antimode_hz']:.2f} Hz, "
                 f"damping {ft['damping_ratio']:.3f} (fit)")
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.07, top=0.91, hspace=0.12, wspace=0.22)
    fig.savefig(path, dpi=100)


def identify(p: RigParams, link_factory, controller="pdac", rpm=300.0, period_s=4.0, periods=6, band=(1.0, 120.0),
             peak_nm=60.0, seed=1, progress=True) -> tuple[dict, dict]:
    """The whole run: (frf.json's dict, the estimate's arrays).

    Parameters
    ----------
    p : RigParams
        The rig.
    link_factory : callable
        ``link_factory(scenario) -> Link``: the drive to run on.
    controller : str
        The control law that holds the ramp.
    rpm : float
        The ramp's motor speed, rpm.
    period_s : float
        The chirp's period, s (the lines' spacing is 1 / period_s).
    periods : int
        Periods estimated over (one more runs first, the transient).
    band : tuple of float
        (lo, hi) of the excited lines, Hz.
    peak_nm : float
        The chirp's amplitude, N m (the drive clamps it to the joint's torque limit).
    seed : int
        Seed of the rig's sensor noise.
    progress : bool
        Show a progress bar.
    """
    h = 1.0 / 800.0
    n, lo, hi = chirp_lines(period_s, h, band[0], band[1])
    r = chirp(n, lo, hi, peak_nm)
    lines = excited_lines(r, lo, hi)
    plant = RigPlant(p, seed=seed, period_s=h)
    link = link_factory(Scenario(controller=controller, model="rig1", rate_hz=1.0 / h, duration_s=periods * period_s))
    data = run(plant, (n, lo, hi, peak_nm), periods + 1, link, controller, rpm, progress)
    est = estimate(data, n, lines, skip_periods=1)
    ft = fit(est, h, p.current_bw_hz, f_max_hz=min(band[1], 100.0))
    truth = rig_truth(p)
    pm = modes(est)
    res = {
        "model": "rig1",
        "modes_hz": [ft["mode_hz"]],
        "antimodes_hz": [ft["antimode_hz"]],
        "damping": [ft["damping_ratio"]],
        "fit": ft,
        "picked": pm,
        "picked_h1": modes(est, "h1"),
        "rig": truth,
        "error_pct": {k: 100.0 * (ft[k] - truth[k]) / truth[k] for k in truth if truth[k] != 0},
        "excitation": {"kind": "periodic linear chirp, the drive's (TrajSet ExcAmpNm, ExcPeriodSteps, ExcLineLo, "
                               "ExcLineHi), added to its torque at the control step",
                       "period_s": n * h, "period_steps": n, "line_lo": lo, "line_hi": hi, "periods": periods,
                       "transient_periods": 1, "band_hz": [lo / (n * h), hi / (n * h)],
                       "lines": int(len(lines)), "df_hz": 1.0 / (n * h), "peak_nm": peak_nm,
                       "u_rms_nm": float(np.std(data["u"])), "r_rms_nm": float(np.std(r))},
        "run": {"controller": controller, "rpm": rpm, "rate_hz": 1.0 / h, "wall_time_s": data["wall_time_s"],
                "steps": int(len(data["u"]))},
        "coherence_min": {"v1": float(est["coh_v1"].min()), "a2": float(est["coh_a2"].min())},
        "rig_params": {k: v for k, v in p.as_dict().items()},
    }
    return res, est


def write(out, res: dict, est: dict, plots: bool = True) -> None:
    """frf.json, frf.csv and bode.png into OutputDir out.

    Parameters
    ----------
    out : OutputDir
        Where the files go.
    res : dict
        frf.json's content (`identify`).
    est : dict
        The estimate's arrays (frf.csv).
    plots : bool
        Also draw bode.png.
    """
    with open(out.file("frf.json"), "w") as f:
        json.dump(res, f, indent=2)
        f.write("\n")
    cols = [est["f_hz"]]
    head = ["f_hz"]
    for name in ("v1", "a2"):
        for kind in ("g", "h1"):
            x = est[f"{kind}_{name}"]
            cols += [np.abs(x), np.degrees(np.angle(x))]
            head += [f"{kind}_{name}_mag", f"{kind}_{name}_phase_deg"]
        cols.append(est[f"coh_{name}"])
        head.append(f"coh_{name}")
    np.savetxt(out.file("frf.csv"), np.column_stack(cols), delimiter=",", header=",".join(head), comments="",
               fmt="%.9g")
    if plots:
        p = res["rig_params"]
        bode(out.file("bode.png"), est, res["fit"], 1.0 / res["run"]["rate_hz"], p["current_bw_hz"])
