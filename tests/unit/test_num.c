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
        hn_t xs = hn_from_float((float)x);
        double xr = (double)hn_to_float(xs); /* the angle actually represented */
        hn_t s, c;
        double es, ec;
        hn_sincos(xs, &s, &c);
        es = fabs((double)hn_to_float(s) - sin(xr));
        ec = fabs((double)hn_to_float(c) - cos(xr));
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
        hn_t s, c;
        hn_sincos_turns(v[i].phase, &s, &c);
        assert_near(hn_to_float(s), v[i].s, TOL_SINCOS);
        assert_near(hn_to_float(c), v[i].c, TOL_SINCOS);
    }
}

static void test_sqrt(void **state)
{
    rng_t r = {12345};
    int i;
    (void)state;
    assert_true(hn_sqrt(HN_ZERO) == HN_ZERO);
    assert_true(hn_sqrt(hn_from_float(-4.0f)) == HN_ZERO);
    assert_near(hn_to_float(hn_sqrt(hn_from_float(4.0f))), 2.0, 1e-6);
    for (i = 0; i < 100000; i++) {
        double x = exp(rng_uniform(&r, log(1e-4), log(30000.0)));
        hn_t xs = hn_from_float((float)x);
        double xr = (double)hn_to_float(xs);
        double got = (double)hn_to_float(hn_sqrt(xs));
        double want = sqrt(xr);
        assert_near(got, want, want * TOL_SQRT_REL + TOL_SQRT_ABS);
    }
}

static void test_div(void **state)
{
    (void)state;
    assert_near(hn_to_float(hn_div(hn_from_float(1.0f), hn_from_float(3.0f))), 1.0 / 3.0, 2e-5);
    assert_near(hn_to_float(hn_div(hn_from_float(-7.5f), hn_from_float(2.5f))), -3.0, 2e-5);
    assert_true(hn_div(HN_ONE, HN_ZERO) == HN_MAX);
    assert_true(hn_div(hn_neg(HN_ONE), HN_ZERO) == hn_neg(HN_MAX));
    assert_true(hn_div(HN_ZERO, HN_ZERO) == HN_ZERO);
}

/* The point of hw_t: 10^6 increments of 1e-7 onto 11.6 must not vanish. */
static void test_wide_accumulator_keeps_small_increments(void **state)
{
    hw_t acc = hw_from(hn_from_float(11.6052f));
    hn_gain_t g;
    hw_t inc;
    int i;
    (void)state;
    /* increment = 0.0008 * 1.25e-4 = 1e-7, formed as in the adaptive law */
    assert_int_equal(hn_gain_make(1.25e-4f, &g), HAAC_OK);
    inc = hw_scale(hw_mac(hw_from(HN_ZERO), hn_from_float(0.02f), hn_from_float(0.04f)), g);
    for (i = 0; i < 1000000; i++) {
        acc = hw_add(acc, inc);
    }
    /* expected 11.6052 + 0.1 (relative error of the increment itself ~1e-3
     * in Q16.16, from 0.02 and 0.04 being rounded to 2^-16) */
    assert_near(hn_to_float(hw_round(acc)), (double)hn_to_float(hn_from_float(11.6052f)) + 0.1,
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
        hn_gain_t g;
        double got;
        memset(&g, 0, sizeof g);
        assert_int_equal(hn_gain_make((float)gv, &g), HAAC_OK);
        got = (double)hn_to_float(hw_round(hw_scale(hw_from(hn_from_float((float)a)), g)));
        assert_near(got, (double)hn_to_float(hn_from_float((float)a)) * (double)hn_gain_to_float(g),
                    fabs(a * gv) * 2e-7 + (HAAC_NUM_FIXED ? 1.6e-5 : 1e-30));
    }
}

static void test_gain_make_rejects(void **state)
{
    hn_gain_t g;
    (void)state;
    assert_int_equal(hn_gain_make(0.5f, &g), HAAC_EINVAL);
    assert_int_equal(hn_gain_make(-1e-3f, &g), HAAC_EINVAL);
    assert_int_equal(hn_gain_make(NAN, &g), HAAC_EINVAL);
    assert_int_equal(hn_gain_make(0.0f, &g), HAAC_OK);
    assert_true(hw_round(hw_scale(hw_from(HN_ONE), g)) == HN_ZERO);
}

static void test_valid(void **state)
{
    (void)state;
    assert_true(hn_valid(hn_from_float(9.0f), hn_from_float(10.0f)));
    assert_false(hn_valid(hn_from_float(11.0f), hn_from_float(10.0f)));
    assert_false(hn_valid(hn_from_float(-11.0f), hn_from_float(10.0f)));
#if !HAAC_NUM_FIXED
    assert_false(hn_finite(NAN));
    assert_false(hn_finite(INFINITY));
    assert_false(hn_valid(NAN, 10.0f));
#endif
}

#if HAAC_NUM_FIXED
static void test_q16_saturates(void **state)
{
    (void)state;
    assert_true(hn_add(HN_MAX, HN_ONE) == HN_MAX);
    assert_true(hn_sub(HN_MIN, HN_ONE) == HN_MIN);
    assert_true(hn_mul(hn_from_float(30000.0f), hn_from_float(30000.0f)) == HN_MAX);
    assert_true(hn_mul(hn_from_float(-30000.0f), hn_from_float(30000.0f)) == HN_MIN);
    assert_true(hn_neg(INT32_MIN) == HN_MAX);
    assert_true(hn_from_float(1e9f) == HN_MAX);
    assert_true(hn_from_float(NAN) == 0);
    assert_true(hw_add(INT64_MAX, 1) == INT64_MAX);
    assert_true(hw_round(INT64_MAX) == HN_MAX);
    /* rounding to nearest in the product */
    assert_true(hn_mul(1, 32768) == 1); /* 2^-16 * 0.5 = 2^-17 rounds up to 1 LSB */
    assert_true(hn_to_q16(hn_from_q16(INT32_MIN)) == HN_MIN);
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
#endif
    };
    return cmocka_run_group_tests_name("num_" HN_BACKEND_NAME, tests, NULL, NULL);
}
