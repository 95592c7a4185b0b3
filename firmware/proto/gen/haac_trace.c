/*
 * haac_trace.c - see haac_trace.h.
 *
 * Generated from firmware/proto/haac_telemetry.toml, firmware/proto/haac.dbc and
 * firmware/proto/haac_od.toml by `make trace` (host/haac/proto/trace.py); do not edit.
 */
#include <string.h>
#include "gen/haac_trace.h"

const haac_trace_signal_t haac_trace_signals[HAAC_TRACE_TELEM_COUNT] = {
    {0u, 1.0f}, /* 1 S1 */
    {0u, 1.0f}, /* 2 S2 */
    {0u, 1.0f}, /* 3 Phat1 */
    {0u, 1.0f}, /* 4 Phat2 */
    {0u, 1.0f}, /* 5 Phat3 */
    {0u, 1.0f}, /* 6 Phat4 */
    {0u, 1.0f}, /* 7 Kappa2_1 */
    {0u, 1.0f}, /* 8 Kappa2_2 */
    {2u, 1.0f}, /* 9 Seq */
    {2u, 1.0f}, /* 10 State */
    {2u, 1.0f}, /* 11 FaultCode */
    {2u, 1.0f}, /* 12 Controller */
    {2u, 1.0f}, /* 13 Numeric */
    {2u, 1.0f}, /* 14 CtrlFlags */
    {2u, 1.0f}, /* 15 RxBadCount */
};

static uint32_t bits_of(float f)
{
    uint32_t w;
    memcpy(&w, &f, sizeof w);
    return w;
}

uint32_t haac_trace_telem(uint32_t k, const ctrl_result_t *r, const haac_telem_drive_t *drv)
{
    switch (k) {
    case 1u: return bits_of(r->s[0]);
#if HAAC_MAX_JOINTS > 1
    case 2u: return bits_of(r->s[1]);
#endif
    case 3u: return bits_of(r->p_hat[0]);
#if HAAC_MAX_PARAMS > 1
    case 4u: return bits_of(r->p_hat[1]);
#endif
#if HAAC_MAX_PARAMS > 2
    case 5u: return bits_of(r->p_hat[2]);
#endif
#if HAAC_MAX_PARAMS > 3
    case 6u: return bits_of(r->p_hat[3]);
#endif
    case 7u: return bits_of(r->kappa2[0]);
#if HAAC_MAX_JOINTS > 1
    case 8u: return bits_of(r->kappa2[1]);
#endif
    case 9u: return (uint32_t)(uint8_t)drv->seq;
    case 10u: return (uint32_t)(uint8_t)drv->state;
    case 11u: return (uint32_t)(uint8_t)drv->fault_code;
    case 12u: return (uint32_t)(uint8_t)drv->controller;
    case 13u: return (uint32_t)(uint8_t)drv->numeric;
    case 14u: return (uint32_t)(uint16_t)r->flags;
    case 15u: return (uint32_t)(uint16_t)drv->rx_bad_count;
    default:
        (void)r;
        (void)drv;
        return 0u;
    }
}

float haac_trace_od_scale(uint32_t source)
{
    switch (source) {
    case 0x202003u: return 1.52587890625e-05f; /* 0x2020.3 */
    case 0x230001u: return 1.52587890625e-05f; /* 0x2300.1 */
    case 0x230002u: return 1.52587890625e-05f; /* 0x2300.2 */
    case 0x230101u: return 1.52587890625e-05f; /* 0x2301.1 */
    case 0x230102u: return 1.52587890625e-05f; /* 0x2301.2 */
    case 0x231001u: return 0.00390625f; /* 0x2310.1 */
    case 0x231002u: return 0.00390625f; /* 0x2310.2 */
    case 0x606400u: return 1.52587890625e-05f; /* 0x6064.0 */
    case 0x606C00u: return 1.52587890625e-05f; /* 0x606C.0 */
    case 0x607A00u: return 1.52587890625e-05f; /* 0x607A.0 */
    case 0x686400u: return 1.52587890625e-05f; /* 0x6864.0 */
    case 0x686C00u: return 1.52587890625e-05f; /* 0x686C.0 */
    case 0x687A00u: return 1.52587890625e-05f; /* 0x687A.0 */
    default: return 1.0f;
    }
}
