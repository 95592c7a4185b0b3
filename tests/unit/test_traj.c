/*
 * test_traj.c - the trajectory generator (traj.c), built per backend: the
 * sine of eq. (23) and the Fourier series of the identification excitation
 * against a double-precision reference written here, over a long run; the
 * parameter checks of the series.
 */
#include <string.h>
#include "test_support.h"
#include "traj.h"

#if HAAC_NUM_FIXED
#define TOL_Q 2.0e-4   /* Q16.16: sin/cos and products, a few LSB per harmonic */
#define TOL_QD 6.0e-4
#define TOL_QDD 3.0e-3
#else
#define TOL_Q 3.0e-5
#define TOL_QD 6.0e-5
#define TOL_QDD 3.0e-4
#endif

#define PERIOD_US 1250u
static const double TWO_PI = 6.283185307179586;

/* A series on both joints (the shape haac ident optimizes: sum a_l = 0,
 * sum l b_l = 0) plus joint 1's sine and offset. */
static void series(traj_params_t *t)
{
    static const float a[2][TRAJ_HARMONICS] = {{0.8f, -0.3f, 0.2f, -0.5f, -0.2f}, {-0.4f, 0.6f, -0.1f, -0.1f, 0.0f}};
    static const float b[2][TRAJ_HARMONICS] = {{0.5f, -0.1f, 0.3f, -0.2f, -0.08f}, {0.2f, 0.3f, -0.4f, 0.1f, 0.0f}};
    memset(t, 0, sizeof *t);
    memcpy(t->fourier_a, a, sizeof a);
    memcpy(t->fourier_b, b, sizeof b);
    t->fourier_hz[0] = 0.2f;
    t->fourier_hz[1] = 0.2f;
    t->offset_rad[0] = 0.3f;
    t->amp_rad[0] = 0.1f;
    t->freq_hz[0] = 1.5f;
}

/* q_d, q_d', q_d'' of joint i at t (double precision), the phase of the
 * fundamental as the drive advances it (k times its 32-bit increment). */
static void reference(const traj_params_t *p, const traj_cfg_t *cfg, int i, uint32_t k, double *q, double *qd,
                      double *qdd)
{
    double w = TWO_PI * p->freq_hz[i];
    double wf = TWO_PI * p->fourier_hz[i];
    double ph = TWO_PI * (double)(uint32_t)(cfg->phase0[i] + k * cfg->phase_inc[i]) / 4294967296.0;
    double ph1 = TWO_PI * (double)(uint32_t)(k * cfg->f_inc[i]) / 4294967296.0;
    int l;

    *q = p->offset_rad[i] + p->amp_rad[i] * sin(ph);
    *qd = p->amp_rad[i] * w * cos(ph);
    *qdd = -p->amp_rad[i] * w * w * sin(ph);
    for (l = 1; l <= TRAJ_HARMONICS; l++) {
        double a = p->fourier_a[i][l - 1], b = p->fourier_b[i][l - 1], x = l * ph1, wl = wf * l;
        *q += a / wl * sin(x) - b / wl * cos(x);
        *qd += a * cos(x) + b * sin(x);
        *qdd += -a * wl * sin(x) + b * wl * cos(x);
    }
}

static void test_fourier_matches_reference(void **state)
{
    traj_params_t p;
    traj_cfg_t cfg;
    ctrl_in_t in;
    static const uint32_t ks[] = {0u, 1u, 2u, 399u, 4000u, 12345u, 800000u, 10000019u, 4000000007u};
    size_t n;
    int i;

    (void)state;
    series(&p);
    assert_int_equal(traj_params_check(&p), HAAC_OK);
    assert_int_equal(traj_init(&cfg, &p, 2, PERIOD_US), HAAC_OK);
    assert_int_equal(cfg.nh[0], TRAJ_HARMONICS);
    assert_int_equal(cfg.nh[1], TRAJ_HARMONICS - 1); /* joint 2's last harmonic is zero */
    for (n = 0; n < sizeof ks / sizeof ks[0]; n++) {
        memset(&in, 0, sizeof in);
        traj_eval(&cfg, ks[n], &in);
        for (i = 0; i < 2; i++) {
            double q, qd, qdd;
            reference(&p, &cfg, i, ks[n], &q, &qd, &qdd);
            assert_near(num_to_float(in.qd[i]), q, TOL_Q);
            assert_near(num_to_float(in.qd_dot[i]), qd, TOL_QD);
            assert_near(num_to_float(in.qd_ddot[i]), qdd, TOL_QDD);
        }
    }
}

/* The series is periodic (one period of the fundamental is 5 s = 4000 steps
 * up to the increment's rounding) and starts at rest. */
static void test_fourier_rest_and_period(void **state)
{
    traj_params_t p;
    traj_cfg_t cfg;
    ctrl_in_t a;
    ctrl_in_t b;

    (void)state;
    series(&p);
    p.amp_rad[0] = 0.0f;
    assert_int_equal(traj_init(&cfg, &p, 2, PERIOD_US), HAAC_OK);
    traj_eval(&cfg, 0u, &a);
    assert_near(num_to_float(a.qd_dot[0]), 0.0, TOL_QD);
    assert_near(num_to_float(a.qd_ddot[0]), 0.0, TOL_QDD);
    traj_eval(&cfg, 4000u, &b);
    assert_near(num_to_float(b.qd[0]), num_to_float(a.qd[0]), 1e-3);
    assert_near(num_to_float(b.qd_dot[1]), num_to_float(a.qd_dot[1]), 1e-3);
}

/* Without coefficients nothing is added: eq. (23) as before. */
static void test_no_series_is_the_sine(void **state)
{
    traj_params_t p;
    traj_cfg_t cfg;
    ctrl_in_t in;

    (void)state;
    traj_params_paper(&p);
    assert_int_equal(traj_init(&cfg, &p, 2, PERIOD_US), HAAC_OK);
    assert_int_equal(cfg.nh[0], 0);
    traj_eval(&cfg, 100u, &in);
    assert_near(num_to_float(in.qd[0]), sin(TWO_PI * 0.125), TOL_Q);
    assert_near(num_to_float(in.qd[1]), cos(TWO_PI * 0.125), TOL_Q);
}

static void test_fourier_checks(void **state)
{
    traj_params_t p;

    (void)state;
    series(&p);
    p.fourier_hz[1] = 0.0f; /* coefficients without a fundamental */
    assert_int_equal(traj_params_check(&p), HAAC_ERANGE);
    series(&p);
    p.fourier_hz[0] = 101.0f;
    assert_int_equal(traj_params_check(&p), HAAC_ERANGE);
    series(&p);
    p.fourier_hz[0] = 1e-4f; /* a_1 / w = 0.8 / 6.3e-4 rad: beyond 1000 rad */
    assert_int_equal(traj_params_check(&p), HAAC_ERANGE);
    series(&p);
    p.fourier_b[1][2] = NAN;
    assert_int_equal(traj_params_check(&p), HAAC_ENONFINITE);
    series(&p);
    p.fourier_a[0][4] = 1001.0f;
    assert_int_equal(traj_params_check(&p), HAAC_ERANGE);
    series(&p);
    p.fourier_hz[0] = INFINITY;
    assert_int_equal(traj_params_check(&p), HAAC_ENONFINITE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fourier_matches_reference),
        cmocka_unit_test(test_fourier_rest_and_period),
        cmocka_unit_test(test_no_series_is_the_sine),
        cmocka_unit_test(test_fourier_checks),
    };
    return cmocka_run_group_tests_name("traj", tests, NULL, NULL);
}
