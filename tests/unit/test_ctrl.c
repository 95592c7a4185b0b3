/*
 * test_ctrl.c - each controller's step against hand-derived vectors, and the
 * error paths (built per backend).
 *
 * How the vectors were derived: the state q = [0, pi/2] makes cos q1 = 1,
 * cos q2 = 0, sin q2 = 1, cos(q1+q2) = 0, so every term of eqs. (4)-(9), (20)-(22)
 * reduces to arithmetic done by hand below (g1 = 9.8/1.3 = 7.538461538,
 * h = 1/800 s, paper gains). The numbers were checked with a calculator,
 * not produced by this code.
 */
#include <string.h>
#include "test_support.h"
#include "ctrl.h"

#if HAAC_NUM_FIXED
#define PTOL 1.0e-5 /* half an LSB of Q16.16 on the reported estimate */
#define REL 1.0e-4
#define ABS 2.0e-2 /* pi/2 in Q16.16 is off by 7.6e-6; x200 gain -> ~8e-3 N m */
#define DABS 3.0e-4
#else
#define PTOL 2.0e-6
#define REL 2.0e-6
#define ABS 1.0e-4
#define DABS 3.0e-4 /* two ulp of 1584 N m */
#endif
#define PI_2 1.5707963267948966

static void setup(ctrl_cfg_t *cfg, ctrl_state_t *st, ctrl_kind_t kind, ctrl_preset_t preset)
{
    ctrl_params_t p;
    assert_int_equal(ctrl_params_preset(&p, kind, MODEL_ARM2, preset), HAAC_OK);
    assert_int_equal(ctrl_cfg_init(cfg, &p), HAAC_OK);
    assert_int_equal(ctrl_state_init(cfg, st), HAAC_OK);
}

static void input(ctrl_in_t *in, double q0, double q1, double qd0, double qd1)
{
    memset(in, 0, sizeof *in);
    in->q[0] = num_from_float((float)q0);
    in->q[1] = num_from_float((float)q1);
    in->qdot[0] = num_from_float((float)qd0);
    in->qdot[1] = num_from_float((float)qd1);
}

#define assert_torque(out, i, want) \
    assert_near(num_to_float((out).torque_nm[i]), (want), fabs(want) * REL + ABS)

/*
 * HAAC, q = [0, pi/2], qdot = [1, 0], q_d = qd_dot = qd_ddot = 0, P^(0) = 0.
 *   e = [0, pi/2], edot = [1, 0], s = edot + 5 e = [1, 7.853981634]
 *   qr_dot = -5 e = [0, -7.853981634], qr_ddot = -5 edot = [-5, 0]
 *   Phi = [[a1 + g1, a1 + a2, -(qd2 v1 + (qd1+qd2) v2)], [0, a1 + a2, qd1 v1]]
 *       = [[2.538461538, -5, 7.853981634], [0, -5, 0]]
 * step 1: u_a = 0; first step so qddot^ = 0, kappa2 = 3 (0 + |qdot|) + 0.1 = [3.1, 0.1]
 *   u_r = -5 sqrt|s| sgn s + 0 = [-5, -14.01247804]; u_f = -200 s = [-200, -1570.796327]
 *   tau = [-205, -1584.808805]
 *   z1 = -h kappa2 sgn s = [-0.003875, -0.000125]
 *   Phi^T s = [2.538461538, -44.26990817, 7.853981634]
 *   P^1 = -h 0.2 Phi^T s = [-0.000634615, 0.011067477, -0.001963495]
 * step 2 (same input): u_a = Phi P^1 = [-0.072369589, -0.055337385]
 *   tau - tau_1 = u_a + z1 = [-0.076244589, -0.055462385]
 */
static void test_haac_vectors(void **state)
{
    ctrl_cfg_t cfg;
    ctrl_state_t st;
    ctrl_in_t in;
    ctrl_out_t o1, o2;
    (void)state;
    setup(&cfg, &st, CTRL_HAAC, CTRL_PRESET_PAPER);
    input(&in, 0.0, PI_2, 1.0, 0.0);
    assert_int_equal(haac_step(&cfg, &st, &in, &o1), HAAC_OK);
    assert_torque(o1, 0, -205.0);
    assert_torque(o1, 1, -1584.808805);
    assert_near(num_to_float(o1.kappa2[0]), 3.1, 1e-4);
    assert_near(num_to_float(o1.kappa2[1]), 0.1, 1e-4);
    assert_near(num_to_float(o1.s[1]), 7.853981634, 1e-4);
    assert_int_equal(ctrl_step(&cfg, &st, &in, &o2), HAAC_OK);
    assert_near(num_to_float(o2.p_hat[0]), -0.000634615, PTOL);
    assert_near(num_to_float(o2.p_hat[1]), 0.011067477, PTOL);
    assert_near(num_to_float(o2.p_hat[2]), -0.001963495, PTOL);
    assert_near(num_to_float(o2.torque_nm[0]) - num_to_float(o1.torque_nm[0]), -0.076244589, DABS);
    assert_near(num_to_float(o2.torque_nm[1]) - num_to_float(o1.torque_nm[1]), -0.055462385, DABS);
    assert_int_equal(st.steps, 2);
}

/*
 * PD-AC, q = [0, pi/2], qdot = [1, 0], desired 0, P^(0) = 0.
 *   tau_1 = -150 e - 550 edot = [-550, -235.619449]
 *   Phi(q, qdot, qd_dot = 0, qd_ddot = 0) = [[g1, 0, 0], [0, 0, 0]]
 *   P^1 = -h 0.2 Phi^T edot = [-0.001884615, 0, 0]
 *   tau_2 = tau_1 + Phi P^1 = [-550.014207101, -235.619449]
 */
static void test_pdac_vectors(void **state)
{
    ctrl_cfg_t cfg;
    ctrl_state_t st;
    ctrl_in_t in;
    ctrl_out_t o1, o2;
    (void)state;
    setup(&cfg, &st, CTRL_PDAC, CTRL_PRESET_PAPER);
    input(&in, 0.0, PI_2, 1.0, 0.0);
    assert_int_equal(pdac_step(&cfg, &st, &in, &o1), HAAC_OK);
    assert_torque(o1, 0, -550.0);
    assert_torque(o1, 1, -235.619449);
    assert_int_equal(pdac_step(&cfg, &st, &in, &o2), HAAC_OK);
    assert_near(num_to_float(o2.p_hat[0]), -0.001884615, PTOL);
    assert_near(num_to_float(o2.torque_nm[0]) - num_to_float(o1.torque_nm[0]), -0.014207101, DABS);
    assert_near(num_to_float(o2.torque_nm[1]) - num_to_float(o1.torque_nm[1]), 0.0, DABS);
}

/*
 * SM-AC, q = [0, pi/2], qdot = 0, desired 0, P^ = 0.95 P.
 *   s = 5 e = [0, 7.853981634]; qr_dot = [0, -7.853981634], qr_ddot = 0
 *   Phi = [[g1, 0, 0], [0, 0, 0]] (qdot = 0 removes the Coriolis column)
 *   model term = [0.95 * 11.6052 * g1, 0] = [83.111086154, 0]
 *   zeta = 0.05 P + 0.5 = [1.08026, 0.69785, 0.757205]
 *   Ks_22 = 0.1 (1.08026 + 0.69785 + 0.757205) = 0.25353150 (Ks_11 is
 *   multiplied by sgn(0) = 0)
 *   tau = [83.111086154, -0.2535315 - 7.853981634] = [83.111086154, -8.107513134]
 */
static void test_smac_vectors(void **state)
{
    ctrl_cfg_t cfg;
    ctrl_state_t st;
    ctrl_in_t in;
    ctrl_out_t o;
    (void)state;
    setup(&cfg, &st, CTRL_SMAC, CTRL_PRESET_PAPER);
    input(&in, 0.0, PI_2, 0.0, 0.0);
    assert_int_equal(smac_step(&cfg, &st, &in, &o), HAAC_OK);
    assert_torque(o, 0, 83.111086154);
    assert_torque(o, 1, -8.107513134);
    /* SM-AC does not adapt */
    assert_int_equal(smac_step(&cfg, &st, &in, &o), HAAC_OK);
    assert_near(num_to_float(o.p_hat[0]), 0.95 * 11.6052, 1e-4);
}

static void assert_state_unchanged_after_error(ctrl_kind_t kind, const ctrl_in_t *bad,
                                               haac_err_t want)
{
    ctrl_cfg_t cfg;
    ctrl_state_t st, before;
    ctrl_in_t good;
    ctrl_out_t o;
    setup(&cfg, &st, kind, CTRL_PRESET_PAPER);
    input(&good, 0.3, -0.2, 0.5, 0.1);
    assert_int_equal(ctrl_step(&cfg, &st, &good, &o), HAAC_OK);
    memcpy(&before, &st, sizeof st);
    assert_int_equal(ctrl_step(&cfg, &st, bad, &o), want);
    assert_memory_equal(&before, &st, sizeof st);
    assert_true(o.torque_nm[0] == NUM_ZERO && o.torque_nm[1] == NUM_ZERO);
    assert_true((o.flags & CTRL_OUT_FAULT) != 0u);
}

static void test_out_of_range_input(void **state)
{
    ctrl_in_t bad;
    int k;
    (void)state;
    input(&bad, 0.0, 2000.0, 0.0, 0.0); /* q beyond q_limit (1000 rad) */
    for (k = 0; k < CTRL_KIND_COUNT; k++) {
        assert_state_unchanged_after_error((ctrl_kind_t)k, &bad, HAAC_ERANGE);
    }
    input(&bad, 0.0, 0.0, 0.0, 5000.0); /* qdot beyond 1000 rad/s */
    assert_state_unchanged_after_error(CTRL_HAAC, &bad, HAAC_ERANGE);
}

#if !HAAC_NUM_FIXED
static void test_nonfinite_input(void **state)
{
    ctrl_in_t bad;
    int k;
    (void)state;
    for (k = 0; k < CTRL_KIND_COUNT; k++) {
        input(&bad, 0.0, 0.0, 0.0, 0.0);
        bad.q[1] = NAN;
        assert_state_unchanged_after_error((ctrl_kind_t)k, &bad, HAAC_ENONFINITE);
        input(&bad, 0.0, 0.0, 0.0, 0.0);
        bad.qd_ddot[0] = INFINITY;
        assert_state_unchanged_after_error((ctrl_kind_t)k, &bad, HAAC_ENONFINITE);
    }
}
#endif

static void test_invalid_arguments(void **state)
{
    ctrl_cfg_t cfg;
    ctrl_state_t st;
    ctrl_in_t in;
    ctrl_out_t o;
    ctrl_params_t p;
    (void)state;
    setup(&cfg, &st, CTRL_HAAC, CTRL_PRESET_PAPER);
    input(&in, 0, 0, 0, 0);
    assert_int_equal(haac_step(NULL, &st, &in, &o), HAAC_EINVAL);
    assert_int_equal(haac_step(&cfg, NULL, &in, &o), HAAC_EINVAL);
    assert_int_equal(haac_step(&cfg, &st, NULL, &o), HAAC_EINVAL);
    assert_int_equal(haac_step(&cfg, &st, &in, NULL), HAAC_EINVAL);
    assert_int_equal(pdac_step(&cfg, &st, &in, &o), HAAC_EINVAL); /* cfg is HAAC's */
    assert_int_equal(ctrl_step(NULL, &st, &in, &o), HAAC_EINVAL);
    /* unknown model, an adaptation gain the backend cannot integrate */
    assert_int_equal(ctrl_params_preset(&p, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
    p.model = MODEL_COUNT;
    assert_int_equal(ctrl_cfg_init(&cfg, &p), HAAC_EINVAL);
    assert_int_equal(ctrl_params_preset(&p, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
    p.adapt_gain[0] = 100.0f; /* h * 100 = 0.125: fine */
    assert_int_equal(ctrl_cfg_init(&cfg, &p), HAAC_OK);
    p.period_us = 1250u;
    p.features = CTRL_F_ST_SEMI_IMPLICIT;
    p.st_inertia_kgm2[0] = 0.001f; /* h / J = 1.25: not a gain below 0.5 */
    assert_int_equal(ctrl_cfg_init(&cfg, &p), HAAC_EINVAL);
}

/* Production preset: torque clamped, flagged. */
static void test_saturation(void **state)
{
    ctrl_cfg_t cfg;
    ctrl_state_t st;
    ctrl_in_t in;
    ctrl_out_t o;
    int k;
    (void)state;
    for (k = 0; k < CTRL_KIND_COUNT; k++) {
        setup(&cfg, &st, (ctrl_kind_t)k, CTRL_PRESET_PRODUCTION);
        input(&in, 0.0, PI_2, 1.0, 300.0); /* s_2 = 307.9 rad/s: every law saturates */
        assert_int_equal(ctrl_step(&cfg, &st, &in, &o), HAAC_OK);
        assert_true(num_abs(o.torque_nm[0]) <= cfg.torque_max[0]);
        assert_true(num_abs(o.torque_nm[1]) <= cfg.torque_max[1]);
        assert_true(o.torque_nm[1] == num_neg(cfg.torque_max[1]));
        assert_true((o.flags & CTRL_OUT_SAT(1)) != 0u);
    }
}

/* Projection keeps P^ in [p_min, p_max] under a persistent large s. */
static void test_projection(void **state)
{
    ctrl_cfg_t cfg;
    ctrl_state_t st;
    ctrl_in_t in;
    ctrl_out_t o;
    uint32_t proj = 0;
    int k, j;
    (void)state;
    setup(&cfg, &st, CTRL_HAAC, CTRL_PRESET_PRODUCTION);
    input(&in, 0.8, -0.6, 3.0, -2.0);
    for (k = 0; k < 20000; k++) {
        assert_int_equal(haac_step(&cfg, &st, &in, &o), HAAC_OK);
        proj |= o.flags & CTRL_OUT_PROJ;
        for (j = 0; j < 3; j++) {
            num_t pj = num_acc_round(st.p_hat[j]);
            assert_true(pj >= cfg.p_min[j] && pj <= cfg.p_max[j]);
        }
    }
    assert_true(proj != 0u);
    /* without projection the same input drives an estimate out of the box */
    setup(&cfg, &st, CTRL_HAAC, CTRL_PRESET_PAPER);
    for (k = 0; k < 20000; k++) {
        assert_int_equal(haac_step(&cfg, &st, &in, &o), HAAC_OK);
    }
    assert_true(num_acc_round(st.p_hat[0]) < num_from_float(0.5f * 11.6052f) ||
                num_acc_round(st.p_hat[0]) > num_from_float(2.0f * 11.6052f) ||
                num_acc_round(st.p_hat[1]) < num_from_float(0.5f * 3.957f) ||
                num_acc_round(st.p_hat[1]) > num_from_float(2.0f * 3.957f));
}

/* Anti-windup: the integral is bounded by z_max and frozen in saturation. */
static void test_antiwindup(void **state)
{
    ctrl_cfg_t cfg;
    ctrl_state_t st;
    ctrl_params_t p;
    ctrl_in_t in;
    ctrl_out_t o;
    int k;
    (void)state;
    assert_int_equal(ctrl_params_preset(&p, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
    p.features = CTRL_F_ANTIWINDUP;
    p.z_max_nm[0] = 2.0f;
    p.z_max_nm[1] = 2.0f;
    assert_int_equal(ctrl_cfg_init(&cfg, &p), HAAC_OK);
    assert_int_equal(ctrl_state_init(&cfg, &st), HAAC_OK);
    input(&in, 0.2, 0.2, 0.5, 0.5); /* constant positive s: integral runs down */
    for (k = 0; k < 4000; k++) {
        assert_int_equal(haac_step(&cfg, &st, &in, &o), HAAC_OK);
        assert_true(num_acc_round(st.z[0]) >= num_from_float(-2.0f));
    }
    assert_near(num_to_float(num_acc_round(st.z[0])), -2.0, 1e-4);
    /* conditional integration: saturated low, s > 0 would wind further down */
    p.features = CTRL_F_ANTIWINDUP | CTRL_F_TORQUE_SAT;
    p.z_max_nm[0] = 200.0f;
    p.torque_max_nm[0] = 1.0f;
    assert_int_equal(ctrl_cfg_init(&cfg, &p), HAAC_OK);
    assert_int_equal(ctrl_state_init(&cfg, &st), HAAC_OK);
    for (k = 0; k < 100; k++) {
        assert_int_equal(haac_step(&cfg, &st, &in, &o), HAAC_OK);
        assert_true((o.flags & CTRL_OUT_AW) != 0u);
    }
    assert_true(num_acc_round(st.z[0]) == NUM_ZERO);
    /* the explicit law without protection keeps integrating */
    p.features = 0;
    assert_int_equal(ctrl_cfg_init(&cfg, &p), HAAC_OK);
    assert_int_equal(ctrl_state_init(&cfg, &st), HAAC_OK);
    for (k = 0; k < 4000; k++) {
        assert_int_equal(haac_step(&cfg, &st, &in, &o), HAAC_OK);
    }
    assert_true(num_acc_round(st.z[0]) < num_from_float(-2.0f));
}

/* kappa2 window: a burst of velocity raises kappa2, which falls back once the
 * burst leaves the window (1 s) but stays with the all-time reading. */
static void test_kappa2_window(void **state)
{
    ctrl_cfg_t cfg;
    ctrl_state_t st;
    ctrl_params_t p;
    ctrl_in_t in;
    ctrl_out_t o;
    int k, w;
    (void)state;
    for (w = 0; w < 2; w++) {
        assert_int_equal(ctrl_params_preset(&p, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
        p.kappa2_window_s = w == 0 ? 1.0f : 0.0f;
        assert_int_equal(ctrl_cfg_init(&cfg, &p), HAAC_OK);
        assert_int_equal(ctrl_state_init(&cfg, &st), HAAC_OK);
        input(&in, 0.0, 0.0, 2.0, 0.0);
        assert_int_equal(haac_step(&cfg, &st, &in, &o), HAAC_OK);
        assert_near(num_to_float(o.kappa2[0]), 3.0 * 2.0 + 0.1, 1e-3);
        input(&in, 0.0, 0.0, 0.0, 0.0);
        for (k = 0; k < 1100; k++) { /* 1.375 s */
            assert_int_equal(haac_step(&cfg, &st, &in, &o), HAAC_OK);
        }
        if (w == 0) {
            assert_near(num_to_float(o.kappa2[0]), 0.1, 1e-3);
        } else {
            assert_true(num_to_float(o.kappa2[0]) > 6.0f);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_haac_vectors),
        cmocka_unit_test(test_pdac_vectors),
        cmocka_unit_test(test_smac_vectors),
        cmocka_unit_test(test_out_of_range_input),
#if !HAAC_NUM_FIXED
        cmocka_unit_test(test_nonfinite_input),
#endif
        cmocka_unit_test(test_invalid_arguments),
        cmocka_unit_test(test_saturation),
        cmocka_unit_test(test_projection),
        cmocka_unit_test(test_antiwindup),
        cmocka_unit_test(test_kappa2_window),
    };
    return cmocka_run_group_tests_name("ctrl_" NUM_BACKEND_NAME, tests, NULL, NULL);
}
