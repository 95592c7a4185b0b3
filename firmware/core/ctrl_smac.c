/*
 * ctrl_smac.c - case 2, sliding-mode approximation-based control (SM-AC), in
 * its stable sign (the paper prints +Ks sgn(s) + s, positive feedback on s):
 *   tau   = -Ks sgn(s) - s + D^ qr_ddot + C^ qr_dot + G^
 *         = -Ks sgn(s) - s + Phi(q, qdot, qr_dot, qr_ddot) P^,  P^ fixed (0.95 P)
 *   Ks_ii = sum_j (|phi_ij| + 0.1) (|p-bar_j| + 0.5)
 * with p-bar_j read as the bound of the parameter error |p_j - p^_j|.
 */
#include <stddef.h>
#include "ctrl_law.h"

/* The law twice (ctrl_law.h): unrolled for the arm's dimensions, rolled for
 * any other model; smac_step picks one by the configuration's n and m. */
#if CTRL_HAVE_UNROLLED
#define LAW(name) name##_unrolled
#define LAW_UNROLL CTRL_UNROLL
#include "ctrl_smac_law.h"
#undef LAW
#undef LAW_UNROLL
#endif
#define LAW(name) name##_rolled
#define LAW_UNROLL
#include "ctrl_smac_law.h"
#undef LAW
#undef LAW_UNROLL

#if CTRL_HAVE_UNROLLED
CTRL_INLINE haac_err_t smac_unrolled(const ctrl_cfg_t *cfg, ctrl_state_t *st,
                                     const ctrl_in_t *in, ctrl_out_t *out)
{
    return smac_law_unrolled(cfg, st, in, out, CTRL_FAST_N, CTRL_FAST_M);
}
#endif

CTRL_INLINE haac_err_t smac_rolled(const ctrl_cfg_t *cfg, ctrl_state_t *st,
                                   const ctrl_in_t *in, ctrl_out_t *out)
{
    return smac_law_rolled(cfg, st, in, out, ctrl_law_dim(cfg->n, N_MAX),
                           ctrl_law_dim(cfg->m, M_MAX));
}

haac_err_t smac_step(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out)
{
    if (cfg == NULL || st == NULL || in == NULL || out == NULL || cfg->kind != CTRL_SMAC) {
        return ctrl_safe_output(out, HAAC_EINVAL);
    }
#if CTRL_HAVE_UNROLLED
    if (CTRL_LIKELY(cfg->n == CTRL_FAST_N && cfg->m == CTRL_FAST_M)) {
        return smac_unrolled(cfg, st, in, out);
    }
#endif
    return smac_rolled(cfg, st, in, out);
}
