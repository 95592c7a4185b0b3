/*
 * co_emcy.c - EMCY producer (CiA 301 section 7.2.7): the error register
 * (0x1001: the application's active bits, and the communication bit while
 * one of the stack's own errors is active), the pre-defined error field
 * (0x1003, newest first), the frame
 * on COB-ID 0x1014 with the inhibit time 0x1015 (up to CO_EMCY_QUEUE
 * frames wait, in order; when full the newest replaces the last one waiting,
 * so the last state always goes out; the error field keeps every code).
 *
 * Frame: error code (2 bytes), error register, 5 bytes manufacturer data.
 */
#include <string.h>
#include "co_int.h"

/* The stack's own communication errors: 1 if one is active. */
static int comm_errors(const co_node_t *n)
{
    uint8_t i;

    if (n->sync_bad) {
        return 1;
    }
    for (i = 0u; i < CO_RPDO_COUNT; i++) {
        if (n->rpdo[i].bad) {
            return 1;
        }
    }
    for (i = 0u; i < CO_HB_CONSUMERS; i++) {
        if (n->hb[i].state == CO_HB_TIMED_OUT) {
            return 1;
        }
    }
    return 0;
}

static void update_register(co_node_t *n)
{
    uint8_t bits = (uint8_t)(n->err_app | (comm_errors(n) ? CO_ERR_REG_COMM : 0u));

    n->ram.error_register = bits != 0u ? (uint8_t)(bits | CO_ERR_REG_GENERIC) : 0u;
}

static int may_send(const co_node_t *n)
{
    return (n->nmt == CO_NMT_PRE_OPERATIONAL || n->nmt == CO_NMT_OPERATIONAL) &&
           (n->ram.emcy_cob_id & CO_COB_INVALID) == 0u;
}

static void emit(co_node_t *n, uint16_t code, const uint8_t *mfr)
{
    uint8_t *b;

    if (!may_send(n)) {
        return;
    }
    if (n->emcy_queued < CO_EMCY_QUEUE) {
        n->emcy_queued++;
    } else {
        n->stats.emcy_merged++;
    }
    b = n->emcy_buf[n->emcy_queued - 1u];
    b[0] = (uint8_t)code;
    b[1] = (uint8_t)(code >> 8);
    b[2] = n->ram.error_register;
    if (mfr != NULL) {
        memcpy(&b[3], mfr, 5u);
    } else {
        memset(&b[3], 0, 5u);
    }
    co_emcy_tick(n, 0u);
}

void co_emcy_tick(co_node_t *n, uint32_t elapsed_us)
{
    uint32_t inhibit_us = (uint32_t)n->ram.emcy_inhibit_100us * 100u;

    if (n->emcy_since_us < UINT32_MAX - elapsed_us) {
        n->emcy_since_us += elapsed_us;
    }
    if (n->emcy_queued != 0u && n->emcy_since_us >= inhibit_us && may_send(n)) {
        uint8_t frame[8];
        memcpy(frame, n->emcy_buf[0], sizeof frame);
        n->emcy_queued--;
        memmove(n->emcy_buf[0], n->emcy_buf[1], (size_t)n->emcy_queued * sizeof n->emcy_buf[0]);
        n->emcy_since_us = 0u;
        n->stats.emcy_sent++;
        co_send(n, n->ram.emcy_cob_id, 8u, frame);
    }
}

/* The code into 0x1003 and the frame on its way. */
static void record(co_node_t *n, uint16_t code, const uint8_t *mfr)
{
    haac_od_error_field_t *h = &n->ram.error_field;
    uint8_t i;

    update_register(n);
    for (i = (uint8_t)(sizeof h->value / sizeof h->value[0] - 1u); i > 0u; i--) {
        h->value[i] = h->value[i - 1u];
    }
    h->value[0] = (uint32_t)code | (mfr != NULL ? ((uint32_t)mfr[0] | ((uint32_t)mfr[1] << 8)) << 16 : 0u);
    if (h->count < sizeof h->value / sizeof h->value[0]) {
        h->count++;
    }
    emit(n, code, mfr);
}

void co_node_emcy(co_node_t *n, uint16_t code, uint8_t reg_bits, const uint8_t *mfr)
{
    if (n == NULL) {
        return;
    }
    n->err_app = (uint8_t)(n->err_app | reg_bits | CO_ERR_REG_GENERIC);
    record(n, code, mfr);
}

void co_emcy_raise(co_node_t *n, uint16_t code, const uint8_t *mfr)
{
    record(n, code, mfr);
}

void co_emcy_update(co_node_t *n)
{
    uint8_t before = n->ram.error_register;

    update_register(n);
    if (before != 0u && n->ram.error_register == 0u) {
        emit(n, CO_EMCY_NONE, NULL);
    }
}

void co_node_emcy_clear(co_node_t *n, uint8_t reg_bits)
{
    if (n == NULL) {
        return;
    }
    n->err_app = (uint8_t)(n->err_app & (uint8_t)~reg_bits);
    if ((n->err_app & (uint8_t)~CO_ERR_REG_GENERIC) == 0u) {
        n->err_app = 0u;
    }
    co_emcy_update(n);
}

void co_emcy_clear_history(co_node_t *n)
{
    memset(n->ram.error_field.value, 0, sizeof n->ram.error_field.value);
    n->ram.error_field.count = 0u;
}

void co_emcy_restart(co_node_t *n)
{
    n->sync_bad = 0u; /* ends with the restart, as the RPDOs' and consumers' errors with their configuration */
    update_register(n);
}
