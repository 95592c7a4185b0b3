"""The plant of the 2-link arm: conservation and agreement with solve_ivp."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from haac.plant.arm2 import Arm2Plant


def _rk4_compensated(p, h, substeps=4):
    """One period of RK4 with tau = G(q) at every evaluation (not held over the period)."""
    def f(q1, q2, v1, v2):
        g1, g2 = p.gravity(q1, q2)
        return p.accel(0.0, q1, q2, v1, v2, g1, g2)

    (q1, q2), (v1, v2) = p.q, p.qd
    dt = h / substeps
    for _ in range(substeps):
        a = f(q1, q2, v1, v2)
        b = f(q1 + dt / 2 * v1, q2 + dt / 2 * v2, v1 + dt / 2 * a[0], v2 + dt / 2 * a[1])
        w = (v1 + dt / 2 * a[0], v2 + dt / 2 * a[1])
        c = f(q1 + dt / 2 * w[0], q2 + dt / 2 * w[1], v1 + dt / 2 * b[0], v2 + dt / 2 * b[1])
        x = (v1 + dt / 2 * b[0], v2 + dt / 2 * b[1])
        y = (v1 + dt * c[0], v2 + dt * c[1])
        d = f(q1 + dt * x[0], q2 + dt * x[1], y[0], y[1])
        q1 += dt / 6 * (v1 + 2 * w[0] + 2 * x[0] + y[0])
        q2 += dt / 6 * (v2 + 2 * w[1] + 2 * x[1] + y[1])
        v1 += dt / 6 * (a[0] + 2 * b[0] + 2 * c[0] + d[0])
        v2 += dt / 6 * (a[1] + 2 * b[1] + 2 * c[1] + d[1])
    p.q, p.qd = [q1, q2], [v1, v2]


def test_kinetic_energy_conserved_under_gravity_compensation():
    """tau = G(q), no disturbance: D qdd + C qd = 0 conserves kinetic energy
    (Property 2). RK4, 800 Hz x 4 substeps, 10 s: drift below 1e-8 relative."""
    p = Arm2Plant(disturbance=0, substeps=4, q0=(0.3, -0.7), qd0=(2.0, -3.0))

    def kinetic():
        return p.energy() - (p.p1 * 9.8 / 1.3 * math.sin(p.q[0]) + p.p3 * 9.8 / 1.3 * math.sin(p.q[0] + p.q[1]))

    e0 = kinetic()
    worst = 0.0
    for _ in range(8000):
        _rk4_compensated(p, 1 / 800)
        worst = max(worst, abs(kinetic() - e0) / e0)
    assert worst < 1e-8, worst


def test_total_energy_conserved_unforced():
    """tau = 0, no disturbance: kinetic + potential energy is constant."""
    p = Arm2Plant(disturbance=0, substeps=8, q0=(1.0, 0.1))
    e0 = p.energy()
    for _ in range(4000):
        p.step((0.0, 0.0), 1 / 800)
    assert abs(p.energy() - e0) < 1e-7 * (1 + abs(e0))


@pytest.mark.parametrize("dist", [0, 1, 2, 3])
def test_matches_solve_ivp(dist):
    """A 1 s run with a torque held per period agrees with scipy's DOP853 at
    rtol = atol = 1e-12 to within 1e-9 rad in position."""
    h = 1 / 800
    p = Arm2Plant(disturbance=dist, substeps=4)
    y = np.array([1.0, 0.1, 0.0, 0.0])
    ref = Arm2Plant(disturbance=dist)
    for k in range(800):
        tau = (50.0 * math.sin(3 * k * h), -20.0 + 10.0 * math.cos(2 * k * h))
        sol = solve_ivp(lambda t, yy: ref.rhs(t, yy, tau), (k * h, (k + 1) * h), y, method="DOP853",
                        rtol=1e-12, atol=1e-12)
        y = sol.y[:, -1]
        p.step(tau, h)
    assert abs(p.q[0] - y[0]) < 1e-9 and abs(p.q[1] - y[1]) < 1e-9
    assert abs(p.qd[0] - y[2]) < 1e-7 and abs(p.qd[1] - y[3]) < 1e-7


def test_printed_gravity_differs_only_in_g1():
    a = Arm2Plant(gravity="corrected")
    b = Arm2Plant(gravity="printed")
    g_a, g_b = a.gravity(0.4, 1.1), b.gravity(0.4, 1.1)
    assert g_a[1] == g_b[1]
    assert abs(g_a[0] - g_b[0]) > 1.0


def test_rejects_bad_arguments():
    with pytest.raises(ValueError):
        Arm2Plant(disturbance=7)
    with pytest.raises(ValueError):
        Arm2Plant(substeps=0)
