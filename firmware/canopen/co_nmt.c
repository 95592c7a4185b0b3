/*
 * co_nmt.c - NMT slave (CiA 301 section 7.3.2) and error control by
 * heartbeat: the producer (0x1017) and the consumer (0x1016), which is the
 * application's communication watchdog (CO_EV_HB_LOST).
 *
 * Heartbeat consumer: an entry monitors a node once its first heartbeat
 * came (so that a master that is not up yet is no error); after that, no
 * heartbeat within the entry's time is an EMCY 0x8130, the communication
 * bit of the error register and CO_EV_HB_LOST; the next heartbeat ends it.
 * While it lasts the consumer does not time; co_node_hb_rearm (the drive
 * enabled again) starts its time over, to a new loss.
 */
#include <string.h>
#include "co_int.h"

#define HB_OFF 0u
#define HB_WAITING 1u
#define HB_ACTIVE 2u
#define HB_TIMEOUT CO_HB_TIMED_OUT

void co_nmt_set(co_node_t *n, co_nmt_state_t s)
{
    co_nmt_state_t old = n->nmt;

    if (s == old) {
        return;
    }
    if (old == CO_NMT_OPERATIONAL && n->app.event != NULL) {
        n->app.event(n->app.user, CO_EV_NMT, (uint32_t)s); /* still operational: its zero torque goes out */
    }
    n->nmt = s;
    if (s == CO_NMT_OPERATIONAL) {
        co_pdo_enter_op(n);
    }
    if (old != CO_NMT_OPERATIONAL && n->app.event != NULL) {
        n->app.event(n->app.user, CO_EV_NMT, (uint32_t)s);
    }
}

int co_nmt_rx(co_node_t *n, const hal_can_frame_t *f)
{
    uint8_t cs;

    if (f->dlc != 2u) {
        n->stats.rx_bad++;
        return 1;
    }
    if (f->data[1] != 0u && f->data[1] != n->node_id) {
        n->stats.rx_ignored++;
        return 1;
    }
    cs = f->data[0];
    switch (cs) {
    case CO_NMT_CS_START: co_nmt_set(n, CO_NMT_OPERATIONAL); break;
    case CO_NMT_CS_STOP: co_nmt_set(n, CO_NMT_STOPPED); break;
    case CO_NMT_CS_PRE_OP: co_nmt_set(n, CO_NMT_PRE_OPERATIONAL); break;
    case CO_NMT_CS_RESET_NODE:
        if (n->app.event != NULL) {
            n->app.event(n->app.user, CO_EV_RESET_NODE, 0u);
        }
        return 0;
    case CO_NMT_CS_RESET_COMM: {
        haac_od_error_field_t history = n->ram.error_field;
        co_lss_apply_pending(n); /* a node-ID LSS configured is in force from here */
        if (n->app.event != NULL) {
            n->app.event(n->app.user, CO_EV_RESET_COMM, 0u);
        }
        n->ram.error_field = history; /* the errors outlive the reset: 0x1003 (0x1001 at the start) */
        co_node_start(n);
        break;
    }
    default: n->stats.rx_bad++; break;
    }
    return 1;
}

/* ---- heartbeat ---- */

uint32_t co_hb_check(const co_node_t *n, const co_od_entry_t *e, const uint8_t *buf)
{
    uint32_t v;
    uint8_t node;
    uint8_t i;

    if (e->index != HAAC_OD_HB_CONSUMER || e->sub == 0u) {
        return CO_ABORT_NONE; /* the producer time: any value */
    }
    v = co_get_u32(buf);
    node = (uint8_t)(v >> 16);
    if ((v & 0xFF000000u) != 0u || node > 127u) {
        return CO_ABORT_VALUE;
    }
    if (node == 0u || (v & 0xFFFFu) == 0u) {
        return CO_ABORT_NONE; /* an unused entry */
    }
    for (i = 0u; i < CO_HB_CONSUMERS; i++) {
        uint32_t other = n->ram.hb_consumer.value[i];
        if ((uint8_t)(i + 1u) != e->sub && (uint8_t)(other >> 16) == node && (other & 0xFFFFu) != 0u) {
            return CO_ABORT_INCOMPATIBLE; /* one entry per monitored node */
        }
    }
    return CO_ABORT_NONE;
}

void co_hb_configure(co_node_t *n)
{
    uint8_t i;

    for (i = 0u; i < CO_HB_CONSUMERS; i++) {
        uint32_t v = n->ram.hb_consumer.value[i];
        co_hb_consumer_t *c = &n->hb[i];
        uint8_t node = (uint8_t)(v >> 16);
        uint32_t ms = v & 0xFFFFu;

        if (node >= 1u && node <= 127u && ms != 0u) {
            if (c->node != node || c->time_us != ms * 1000u || c->state == HB_OFF) {
                c->state = HB_WAITING;
                c->elapsed_us = 0u;
                c->rearmed = 0u;
            }
            c->node = node;
            c->time_us = ms * 1000u;
        } else {
            c->state = HB_OFF;
            c->node = 0u;
            c->rearmed = 0u;
        }
    }
}

int co_hb_rx(co_node_t *n, const hal_can_frame_t *f)
{
    uint8_t i;
    int seen = 0;

    if (f->id < 0x701u || f->id > 0x77Fu) {
        return 0;
    }
    for (i = 0u; i < CO_HB_CONSUMERS; i++) {
        co_hb_consumer_t *c = &n->hb[i];
        if (c->state == HB_OFF || f->id != 0x700u + c->node) {
            continue;
        }
        seen = 1;
        if (f->dlc != 1u) {
            n->stats.rx_bad++;
            continue;
        }
        c->elapsed_us = 0u;
        c->rearmed = 0u;
        if (c->state == HB_TIMEOUT) {
            c->state = HB_ACTIVE;
            co_emcy_update(n);
            if (n->app.event != NULL) {
                n->app.event(n->app.user, CO_EV_HB_BACK, c->node);
            }
        }
        c->state = HB_ACTIVE;
    }
    return seen;
}

void co_hb_tick(co_node_t *n, uint32_t elapsed_us)
{
    uint8_t i;
    uint32_t period_us = (uint32_t)n->ram.hb_producer_ms * 1000u;

    if (period_us != 0u) {
        n->hb_elapsed_us += elapsed_us;
        if (n->hb_elapsed_us >= period_us) {
            uint8_t state = (uint8_t)n->nmt;
            /* a late tick does not send a burst: the phase restarts */
            n->hb_elapsed_us = n->hb_elapsed_us >= 2u * period_us ? 0u : n->hb_elapsed_us - period_us;
            co_send(n, 0x700u + n->node_id, 1u, &state);
        }
    }
    for (i = 0u; i < CO_HB_CONSUMERS; i++) {
        co_hb_consumer_t *c = &n->hb[i];
        if (c->state != HB_ACTIVE && !(c->state == HB_TIMEOUT && c->rearmed)) {
            continue;
        }
        c->elapsed_us += elapsed_us;
        if (c->elapsed_us >= c->time_us) {
            uint8_t mfr[5] = {0u, 0u, 0u, 0u, 0u};
            c->state = HB_TIMEOUT;
            c->rearmed = 0u;
            mfr[0] = c->node;
            co_emcy_raise(n, CO_EMCY_HEARTBEAT, mfr);
            if (n->app.event != NULL) {
                n->app.event(n->app.user, CO_EV_HB_LOST, c->node);
            }
        }
    }
}

void co_node_hb_rearm(co_node_t *n)
{
    uint8_t i;

    if (n == NULL) {
        return;
    }
    for (i = 0u; i < CO_HB_CONSUMERS; i++) {
        co_hb_consumer_t *c = &n->hb[i];
        if (c->state == HB_TIMEOUT) {
            c->rearmed = 1u;
            c->elapsed_us = 0u;
        }
    }
}
