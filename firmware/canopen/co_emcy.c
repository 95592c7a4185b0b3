/*
 * co_emcy.c - EMCY producer (CiA 301 section 7.2.7): the error register
 * (0x1001), the pre-defined error field (0x1003, newest first), the frame
 * on COB-ID 0x1014 with the inhibit time 0x1015 (one frame waits; a newer
 * one replaces it: the error field keeps every code).
 *
 * Frame: error code (2 bytes), error register, 5 bytes manufacturer data.
 */
#include <string.h>
#include "co_int.h"

static void update_register(co_node_t *n)
{
    n->ram.error_register = n->err_active != 0u ? (uint8_t)(n->err_active | CO_ERR_REG_GENERIC) : 0u;
}

static int may_send(const co_node_t *n)
{
    return (n->nmt == CO_NMT_PRE_OPERATIONAL || n->nmt == CO_NMT_OPERATIONAL) &&
           (n->ram.emcy_cob_id & CO_COB_INVALID) == 0u;
}

static void emit(co_node_t *n, uint16_t code, const uint8_t *mfr)
{
    n->emcy_buf[0] = (uint8_t)code;
    n->emcy_buf[1] = (uint8_t)(code >> 8);
    n->emcy_buf[2] = n->ram.error_register;
    if (mfr != NULL) {
        memcpy(&n->emcy_buf[3], mfr, 5u);
    } else {
        memset(&n->emcy_buf[3], 0, 5u);
    }
    if (!may_send(n)) {
        return;
    }
    n->emcy_pending = 1u;
    co_emcy_tick(n, 0u);
}

void co_emcy_tick(co_node_t *n, uint32_t elapsed_us)
{
    uint32_t inhibit_us = (uint32_t)n->ram.emcy_inhibit_100us * 100u;

    if (n->emcy_since_us < UINT32_MAX - elapsed_us) {
        n->emcy_since_us += elapsed_us;
    }
    if (n->emcy_pending && n->emcy_since_us >= inhibit_us && may_send(n)) {
        n->emcy_pending = 0u;
        n->emcy_since_us = 0u;
        n->stats.emcy_sent++;
        co_send(n, n->ram.emcy_cob_id, 8u, n->emcy_buf);
    }
}

void co_node_emcy(co_node_t *n, uint16_t code, uint8_t reg_bits, const uint8_t *mfr)
{
    haac_od_error_field_t *h;
    uint8_t i;

    if (n == NULL) {
        return;
    }
    h = &n->ram.error_field;
    n->err_active = (uint8_t)(n->err_active | reg_bits | CO_ERR_REG_GENERIC);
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

void co_node_emcy_clear(co_node_t *n, uint8_t reg_bits)
{
    uint8_t before;

    if (n == NULL) {
        return;
    }
    before = n->err_active;
    n->err_active = (uint8_t)(n->err_active & (uint8_t)~reg_bits);
    if ((n->err_active & (uint8_t)~CO_ERR_REG_GENERIC) == 0u) {
        n->err_active = 0u;
    }
    update_register(n);
    if (before != 0u && n->err_active == 0u) {
        emit(n, CO_EMCY_NONE, NULL);
    }
}

void co_emcy_clear_history(co_node_t *n)
{
    memset(n->ram.error_field.value, 0, sizeof n->ram.error_field.value);
    n->ram.error_field.count = 0u;
}

void co_emcy_restart(co_node_t *n)
{
    update_register(n);
}
