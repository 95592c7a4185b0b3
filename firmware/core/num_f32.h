/*
 * num_f32.h - single-precision float backend (included by num.h only).
 *
 * IEEE-754 binary32; the build uses -ffp-contract=off and -fno-math-errno
 * so that host and Cortex-M4F produce the same results (no fused
 * multiply-add on one and not the other; sqrtf is the hardware VSQRT).
 * sin/cos are the project's polynomials, not libm's, for the same reason.
 */
#ifndef HAAC_NUM_F32_H
#define HAAC_NUM_F32_H

#include <math.h>
#include <stdint.h>
#include <string.h>

typedef float num_t;
/* Wide accumulator: an unevaluated sum hi + lo with |lo| <= ulp(hi)/2.
 * Adding an increment far below ulp(hi) (adaptive-law steps of 1e-7 on a
 * parameter of 11) keeps the part that a plain float would drop. */
typedef struct {
    float hi;
    float lo;
} num_acc_t;
typedef float num_gain_t;

#define NUM_BACKEND_NAME "f32"
#define NUM_C(x) ((float)(x))
#define NUM_ZERO 0.0f
#define NUM_ONE 1.0f
#define NUM_MAX 3.0e38f
#define NUM_EPS 1.1920929e-07f /* relative resolution */

static inline num_t num_add(num_t a, num_t b) { return a + b; }
static inline num_t num_sub(num_t a, num_t b) { return a - b; }
static inline num_t num_mul(num_t a, num_t b) { return a * b; }
static inline num_t num_neg(num_t a) { return -a; }
static inline num_t num_abs(num_t a) { return a < 0.0f ? -a : a; }
static inline num_t num_sgn(num_t a) { return a > 0.0f ? 1.0f : (a < 0.0f ? -1.0f : 0.0f); }
static inline num_t num_sqrt(num_t a) { return a > 0.0f ? sqrtf(a) : 0.0f; }
/* num_mul(a, b) where the caller has proven the product cannot saturate (the
 * fixed backend skips its overflow test there); here simply a * b. */
static inline num_t num_mul_fits(num_t a, num_t b) { return a * b; }
/* x * sg for sg one of num_sgn's values (-1, 0, 1): num_mul(x, sg). */
static inline num_t num_mul_sgn(num_t x, num_t sg) { return x * sg; }

/* a / b; a zero divisor gives +-NUM_MAX (or 0 for 0/0), never inf/NaN. */
static inline num_t num_div(num_t a, num_t b)
{
    if (b == 0.0f) {
        return a > 0.0f ? NUM_MAX : (a < 0.0f ? -NUM_MAX : 0.0f);
    }
    return a / b;
}

/* Range check in integer arithmetic, for the per-step input validation:
 * key = num_range_key(limit) once at configuration time (0 <= limit, finite),
 * then num_in_range(x, key) == num_valid(x, limit) for every x. Why it is
 * exact: shifting the IEEE-754 bit pattern left by one drops the sign, and
 * the remaining bits of non-negative floats are ordered like their values;
 * +-inf and every NaN have an all-ones exponent, above any finite limit. */
typedef uint32_t num_range_key_t;
static inline uint32_t num_bits2(num_t x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    return u << 1;
}
static inline num_range_key_t num_range_key(num_t limit) { return num_bits2(limit); }
static inline int num_in_range(num_t x, num_range_key_t key) { return num_bits2(x) <= key; }

/* Finite (not NaN, not infinite) and |x| <= NUM_MAX: (x == x) && (x <= NUM_MAX)
 * && (x >= -NUM_MAX), as one integer comparison (see num_in_range). */
static inline int num_finite(num_t x) { return num_bits2(x) <= num_bits2(NUM_MAX); }
/* Finite and |x| <= limit (NaN and infinities fail). */
static inline int num_valid(num_t x, num_t limit) { return (x == x) && (x <= limit) && (x >= -limit); }

static inline num_t num_from_float(float x) { return x; }
static inline float num_to_float(num_t x) { return x; }
static inline num_t num_from_q16(int32_t x) { return (float)x * (1.0f / 65536.0f); }
int32_t num_to_q16(num_t x);

void num_sincos_turns(uint32_t phase, num_t *s, num_t *c);
void num_sincos(num_t rad, num_t *s, num_t *c);

static inline num_acc_t num_acc_from(num_t x)
{
    num_acc_t r;
    r.hi = x;
    r.lo = 0.0f;
    return r;
}
static inline num_t num_acc_round(num_acc_t a) { return a.hi + a.lo; }
static inline num_acc_t num_acc_neg(num_acc_t a)
{
    a.hi = -a.hi;
    a.lo = -a.lo;
    return a;
}

/* Compensated addition: TwoSum of the high parts, low parts carried. */
static inline num_acc_t num_acc_add(num_acc_t a, num_acc_t b)
{
    num_acc_t r;
    float s = a.hi + b.hi;
    float bv = s - a.hi;
    float err = (a.hi - (s - bv)) + (b.hi - bv);
    float lo = a.lo + b.lo + err;
    r.hi = s + lo;
    r.lo = lo - (r.hi - s);
    return r;
}
static inline num_acc_t num_acc_mac(num_acc_t acc, num_t a, num_t b) { return num_acc_add(acc, num_acc_from(a * b)); }
/* num_acc_add; the fixed backend's shortcut for small addends needs none here. */
static inline num_acc_t num_acc_add_small(num_acc_t a, num_acc_t b) { return num_acc_add(a, b); }
/* a + b for a plain b: num_acc_add(a, num_acc_from(b)) without the zero low part (the
 * same value; at most the sign of a zero low part differs). */
static inline num_acc_t num_acc_add_num(num_acc_t a, num_t b)
{
    num_acc_t r;
    float s = a.hi + b;
    float bv = s - a.hi;
    float err = (a.hi - (s - bv)) + (b - bv);
    float lo = a.lo + err;
    r.hi = s + lo;
    r.lo = lo - (r.hi - s);
    return r;
}
static inline num_acc_t num_acc_scale(num_acc_t a, num_gain_t g)
{
    a.hi *= g;
    a.lo *= g;
    return a;
}
static inline num_acc_t num_acc_clamp(num_acc_t a, num_t lo, num_t hi)
{
    num_t v = num_acc_round(a);
    if (v > hi) {
        return num_acc_from(hi);
    }
    if (v < lo) {
        return num_acc_from(lo);
    }
    return a;
}

/* num_dot_t: a sum of products used once per step (u_a = Phi P^, Phi^T s, the
 * integral's increment). Here a plain float: the sum is rounded to num_t at
 * once, or is an increment of a wide accumulator whose relative error of a
 * few ulp does not matter (the accumulator itself stays compensated). */
typedef float num_dot_t;
static inline num_dot_t num_dot_zero(void) { return 0.0f; }
static inline num_dot_t num_dot_from(num_t x) { return x; }
static inline num_dot_t num_dot_mul(num_t a, num_t b) { return a * b; }
static inline num_dot_t num_dot_mac(num_dot_t acc, num_t a, num_t b) { return acc + a * b; }
static inline num_t num_dot_round(num_dot_t acc) { return acc; }
/* a - g * x into the wide accumulator (the adaptive law, the integral). */
static inline num_acc_t num_acc_sub_scaled(num_acc_t a, num_dot_t x, num_gain_t g)
{
    return num_acc_add_num(a, -(x * g));
}

/* Gain in [0, 0.5); HAAC_EINVAL otherwise (NaN included). */
static inline haac_err_t num_gain_make(float g, num_gain_t *out)
{
    if (!(g >= 0.0f && g < 0.5f)) {
        return HAAC_EINVAL;
    }
    *out = g;
    return HAAC_OK;
}
static inline float num_gain_to_float(num_gain_t g) { return g; }

#endif /* HAAC_NUM_F32_H */
