/*
 * num_q16.c - the out-of-line part of the Q16.16 backend: division, square
 * root, sine/cosine and gain construction. Integer arithmetic only.
 */
#include "num.h"
#include "num_poly.h"

#define Q30(x) ((int32_t)((x) * 1073741824.0 + ((x) >= 0 ? 0.5 : -0.5)))

hn_t hn_div(hn_t a, hn_t b)
{
    int64_t n;
    int64_t q;
    int64_t r;

    if (b == 0) {
        return a > 0 ? HN_MAX : (a < 0 ? HN_MIN : 0);
    }
    n = (int64_t)a * 65536;
    q = n / b;
    r = n % b;
    if (r < 0) {
        r = -r;
    }
    if (2 * r >= (b < 0 ? -(int64_t)b : (int64_t)b)) {
        q += ((n < 0) != (b < 0)) ? -1 : 1;
    }
    return hn_sat64(q);
}

static unsigned clz32(uint32_t v)
{
#if defined(__GNUC__)
    return (unsigned)__builtin_clz(v); /* v != 0 here; CLZ on Cortex-M3 */
#else
    unsigned n = 0;
    while ((v & 0x80000000u) == 0u) {
        v <<= 1;
        n++;
    }
    return n;
#endif
}

/* Round-to-nearest integer square root of a 32-bit value. */
static uint32_t isqrt32(uint32_t n)
{
    uint32_t root = 0;
    uint32_t bit = 1u << 30;

    while (bit > n) {
        bit >>= 2;
    }
    while (bit != 0u) {
        if (n >= root + bit) {
            n -= root + bit;
            root = (root >> 1) + bit;
        } else {
            root >>= 1;
        }
        bit >>= 2;
    }
    return n > root ? root + 1u : root;
}

/* sqrt(a) for a in Q16.16: sqrt(v * 2^sh) * 2^(8 - sh/2) with v = a and an
 * even normalising shift sh, so the integer root keeps 16 significant bits. */
hn_t hn_sqrt(hn_t a)
{
    uint32_t v;
    unsigned sh;
    unsigned half;
    uint32_t r;

    if (a <= 0) {
        return 0;
    }
    v = (uint32_t)a;
    sh = clz32(v) & ~1u;
    r = isqrt32(v << sh);
    half = sh / 2u;
    if (half <= 8u) {
        return (hn_t)(r << (8u - half));
    }
    return (hn_t)((r + (1u << (half - 9u))) >> (half - 8u));
}

static int32_t mul_q30(int32_t a, int32_t b)
{
    return (int32_t)(((int64_t)a * (int64_t)b + (1 << 29)) >> 30);
}

void hn_sincos_turns(uint32_t phase, hn_t *s, hn_t *c)
{
    int32_t u = (int32_t)(phase & 0x3FFFFFFFu); /* Q30 position in quadrant */
    int32_t u2 = mul_q30(u, u);
    int32_t ps;
    int32_t pc;
    hn_t sv;
    hn_t cv;

    ps = Q30(HN_POLY_S9);
    ps = Q30(HN_POLY_S7) + mul_q30(ps, u2);
    ps = Q30(HN_POLY_S5) + mul_q30(ps, u2);
    ps = Q30(HN_POLY_S3) + mul_q30(ps, u2);
    ps = Q30(HN_POLY_S1) + mul_q30(ps, u2);
    ps = mul_q30(ps, u);

    pc = Q30(HN_POLY_C8);
    pc = Q30(HN_POLY_C6) + mul_q30(pc, u2);
    pc = Q30(HN_POLY_C4) + mul_q30(pc, u2);
    pc = Q30(HN_POLY_C2) + mul_q30(pc, u2);
    pc = Q30(HN_POLY_C0) + mul_q30(pc, u2);

    sv = (ps + (1 << 13)) >> 14;
    cv = (pc + (1 << 13)) >> 14;
    switch (phase >> 30) {
    case 0u: *s = sv; *c = cv; break;
    case 1u: *s = cv; *c = -sv; break;
    case 2u: *s = -sv; *c = -cv; break;
    default: *s = -cv; *c = sv; break;
    }
}

void hn_sincos(hn_t rad, hn_t *s, hn_t *c)
{
    /* radians (Q16.16) * 2^32/(2 pi) / 2^16 = turns * 2^32, wrapped mod 2^32 */
    const int64_t k = (int64_t)(HN_TURNS_PER_RAD_Q32 + 0.5);
    uint32_t phase = (uint32_t)(((int64_t)rad * k + 0x8000) >> 16);
    hn_sincos_turns(phase, s, c);
}

hn_t hn_from_float(float x)
{
    float v = x * 65536.0f;

    if (!(v == v)) {
        return 0;
    }
    if (v >= 2147483520.0f) {
        return HN_MAX;
    }
    if (v <= -2147483520.0f) {
        return HN_MIN;
    }
    return (hn_t)(v >= 0.0f ? v + 0.5f : v - 0.5f);
}

hw_t hw_scale(hw_t a, hn_gain_t g)
{
    int32_t ah;
    uint32_t al;
    int64_t hi;
    uint64_t lo;

    if (g.mant == 0) {
        return 0;
    }
    ah = (int32_t)(a >> 32);
    al = (uint32_t)((uint64_t)a & 0xFFFFFFFFu);
    hi = (int64_t)ah * (int64_t)g.mant;
    lo = (uint64_t)al * (uint64_t)(uint32_t)g.mant;
    return (hi >> (g.shift - 32u)) + (int64_t)(lo >> g.shift);
}

haac_err_t hn_gain_make(float g, hn_gain_t *out)
{
    float m = g;
    unsigned sh = 0;

    if (out == 0 || !(g >= 0.0f && g < 0.5f)) {
        return HAAC_EINVAL;
    }
    if (g == 0.0f) {
        out->mant = 0;
        out->shift = 32;
        return HAAC_OK;
    }
    while (m < 0.5f) {
        m *= 2.0f;
        sh++;
    }
    if (sh + 31u > 62u) {
        return HAAC_EINVAL; /* below the Q32.32 resolution */
    }
    out->mant = (int32_t)(m * 2147483648.0f);
    out->shift = (uint8_t)(sh + 31u);
    return HAAC_OK;
}

float hn_gain_to_float(hn_gain_t g)
{
    return (float)g.mant / (float)((uint64_t)1 << g.shift);
}
