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
#include "ctrl_law.h"

typedef struct {
    num_t qddot_f[N_MAX];  /* next filtered qddot          */
    num_t blk_qdd[N_MAX]; /* next max of the current block */
    num_t blk_qd[N_MAX];
} k2_next_t;

/* The largest of the blocks (all values are >= 0). */
static num_t max_blocks(const num_t *blk)
{
    num_t m = blk[0];
    uint32_t b;

    CTRL_UNROLL
    for (b = 1; b < HAAC_K2_BLOCKS; b++) {
        m = num_max(m, blk[b]);
    }
    return m;
}

/* Block completion (once per kappa2_block_steps): the oldest block leaves the
 * window and becomes the (empty) current one; the maximum of the completed
 * blocks is then the maximum of all, since the cleared one is 0 and every
 * value is >= 0. */
static void kappa2_next_block(ctrl_state_t *st)
{
    uint32_t i;

    st->blk_steps = 0;
    st->blk_idx = (st->blk_idx + 1u) % HAAC_K2_BLOCKS;
    CTRL_UNROLL
    for (i = 0; i < N_MAX; i++) {
        st->blk_qdd[i][st->blk_idx] = NUM_ZERO;
        st->blk_qd[i][st->blk_idx] = NUM_ZERO;
        st->win_qdd[i] = max_blocks(st->blk_qdd[i]);
        st->win_qd[i] = max_blocks(st->blk_qd[i]);
    }
}

CTRL_INLINE void kappa2_commit(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in,
                               const k2_next_t *nx, uint32_t n)
{
    uint32_t i;

    for (i = 0; i < n; i++) {
        st->qddot_f[i] = nx->qddot_f[i];
        st->qdot_prev[i] = in->qdot[i];
        st->blk_qdd[i][st->blk_idx] = nx->blk_qdd[i];
        st->blk_qd[i][st->blk_idx] = nx->blk_qd[i];
    }
    if (cfg->kappa2_block_steps != 0u && ++st->blk_steps >= cfg->kappa2_block_steps) {
        kappa2_next_block(st);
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
 * h b kappa1 and its square are constants of the configuration
 * (cfg->st_h_kappa1_over_inertia, st_h_kappa1_over_inertia_sq).
 */
static void st_semi_implicit(const ctrl_cfg_t *cfg, uint32_t i, num_t s, num_t kappa2, num_t *sigma,
                             num_t *r)
{
    num_t layer = num_acc_round(num_acc_scale(num_acc_from(kappa2), cfg->st_h2_over_inertia[i]));
    num_t abs_s = num_abs(s);

    if (abs_s <= layer) {
        *sigma = layer > NUM_ZERO ? num_div(s, layer) : NUM_ZERO;
        *r = NUM_ZERO;
    } else {
        num_t disc = num_add(cfg->st_h_kappa1_over_inertia_sq[i], num_mul(NUM_C(4.0), num_sub(abs_s, layer)));
        *sigma = num_sgn(s);
        *r = num_mul(NUM_C(0.5), num_sub(num_sqrt(disc), cfg->st_h_kappa1_over_inertia[i]));
    }
}

/* The law's two instances (ctrl_law_inst.h), and its step: the arguments
 * checked, then the unrolled instance for the arm's dimensions, else the
 * rolled one. */
#define CTRL_LAW_TEMPLATE "ctrl_haac_law.h"
#include "ctrl_law_inst.h"

haac_err_t haac_step(const ctrl_cfg_t *cfg, ctrl_state_t *st, const ctrl_in_t *in, ctrl_out_t *out)
{
    if (!ctrl_law_args_ok(cfg, st, in, out, CTRL_HAAC)) {
        return ctrl_safe_output(out, HAAC_EINVAL);
    }
#if CTRL_HAVE_UNROLLED
    if (CTRL_LIKELY(cfg->n == CTRL_FAST_N && cfg->m == CTRL_FAST_M)) {
        return haac_law_unrolled(cfg, st, in, out, CTRL_FAST_N, CTRL_FAST_M);
    }
#endif
    return haac_law_rolled(cfg, st, in, out, ctrl_law_dim(cfg->n, N_MAX), ctrl_law_dim(cfg->m, M_MAX));
}
