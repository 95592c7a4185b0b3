/*
 * test_num.c - the numeric backend (built as test_num_f32 and test_num_q16).
 * Reference values come from the C library in double precision.
 */
#include <string.h>
#include "test_support.h"
#include "num.h"

#if HAAC_NUM_FIXED
#define TOL_SINCOS 4.0e-5 /* 2.6 LSB: polynomial 5e-8 + Q30 rounding + 2 output roundings */
#define TOL_SQRT_REL 2.0e-5
#define TOL_SQRT_ABS 1.6e-5
#else
#define TOL_SINCOS 6.0e-7 /* polynomial 5e-8 + float phase (2^-24 turn) */
#define TOL_SQRT_REL 1.2e-7
#define TOL_SQRT_ABS 0.0
#endif

static void test_sincos_accuracy(void **state)
{
    rng_t r = {0x9E3779B97F4A7C15ull};
    double worst = 0.0;
    int i;
    (void)state;
    for (i = 0; i < 200000; i++) {
        double x = rng_uniform(&r, -200.0, 200.0);
        num_t xs = num_from_float((float)x);
        double xr = (double)num_to_float(xs); /* the angle actually represented */
        num_t s, c;
        double es, ec;
        num_sincos(xs, &s, &c);
        es = fabs((double)num_to_float(s) - sin(xr));
        ec = fabs((double)num_to_float(c) - cos(xr));
        if (es > worst) worst = es;
        if (ec > worst) worst = ec;
    }
    printf("  sincos max abs error over [-200, 200] rad: %.3g\n", worst);
    assert_true(worst <= TOL_SINCOS + 200.0 * 1.2e-7 * (HAAC_NUM_FIXED ? 0.0 : 1.0));
}

static void test_sincos_turns_quadrants(void **state)
{
    static const struct {
        uint32_t phase;
        double s, c;
    } v[] = {
        {0x00000000u, 0.0, 1.0},  {0x40000000u, 1.0, 0.0},  {0x80000000u, 0.0, -1.0},
        {0xC0000000u, -1.0, 0.0}, {0x20000000u, 0.70710678118654752, 0.70710678118654752},
        {0xE0000000u, -0.70710678118654752, 0.70710678118654752},
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof v / sizeof v[0]; i++) {
        num_t s, c;
        num_sincos_turns(v[i].phase, &s, &c);
        assert_near(num_to_float(s), v[i].s, TOL_SINCOS);
        assert_near(num_to_float(c), v[i].c, TOL_SINCOS);
    }
}

static void test_sqrt(void **state)
{
    rng_t r = {12345};
    int i;
    (void)state;
    assert_true(num_sqrt(NUM_ZERO) == NUM_ZERO);
    assert_true(num_sqrt(num_from_float(-4.0f)) == NUM_ZERO);
    assert_near(num_to_float(num_sqrt(num_from_float(4.0f))), 2.0, 1e-6);
    for (i = 0; i < 100000; i++) {
        double x = exp(rng_uniform(&r, log(1e-4), log(30000.0)));
        num_t xs = num_from_float((float)x);
        double xr = (double)num_to_float(xs);
        double got = (double)num_to_float(num_sqrt(xs));
        double want = sqrt(xr);
        assert_near(got, want, want * TOL_SQRT_REL + TOL_SQRT_ABS);
    }
}

static void test_div(void **state)
{
    (void)state;
    assert_near(num_to_float(num_div(num_from_float(1.0f), num_from_float(3.0f))), 1.0 / 3.0, 2e-5);
    assert_near(num_to_float(num_div(num_from_float(-7.5f), num_from_float(2.5f))), -3.0, 2e-5);
    assert_true(num_div(NUM_ONE, NUM_ZERO) == NUM_MAX);
    assert_true(num_div(num_neg(NUM_ONE), NUM_ZERO) == num_neg(NUM_MAX));
    assert_true(num_div(NUM_ZERO, NUM_ZERO) == NUM_ZERO);
}

/* The point of num_acc_t: 10^6 increments of 1e-7 onto 11.6 must not vanish. */
static void test_wide_accumulator_keeps_small_increments(void **state)
{
    num_acc_t acc = num_acc_from(num_from_float(11.6052f));
    num_gain_t g;
    num_acc_t inc;
    int i;
    (void)state;
    /* increment = 0.0008 * 1.25e-4 = 1e-7, formed as in the adaptive law */
    assert_int_equal(num_gain_make(1.25e-4f, &g), HAAC_OK);
    inc = num_acc_scale(num_acc_mac(num_acc_from(NUM_ZERO), num_from_float(0.02f), num_from_float(0.04f)), g);
    for (i = 0; i < 1000000; i++) {
        acc = num_acc_add(acc, inc);
    }
    /* expected 11.6052 + 0.1 (relative error of the increment itself ~1e-3
     * in Q16.16, from 0.02 and 0.04 being rounded to 2^-16) */
    assert_near(num_to_float(num_acc_round(acc)), (double)num_to_float(num_from_float(11.6052f)) + 0.1,
                HAAC_NUM_FIXED ? 2e-4 : 2e-6);
}

static void test_hw_scale_matches_double(void **state)
{
    rng_t r = {777};
    int i;
    (void)state;
    for (i = 0; i < 20000; i++) {
        double a = rng_uniform(&r, -20000.0, 20000.0);
        double gv = exp(rng_uniform(&r, log(1e-8), log(0.49)));
        num_gain_t g;
        double got;
        memset(&g, 0, sizeof g);
        assert_int_equal(num_gain_make((float)gv, &g), HAAC_OK);
        got = (double)num_to_float(num_acc_round(num_acc_scale(num_acc_from(num_from_float((float)a)), g)));
        assert_near(got, (double)num_to_float(num_from_float((float)a)) * (double)num_gain_to_float(g),
                    fabs(a * gv) * 2e-7 + (HAAC_NUM_FIXED ? 1.6e-5 : 1e-30));
    }
}

static void test_gain_make_rejects(void **state)
{
    num_gain_t g;
    (void)state;
    assert_int_equal(num_gain_make(0.5f, &g), HAAC_EINVAL);
    assert_int_equal(num_gain_make(-1e-3f, &g), HAAC_EINVAL);
    assert_int_equal(num_gain_make(NAN, &g), HAAC_EINVAL);
    assert_int_equal(num_gain_make(0.0f, &g), HAAC_OK);
    assert_true(num_acc_round(num_acc_scale(num_acc_from(NUM_ONE), g)) == NUM_ZERO);
}

static void test_valid(void **state)
{
    (void)state;
    assert_true(num_valid(num_from_float(9.0f), num_from_float(10.0f)));
    assert_false(num_valid(num_from_float(11.0f), num_from_float(10.0f)));
    assert_false(num_valid(num_from_float(-11.0f), num_from_float(10.0f)));
#if !HAAC_NUM_FIXED
    assert_false(num_finite(NAN));
    assert_false(num_finite(INFINITY));
    assert_false(num_valid(NAN, 10.0f));
#endif
}

#if HAAC_NUM_FIXED
static void test_q16_saturates(void **state)
{
    (void)state;
    assert_true(num_add(NUM_MAX, NUM_ONE) == NUM_MAX);
    assert_true(num_sub(NUM_MIN, NUM_ONE) == NUM_MIN);
    assert_true(num_mul(num_from_float(30000.0f), num_from_float(30000.0f)) == NUM_MAX);
    assert_true(num_mul(num_from_float(-30000.0f), num_from_float(30000.0f)) == NUM_MIN);
    assert_true(num_neg(INT32_MIN) == NUM_MAX);
    assert_true(num_from_float(1e9f) == NUM_MAX);
    assert_true(num_from_float(NAN) == 0);
    assert_true(num_acc_add(INT64_MAX, 1) == INT64_MAX);
    assert_true(num_acc_round(INT64_MAX) == NUM_MAX);
    /* rounding to nearest in the product */
    assert_true(num_mul(1, 32768) == 1); /* 2^-16 * 0.5 = 2^-17 rounds up to 1 LSB */
    assert_true(num_to_q16(num_from_q16(INT32_MIN)) == NUM_MIN);
}
#endif


/* ---- functions added for the per-step cost (num_in_range, num_mul_fits,
 * num_mul_sgn, num_dot_*, num_acc_sub_scaled, and the Q16.16 fast paths): each must give
 * the value of the plain definition it replaces ---- */

static num_t draw_hn(rng_t *r)
{
    uint64_t x = rng_next(r);
    switch (x & 3u) {
    case 0: return num_from_float((float)rng_uniform(r, -4.0, 4.0));
    case 1: return num_from_float((float)rng_uniform(r, -40000.0, 40000.0));
    default: return num_from_float((float)(rng_uniform(r, -1.0, 1.0) * pow(10.0, rng_uniform(r, -6.0, 4.6))));
    }
}

static void test_in_range_matches_valid(void **state)
{
    static const float limits[] = {0.0f, 1.0f, 5.5f, 1000.0f, 20000.0f, 30000.0f, 32767.0f};
    rng_t r = {31337};
    size_t k;
    int i;
    (void)state;
    for (k = 0; k < sizeof limits / sizeof limits[0]; k++) {
        num_t lim = num_from_float(limits[k]);
        num_range_key_t key = num_range_key(lim);
        num_t edge[8];
        edge[0] = lim;
        edge[1] = num_neg(lim);
        edge[2] = NUM_ZERO;
        edge[3] = NUM_MAX;
        edge[4] = num_neg(NUM_MAX);
#if HAAC_NUM_FIXED
        edge[5] = lim + 1;
        edge[6] = -lim - 1;
        edge[7] = INT32_MIN;
#else
        edge[5] = nextafterf(lim, INFINITY);
        edge[6] = -0.0f;
        edge[7] = NAN;
#endif
        for (i = 0; i < 8; i++) {
            assert_int_equal(num_in_range(edge[i], key), num_valid(edge[i], lim));
        }
        for (i = 0; i < 20000; i++) {
            num_t x = draw_hn(&r);
            assert_int_equal(num_in_range(x, key), num_valid(x, lim));
        }
    }
#if !HAAC_NUM_FIXED
    assert_false(num_in_range(INFINITY, num_range_key(1000.0f)));
    assert_false(num_in_range(-INFINITY, num_range_key(1000.0f)));
    /* num_finite keeps its bound: finite and |x| <= NUM_MAX */
    assert_true(num_finite(NUM_MAX) && num_finite(-NUM_MAX) && num_finite(-0.0f));
    assert_false(num_finite(nextafterf(NUM_MAX, INFINITY)) || num_finite(3.3e38f));
    assert_false(num_finite(NAN) || num_finite(-INFINITY));
#endif
}

static void test_mul_fits_and_mul_sgn(void **state)
{
    rng_t r = {4711};
    int i;
    (void)state;
    for (i = 0; i < 50000; i++) {
        num_t a = draw_hn(&r);
        num_t t = num_from_float((float)rng_uniform(&r, -1.0, 1.0));
        num_t s;
        num_t c;
        if (i % 7 == 0) {
            t = (i & 8) ? NUM_ONE : num_neg(NUM_ONE);
        }
        if (i % 11 == 0) {
            a = (i & 16) ? NUM_MAX : num_neg(NUM_MAX);
        }
        assert_true(num_mul_fits(a, t) == num_mul(a, t));
        num_sincos_turns((uint32_t)rng_next(&r), &s, &c);
        assert_true(num_mul_fits(a, s) == num_mul(a, s));
        assert_true(num_mul_fits(a, c) == num_mul(a, c));
        assert_true(num_mul_sgn(a, num_sgn(t)) == num_mul(a, num_sgn(t)));
    }
    assert_true(num_mul_sgn(NUM_MAX, num_neg(NUM_ONE)) == num_neg(NUM_MAX));
    assert_true(num_mul_sgn(NUM_MAX, NUM_ZERO) == NUM_ZERO);
}

/* num_mul_fits relies on |sin|, |cos| <= 1 (NUM_ONE) for every phase. */
static void test_sincos_bounded_by_one(void **state)
{
    rng_t r = {2718};
    int i;
    (void)state;
    for (i = 0; i < 200000; i++) {
        num_t s;
        num_t c;
        num_sincos_turns((uint32_t)rng_next(&r), &s, &c);
        assert_true(num_abs(s) <= NUM_ONE && num_abs(c) <= NUM_ONE);
    }
}

static void test_plain_sums(void **state)
{
    rng_t r = {99991};
    int i;
    (void)state;
    for (i = 0; i < 20000; i++) {
        num_t a = draw_hn(&r), b = draw_hn(&r), c = draw_hn(&r), d = draw_hn(&r);
        num_t got = num_dot_round(num_dot_mac(num_dot_mac(num_dot_zero(), a, b), c, d));
        num_t wide = num_acc_round(num_acc_mac(num_acc_mac(num_acc_from(NUM_ZERO), a, b), c, d));
#if HAAC_NUM_FIXED
        assert_true(got == wide); /* the same exact Q32.32 sum */
#else
        double want = (double)a * (double)b + (double)c * (double)d;
        double mag = fabs((double)a * (double)b) + fabs((double)c * (double)d);
        assert_near(got, want, mag * 2.5e-7);
        assert_near(wide, want, mag * 2.5e-7);
#endif
        assert_true(num_dot_round(num_dot_from(a)) == a);
    }
}

static void test_hw_sub_scaled(void **state)
{
    rng_t r = {8080};
    int i;
    (void)state;
    for (i = 0; i < 20000; i++) {
        num_gain_t g;
        num_acc_t acc = num_acc_mac(num_acc_from(draw_hn(&r)), draw_hn(&r), draw_hn(&r));
        num_t x = draw_hn(&r);
        num_acc_t want;
        num_acc_t got;
        memset(&g, 0, sizeof g);
        assert_int_equal(num_gain_make((float)exp(rng_uniform(&r, log(1e-8), log(0.49))), &g), HAAC_OK);
        want = num_acc_add(acc, num_acc_neg(num_acc_scale(num_acc_from(x), g)));
        got = num_acc_sub_scaled(acc, num_dot_from(x), g);
        assert_true(num_acc_round(got) == num_acc_round(want));
#if HAAC_NUM_FIXED
        assert_true(got == want);
        {
            num_dot_t sum = num_dot_mac(num_dot_mac(num_dot_zero(), x, draw_hn(&r)), draw_hn(&r), x);
            assert_true(num_acc_sub_scaled(acc, sum, g) == num_acc_add(acc, num_acc_neg(num_acc_scale(sum, g))));
        }
        assert_true(num_acc_add_num(acc, x) == num_acc_add(acc, num_acc_from(x)));
#else
        assert_near(got.hi + got.lo, want.hi + want.lo, 0.0);
        {
            /* num_acc_add_num is num_acc_add with a plain addend */
            num_acc_t a1 = num_acc_add_num(acc, x);
            num_acc_t a2 = num_acc_add(acc, num_acc_from(x));
            assert_true(num_acc_round(a1) == num_acc_round(a2));
            assert_true(a1.hi == a2.hi);
        }
#endif
    }
}

#if HAAC_NUM_FIXED
/* The fast paths of num_mul, num_acc_round, num_acc_add_small and num_to_float against
 * their plain 64-bit / float definitions, edges included. */
static void test_q16_fast_paths(void **state)
{
    static const int64_t wedge[] = {0, 1, -1, INT64_MAX, -INT64_MAX, (int64_t)1 << 46,
                                    -((int64_t)1 << 46), ((int64_t)1 << 46) - 1,
                                    ((int64_t)0x7FFF << 32) + 0x7FFF8000ll, (int64_t)1 << 62,
                                    -((int64_t)1 << 62), INT64_MAX - 0x8000, INT64_MAX - 0x7FFF};
    static const int32_t nedge[] = {0, 1, -1, INT32_MAX, -INT32_MAX, INT32_MIN, 65536, -65536,
                                    0x40000000, -0x40000000, 0x00800000, -0x00800000, 0x7FFF8000};
    rng_t r = {1234567};
    size_t k;
    size_t l;
    int i;
    (void)state;
    for (k = 0; k < sizeof wedge / sizeof wedge[0]; k++) {
        int64_t a = wedge[k];
        int64_t want = a > NUM_ACC_MAX - 0x8000 ? NUM_MAX : num_sat64((a + 0x8000) >> 16);
        assert_true(num_acc_round(a) == want);
        assert_true(num_acc_round_sat(a) == want);
        assert_true(num_acc_round(-a) == num_acc_round_sat(-a));
        for (l = 0; l < sizeof wedge / sizeof wedge[0]; l++) {
            int64_t b = wedge[l];
            int64_t sum = (b > 0 && a > NUM_ACC_MAX - b) ? NUM_ACC_MAX : ((b < 0 && a < NUM_ACC_MIN - b) ? NUM_ACC_MIN : a + b);
            assert_true(num_acc_add(a, b) == sum);
            if (b < ((int64_t)1 << 62) && b > -((int64_t)1 << 62)) {
                assert_true(num_acc_add_small(a, b) == sum);
            }
        }
    }
    for (k = 0; k < sizeof nedge / sizeof nedge[0]; k++) {
        for (l = 0; l < sizeof nedge / sizeof nedge[0]; l++) {
            int32_t a = nedge[k], b = nedge[l];
            num_t want = num_sat64(((int64_t)a * b + 0x8000) >> 16);
            assert_true(num_mul(a, b) == want);
            assert_true(num_mul_sat(a, b) == want);
            assert_true(num_add(a, b) == num_sat64((int64_t)a + b));
            assert_true(num_sub(a, b) == num_sat64((int64_t)a - b));
        }
        assert_true(num_to_float(nedge[k]) == (float)nedge[k] * (1.0f / 65536.0f));
    }
    for (i = 0; i < 200000; i++) {
        int32_t a = (int32_t)(uint32_t)rng_next(&r) >> (rng_next(&r) % 31u);
        int32_t b = (int32_t)(uint32_t)rng_next(&r) >> (rng_next(&r) % 31u);
        int64_t w = (int64_t)rng_next(&r) >> (rng_next(&r) % 63u);
        int64_t p = (int64_t)a * b;
        assert_true(num_mul(a, b) == num_sat64((p + 0x8000) >> 16));
        assert_true(num_add(a, b) == num_sat64((int64_t)a + b));
        assert_true(num_sub(a, b) == num_sat64((int64_t)a - b));
        assert_true(num_acc_round(w) == (w > NUM_ACC_MAX - 0x8000 ? NUM_MAX : num_sat64((w + 0x8000) >> 16)));
        assert_true(num_acc_add_small(w, p) == num_acc_add_sat(w, p));
        assert_true(num_acc_mac(w, a, b) == num_acc_add_sat(w, p));
        assert_true(num_to_float(a) == (float)a * (1.0f / 65536.0f));
    }
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sincos_accuracy),
        cmocka_unit_test(test_sincos_turns_quadrants),
        cmocka_unit_test(test_sqrt),
        cmocka_unit_test(test_div),
        cmocka_unit_test(test_wide_accumulator_keeps_small_increments),
        cmocka_unit_test(test_hw_scale_matches_double),
        cmocka_unit_test(test_gain_make_rejects),
        cmocka_unit_test(test_valid),
#if HAAC_NUM_FIXED
        cmocka_unit_test(test_q16_saturates),
        cmocka_unit_test(test_q16_fast_paths),
#endif
        cmocka_unit_test(test_in_range_matches_valid),
        cmocka_unit_test(test_mul_fits_and_mul_sgn),
        cmocka_unit_test(test_sincos_bounded_by_one),
        cmocka_unit_test(test_plain_sums),
        cmocka_unit_test(test_hw_sub_scaled),
    };
    return cmocka_run_group_tests_name("num_" NUM_BACKEND_NAME, tests, NULL, NULL);
}
