"""The identification excitation: a finite Fourier series per joint (Swevers' form), run by the
drive's trajectory generator (firmware/core/traj.c, TrajSet fields 6-16).

    q_i(t)   = q0_i + sum_l [a_il / (w l) sin(l w t) - b_il / (w l) cos(l w t)]
    q_i'(t)  = sum_l [a_il cos(l w t) + b_il sin(l w t)]
    q_i''(t) = sum_l [-a_il w l sin(l w t) + b_il w l cos(l w t)]

with w = 2 pi f and l = 1..L (docs/identification.md, eqs. I1-I3). The series is periodic; with
sum_l a_il = 0 and sum_l l b_il = 0 it starts (and ends every period) at rest with zero
acceleration, so the joint starts from standstill at q(0). ``optimize`` chooses a, b and q0 for
the smallest condition number of the regressor stacked over one period (I4), within the
joint's position, velocity and acceleration limits (linear constraints on a time grid), with
scipy.optimize's SLSQP from several seeded starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from haac.errors import UsageError
from haac.ident import model as modelmod
from haac.proto import frames

HARMONICS_MAX = 5          # TRAJ_HARMONICS of firmware/core/traj_params.h
FIELD_FOURIER_HZ = 6       # TrajSet.Field: FourierHz, FourierA1.., FourierB1..
FIELD_A1 = 7
FIELD_B1 = FIELD_A1 + HARMONICS_MAX
TWO_PI = 2.0 * math.pi
COND_MAX = 100.0           # an excitation worse than this is refused (docs/identification.md)


@dataclass
class Limits:
    """The joint's motion limits the excitation stays within.

    Parameters
    ----------
    q_min_rad, q_max_rad : tuple of float
        Position range per joint.
    qdot_max_rad_s, qddot_max_rad_s2 : tuple of float
        Largest |q'| and |q''| per joint.
    """
    q_min_rad: tuple
    q_max_rad: tuple
    qdot_max_rad_s: tuple
    qddot_max_rad_s2: tuple

    def as_dict(self) -> dict:
        """The limits as JSON-ready lists."""
        return {k: [float(x) for x in getattr(self, k)] for k in
                ("q_min_rad", "q_max_rad", "qdot_max_rad_s", "qddot_max_rad_s2")}


def default_limits(model: str) -> Limits:
    """The arm's default limits: +-1.2 rad (the paper's trajectory spans +-1 rad), 2 pi rad/s and
    4 pi^2 rad/s^2 (the peaks of eq. (23), 1 rad at 1 Hz) per joint (docs/identification.md)."""
    n = modelmod.INFO[model].n
    return Limits((-1.2,) * n, (1.2,) * n, (TWO_PI,) * n, (TWO_PI ** 2,) * n)


@dataclass
class Excitation:
    """A Fourier-series excitation of n joints.

    Parameters
    ----------
    fundamental_hz : float
        f, the series' fundamental (its period 1 / f).
    a, b : numpy.ndarray, shape (n, L)
        Velocity amplitudes of the cosines and sines, rad/s.
    q0 : numpy.ndarray, shape (n,)
        Offsets, rad.
    periods : int
        Periods the drive runs.
    """
    fundamental_hz: float
    a: np.ndarray
    b: np.ndarray
    q0: np.ndarray
    periods: int = 4
    cond: float | None = field(default=None, compare=False)

    def __post_init__(self):
        self.a = np.atleast_2d(np.asarray(self.a, dtype=float))
        self.b = np.atleast_2d(np.asarray(self.b, dtype=float))
        self.q0 = np.asarray(self.q0, dtype=float).ravel()

    @property
    def n(self) -> int:
        """Joints."""
        return self.a.shape[0]

    @property
    def harmonics(self) -> int:
        """L."""
        return self.a.shape[1]

    @property
    def period_s(self) -> float:
        """One period, s."""
        return 1.0 / self.fundamental_hz

    @property
    def duration_s(self) -> float:
        """The whole excitation, s."""
        return self.periods * self.period_s

    def as_float32(self) -> Excitation:
        """The excitation as the drive holds it (TrajSet values are float32)."""
        f32 = lambda x: np.asarray(x, dtype=np.float32).astype(float)  # noqa: E731
        return Excitation(float(np.float32(self.fundamental_hz)), f32(self.a), f32(self.b), f32(self.q0),
                          self.periods, self.cond)

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q', q'') at times t, each of shape (len(t), n) (I1-I3).

        Parameters
        ----------
        t : array_like
            Times, s.
        """
        t = np.asarray(t, dtype=float)
        w = TWO_PI * self.fundamental_hz
        ls = np.arange(1, self.harmonics + 1)
        x = np.outer(t, w * ls)
        s, c = np.sin(x), np.cos(x)
        wl = w * ls
        q = self.q0 + s @ (self.a / wl).T - c @ (self.b / wl).T
        qd = c @ self.a.T + s @ self.b.T
        qdd = -s @ (self.a * wl).T + c @ (self.b * wl).T
        return q, qd, qdd

    def traj_fields(self) -> list[tuple[int, int, float]]:
        """(joint, TrajSet.Field, value) that make the drive run this excitation and nothing else
        (the sine's amplitude and frequency and the ramp zero, the offset q0)."""
        out = []
        for j in range(self.n):
            out += [(j, frames.TRAJ_AMP, 0.0), (j, frames.TRAJ_FREQ, 0.0), (j, frames.TRAJ_PHASE, 0.0),
                    (j, frames.TRAJ_OFFSET, float(self.q0[j])), (j, frames.TRAJ_RATE, 0.0),
                    (j, FIELD_FOURIER_HZ, float(self.fundamental_hz))]
            for l in range(HARMONICS_MAX):
                a = float(self.a[j, l]) if l < self.harmonics else 0.0
                b = float(self.b[j, l]) if l < self.harmonics else 0.0
                out += [(j, FIELD_A1 + l, a), (j, FIELD_B1 + l, b)]
        return out

    def as_dict(self) -> dict:
        """The excitation as JSON-ready values."""
        return {"fundamental_hz": float(self.fundamental_hz), "harmonics": self.harmonics,
                "periods": int(self.periods), "duration_s": self.duration_s,
                "a_rad_s": self.a.tolist(), "b_rad_s": self.b.tolist(), "q0_rad": self.q0.tolist(),
                "cond": self.cond}

    @classmethod
    def from_dict(cls, d: dict) -> Excitation:
        """The excitation of `as_dict` (or of ident.json's ``excitation``); KeyError/ValueError if
        it is not one."""
        return cls(float(d["fundamental_hz"]), np.array(d["a_rad_s"], dtype=float), np.array(d["b_rad_s"], dtype=float),
                   np.array(d["q0_rad"], dtype=float), int(d.get("periods", 4)), d.get("cond"))


def grid(exc_or_hz, points: int) -> np.ndarray:
    """`points` times over one period (end excluded), s.

    Parameters
    ----------
    exc_or_hz : Excitation or float
        The excitation, or its fundamental frequency, Hz.
    points : int
        Samples over the period.
    """
    hz = exc_or_hz.fundamental_hz if isinstance(exc_or_hz, Excitation) else float(exc_or_hz)
    return np.arange(points) / (points * hz)


def violations(exc: Excitation, limits: Limits, model: str, points: int = 4000) -> list[str]:
    """What of the excitation (as the drive holds it) leaves the limits, one text per violation:
    positions, velocities, accelerations on a fine grid over one period, the start at rest,
    and the torque the catalogue model needs against the drive's rated torque.

    Parameters
    ----------
    exc : Excitation
        The excitation (checked as float32, as the drive holds it).
    limits : Limits
        The joints' limits.
    model : str
        The drive's model (its catalogue parameters give the torque).
    points : int
        Samples of the grid over one period.
    """
    e = exc.as_float32()
    t = grid(e, points)
    q, qd, qdd = e.evaluate(t)
    out = []
    for j in range(e.n):
        lo, hi = limits.q_min_rad[j], limits.q_max_rad[j]
        if q[:, j].min() < lo - 1e-9 or q[:, j].max() > hi + 1e-9:
            out.append(f"joint {j + 1} moves over {q[:, j].min():.3f}..{q[:, j].max():.3f} rad, outside its "
                       f"limits {lo:g}..{hi:g} rad")
        v = np.abs(qd[:, j]).max()
        if v > limits.qdot_max_rad_s[j] + 1e-9:
            out.append(f"joint {j + 1} reaches |q'| = {v:.3f} rad/s, beyond its limit {limits.qdot_max_rad_s[j]:g}")
        acc = np.abs(qdd[:, j]).max()
        if acc > limits.qddot_max_rad_s2[j] + 1e-9:
            out.append(f"joint {j + 1} reaches |q''| = {acc:.3f} rad/s^2, beyond its limit "
                       f"{limits.qddot_max_rad_s2[j]:g}")
    _, qd0, qdd0 = e.evaluate([0.0])
    if np.abs(qd0).max() > 1e-3 or np.abs(qdd0).max() > 1e-2:
        out.append(f"it does not start at rest (q'(0) = {np.round(qd0[0], 4).tolist()} rad/s, q''(0) = "
                   f"{np.round(qdd0[0], 4).tolist()} rad/s^2): sum_l a_l and sum_l l b_l must be 0")
    info = modelmod.INFO[model]
    tau = np.einsum("knm,m->kn", modelmod.regressor(model, q, qd, qd, qdd), info.nominal)
    for j in range(e.n):
        peak = np.abs(tau[:, j]).max()
        if peak > info.rated_nm[j]:
            out.append(f"joint {j + 1} needs about {peak:.0f} N m (catalogue model), beyond the drive's rated "
                       f"{info.rated_nm[j]:g} N m")
    return out


def stacked_regressor(exc: Excitation, model: str, points: int) -> np.ndarray:
    """The regressor (I4) of the desired motion, stacked over `points` samples of one period:
    shape (points * n, m).

    Parameters
    ----------
    exc : Excitation
        The excitation.
    model : str
        The drive's model.
    points : int
        Samples over one period.
    """
    q, qd, qdd = exc.evaluate(grid(exc, points))
    phi = modelmod.regressor(model, q, qd, qd, qdd)
    return phi.reshape(-1, phi.shape[-1])


def condition(exc: Excitation, model: str, points: int = 200) -> float:
    """cond(Phi stacked over one period), the 2-norm condition number (I5); inf if singular.

    Parameters
    ----------
    exc : Excitation
        The excitation.
    model : str
        The drive's model.
    points : int
        Samples over one period.
    """
    s = np.linalg.svd(stacked_regressor(exc, model, points), compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else math.inf


def optimize(model: str, limits: Limits, fundamental_hz: float = 0.2, harmonics: int = 5, periods: int = 4,
             starts: int = 4, seed: int = 1, margin: float = 0.05, points: int = 100) -> Excitation:
    """The excitation of least cond(Phi) within the limits (shrunk by `margin` for the tracking
    error), from `starts` seeded starts of SLSQP; UsageError if none is feasible.

    Parameters
    ----------
    model : str
        The drive's model.
    limits : Limits
        The joint's limits.
    fundamental_hz : float
        The series' fundamental f.
    harmonics : int
        L, 1..5.
    periods : int
        Periods the drive will run.
    starts : int
        Random starts.
    seed : int
        Seed of the starts (the result is reproducible).
    margin : float
        Fraction of each limit kept free.
    points : int
        Time grid per period for the objective and the constraints.
    """
    from scipy.optimize import minimize

    info = modelmod.INFO[model]
    n, L = info.n, harmonics
    w = TWO_PI * fundamental_hz
    ls = np.arange(1, L + 1)
    t = grid(fundamental_hz, points)
    x = np.outer(t, w * ls)
    S, C = np.sin(x), np.cos(x)
    nv = 2 * L + 1  # per joint: a (L), b (L), q0

    def unpack(v):
        v = v.reshape(n, nv)
        return v[:, :L], v[:, L:2 * L], v[:, 2 * L]

    # q, q', q'' of joint j on the grid as linear maps of its variables
    Mq = np.hstack([S / (w * ls), -C / (w * ls), np.ones((points, 1))])
    Mv = np.hstack([C, S, np.zeros((points, 1))])
    Ma = np.hstack([-S * (w * ls), C * (w * ls), np.zeros((points, 1))])
    qlo = np.asarray(limits.q_min_rad, float)
    qhi = np.asarray(limits.q_max_rad, float)
    mid, half = (qlo + qhi) / 2, (qhi - qlo) / 2 * (1 - margin)
    vmax = np.asarray(limits.qdot_max_rad_s, float) * (1 - margin)
    amax = np.asarray(limits.qddot_max_rad_s2, float) * (1 - margin)
    rows, rhs = [], []  # A x <= b
    for j in range(n):
        def place(M, sign, j=j):
            blk = np.zeros((points, n * nv))
            blk[:, j * nv:(j + 1) * nv] = sign * M
            return blk
        rows += [place(Mq, 1), place(Mq, -1), place(Mv, 1), place(Mv, -1), place(Ma, 1), place(Ma, -1)]
        rhs += [np.full(points, mid[j] + half[j]), np.full(points, -(mid[j] - half[j])),
                np.full(points, vmax[j]), np.full(points, vmax[j]), np.full(points, amax[j]), np.full(points, amax[j])]
    A, bvec = np.vstack(rows), np.concatenate(rhs)
    Eq = np.zeros((2 * n, n * nv))
    for j in range(n):
        Eq[2 * j, j * nv:j * nv + L] = 1.0                     # sum_l a_l = 0: q'(0) = 0
        Eq[2 * j + 1, j * nv + L:j * nv + 2 * L] = ls           # sum_l l b_l = 0: q''(0) = 0

    def objective(v):
        a, b, q0 = unpack(v)
        qs = q0 + S @ (a / (w * ls)).T - C @ (b / (w * ls)).T
        qd = C @ a.T + S @ b.T
        qdd = -S @ (a * w * ls).T + C @ (b * w * ls).T
        phi = modelmod.regressor(model, qs, qd, qd, qdd).reshape(-1, info.m)
        s = np.linalg.svd(phi, compute_uv=False)
        return math.log(s[0] / s[-1]) if s[-1] > 1e-12 else 60.0

    rng = np.random.default_rng(seed)
    best = None
    for _ in range(starts):
        v0 = np.zeros((n, nv))
        v0[:, :2 * L] = rng.standard_normal((n, 2 * L))
        v0[:, 2 * L] = mid
        v = v0.ravel()
        v -= Eq.T @ np.linalg.lstsq(Eq @ Eq.T, Eq @ v, rcond=None)[0]  # onto the equalities
        # scale the periodic part into the limits: a feasible start
        slack = A @ v - bvec
        if slack.max() > 0:
            base0 = v.copy().reshape(n, nv)
            base0[:, :2 * L] = 0
            base = base0.ravel()
            lo, hi = 0.0, 1.0
            for _ in range(40):
                mid_s = (lo + hi) / 2
                if (A @ (base + mid_s * (v - base)) - bvec).max() <= 0:
                    lo = mid_s
                else:
                    hi = mid_s
            v = base + 0.95 * lo * (v - base)
        res = minimize(objective, v, method="SLSQP",
                       constraints=[{"type": "ineq", "fun": lambda v: bvec - A @ v, "jac": lambda v: -A},
                                    {"type": "eq", "fun": lambda v: Eq @ v, "jac": lambda v: Eq}],
                       options={"maxiter": 200, "ftol": 1e-6})
        v = res.x
        if (A @ v - bvec).max() > 1e-7 or np.abs(Eq @ v).max() > 1e-7:
            continue
        f = objective(v)
        if best is None or f < best[0]:
            best = (f, v)
    if best is None:
        raise UsageError("no excitation within the limits: widen them (--q-range, --qdot-max, --qddot-max) or "
                         "change --fundamental-hz")
    a, b, q0 = unpack(best[1])
    exc = Excitation(fundamental_hz, a, b, q0, periods)
    exc.cond = condition(exc, model)
    sv = np.linalg.svd(stacked_regressor(exc, model, points), compute_uv=False)
    rank = int(np.sum(sv > sv[0] * 1e-9))
    if rank < info.m:
        raise UsageError(f"too little data for the regressor's rank: with {harmonics} harmonic(s) that start at rest "
                         f"(sum_l a_l = 0, sum_l l b_l = 0) the excitation's regressor has rank {rank} < {info.m}: "
                         "use more harmonics")
    if exc.cond > COND_MAX:
        raise UsageError(f"the limits leave no excitation that determines P: the best has cond {exc.cond:.3g} > "
                         f"{COND_MAX:g}; widen them (--q-range, --qdot-max, --qddot-max)")
    return exc
