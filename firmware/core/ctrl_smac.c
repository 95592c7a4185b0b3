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

/* The law's two instances (ctrl_law_inst.h), and its step: the arguments
 * checked, then the unrolled instance for the arm's dimensions, else the
 * rolled one. */
#define CTRL_LAW_TEMPLATE "ctrl_smac_law.h"
#include "ctrl_law_inst.h"

haac_err_t smac_step(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out)
{
    if (!ctrl_law_args_ok(cfg, st, in, out, CTRL_SMAC)) {
        return ctrl_safe_output(out, HAAC_EINVAL);
    }
#if CTRL_HAVE_UNROLLED
    if (CTRL_LIKELY(cfg->n == CTRL_FAST_N && cfg->m == CTRL_FAST_M)) {
        return smac_law_unrolled(cfg, st, in, out, CTRL_FAST_N, CTRL_FAST_M);
    }
#endif
    return smac_law_rolled(cfg, st, in, out, ctrl_law_dim(cfg->n, N_MAX), ctrl_law_dim(cfg->m, M_MAX));
}
