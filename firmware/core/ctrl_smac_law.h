/*
 * ctrl_smac_law.h - the SM-AC step for n joints and m parameters, as a
 * template: ctrl_smac.c includes it twice, with LAW(name) and LAW_UNROLL
 * set for the unrolled and the rolled instance (see ctrl_law.h). No include
 * guard, on purpose.
 */
#include "ctrl_law_tmpl.h"

/* The step for n joints and m parameters (see ctrl_law.h). */
CTRL_INLINE haac_err_t LAW(smac_law)(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in,
                                     ctrl_out_t *out, uint32_t n, uint32_t m)
{
    ctrl_err_t er;
    haac_err_t err;
    num_t phi[N_MAX * M_MAX];
    num_t p_hat[M_MAX];
    int finite = 1;
    uint32_t i;
    uint32_t j;

    err = LAW(ctrl_law_begin)(cfg, st, in, out, &er, p_hat, n);
    if (err != HAAC_OK) {
        return err;
    }
    cfg->model->regressor(cfg->model, in->q, in->qdot, er.qr_dot, er.qr_ddot, phi);
    LAW_UNROLL
    for (i = 0; i < n; i++) {
        const num_t *phi_i = &phi[i * m];
        num_dot_t ks = num_dot_mul(num_add(num_abs(phi_i[0]), cfg->smac_phi_offset), cfg->smac_zeta[0]);
        for (j = 1; j < m; j++) {
            ks = num_dot_mac(ks, num_add(num_abs(phi_i[j]), cfg->smac_phi_offset), cfg->smac_zeta[j]);
        }
        out->torque_nm[i] = num_sub(num_sub(LAW(ctrl_law_row_dot)(phi_i, p_hat, m),
                                          num_mul_sgn(num_dot_round(ks), num_sgn(er.s[i]))),
                                   er.s[i]);
        out->s[i] = er.s[i];
        out->kappa2[i] = NUM_ZERO;
    }
    if ((cfg->features & CTRL_F_TORQUE_SAT) != 0u) {
        int8_t sat_dir[N_MAX];
        ctrl_saturate(cfg, out, sat_dir);
    }
    for (i = 0; i < n; i++) {
        finite &= num_finite(out->torque_nm[i]);
    }
    if (!finite) {
        return ctrl_safe_output(out, HAAC_ENONFINITE);
    }
    st->steps++;
    return HAAC_OK;
}

