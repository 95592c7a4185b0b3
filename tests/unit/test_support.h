/*
 * test_support.h - shared helpers of the C unit tests (cmocka).
 * A deterministic xorshift generator makes every "random" test repeatable.
 */
#ifndef HAAC_TEST_SUPPORT_H
#define HAAC_TEST_SUPPORT_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>

typedef struct {
    uint64_t s;
} rng_t;

static inline uint64_t rng_next(rng_t *r)
{
    r->s ^= r->s << 13;
    r->s ^= r->s >> 7;
    r->s ^= r->s << 17;
    return r->s;
}

/* uniform in [lo, hi) */
static inline double rng_uniform(rng_t *r, double lo, double hi)
{
    return lo + (hi - lo) * (double)(rng_next(r) >> 11) * (1.0 / 9007199254740992.0);
}

/* |a - b| <= tol, with a readable failure message */
#define assert_near(a, b, tol)                                                                     \
    do {                                                                                           \
        double a_ = (double)(a), b_ = (double)(b), t_ = (double)(tol);                             \
        if (!(fabs(a_ - b_) <= t_)) {                                                              \
            fail_msg("%s = %.9g, expected %.9g (tol %.3g) at %s:%d", #a, a_, b_, t_, __FILE__,    \
                     __LINE__);                                                                    \
        }                                                                                          \
    } while (0)

#endif /* HAAC_TEST_SUPPORT_H */
