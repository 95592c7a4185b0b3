/*
 * num_f32.c - the out-of-line part of the float backend: conversion to the
 * Q16.16 wire format and the project's own sine/cosine (the same quadrant
 * polynomials as the fixed-point backend, evaluated in float).
 */
#include "num.h"
#include "num_poly.h"

int32_t num_to_q16(num_t x)
{
    float v = x * 65536.0f;

    if (!(v == v)) {
        return 0;
    }
    if (v >= 2147483520.0f) {
        return INT32_MAX;
    }
    if (v <= -2147483520.0f) {
        return -INT32_MAX;
    }
    return (int32_t)(v >= 0.0f ? v + 0.5f : v - 0.5f);
}

void num_sincos_turns(uint32_t phase, num_t *s, num_t *c)
{
    float u = (float)(phase & 0x3FFFFFFFu) * (1.0f / 1073741824.0f);
    float u2 = u * u;
    float sv = u * (NUM_C(NUM_POLY_S1) +
                    u2 * (NUM_C(NUM_POLY_S3) +
                          u2 * (NUM_C(NUM_POLY_S5) + u2 * (NUM_C(NUM_POLY_S7) + u2 * NUM_C(NUM_POLY_S9)))));
    float cv = NUM_C(NUM_POLY_C0) +
               u2 * (NUM_C(NUM_POLY_C2) +
                     u2 * (NUM_C(NUM_POLY_C4) + u2 * (NUM_C(NUM_POLY_C6) + u2 * NUM_C(NUM_POLY_C8))));

    switch (phase >> 30) {
    case 0u: *s = sv; *c = cv; break;
    case 1u: *s = cv; *c = -sv; break;
    case 2u: *s = -sv; *c = -cv; break;
    default: *s = -cv; *c = sv; break;
    }
}

void num_sincos(num_t rad, num_t *s, num_t *c)
{
    float tr = rad * (float)(1.0 / 6.283185307179586);
    int32_t k;
    float p;
    int32_t ip;

    if (!(tr < 1.0e9f && tr > -1.0e9f)) {
        tr = 0.0f; /* NaN or absurd: inputs are validated before this */
    }
    k = (int32_t)(tr >= 0.0f ? tr + 0.5f : tr - 0.5f);
    p = (tr - (float)k) * 4294967296.0f; /* in [-2^31, 2^31] */
    ip = p >= 2147483648.0f ? INT32_MIN : (int32_t)p;
    num_sincos_turns((uint32_t)ip, s, c);
}
