/* test_params.c - presets, parameter table, validation (backend-neutral). */
#include <string.h>
#include "test_support.h"
#include "ctrl_params.h"
#include "traj_params.h"

static void test_presets_valid(void **state)
{
    ctrl_params_t p;
    int k, s;
    (void)state;
    for (k = 0; k < CTRL_KIND_COUNT; k++) {
        for (s = 0; s < CTRL_PRESET_COUNT; s++) {
            assert_int_equal(ctrl_params_preset(&p, (ctrl_kind_t)k, MODEL_ARM2, (ctrl_preset_t)s), HAAC_OK);
            assert_int_equal(ctrl_params_check(&p), HAAC_OK);
            assert_int_equal(p.period_us, 1250);
        }
    }
    assert_int_equal(ctrl_params_preset(&p, CTRL_KIND_COUNT, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_EINVAL);
    assert_int_equal(ctrl_params_preset(&p, CTRL_HAAC, MODEL_COUNT, CTRL_PRESET_PAPER), HAAC_EINVAL);
    assert_int_equal(ctrl_params_preset(NULL, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_EINVAL);
}

/* The paper's numbers (section III, cases 1-3) are what the preset holds. */
static void test_paper_values(void **state)
{
    ctrl_params_t p;
    (void)state;
    assert_int_equal(ctrl_params_preset(&p, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
    assert_true(p.features == 0u);
    assert_near(p.kf[0], 200.0, 0);
    assert_near(p.kappa1, 5.0, 0);
    assert_near(p.kappa2_delta, 0.1, 1e-7);
    assert_near(p.lambda[1], 5.0, 0);
    assert_near(p.adapt_gain[2], 0.2, 1e-7);
    assert_near(p.p_hat0[0], 0.0, 0);
    assert_int_equal(ctrl_params_preset(&p, CTRL_PDAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
    assert_near(p.kp[0], 150.0, 0);
    assert_near(p.kd[1], 550.0, 0);
    assert_int_equal(ctrl_params_preset(&p, CTRL_SMAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
    assert_near(p.p_hat0[0], 0.95 * 11.6052, 1e-5);
    assert_near(p.smac_pbar[2], 0.05 * 5.1441, 1e-6);
}

static void test_set_get(void **state)
{
    ctrl_params_t p, before;
    float v;
    uint32_t id;
    (void)state;
    assert_int_equal(ctrl_params_preset(&p, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
    assert_int_equal(ctrl_params_set(&p, PARAM_KF, 1, 123.5f), HAAC_OK);
    assert_near(p.kf[1], 123.5, 0);
    assert_int_equal(ctrl_params_get(&p, PARAM_KF, 1, &v), HAAC_OK);
    assert_near(v, 123.5, 0);
    assert_int_equal(ctrl_params_set(&p, PARAM_PERIOD_US, 0, 100.0f), HAAC_OK);
    assert_int_equal(p.period_us, 100);
    memcpy(&before, &p, sizeof p);
    /* errors leave p untouched */
    assert_int_equal(ctrl_params_set(&p, PARAM_PERIOD_US, 0, 99.0f), HAAC_ERANGE);
    assert_int_equal(ctrl_params_set(&p, PARAM_PERIOD_US, 0, 1250.5f), HAAC_ERANGE);
    assert_int_equal(ctrl_params_set(&p, PARAM_PERIOD_US, 0, 500.5f), HAAC_ERANGE);
    assert_int_equal(ctrl_params_set(&p, PARAM_KF, 0, NAN), HAAC_ENONFINITE);
    assert_int_equal(ctrl_params_set(&p, PARAM_KF, 0, -1.0f), HAAC_ERANGE);
    assert_int_equal(ctrl_params_set(&p, PARAM_KF, HAAC_MAX_JOINTS, 1.0f), HAAC_EINVAL);
    assert_int_equal(ctrl_params_set(&p, PARAM_KAPPA1, 1, 1.0f), HAAC_EINVAL);
    assert_int_equal(ctrl_params_set(&p, 0, 0, 1.0f), HAAC_EINVAL);
    assert_int_equal(ctrl_params_set(&p, PARAM_ID_MAX + 1, 0, 1.0f), HAAC_EINVAL);
    assert_memory_equal(&before, &p, sizeof p);
    /* every identifier 1..PARAM_ID_MAX is readable */
    for (id = 1; id <= PARAM_ID_MAX; id++) {
        assert_int_equal(ctrl_params_get(&p, id, 0, &v), HAAC_OK);
    }
}

static void test_check_cross(void **state)
{
    ctrl_params_t p;
    (void)state;
    assert_int_equal(ctrl_params_preset(&p, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
    p.p_min[1] = 10.0f;
    p.p_max[1] = 5.0f;
    assert_int_equal(ctrl_params_check(&p), HAAC_ERANGE);
    assert_int_equal(ctrl_params_preset(&p, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
    p.qddot_filter_hz = 400.0f; /* Nyquist at 800 Hz */
    assert_int_equal(ctrl_params_check(&p), HAAC_ERANGE);
    assert_int_equal(ctrl_params_preset(&p, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER), HAAC_OK);
    p.kappa1 = NAN;
    assert_int_equal(ctrl_params_check(&p), HAAC_ENONFINITE);
}

static void test_traj_params(void **state)
{
    traj_params_t t;
    (void)state;
    traj_params_paper(&t);
    assert_int_equal(traj_params_check(&t), HAAC_OK);
    t.freq_hz[0] = -1.0f;
    assert_int_equal(traj_params_check(&t), HAAC_ERANGE);
    traj_params_paper(&t);
    t.amp_rad[1] = INFINITY;
    assert_int_equal(traj_params_check(&t), HAAC_ENONFINITE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_presets_valid), cmocka_unit_test(test_paper_values),
        cmocka_unit_test(test_set_get),       cmocka_unit_test(test_check_cross),
        cmocka_unit_test(test_traj_params),
    };
    return cmocka_run_group_tests_name("params", tests, NULL, NULL);
}
