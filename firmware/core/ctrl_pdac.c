/*
 * ctrl_pdac.c - case 1, PD approximation-based control (PD-AC):
 *   tau  = -Kp e - Kd edot + D^ qd_ddot + C^ qd_dot + G^
 *        = -Kp e - Kd edot + Phi(q, qdot, qd_dot, qd_ddot) P^
 *   P^'  = -gain Phi^T(q, qdot, qd_dot, qd_ddot) edot
 * (the paper prints the regressor's last two arguments swapped; the
 * compensation term fixes their roles: v = qd_dot, a = qd_ddot).
 */
#include <stddef.h>
#include <string.h>
#include "ctrl.h"

haac_err_t pdac_step(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out)
{
    ctrl_err_t er;
    hn_t phi[N_MAX * M_MAX];
    hn_t p_hat[M_MAX];
    hw_t p_next[M_MAX];
    int8_t sat_dir[N_MAX];
    uint32_t flags;
    haac_err_t err;
    uint32_t i;
    uint32_t j;

    if (cfg == NULL || st == NULL || in == NULL || out == NULL || cfg->kind != CTRL_PDAC) {
        return ctrl_safe_output(out, HAAC_EINVAL);
    }
    err = ctrl_check_input(cfg, in);
    if (err != HAAC_OK) {
        return ctrl_safe_output(out, err);
    }
    memset(out, 0, sizeof *out);
    ctrl_errors(cfg, in, &er);
    for (j = 0; j < M_MAX; j++) {
        p_hat[j] = hw_round(st->p_hat[j]);
        out->p_hat[j] = p_hat[j];
    }
    cfg->model->regressor(cfg->model, in->q, in->qdot, in->qd_dot, in->qd_ddot, phi);
    for (i = 0; i < cfg->n; i++) {
        hw_t ua = hw_from(HN_ZERO);
        for (j = 0; j < cfg->m; j++) {
            ua = hw_mac(ua, phi[i * cfg->m + j], p_hat[j]);
        }
        out->torque_nm[i] = hn_sub(hn_sub(hw_round(ua), hn_mul(cfg->kp[i], er.e[i])),
                                   hn_mul(cfg->kd[i], er.edot[i]));
        out->s[i] = er.s[i];
    }
    ctrl_saturate(cfg, out, sat_dir);
    flags = ctrl_adapt(cfg, st->p_hat, phi, er.edot, p_next);
    for (i = 0; i < cfg->n; i++) {
        if (!hn_finite(out->torque_nm[i])) {
            return ctrl_safe_output(out, HAAC_ENONFINITE);
        }
    }
    for (j = 0; j < cfg->m; j++) {
        if (!hn_finite(hw_round(p_next[j]))) {
            return ctrl_safe_output(out, HAAC_ENONFINITE);
        }
    }
    for (j = 0; j < M_MAX; j++) {
        st->p_hat[j] = p_next[j];
    }
    st->steps++;
    out->flags |= flags;
    return HAAC_OK;
}
