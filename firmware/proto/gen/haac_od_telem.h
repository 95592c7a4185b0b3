/*
 * haac_od_telem.h - the dictionary objects that take the step's result (haac_od.toml's
 * `source`): drive_canopen.c's output writes them; tests/unit/test_drive_canopen.c reads the list.
 *
 * Generated from firmware/proto/haac_od.toml and firmware/proto/haac_telemetry.toml by `make gen`
 * (host/haac/proto/trace.py); do not edit.
 */
#ifndef HAAC_OD_TELEM_H
#define HAAC_OD_TELEM_H

#include <stddef.h>
#include <stdint.h>
#include "ctrl_backend.h"
#include "gen/haac_od.h"

#define HAAC_OD_TELEM_COUNT 8u

typedef struct {
    uint16_t index;
    uint8_t sub;
    uint16_t result_offset; /* its value's byte offset in ctrl_result_t */
} haac_od_telem_t;

/* Writes the step's result r into the objects that take it. */
static inline void haac_od_telem_write(haac_od_ram_t *ram, const ctrl_result_t *r)
{
    ram->telem_s.value[0] = r->s[0];
    ram->telem_s.value[1] = r->s[1];
    ram->telem_p_hat.value[0] = r->p_hat[0];
    ram->telem_p_hat.value[1] = r->p_hat[1];
    ram->telem_p_hat.value[2] = r->p_hat[2];
    ram->telem_p_hat.value[3] = r->p_hat[3];
    ram->telem_kappa2.value[0] = r->kappa2[0];
    ram->telem_kappa2.value[1] = r->kappa2[1];
}

/* The HAAC_OD_TELEM_COUNT sub-indices haac_od_telem_write fills. */
static inline const haac_od_telem_t *haac_od_telem_list(void)
{
    static const haac_od_telem_t list[HAAC_OD_TELEM_COUNT] = {
        {0x2320u, 1u, (uint16_t)offsetof(ctrl_result_t, s[0])},
        {0x2320u, 2u, (uint16_t)offsetof(ctrl_result_t, s[1])},
        {0x2321u, 1u, (uint16_t)offsetof(ctrl_result_t, p_hat[0])},
        {0x2321u, 2u, (uint16_t)offsetof(ctrl_result_t, p_hat[1])},
        {0x2321u, 3u, (uint16_t)offsetof(ctrl_result_t, p_hat[2])},
        {0x2321u, 4u, (uint16_t)offsetof(ctrl_result_t, p_hat[3])},
        {0x2322u, 1u, (uint16_t)offsetof(ctrl_result_t, kappa2[0])},
        {0x2322u, 2u, (uint16_t)offsetof(ctrl_result_t, kappa2[1])},
    };
    return list;
}

#endif /* HAAC_OD_TELEM_H */
