/*
 * test_model.c - model identities of the 2-link arm on many random states
 * (built per backend). The reference is a direct double-precision
 * implementation of eqs. (20)-(22) written here, independent of the model.
 */
#include <string.h>
#include "test_support.h"
#include "model.h"

#if HAAC_NUM_FIXED
#define TOL_ABS 3.0e-3 /* Q16.16: a few dozen LSB through products of O(10) terms */
#define TOL_SKEW 4.0e-4 /* per unit of (1 + |qdot|_1)(1 + |x|^2) */
#else
#define TOL_ABS 2.0e-4
#define TOL_SKEW 2.0e-5
#endif

static const double P_TRUE[3] = {11.6052, 3.9570, 5.1441};
static const double G1 = 9.8 / 1.3;

/* Direct D, C, G (eq. 20-22), printed != 0 uses cos q2 in G[0]. */
static void ref_dcg(const double *p, const double *q, const double *qd, int printed, double d[4],
                    double c[4], double g[2])
{
    double c2 = cos(q[1]), s2 = sin(q[1]), c12 = cos(q[0] + q[1]);
    d[0] = p[0] + p[1] + 2.0 * p[2] * c2;
    d[1] = p[1] + p[2] * c2;
    d[2] = d[1];
    d[3] = p[1];
    c[0] = -p[2] * qd[1] * s2;
    c[1] = -p[2] * (qd[0] + qd[1]) * s2;
    c[2] = p[2] * qd[0] * s2;
    c[3] = 0.0;
    g[0] = p[0] * G1 * (printed ? c2 : cos(q[0])) + p[2] * G1 * c12;
    g[1] = p[2] * G1 * c12;
}

typedef struct {
    num_t q[2], qd[2], v[2], a[2], p[3];
    double qr[2], qdr[2], vr[2], ar[2], pr[3];
} sample_t;

static void draw(rng_t *r, sample_t *s)
{
    int i;
    for (i = 0; i < 2; i++) {
        s->q[i] = num_from_float((float)rng_uniform(r, -7.0, 7.0));
        s->qd[i] = num_from_float((float)rng_uniform(r, -8.0, 8.0));
        s->v[i] = num_from_float((float)rng_uniform(r, -8.0, 8.0));
        s->a[i] = num_from_float((float)rng_uniform(r, -40.0, 40.0));
        s->qr[i] = num_to_float(s->q[i]);
        s->qdr[i] = num_to_float(s->qd[i]);
        s->vr[i] = num_to_float(s->v[i]);
        s->ar[i] = num_to_float(s->a[i]);
    }
    for (i = 0; i < 3; i++) {
        s->p[i] = num_from_float((float)(P_TRUE[i] * rng_uniform(r, 0.0, 2.0)));
        s->pr[i] = num_to_float(s->p[i]);
    }
}

static void check_model(const haac_model_t *mdl, int printed)
{
    rng_t r = {printed ? 0xC0FFEFull : 0xC0FFEEull};
    int k;
    for (k = 0; k < 5000; k++) {
        sample_t s;
        num_t d[4], c[4], g[2], phi[6];
        double dr[4], cr[4], gr[2];
        int i, j;
        draw(&r, &s);
        mdl->dcg(mdl, s.p, s.q, s.qd, d, c, g);
        mdl->regressor(mdl, s.q, s.qd, s.v, s.a, phi);
        ref_dcg(s.pr, s.qr, s.qdr, printed, dr, cr, gr);
        for (i = 0; i < 4; i++) {
            assert_near(num_to_float(d[i]), dr[i], TOL_ABS * 10.0);
            assert_near(num_to_float(c[i]), cr[i], TOL_ABS * 10.0);
        }
        for (i = 0; i < 2; i++) {
            double lhs = dr[2 * i] * s.ar[0] + dr[2 * i + 1] * s.ar[1] + cr[2 * i] * s.vr[0] +
                         cr[2 * i + 1] * s.vr[1] + gr[i];
            double rhs = 0.0;
            assert_near(num_to_float(g[i]), gr[i], TOL_ABS * 10.0);
            for (j = 0; j < 3; j++) {
                rhs += (double)num_to_float(phi[3 * i + j]) * s.pr[j];
            }
            /* D a + C v + G = Phi P (eq. 14), relative to the magnitude */
            assert_near(rhs, lhs, TOL_ABS * (1.0 + fabs(lhs)) * 10.0);
        }
    }
}

static void test_regressor_identity(void **state)
{
    (void)state;
    check_model(&model_arm2, 0);
}

static void test_regressor_identity_printed(void **state)
{
    (void)state;
    check_model(&model_arm2_printed, 1);
}

/* D symmetric positive definite, det D >= p1 p2 - p3^2 > 0 (Property 1). */
static void test_inertia_spd(void **state)
{
    rng_t r = {42};
    num_t p[3];
    int k;
    (void)state;
    for (k = 0; k < 3; k++) p[k] = num_from_float((float)P_TRUE[k]);
    for (k = 0; k < 5000; k++) {
        num_t q[2] = {num_from_float((float)rng_uniform(&r, -7, 7)), num_from_float((float)rng_uniform(&r, -7, 7))};
        num_t qd[2] = {0, 0};
        num_t d[4];
        double d0, d1, d3, det;
        model_arm2.dcg(&model_arm2, p, q, qd, d, NULL, NULL);
        assert_true(d[1] == d[2]);
        d0 = num_to_float(d[0]);
        d1 = num_to_float(d[1]);
        d3 = num_to_float(d[3]);
        det = d0 * d3 - d1 * d1;
        assert_true(d0 > 0.0 && d3 > 0.0);
        assert_true(det >= P_TRUE[0] * P_TRUE[1] - P_TRUE[2] * P_TRUE[2] - 1e-2);
    }
}

/* x^T (Ddot - 2C) x = 0 (Property 2), with Ddot computed directly here:
 * Ddot = [[-2 p3 s2 qd2, -p3 s2 qd2], [-p3 s2 qd2, 0]], and C from the model. */
static void test_skew_symmetry(void **state)
{
    rng_t r = {4242};
    num_t p[3];
    int k;
    (void)state;
    for (k = 0; k < 3; k++) p[k] = num_from_float((float)P_TRUE[k]);
    for (k = 0; k < 5000; k++) {
        num_t q[2], qd[2], c[4];
        double qr[2], qdr[2], x[2], dd[4], n[4], quad, s2, tol;
        int i;
        for (i = 0; i < 2; i++) {
            q[i] = num_from_float((float)rng_uniform(&r, -7, 7));
            qd[i] = num_from_float((float)rng_uniform(&r, -8, 8));
            qr[i] = num_to_float(q[i]);
            qdr[i] = num_to_float(qd[i]);
            x[i] = rng_uniform(&r, -2, 2);
        }
        model_arm2.dcg(&model_arm2, p, q, qd, NULL, c, NULL);
        s2 = sin(qr[1]);
        dd[0] = -2.0 * P_TRUE[2] * s2 * qdr[1];
        dd[1] = -P_TRUE[2] * s2 * qdr[1];
        dd[2] = dd[1];
        dd[3] = 0.0;
        for (i = 0; i < 4; i++) n[i] = dd[i] - 2.0 * (double)num_to_float(c[i]);
        quad = x[0] * (n[0] * x[0] + n[1] * x[1]) + x[1] * (n[2] * x[0] + n[3] * x[1]);
        tol = TOL_SKEW * (1.0 + fabs(qdr[0]) + fabs(qdr[1]));
        assert_near(quad, 0.0, tol * (1.0 + x[0] * x[0] + x[1] * x[1]));
        assert_near(n[1] + n[2], 0.0, tol); /* N + N^T = 0 entry-wise */
        assert_near(n[0], 0.0, tol);
        assert_near(n[3], 0.0, tol);
    }
}

static void test_catalogue(void **state)
{
    (void)state;
    assert_ptr_equal(model_by_id(MODEL_ARM2), &model_arm2);
    assert_ptr_equal(model_by_id(MODEL_ARM2_PRINTED), &model_arm2_printed);
    assert_ptr_equal(model_by_id(MODEL_RIG1), &model_rig1);
    assert_null(model_by_id(MODEL_COUNT));
    assert_int_equal(model_arm2.n, model_arm2.info->n);
    assert_int_equal(model_arm2.m, model_arm2.info->m);
    /* p1 = (m1+m2) l1^2, p2 = m2 l2^2, p3 = m2 l1 l2 with the section III data */
    assert_near(model_arm2.info->p_nominal[0], (2.910 + 3.957) * 1.3 * 1.3, 1e-4);
    assert_near(model_arm2.info->p_nominal[1], 3.957 * 1.0 * 1.0, 1e-4);
    assert_near(model_arm2.info->p_nominal[2], 3.957 * 1.3 * 1.0, 1e-4);
}

/* The smallest effective inertia claimed in the catalogue holds over q2. */
static void test_inertia_min(void **state)
{
    double w1 = 1e9, w2 = 1e9;
    int k;
    (void)state;
    for (k = 0; k <= 3600; k++) {
        double c2 = cos(k * 3.14159265358979 / 1800.0);
        double d11 = P_TRUE[0] + P_TRUE[1] + 2 * P_TRUE[2] * c2, d12 = P_TRUE[1] + P_TRUE[2] * c2,
               d22 = P_TRUE[1];
        double det = d11 * d22 - d12 * d12;
        if (det / d22 < w1) w1 = det / d22;
        if (det / d11 < w2) w2 = det / d11;
    }
    assert_near(model_arm2.info->inertia_min_kgm2[0], w1, 2e-3);
    assert_near(model_arm2.info->inertia_min_kgm2[1], w2, 2e-3);
}

/* The rig: J a + b v + g_r cos q = Phi P with Phi = [a, v, cos q]. */
static void test_rig1(void **state)
{
    rng_t r = {99};
    const haac_model_t *m = model_by_id(MODEL_RIG1);
    int k;
    (void)state;
    assert_non_null(m);
    assert_int_equal(m->n, 1);
    assert_int_equal(m->m, 3);
    for (k = 0; k < 2000; k++) {
        num_t q = num_from_float((float)rng_uniform(&r, -30, 30));
        num_t qd = num_from_float((float)rng_uniform(&r, -3, 3));
        num_t v = num_from_float((float)rng_uniform(&r, -3, 3));
        num_t a = num_from_float((float)rng_uniform(&r, -20, 20));
        num_t p[3] = {num_from_float(58.85f), num_from_float(20.0f), num_from_float(18.5f)};
        num_t d, c, g, phi[3];
        double want, got = 0;
        int j;
        m->dcg(m, p, &q, &qd, &d, &c, &g);
        m->regressor(m, &q, &qd, &v, &a, phi);
        want = 58.85 * num_to_float(a) + 20.0 * num_to_float(v) + 18.5 * cos(num_to_float(q));
        for (j = 0; j < 3; j++) got += (double)num_to_float(phi[j]) * (double)num_to_float(p[j]);
        assert_near(got, want, TOL_ABS * (1.0 + fabs(want)) * 10.0);
        assert_near(num_to_float(d) * num_to_float(a) + num_to_float(c) * num_to_float(v) + num_to_float(g), want,
                    TOL_ABS * (1.0 + fabs(want)) * 10.0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_regressor_identity),
        cmocka_unit_test(test_regressor_identity_printed),
        cmocka_unit_test(test_inertia_spd),
        cmocka_unit_test(test_skew_symmetry),
        cmocka_unit_test(test_catalogue),
        cmocka_unit_test(test_inertia_min),
        cmocka_unit_test(test_rig1),
    };
    return cmocka_run_group_tests_name("model_" NUM_BACKEND_NAME, tests, NULL, NULL);
}
