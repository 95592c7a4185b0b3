/*
 * ctrl_law_inst.h - one controller's public step from its law template
 * (internal to the core, see ctrl_law.h): the template instantiated twice,
 * unrolled for the arm's dimensions and rolled for any other model, and
 * CTRL_INST_NAME##_step, which checks its arguments and picks the instance by
 * the configuration's n and m. Define before including it:
 *   CTRL_INST_NAME  haac, pdac or smac (the template's functions are
 *                   CTRL_INST_NAME##_law_unrolled / _law_rolled)
 *   CTRL_INST_KIND  its ctrl_kind_t
 *   CTRL_INST_LAW   the template's file name, e.g. "ctrl_haac_law.h"
 * Included once per controller .c file; no include guard, on purpose.
 */
#include "ctrl_law.h"

#if !defined(CTRL_INST_NAME) || !defined(CTRL_INST_KIND) || !defined(CTRL_INST_LAW)
#error "define CTRL_INST_NAME, CTRL_INST_KIND and CTRL_INST_LAW before including ctrl_law_inst.h"
#endif

#define CTRL_INST_CAT_(a, b) a##b
#define CTRL_INST_CAT(a, b) CTRL_INST_CAT_(a, b)

#if CTRL_HAVE_UNROLLED
#define LAW(name) name##_unrolled
#define LAW_UNROLL CTRL_UNROLL
#include CTRL_INST_LAW
#undef LAW
#undef LAW_UNROLL
#endif
#define LAW(name) name##_rolled
#define LAW_UNROLL
#include CTRL_INST_LAW
#undef LAW
#undef LAW_UNROLL

haac_err_t CTRL_INST_CAT(CTRL_INST_NAME, _step)(const ctrl_cfg_t *cfg, ctrl_state_t *st,
                                                const ctrl_in_t *in, ctrl_out_t *out)
{
    if (cfg == NULL || st == NULL || in == NULL || out == NULL || cfg->kind != CTRL_INST_KIND) {
        return ctrl_safe_output(out, HAAC_EINVAL);
    }
#if CTRL_HAVE_UNROLLED
    if (CTRL_LIKELY(cfg->n == CTRL_FAST_N && cfg->m == CTRL_FAST_M)) {
        return CTRL_INST_CAT(CTRL_INST_NAME, _law_unrolled)(cfg, st, in, out, CTRL_FAST_N, CTRL_FAST_M);
    }
#endif
    return CTRL_INST_CAT(CTRL_INST_NAME, _law_rolled)(cfg, st, in, out, ctrl_law_dim(cfg->n, N_MAX),
                                                      ctrl_law_dim(cfg->m, M_MAX));
}

#undef CTRL_INST_CAT
#undef CTRL_INST_CAT_
