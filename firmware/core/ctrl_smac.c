/*
 * ctrl_smac.c - case 2, sliding-mode approximation-based control (SM-AC), in
 * its stable sign (the paper prints +Ks sgn(s) + s, positive feedback on s):
 *   tau   = -Ks sgn(s) - s + D^ qr_ddot + C^ qr_dot + G^
 *         = -Ks sgn(s) - s + Phi(q, qdot, qr_dot, qr_ddot) P^,  P^ fixed (0.95 P)
 *   Ks_ii = sum_j (|phi_ij| + 0.1) (|p-bar_j| + 0.5)
 * with p-bar_j read as the bound of the parameter error |p_j - p^_j|.
 */
#include <stddef.h>
#include <string.h>
#include "ctrl.h"

haac_err_t smac_step(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out)
{
    ctrl_err_t er;
    hn_t phi[N_MAX * M_MAX];
    hn_t p_hat[M_MAX];
    int8_t sat_dir[N_MAX];
    haac_err_t err;
    uint32_t i;
    uint32_t j;

    if (cfg == NULL || st == NULL || in == NULL || out == NULL || cfg->kind != CTRL_SMAC) {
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
    cfg->model->regressor(cfg->model, in->q, in->qdot, er.qr_dot, er.qr_ddot, phi);
    for (i = 0; i < cfg->n; i++) {
        hw_t ua = hw_from(HN_ZERO);
        hw_t ks = hw_from(HN_ZERO);
        for (j = 0; j < cfg->m; j++) {
            hn_t ph = phi[i * cfg->m + j];
            ua = hw_mac(ua, ph, p_hat[j]);
            ks = hw_mac(ks, hn_add(hn_abs(ph), cfg->smac_phi_offset), cfg->smac_zeta[j]);
        }
        out->torque_nm[i] = hn_sub(hn_sub(hw_round(ua), hn_mul(hw_round(ks), hn_sgn(er.s[i]))), er.s[i]);
        out->s[i] = er.s[i];
    }
    ctrl_saturate(cfg, out, sat_dir);
    for (i = 0; i < cfg->n; i++) {
        if (!hn_finite(out->torque_nm[i])) {
            return ctrl_safe_output(out, HAAC_ENONFINITE);
        }
    }
    st->steps++;
    return HAAC_OK;
}
