"""The section IV rig plant (haac.plant.rig): the mechanics against an
independent solve_ivp model, the compiled kernel against the interpreted one,
the current loop, the quantisers, the encoder's difference velocity."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from haac.plant import rig as rigmod
from haac.plant.rig import ARCSEC_RAD, RigParams, RigPlant

H = 1.25e-3
ALL_ON = dict(te_out_arcsec=20.0, te_crank_arcsec=30.0, te_mesh_arcsec=3.0, te_input_arcsec=4.0, ripple_1_nm=5.0,
              ripple_2_nm=6.0, ripple_elec_nm=7.0, friction_pos=0.3)


def _reference_rhs(p):
    """The equations of docs/rig.md written out again, with the current loop
    as a fifth state (tau_m' = w_c (tau_q - tau_m))."""
    z = p.pins
    te = [(p.te_out_arcsec * ARCSEC_RAD, 1.0, 0.3), (p.te_crank_arcsec * ARCSEC_RAD, z, 1.1),
          (p.te_mesh_arcsec * ARCSEC_RAD, z * (z - 1), 2.3), (p.te_input_arcsec * ARCSEC_RAD, p.ratio, 0.4)]
    rip = [(p.ripple_1_nm, p.ratio, 0.7), (p.ripple_2_nm, 2 * p.ratio, 2.9),
           (p.ripple_elec_nm, 2 * p.pole_pairs * p.ratio, 1.9)]
    wc = 2 * math.pi * p.current_bw_hz

    def rhs(_t, y, tau_q):
        th1, th2, w1, w2, tm = y
        e = sum(a * math.sin(o * th1 + ph) for a, o, ph in te)
        e_d = sum(a * o * math.cos(o * th1 + ph) for a, o, ph in te)
        r = sum(a * math.sin(o * th1 + ph) for a, o, ph in rip)
        ts = p.k_nm_per_rad * (th1 - th2 - e) + p.c_nms * (w1 - w2 - e_d * w1)
        level = (p.fc_nm + (p.fs_nm - p.fc_nm) * math.exp(-(w2 / p.stribeck_rad_s) ** 2)) * \
            (1 + p.friction_pos * math.cos(z * th1 + 0.5))
        f2 = level * math.tanh(20 * w2 / p.stribeck_rad_s) + p.b2_nms * w2
        return [w1, w2, (tm + r - ts - p.b1_nms * w1) / p.j1,
                (ts - f2 - p.g_r_nm * math.cos(th2)) / p.j_arm_kgm2, wc * (tau_q - tm)]
    return rhs


def _torques(n):
    k = np.arange(n)
    return 60.0 + 25.0 * np.sin(2 * math.pi * 7.0 * k * H) + 10.0 * np.sin(2 * math.pi * 90.0 * k * H)


def _reference(p, taus):
    rhs = _reference_rhs(p)
    y = np.zeros(5)
    lsb = p.torque_lsb_nm
    out = []
    for tau in taus:
        y = solve_ivp(rhs, (0, H), y, args=(round(tau / lsb) * lsb,), method="DOP853", rtol=1e-12,
                      atol=1e-14).y[:, -1]
        out.append(y)
    return out


def _worst_error(p, substeps, taus, ref):
    plant = RigPlant(p, substeps=substeps, period_s=H)
    worst = np.zeros(5)
    for tau, y in zip(taus, ref):
        plant.step([tau], H)
        worst = np.maximum(worst, np.abs(plant.state - y))
    assert plant.x[2] > 0.2
    return worst


def test_matches_solve_ivp_with_every_disturbance():
    """0.5 s from rest to 0.27 rad/s with every excitation on, against
    solve_ivp (DOP853, rtol 1e-12) on the equations written out independently:
    at 8 RK4 substeps within 3e-8 rad (the transmission errors are 1e-4 rad),
    and the error falls as RK4's (more than 8x from 4 to 8 substeps), so what
    is left is truncation, not a different model."""
    p = RigParams().with_(**ALL_ON)
    taus = _torques(400)
    ref = _reference(p, taus)
    w4, w8 = _worst_error(p, 4, taus, ref), _worst_error(p, 8, taus, ref)
    assert w8[0] < 3e-8 and w8[1] < 3e-8, w8      # rad
    assert w8[2] < 1e-6 and w8[3] < 2e-7, w8      # rad/s
    assert w8[4] < 1e-9, w8                       # N m (exact current loop)
    assert np.all(w4[:4] > 8 * w8[:4]), (w4, w8)


def test_compiled_kernel_equals_interpreted(monkeypatch):
    """The numba kernel and the plant as it runs where numba cannot keep a
    cache (the read-only tree of the QEMU guest: the same function
    interpreted on Python floats, numba not even imported) agree to 1e-12."""
    if rigmod._kernel() is rigmod._rk4_period:
        pytest.skip("numba cannot compile here: the interpreted kernel is the only one")
    p = RigParams().with_(**ALL_ON)
    a = RigPlant(p)
    monkeypatch.setattr(rigmod, "_KERNEL", None)
    monkeypatch.setattr(rigmod, "_cache_writable", lambda: False)
    b = RigPlant(p)
    assert b._step is rigmod._rk4_period and isinstance(b.state, list)
    for tau in _torques(500):
        a.step([tau], H)
        b.step([tau], H)
    np.testing.assert_allclose(a.state, b.state, rtol=1e-12, atol=1e-12)
    assert a.last_acc2 == pytest.approx(b.last_acc2, rel=1e-10, abs=1e-10)
    assert a.encoder() == b.encoder() and a.accel_g() == b.accel_g()


def _energy_drift(substeps):
    p = RigParams().with_(damping_ratio=0.0, b1_nms=0.0, b2_nms=0.0, fc_nm=0.0, fs_nm=0.0, g_r_nm=0.0,
                          te_out_arcsec=0.0, te_crank_arcsec=0.0, ripple_2_nm=0.0, friction_pos=0.0,
                          torque_lsb_nm=0.0)
    plant = RigPlant(p, substeps=substeps)
    plant.state[:] = [1e-3, 0.0, 0.5, 0.2, 0.0]

    def energy():
        th1, th2, w1, w2, _ = plant.state
        return 0.5 * p.j1 * w1 ** 2 + 0.5 * p.j_arm_kgm2 * w2 ** 2 + 0.5 * p.k_nm_per_rad * (th1 - th2) ** 2

    e0 = energy()
    worst = 0.0
    for _ in range(4000):
        plant.step([0.0], H)
        worst = max(worst, abs(energy() - e0) / e0)
    return worst


def test_energy_conserved_without_losses():
    """No friction, damping, gravity or excitation, tau = 0: the kinetic energy
    of both inertias plus the spring's is constant over 5 s up to RK4's
    truncation (below 5e-8 at 8 substeps, and more than 8x smaller than at 4)."""
    d4, d8 = _energy_drift(4), _energy_drift(8)
    assert d8 < 5e-8 and d4 > 8 * d8, (d4, d8)


def test_current_loop_is_an_exact_first_order_lag():
    """Shaft torque after one period of a step command: 1 - exp(-w_c h) of it."""
    p = RigParams()
    plant = RigPlant(p)
    plant.step([100.0], H)
    assert plant.tau_m == pytest.approx(100.0 * (1 - math.exp(-2 * math.pi * p.current_bw_hz * H)), rel=1e-12)


@pytest.mark.parametrize("tau,held", [(0.074, 0.05), (0.076, 0.1), (-1.024, -1.0), (12.3456, 12.35)])
def test_torque_command_is_quantised(tau, held):
    plant = RigPlant(RigParams())
    for _ in range(20):
        plant.step([tau], H)
    assert plant.tau_m == pytest.approx(held, abs=1e-9)


def test_encoder_counts_and_difference_velocity():
    """Positions are whole encoder counts over N; the velocity is their backward
    difference over the period, so over many periods it averages to the true one."""
    p = RigParams().with_(encoder_noise_counts=0.0)
    plant = RigPlant(p, period_s=H)
    lsb = 2 * math.pi / 2 ** p.encoder_bits / p.ratio
    plant.state[:] = [0.0, 0.0, 1.0, 1.0, 0.0]
    qs, vs = [], []
    for _ in range(400):
        q, v = plant.encoder()
        qs.append(q)
        vs.append(v)
        plant.step([p.b1_nms + p.b2_nms + p.fc_nm], H)
    qs = np.array(qs)
    assert np.allclose(qs / lsb, np.round(qs / lsb), atol=1e-6)
    assert np.allclose(np.diff(qs) / H, vs[1:], rtol=0, atol=1e-9)
    assert np.mean(vs[1:]) == pytest.approx((plant.x[2] + 1.0) / 2, rel=0.05)


def test_noise_sequence_does_not_depend_on_amplitudes():
    """Runs that differ only in amplitudes draw the same noise (the basis of
    the calibration's superposition)."""
    a = RigPlant(RigParams().with_(noise_g=1e-3, encoder_noise_counts=1.0), seed=5)
    b = RigPlant(RigParams().with_(noise_g=0.0, encoder_noise_counts=0.0), seed=5)
    for _ in range(5):
        a.encoder(), b.encoder()
        a.accel_g(), b.accel_g()
    assert a.rng.standard_normal() == b.rng.standard_normal()


def test_orders_below_nyquist_at_1600_rpm():
    """Every excitation the accelerometer should see stays below 400 Hz at the
    top speed, except the electrical order, which the mechanics filter."""
    o = RigParams().orders()
    f_m = 1600 / 60
    assert o["mesh"] * f_m < 400 and o["crank"] * f_m < 10 and o["electrical"] * f_m < 250
    assert RigParams().torsional_hz == pytest.approx(28.7, abs=0.1)


@pytest.mark.parametrize("kw", [dict(j_motor_kgm2=0.0), dict(te_crank_arcsec=-1.0), dict(noise_g=float("nan")),
                                dict(current_bw_hz=0.0)])
def test_rejects_bad_parameters(kw):
    with pytest.raises(ValueError):
        RigParams().with_(**kw)
