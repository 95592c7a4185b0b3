/*
 * ctrl_law_tmpl.h - the pieces shared by the three laws, instantiated by
 * including this file with LAW(name) (the function names) and LAW_UNROLL
 * (empty, or CTRL_UNROLL) defined; see ctrl_law.h. No include guard, on
 * purpose.
 */
#include "ctrl_law.h"

#if !defined(LAW) || !defined(LAW_UNROLL)
#error "define LAW(name) and LAW_UNROLL before including ctrl_law_tmpl.h"
#endif

/* Every value within its limit: one integer comparison per value (num_in_range
 * is exact, see num_f32.h / num_q16.h). The desired trajectory is checked like
 * the measurement, since the public step takes it from the caller. On a
 * failure ctrl_check_input classifies (HAAC_ENONFINITE before HAAC_ERANGE). */
CTRL_INLINE int LAW(ctrl_law_input_ok)(const ctrl_cfg_t *cfg, const ctrl_in_t *in, uint32_t n)
{
    const num_range_key_t kq = cfg->q_key;
    const num_range_key_t kv = cfg->qdot_key;
    const num_range_key_t ka = cfg->qddot_key;
    uint32_t i;

    LAW_UNROLL
    for (i = 0; i < n; i++) {
        if (!(num_in_range(in->q[i], kq) && num_in_range(in->qdot[i], kv) &&
              num_in_range(in->qd[i], kq) && num_in_range(in->qd_dot[i], kv) &&
              num_in_range(in->qd_ddot[i], ka))) {
            return 0;
        }
    }
    return 1;
}

/* Tracking errors (2)-(4) and the reference signals of (9), joints 0..n-1
 * only: every consumer reads no further, so er needs no clearing. */
CTRL_INLINE void LAW(ctrl_law_errors)(const ctrl_cfg_t *cfg, const ctrl_in_t *in, ctrl_err_t *er,
                                      uint32_t n)
{
    uint32_t i;

    LAW_UNROLL
    for (i = 0; i < n; i++) {
        num_t le;
        er->e[i] = num_sub(in->q[i], in->qd[i]);                        /* (2) */
        er->edot[i] = num_sub(in->qdot[i], in->qd_dot[i]);              /* (3) */
        le = num_mul(cfg->lambda[i], er->e[i]);
        er->s[i] = num_add(er->edot[i], le);                            /* (4) */
        er->qr_dot[i] = num_sub(in->qd_dot[i], le);                     /* (9) */
        er->qr_ddot[i] = num_sub(in->qd_ddot[i], num_mul(cfg->lambda[i], er->edot[i]));
    }
}

/* The opening of every law's step: the input checked (on a failure the safe
 * output and its error code), the fields a step does not write otherwise
 * cleared, the tracking errors, and P-hat rounded to num_t into p_hat and
 * out->p_hat. Returns HAAC_OK when the step may go on. */
CTRL_INLINE haac_err_t LAW(ctrl_law_begin)(const ctrl_cfg_t *cfg, const ctrl_state_t *st,
                                           const ctrl_in_t *in, ctrl_out_t *out, ctrl_err_t *er,
                                           num_t *p_hat, uint32_t n)
{
    uint32_t j;

    if (!LAW(ctrl_law_input_ok)(cfg, in, n)) {
        return ctrl_safe_output(out, ctrl_check_input(cfg, in));
    }
    ctrl_law_out_tail(out, n);
    LAW(ctrl_law_errors)(cfg, in, er, n);
    for (j = 0; j < M_MAX; j++) {
        p_hat[j] = num_acc_round(st->p_hat[j]);
        out->p_hat[j] = p_hat[j];
    }
    return HAAC_OK;
}

/*
 * p_next = p_hat - h gain .* Phi^T w (eq. 9), projected if enabled; p_next[j]
 * = p_hat[j] for j >= m. The increment is a plain sum (num_dot_t); the estimate
 * accumulates in the wide num_acc_t, since the increment is far below the
 * resolution of num_t (docs/numerics.md). Returns CTRL_OUT_PROJ if the
 * projection was active.
 */
CTRL_INLINE uint32_t LAW(ctrl_law_adapt)(const ctrl_cfg_t *cfg, const num_acc_t *p_hat, const num_t *phi,
                                         const num_t *w, num_acc_t *p_next, uint32_t n, uint32_t m)
{
    const int project = (cfg->features & CTRL_F_PROJECTION) != 0u;
    uint32_t flags = 0;
    uint32_t i;
    uint32_t j;

    LAW_UNROLL
    for (j = 0; j < m; j++) {
        num_dot_t acc = num_dot_mul(phi[j], w[0]); /* (Phi^T w)_j; n >= 1 */
        LAW_UNROLL
        for (i = 1; i < n; i++) {
            acc = num_dot_mac(acc, phi[i * m + j], w[i]);
        }
        p_next[j] = num_acc_sub_scaled(p_hat[j], acc, cfg->adapt_h[j]);
        if (project) {
            num_acc_t c = num_acc_clamp(p_next[j], cfg->p_min[j], cfg->p_max[j]);
            if (num_acc_round(c) != num_acc_round(p_next[j])) {
                flags |= CTRL_OUT_PROJ;
            }
            p_next[j] = c;
        }
    }
    for (; j < M_MAX; j++) {
        p_next[j] = p_hat[j];
    }
    return flags;
}

/* Row i of Phi times P^ (u_a of eq. 6, the model term of PD-AC and SM-AC). */
CTRL_INLINE num_t LAW(ctrl_law_row_dot)(const num_t *phi_i, const num_t *p_hat, uint32_t m)
{
    num_dot_t acc = num_dot_mul(phi_i[0], p_hat[0]); /* m >= 1 */
    uint32_t j;

    LAW_UNROLL
    for (j = 1; j < m; j++) {
        acc = num_dot_mac(acc, phi_i[j], p_hat[j]);
    }
    return num_dot_round(acc);
}

