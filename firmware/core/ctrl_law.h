/*
 * ctrl_law.h - how the control laws are compiled (internal to the core).
 *
 * Each law's step is written once, as an inline body parameterised by n
 * joints and m parameters (its template, ctrl_<name>_law.h, with the shared
 * pieces in ctrl_law_tmpl.h), and instantiated twice by ctrl_law_inst.h,
 * which the law's .c file includes; it includes the body with two settings
 * of LAW() (the names) and LAW_UNROLL (the loop pragma):
 *   *_unrolled  n = 2, m = 3 (the 2-link arm, the product's model): every
 *               loop unrolled, small arrays kept in registers;
 *   *_rolled    the configuration's n and m (any other model): plain loops,
 *               compact code.
 * Both perform the same operations in the same order, so they give the same
 * results; only the loop overhead differs (HAAC's step on a Cortex-M4: 801
 * instructions against 1,903 rolled, docs/performance.md). The law's .c file
 * writes its public step, <name>_step, which picks the instance. The
 * out-of-line functions of ctrl.h (ctrl_errors, ctrl_adapt, ...) use the
 * rolled pieces.
 *
 * To add a law (say "ctc"):
 *   1. ctrl_ctc_law.h, the template: #include "ctrl_law_tmpl.h", then
 *      CTRL_INLINE haac_err_t LAW(ctc_law)(cfg, st, in, out, n, m): open with
 *      LAW(ctrl_law_begin) (input check, tracking errors, P-hat), compute
 *      into locals, commit the state only once every result is finite, as
 *      ctrl_pdac_law.h does; loops over joints and parameters take LAW_UNROLL.
 *   2. ctrl_ctc.c: the law's comment (its equations), then
 *      #define CTRL_LAW_TEMPLATE "ctrl_ctc_law.h", #include "ctrl_law_inst.h"
 *      and ctc_step, written as pdac_step is (ctrl_pdac.c).
 *   3. A [[law]] row of firmware/proto/haac_registry.toml: the next id, the
 *      parameters it reads, its presets (a preset it does not list is refused
 *      at configuration), and the rows of any new parameter in
 *      haac_params.toml; `make gen` makes the enum, the prototype, the
 *      dispatch, the backend names, the build's source list, the DBC's value
 *      tables and every name list (the CLI, haac-drive, the bench).
 *   Every build first runs mk/check_registry.sh: a row without its files, a
 *   template without its row, or a registry changed since `make gen` stops
 *   it, naming the file (docs/extending.md lists what catches what).
 * The pitfall of the template: -Wmaybe-uninitialized (an error here) sees
 * each instance separately and, in the unrolled one, every element of a local
 * array by itself. An array that a loop over n fills and a loop over another
 * bound reads (m, N_MAX, cfg->n), or that only one branch of the loop body
 * writes, is "maybe uninitialized" in one instance or with one compiler
 * (GCC at -O2 for the MCU, not the host's clang) and not in the other. Write
 * every element a later loop reads in the same loop bounds, or all of them
 * (as ctrl_law_adapt writes p_next up to M_MAX), and build both compilers
 * and the images (make unit CC=gcc, CC=clang; make images). A loop over n
 * that reads er.e/er.edot into an array the model's regressor takes was
 * flagged too (GCC 12, the f32 instance); the same values from in-> were not.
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

/* The arguments of a law's public step: all given, and cfg made for this law. */
CTRL_INLINE int ctrl_law_args_ok(const ctrl_cfg_t *cfg, const ctrl_state_t *st, const ctrl_in_t *in,
                                 const ctrl_out_t *out, ctrl_kind_t kind)
{
    return cfg != NULL && st != NULL && in != NULL && out != NULL && cfg->kind == kind;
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
