"""The 2-link arm of eq. (1) with the true parameters of section III.

    D(q) qdd + C(q, qd) qd + G(q) + tau_d(t) = tau

D, C from eqs. (20)-(21); G with cos q1 in the first row (the Lagrangian of
the point-mass model; eq. (22) prints cos q2, see docs/interpretation.md) or,
with ``gravity="printed"``, as printed. Fixed-step RK4 with ``substeps`` per
control period and the torque held constant over the period (zero-order
hold). Written with scalar math: a 2x2 system does not profit from numpy, and
the module-level functions (``@jitable``) are what haac.run.fast compiles into
its loop; ``Arm2Plant`` calls the same functions from Python.

The reference of section III is eq. (23), ``Eq23``: the drive's trajectory (sine and
cosine of 2 pi t) and the host's copy of it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from haac.jitable import jitable
from haac.plant.base import PlantKernel, PlantModel, PlantSetup, Scheduled, TrajField
from haac.plant.rk4 import rk4_step
from haac.proto import frames

if TYPE_CHECKING:
    import numpy as np

P_TRUE = (11.6052, 3.9570, 5.1441)  # (m1+m2) l1^2, m2 l2^2, m2 l1 l2 (kg m^2)
G_MPS2 = 9.8
L1_M = 1.3
G1 = G_MPS2 / L1_M
TWO_PI = 2.0 * math.pi


DISTURBANCES: dict[int, str] = {
    0: "none",
    1: "eq. (26): [3 qd1 sin t, 3 qd2 cos t]",
    2: "eq. (27): [10 sin t, 10 sin t]",
    3: "eq. (28): [qd1 + 2 sin q1, 0.7 qd2 + 0.5 sin q2]",
}


@jitable
def time_terms(kind: int, t: float) -> tuple[float, float]:
    """(sin t, cos t) as far as disturbance ``kind`` needs them (else 0).

    Parameters
    ----------
    kind : int
        The disturbance, a key of DISTURBANCES.
    t : float
        Simulated time, s.
    """
    if kind == 1:
        return math.sin(t), math.cos(t)
    if kind == 2:
        return math.sin(t), 0.0
    return 0.0, 0.0


@jitable
def disturbance(kind: int, st: float, ct: float, q1: float, q2: float, v1: float,
                v2: float) -> tuple[float, float]:
    """tau_d of disturbance ``kind`` (a key of DISTURBANCES), N m; st, ct = time_terms(kind, t).

    Parameters
    ----------
    kind : int
        The disturbance, a key of DISTURBANCES (0 gives zero torque).
    st, ct : float
        sin t and cos t as `time_terms` gives them.
    q1, q2 : float
        Joint positions, rad.
    v1, v2 : float
        Joint velocities, rad/s.

    Returns
    -------
    tuple of float
        (tau_d1, tau_d2), N m.
    """
    if kind == 1:  # eq. (26) = (25)
        return 3.0 * v1 * st, 3.0 * v2 * ct
    if kind == 2:  # eq. (27)
        s = 10.0 * st
        return s, s
    if kind == 3:  # eq. (28)
        return v1 + 2.0 * math.sin(q1), 0.7 * v2 + 0.5 * math.sin(q2)
    return 0.0, 0.0


@jitable
def accel(args: tuple[float, float, float, bool, int, float, float], tt: tuple[float, float], q1: float, q2: float,
          v1: float, v2: float) -> tuple[float, float]:
    """qdd from eq. (1). The signature is rk4_step's.

    Parameters
    ----------
    args : tuple
        (p1, p2, p3, printed, kind, tau1, tau2): the parameters P (kg m^2), whether G is as
        eq. (22) prints it, the disturbance (a key of DISTURBANCES), the joint torques (N m).
    tt : tuple of float
        (st, ct) = time_terms(kind, t).
    q1, q2 : float
        Joint positions, rad.
    v1, v2 : float
        Joint velocities, rad/s.

    Returns
    -------
    tuple of float
        (qdd1, qdd2), rad/s^2.
    """
    p1, p2, p3, printed, kind, tau1, tau2 = args
    st, ct = tt
    c1 = math.cos(q1)
    s1 = math.sin(q1)
    c2 = math.cos(q2)
    s2 = math.sin(q2)
    c12 = c1 * c2 - s1 * s2  # cos(q1 + q2): two sin/cos pairs (one libm call each) instead of three calls
    d11 = p1 + p2 + 2.0 * p3 * c2
    d12 = p2 + p3 * c2
    d22 = p2
    # C(q, qd) qd
    cv1 = -p3 * s2 * (v2 * v1 + (v1 + v2) * v2)
    cv2 = p3 * s2 * v1 * v1
    g1 = p1 * G1 * (c2 if printed else c1) + p3 * G1 * c12
    g2 = p3 * G1 * c12
    td1, td2 = disturbance(kind, st, ct, q1, q2, v1, v2)
    r1 = tau1 - cv1 - g1 - td1
    r2 = tau2 - cv2 - g2 - td2
    det = d11 * d22 - d12 * d12
    return (d22 * r1 - d12 * r2) / det, (d11 * r2 - d12 * r1) / det


@jitable
def rk4(p1: float, p2: float, p3: float, printed: bool, kind: int, substeps: int, t: float, q1: float, q2: float,
        v1: float, v2: float, tau1: float, tau2: float, h: float) -> tuple[float, float, float, float, float]:
    """``substeps`` RK4 steps (haac.plant.rk4) over h seconds with the torque held. The
    disturbance's sin t, cos t are computed once per distinct t (the end of one substep is the
    start of the next).

    Parameters
    ----------
    p1, p2, p3 : float
        The parameters P, kg m^2.
    printed : bool
        G(q) as eq. (22) prints it (cos q2 in the first row) instead of cos q1.
    kind : int
        The disturbance, a key of DISTURBANCES.
    substeps : int
        RK4 steps over the period, >= 1.
    t : float
        Simulated time at the start, s.
    q1, q2 : float
        Joint positions at the start, rad.
    v1, v2 : float
        Joint velocities at the start, rad/s.
    tau1, tau2 : float
        Joint torques held over the period, N m.
    h : float
        The period, s.

    Returns
    -------
    tuple of float
        (t, q1, q2, v1, v2) at the end of the period.
    """
    dt = h / substeps
    half = 0.5 * dt
    args = (p1, p2, p3, printed, kind, tau1, tau2)
    t0 = time_terms(kind, t)
    for _ in range(substeps):
        th = t + half
        te = t + dt
        tm = time_terms(kind, th)
        t1 = time_terms(kind, te)
        q1, q2, v1, v2 = rk4_step(accel, args, t0, tm, t1, q1, q2, v1, v2, dt)
        t = te
        t0 = t1
    return t, q1, q2, v1, v2


@jitable
def advance(x: np.ndarray, args: tuple[float, float, float, bool, int, int], tau: np.ndarray, h: float) -> None:
    """The compiled loop's step (haac.plant.base.PlantKernel): `x` advanced by `rk4` in place.

    Parameters
    ----------
    x : numpy.ndarray
        The state [t, q1, q2, v1, v2] (s, rad, rad/s), float64, updated in place.
    args : tuple
        (p1, p2, p3, printed, kind, substeps), as `rk4` takes them.
    tau : numpy.ndarray
        The joint torques held over the period, N m, float64[2].
    h : float
        The period, s.
    """
    p1, p2, p3, printed, kind, substeps = args
    x[0], x[1], x[2], x[3], x[4] = rk4(p1, p2, p3, printed, kind, substeps, x[0], x[1], x[2], x[3], x[4], tau[0],
                                       tau[1], h)


class Arm2Plant:
    """The 2-link arm of eq. (1), stepped once per control period with the drive's torque
    (a haac.plant.base.CompiledPlant: ideal sensors).

    Parameters
    ----------
    disturbance : int
        A key of DISTURBANCES (0 none, 1-3 eqs. (26)-(28)).
    substeps : int
        RK4 steps per control period.
    gravity : {"corrected", "printed"}
        G(q) with cos q1 in the first row, or as eq. (22) prints it (the firmware models
        arm2 and arm2-printed).
    p : tuple of float
        (p1, p2, p3), kg m^2.
    q0, qd0 : tuple of float
        Initial joint positions (rad) and velocities (rad/s).
    """

    n = 2

    def __init__(self, disturbance: int = 1, substeps: int = 4, gravity: str = "corrected",
                 p: Sequence[float] = P_TRUE, q0: Sequence[float] = (1.0, 0.1),
                 qd0: Sequence[float] = (0.0, 0.0)) -> None:
        if disturbance not in DISTURBANCES:
            raise ValueError(f"unknown disturbance {disturbance}")
        if gravity not in ("corrected", "printed"):
            raise ValueError(f"unknown gravity variant {gravity}")
        if substeps < 1:
            raise ValueError("substeps must be >= 1")
        self.kind = int(disturbance)
        self.substeps = int(substeps)
        self.printed = gravity == "printed"
        self.model = "arm2-printed" if self.printed else "arm2"
        self.p1, self.p2, self.p3 = (float(x) for x in p)
        self.q = [float(q0[0]), float(q0[1])]
        self.qd = [float(qd0[0]), float(qd0[1])]
        self.t = 0.0

    # -- dynamics -----------------------------------------------------------
    def accel(self, t: float, q1: float, q2: float, v1: float, v2: float, tau1: float,
              tau2: float) -> tuple[float, float]:
        """qdd from eq. (1) with this arm's parameters and disturbance.

        Parameters
        ----------
        t : float
            Simulated time, s (the disturbance's).
        q1, q2 : float
            Joint positions, rad.
        v1, v2 : float
            Joint velocities, rad/s.
        tau1, tau2 : float
            Joint torques, N m.

        Returns
        -------
        tuple of float
            (qdd1, qdd2), rad/s^2.
        """
        return accel((self.p1, self.p2, self.p3, self.printed, self.kind, tau1, tau2), time_terms(self.kind, t),
                     q1, q2, v1, v2)

    def energy(self) -> float:
        """Kinetic + potential energy (J) of the arm (for tests)."""
        p1, p2, p3 = self.p1, self.p2, self.p3
        q1, q2 = self.q
        v1, v2 = self.qd
        c2 = math.cos(q2)
        kin = 0.5 * ((p1 + p2 + 2 * p3 * c2) * v1 * v1 + 2 * (p2 + p3 * c2) * v1 * v2 + p2 * v2 * v2)
        pot = p1 * G1 * math.sin(q1) + p3 * G1 * math.sin(q1 + q2)
        return kin + pot

    def gravity(self, q1: float, q2: float) -> tuple[float, float]:
        """G(q), N m, as this plant computes it.

        Parameters
        ----------
        q1, q2 : float
            Joint positions, rad.
        """
        c12 = math.cos(q1 + q2)
        c1 = math.cos(q2) if self.printed else math.cos(q1)
        return self.p1 * G1 * c1 + self.p3 * G1 * c12, self.p3 * G1 * c12

    def sense(self) -> tuple[list[float], list[float]]:
        """(q, qdot) as the sensors report them: the state (ideal sensors)."""
        return self.q, self.qd

    def step(self, tau: Sequence[float], h: float) -> None:
        """Advance by h seconds with constant torque tau (zero-order hold).

        Parameters
        ----------
        tau : sequence of float
            The joint torques (tau1, tau2), N m.
        h : float
            The control period, s.
        """
        self.t, q1, q2, v1, v2 = rk4(self.p1, self.p2, self.p3, self.printed, self.kind, self.substeps, self.t,
                                     self.q[0], self.q[1], self.qd[0], self.qd[1], float(tau[0]), float(tau[1]), h)
        self.q = [q1, q2]
        self.qd = [v1, v2]

    def kernel(self) -> PlantKernel:
        """`advance` with this arm's parameters and state (haac.plant.base.CompiledPlant)."""
        import numpy as np

        return PlantKernel(advance, (self.p1, self.p2, self.p3, self.printed, self.kind, self.substeps),
                           np.array([self.t, *self.q, *self.qd], dtype=np.float64))

    def set_state(self, x: np.ndarray) -> None:
        """Take t, q, qdot back from a compiled run's state."""
        self.t, self.q, self.qd = float(x[0]), [float(x[1]), float(x[2])], [float(x[3]), float(x[4])]

    def rhs(self, t: float, y: Sequence[float], tau: Sequence[float]) -> list[float]:
        """State derivative for scipy.integrate (tests).

        Parameters
        ----------
        t : float
            Simulated time, s.
        y : sequence of float
            The state (q1, q2, v1, v2), rad and rad/s.
        tau : sequence of float
            The joint torques (tau1, tau2), N m.

        Returns
        -------
        list of float
            (v1, v2, qdd1, qdd2).
        """
        a1, a2 = self.accel(t, y[0], y[1], y[2], y[3], tau[0], tau[1])
        return [y[2], y[3], a1, a2]


# ---- the reference of section III --------------------------------------------------------

# eq. (23) as TrajSet fields (joint, field, value): amp, freq, phase, offset, rate
PAPER_TRAJ: list[TrajField] = [
    (j, field_id, value) for j, phase in ((0, 0.0), (1, math.pi / 2))
    for field_id, value in ((frames.TRAJ_AMP, 1.0), (frames.TRAJ_FREQ, 1.0), (frames.TRAJ_PHASE, phase),
                            (frames.TRAJ_OFFSET, 0.0), (frames.TRAJ_RATE, 0.0))]


@jitable
def desired(t: float) -> tuple[float, float]:
    """Eq. (23): the reference the drive tracks, for the errors in run.csv."""
    return math.sin(TWO_PI * t), math.cos(TWO_PI * t)


@jitable
def desired_into(args: tuple[float], k: int, h: float, out: np.ndarray) -> None:
    """`desired` at step k of period h into out (haac.plant.base.CompiledReference).

    Parameters
    ----------
    args : tuple of float
        Unused (the reference has no parameters).
    k : int
        The step.
    h : float
        The control period, s.
    out : numpy.ndarray
        Receives (q_d1, q_d2), rad, float64[2].
    """
    out[0], out[1] = desired(k * h)


class Eq23:
    """Eq. (23): q_d = (sin 2 pi t, cos 2 pi t), the drive's trajectory `PAPER_TRAJ`
    (a haac.plant.base.CompiledReference)."""

    traj: Sequence[TrajField] = PAPER_TRAJ

    def at(self, k: int, h: float) -> tuple[float, float]:
        """q_d at step k.

        Parameters
        ----------
        k : int
            The step.
        h : float
            The control period, s.

        Returns
        -------
        tuple of float
            (q_d1, q_d2), rad.
        """
        return desired(k * h)

    def frames(self) -> Sequence[Scheduled]:
        """None: the trajectory does not change during the run."""
        return ()

    def kernel(self) -> tuple[Any, tuple[float]]:
        """`desired_into` (its argument is unused)."""
        return desired_into, (0.0,)


# ---- the firmware models arm2 and arm2-printed ------------------------------------------------

def is_arm(p: Sequence[float]) -> bool:
    """Whether P = (p1, p2, p3) is an arm's: D(q) positive definite for every q, i.e.
    det D = p1 p2 - p3^2 cos^2 q2 > 0 (point masses give p3^2 / (p1 p2) = m2 / (m1 + m2) < 1)."""
    return p[0] > 0 and p[1] > 0 and p[2] * p[2] < p[0] * p[1]


def plant_p(errors_pct: Sequence[float]) -> tuple[float, ...]:
    """The simulated arm's (p1, p2, p3), kg m^2: P_TRUE * (1 + error / 100)."""
    return tuple(p * (1.0 + e / 100.0) for p, e in zip(P_TRUE, errors_pct))


def _check(sc: PlantSetup) -> None:
    errors = tuple(sc.plant_error_pct)
    if len(errors) != 3 or not all(-90.0 <= x <= 900.0 for x in errors):
        raise ValueError(f"plant_error_pct: three errors in -90..900 %, got {errors!r}")
    if not is_arm(plant_p(errors)):
        raise ValueError(f"plant_error_pct {errors!r}: p3^2 >= p1 p2, so D(q) is not positive "
                         "definite at q2 = 0: no arm has these parameters")


def _maker(gravity: str) -> Any:
    def make(sc: PlantSetup) -> Arm2Plant:
        return Arm2Plant(disturbance=sc.disturbance, substeps=sc.substeps, p=plant_p(sc.plant_error_pct),
                         gravity=gravity)
    return make


def _p_true(sc: PlantSetup) -> tuple[float, ...]:
    return plant_p(sc.plant_error_pct)


def _eq23(sc: PlantSetup) -> Eq23:
    return Eq23()


ARM2 = PlantModel("arm2", 2, "the paper's 2-link arm (section III), G(q) with cos q1", DISTURBANCES, 1,
                  _maker("corrected"), _eq23, _p_true, _check)
ARM2_PRINTED = PlantModel("arm2-printed", 2, "the 2-link arm with G(q) as eq. (22) prints it", DISTURBANCES, 1,
                          _maker("printed"), _eq23, _p_true, _check)
