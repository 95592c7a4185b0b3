"""The section IV joint test rig: servo motor, RV reducer, rotating arm with
counterweight, and the accelerometer on the arm (docs/rig.md has every
parameter with its source).

Two inertias coupled by the reducer's torsional stiffness, referred to the
output (arm) side of the reducer (ratio N); th1 is the motor angle divided by
N, th2 the arm angle, th_m = N th1 the motor angle:

    J1 th1'' = tau_m + r_m(th_m) - tau_s - b1 th1'
    J2 th2'' = tau_s - f_2(th2', th1) - g_r cos th2
    tau_s    = k (th1 - th2 - e_t(th1)) + c (th1' - th2' - e_t'(th1) th1')

Disturbances that the loop has to reject:

* e_t, the reducer's angular transmission error (a kinematic error of the
  output against th1): components at the output rotation, the crank
  rotation (Z pins: Z crank turns per output turn) and the pin mesh
  (Z (Z - 1) per output turn);
* r_m, the motor's torque ripple at orders of the motor revolution;
* f_2, load-side friction: Coulomb with a Stribeck rise at low speed, its
  level modulated by the crank angle (position dependence), plus viscous;
* g_r cos th2, gravity of the residual imbalance of the counterweighted arm.

The drive's side: its torque command is quantised (current resolution) and
reaches the shaft through the current loop, a first-order lag solved exactly
over each period; the encoder is on the motor (counts per motor turn, with
noise), the velocity the drive gets is the backward difference of the
quantised position. The accelerometer measures the circumferential
acceleration r_s th2'' of the arm, plus white noise and a slow zero drift.

The drive runs the firmware model rig1 against it (a rigid joint J q'' + b q' + g_r cos q =
tau, one joint) and tracks a ramp of the motor angle, `Ramp`: constant motor speeds in
segments.
"""

from __future__ import annotations

import bisect
import hashlib
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from haac import jitable
from haac.plant import rk4 as rk4mod
from haac.plant.base import PlantModel, PlantSetup, Scheduled, TrajField
from haac.plant.rk4 import rk4_step
from haac.proto import frames

G_MPS2 = 9.80665
ARCSEC_RAD = math.pi / (180.0 * 3600.0)
MOTOR_RATED_NM = 3.2  # the motor's rated torque (a 1 kW servo motor at 3000 rpm), motor side

CALIBRATED = "calibrated (haac rig calibrate)"


def _p(default: Any, unit: str, source: str, what: str) -> Any:
    return field(default=default, metadata={"unit": unit, "source": source, "what": what})


@dataclass(frozen=True)
class RigParams:
    """Rig parameters with their units and sources (``fields(RigParams)``
    metadata; ``haac rig params`` prints the table of docs/rig.md).

    Torques and stiffness are output-referred (N m, N m/rad); transmission
    errors are in arcseconds at the output. The excitation amplitudes marked
    calibrated are the shipped result of ``haac rig calibrate``.
    """

    # mechanics
    ratio: float = _p(121.0, "-", "chosen: one of the RV-20E ratios (57-161); 300-1600 rpm at the motor is then "
                      "2.5-13.2 rpm at the arm, below the reducer's rated output speed", "reduction ratio N")
    pins: int = _p(40, "-", "chosen: 1 + 40 Z2/Z1 gives the RV-20E ratios 57-161 with a first stage of 1.4-4",
                   "pins of the second stage (crank turns per output turn)")
    j_arm_kgm2: float = _p(56.65, "kg m^2", "paper, Table 1", "arm and counterweight J2")
    j_motor_kgm2: float = _p(3.9e-4, "kg m^2", "chosen: load inertia at the motor J2/N^2 = 3.87e-3 kg m^2 at the usual "
                             "sizing limit of 10:1", "rotor and reducer input, motor side")
    k_nm_per_rad: float = _p(49.0 * 10800.0 / math.pi, "N m/rad", "RV-20E catalogue: torsional rigidity 49 N m/arcmin "
                             "(as commonly listed)", "torsional stiffness k")
    damping_ratio: float = _p(0.05, "-", "chosen: structural damping of a gear train, typically 0.02-0.1",
                              "damping ratio of the free torsional mode")
    b1_nms: float = _p(10.0, "N m s/rad", "chosen: 0.11 N m at the motor at 1600 rpm (3 % of rated)",
                       "motor-side viscous friction b1")
    g_r_nm: float = _p(18.5, "N m", "chosen: 5 % of the arm's gravity moment (58.2 kg x 0.65 m x 9.8) not balanced",
                       "residual gravity torque g_r (offset load)")
    # load-side friction
    fc_nm: float = _p(8.0, "N m", "chosen: about 5 % of the RV-20E's rated torque (167 N m)", "Coulomb level")
    fs_nm: float = _p(12.0, "N m", "chosen: 1.5 x the Coulomb level", "breakaway (Stribeck peak)")
    stribeck_rad_s: float = _p(0.02, "rad/s", "chosen: well below the test speeds (0.26-1.38 rad/s at the arm)",
                               "Stribeck velocity")
    b2_nms: float = _p(10.0, "N m s/rad", "chosen", "load-side viscous friction b2")
    friction_pos: float = _p(0.148, "-", CALIBRATED, "modulation of the Coulomb level at the crank order")
    # transmission error (arcsec, output side)
    te_out_arcsec: float = _p(10.0, "arcsec", "chosen: of the order of the catalogue's transmission accuracy; "
                              "0.04-0.22 Hz, invisible after the 2 Hz high-pass", "transmission error, output order")
    te_crank_arcsec: float = _p(29.7, "arcsec", CALIBRATED, "transmission error, crank order")
    te_mesh_arcsec: float = _p(0.0, "arcsec", CALIBRATED, "transmission error, pin mesh order Z (Z - 1)")
    te_input_arcsec: float = _p(0.0, "arcsec", CALIBRATED, "transmission error, motor order (first stage runout)")
    # motor torque ripple (N m, output side)
    ripple_1_nm: float = _p(0.0, "N m", CALIBRATED, "motor torque ripple, once per motor turn")
    ripple_2_nm: float = _p(10.9, "N m", CALIBRATED, "motor torque ripple, twice per motor turn (misalignment)")
    ripple_elec_nm: float = _p(0.0, "N m", CALIBRATED, "motor torque ripple at 2 p per motor turn (current gain "
                               "mismatch)")
    pole_pairs: int = _p(4, "-", "chosen: an 8-pole servo motor", "pole pairs p")
    # drive
    current_bw_hz: float = _p(1000.0, "Hz", "chosen: typical current-loop bandwidth of a servo drive (1-3 kHz)",
                              "current loop, first-order lag")
    torque_lsb_nm: float = _p(0.05, "N m", "chosen: 1/64 of the 3.2 N m rated motor torque over 121, about 13 bits "
                              "over +-rated", "torque command resolution")
    encoder_bits: int = _p(17, "bit", "chosen: a common servo-motor encoder (counts per motor turn 2^17)",
                           "motor encoder resolution")
    encoder_noise_counts: float = _p(0.5, "counts", "chosen", "encoder noise (RMS)")
    # accelerometer
    sensor_radius_m: float = _p(1.0, "m", "chosen: on the 1.3 m arm (Table 1)", "sensor radius r_s")
    noise_g: float = _p(5e-4, "g", "chosen: 25 ug/sqrt(Hz) over 400 Hz", "accelerometer white noise (RMS)")
    drift_g: float = _p(2e-3, "g", "chosen (section IV-B names the thermal zero drift)", "zero drift, exponential part")
    drift_tau_s: float = _p(300.0, "s", "chosen", "zero drift time constant")
    drift_rate_g_per_s: float = _p(1e-3 / 600.0, "g/s", "chosen", "zero drift, linear part")

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not math.isfinite(v):
                raise ValueError(f"rig parameter {f.name} = {v} is not finite")
        positive = ("ratio", "pins", "j_arm_kgm2", "j_motor_kgm2", "k_nm_per_rad", "current_bw_hz",
                    "stribeck_rad_s", "pole_pairs", "encoder_bits")
        for name in positive:
            if getattr(self, name) <= 0:
                raise ValueError(f"rig parameter {name} must be > 0, got {getattr(self, name)}")
        for f in fields(self):
            if f.name not in positive and f.name not in ("g_r_nm",) and getattr(self, f.name) < 0:
                raise ValueError(f"rig parameter {f.name} must be >= 0, got {getattr(self, f.name)}")

    @property
    def j1(self) -> float:
        """Motor side inertia referred to the output (kg m^2)."""
        return self.ratio ** 2 * self.j_motor_kgm2

    @property
    def mu(self) -> float:
        """Reduced inertia of the torsional mode, motor against arm (kg m^2)."""
        return self.j1 * self.j_arm_kgm2 / (self.j1 + self.j_arm_kgm2)

    @property
    def c_nms(self) -> float:
        """Damping of the torsional spring from the damping ratio (N m s/rad)."""
        return 2.0 * self.damping_ratio * math.sqrt(self.k_nm_per_rad * self.mu)

    @property
    def torsional_hz(self) -> float:
        """The free-free torsional mode (motor against arm)."""
        return math.sqrt(self.k_nm_per_rad / self.mu) / (2 * math.pi)

    def orders(self) -> dict[str, float]:
        """Excitation orders per motor turn: name -> order."""
        n, z = self.ratio, self.pins
        return {"output": 1.0 / n, "crank": z / n, "mesh": z * (z - 1) / n, "motor": 1.0,
                "electrical": 2.0 * self.pole_pairs}

    def with_(self, **kw: Any) -> RigParams:
        """A copy with the fields in `kw` replaced."""
        return replace(self, **kw)

    def as_dict(self) -> dict[str, Any]:
        """The parameters and the derived j1, c and torsional frequency, as a dict."""
        d = asdict(self)
        d.update(j1_kgm2=self.j1, c_nms=self.c_nms, torsional_hz=self.torsional_hz)
        return d


# Layout of the float64 parameter vector of the kernel.
_K, _C, _J1, _J2, _B1, _GR, _FC, _FS, _VS, _FPOS, _PINS, _B2, _WC = range(13)


@jitable.jitable
def _accel(args: tuple[Any, Any, Any], tq: float, q1: float, q2: float, v1: float, v2: float) -> tuple[float, float]:
    """The rig's (th1'', th2'') for rk4_step: args = (prm, te, rip), tq the shaft torque.

    te, rip: rows (amplitude, order per th1 radian, phase) of the
    transmission error (rad) and the motor ripple (N m). Plain arithmetic on
    indexable sequences: numba compiles it for float64 arrays, the
    interpreter runs the same code on lists (Python floats are faster there
    than numpy's).
    """
    prm, te, rip = args
    k, c, j1, j2 = prm[_K], prm[_C], prm[_J1], prm[_J2]
    b1, gr, fc, fs, vs = prm[_B1], prm[_GR], prm[_FC], prm[_FS], prm[_VS]
    fpos, pins, b2 = prm[_FPOS], prm[_PINS], prm[_B2]
    e = 0.0
    e_d = 0.0
    for i in range(len(te)):
        row = te[i]
        arg = row[1] * q1 + row[2]
        e += row[0] * math.sin(arg)
        e_d += row[0] * row[1] * math.cos(arg)
    r = 0.0
    for i in range(len(rip)):
        row = rip[i]
        r += row[0] * math.sin(row[1] * q1 + row[2])
    ts = k * (q1 - q2 - e) + c * (v1 - v2 - e_d * v1)
    u = v2 / vs
    level = fc
    if u * u < 50.0:
        level += (fs - fc) * math.exp(-u * u)
    level *= 1.0 + fpos * math.cos(pins * q1 + 0.5)
    u *= 20.0  # the sign, smoothed over 1/20 of the Stribeck velocity
    if u > 20.0:
        sgn = 1.0
    elif u < -20.0:
        sgn = -1.0
    else:
        sgn = math.tanh(u)
    a1 = (tq + r - ts - b1 * v1) / j1
    a2 = (ts - level * sgn - b2 * v2 - gr * math.cos(q2)) / j2
    return a1, a2


@jitable.jitable
def _rk4_period(x: Any, prm: Any, te: Any, rip: Any, tau_q: float, h: float, n: int) -> float:
    """Advance x = [th1, th2, w1, w2, tau_m] by h seconds in n RK4 steps (haac.plant.rk4)
    with the quantised command tau_q held; returns th2'' at the end.

    The shaft torque tau_m follows tau_q through the current loop (exact
    first-order response at each stage's time).
    """
    wc = prm[_WC]
    th1, th2, w1, w2, tm = x[0], x[1], x[2], x[3], x[4]
    dt = h / n
    decay = math.exp(-wc * dt)
    half = math.exp(-0.5 * wc * dt)
    args = (prm, te, rip)
    for _ in range(n):
        t_end = tau_q + (tm - tau_q) * decay
        th1, th2, w1, w2 = rk4_step(_accel, args, tm, tau_q + (tm - tau_q) * half, t_end, th1, th2, w1, w2, dt)
        tm = t_end
    _, a2 = _accel(args, tm, th1, th2, w1, w2)
    x[0] = th1
    x[1] = th2
    x[2] = w1
    x[3] = w2
    x[4] = tm
    return a2


def _cache_writable() -> bool:
    """Whether numba could keep its cache: NUMBA_CACHE_DIR, or the __pycache__
    next to this file. Checked before importing numba, whose import alone
    takes a minute in an emulated guest."""
    d = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(os.path.dirname(os.path.abspath(__file__)), "__pycache__")
    while not os.path.isdir(d):
        parent = os.path.dirname(d)
        if parent == d:
            return False
        d = parent
    return os.access(d, os.W_OK)


def _compiled(f: Callable[..., float]) -> Callable[..., float] | None:
    """f compiled by numba with an on-disk cache, or None where it cannot be. numba checks only
    this file for changes: the compiled function closes over a hash of haac.plant.rk4, which it
    inlines, so editing that compiles it again."""
    if not _cache_writable():
        return None
    try:
        import numba
        jitable.register()
        sources = hashlib.sha256(Path(rk4mod.__file__).read_bytes()).hexdigest()

        def kernel(x: Any, prm: Any, te: Any, rip: Any, tau_q: float, h: float, n: int) -> float:
            if len(sources) == 0:  # the hash is part of the cache key
                return 0.0
            return f(x, prm, te, rip, tau_q, h, n)

        compiled: Callable[..., float] = numba.njit(cache=True, nogil=True)(kernel)
        return compiled
    except Exception:  # noqa: BLE001 - no numba, or no cache location (read-only tree)
        return None


_KERNEL: Callable[..., float] | None = None


def _kernel() -> Callable[..., float]:
    """The period kernel: compiled once per process when numba can cache it,
    else interpreted (a read-only checkout, as in the QEMU guest, runs the
    same code, slower)."""
    global _KERNEL
    if _KERNEL is None:
        fast = _compiled(_rk4_period)
        if fast is not None:
            try:
                x = np.zeros(5)
                fast(x, np.ones(13), np.zeros((0, 3)), np.zeros((0, 3)), 0.0, 1e-3, 1)
            except Exception:  # noqa: BLE001 - compilation or cache failure: interpret
                fast = None
        _KERNEL = fast or _rk4_period
    return _KERNEL


class RigPlant:
    """The rig, stepped once per control period with the drive's torque (a
    haac.plant.base.Plant of one joint, the motor angle over N, with the accelerometer on
    the arm: haac.plant.base.Accelerometer).

    Parameters
    ----------
    params : RigParams or None
        The rig's parameters; None for the defaults (docs/rig.md).
    substeps : int
        RK4 steps per control period, >= 1.
    seed : int
        Seed of the encoder's and the accelerometer's noise.
    period_s : float
        The control period, s, > 0 (the encoder's velocity difference divides by it).
    """

    n = 1
    model = "rig1"

    def __init__(self, params: RigParams | None = None, substeps: int = 4, seed: int = 1,
                 period_s: float = 1.25e-3) -> None:
        self.p = params or RigParams()
        self.substeps = int(substeps)
        self.period_s = float(period_s)
        if self.substeps < 1 or not self.period_s > 0:
            raise ValueError("substeps >= 1 and period_s > 0 required")
        self.state: Any = np.zeros(5)  # th1, th2, w1, w2 (rad, rad/s, output side), tau_m (N m)
        self.t = 0.0
        self.rng = np.random.default_rng(seed)
        self.last_acc2 = 0.0
        self._q_prev: float | None = None
        p = self.p
        self._prm: Any = np.zeros(13)
        self._prm[[_K, _C, _J1, _J2, _B1, _GR, _FC, _FS, _VS, _FPOS, _PINS, _B2, _WC]] = [
            p.k_nm_per_rad, p.c_nms, p.j1, p.j_arm_kgm2, p.b1_nms, p.g_r_nm, p.fc_nm, p.fs_nm, p.stribeck_rad_s,
            p.friction_pos, p.pins, p.b2_nms, 2 * math.pi * p.current_bw_hz]
        z = float(p.pins)
        self._te: Any = np.array([(a * ARCSEC_RAD, o, ph) for a, o, ph in (
            (p.te_out_arcsec, 1.0, 0.3), (p.te_crank_arcsec, z, 1.1), (p.te_mesh_arcsec, z * (z - 1), 2.3),
            (p.te_input_arcsec, p.ratio, 0.4))
            if a > 0], dtype=np.float64).reshape(-1, 3)
        self._rip: Any = np.array([(a, o * p.ratio, ph) for a, o, ph in (
            (p.ripple_1_nm, 1.0, 0.7), (p.ripple_2_nm, 2.0, 2.9), (p.ripple_elec_nm, 2.0 * p.pole_pairs, 1.9)) if a > 0],
            dtype=np.float64).reshape(-1, 3)
        self._counts_per_rad = 2.0 ** p.encoder_bits / (2 * math.pi)
        self._step = _kernel()
        if self._step is _rk4_period:  # interpreted: Python floats
            self.state = self.state.tolist()
            self._prm = self._prm.tolist()
            self._te = self._te.tolist()
            self._rip = self._rip.tolist()

    @property
    def x(self) -> list[float]:
        """[th1, th2, w1, w2] (rad, rad/s, output side)."""
        return [float(v) for v in self.state[:4]]

    @property
    def q(self) -> tuple[float]:
        """The joint's position the drive controls: th1, the motor angle over N (rad)."""
        return (float(self.state[0]),)

    @property
    def qd(self) -> tuple[float]:
        """Its velocity th1' (rad/s)."""
        return (float(self.state[2]),)

    @property
    def tau_m(self) -> float:
        """Torque at the shaft after the current loop (N m, output side)."""
        return float(self.state[4])

    def step(self, tau: Sequence[float], h: float) -> None:
        """Apply the drive's torque command ``tau[0]`` (N m) for ``h`` seconds.

        Parameters
        ----------
        tau : sequence of float
            The torque command of the one joint, N m, output side (quantised to
            ``torque_lsb_nm`` before the current loop).
        h : float
            The control period, s.
        """
        lsb = self.p.torque_lsb_nm
        tau_q = round(float(tau[0]) / lsb) * lsb if lsb > 0 else float(tau[0])
        self.last_acc2 = float(self._step(self.state, self._prm, self._te, self._rip, tau_q, float(h),
                                          self.substeps))
        self.t += h

    # -- measurements ----------------------------------------------------------

    def encoder(self) -> tuple[float, float]:
        """(position, velocity) the drive receives, output side (rad, rad/s):
        the motor encoder's count (with noise) over N, and the backward
        difference of that over the control period."""
        p = self.p
        # one draw per call whatever the amplitude: runs that differ only in
        # amplitudes see the same noise sequence
        cnt = self.state[0] * p.ratio * self._counts_per_rad + p.encoder_noise_counts * float(self.rng.standard_normal())
        q = math.floor(cnt) / (self._counts_per_rad * p.ratio)
        qd = float(self.state[2]) if self._q_prev is None else (q - self._q_prev) / self.period_s
        self._q_prev = q
        return q, qd

    def sense(self) -> tuple[tuple[float], tuple[float]]:
        """The encoder's reading as (positions, velocities) of the one joint."""
        q, qd = self.encoder()
        return (q,), (qd,)

    def accel_g(self) -> float:
        """Circumferential acceleration at the sensor (g), with noise and drift."""
        p = self.p
        a = p.sensor_radius_m * self.last_acc2 / G_MPS2
        drift = p.drift_g * (1.0 - math.exp(-self.t / p.drift_tau_s)) + p.drift_rate_g_per_s * self.t
        return a + drift + p.noise_g * float(self.rng.standard_normal())

    def motor_rpm(self) -> float:
        """The motor's speed now (rpm)."""
        return float(self.state[2]) * self.p.ratio * 60.0 / (2 * math.pi)


# ---- what the drive tracks on the rig -------------------------------------------------------

def joint_rate(rpm: float, ratio: float) -> float:
    """The joint's rate (rad/s) at motor speed `rpm` through a reducer of `ratio`.

    Parameters
    ----------
    rpm : float
        The motor's speed, rpm.
    ratio : float
        The reducer's ratio N (motor turns per joint turn).
    """
    return rpm * 2.0 * math.pi / 60.0 / ratio


class Ramp:
    """The joint at constant rates in segments (a haac.plant.base.Reference): the drive's
    trajectory is a ramp (amplitude 0) whose rate a TrajSet changes at each segment's first
    step, so the reference stays continuous; the host's copy is q_d = q_s + w_s (k - k_s) h in
    segment s.

    Parameters
    ----------
    rates_rad_s : sequence of float
        The joint's rate in each segment.
    starts : sequence of int
        The first step of each segment (the first is 0).
    """

    def __init__(self, rates_rad_s: Sequence[float], starts: Sequence[int]) -> None:
        if len(rates_rad_s) != len(starts) or not starts or starts[0] != 0 or list(starts) != sorted(set(starts)):
            raise ValueError("Ramp: one increasing start step per rate, the first 0")
        self.rates = [float(w) for w in rates_rad_s]
        self.starts = [int(k) for k in starts]
        traj: list[TrajField] = [(0, frames.TRAJ_AMP, 0.0), (0, frames.TRAJ_FREQ, 0.0),
                                 (0, frames.TRAJ_PHASE, 0.0), (0, frames.TRAJ_OFFSET, 0.0),
                                 (0, frames.TRAJ_RATE, self.rates[0])]
        traj += [(1, field_id, 0.0) for field_id in (frames.TRAJ_AMP, frames.TRAJ_FREQ, frames.TRAJ_PHASE,
                                                     frames.TRAJ_OFFSET, frames.TRAJ_RATE)]
        self.traj: Sequence[TrajField] = traj
        self._h = math.nan  # the period the segments' start positions _q0 are for
        self._q0: list[float] = []

    def at(self, k: int, h: float) -> tuple[float]:
        """q_d at step k of period h.

        Parameters
        ----------
        k : int
            The step (0 at the start of the run).
        h : float
            The control period, s.

        Returns
        -------
        tuple of float
            (q_d,), rad.
        """
        if h != self._h:
            self._h = h
            self._q0 = [0.0]
            for i in range(len(self.rates) - 1):
                self._q0.append(self._q0[-1] + self.rates[i] * (self.starts[i + 1] - self.starts[i]) * h)
        s = bisect.bisect_right(self.starts, k) - 1
        return (self._q0[s] + self.rates[s] * (k - self.starts[s]) * h,)

    def frames(self) -> list[Scheduled]:
        """The TrajSet of each later segment's rate, at its first step."""
        return [(k, frames.TRAJ_SET_ID, frames.encode_traj_set(0, frames.TRAJ_RATE, w))
                for k, w in zip(self.starts[1:], self.rates[1:])]


# ---- the firmware model rig1 -------------------------------------------------------------------

DISTURBANCES = {0: "the rig's own: transmission error, torque ripple, friction, residual gravity (docs/rig.md)"}
SIM_SPEED_RPM = 600.0  # haac sim --model rig1: the motor speed of the ramp (Table 2's lowest common speed)


def rigid_p(p: RigParams) -> tuple[float, float, float]:
    """The rig's parameters in the firmware model's terms (J q'' + b q' + g_r cos q = tau):
    J = J1 + J2, b = b1 + b2, g_r (the flexible rig seen as one rigid body)."""
    return p.j1 + p.j_arm_kgm2, p.b1_nms + p.b2_nms, p.g_r_nm


def _check(sc: PlantSetup) -> None:
    if any(e != 0.0 for e in sc.plant_error_pct):
        raise ValueError("plant_error_pct: the rig1 model takes no plant errors (its parameters: haac rig params)")


def _make(sc: PlantSetup) -> RigPlant:
    return RigPlant(substeps=sc.substeps, seed=sc.seed, period_s=sc.h)


def _reference(sc: PlantSetup) -> Ramp:
    return Ramp([joint_rate(SIM_SPEED_RPM, RigParams().ratio)], [0])


def _p_true(sc: PlantSetup) -> tuple[float, ...]:
    return rigid_p(RigParams())


RIG1 = PlantModel("rig1", 1, f"the section IV test rig (one joint; haac sim: a ramp at {SIM_SPEED_RPM:g} rpm)",
                  DISTURBANCES, 0, _make, _reference, _p_true, _check)
