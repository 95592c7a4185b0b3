"""The estimate of P from a recording (docs/identification.md, eqs. I6-I10).

1. Zero-phase low-pass (Butterworth, scipy.signal.sosfiltfilt) of the measured q (and q') and
   of the applied torque alike ("parallel filtering": the same filter on both sides of
   tau = Phi P keeps the equation exact in the pass band); q' the central difference of the
   filtered q (``velocity="position"``, the default) or the drive's filtered q'
   (``velocity="drive"``), q'' the difference of that q' over a step.
2. The regressor at the middle of each period, where the torque of that period acts (zero-order
   hold): q, q' averaged over the step's ends, q'' the step's mean acceleration.
3. Decimation to four times the cut-off, so that the residuals of the rows kept are close to
   uncorrelated and the intervals mean what they say.
4. Ordinary least squares, the residual's standard deviation per joint, then weighted least
   squares with those weights (each joint's rows divided by its sigma): P-hat, its covariance
   s^2 (A^T A)^-1, the 95 % intervals (Student t), the condition number, the residual RMS.
5. Physical consistency: D(q; P-hat) positive definite over the workspace (a grid of the
   positions within the limits), and for the arm over every q (p1 p2 > p3^2, p2 > 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from haac.errors import HaacError
from haac.ident import model as modelmod


@dataclass
class Settings:
    """The estimator's settings.

    Parameters
    ----------
    cutoff_hz : float
        The zero-phase low-pass's cut-off.
    order : int
        Its order (sosfiltfilt doubles it).
    trim_s : float
        Seconds dropped at both ends (the filter's edges).
    decimate : int or None
        Keep every decimate-th row (None: 4 x cut-off rate, rounded).
    weighted : bool
        Weighted least squares (else ordinary).
    velocity : {"position", "drive"}
        Where q' comes from: the filtered q differentiated, or the drive's q' filtered.
    """
    cutoff_hz: float = 5.0
    order: int = 4
    trim_s: float = 1.0
    decimate: int | None = None
    weighted: bool = True
    velocity: str = "position"

    def step(self, h: float) -> int:
        """The decimation for period h."""
        return self.decimate or max(1, int(round(1.0 / (h * 4.0 * self.cutoff_hz))))


def filtered(x: np.ndarray, h: float, s: Settings) -> np.ndarray:
    """x (N, n) through the zero-phase Butterworth low-pass, padded by three time constants.

    Parameters
    ----------
    x : numpy.ndarray
        Samples, (N, n), one row per control step.
    h : float
        The control period, s.
    s : Settings
        The low-pass's cut-off and order.
    """
    from scipy.signal import butter, sosfiltfilt

    sos = butter(s.order, s.cutoff_hz, fs=1.0 / h, output="sos")
    pad = min(len(x) - 1, int(3.0 / (s.cutoff_hz * h)))
    return sosfiltfilt(sos, x, axis=0, padlen=pad)


def rows(rec, model: str, s: Settings) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Phi (K, n, m), tau (K, n), t (K,)) of the decimated mid-period rows (steps 1-3).

    Parameters
    ----------
    rec : Recording
        The run (haac.ident.record).
    model : str
        The drive's model.
    s : Settings
        The estimator's settings.
    """
    h = rec.h
    q = filtered(rec.q_rad, h, s)
    v = np.gradient(q, h, axis=0) if s.velocity == "position" else filtered(rec.qdot_rad_s, h, s)
    tau = filtered(rec.tau_nm, h, s)
    qm = 0.5 * (q[:-1] + q[1:])
    vm = 0.5 * (v[:-1] + v[1:])
    am = np.diff(v, axis=0) / h
    trim = int(round(s.trim_s / h))
    keep = np.arange(trim, len(am) - trim, s.step(h))
    phi = modelmod.regressor(model, qm[keep], vm[keep], vm[keep], am[keep])
    return phi, tau[:-1][keep], (keep + 0.5) * h


@dataclass
class Estimate:
    """P-hat and what comes with it (ident.json)."""
    p_hat: np.ndarray
    cov: np.ndarray
    ci95: np.ndarray          # (m, 2): lower and upper bound
    cond: float
    residual_rms_nm: np.ndarray
    sigma_nm: np.ndarray
    rows: int
    dof: int
    phi: np.ndarray
    tau: np.ndarray
    t_s: np.ndarray


def least_squares(phi: np.ndarray, tau: np.ndarray, weighted: bool = True) -> Estimate:
    """Step 4 on the rows phi (K, n, m), tau (K, n); HaacError if the rows cannot determine P.

    Parameters
    ----------
    phi : numpy.ndarray
        The regressor rows, (K, n, m).
    tau : numpy.ndarray
        The torques, (K, n), N m.
    weighted : bool
        Weighted least squares (each joint's rows over its residual's sigma); else ordinary.
    """
    from scipy.stats import t as student

    k, n, m = phi.shape
    A = phi.reshape(-1, m)
    y = tau.reshape(-1)
    if A.shape[0] <= m or np.linalg.matrix_rank(A) < m:
        raise HaacError(f"the recording's {A.shape[0]} regressor rows have rank "
                        f"{np.linalg.matrix_rank(A) if A.size else 0} < {m}: P is not determined")
    p0 = np.linalg.lstsq(A, y, rcond=None)[0]
    r0 = (y - A @ p0).reshape(k, n)
    dof = A.shape[0] - m
    sigma = np.sqrt(np.sum(r0 ** 2, axis=0) / k * (k * n / dof))
    if weighted and np.all(sigma > 0):
        w = np.tile(1.0 / sigma, k)
    else:
        w = np.ones(k * n)
    Aw, yw = A * w[:, None], y * w
    p = np.linalg.lstsq(Aw, yw, rcond=None)[0]
    rw = yw - Aw @ p
    s2 = float(rw @ rw) / dof
    cov = s2 * np.linalg.inv(Aw.T @ Aw)
    half = student.ppf(0.975, dof) * np.sqrt(np.diag(cov))
    r = (y - A @ p).reshape(k, n)
    sv = np.linalg.svd(A, compute_uv=False)
    return Estimate(p, cov, np.column_stack([p - half, p + half]), float(sv[0] / sv[-1]),
                    np.sqrt(np.mean(r ** 2, axis=0)), sigma, int(A.shape[0]), int(dof), phi, tau, np.zeros(0))


def identify(rec, model: str, s: Settings | None = None) -> Estimate:
    """Steps 1-4 on a Recording (haac.ident.record).

    Parameters
    ----------
    rec : Recording
        The run.
    model : str
        The drive's model.
    s : Settings, optional
        The estimator's settings (default Settings()).
    """
    s = s or Settings()
    phi, tau, t = rows(rec, model, s)
    if len(t) == 0:
        raise HaacError(f"the recording ({len(rec.tau_nm) * rec.h:.2f} s) is shorter than the filter's "
                        f"edges ({2 * s.trim_s:g} s)")
    est = least_squares(phi, tau, s.weighted)
    est.t_s = t
    return est


def consistency(model: str, p, limits, points: int = 41) -> dict:
    """Step 5: the smallest eigenvalue of D(q; p) over a grid of the workspace, where it is, and
    (arm) whether D is positive definite for every q.

    Parameters
    ----------
    model : str
        The drive's model.
    p : sequence of float
        The parameters P.
    limits : Limits
        The joints' position limits: the workspace.
    points : int
        Grid points per joint.
    """
    info = modelmod.INFO[model]
    axes = [np.linspace(lo, hi, points) for lo, hi in zip(limits.q_min_rad, limits.q_max_rad)]
    q = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
    eig = np.linalg.eigvalsh(modelmod.inertia(model, p, q))[:, 0]
    i = int(np.argmin(eig))
    out = {"min_eig_kgm2": float(eig[i]), "at_q_rad": q[i].tolist(), "positive_definite_workspace": bool(eig[i] > 0),
           "grid_points": int(len(q))}
    if info.n == 2:
        out["positive_definite_all_q"] = bool(p[1] > 0 and p[0] > 0 and p[0] * p[1] > p[2] ** 2)
    return out


def within(est: Estimate, truth) -> list[bool]:
    """Whether each true parameter lies in its 95 % interval.

    Parameters
    ----------
    est : Estimate
        The estimate.
    truth : sequence of float
        The true parameters.
    """
    return [bool(lo <= x <= hi) for (lo, hi), x in zip(est.ci95, truth)]


def relative_error_pct(p_hat, truth) -> list[float]:
    """100 (p-hat - p) / p per parameter (NaN where p is 0).

    Parameters
    ----------
    p_hat : sequence of float
        The estimate.
    truth : sequence of float
        The true parameters.
    """
    return [float(100.0 * (a - b) / b) if b != 0 else math.nan for a, b in zip(p_hat, truth)]
