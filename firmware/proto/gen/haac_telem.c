/*
 * haac_telem.c - the telemetry send list (see haac_telem.h).
 *
 * Generated from firmware/proto/haac_telemetry.toml and firmware/proto/haac.dbc by
 * `make gen` (host/haac/proto/telemetry.py); do not edit.
 */
#include <string.h>
#include "haac_telem.h"
#include "haac_can.h"

const haac_telem_frame_t haac_telem_frames[HAAC_TELEM_FRAME_COUNT] = {
    {HAAC_CAN_TELEM_S_FRAME_ID, HAAC_CAN_TELEM_S_LENGTH}, /* TelemS */
    {HAAC_CAN_TELEM_PHAT_A_FRAME_ID, HAAC_CAN_TELEM_PHAT_A_LENGTH}, /* TelemPhatA */
    {HAAC_CAN_TELEM_PHAT_B_FRAME_ID, HAAC_CAN_TELEM_PHAT_B_LENGTH}, /* TelemPhatB */
    {HAAC_CAN_TELEM_KAPPA2_FRAME_ID, HAAC_CAN_TELEM_KAPPA2_LENGTH}, /* TelemKappa2 */
    {HAAC_CAN_TELEM_STATUS_FRAME_ID, HAAC_CAN_TELEM_STATUS_LENGTH}, /* TelemStatus */
};

static uint8_t pack_telem_s(const ctrl_result_t *r, const haac_telem_drive_t *drv, uint8_t *data)
{
    struct haac_can_telem_s_t m;

    memset(&m, 0, sizeof m);
    m.s1 = r->s[0];
#if HAAC_MAX_JOINTS > 1
    m.s2 = r->s[1];
#endif
    (void)drv;
    (void)haac_can_telem_s_pack(data, &m, HAAC_CAN_TELEM_S_LENGTH);
    return HAAC_CAN_TELEM_S_LENGTH;
}

static int unpack_telem_s(const uint8_t *data, uint8_t len, ctrl_result_t *r, haac_telem_drive_t *drv)
{
    struct haac_can_telem_s_t m;

    if (len != HAAC_CAN_TELEM_S_LENGTH || haac_can_telem_s_unpack(&m, data, len) != 0) {
        return -1;
    }
    r->s[0] = m.s1;
#if HAAC_MAX_JOINTS > 1
    r->s[1] = m.s2;
#endif
    (void)drv;
    return 0;
}

static uint8_t pack_telem_phat_a(const ctrl_result_t *r, const haac_telem_drive_t *drv, uint8_t *data)
{
    struct haac_can_telem_phat_a_t m;

    memset(&m, 0, sizeof m);
    m.phat1 = r->p_hat[0];
#if HAAC_MAX_PARAMS > 1
    m.phat2 = r->p_hat[1];
#endif
    (void)drv;
    (void)haac_can_telem_phat_a_pack(data, &m, HAAC_CAN_TELEM_PHAT_A_LENGTH);
    return HAAC_CAN_TELEM_PHAT_A_LENGTH;
}

static int unpack_telem_phat_a(const uint8_t *data, uint8_t len, ctrl_result_t *r, haac_telem_drive_t *drv)
{
    struct haac_can_telem_phat_a_t m;

    if (len != HAAC_CAN_TELEM_PHAT_A_LENGTH || haac_can_telem_phat_a_unpack(&m, data, len) != 0) {
        return -1;
    }
    r->p_hat[0] = m.phat1;
#if HAAC_MAX_PARAMS > 1
    r->p_hat[1] = m.phat2;
#endif
    (void)drv;
    return 0;
}

static uint8_t pack_telem_phat_b(const ctrl_result_t *r, const haac_telem_drive_t *drv, uint8_t *data)
{
    struct haac_can_telem_phat_b_t m;

    memset(&m, 0, sizeof m);
#if HAAC_MAX_PARAMS > 2
    m.phat3 = r->p_hat[2];
#endif
#if HAAC_MAX_PARAMS > 3
    m.phat4 = r->p_hat[3];
#endif
    (void)drv;
    (void)haac_can_telem_phat_b_pack(data, &m, HAAC_CAN_TELEM_PHAT_B_LENGTH);
    return HAAC_CAN_TELEM_PHAT_B_LENGTH;
}

static int unpack_telem_phat_b(const uint8_t *data, uint8_t len, ctrl_result_t *r, haac_telem_drive_t *drv)
{
    struct haac_can_telem_phat_b_t m;

    if (len != HAAC_CAN_TELEM_PHAT_B_LENGTH || haac_can_telem_phat_b_unpack(&m, data, len) != 0) {
        return -1;
    }
#if HAAC_MAX_PARAMS > 2
    r->p_hat[2] = m.phat3;
#endif
#if HAAC_MAX_PARAMS > 3
    r->p_hat[3] = m.phat4;
#endif
    (void)drv;
    return 0;
}

static uint8_t pack_telem_kappa2(const ctrl_result_t *r, const haac_telem_drive_t *drv, uint8_t *data)
{
    struct haac_can_telem_kappa2_t m;

    memset(&m, 0, sizeof m);
    m.kappa2_1 = r->kappa2[0];
#if HAAC_MAX_JOINTS > 1
    m.kappa2_2 = r->kappa2[1];
#endif
    (void)drv;
    (void)haac_can_telem_kappa2_pack(data, &m, HAAC_CAN_TELEM_KAPPA2_LENGTH);
    return HAAC_CAN_TELEM_KAPPA2_LENGTH;
}

static int unpack_telem_kappa2(const uint8_t *data, uint8_t len, ctrl_result_t *r, haac_telem_drive_t *drv)
{
    struct haac_can_telem_kappa2_t m;

    if (len != HAAC_CAN_TELEM_KAPPA2_LENGTH || haac_can_telem_kappa2_unpack(&m, data, len) != 0) {
        return -1;
    }
    r->kappa2[0] = m.kappa2_1;
#if HAAC_MAX_JOINTS > 1
    r->kappa2[1] = m.kappa2_2;
#endif
    (void)drv;
    return 0;
}

static uint8_t pack_telem_status(const ctrl_result_t *r, const haac_telem_drive_t *drv, uint8_t *data)
{
    struct haac_can_telem_status_t m;

    memset(&m, 0, sizeof m);
    m.seq = (uint8_t)drv->seq;
    m.state = (uint8_t)drv->state;
    m.fault_code = (uint8_t)drv->fault_code;
    m.controller = (uint8_t)drv->controller;
    m.numeric = (uint8_t)drv->numeric;
    m.ctrl_flags = (uint16_t)r->flags;
    m.rx_bad_count = (uint16_t)drv->rx_bad_count;
    (void)haac_can_telem_status_pack(data, &m, HAAC_CAN_TELEM_STATUS_LENGTH);
    return HAAC_CAN_TELEM_STATUS_LENGTH;
}

static int unpack_telem_status(const uint8_t *data, uint8_t len, ctrl_result_t *r, haac_telem_drive_t *drv)
{
    struct haac_can_telem_status_t m;

    if (len != HAAC_CAN_TELEM_STATUS_LENGTH || haac_can_telem_status_unpack(&m, data, len) != 0) {
        return -1;
    }
    drv->seq = m.seq;
    drv->state = m.state;
    drv->fault_code = m.fault_code;
    drv->controller = m.controller;
    drv->numeric = m.numeric;
    r->flags = m.ctrl_flags;
    drv->rx_bad_count = m.rx_bad_count;
    return 0;
}

uint8_t haac_telem_pack(uint32_t i, const ctrl_result_t *r, const haac_telem_drive_t *drv, uint8_t *data)
{
    switch (i) {
    case 0u: return pack_telem_s(r, drv, data);
    case 1u: return pack_telem_phat_a(r, drv, data);
    case 2u: return pack_telem_phat_b(r, drv, data);
    case 3u: return pack_telem_kappa2(r, drv, data);
    case 4u: return pack_telem_status(r, drv, data);
    default: return 0u;
    }
}

int haac_telem_unpack(uint32_t i, const uint8_t *data, uint8_t len, ctrl_result_t *r, haac_telem_drive_t *drv)
{
    switch (i) {
    case 0u: return unpack_telem_s(data, len, r, drv);
    case 1u: return unpack_telem_phat_a(data, len, r, drv);
    case 2u: return unpack_telem_phat_b(data, len, r, drv);
    case 3u: return unpack_telem_kappa2(data, len, r, drv);
    case 4u: return unpack_telem_status(data, len, r, drv);
    default: return -1;
    }
}
