/*
 * num_q16.h - Q16.16 fixed-point backend (included by num.h only).
 *
 * hn_t is int32 with 16 fraction bits: range +-32767.99998, resolution
 * 2^-16 = 1.53e-5. Every operation saturates at +-HN_MAX (symmetric, so
 * negation never overflows) instead of wrapping. Products are formed in
 * 64 bits and rounded to nearest. hw_t is int64 Q32.32 (range +-2^31,
 * resolution 2.3e-10): the adaptive law and the super-twisting integral
 * accumulate there, so increments far below 2^-16 are not lost.
 * No floating point is used on the control path; hn_from_float and
 * hn_gain_make are for configuration time only.
 */
#ifndef HAAC_NUM_Q16_H
#define HAAC_NUM_Q16_H

#include <stdint.h>

typedef int32_t hn_t;
typedef int64_t hw_t;
typedef struct {
    int32_t mant;  /* 0, or in [2^30, 2^31) */
    uint8_t shift; /* value = mant * 2^-shift, shift in 32..62 */
} hn_gain_t;

#define HN_BACKEND_NAME "q16"
#define HN_FRAC_BITS 16
/* Constant conversion: for compile-time constants only (folded). */
#define HN_C(x) ((hn_t)((x) * 65536.0 + ((x) >= 0 ? 0.5 : -0.5)))
#define HN_ZERO ((hn_t)0)
#define HN_ONE ((hn_t)65536)
#define HN_MAX ((hn_t)INT32_MAX)
#define HN_MIN ((hn_t)(-INT32_MAX))
#define HN_EPS ((hn_t)1) /* absolute resolution, one LSB */
#define HW_MAX INT64_MAX
#define HW_MIN (-INT64_MAX)

/* The backend relies on arithmetic right shift of negative values (true of
 * every compiler and target this project supports). */
HAAC_STATIC_ASSERT((-2 >> 1) == -1, arithmetic_shift);

static inline hn_t hn_sat64(int64_t v)
{
    return v > (int64_t)HN_MAX ? HN_MAX : (v < (int64_t)HN_MIN ? HN_MIN : (hn_t)v);
}
static inline hn_t hn_add(hn_t a, hn_t b) { return hn_sat64((int64_t)a + (int64_t)b); }
static inline hn_t hn_sub(hn_t a, hn_t b) { return hn_sat64((int64_t)a - (int64_t)b); }
static inline hn_t hn_neg(hn_t a) { return a < HN_MIN ? HN_MAX : -a; }
static inline hn_t hn_abs(hn_t a) { return a < 0 ? hn_neg(a) : a; }
static inline hn_t hn_sgn(hn_t a) { return a > 0 ? HN_ONE : (a < 0 ? -HN_ONE : 0); }
static inline hn_t hn_mul(hn_t a, hn_t b)
{
    return hn_sat64(((int64_t)a * (int64_t)b + 0x8000) >> 16);
}
hn_t hn_div(hn_t a, hn_t b);
hn_t hn_sqrt(hn_t a);
void hn_sincos_turns(uint32_t phase, hn_t *s, hn_t *c);
void hn_sincos(hn_t rad, hn_t *s, hn_t *c);

static inline int hn_finite(hn_t x) { (void)x; return 1; }
static inline int hn_valid(hn_t x, hn_t limit) { return (x <= limit) && (x >= -limit); }

hn_t hn_from_float(float x);
static inline float hn_to_float(hn_t x) { return (float)x * (1.0f / 65536.0f); }
static inline hn_t hn_from_q16(int32_t x) { return x < HN_MIN ? HN_MIN : x; }
static inline int32_t hn_to_q16(hn_t x) { return x; }

static inline hw_t hw_from(hn_t x) { return (int64_t)x * 65536; }
static inline hn_t hw_round(hw_t a)
{
    if (a > HW_MAX - 0x8000) {
        return HN_MAX;
    }
    return hn_sat64((a + 0x8000) >> 16);
}
static inline hw_t hw_neg(hw_t a) { return a < HW_MIN ? HW_MAX : -a; }
static inline hw_t hw_add(hw_t a, hw_t b)
{
    if (b > 0 && a > HW_MAX - b) {
        return HW_MAX;
    }
    if (b < 0 && a < HW_MIN - b) {
        return HW_MIN;
    }
    return a + b;
}
/* acc + a*b with the product exact (Q16.16 x Q16.16 = Q32.32). */
static inline hw_t hw_mac(hw_t acc, hn_t a, hn_t b) { return hw_add(acc, (int64_t)a * (int64_t)b); }
hw_t hw_scale(hw_t a, hn_gain_t g);
static inline hw_t hw_clamp(hw_t a, hn_t lo, hn_t hi)
{
    hw_t l = hw_from(lo);
    hw_t h = hw_from(hi);
    return a < l ? l : (a > h ? h : a);
}

haac_err_t hn_gain_make(float g, hn_gain_t *out);
float hn_gain_to_float(hn_gain_t g);

#endif /* HAAC_NUM_Q16_H */
