/*
 * haac_trace.h - what the trace samples: the telemetry table's signals and the
 * dictionary's scales (docs/trace.md).
 *
 * Generated from firmware/proto/haac_telemetry.toml, firmware/proto/haac.dbc and
 * firmware/proto/haac_od.toml by `make trace` (host/haac/proto/trace.py); do not edit.
 */
#ifndef HAAC_TRACE_GEN_H
#define HAAC_TRACE_GEN_H

#include <stdint.h>
#include "ctrl_backend.h"
#include "gen/haac_telem.h"

/* Telemetry signals 1 .. HAAC_TRACE_TELEM_COUNT: S1, S2, Phat1, Phat2, Phat3, Phat4, Kappa2_1, Kappa2_2, Seq, State, FaultCode, Controller, Numeric, CtrlFlags, RxBadCount. */
#define HAAC_TRACE_TELEM_COUNT 15u
#define HAAC_TRACE_SOURCE_K 0xFFFF0001u

typedef struct {
    uint8_t type;  /* trace_type_t */
    float scale;   /* physical = raw x scale */
} haac_trace_signal_t;

/* Signal k's type and scale at [k - 1]. */
extern const haac_trace_signal_t haac_trace_signals[HAAC_TRACE_TELEM_COUNT];

/* The raw word of telemetry signal k (1..HAAC_TRACE_TELEM_COUNT) of the step with result r
 * and the drive's fields drv (as the telemetry frame would carry it); 0 for another k. */
uint32_t haac_trace_telem(uint32_t k, const ctrl_result_t *r, const haac_telem_drive_t *drv);

/* The scale of the raw value of dictionary source index << 8 | sub (its unit "2^-n ..."), else 1. */
float haac_trace_od_scale(uint32_t source);

#endif /* HAAC_TRACE_GEN_H */
