/*
 * ctrl_pdac_law.h - the PD-AC step for n joints and m parameters, as a
 * template: ctrl_pdac.c includes it twice, with LAW(name) and LAW_UNROLL
 * set for the unrolled and the rolled instance (see ctrl_law.h). No include
 * guard, on purpose.
 */
#include "ctrl_law_tmpl.h"

/* The step for n joints and m parameters (see ctrl_law.h). */
CTRL_INLINE haac_err_t LAW(pdac_law)(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in,
                                     ctrl_out_t *out, uint32_t n, uint32_t m)
{
    ctrl_err_t er;
    haac_err_t err;
    num_t phi[N_MAX * M_MAX];
    num_t p_hat[M_MAX];
    num_acc_t p_next[M_MAX];
    uint32_t flags;
    int finite = 1;
    uint32_t i;
    uint32_t j;

    err = LAW(ctrl_law_begin)(cfg, st, in, out, &er, p_hat, n);
    if (err != HAAC_OK) {
        return err;
    }
    cfg->model->regressor(cfg->model, in->q, in->qdot, in->qd_dot, in->qd_ddot, phi);
    for (i = 0; i < n; i++) {
        out->torque_nm[i] = num_sub(num_sub(LAW(ctrl_law_row_dot)(&phi[i * m], p_hat, m),
                                          num_mul(cfg->kp[i], er.e[i])),
                                   num_mul(cfg->kd[i], er.edot[i]));
        out->s[i] = er.s[i];
        out->kappa2[i] = NUM_ZERO;
    }
    if ((cfg->features & CTRL_F_TORQUE_SAT) != 0u) {
        int8_t sat_dir[N_MAX];
        ctrl_saturate(cfg, out, sat_dir);
    }
    flags = LAW(ctrl_law_adapt)(cfg, st->p_hat, phi, er.edot, p_next, n, m);
    for (i = 0; i < n; i++) {
        finite &= num_finite(out->torque_nm[i]);
    }
    for (j = 0; j < m; j++) {
        finite &= num_finite(num_acc_round(p_next[j]));
    }
    if (!finite) {
        return ctrl_safe_output(out, HAAC_ENONFINITE);
    }
    for (j = 0; j < m; j++) {
        st->p_hat[j] = p_next[j]; /* p_next[j] = p_hat[j] for j >= m */
    }
    st->steps++;
    out->flags |= flags;
    return HAAC_OK;
}

