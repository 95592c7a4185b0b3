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

/* The law's two instances (ctrl_law_inst.h), and its step: the arguments
 * checked, then the unrolled instance for the arm's dimensions, else the
 * rolled one. */
#define CTRL_LAW_TEMPLATE "ctrl_pdac_law.h"
#include "ctrl_law_inst.h"

haac_err_t pdac_step(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out)
{
    if (!ctrl_law_args_ok(cfg, st, in, out, CTRL_PDAC)) {
        return ctrl_safe_output(out, HAAC_EINVAL);
    }
#if CTRL_HAVE_UNROLLED
    if (CTRL_LIKELY(cfg->n == CTRL_FAST_N && cfg->m == CTRL_FAST_M)) {
        return pdac_law_unrolled(cfg, st, in, out, CTRL_FAST_N, CTRL_FAST_M);
    }
#endif
    return pdac_law_rolled(cfg, st, in, out, ctrl_law_dim(cfg->n, N_MAX), ctrl_law_dim(cfg->m, M_MAX));
}
