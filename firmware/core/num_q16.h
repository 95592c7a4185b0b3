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
#include <string.h>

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

/*
 * The saturating operations below give exactly the results of the plain
 * 64-bit definitions (hn_sat64 of the exact sum, difference or rounded
 * product); they only test for the rare saturating case more cheaply, since
 * they run a few hundred times per control step on a Cortex-M3:
 *   add/sub: the 32-bit overflow flag (GCC/Clang builtins: ADDS/SUBS + BVS),
 *            plus the one non-overflowing result outside the symmetric range,
 *            -2^31, which saturates to HN_MIN;
 *   mul:     the high word h of the rounded 64-bit product p decides: for
 *            h in [-2^14, 2^14) (|product| < 16384, one ADD and one CMP
 *            with encodable constants), p >> 16 lies strictly inside
 *            (HN_MIN, HN_MAX); otherwise hn_mul_sat.
 * The general paths of hn_mul, hw_round and hw_add are out of line
 * (num_q16.c), so that the rare saturating case costs a call instead of code
 * at every use. Each is exact for every input: hn_mul_sat(a, b) =
 * sat((a b + 2^15) >> 16), hw_round_sat(a) = sat((a + 2^15) >> 16),
 * hw_add_sat(a, b) = a + b saturated to [HW_MIN, HW_MAX].
 */
hn_t hn_mul_sat(hn_t a, hn_t b);
hn_t hw_round_sat(hw_t a);
hw_t hw_add_sat(hw_t a, hw_t b);

#if defined(__GNUC__)
#define HN_LIKELY(c) __builtin_expect(!!(c), 1)
#else
#define HN_LIKELY(c) (c)
#endif

#if defined(__GNUC__)
/* An empty asm that makes x an opaque 32-bit register value: without it GCC
 * merges the saturation branches of a preceding operation into a 64-bit
 * value and then emits a general 64x64 multiply (5 instructions on a
 * Cortex-M3) instead of one SMULL/SMLAL. No instruction is generated. */
#define HN_OPAQUE(x) __asm__("" : "+r"(x))
#else
#define HN_OPAQUE(x) ((void)0)
#endif

#if defined(__GNUC__)
static inline hn_t hn_add(hn_t a, hn_t b)
{
    int32_t r;
    if (__builtin_add_overflow(a, b, &r)) {
        return a < 0 ? HN_MIN : HN_MAX;
    }
    return r == INT32_MIN ? HN_MIN : r;
}
static inline hn_t hn_sub(hn_t a, hn_t b)
{
    int32_t r;
    if (__builtin_sub_overflow(a, b, &r)) {
        return a < 0 ? HN_MIN : HN_MAX;
    }
    return r == INT32_MIN ? HN_MIN : r;
}
#else
static inline hn_t hn_add(hn_t a, hn_t b) { return hn_sat64((int64_t)a + (int64_t)b); }
static inline hn_t hn_sub(hn_t a, hn_t b) { return hn_sat64((int64_t)a - (int64_t)b); }
#endif
static inline hn_t hn_neg(hn_t a) { return a < HN_MIN ? HN_MAX : -a; }
static inline hn_t hn_abs(hn_t a) { return a < 0 ? hn_neg(a) : a; }
static inline hn_t hn_sgn(hn_t a) { return a > 0 ? HN_ONE : (a < 0 ? -HN_ONE : 0); }
static inline hn_t hn_mul(hn_t a, hn_t b)
{
    int64_t p;
    uint32_t h;

    HN_OPAQUE(a);
    HN_OPAQUE(b);
    p = (int64_t)a * (int64_t)b + 0x8000;
    h = (uint32_t)((uint64_t)p >> 32);

    if (HN_LIKELY(h + 0x4000u < 0x8000u)) {
        return (hn_t)(p >> 16);
    }
    return hn_mul_sat(a, b);
}
/* hn_mul(a, b) where the caller has proven that the product cannot saturate:
 * the exact product a b is at most HN_MAX in magnitude (as real values), e.g.
 * because |a| <= HN_MAX and |b| <= HN_ONE (a sine or cosine of hn_sincos,
 * whose magnitude never exceeds HN_ONE: checked for every phase). Then
 * (a b + 2^15) >> 16 lies in [HN_MIN, HN_MAX], so the value is hn_mul's,
 * without its overflow test. Each call site says why its product fits. */
static inline hn_t hn_mul_fits(hn_t a, hn_t b)
{
    HN_OPAQUE(a);
    HN_OPAQUE(b);
    return (hn_t)(((int64_t)a * (int64_t)b + 0x8000) >> 16);
}
/* x * sg for sg one of hn_sgn's values (-HN_ONE, 0, HN_ONE): equal to
 * hn_mul(x, sg) there (x * 2^16 + 2^15 >> 16 is x), without the product. */
static inline hn_t hn_mul_sgn(hn_t x, hn_t sg) { return sg > 0 ? x : (sg < 0 ? hn_neg(x) : 0); }
hn_t hn_div(hn_t a, hn_t b);
hn_t hn_sqrt(hn_t a);
void hn_sincos_turns(uint32_t phase, hn_t *s, hn_t *c);
void hn_sincos(hn_t rad, hn_t *s, hn_t *c);

static inline int hn_finite(hn_t x) { (void)x; return 1; }
static inline int hn_valid(hn_t x, hn_t limit) { return (x <= limit) && (x >= -limit); }
/* Range check with one unsigned comparison (per-step input validation):
 * key = hn_range_key(limit) once (0 <= limit), then hn_in_range(x, key) ==
 * hn_valid(x, limit). x in [-limit, limit] iff x + limit in [0, 2 limit];
 * modulo 2^32 the 2^32 possible values of x + limit stay distinct, those
 * below 0 wrap above 2^31 + limit > 2 limit. */
typedef uint32_t hn_range_key_t;
static inline hn_range_key_t hn_range_key(hn_t limit) { return 2u * (uint32_t)limit; }
static inline int hn_in_range(hn_t x, hn_range_key_t key)
{
    return (uint32_t)x + (key >> 1) <= key;
}

hn_t hn_from_float(float x);
/* (float)x * 2^-16, i.e. x rounded to 24 significant bits (to nearest, ties
 * to even) and scaled. On a Cortex-M3 the plain expression is two soft-float
 * library calls (~60 instructions); the telemetry of every step converts a
 * dozen values, so the IEEE-754 bits are formed here directly: normalise
 * |x| with CLZ, take 24 bits, round to nearest even (a carry into the
 * exponent is the correct result), exponent 15 - clz + 127. The same float
 * for every int32 (checked exhaustively). */
#if defined(__GNUC__)
static inline float hn_to_float(hn_t x)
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
static inline float hn_to_float(hn_t x) { return (float)x * (1.0f / 65536.0f); }
#endif
static inline hn_t hn_from_q16(int32_t x) { return x < HN_MIN ? HN_MIN : x; }
static inline int32_t hn_to_q16(hn_t x) { return x; }

static inline hw_t hw_from(hn_t x) { return (int64_t)x * 65536; }
/* Round Q32.32 to Q16.16 (to nearest), saturating. Fast path: for a high
 * word h in [-2^14, 2^14) (|a| < 16384), a + 2^15 cannot overflow and the
 * result lies inside (HN_MIN, HN_MAX); the exact general path handles the
 * rest. */
static inline hn_t hw_round(hw_t a)
{
    uint32_t h = (uint32_t)((uint64_t)a >> 32);

    if (HN_LIKELY(h + 0x4000u < 0x8000u)) {
        return (hn_t)((a + 0x8000) >> 16);
    }
    return hw_round_sat(a);
}
static inline hw_t hw_neg(hw_t a) { return a < HW_MIN ? HW_MAX : -a; }
/* True when the high word of a puts a in [-2^62, 2^62). */
static inline int hw_small(hw_t a)
{
    return (uint32_t)((uint64_t)a >> 32) + 0x40000000u < 0x80000000u;
}
/* a + b saturated to [HW_MIN, HW_MAX] (a sum of exactly -2^63 included).
 * Not on the per-step path of the laws, which know more about their operands
 * and use hw_add_small. */
static inline hw_t hw_add(hw_t a, hw_t b) { return hw_add_sat(a, b); }
/* a + b for |b| < 2^62, which every product of two Q16.16 numbers (at most
 * (2^31 - 1)^2) and every hw_scale result (g < 0.5) is: if also a lies in
 * [-2^62, 2^62) (its high word in [-2^30, 2^30), one ADDS and a sign test),
 * a + b lies strictly inside (-2^63, 2^63) and needs no saturation; otherwise
 * hw_add_sat decides. Same value as hw_add(a, b). */
static inline hw_t hw_add_small(hw_t a, hw_t b)
{
    if (HN_LIKELY(hw_small(a))) {
        return a + b;
    }
    return hw_add_sat(a, b);
}
/* a + b for a plain b: hw_add(a, hw_from(b)) (|hw_from(b)| < 2^47). */
static inline hw_t hw_add_hn(hw_t a, hn_t b) { return hw_add_small(a, hw_from(b)); }
/* acc + a*b with the product exact (Q16.16 x Q16.16 = Q32.32). */
static inline hw_t hw_mac(hw_t acc, hn_t a, hn_t b)
{
    HN_OPAQUE(a);
    HN_OPAQUE(b);
    return hw_add_small(acc, (int64_t)a * (int64_t)b);
}
/*
 * a * g, g = mant 2^-shift: (hi(a) mant) >> (shift - 32) + (lo(a) mant) >> shift
 * with hi(a) signed and lo(a) unsigned, both products exact in 64 bits; no
 * saturation is needed since g < 0.5. Written out in 32-bit halves (s =
 * shift - 32 in 0..30) so that the compiler emits one SMULL, one UMULL and a
 * few shifts instead of a general 64-bit shift sequence; the value is the
 * same as that of the two-product formula for every a and g (mant = 0
 * included: both products vanish).
 */
static inline hw_t hw_scale(hw_t a, hn_gain_t g)
{
    const uint32_t sh = (uint32_t)g.shift - 32u;
    int32_t ah = (int32_t)(a >> 32);
    int32_t mant = g.mant;
    int64_t ph;
    uint32_t pl;
    uint32_t lo;
    int32_t hi;

    HN_OPAQUE(ah);
    HN_OPAQUE(mant);
    ph = (int64_t)ah * (int64_t)mant;
    pl = (uint32_t)(((uint64_t)(uint32_t)a * (uint64_t)(uint32_t)mant) >> 32);
    /* ph >> sh as two words; (h << 1) << (31 - sh) is h << (32 - sh), also for sh = 0 */
    lo = ((uint32_t)ph >> sh) | (((uint32_t)(ph >> 32) << 1) << (31u - sh));
    hi = (int32_t)(ph >> 32) >> sh;
    return (int64_t)hi * 4294967296 + (int64_t)lo + (int64_t)(pl >> sh);
}

static inline hw_t hw_clamp(hw_t a, hn_t lo, hn_t hi)
{
    hw_t l = hw_from(lo);
    hw_t h = hw_from(hi);
    return a < l ? l : (a > h ? h : a);
}

/* hs_t: a sum of products used once per step (u_a = Phi P^, Phi^T s, the
 * integral's increment). Here the exact Q32.32 sum (products of two Q16.16
 * numbers are exact in Q32.32), saturating, rounded once: as cheap as
 * rounding every product, and exact. */
typedef int64_t hs_t;
static inline hs_t hs_zero(void) { return 0; }
static inline hs_t hs_from(hn_t x) { return hw_from(x); }
static inline hs_t hs_mul(hn_t a, hn_t b)
{
    HN_OPAQUE(a);
    HN_OPAQUE(b);
    return (int64_t)a * (int64_t)b; /* hw_mac(0, a, b): exact, no sum to saturate */
}
static inline hs_t hs_mac(hs_t acc, hn_t a, hn_t b) { return hw_mac(acc, a, b); }
static inline hn_t hs_round(hs_t acc) { return hw_round(acc); }
/* a - g x into the wide accumulator (the adaptive law, the integral):
 * hw_add(a, hw_neg(hw_scale(x, g))), the same value: |hw_scale(x, g)| < 2^62,
 * so its negation is exact and hw_add_small applies. */
static inline hw_t hw_sub_scaled(hw_t a, hs_t x, hn_gain_t g)
{
    return hw_add_small(a, -hw_scale(x, g));
}

haac_err_t hn_gain_make(float g, hn_gain_t *out);
float hn_gain_to_float(hn_gain_t g);

#endif /* HAAC_NUM_Q16_H */
