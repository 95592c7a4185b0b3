/*
 * ctrl_law.h - how the three control laws are compiled (internal to the core).
 *
 * Each law's step is written once, as an inline body parameterised by n
 * joints and m parameters (ctrl_haac_law.h, ctrl_pdac_law.h, ctrl_smac_law.h,
 * with the shared pieces in ctrl_law_tmpl.h), and instantiated twice, with
 * the public step that picks one, by ctrl_law_inst.h, which the law's .c file
 * includes; it includes the body with two settings of LAW() (the names) and
 * LAW_UNROLL (the loop pragma):
 *   *_unrolled  n = 2, m = 3 (the 2-link arm, the product's model): every
 *               loop unrolled, small arrays kept in registers;
 *   *_rolled    the configuration's n and m (any other model): plain loops,
 *               compact code.
 * Both perform the same operations in the same order, so they give the same
 * results; only the loop overhead differs. The out-of-line functions of
 * ctrl.h (ctrl_errors, ctrl_adapt, ...) use the rolled pieces.
 */
#ifndef HAAC_CTRL_LAW_H
#define HAAC_CTRL_LAW_H

#include "ctrl.h"

#if defined(__GNUC__)
#define CTRL_INLINE static inline __attribute__((always_inline))
/* The unrolled instance is the expected one (register allocation favours it). */
#define CTRL_LIKELY(c) __builtin_expect(!!(c), 1)
/* Unroll the loop that follows completely when its trip count is a constant
 * (GCC >= 8 and Clang; GCC alone keeps some of the short loops rolled). */
#define CTRL_UNROLL _Pragma("GCC unroll 8")
#else
#define CTRL_INLINE static inline
#define CTRL_LIKELY(c) (c)
#define CTRL_UNROLL
#endif

/* The dimensions of the unrolled instance (model_arm2); it exists only when
 * the build's array bounds admit them. */
#define CTRL_FAST_N 2u
#define CTRL_FAST_M 3u
#define CTRL_HAVE_UNROLLED (HAAC_MAX_JOINTS >= 2 && HAAC_MAX_PARAMS >= 3)

/* n or m of the rolled instance: every model has 1 <= n <= N_MAX and
 * 1 <= m <= M_MAX (ctrl_cfg_init), so the clamp changes nothing; it tells the
 * compiler so (loop bounds, array bounds, the loops run at least once). */
CTRL_INLINE uint32_t ctrl_law_dim(uint32_t x, uint32_t max)
{
    return x < 1u ? 1u : (x < max ? x : max);
}

/* The fields of out that a successful step does not write otherwise: joints
 * n..N_MAX-1 zero (written one by one: a loop here becomes a memset call),
 * flags 0. */
CTRL_INLINE void ctrl_law_out_tail(ctrl_out_t *out, uint32_t n)
{
    uint32_t i;

    out->flags = 0;
    for (i = n; i < N_MAX; i++) {
        out->torque_nm[i] = NUM_ZERO;
        out->s[i] = NUM_ZERO;
        out->kappa2[i] = NUM_ZERO;
    }
}

#endif /* HAAC_CTRL_LAW_H */
