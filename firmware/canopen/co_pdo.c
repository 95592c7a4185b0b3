/*
 * co_pdo.c - process data objects and the SYNC consumer (CiA 301 sections
 * 7.2.2, 7.2.5).
 *
 * RPDO: a frame on the PDO's COB-ID, in operational, is written into the
 * mapped objects (the dictionary's checks and the application's hooks, as
 * any writer): at once for transmission types 254/255, at the next SYNC
 * for 0..240 (the last frame before the SYNC counts). A frame shorter than
 * the mapping is dropped (EMCY 0x8210), a longer one is used (0x8220); one
 * EMCY until a frame of the right length comes.
 *
 * TPDO: 1..240 every n-th SYNC (from the SYNC start value on, when the
 * SYNC carries a counter); 0 at the SYNC after a change of the mapped
 * values; 254/255 on a change of the mapped values, and every event timer
 * period if set, never closer than the inhibit time; once on entering
 * operational. Samples are taken when the frame is built.
 *
 * Configuration (what a master writes over SDO, canopen's PdoMap.save for
 * instance): the COB-ID's bits 0-10 change only while the PDO is invalid
 * (bit 31); the mapping only while invalid, sub 0 first to 0, the entries,
 * then sub 0 = count, which checks every entry (exists, mappable this way,
 * its full length, at most 64 bits). A valid COB-ID may not be one another
 * object of the node uses the same way (TPDO, EMCY sent; RPDO, SYNC
 * received). Inhibit time and SYNC start value
 * change only while invalid. A PDO whose configuration is inconsistent
 * stays off.
 *
 * SYNC: on COB-ID 0x1005, DLC 0, or 1 with the counter when 0x1019 > 1
 * (else ignored, and one EMCY 0x8240 until a SYNC of the right length);
 * processed in operational only.
 */
#include <string.h>
#include "co_int.h"

#define TYPE_SYNC_MAX 240u
#define TYPE_EVENT_MFR 254u
#define TYPE_EVENT 255u

static uint32_t cob_of(const co_node_t *n, int tx, uint8_t i)
{
    return tx ? n->ram.tpdo_comm[i].cob_id : n->ram.rpdo_comm[i].cob_id;
}

static uint8_t type_of(const co_node_t *n, int tx, uint8_t i)
{
    return tx ? n->ram.tpdo_comm[i].type : n->ram.rpdo_comm[i].type;
}

static uint8_t map_count(const co_node_t *n, int tx, uint8_t i)
{
    return tx ? n->ram.tpdo_map[i].count : n->ram.rpdo_map[i].count;
}

static const uint32_t *map_values(const co_node_t *n, int tx, uint8_t i)
{
    return tx ? n->ram.tpdo_map[i].value : n->ram.rpdo_map[i].value;
}

/* The entry a mapping value names, or NULL with the abort code. */
static const co_od_entry_t *resolve(const co_node_t *n, int tx, uint32_t value, uint32_t *abort)
{
    const co_od_entry_t *e = co_od_find(n->od.def, (uint16_t)(value >> 16), (uint8_t)(value >> 8), abort);
    uint8_t bits = (uint8_t)value;

    if (e == NULL || (e->flags & (tx ? CO_F_TPDO : CO_F_RPDO)) == 0u || e->loc != CO_LOC_RAM ||
        bits != (uint8_t)(e->size * 8u)) {
        *abort = CO_ABORT_NO_MAP;
        return NULL;
    }
    return e;
}

static void configure(co_node_t *n, int tx, uint8_t i)
{
    co_pdo_t *p = tx ? &n->tpdo[i] : &n->rpdo[i];
    uint8_t count = map_count(n, tx, i);
    const uint32_t *value = map_values(n, tx, i);
    uint32_t abort;
    uint8_t k;
    uint32_t bytes = 0u;

    memset(p, 0, sizeof *p);
    if ((cob_of(n, tx, i) & CO_COB_INVALID) != 0u || count > CO_PDO_MAX_MAPPED) {
        return;
    }
    for (k = 0u; k < count; k++) {
        const co_od_entry_t *e = resolve(n, tx, value[k], &abort);
        if (e == NULL) {
            return;
        }
        p->map[k] = e;
        bytes += e->size;
    }
    if (bytes > 8u) {
        return;
    }
    p->n_mapped = count;
    p->bytes = (uint8_t)bytes;
    p->valid = 1u;
}

void co_pdo_configure_all(co_node_t *n)
{
    uint8_t i;
    for (i = 0u; i < CO_RPDO_COUNT; i++) {
        configure(n, 0, i);
    }
    for (i = 0u; i < CO_TPDO_COUNT; i++) {
        configure(n, 1, i);
    }
}

/* Check a mapping as sub 0 = count would make it. */
static uint32_t check_mapping(const co_node_t *n, int tx, uint8_t i, uint8_t count)
{
    const uint32_t *value = map_values(n, tx, i);
    uint32_t bits = 0u;
    uint32_t abort = CO_ABORT_NONE;
    uint8_t k;

    if (count > CO_PDO_MAX_MAPPED) {
        return CO_ABORT_MAP_LEN;
    }
    for (k = 0u; k < count; k++) {
        if (resolve(n, tx, value[k], &abort) == NULL) {
            return abort;
        }
        bits += value[k] & 0xFFu;
    }
    return bits > 64u ? CO_ABORT_MAP_LEN : CO_ABORT_NONE;
}

uint32_t co_pdo_check(co_node_t *n, const co_od_entry_t *e, const uint8_t *buf)
{
    int tx = e->index >= 0x1800u;
    int is_map = (e->index & 0x0200u) != 0u; /* 0x16xx, 0x1Axx */
    uint8_t i = (uint8_t)(e->index & 0x1FFu);
    uint32_t cob;
    int invalid;

    if (i >= (tx ? CO_TPDO_COUNT : CO_RPDO_COUNT)) {
        return CO_ABORT_NO_OBJECT;
    }
    cob = cob_of(n, tx, i);
    invalid = (cob & CO_COB_INVALID) != 0u;
    if (is_map) {
        if (!invalid) {
            return CO_ABORT_ACCESS; /* mapping changes only while the PDO is invalid */
        }
        if (e->sub == 0u) {
            return buf[0] == 0u ? CO_ABORT_NONE : check_mapping(n, tx, i, buf[0]);
        }
        if (map_count(n, tx, i) != 0u) {
            return CO_ABORT_ACCESS; /* sub 0 must be 0 while the entries change */
        }
        {
            uint32_t v = co_get_u32(buf);
            uint32_t abort = CO_ABORT_NONE;
            return (v == 0u || resolve(n, tx, v, &abort) != NULL) ? CO_ABORT_NONE : abort;
        }
    }
    switch (e->sub) {
    case 1u: {
        uint32_t v = co_get_u32(buf);
        if ((v & CO_COB_EXTENDED) != 0u || (v & 0x1FFFF800u) != 0u) {
            return CO_ABORT_VALUE;
        }
        if ((v & CO_COB_INVALID) == 0u) {
            if (!invalid && (v & CO_COB_ID_MASK) != (cob & CO_COB_ID_MASK)) {
                return CO_ABORT_VALUE; /* the id changes only while invalid */
            }
            if (co_id_restricted(v & CO_COB_ID_MASK) ||
                co_cob_taken(n, v, (uint8_t)((tx ? CO_USER_TPDO : CO_USER_RPDO) + i))) {
                return CO_ABORT_VALUE;
            }
            if (check_mapping(n, tx, i, map_count(n, tx, i)) != CO_ABORT_NONE) {
                return CO_ABORT_INCOMPATIBLE;
            }
        }
        return CO_ABORT_NONE;
    }
    case 2u:
        if (buf[0] > TYPE_SYNC_MAX && buf[0] != TYPE_EVENT_MFR && buf[0] != TYPE_EVENT) {
            return CO_ABORT_VALUE; /* 241..253: reserved, or remote-request only */
        }
        return CO_ABORT_NONE;
    case 3u:
    case 6u:
        if (e->sub == 6u && buf[0] > TYPE_SYNC_MAX) {
            return CO_ABORT_VALUE;
        }
        return invalid ? CO_ABORT_NONE : CO_ABORT_VALUE; /* only while invalid */
    default:
        return CO_ABORT_NONE;
    }
}

void co_pdo_after_write(co_node_t *n, const co_od_entry_t *e)
{
    int tx = e->index >= 0x1800u;
    uint8_t i = (uint8_t)(e->index & 0x1FFu);

    configure(n, tx, i);
    if (tx && n->nmt == CO_NMT_OPERATIONAL) {
        n->tpdo[i].sent = 0u; /* a new configuration goes out once (event-driven) */
    }
}

/* Write the mapped objects from data (at least p->bytes). */
static void apply(co_node_t *n, co_pdo_t *p, const uint8_t *data)
{
    uint8_t k;
    uint8_t at = 0u;

    for (k = 0u; k < p->n_mapped; k++) {
        const co_od_entry_t *e = p->map[k];
        const uint8_t *v = &data[at];
        at = (uint8_t)(at + e->size);
        if (co_od_check(n->od.def, e, v, e->size) != CO_ABORT_NONE) {
            continue;
        }
        if ((e->flags & CO_F_HOOK) != 0u && n->app.write(n->app.user, e, v, e->size) != CO_ABORT_NONE) {
            continue;
        }
        co_od_put(&n->od, e, v, e->size);
    }
}

int co_pdo_rx(co_node_t *n, const hal_can_frame_t *f)
{
    uint8_t i;

    for (i = 0u; i < CO_RPDO_COUNT; i++) {
        co_pdo_t *p = &n->rpdo[i];
        if (!p->valid || f->id != (n->ram.rpdo_comm[i].cob_id & CO_COB_ID_MASK)) {
            continue;
        }
        if (n->nmt != CO_NMT_OPERATIONAL) {
            n->stats.rx_ignored++;
            return 1;
        }
        if (f->dlc != p->bytes) {
            if (!p->bad) {
                uint8_t mfr[5] = {0u, 0u, 0u, 0u, 0u};
                mfr[0] = (uint8_t)(i + 1u);
                mfr[1] = f->dlc;
                p->bad = 1u;
                co_node_emcy(n, f->dlc < p->bytes ? CO_EMCY_PDO_LENGTH : CO_EMCY_PDO_LONG, CO_ERR_REG_COMM, mfr);
                if (n->app.event != NULL) {
                    n->app.event(n->app.user, CO_EV_RPDO_BAD, (uint32_t)i + 1u);
                }
            }
            if (f->dlc < p->bytes) {
                n->stats.rx_bad++;
                return 1;
            }
        } else if (p->bad) {
            p->bad = 0u;
            co_node_emcy_clear(n, CO_ERR_REG_COMM);
        }
        if (n->ram.rpdo_comm[i].type <= TYPE_SYNC_MAX) {
            memcpy(p->buf, f->data, p->bytes);
            p->pending = 1u;
        } else {
            apply(n, p, f->data);
        }
        return 1;
    }
    return 0;
}

/* Build a TPDO's frame data from the mapped objects. */
static void sample(co_node_t *n, const co_pdo_t *p, uint8_t *data)
{
    uint8_t k;
    uint8_t at = 0u;

    memset(data, 0, 8u);
    for (k = 0u; k < p->n_mapped; k++) {
        uint8_t v[CO_OD_MAX_SIZE];
        uint8_t len = co_od_get(&n->od, p->map[k], v);
        memcpy(&data[at], v, len);
        at = (uint8_t)(at + p->map[k]->size);
    }
}

static void transmit(co_node_t *n, uint8_t i, const uint8_t *data)
{
    co_pdo_t *p = &n->tpdo[i];

    co_send(n, n->ram.tpdo_comm[i].cob_id, p->bytes, data);
    memcpy(p->last, data, 8u);
    p->sent = 1u;
    p->event = 0u;
    p->since_us = 0u;
}

void co_sync_rx(co_node_t *n, const hal_can_frame_t *f)
{
    uint8_t overflow = n->ram.sync_overflow;
    uint8_t counter = 0u;
    uint32_t cycles = 1u;
    uint8_t i;

    if (n->nmt != CO_NMT_OPERATIONAL) {
        n->stats.rx_ignored++;
        return;
    }
    if (f->dlc != (overflow >= 2u ? 1u : 0u)) {
        n->stats.rx_bad++;
        if (!n->sync_bad) { /* one EMCY until a SYNC of the right length */
            n->sync_bad = 1u;
            co_node_emcy(n, CO_EMCY_SYNC_LENGTH, CO_ERR_REG_COMM, NULL);
        }
        return;
    }
    n->sync_bad = 0u;
    if (overflow >= 2u) {
        counter = f->data[0];
        if (counter < 1u || counter > overflow) {
            n->stats.rx_bad++;
            return;
        }
        if (n->sync_last != 0u) {
            cycles = ((uint32_t)counter + overflow - n->sync_last - 1u) % overflow + 1u;
        }
        n->sync_last = counter;
    }
    n->stats.sync_count++;
    n->stats.sync_lost += cycles - 1u;
    for (i = 0u; i < CO_RPDO_COUNT; i++) {
        co_pdo_t *p = &n->rpdo[i];
        if (p->valid && p->pending) {
            p->pending = 0u;
            apply(n, p, p->buf);
        }
    }
    if (n->app.sync != NULL) {
        n->app.sync(n->app.user, cycles, counter);
    }
    for (i = 0u; i < CO_TPDO_COUNT; i++) {
        co_pdo_t *p = &n->tpdo[i];
        uint8_t type = type_of(n, 1, i);
        uint8_t data[8];

        if (!p->valid || type > TYPE_SYNC_MAX) {
            continue;
        }
        if (type == 0u) {
            sample(n, p, data);
            if (!p->sent || p->event || memcmp(data, p->last, 8u) != 0) {
                transmit(n, i, data);
            }
            continue;
        }
        if (!p->started) {
            uint8_t start = n->ram.tpdo_comm[i].sync_start;
            if (overflow >= 2u && start != 0u && counter != start) {
                continue;
            }
            p->started = 1u;
            p->sync_count = (uint8_t)(type - 1u); /* the first SYNC sends */
        }
        if (++p->sync_count >= type) {
            p->sync_count = 0u;
            sample(n, p, data);
            transmit(n, i, data);
        }
    }
}

void co_pdo_enter_op(co_node_t *n)
{
    uint8_t i;

    for (i = 0u; i < CO_RPDO_COUNT; i++) {
        n->rpdo[i].pending = 0u;
    }
    for (i = 0u; i < CO_TPDO_COUNT; i++) {
        n->tpdo[i].sent = 0u;
        n->tpdo[i].started = 0u;
        n->tpdo[i].since_us = UINT32_MAX / 2u;
    }
    n->sync_last = 0u;
}

void co_pdo_tick(co_node_t *n, uint32_t elapsed_us)
{
    uint8_t i;

    for (i = 0u; i < CO_TPDO_COUNT; i++) {
        if (n->tpdo[i].since_us < UINT32_MAX / 2u) {
            n->tpdo[i].since_us += elapsed_us;
        }
    }
}

void co_pdo_events(co_node_t *n)
{
    uint8_t i;

    if (n->nmt != CO_NMT_OPERATIONAL) {
        return;
    }
    for (i = 0u; i < CO_TPDO_COUNT; i++) {
        co_pdo_t *p = &n->tpdo[i];
        uint8_t type = type_of(n, 1, i);
        uint32_t inhibit_us = (uint32_t)n->ram.tpdo_comm[i].inhibit_100us * 100u;
        uint32_t event_us = (uint32_t)n->ram.tpdo_comm[i].event_ms * 1000u;
        uint8_t data[8];

        if (!p->valid || type < TYPE_EVENT_MFR) {
            continue;
        }
        sample(n, p, data);
        if (p->sent && memcmp(data, p->last, 8u) == 0 && !(event_us != 0u && p->since_us >= event_us)) {
            continue;
        }
        if (p->sent && p->since_us < inhibit_us) {
            continue; /* sent when the inhibit time is over (a later check) */
        }
        transmit(n, i, data);
    }
}

void co_pdo_send_now(co_node_t *n, uint16_t index)
{
    uint8_t i;
    uint8_t k;

    if (n->nmt != CO_NMT_OPERATIONAL) {
        return;
    }
    for (i = 0u; i < CO_TPDO_COUNT; i++) {
        co_pdo_t *p = &n->tpdo[i];
        uint8_t data[8];

        for (k = 0u; p->valid && k < p->n_mapped && p->map[k]->index != index; k++) {
        }
        if (p->valid && k < p->n_mapped) {
            sample(n, p, data);
            transmit(n, i, data);
        }
    }
}
