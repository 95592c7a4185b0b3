/*
 * test_excite.c - the drive's torque excitation (firmware/core/excite.h)
 * through both backends' neutral interface: the fields' checks (amplitude
 * limit refused, lines and period), the amplitude clamped to the torque
 * limit, the chirp of the integer phase (periodic, the reference the host
 * computes), float and fixed point within the fixed point's resolution, and
 * no excitation on a step that faults.
 */
#include <string.h>
#include "test_support.h"
#include "ctrl_backend.h"
#include "ctrl.h"
#include "excite.h"

#define N_PER 800u
#define LO 4u
#define HI 120u
#define AMP 60.0f

static void exc_params(traj_params_t *t, float amp)
{
    traj_params_paper(t);
    t->exc_amp_nm[0] = amp;
    t->exc_period_steps[0] = (float)N_PER;
    t->exc_line_lo[0] = (float)LO;
    t->exc_line_hi[0] = (float)HI;
}

/* The chirp as the host computes it, in double from the same integer phase. */
static double ref_nm(uint32_t k, double amp)
{
    uint32_t ph = excite_phase_q32(k % N_PER, N_PER, LO, HI - LO);
    return amp * sin(6.283185307179586 * (double)ph / 4294967296.0);
}

/* Per step k < steps the excitation the backend added: the torque with it
 * minus the torque of the same inputs without it (the law does not see it). */
static void excitation_of(const ctrl_backend_t *be, const ctrl_params_t *p, float amp, uint32_t steps, double *r)
{
    static ctrl_ctx_t on;
    static ctrl_ctx_t off;
    traj_params_t t;
    uint32_t k;

    exc_params(&t, amp);
    assert_int_equal(be->configure(&on, p, &t), HAAC_OK);
    t.exc_amp_nm[0] = 0.0f;
    assert_int_equal(be->configure(&off, p, &t), HAAC_OK);
    for (k = 0; k < steps; k++) {
        ctrl_sample_t in;
        ctrl_result_t a;
        ctrl_result_t b;
        memset(&in, 0, sizeof in);
        in.q_q16[0] = (int32_t)(k % 97u) * 64;
        in.qdot_q16[0] = 3000;
        assert_int_equal(be->step(&on, k, &in, &a), HAAC_OK);
        assert_int_equal(be->step(&off, k, &in, &b), HAAC_OK);
        r[k] = (double)(a.torque_q16[0] - b.torque_q16[0]) / 65536.0;
        assert_int_equal(a.torque_q16[1], b.torque_q16[1]); /* joint 2 not excited */
    }
}

static void pdac(ctrl_params_t *p)
{
    assert_int_equal(ctrl_params_preset(p, CTRL_PDAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
}

static void test_fields_checked(void **state)
{
    traj_params_t t;
    (void)state;
    exc_params(&t, AMP);
    assert_int_equal(traj_params_check(&t), HAAC_OK);
    exc_params(&t, TRAJ_EXC_AMP_MAX_NM);
    assert_int_equal(traj_params_check(&t), HAAC_OK);
    exc_params(&t, TRAJ_EXC_AMP_MAX_NM * 1.01f); /* the amplitude limit */
    assert_int_equal(traj_params_check(&t), HAAC_ERANGE);
    exc_params(&t, -1.0f);
    assert_int_equal(traj_params_check(&t), HAAC_ERANGE);
    exc_params(&t, NAN);
    assert_int_equal(traj_params_check(&t), HAAC_ENONFINITE);
    exc_params(&t, AMP);
    t.exc_line_hi[0] = (float)(N_PER / 2u); /* at Nyquist */
    assert_int_equal(traj_params_check(&t), HAAC_ERANGE);
    exc_params(&t, AMP);
    t.exc_line_lo[0] = 0.0f;
    assert_int_equal(traj_params_check(&t), HAAC_ERANGE);
    exc_params(&t, AMP);
    t.exc_line_lo[0] = (float)(HI + 1u);
    assert_int_equal(traj_params_check(&t), HAAC_ERANGE);
    exc_params(&t, AMP);
    t.exc_period_steps[0] = 800.5f;
    assert_int_equal(traj_params_check(&t), HAAC_ERANGE);
    exc_params(&t, AMP);
    t.exc_period_steps[0] = (float)TRAJ_EXC_PERIOD_MAX + 1.0f;
    assert_int_equal(traj_params_check(&t), HAAC_ERANGE);
    /* off: the lines may be set in any order */
    exc_params(&t, 0.0f);
    t.exc_line_lo[0] = (float)(HI + 1u);
    t.exc_period_steps[0] = 0.0f;
    assert_int_equal(traj_params_check(&t), HAAC_OK);
}

static void test_phase_exact(void **state)
{
    uint32_t n;
    (void)state;
    /* phi(n) = lo n / N + span n^2 / (2 N^2) turns, against long double */
    for (n = 0; n < N_PER; n += 7u) {
        long double turns = (long double)LO * n / N_PER + (long double)(HI - LO) * n * n / (2.0L * N_PER * N_PER);
        long double frac = turns - (long double)(uint64_t)turns;
        double want = (double)(frac * 4294967296.0L);
        assert_true(fabs((double)excite_phase_q32(n, N_PER, LO, HI - LO) - want) <= 1.0);
    }
    /* the largest period stays exact (no 64-bit overflow) */
    n = TRAJ_EXC_PERIOD_MAX - 1u;
    {
        long double turns = (long double)1000 * n / TRAJ_EXC_PERIOD_MAX +
                            (long double)15000 * n * n / (2.0L * TRAJ_EXC_PERIOD_MAX * TRAJ_EXC_PERIOD_MAX);
        long double frac = turns - (long double)(uint64_t)turns;
        assert_true(fabs((double)excite_phase_q32(n, TRAJ_EXC_PERIOD_MAX, 1000, 15000) -
                         (double)(frac * 4294967296.0L)) <= 1.0);
    }
}

static void test_backends_agree(void **state)
{
    static double rf[2 * N_PER];
    static double rq[2 * N_PER];
    ctrl_params_t p;
    double ef = 0.0, eq = 0.0, dfq = 0.0, peak = 0.0, dper = 0.0;
    uint32_t k;
    (void)state;
    pdac(&p);
    excitation_of(&ctrl_backend_f32, &p, AMP, 2u * N_PER, rf);
    excitation_of(&ctrl_backend_q16, &p, AMP, 2u * N_PER, rq);
    for (k = 0; k < 2u * N_PER; k++) {
        double want = ref_nm(k, AMP);
        ef = fmax(ef, fabs(rf[k] - want));
        eq = fmax(eq, fabs(rq[k] - want));
        dfq = fmax(dfq, fabs(rf[k] - rq[k]));
        peak = fmax(peak, fabs(rf[k]));
        if (k >= N_PER) {
            assert_true(rq[k] == rq[k - N_PER]); /* periodic: to the bit in fixed point */
            dper = fmax(dper, fabs(rf[k] - rf[k - N_PER]));
        }
    }
    printf("  chirp %g N m: max|f32 - ref| %.3g, max|q16 - ref| %.3g, max|f32 - q16| %.3g N m, peak %.4g, f32 period to period %.3g\n",
           (double)AMP, ef, eq, dfq, peak, dper);
    /* float: its rounding of A sin; fixed: the Q16.16 sine (a few LSB) times A */
    assert_true(ef <= 1e-3);
    assert_true(dper <= 1e-3);
    assert_true(eq <= (double)AMP * 4.0 / 65536.0);
    assert_true(dfq <= (double)AMP * 2.0 / 65536.0); /* within two LSB of A in Q16.16 */
    assert_true(peak > 0.999 * AMP);
}

static void test_amplitude_clamped(void **state)
{
    static double r[N_PER];
    ctrl_params_t p;
    double peak = 0.0;
    uint32_t k;
    (void)state;
    pdac(&p);
    p.torque_max_nm[0] = 25.0f; /* below the 60 N m asked for */
    excitation_of(&ctrl_backend_q16, &p, AMP, N_PER, r);
    for (k = 0; k < N_PER; k++) {
        peak = fmax(peak, fabs(r[k]));
        assert_true(fabs(r[k] - ref_nm(k, 25.0)) <= 25.0 * 8.0 / 65536.0);
    }
    assert_true(peak > 24.9 && peak <= 25.0 + 1e-3);
}

static void test_sum_within_torque_limit(void **state)
{
    ctrl_ctx_t ctx;
    ctrl_params_t p;
    traj_params_t t;
    uint32_t k;
    int sat = 0;
    (void)state;
    pdac(&p);
    p.features = CTRL_F_TORQUE_SAT;
    p.torque_max_nm[0] = 60.0f;
    exc_params(&t, AMP);
    assert_int_equal(ctrl_backend_f32.configure(&ctx, &p, &t), HAAC_OK);
    for (k = 0; k < N_PER; k++) {
        ctrl_sample_t in;
        ctrl_result_t out;
        memset(&in, 0, sizeof in);
        in.q_q16[0] = -65536 / 8; /* the law alone asks for ~19 N m */
        assert_int_equal(ctrl_backend_f32.step(&ctx, k, &in, &out), HAAC_OK);
        assert_true(out.torque_q16[0] <= 60 * 65536 && out.torque_q16[0] >= -60 * 65536);
        sat += (out.flags & CTRL_OUT_SAT(0)) != 0u;
    }
    assert_true(sat > 0);
}

static void test_zero_on_fault(void **state)
{
    const ctrl_backend_t *be[2] = {&ctrl_backend_f32, &ctrl_backend_q16};
    int b;
    (void)state;
    for (b = 0; b < 2; b++) {
        ctrl_ctx_t ctx;
        ctrl_params_t p;
        traj_params_t t;
        ctrl_sample_t in;
        ctrl_result_t out;
        uint32_t k;
        pdac(&p);
        exc_params(&t, AMP);
        assert_int_equal(be[b]->configure(&ctx, &p, &t), HAAC_OK);
        memset(&in, 0, sizeof in);
        for (k = 0; k < 10u; k++) {
            assert_int_equal(be[b]->step(&ctx, k, &in, &out), HAAC_OK);
        }
        assert_true(out.torque_q16[0] != 0);
        in.qdot_q16[0] = INT32_MAX; /* beyond qdot_limit: the step faults */
        assert_int_not_equal(be[b]->step(&ctx, 10u, &in, &out), HAAC_OK);
        assert_int_equal(out.torque_q16[0], 0);
        assert_int_equal(out.torque_q16[1], 0);
        assert_true((out.flags & CTRL_OUT_FAULT) != 0u);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fields_checked),   cmocka_unit_test(test_phase_exact),
        cmocka_unit_test(test_backends_agree),   cmocka_unit_test(test_amplitude_clamped),
        cmocka_unit_test(test_sum_within_torque_limit), cmocka_unit_test(test_zero_on_fault),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
