/*
 * ctrl_law_inst.h - a law's two instances from its template (internal to the
 * core, see ctrl_law.h): the template included with LAW(name) = name##_unrolled
 * and LAW_UNROLL = CTRL_UNROLL (n = 2, m = 3: the arm's dimensions, every loop
 * unrolled; only where the build's array bounds admit them) and with
 * LAW(name) = name##_rolled, LAW_UNROLL empty (any n and m). Define
 * CTRL_LAW_TEMPLATE, the template's file name (e.g. "ctrl_haac_law.h"),
 * before including it; the law's .c file then defines its public step, which
 * picks the instance (ctrl_law.h, "To add a law"). Included once per law's
 * .c file; no include guard, on purpose.
 */
#include "ctrl_law.h"

#if !defined(CTRL_LAW_TEMPLATE)
#error "define CTRL_LAW_TEMPLATE (the law's template, \"ctrl_<name>_law.h\") before including ctrl_law_inst.h"
#endif

#if CTRL_HAVE_UNROLLED
#define LAW(name) name##_unrolled
#define LAW_UNROLL CTRL_UNROLL
#include CTRL_LAW_TEMPLATE
#undef LAW
#undef LAW_UNROLL
#endif
#define LAW(name) name##_rolled
#define LAW_UNROLL
#include CTRL_LAW_TEMPLATE
#undef LAW
#undef LAW_UNROLL
#undef CTRL_LAW_TEMPLATE
