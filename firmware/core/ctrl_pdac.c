/*
 * ctrl_pdac.c - case 1, PD approximation-based control (PD-AC):
 *   tau  = -Kp e - Kd edot + D^ qd_ddot + C^ qd_dot + G^
 *        = -Kp e - Kd edot + Phi(q, qdot, qd_dot, qd_ddot) P^
 *   P^'  = -gain Phi^T(q, qdot, qd_dot, qd_ddot) edot
 * (the paper prints the regressor's last two arguments swapped; the
 * compensation term fixes their roles: v = qd_dot, a = qd_ddot).
 */
#include <stddef.h>
#include "ctrl_law.h"

/* The law twice (ctrl_law.h): unrolled for the arm's dimensions, rolled for
 * any other model; pdac_step picks one by the configuration's n and m. */
#if CTRL_HAVE_UNROLLED
#define LAW(name) name##_unrolled
#define LAW_UNROLL CTRL_UNROLL
#include "ctrl_pdac_law.h"
#undef LAW
#undef LAW_UNROLL
#endif
#define LAW(name) name##_rolled
#define LAW_UNROLL
#include "ctrl_pdac_law.h"
#undef LAW
#undef LAW_UNROLL

#if CTRL_HAVE_UNROLLED
CTRL_INLINE haac_err_t pdac_unrolled(const ctrl_cfg_t *cfg, ctrl_state_t *st,
                                     const ctrl_in_t *in, ctrl_out_t *out)
{
    return pdac_law_unrolled(cfg, st, in, out, CTRL_FAST_N, CTRL_FAST_M);
}
#endif

CTRL_INLINE haac_err_t pdac_rolled(const ctrl_cfg_t *cfg, ctrl_state_t *st,
                                   const ctrl_in_t *in, ctrl_out_t *out)
{
    return pdac_law_rolled(cfg, st, in, out, ctrl_law_dim(cfg->n, N_MAX),
                           ctrl_law_dim(cfg->m, M_MAX));
}

haac_err_t pdac_step(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out)
{
    if (cfg == NULL || st == NULL || in == NULL || out == NULL || cfg->kind != CTRL_PDAC) {
        return ctrl_safe_output(out, HAAC_EINVAL);
    }
#if CTRL_HAVE_UNROLLED
    if (CTRL_LIKELY(cfg->n == CTRL_FAST_N && cfg->m == CTRL_FAST_M)) {
        return pdac_unrolled(cfg, st, in, out);
    }
#endif
    return pdac_rolled(cfg, st, in, out);
}
