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

/* The law's two instances and smac_step (ctrl_law_inst.h). */
#define CTRL_INST_NAME smac
#define CTRL_INST_KIND CTRL_SMAC
#define CTRL_INST_LAW "ctrl_smac_law.h"
#include "ctrl_law_inst.h"
