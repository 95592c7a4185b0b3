/*
 * num_q16.h - Q16.16 fixed-point backend (included by num.h only).
 *
 * num_t is int32 with 16 fraction bits: range +-32767.99998, resolution
 * 2^-16 = 1.53e-5. Every operation saturates at +-NUM_MAX (symmetric, so
 * negation never overflows) instead of wrapping. Products are formed in
 * 64 bits and rounded to nearest. num_acc_t is int64 Q32.32 (range +-2^31,
 * resolution 2.3e-10): the adaptive law and the super-twisting integral
 * accumulate there, so increments far below 2^-16 are not lost.
 * No floating point is used on the control path; num_from_float and
 * num_gain_make are for configuration time only.
 */
#ifndef HAAC_NUM_Q16_H
#define HAAC_NUM_Q16_H

#include <stdint.h>
#include <string.h>

typedef int32_t num_t;
typedef int64_t num_acc_t;
typedef struct {
    int32_t mant;  /* 0, or in [2^30, 2^31) */
    uint8_t shift; /* value = mant * 2^-shift, shift in 32..62 */
} num_gain_t;

#define NUM_BACKEND_NAME "q16"
#define NUM_FRAC_BITS 16
/* Constant conversion: for compile-time constants only (folded). */
#define NUM_C(x) ((num_t)((x) * 65536.0 + ((x) >= 0 ? 0.5 : -0.5)))
#define NUM_ZERO ((num_t)0)
#define NUM_ONE ((num_t)65536)
#define NUM_MAX ((num_t)INT32_MAX)
#define NUM_MIN ((num_t)(-INT32_MAX))
#define NUM_EPS ((num_t)1) /* absolute resolution, one LSB */
#define NUM_ACC_MAX INT64_MAX
#define NUM_ACC_MIN (-INT64_MAX)

/* The backend relies on arithmetic right shift of negative values (true of
 * every compiler and target this project supports). */
HAAC_STATIC_ASSERT((-2 >> 1) == -1, arithmetic_shift);

static inline num_t num_sat64(int64_t v)
{
    return v > (int64_t)NUM_MAX ? NUM_MAX : (v < (int64_t)NUM_MIN ? NUM_MIN : (num_t)v);
}

/* Exact saturating slow paths, out of line (docs/numerics.md, "Fixed-point code generation"). */
num_t num_mul_sat(num_t a, num_t b);
num_t num_acc_round_sat(num_acc_t a);
num_acc_t num_acc_add_sat(num_acc_t a, num_acc_t b);

#if defined(__GNUC__)
#define NUM_LIKELY(c) __builtin_expect(!!(c), 1)
#else
#define NUM_LIKELY(c) (c)
#endif

#if defined(__GNUC__)
/* x as an opaque register value, for SMULL/SMLAL (docs/numerics.md); no code. */
#define NUM_OPAQUE(x) __asm__("" : "+r"(x))
#else
#define NUM_OPAQUE(x) ((void)0)
#endif

#if defined(__GNUC__)
static inline num_t num_add(num_t a, num_t b)
{
    int32_t r;
    if (__builtin_add_overflow(a, b, &r)) {
        return a < 0 ? NUM_MIN : NUM_MAX;
    }
    return r == INT32_MIN ? NUM_MIN : r;
}
static inline num_t num_sub(num_t a, num_t b)
{
    int32_t r;
    if (__builtin_sub_overflow(a, b, &r)) {
        return a < 0 ? NUM_MIN : NUM_MAX;
    }
    return r == INT32_MIN ? NUM_MIN : r;
}
#else
static inline num_t num_add(num_t a, num_t b) { return num_sat64((int64_t)a + (int64_t)b); }
static inline num_t num_sub(num_t a, num_t b) { return num_sat64((int64_t)a - (int64_t)b); }
#endif
static inline num_t num_neg(num_t a) { return a < NUM_MIN ? NUM_MAX : -a; }
static inline num_t num_abs(num_t a) { return a < 0 ? num_neg(a) : a; }
static inline num_t num_sgn(num_t a) { return a > 0 ? NUM_ONE : (a < 0 ? -NUM_ONE : 0); }
static inline num_t num_mul(num_t a, num_t b)
{
    int64_t p;
    uint32_t h;

    NUM_OPAQUE(a);
    NUM_OPAQUE(b);
    p = (int64_t)a * (int64_t)b + 0x8000;
    h = (uint32_t)((uint64_t)p >> 32);

    if (NUM_LIKELY(h + 0x4000u < 0x8000u)) {
        return (num_t)(p >> 16);
    }
    return num_mul_sat(a, b);
}
/* num_mul(a, b) where the caller has proven that the product cannot saturate:
 * the exact product a b is at most NUM_MAX in magnitude (as real values), e.g.
 * because |a| <= NUM_MAX and |b| <= NUM_ONE (a sine or cosine of num_sincos,
 * whose magnitude never exceeds NUM_ONE: checked for every phase). Then
 * (a b + 2^15) >> 16 lies in [NUM_MIN, NUM_MAX], so the value is num_mul's,
 * without its overflow test. Each call site says why its product fits. */
static inline num_t num_mul_fits(num_t a, num_t b)
{
    NUM_OPAQUE(a);
    NUM_OPAQUE(b);
    return (num_t)(((int64_t)a * (int64_t)b + 0x8000) >> 16);
}
/* x * sg for sg one of num_sgn's values (-NUM_ONE, 0, NUM_ONE): equal to
 * num_mul(x, sg) there (x * 2^16 + 2^15 >> 16 is x), without the product. */
static inline num_t num_mul_sgn(num_t x, num_t sg) { return sg > 0 ? x : (sg < 0 ? num_neg(x) : 0); }
num_t num_div(num_t a, num_t b);
num_t num_sqrt(num_t a);
void num_sincos_turns(uint32_t phase, num_t *s, num_t *c);
void num_sincos(num_t rad, num_t *s, num_t *c);

static inline int num_finite(num_t x) { (void)x; return 1; }
static inline int num_valid(num_t x, num_t limit) { return (x <= limit) && (x >= -limit); }
/* Range check with one unsigned comparison (per-step input validation):
 * key = num_range_key(limit) once (0 <= limit), then num_in_range(x, key) ==
 * num_valid(x, limit). x in [-limit, limit] iff x + limit in [0, 2 limit];
 * modulo 2^32 the 2^32 possible values of x + limit stay distinct, those
 * below 0 wrap above 2^31 + limit > 2 limit. */
typedef uint32_t num_range_key_t;
static inline num_range_key_t num_range_key(num_t limit) { return 2u * (uint32_t)limit; }
static inline int num_in_range(num_t x, num_range_key_t key)
{
    return (uint32_t)x + (key >> 1) <= key;
}

num_t num_from_float(float x);
/* (float)x * 2^-16 from the IEEE-754 bits, without soft-float calls (docs/numerics.md). */
#if defined(__GNUC__)
static inline float num_to_float(num_t x)
{
    uint32_t a;
    uint32_t bits;
    uint32_t rest;
    unsigned lz;
    float f;

    if (x == 0) {
        return 0.0f;
    }
    a = x < 0 ? 0u - (uint32_t)x : (uint32_t)x;
    lz = (unsigned)__builtin_clz(a);
    a <<= lz;                                   /* bit 31 set */
    bits = ((141u - lz) << 23) + (a >> 8);      /* the leading 1 adds one to the exponent */
    rest = a & 0xFFu;
    if (rest > 0x80u || (rest == 0x80u && (bits & 1u) != 0u)) {
        bits++;
    }
    bits |= (uint32_t)x & 0x80000000u;
    memcpy(&f, &bits, sizeof f);
    return f;
}
#else
static inline float num_to_float(num_t x) { return (float)x * (1.0f / 65536.0f); }
#endif
static inline num_t num_from_q16(int32_t x) { return x < NUM_MIN ? NUM_MIN : x; }
static inline int32_t num_to_q16(num_t x) { return x; }

static inline num_acc_t num_acc_from(num_t x) { return (int64_t)x * 65536; }
/* Round Q32.32 to Q16.16 (to nearest), saturating. Fast path: for a high
 * word h in [-2^14, 2^14) (|a| < 16384), a + 2^15 cannot overflow and the
 * result lies inside (NUM_MIN, NUM_MAX); the exact general path handles the
 * rest. */
static inline num_t num_acc_round(num_acc_t a)
{
    uint32_t h = (uint32_t)((uint64_t)a >> 32);

    if (NUM_LIKELY(h + 0x4000u < 0x8000u)) {
        return (num_t)((a + 0x8000) >> 16);
    }
    return num_acc_round_sat(a);
}
static inline num_acc_t num_acc_neg(num_acc_t a) { return a < NUM_ACC_MIN ? NUM_ACC_MAX : -a; }
/* True when the high word of a puts a in [-2^62, 2^62). */
static inline int num_acc_small(num_acc_t a)
{
    return (uint32_t)((uint64_t)a >> 32) + 0x40000000u < 0x80000000u;
}
/* a + b saturated to [NUM_ACC_MIN, NUM_ACC_MAX] (a sum of exactly -2^63 included).
 * Not on the per-step path of the laws, which know more about their operands
 * and use num_acc_add_small. */
static inline num_acc_t num_acc_add(num_acc_t a, num_acc_t b) { return num_acc_add_sat(a, b); }
/* a + b for |b| < 2^62, which every product of two Q16.16 numbers (at most
 * (2^31 - 1)^2) and every num_acc_scale result (g < 0.5) is: if also a lies in
 * [-2^62, 2^62) (its high word in [-2^30, 2^30), one ADDS and a sign test),
 * a + b lies strictly inside (-2^63, 2^63) and needs no saturation; otherwise
 * num_acc_add_sat decides. Same value as num_acc_add(a, b). */
static inline num_acc_t num_acc_add_small(num_acc_t a, num_acc_t b)
{
    if (NUM_LIKELY(num_acc_small(a))) {
        return a + b;
    }
    return num_acc_add_sat(a, b);
}
/* a + b for a plain b: num_acc_add(a, num_acc_from(b)) (|num_acc_from(b)| < 2^47). */
static inline num_acc_t num_acc_add_num(num_acc_t a, num_t b) { return num_acc_add_small(a, num_acc_from(b)); }
/* acc + a*b with the product exact (Q16.16 x Q16.16 = Q32.32). */
static inline num_acc_t num_acc_mac(num_acc_t acc, num_t a, num_t b)
{
    NUM_OPAQUE(a);
    NUM_OPAQUE(b);
    return num_acc_add_small(acc, (int64_t)a * (int64_t)b);
}
/* a * g, g = mant 2^-shift, exact, as 32-bit halves (docs/numerics.md). */
static inline num_acc_t num_acc_scale(num_acc_t a, num_gain_t g)
{
    const uint32_t sh = (uint32_t)g.shift - 32u;
    int32_t ah = (int32_t)(a >> 32);
    int32_t mant = g.mant;
    int64_t ph;
    uint32_t pl;
    uint32_t lo;
    int32_t hi;

    NUM_OPAQUE(ah);
    NUM_OPAQUE(mant);
    ph = (int64_t)ah * (int64_t)mant;
    pl = (uint32_t)(((uint64_t)(uint32_t)a * (uint64_t)(uint32_t)mant) >> 32);
    /* ph >> sh as two words; (h << 1) << (31 - sh) is h << (32 - sh), also for sh = 0 */
    lo = ((uint32_t)ph >> sh) | (((uint32_t)(ph >> 32) << 1) << (31u - sh));
    hi = (int32_t)(ph >> 32) >> sh;
    return (int64_t)hi * 4294967296 + (int64_t)lo + (int64_t)(pl >> sh);
}

static inline num_acc_t num_acc_clamp(num_acc_t a, num_t lo, num_t hi)
{
    num_acc_t l = num_acc_from(lo);
    num_acc_t h = num_acc_from(hi);
    return a < l ? l : (a > h ? h : a);
}

/* num_dot_t: a sum of products used once per step (u_a = Phi P^, Phi^T s, the
 * integral's increment). Here the exact Q32.32 sum (products of two Q16.16
 * numbers are exact in Q32.32), saturating, rounded once: as cheap as
 * rounding every product, and exact. */
typedef int64_t num_dot_t;
static inline num_dot_t num_dot_zero(void) { return 0; }
static inline num_dot_t num_dot_from(num_t x) { return num_acc_from(x); }
static inline num_dot_t num_dot_mul(num_t a, num_t b)
{
    NUM_OPAQUE(a);
    NUM_OPAQUE(b);
    return (int64_t)a * (int64_t)b; /* num_acc_mac(0, a, b): exact, no sum to saturate */
}
static inline num_dot_t num_dot_mac(num_dot_t acc, num_t a, num_t b) { return num_acc_mac(acc, a, b); }
static inline num_t num_dot_round(num_dot_t acc) { return num_acc_round(acc); }
/* a - g x into the wide accumulator (the adaptive law, the integral):
 * num_acc_add(a, num_acc_neg(num_acc_scale(x, g))), the same value: |num_acc_scale(x, g)| < 2^62,
 * so its negation is exact and num_acc_add_small applies. */
static inline num_acc_t num_acc_sub_scaled(num_acc_t a, num_dot_t x, num_gain_t g)
{
    return num_acc_add_small(a, -num_acc_scale(x, g));
}

haac_err_t num_gain_make(float g, num_gain_t *out);
float num_gain_to_float(num_gain_t g);

#endif /* HAAC_NUM_Q16_H */
