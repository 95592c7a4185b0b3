/*
 * co_lss.c - LSS slave (CiA 305): the node-ID and the bit rate set over
 * the bus, the node found by its LSS address (0x1018 sub 1-4: vendor,
 * product, revision, serial).
 *
 * Requests on 0x7E5, answers on 0x7E4, 8 data bytes each (others are
 * counted as bad and ignored). Served in every NMT state, and in the
 * LSS-only state of a node without a node-ID. A request the present LSS
 * state does not take (configure in waiting, fastscan in configuration, ...)
 * gets no answer, as CiA 305 has it.
 *
 *   switch state global (0x04)        waiting <-> configuration, no answer;
 *                                     back to waiting with a node-ID
 *                                     configured on a node without one: NMT
 *                                     reset communication with it (boot-up)
 *   switch state selective (0x40-43)  waiting: the four parts in order; the
 *                                     node whose address they are answers
 *                                     0x44 and is in configuration
 *   configure node-ID (0x11)          1..127 or 0xFF; pending until NMT reset
 *                                     communication (or the above)
 *   configure bit timing (0x13)       table 0 (CiA 305's), the rates the
 *                                     application takes (co_lss_ops_t); in
 *                                     force after the next reset
 *   activate bit timing (0x15)        accepted, no action: the drive changes
 *                                     its rate at a reset only
 *   store configuration (0x17)        the pending node-ID and bit rate, by
 *                                     the application
 *   inquire (0x5A-0x5E)               vendor, product, revision, serial, the
 *                                     active node-ID
 *   identify remote slave (0x46-4B)   any state: the node in the ranges
 *                                     answers 0x4F
 *   identify non-configured (0x4C)    any state: a node without a node-ID
 *                                     answers 0x50
 *   fastscan (0x51)                   waiting, no node-ID: bit by bit, as
 *                                     CiA 305 describes; the node found is
 *                                     in configuration
 */
#include <string.h>
#include "co_int.h"

#define LSS_WAITING 0u
#define LSS_CONFIGURATION 1u

#define CS_SWITCH_GLOBAL 0x04u
#define CS_CONFIGURE_NODE_ID 0x11u
#define CS_CONFIGURE_BIT_TIMING 0x13u
#define CS_ACTIVATE_BIT_TIMING 0x15u
#define CS_STORE 0x17u
#define CS_SELECT_VENDOR 0x40u
#define CS_SELECT_SERIAL 0x43u
#define CS_SELECT_ANSWER 0x44u
#define CS_IDENTIFY_VENDOR 0x46u
#define CS_IDENTIFY_SERIAL_HIGH 0x4Bu
#define CS_IDENTIFY_NON_CONFIGURED 0x4Cu
#define CS_IDENTIFY_SLAVE 0x4Fu
#define CS_NON_CONFIGURED_SLAVE 0x50u
#define CS_FASTSCAN 0x51u
#define CS_INQUIRE_VENDOR 0x5Au
#define CS_INQUIRE_SERIAL 0x5Du
#define CS_INQUIRE_NODE_ID 0x5Eu

#define FASTSCAN_CONFIRM 0x80u

/* kbit/s of CiA 305's bit timing table (index 5 is reserved, 9 automatic). */
static const uint16_t lss_kbit[9] = {1000u, 800u, 500u, 250u, 125u, 0u, 50u, 20u, 10u};

void co_node_lss(co_node_t *n, const co_lss_ops_t *ops, void *user)
{
    if (n != NULL) {
        n->lss.ops = ops;
        n->lss.user = user;
    }
}

void co_lss_init(co_node_t *n)
{
    memset(&n->lss, 0, sizeof n->lss);
    n->lss.pending = n->node_id;
}

/* Part 0..3 of the LSS address (0x1018 sub 1..4). */
static uint32_t address(co_node_t *n, uint8_t part)
{
    uint8_t buf[CO_OD_MAX_SIZE];
    uint8_t len = 0u;

    if (co_node_read(n, HAAC_OD_IDENTITY, (uint8_t)(part + 1u), buf, &len) != CO_ABORT_NONE || len != 4u) {
        return 0u;
    }
    return co_get_u32(buf);
}

static int unconfigured(const co_node_t *n)
{
    return n->node_id == CO_NODE_ID_UNCONFIGURED && n->lss.pending == CO_NODE_ID_UNCONFIGURED;
}

static void respond(co_node_t *n, uint8_t cs, uint8_t b1, uint32_t u32, int with_u32)
{
    uint8_t d[8];

    memset(d, 0, sizeof d);
    d[0] = cs;
    if (with_u32) {
        co_put_u32(&d[1], u32);
    } else {
        d[1] = b1;
    }
    co_send(n, CO_LSS_RESPONSE_ID, 8u, d);
}

void co_lss_apply_pending(co_node_t *n)
{
    if (n->lss.pending >= 1u && n->lss.pending <= 127u) {
        n->node_id = n->lss.pending;
    }
}

static void switch_global(co_node_t *n, uint8_t mode)
{
    co_lss_t *l = &n->lss;

    l->selected = 0u;
    if (mode == LSS_CONFIGURATION) {
        l->state = LSS_CONFIGURATION;
    } else if (mode == LSS_WAITING) {
        int assign = l->state == LSS_CONFIGURATION && n->node_id == CO_NODE_ID_UNCONFIGURED &&
                     l->pending != CO_NODE_ID_UNCONFIGURED;
        l->state = LSS_WAITING;
        if (assign) {
            co_lss_apply_pending(n);
            if (n->app.event != NULL) {
                n->app.event(n->app.user, CO_EV_RESET_COMM, 0u);
            }
            co_node_start(n); /* the boot-up of the new node-ID */
        }
    }
}

static void selective(co_node_t *n, uint8_t part, uint32_t value)
{
    co_lss_t *l = &n->lss;

    if (part != l->selected || value != address(n, part)) {
        l->selected = 0u;
        return;
    }
    l->selected++;
    if (part == 3u) {
        l->selected = 0u;
        l->state = LSS_CONFIGURATION;
        respond(n, CS_SELECT_ANSWER, 0u, 0u, 0);
    }
}

/* Identify remote slave: vendor, product, revision low/high, serial low/high. */
static void identify_remote(co_node_t *n, uint8_t step, uint32_t value)
{
    co_lss_t *l = &n->lss;
    int ok;

    if (step != l->remote) {
        l->remote = 0u;
        return;
    }
    switch (step) {
    case 0u: ok = value == address(n, 0u); break;
    case 1u: ok = value == address(n, 1u); break;
    case 2u: l->remote_low = value; ok = 1; break;
    case 3u: ok = l->remote_low <= address(n, 2u) && address(n, 2u) <= value; break;
    case 4u: l->remote_low = value; ok = 1; break;
    default: ok = l->remote_low <= address(n, 3u) && address(n, 3u) <= value; break;
    }
    l->remote = ok ? (uint8_t)(step + 1u) : 0u;
    if (ok && step == 5u) {
        l->remote = 0u;
        respond(n, CS_IDENTIFY_SLAVE, 0u, 0u, 0);
    }
}

static void fastscan(co_node_t *n, const uint8_t *d)
{
    co_lss_t *l = &n->lss;
    uint32_t id = co_get_u32(&d[1]);
    uint8_t bit = d[5];
    uint8_t sub = d[6];
    uint8_t next = d[7];

    if (!unconfigured(n) || (bit > 31u && bit != FASTSCAN_CONFIRM) || sub > 3u || next > 3u) {
        return;
    }
    if (bit == FASTSCAN_CONFIRM) {
        l->fs_pos = 0u; /* a new scan: every non-configured node answers */
    } else {
        uint32_t mask = 0xFFFFFFFFu << bit;
        if (l->fs_pos != sub || (address(n, sub) & mask) != (id & mask)) {
            return;
        }
        l->fs_pos = next;
        if (bit == 0u && next < sub) {
            l->state = LSS_CONFIGURATION; /* the whole address matched */
        }
    }
    respond(n, CS_IDENTIFY_SLAVE, 0u, 0u, 0);
}

static void configure(co_node_t *n, const uint8_t *d)
{
    co_lss_t *l = &n->lss;
    const co_lss_ops_t *ops = l->ops;
    uint8_t err = 0u;

    switch (d[0]) {
    case CS_CONFIGURE_NODE_ID:
        if ((d[1] >= 1u && d[1] <= 127u) || d[1] == CO_NODE_ID_UNCONFIGURED) {
            l->pending = d[1];
            if (ops != NULL && ops->pending != NULL) {
                ops->pending(l->user, l->pending, l->kbit);
            }
        } else {
            err = 1u; /* node-ID out of range */
        }
        respond(n, CS_CONFIGURE_NODE_ID, err, 0u, 0);
        break;
    case CS_CONFIGURE_BIT_TIMING:
        if (d[1] == 0u && d[2] < sizeof lss_kbit / sizeof lss_kbit[0] && lss_kbit[d[2]] != 0u && ops != NULL &&
            ops->bit_rate_ok != NULL && ops->bit_rate_ok(l->user, lss_kbit[d[2]])) {
            l->kbit = lss_kbit[d[2]];
            if (ops->pending != NULL) {
                ops->pending(l->user, l->pending, l->kbit);
            }
        } else {
            err = 1u; /* bit timing not supported */
        }
        respond(n, CS_CONFIGURE_BIT_TIMING, err, 0u, 0);
        break;
    case CS_ACTIVATE_BIT_TIMING:
        break; /* the rate changes at the next reset (docs/canopen.md, "LSS") */
    case CS_STORE:
        err = ops != NULL && ops->store != NULL ? ops->store(l->user, l->pending, l->kbit) : 1u;
        respond(n, CS_STORE, err, 0u, 0);
        break;
    case CS_INQUIRE_NODE_ID:
        respond(n, CS_INQUIRE_NODE_ID, n->node_id, 0u, 0);
        break;
    default:
        if (d[0] >= CS_INQUIRE_VENDOR && d[0] <= CS_INQUIRE_SERIAL) {
            respond(n, d[0], 0u, address(n, (uint8_t)(d[0] - CS_INQUIRE_VENDOR)), 1);
        }
        break;
    }
}

void co_lss_rx(co_node_t *n, const hal_can_frame_t *f)
{
    const uint8_t *d = f->data;
    uint8_t cs = d[0];

    if (f->dlc != 8u) {
        n->stats.rx_bad++;
        return;
    }
    n->stats.lss_frames++;
    if (cs == CS_SWITCH_GLOBAL) {
        switch_global(n, d[1]);
    } else if (cs >= CS_IDENTIFY_VENDOR && cs <= CS_IDENTIFY_SERIAL_HIGH) {
        identify_remote(n, (uint8_t)(cs - CS_IDENTIFY_VENDOR), co_get_u32(&d[1]));
    } else if (cs == CS_IDENTIFY_NON_CONFIGURED) {
        if (unconfigured(n)) {
            respond(n, CS_NON_CONFIGURED_SLAVE, 0u, 0u, 0);
        }
    } else if (n->lss.state == LSS_WAITING) {
        if (cs >= CS_SELECT_VENDOR && cs <= CS_SELECT_SERIAL) {
            selective(n, (uint8_t)(cs - CS_SELECT_VENDOR), co_get_u32(&d[1]));
        } else if (cs == CS_FASTSCAN) {
            fastscan(n, d);
        }
    } else {
        configure(n, d);
    }
}
