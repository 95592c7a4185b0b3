/*
 * ctrl_haac_law.h - the HAAC step (eqs. 4-9, 29) for n joints and m
 * parameters, as a template: ctrl_haac.c includes it twice, with LAW(name)
 * and LAW_UNROLL set for the unrolled and the rolled instance (see
 * ctrl_law.h). No include guard, on purpose.
 */
#include "ctrl_law_tmpl.h"

/*
 * kappa2 of eq. (29) for every joint; fills the next estimator state.
 * The window maximum is max(win, current block): st->win_* holds the maximum
 * of the completed blocks, which only changes when a block is completed
 * (kappa2_commit), so a step costs two comparisons per joint and quantity
 * instead of a scan of HAAC_K2_BLOCKS blocks. Every value is >= 0 (absolute
 * values), so the result is the former scan's exactly.
 */
CTRL_INLINE uint32_t LAW(kappa2_update)(const ctrl_cfg_t *cfg, const ctrl_state_t *st,
                                        const ctrl_in_t *in, k2_next_t *nx, num_t *kappa2,
                                        uint32_t n)
{
    const int desired = cfg->kappa2_source == (uint32_t)KAPPA2_SRC_DESIRED;
    const int first = st->steps == 0u;
    const uint32_t b = st->blk_idx;
    uint32_t flags = 0;
    uint32_t i;

    LAW_UNROLL
    for (i = 0; i < n; i++) {
        num_t dqd = first ? NUM_ZERO : num_sub(in->qdot[i], st->qdot_prev[i]);
        num_t a_qdd;
        num_t a_qd;
        num_t k2;

        /* keep = tau / (tau + h) < 1: keep y cannot saturate */
        nx->qddot_f[i] = num_add(num_mul_fits(st->qddot_f[i], cfg->qddot_filter_keep),
                              num_mul(cfg->qddot_filter_gain, dqd));
        if (desired) {
            a_qdd = num_abs(in->qd_ddot[i]);
            a_qd = num_abs(in->qd_dot[i]);
        } else {
            a_qdd = num_abs(nx->qddot_f[i]);
            a_qd = num_abs(in->qdot[i]);
        }
        nx->blk_qdd[i] = num_max(st->blk_qdd[i][b], a_qdd);
        nx->blk_qd[i] = num_max(st->blk_qd[i][b], a_qd);
        k2 = num_add(num_mul(cfg->kappa2_scale, num_add(num_max(st->win_qdd[i], nx->blk_qdd[i]),
                                                     num_max(st->win_qd[i], nx->blk_qd[i]))),
                    cfg->kappa2_delta);
        if ((cfg->features & CTRL_F_KAPPA2_CAP) != 0u && k2 > cfg->kappa2_max) {
            k2 = cfg->kappa2_max;
            flags |= CTRL_OUT_K2CAP;
        }
        kappa2[i] = k2;
    }
    return flags;
}

/* The step for n joints and m parameters (see ctrl_law.h); the arguments
 * are checked by haac_step. */
CTRL_INLINE haac_err_t LAW(haac_law)(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in,
                                     ctrl_out_t *out, uint32_t n, uint32_t m)
{
    const uint32_t features = cfg->features;
    ctrl_err_t er;
    haac_err_t err;
    k2_next_t k2n;
    num_t phi[N_MAX * M_MAX];
    num_t p_hat[M_MAX];
    num_acc_t p_next[M_MAX];
    num_acc_t z_next[N_MAX];
    uint32_t flags;
    int finite = 1;
    uint32_t i;
    uint32_t j;

    err = LAW(ctrl_law_begin)(cfg, st, in, out, &er, p_hat, n);
    if (err != HAAC_OK) {
        return err;
    }
    cfg->model->regressor(cfg->model, in->q, in->qdot, er.qr_dot, er.qr_ddot, phi);
    flags = LAW(kappa2_update)(cfg, st, in, &k2n, out->kappa2, n);

    LAW_UNROLL
    for (i = 0; i < n; i++) {
        num_t s = er.s[i];
        num_t kappa2 = out->kappa2[i];
        num_t sigma;
        num_t ur;
        num_t ua;

        if ((features & CTRL_F_ST_SEMI_IMPLICIT) != 0u) {
            num_t r;
            st_semi_implicit(cfg, i, s, kappa2, &sigma, &r);
            z_next[i] = num_acc_sub_scaled(st->z[i], num_dot_from(num_mul(kappa2, sigma)), cfg->h);
            if ((features & CTRL_F_ANTIWINDUP) != 0u) {
                z_next[i] = num_acc_clamp(z_next[i], num_neg(cfg->z_max[i]), cfg->z_max[i]);
            }
            /* the semi-implicit scheme uses z_{k+1} by construction */
            ur = num_sub(num_acc_round(z_next[i]), num_mul(num_mul(cfg->kappa1, r), sigma)); /* (7) */
        } else {
            /* explicit Euler: sgn and root at s_k, the integral up to t_k */
            sigma = num_sgn(s);
            z_next[i] = num_acc_sub_scaled(st->z[i], num_dot_from(num_mul_sgn(kappa2, sigma)), cfg->h);
            if ((features & CTRL_F_ANTIWINDUP) != 0u) {
                z_next[i] = num_acc_clamp(z_next[i], num_neg(cfg->z_max[i]), cfg->z_max[i]);
            }
            ur = num_sub(num_acc_round(st->z[i]),
                        num_mul_sgn(num_mul(cfg->kappa1, num_sqrt(num_abs(s))), sigma)); /* (7) */
        }
        /* tau = u_a + u_r - K_f s; x - y is exactly x + (-y), since num_mul
         * never returns the one value whose negation saturates */
        ua = LAW(ctrl_law_row_dot)(&phi[i * m], p_hat, m);                       /* (6) */
        out->torque_nm[i] = num_sub(num_add(ua, ur), num_mul(cfg->kf[i], s));       /* (5), (8) */
        out->s[i] = s;
    }
    if ((features & (CTRL_F_TORQUE_SAT | CTRL_F_ANTIWINDUP)) != 0u) {
        int8_t sat_dir[N_MAX];
        ctrl_saturate(cfg, out, sat_dir);
        if ((features & CTRL_F_ANTIWINDUP) != 0u) {
            for (i = 0; i < n; i++) {
                /* conditional integration: do not wind further into saturation */
                num_t dz = num_acc_round(num_acc_add(z_next[i], num_acc_neg(st->z[i])));
                if ((sat_dir[i] > 0 && dz > NUM_ZERO) || (sat_dir[i] < 0 && dz < NUM_ZERO)) {
                    z_next[i] = st->z[i];
                    flags |= CTRL_OUT_AW;
                }
            }
        }
    }
    flags |= LAW(ctrl_law_adapt)(cfg, st->p_hat, phi, er.s, p_next, n, m);               /* (9) */
    /* the results after saturation and anti-windup, as they would be committed */
    for (i = 0; i < n; i++) {
        finite &= num_finite(out->torque_nm[i]) & num_finite(num_acc_round(z_next[i]));
    }
    for (j = 0; j < m; j++) {
        finite &= num_finite(num_acc_round(p_next[j]));
    }
    if (!finite) {
        return ctrl_safe_output(out, HAAC_ENONFINITE);
    }
    /* commit (p_next[j] = p_hat[j] for j >= m) */
    for (i = 0; i < n; i++) {
        st->z[i] = z_next[i];
    }
    for (j = 0; j < m; j++) {
        st->p_hat[j] = p_next[j];
    }
    kappa2_commit(cfg, st, in, &k2n, n);
    st->steps++;
    out->flags |= flags;
    return HAAC_OK;
}

