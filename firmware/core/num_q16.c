/*
 * num_q16.c - the out-of-line part of the Q16.16 backend: division, square
 * root, sine/cosine and gain construction. Integer arithmetic only.
 */
#include "num.h"
#include "num_poly.h"

#define Q30(x) ((int32_t)((x) * 1073741824.0 + ((x) >= 0 ? 0.5 : -0.5)))

num_t num_div(num_t a, num_t b)
{
    int64_t n;
    int64_t q;
    int64_t r;

    if (b == 0) {
        return a > 0 ? NUM_MAX : (a < 0 ? NUM_MIN : 0);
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
    return num_sat64(q);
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

/* Seeds of isqrt32: round(sqrt((i + 64.5) 2^24)) for the top byte i + 64
 * (64..255) of a normalised argument, i.e. the root at the bucket's middle
 * (relative error <= 1/512 over the bucket). */
static const uint16_t isqrt_seed[192] = {
    32896, 33150, 33402, 33652, 33900, 34147, 34392, 34635, 34876, 35116, 35354, 35590,
    35825, 36059, 36291, 36521, 36750, 36978, 37204, 37429, 37652, 37874, 38095, 38315,
    38533, 38750, 38966, 39181, 39394, 39606, 39818, 40028, 40237, 40445, 40652, 40857,
    41062, 41266, 41469, 41671, 41871, 42071, 42270, 42468, 42665, 42861, 43057, 43251,
    43445, 43637, 43829, 44020, 44210, 44400, 44588, 44776, 44963, 45149, 45334, 45519,
    45703, 45886, 46069, 46250, 46431, 46612, 46791, 46970, 47149, 47326, 47503, 47679,
    47855, 48030, 48204, 48378, 48551, 48723, 48895, 49067, 49237, 49407, 49577, 49746,
    49914, 50082, 50249, 50416, 50582, 50747, 50912, 51077, 51241, 51404, 51567, 51730,
    51892, 52053, 52214, 52374, 52534, 52694, 52853, 53011, 53169, 53327, 53484, 53640,
    53797, 53952, 54108, 54262, 54417, 54571, 54724, 54877, 55030, 55182, 55334, 55485,
    55636, 55787, 55937, 56087, 56236, 56385, 56534, 56682, 56830, 56977, 57124, 57271,
    57417, 57563, 57709, 57854, 57999, 58143, 58287, 58431, 58574, 58717, 58860, 59002,
    59144, 59286, 59427, 59568, 59709, 59849, 59989, 60129, 60268, 60407, 60546, 60684,
    60822, 60960, 61098, 61235, 61372, 61508, 61644, 61780, 61916, 62051, 62186, 62321,
    62456, 62590, 62724, 62857, 62991, 63124, 63256, 63389, 63521, 63653, 63785, 63916,
    64047, 64178, 64309, 64439, 64569, 64699, 64828, 64957, 65086, 65215, 65344, 65472
};

/*
 * Round-to-nearest integer square root of n in [2^30, 2^32) (normalised by
 * the caller). One Newton step from the table seed, x1 = (x0 + n / x0) / 2,
 * is never below floor(sqrt(n)) (integer Newton from any x0 > 0) and, from a
 * seed within 1/512, at most one above it: so one downward correction gives
 * the floor, and comparing the remainder n - r^2 with r rounds to nearest.
 * Verified against the former bit-by-bit root for every n in [2^30, 2^32)
 * (same result everywhere); ~20 instructions instead of ~140.
 */
static uint32_t isqrt32(uint32_t n)
{
    uint32_t x = isqrt_seed[(n >> 24) - 64u];

    x = (x + n / x) >> 1;
    if (x > 0xFFFFu) {
        x = 0xFFFFu; /* floor(sqrt(n)) <= 65535 for n < 2^32; keeps x * x in 32 bits */
    }
    if (x * x > n) {
        x--;
    }
    return n - x * x > x ? x + 1u : x;
}

/* sqrt(a) for a in Q16.16: sqrt(v * 2^sh) * 2^(8 - sh/2) with v = a and an
 * even normalising shift sh (v << sh in [2^30, 2^32)), so the integer root
 * keeps 16 significant bits. */
num_t num_sqrt(num_t a)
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
        return (num_t)(r << (8u - half));
    }
    return (num_t)((r + (1u << (half - 9u))) >> (half - 8u));
}

static int32_t mul_q30(int32_t a, int32_t b)
{
    return (int32_t)(((int64_t)a * (int64_t)b + (1 << 29)) >> 30);
}

/* (a b + k) >> sh in one multiply-accumulate (SMLAL). With k = C 2^30 + 2^29
 * and sh = 30 this is C + mul_q30(a, b) exactly (C 2^30 is a multiple of
 * 2^30, so it passes through the floor); with 2^43 added to k and sh = 44 it
 * also applies the final rounding to Q16.16, (x + 2^13) >> 14, exactly
 * (floor((floor(y) + k) / n) = floor((y + k) / n) for integers k, n > 0).
 * No overflow: |a b| < 2^61 and |k| < 2^61 here. */
static int32_t mac_q30(int32_t a, int32_t b, int64_t k, unsigned sh)
{
    NUM_OPAQUE(a);
    NUM_OPAQUE(b);
    return (int32_t)(((int64_t)a * (int64_t)b + k) >> sh);
}
#define Q30_K(x) ((int64_t)Q30(x) * 1073741824 + (1 << 29))
#define Q16_K ((int64_t)1 << 43)

/* Horner in Q30 with the coefficient folded into each multiply-accumulate;
 * the same value as the plain form u (S1 + u2 (S3 + ...)) with mul_q30 and
 * a final (x + 2^13) >> 14 (checked for every phase of a quadrant). */
void num_sincos_turns(uint32_t phase, num_t *s, num_t *c)
{
    int32_t u = (int32_t)(phase & 0x3FFFFFFFu); /* Q30 position in quadrant */
    int32_t u2 = mul_q30(u, u);
    int32_t ps;
    int32_t pc;
    num_t sv;
    num_t cv;

    ps = Q30(NUM_POLY_S9);
    ps = mac_q30(ps, u2, Q30_K(NUM_POLY_S7), 30u);
    ps = mac_q30(ps, u2, Q30_K(NUM_POLY_S5), 30u);
    ps = mac_q30(ps, u2, Q30_K(NUM_POLY_S3), 30u);
    ps = mac_q30(ps, u2, Q30_K(NUM_POLY_S1), 30u);
    sv = mac_q30(ps, u, Q30_K(0.0) + Q16_K, 44u);

    pc = Q30(NUM_POLY_C8);
    pc = mac_q30(pc, u2, Q30_K(NUM_POLY_C6), 30u);
    pc = mac_q30(pc, u2, Q30_K(NUM_POLY_C4), 30u);
    pc = mac_q30(pc, u2, Q30_K(NUM_POLY_C2), 30u);
    cv = mac_q30(pc, u2, Q30_K(NUM_POLY_C0) + Q16_K, 44u);

    switch (phase >> 30) {
    case 0u: *s = sv; *c = cv; break;
    case 1u: *s = cv; *c = -sv; break;
    case 2u: *s = -sv; *c = -cv; break;
    default: *s = -cv; *c = sv; break;
    }
}

void num_sincos(num_t rad, num_t *s, num_t *c)
{
    /* radians (Q16.16) * 2^32/(2 pi) / 2^16 = turns * 2^32, wrapped mod 2^32 */
    const int64_t k = (int64_t)(NUM_TURNS_PER_RAD_Q32 + 0.5);
    uint32_t phase = (uint32_t)(((int64_t)rad * k + 0x8000) >> 16);
    num_sincos_turns(phase, s, c);
}

num_t num_mul_sat(num_t a, num_t b)
{
    return num_sat64(((int64_t)a * (int64_t)b + 0x8000) >> 16);
}

num_t num_acc_round_sat(num_acc_t a)
{
    if (a > NUM_ACC_MAX - 0x8000) {
        return NUM_MAX;
    }
    return num_sat64((a + 0x8000) >> 16);
}

num_acc_t num_acc_add_sat(num_acc_t a, num_acc_t b)
{
    if (b > 0 && a > NUM_ACC_MAX - b) {
        return NUM_ACC_MAX;
    }
    if (b < 0 && a < NUM_ACC_MIN - b) {
        return NUM_ACC_MIN;
    }
    return a + b;
}

num_t num_from_float(float x)
{
    float v = x * 65536.0f;

    if (!(v == v)) {
        return 0;
    }
    if (v >= 2147483520.0f) {
        return NUM_MAX;
    }
    if (v <= -2147483520.0f) {
        return NUM_MIN;
    }
    return (num_t)(v >= 0.0f ? v + 0.5f : v - 0.5f);
}

haac_err_t num_gain_make(float g, num_gain_t *out)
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

float num_gain_to_float(num_gain_t g)
{
    return (float)g.mant / (float)((uint64_t)1 << g.shift);
}
