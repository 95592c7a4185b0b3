"""The plant of the 2-link arm: conservation and agreement with solve_ivp."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from haac.plant.arm2 import Arm2Plant


def test_kinetic_energy_conserved_under_gravity_compensation():
    """tau = G(q) at every instant, no disturbance: D qdd + C qd = 0 conserves the kinetic
    energy (Property 2, D' - 2C skew-symmetric), a check of C(q, qd) of eq. (21) against
    D(q) of eq. (20) in the plant's eq. (1). scipy's DOP853 at rtol = atol = 1e-12 over
    10 s: drift below 1e-9 relative."""
    p = Arm2Plant(disturbance=0)

    def kinetic(q2, v1, v2):
        c2 = np.cos(q2)
        return 0.5 * ((p.p1 + p.p2 + 2 * p.p3 * c2) * v1 * v1 + 2 * (p.p2 + p.p3 * c2) * v1 * v2 + p.p2 * v2 * v2)

    sol = solve_ivp(lambda t, y: p.rhs(t, y, p.gravity(y[0], y[1])), (0.0, 10.0), [0.3, -0.7, 2.0, -3.0],
                    method="DOP853", rtol=1e-12, atol=1e-12, t_eval=np.linspace(0.0, 10.0, 2001))
    assert sol.success
    e = kinetic(sol.y[1], sol.y[2], sol.y[3])
    assert np.ptp(sol.y[1]) > 1.0  # the arm moves: D(q) and C(q, qd) change along the way
    worst = np.max(np.abs(e - e[0])) / e[0]
    assert worst < 1e-9, worst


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
