/*
 * ctrl_common.c - configuration, state and the pieces shared by the three
 * control laws (tracking errors, input validation, saturation, adaptation).
 */
#include <stddef.h>
#include <string.h>
#include "ctrl_law.h"
#define LAW(name) name##_rolled
#define LAW_UNROLL
#include "ctrl_law_tmpl.h"
#include "gen/ctrl_cfg_convert.h"

static float absf(float x) { return x < 0.0f ? -x : x; }

haac_err_t ctrl_cfg_init(ctrl_cfg_t *cfg, const ctrl_params_t *p)
{
    const haac_model_t *mdl;
    haac_err_t err;
    float h;
    float tau;
    uint32_t i;

    if (cfg == NULL || p == NULL) {
        return HAAC_EINVAL;
    }
    memset(cfg, 0, sizeof *cfg);
    err = ctrl_params_check(p);
    if (err != HAAC_OK) {
        return err;
    }
    mdl = model_by_id(p->model);
    if (mdl == NULL) {
        return HAAC_EINVAL;
    }
    cfg->model = mdl;
    cfg->kind = p->kind;
    cfg->n = mdl->n;
    cfg->m = mdl->m;
    h = (float)p->period_us * 1.0e-6f;
    if (num_gain_make(h, &cfg->h) != HAAC_OK) {
        return HAAC_EINVAL;
    }
    /* the rows converted one to one (gen/ctrl_cfg_convert.h) and, by hand,
     * what is derived (haac_params.toml: to = "none") */
    for (i = 0; i < M_MAX; i++) {
        if (ctrl_cfg_convert_param(cfg, p, h, i) != HAAC_OK) {
            return HAAC_EINVAL;
        }
        cfg->smac_zeta[i] = num_from_float(absf(p->smac_pbar[i]) + p->smac_zeta_offset);
    }
    for (i = 0; i < N_MAX; i++) {
        float j = p->st_inertia_kgm2[i];
        if (ctrl_cfg_convert_joint(cfg, p, h, i) != HAAC_OK) {
            return HAAC_EINVAL;
        }
        if (num_gain_make(h / j, &cfg->st_h_over_inertia[i]) != HAAC_OK ||
            num_gain_make(h * h / j, &cfg->st_h2_over_inertia[i]) != HAAC_OK) {
            if ((p->features & CTRL_F_ST_SEMI_IMPLICIT) != 0u) {
                return HAAC_EINVAL; /* nominal inertia too small for this period */
            }
            (void)num_gain_make(0.0f, &cfg->st_h_over_inertia[i]);
            (void)num_gain_make(0.0f, &cfg->st_h2_over_inertia[i]);
        }
        /* per-step constants of the semi-implicit law, rounded as the step
         * would round them */
        cfg->st_h_kappa1_over_inertia[i] =
            num_acc_round(num_acc_scale(num_acc_from(num_from_float(p->kappa1)), cfg->st_h_over_inertia[i]));
        cfg->st_h_kappa1_over_inertia_sq[i] =
            num_mul(cfg->st_h_kappa1_over_inertia[i], cfg->st_h_kappa1_over_inertia[i]);
    }
    if (ctrl_cfg_convert_scalars(cfg, p, h) != HAAC_OK) {
        return HAAC_EINVAL;
    }
    cfg->q_key = num_range_key(cfg->q_limit);
    cfg->qdot_key = num_range_key(cfg->qdot_limit);
    cfg->qddot_key = num_range_key(cfg->qddot_limit);
    if (p->kappa2_window_s > 0.0f) {
        float steps = p->kappa2_window_s / h / (float)HAAC_K2_BLOCKS;
        cfg->kappa2_block_steps = steps < 1.0f ? 1u : (uint32_t)(steps + 0.5f);
    }
    /* first-order low-pass of the difference quotient:
     * y_k = tau/(tau+h) y_{k-1} + 1/(tau+h) (qdot_k - qdot_{k-1}) */
    tau = 1.0f / (6.2831853f * p->qddot_filter_hz);
    cfg->qddot_filter_keep = num_from_float(tau / (tau + h));
    cfg->qddot_filter_gain = num_from_float(1.0f / (tau + h));
    return HAAC_OK;
}

haac_err_t ctrl_state_init(const ctrl_cfg_t *cfg, ctrl_state_t *st)
{
    uint32_t j;

    if (cfg == NULL || st == NULL) {
        return HAAC_EINVAL;
    }
    memset(st, 0, sizeof *st);
    for (j = 0; j < M_MAX; j++) {
        st->p_hat[j] = num_acc_from(cfg->p_hat0[j]);
    }
    for (j = 0; j < N_MAX; j++) {
        st->z[j] = num_acc_from(NUM_ZERO);
    }
    return HAAC_OK;
}

haac_err_t ctrl_step(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out)
{
    if (cfg == NULL) {
        return ctrl_safe_output(out, HAAC_EINVAL);
    }
    switch (cfg->kind) {
#include "gen/registry_law_cases.inc"
    case CTRL_KIND_COUNT: break;
    }
    return ctrl_safe_output(out, HAAC_EINVAL);
}

static haac_err_t check_value(num_t x, num_t limit)
{
    if (!num_finite(x)) {
        return HAAC_ENONFINITE;
    }
    return num_valid(x, limit) ? HAAC_OK : HAAC_ERANGE;
}

/* Which error an invalid input is (only reached when the fast check failed):
 * any NaN/inf gives HAAC_ENONFINITE, else a value beyond its limit
 * HAAC_ERANGE. */
static haac_err_t check_input_classify(const ctrl_cfg_t *cfg, const ctrl_in_t *in)
{
    haac_err_t worst = HAAC_OK;
    uint32_t i;

    for (i = 0; i < cfg->n; i++) {
        haac_err_t e[5];
        uint32_t k;
        e[0] = check_value(in->q[i], cfg->q_limit);
        e[1] = check_value(in->qd[i], cfg->q_limit);
        e[2] = check_value(in->qdot[i], cfg->qdot_limit);
        e[3] = check_value(in->qd_dot[i], cfg->qdot_limit);
        e[4] = check_value(in->qd_ddot[i], cfg->qddot_limit);
        for (k = 0; k < 5u; k++) {
            if (e[k] == HAAC_ENONFINITE) {
                return HAAC_ENONFINITE;
            }
            if (e[k] != HAAC_OK) {
                worst = e[k];
            }
        }
    }
    return worst;
}

haac_err_t ctrl_check_input(const ctrl_cfg_t *cfg, const ctrl_in_t *in)
{
    return ctrl_law_input_ok_rolled(cfg, in, cfg->n) ? HAAC_OK : check_input_classify(cfg, in);
}

haac_err_t ctrl_safe_output(ctrl_out_t *out, haac_err_t err)
{
    if (out != NULL) {
        memset(out, 0, sizeof *out);
        out->flags = CTRL_OUT_FAULT;
    }
    return err;
}

void ctrl_errors(const ctrl_cfg_t *cfg, const ctrl_in_t *in, ctrl_err_t *er)
{
    memset(er, 0, sizeof *er); /* the laws use ctrl_law_errors, which does not clear */
    ctrl_law_errors_rolled(cfg, in, er, cfg->n);
}

void ctrl_saturate(const ctrl_cfg_t *cfg, ctrl_out_t *out, int8_t *sat_dir)
{
    uint32_t i;

    for (i = 0; i < cfg->n; i++) {
        sat_dir[i] = 0;
        if ((cfg->features & CTRL_F_TORQUE_SAT) == 0u) {
            continue;
        }
        if (out->torque_nm[i] > cfg->torque_max[i]) {
            out->torque_nm[i] = cfg->torque_max[i];
            sat_dir[i] = 1;
        } else if (out->torque_nm[i] < num_neg(cfg->torque_max[i])) {
            out->torque_nm[i] = num_neg(cfg->torque_max[i]);
            sat_dir[i] = -1;
        }
        if (sat_dir[i] != 0) {
            out->flags |= CTRL_OUT_SAT(i);
        }
    }
}

uint32_t ctrl_adapt(const ctrl_cfg_t *cfg, const num_acc_t *p_hat, const num_t *phi, const num_t *w,
                    num_acc_t *p_next)
{
    return ctrl_law_adapt_rolled(cfg, p_hat, phi, w, p_next, cfg->n, cfg->m);
}
