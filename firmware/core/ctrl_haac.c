/*
 * ctrl_haac.c - the hybrid adaptive approximation-based controller.
 *
 *   s    = edot + Lambda e                                          (4)
 *   tau  = u_a + u_r + u_f                                          (5)
 *   u_a  = D^ qd_ddot + C^ qd_dot + G^ - D^ Lambda edot - C^ Lambda e
 *        = Phi(q, qdot, qr_dot, qr_ddot) P^                         (6), (14)
 *   u_r  = -kappa1 |s|^1/2 sgn(s) - integral kappa2 sgn(s) dt       (7)
 *   u_f  = -K_f s                                                   (8)
 *   P^'  = -gain Phi^T s        (gain = Gamma^-1 read literally)    (9)
 *   kappa2_i = 3 (max|qddot_i| + max|qdot_i|) + delta               (29)
 *
 * Discretisation at period h (docs/maths.md):
 *   explicit (paper preset): z_{k+1} = z_k - h kappa2 sgn(s_k), u_r uses z_k;
 *   semi-implicit (CTRL_F_ST_SEMI_IMPLICIT): sgn and sqrt evaluated at the
 *   predicted s_{k+1} of the nominal loop s' = (1/J) u_r, the set-valued sign
 *   resolved in closed form, which removes the O(h kappa2) discretisation
 *   chattering; u_r then uses z_{k+1}.
 * The adaptive law is integrated with forward Euler into a wide accumulator.
 */
#include <stddef.h>
#include <string.h>
#include "ctrl.h"

typedef struct {
    hn_t qdd_f[N_MAX];  /* next filtered qddot          */
    hn_t blk_qdd[N_MAX]; /* next max of the current block */
    hn_t blk_qd[N_MAX];
} k2_next_t;

static hn_t window_max(const hn_t *blk, uint32_t cur, hn_t cur_value)
{
    hn_t m = cur_value;
    uint32_t b;

    for (b = 0; b < HAAC_K2_BLOCKS; b++) {
        if (b != cur && blk[b] > m) {
            m = blk[b];
        }
    }
    return m;
}

/* kappa2 of eq. (29) for every joint; fills the next estimator state. */
static uint32_t kappa2_update(const ctrl_cfg_t *cfg, const ctrl_state_t *st, const ctrl_in_t *in,
                              k2_next_t *nx, hn_t *kappa2)
{
    uint32_t flags = 0;
    uint32_t i;

    for (i = 0; i < cfg->n; i++) {
        hn_t dqd = st->steps == 0u ? HN_ZERO : hn_sub(in->qdot[i], st->qdot_prev[i]);
        hn_t a_qdd;
        hn_t a_qd;
        hn_t k2;

        nx->qdd_f[i] = hn_add(hn_mul(cfg->qdd_keep, st->qddot_f[i]), hn_mul(cfg->qdd_gain, dqd));
        if (cfg->kappa2_source == (uint32_t)KAPPA2_SRC_DESIRED) {
            a_qdd = hn_abs(in->qd_ddot[i]);
            a_qd = hn_abs(in->qd_dot[i]);
        } else {
            a_qdd = hn_abs(nx->qdd_f[i]);
            a_qd = hn_abs(in->qdot[i]);
        }
        nx->blk_qdd[i] = hn_max(st->blk_qdd[i][st->blk_idx], a_qdd);
        nx->blk_qd[i] = hn_max(st->blk_qd[i][st->blk_idx], a_qd);
        k2 = hn_add(hn_mul(cfg->kappa2_scale,
                           hn_add(window_max(st->blk_qdd[i], st->blk_idx, nx->blk_qdd[i]),
                                  window_max(st->blk_qd[i], st->blk_idx, nx->blk_qd[i]))),
                    cfg->kappa2_delta);
        if ((cfg->features & CTRL_F_KAPPA2_CAP) != 0u && k2 > cfg->kappa2_max) {
            k2 = cfg->kappa2_max;
            flags |= CTRL_OUT_K2CAP;
        }
        kappa2[i] = k2;
    }
    return flags;
}

static void kappa2_commit(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in,
                          const k2_next_t *nx)
{
    uint32_t i;

    for (i = 0; i < cfg->n; i++) {
        st->qddot_f[i] = nx->qdd_f[i];
        st->qdot_prev[i] = in->qdot[i];
        st->blk_qdd[i][st->blk_idx] = nx->blk_qdd[i];
        st->blk_qd[i][st->blk_idx] = nx->blk_qd[i];
    }
    if (cfg->k2_block_steps != 0u && ++st->blk_steps >= cfg->k2_block_steps) {
        st->blk_steps = 0;
        st->blk_idx = (st->blk_idx + 1u) % HAAC_K2_BLOCKS;
        for (i = 0; i < N_MAX; i++) {
            st->blk_qdd[i][st->blk_idx] = HN_ZERO;
            st->blk_qd[i][st->blk_idx] = HN_ZERO;
        }
    }
}

/*
 * Semi-implicit super-twisting for joint i (docs/maths.md, section 4).
 * With b = 1/J the nominal loop is s_{k+1} = s_k + h b du_r, where du_r is
 * the part of u_r that changes in this step: -kappa1 |s_{k+1}|^1/2 sigma and
 * the integral's increment -h kappa2 sigma, sigma in Sgn(s_{k+1}):
 *   |s_k| <= h^2 b kappa2:  s_{k+1} = 0, sigma = s_k / (h^2 b kappa2), r = 0
 *   otherwise:              sigma = sgn(s_k), r = sqrt|s_{k+1}| solves
 *                           r^2 + h b kappa1 r - (|s_k| - h^2 b kappa2) = 0.
 * (The fully implicit scheme predicts from s_k + h b z_k; here z_k balances the
 * drift it compensates, and that term left an O(h b z) offset in s.)
 */
static void st_semi_implicit(const ctrl_cfg_t *cfg, uint32_t i, hn_t s, hn_t kappa2, hn_t *sigma,
                             hn_t *r)
{
    hn_t a = s;
    hn_t layer = hw_round(hw_scale(hw_from(kappa2), cfg->st_h2b[i]));
    hn_t abs_a = hn_abs(a);

    if (abs_a <= layer) {
        *sigma = layer > HN_ZERO ? hn_div(a, layer) : HN_ZERO;
        *r = HN_ZERO;
    } else {
        hn_t hbk1 = hw_round(hw_scale(hw_from(cfg->kappa1), cfg->st_hb[i]));
        hn_t disc = hn_add(hn_mul(hbk1, hbk1), hn_mul(HN_C(4.0), hn_sub(abs_a, layer)));
        *sigma = hn_sgn(a);
        *r = hn_mul(HN_C(0.5), hn_sub(hn_sqrt(disc), hbk1));
    }
}

haac_err_t haac_step(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out)
{
    ctrl_err_t er;
    k2_next_t k2n;
    hn_t phi[N_MAX * M_MAX];
    hn_t p_hat[M_MAX];
    hw_t p_next[M_MAX];
    hw_t z_next[N_MAX];
    int8_t sat_dir[N_MAX];
    uint32_t flags;
    haac_err_t err;
    uint32_t i;
    uint32_t j;

    if (cfg == NULL || st == NULL || in == NULL || out == NULL || cfg->kind != CTRL_HAAC) {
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
    flags = kappa2_update(cfg, st, in, &k2n, out->kappa2);

    for (i = 0; i < cfg->n; i++) {
        hw_t ua = hw_from(HN_ZERO);
        hn_t s = er.s[i];
        hn_t sigma;
        hn_t r;
        hn_t ur;

        for (j = 0; j < cfg->m; j++) {
            ua = hw_mac(ua, phi[i * cfg->m + j], p_hat[j]); /* (6) as Phi P^ */
        }
        if ((cfg->features & CTRL_F_ST_SEMI_IMPLICIT) != 0u) {
            st_semi_implicit(cfg, i, s, out->kappa2[i], &sigma, &r);
        } else {
            sigma = hn_sgn(s);
            r = hn_sqrt(hn_abs(s));
        }
        z_next[i] = hw_add(st->z[i], hw_neg(hw_scale(hw_from(hn_mul(out->kappa2[i], sigma)), cfg->h)));
        if ((cfg->features & CTRL_F_ANTIWINDUP) != 0u) {
            z_next[i] = hw_clamp(z_next[i], hn_neg(cfg->z_max[i]), cfg->z_max[i]);
        }
        /* explicit Euler uses the integral up to t_k; the semi-implicit
         * scheme uses z_{k+1} by construction */
        ur = hn_sub(hw_round((cfg->features & CTRL_F_ST_SEMI_IMPLICIT) != 0u ? z_next[i] : st->z[i]),
                    hn_mul(hn_mul(cfg->kappa1, r), sigma));                         /* (7) */
        out->torque_nm[i] = hn_add(hn_add(hw_round(ua), ur), hn_neg(hn_mul(cfg->kf[i], s))); /* (5), (8) */
        out->s[i] = s;
    }
    ctrl_saturate(cfg, out, sat_dir);
    if ((cfg->features & CTRL_F_ANTIWINDUP) != 0u) {
        for (i = 0; i < cfg->n; i++) {
            /* conditional integration: do not wind further into saturation */
            hn_t dz = hw_round(hw_add(z_next[i], hw_neg(st->z[i])));
            if ((sat_dir[i] > 0 && dz > HN_ZERO) || (sat_dir[i] < 0 && dz < HN_ZERO)) {
                z_next[i] = st->z[i];
                flags |= CTRL_OUT_AW;
            }
        }
    }
    flags |= ctrl_adapt(cfg, st->p_hat, phi, er.s, p_next);                         /* (9) */

    for (i = 0; i < cfg->n; i++) {
        if (!hn_finite(out->torque_nm[i]) || !hn_finite(hw_round(z_next[i]))) {
            return ctrl_safe_output(out, HAAC_ENONFINITE);
        }
    }
    for (j = 0; j < cfg->m; j++) {
        if (!hn_finite(hw_round(p_next[j]))) {
            return ctrl_safe_output(out, HAAC_ENONFINITE);
        }
    }
    /* commit */
    for (i = 0; i < cfg->n; i++) {
        st->z[i] = z_next[i];
    }
    for (j = 0; j < M_MAX; j++) {
        st->p_hat[j] = p_next[j];
    }
    kappa2_commit(cfg, st, in, &k2n);
    st->steps++;
    out->flags |= flags;
    return HAAC_OK;
}
