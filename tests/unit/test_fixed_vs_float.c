/*
 * test_fixed_vs_float.c - closed-loop runs of the paper's case 3 (HAAC,
 * disturbance 26, 10 s at 800 Hz, 4 RK4 substeps) on the simple C plant,
 * once with the float and once with the fixed-point backend, through the
 * backend-neutral interface (Q16.16 samples in, Q16.16 torque out).
 *
 * Stated bounds (docs/numerics.md), each sample of the whole run including
 * the start-up transient (torque up to ~1400 N m):
 *   |e_q16 - e_f32| <= 1e-3 rad (65 LSB; the tracking error itself is ~5e-3),
 *   after the first 0.5 s |tau_q16 - tau_f32| <= 3 N m, RMS <= 0.3 N m.
 * The measured figures are printed (and quoted in docs/numerics.md).
 */
#include <stdlib.h>
#include <string.h>
#include "test_support.h"
#include "arm2_plant.h"
#include "ctrl_backend.h"
#include "ctrl.h"

#define RATE_HZ 800
#define STEPS (10 * RATE_HZ)

typedef struct {
    double e[STEPS][2];
    double tau[STEPS][2];
} trace_t;

static void run(const ctrl_backend_t *be, const ctrl_params_t *p, trace_t *tr)
{
    ctrl_ctx_t ctx;
    traj_params_t tp;
    arm2_plant_t plant;
    double h = (double)p->period_us * 1e-6;
    uint32_t k;

    traj_params_paper(&tp);
    assert_int_equal(be->configure(&ctx, p, &tp), HAAC_OK);
    arm2_plant_init(&plant);
    for (k = 0; k < STEPS; k++) {
        ctrl_sample_t in;
        ctrl_result_t out;
        double tau[2];
        double t = k * h;
        int i;
        for (i = 0; i < 2; i++) {
            in.q_q16[i] = arm2_to_q16(plant.q[i]);
            in.qdot_q16[i] = arm2_to_q16(plant.qd[i]);
        }
        assert_int_equal(be->step(&ctx, k, &in, &out), HAAC_OK);
        tr->e[k][0] = plant.q[0] - sin(6.283185307179586 * t);
        tr->e[k][1] = plant.q[1] - cos(6.283185307179586 * t);
        for (i = 0; i < 2; i++) {
            tau[i] = out.torque_q16[i] / 65536.0;
            tr->tau[k][i] = tau[i];
        }
        arm2_plant_step(&plant, tau, h, 4);
    }
}

/* Chattering figure: mean |second difference| of the torque per sample. A
 * smooth 1 Hz torque of 1000 N m contributes 0.06 N m; a sign that flips
 * every sample contributes twice its jump. */
static double chatter(const trace_t *tr, int from)
{
    double c = 0;
    int k, i;
    for (k = from + 2; k < STEPS; k++)
        for (i = 0; i < 2; i++) c += fabs(tr->tau[k][i] - 2 * tr->tau[k - 1][i] + tr->tau[k - 2][i]);
    return c / (STEPS - from - 2);
}

static double rms_e(const trace_t *tr, int from, int j)
{
    double s = 0;
    int k;
    for (k = from; k < STEPS; k++) s += tr->e[k][j] * tr->e[k][j];
    return sqrt(s / (STEPS - from));
}

static void test_fixed_matches_float(void **state)
{
    ctrl_params_t p;
    trace_t *f = malloc(sizeof *f), *q = malloc(sizeof *q);
    double de_all = 0, de = 0, dtau = 0, dtau2 = 0;
    int k, i, from = RATE_HZ / 2, cnt = 0;
    (void)state;
    assert_non_null(f);
    assert_non_null(q);
    assert_int_equal(ctrl_params_preset(&p, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
    run(&ctrl_backend_f32, &p, f);
    run(&ctrl_backend_q16, &p, q);
    for (k = 0; k < STEPS; k++) {
        for (i = 0; i < 2; i++) {
            double d = fabs(f->e[k][i] - q->e[k][i]);
            if (d > de_all) de_all = d;
            if (k >= from) {
                double dt = fabs(f->tau[k][i] - q->tau[k][i]);
                if (d > de) de = d;
                if (dt > dtau) dtau = dt;
                dtau2 += dt * dt;
                cnt++;
            }
        }
    }
    dtau2 = sqrt(dtau2 / cnt);
    printf("  case 3, f32 vs q16: max|de| all %.3g rad, after 0.5 s %.3g rad; "
           "max|dtau| %.3g N m, rms %.3g N m\n", de_all, de, dtau, dtau2);
    printf("  rms e (2nd half) f32 [%.3g %.3g] q16 [%.3g %.3g] rad\n", rms_e(f, STEPS / 2, 0),
           rms_e(f, STEPS / 2, 1), rms_e(q, STEPS / 2, 0), rms_e(q, STEPS / 2, 1));
    assert_true(de_all <= 1e-3);
    assert_true(dtau <= 3.0);
    assert_true(dtau2 <= 0.3);
    /* and the loop tracks: errors end small in both */
    for (i = 0; i < 2; i++) {
        assert_true(rms_e(f, STEPS / 2, i) < 0.01);
        assert_true(rms_e(q, STEPS / 2, i) < 0.01);
    }
    free(f);
    free(q);
}

/* With a conservatively large kappa2 (the paper's Remark: "usually chosen to
 * be conservatively large ... not desirable due to the chattering"), the
 * semi-implicit option removes most of the discretisation chattering
 * without losing tracking, in both backends. */
static void test_implicit_reduces_chattering(void **state)
{
    const ctrl_backend_t *be[2] = {&ctrl_backend_f32, &ctrl_backend_q16};
    trace_t *ex = malloc(sizeof *ex), *im = malloc(sizeof *im);
    int b, i;
    (void)state;
    for (b = 0; b < 2; b++) {
        ctrl_params_t p;
        double c_ex, c_im;
        assert_int_equal(ctrl_params_preset(&p, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
        p.kappa2_scale = 0.0f;
        p.kappa2_delta = 3000.0f; /* fixed kappa2 */
        run(be[b], &p, ex);
        p.features = CTRL_F_ST_SEMI_IMPLICIT;
        run(be[b], &p, im);
        c_ex = chatter(ex, STEPS / 2);
        c_im = chatter(im, STEPS / 2);
        printf("  %s, kappa2 = 3000: chatter explicit %.3f, semi-implicit %.3f N m; "
               "rms e explicit [%.3g %.3g] semi-implicit [%.3g %.3g]\n",
               be[b]->name, c_ex, c_im, rms_e(ex, STEPS / 2, 0), rms_e(ex, STEPS / 2, 1),
               rms_e(im, STEPS / 2, 0), rms_e(im, STEPS / 2, 1));
        assert_true(c_im < 0.5 * c_ex);
        for (i = 0; i < 2; i++) {
            assert_true(rms_e(im, STEPS / 2, i) <= 1.5 * rms_e(ex, STEPS / 2, i) + 1e-4);
        }
    }
    free(ex);
    free(im);
}

/* The production preset stays within its torque limit and stays stable
 * (PD-AC tracks poorly in every configuration, as in the paper). */
static void test_production_bounded(void **state)
{
    const ctrl_backend_t *be[2] = {&ctrl_backend_f32, &ctrl_backend_q16};
    trace_t *tr = malloc(sizeof *tr);
    int b, k, i, kind;
    (void)state;
    for (kind = 0; kind < CTRL_KIND_COUNT; kind++) {
        for (b = 0; b < 2; b++) {
            ctrl_params_t p;
            assert_int_equal(ctrl_params_preset(&p, (ctrl_kind_t)kind, MODEL_ARM2, CTRL_PRESET_PRODUCTION), HAAC_OK);
            run(be[b], &p, tr);
            for (k = 0; k < STEPS; k++)
                for (i = 0; i < 2; i++) assert_true(fabs(tr->tau[k][i]) <= p.torque_max_nm[i] + 1e-4);
            for (i = 0; i < 2; i++) {
                assert_true(rms_e(tr, STEPS / 2, i) < (kind == CTRL_PDAC ? 0.2 : 0.01));
            }
        }
    }
    free(tr);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fixed_matches_float),
        cmocka_unit_test(test_implicit_reduces_chattering),
        cmocka_unit_test(test_production_bounded),
    };
    return cmocka_run_group_tests_name("fixed_vs_float", tests, NULL, NULL);
}
