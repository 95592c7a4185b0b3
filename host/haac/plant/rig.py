"""The section IV joint test rig: servo motor, RV reducer, rotating arm with
counterweight, and the accelerometer on the arm (docs/rig.md).

Two inertias coupled by the reducer's torsional stiffness, everything referred
to the output (arm) side of the reducer (ratio N):

    J1 th1'' = tau + tau_exc(th_motor) - k (th1 - th2) - c (th1' - th2') - b1 th1'
    J2 th2'' = k (th1 - th2) + c (th1' - th2') - b2 th2' - g_r cos th2

th1 is the motor angle divided by N (what the motor encoder reports to the
drive), th2 the arm angle. tau is the drive's torque command (output side).
tau_exc is the speed-dependent excitation of the drive train: one component
per motor revolution (rotor eccentricity) and one at the first-stage gear
mesh (z1 teeth per motor revolution). The sensor measures the circumferential
acceleration r_s th2'' of the arm at radius r_s, plus white noise and a slow
zero drift (the temperature trend of section IV-B).
"""

import math
from dataclasses import asdict, dataclass

import numpy as np

G_MPS2 = 9.8


@dataclass
class RigParams:
    ratio: float = 121.0               # RV-20E, ratio chosen (docs/rig.md)
    j_arm_kgm2: float = 56.65          # Table 1: arm and counterweight
    j_motor_kgm2: float = 1.5e-4       # rotor of a ~1 kW servo motor (motor side)
    k_nm_per_rad: float = 49.0 * 10800.0 / math.pi  # 49 N m/arcmin, RV-20E catalogue
    damping_ratio: float = 0.05        # of the torsional mode
    b1_nms: float = 10.0               # motor side viscous friction (output-referred)
    b2_nms: float = 10.0               # arm bearing
    g_r_nm: float = 18.5               # residual gravity torque (5 % imbalance)
    exc_rot_nm: float = 12.0           # per motor revolution (output-referred)
    exc_mesh_nm: float = 6.0           # gear mesh
    mesh_teeth: int = 12               # first-stage pinion teeth
    sensor_radius_m: float = 1.0       # accelerometer on the arm
    noise_g: float = 5e-4              # accelerometer white noise (RMS)
    drift_g: float = 2e-3              # zero drift, exponential part
    drift_tau_s: float = 300.0
    drift_rate_g_per_s: float = 1e-3 / 600.0  # zero drift, linear part
    vel_noise_rad_s: float = 2e-4      # encoder velocity estimate noise (RMS)

    @property
    def j1(self):
        return self.ratio ** 2 * self.j_motor_kgm2

    @property
    def c_nms(self):
        mu = self.j1 * self.j_arm_kgm2 / (self.j1 + self.j_arm_kgm2)
        return 2.0 * self.damping_ratio * math.sqrt(self.k_nm_per_rad * mu)

    @property
    def torsional_hz(self):
        mu = self.j1 * self.j_arm_kgm2 / (self.j1 + self.j_arm_kgm2)
        return math.sqrt(self.k_nm_per_rad / mu) / (2 * math.pi)

    def as_dict(self):
        d = asdict(self)
        d.update(j1_kgm2=self.j1, c_nms=self.c_nms, torsional_hz=self.torsional_hz)
        return d


class RigPlant:
    n = 1

    def __init__(self, params=None, substeps=4, seed=1):
        self.p = params or RigParams()
        self.substeps = int(substeps)
        self.x = [0.0, 0.0, 0.0, 0.0]  # th1, th2, w1, w2
        self.t = 0.0
        self.rng = np.random.default_rng(seed)
        self.last_acc2 = 0.0

    def _acc(self, th1, th2, w1, w2, tau):
        p = self.p
        thm = th1 * p.ratio
        exc = p.exc_rot_nm * math.sin(thm) + p.exc_mesh_nm * math.sin(p.mesh_teeth * thm + 0.7)
        tw = p.k_nm_per_rad * (th1 - th2) + p.c_nms * (w1 - w2)
        a1 = (tau + exc - tw - p.b1_nms * w1) / p.j1
        a2 = (tw - p.b2_nms * w2 - p.g_r_nm * math.cos(th2)) / p.j_arm_kgm2
        return a1, a2

    def step(self, tau, h):
        tau = float(tau)
        n = self.substeps
        dt = h / n
        th1, th2, w1, w2 = self.x
        acc = self._acc
        for _ in range(n):
            a1, a2 = acc(th1, th2, w1, w2, tau)
            b1, b2 = acc(th1 + 0.5 * dt * w1, th2 + 0.5 * dt * w2, w1 + 0.5 * dt * a1, w2 + 0.5 * dt * a2, tau)
            c1, c2 = acc(th1 + 0.5 * dt * (w1 + 0.5 * dt * a1), th2 + 0.5 * dt * (w2 + 0.5 * dt * a2),
                         w1 + 0.5 * dt * b1, w2 + 0.5 * dt * b2, tau)
            d1, d2 = acc(th1 + dt * (w1 + 0.5 * dt * b1), th2 + dt * (w2 + 0.5 * dt * b2), w1 + dt * c1,
                         w2 + dt * c2, tau)
            th1 += dt / 6 * (w1 + 2 * (w1 + 0.5 * dt * a1) + 2 * (w1 + 0.5 * dt * b1) + (w1 + dt * c1))
            th2 += dt / 6 * (w2 + 2 * (w2 + 0.5 * dt * a2) + 2 * (w2 + 0.5 * dt * b2) + (w2 + dt * c2))
            w1 += dt / 6 * (a1 + 2 * b1 + 2 * c1 + d1)
            w2 += dt / 6 * (a2 + 2 * b2 + 2 * c2 + d2)
            self.t += dt
        self.x = [th1, th2, w1, w2]
        self.last_acc2 = acc(th1, th2, w1, w2, tau)[1]

    def encoder(self):
        """(position, velocity) the drive receives: motor side / N, velocity noisy."""
        return self.x[0], self.x[2] + self.p.vel_noise_rad_s * float(self.rng.standard_normal())

    def accel_g(self):
        """Circumferential acceleration at the sensor (g), with noise and drift."""
        p = self.p
        a = p.sensor_radius_m * self.last_acc2 / G_MPS2
        drift = p.drift_g * (1.0 - math.exp(-self.t / p.drift_tau_s)) + p.drift_rate_g_per_s * self.t
        return a + drift + p.noise_g * float(self.rng.standard_normal())

    def motor_rpm(self):
        return self.x[2] * self.p.ratio * 60.0 / (2 * math.pi)
