/*
 * co_node.c - the node: life cycle, frame dispatch, the object access path
 * shared by SDO, the application and the store, the checks of the
 * communication objects (see co_node.h).
 */
#include <stddef.h>
#include <string.h>
#include "co_int.h"

void co_send(co_node_t *n, uint32_t id, uint8_t dlc, const uint8_t *data)
{
    hal_can_frame_t f;

    f.id = id & CO_COB_ID_MASK;
    f.dlc = dlc;
    memset(f.data, 0, sizeof f.data);
    if (dlc > 0u) {
        memcpy(f.data, data, dlc);
    }
    n->stats.tx_frames++;
    n->app.send(n->app.user, &f);
}

int co_id_restricted(uint32_t id)
{
    /* CiA 301 table 29: NMT and 0x001-0x07F, 0x101-0x180, SDO, LSS and
     * NMT error control */
    return id <= 0x07Fu || (id >= 0x101u && id <= 0x180u) ||
           (id >= 0x581u && id <= 0x5FFu) || (id >= 0x601u && id <= 0x67Fu) || (id >= 0x6E0u && id <= 0x6FFu) ||
           (id >= 0x701u && id <= 0x77Fu) || (id >= 0x780u && id <= 0x7FFu);
}

int co_cob_taken(const co_node_t *n, uint32_t id, uint8_t user)
{
    int sent = user == CO_USER_EMCY || user >= CO_USER_TPDO;
    uint8_t i;

    id &= CO_COB_ID_MASK;
    if (sent) {
        if (user != CO_USER_EMCY && (n->ram.emcy_cob_id & CO_COB_INVALID) == 0u &&
            (n->ram.emcy_cob_id & CO_COB_ID_MASK) == id) {
            return 1;
        }
        for (i = 0u; i < CO_TPDO_COUNT; i++) {
            uint32_t c = n->ram.tpdo_comm[i].cob_id;
            if (user != CO_USER_TPDO + i && (c & CO_COB_INVALID) == 0u && (c & CO_COB_ID_MASK) == id) {
                return 1;
            }
        }
        return 0;
    }
    if (user != CO_USER_SYNC && (n->ram.sync_cob_id & CO_COB_ID_MASK) == id) {
        return 1;
    }
    for (i = 0u; i < CO_RPDO_COUNT; i++) {
        uint32_t c = n->ram.rpdo_comm[i].cob_id;
        if (user != CO_USER_RPDO + i && (c & CO_COB_INVALID) == 0u && (c & CO_COB_ID_MASK) == id) {
            return 1;
        }
    }
    return 0;
}

haac_err_t co_node_init(co_node_t *n, uint8_t node_id, const co_app_t *app)
{
    if (n == NULL || app == NULL || app->send == NULL || app->read == NULL || app->write == NULL ||
        ((node_id < 1u || node_id > 127u) && node_id != CO_NODE_ID_UNCONFIGURED)) {
        return HAAC_EINVAL;
    }
    memset(n, 0, sizeof *n);
    n->app = *app;
    n->node_id = node_id;
    n->od.def = &haac_od;
    n->od.ram = &n->ram;
    haac_od_defaults(&n->ram, node_id, HAAC_OD_AREA_COMM | HAAC_OD_AREA_APP);
    n->nmt = CO_NMT_INITIALISING;
    n->sdo_timeout_us = CO_SDO_TIMEOUT_US;
    co_lss_init(n);
    return HAAC_OK;
}

void co_node_start(co_node_t *n)
{
    uint8_t boot = (uint8_t)CO_NMT_INITIALISING;

    if (n == NULL) {
        return;
    }
    co_sdo_reset(n);
    co_hb_configure(n);
    co_pdo_configure_all(n);
    n->hb_elapsed_us = 0u;
    n->sync_last = 0u;
    n->emcy_queued = 0u;
    n->emcy_since_us = UINT32_MAX / 2u;
    co_emcy_restart(n);
    n->started = 1u;
    n->nmt = CO_NMT_INITIALISING;
    if (n->node_id == CO_NODE_ID_UNCONFIGURED) {
        return; /* LSS only, until LSS gives the node its node-ID */
    }
    co_send(n, 0x700u + n->node_id, 1u, &boot); /* boot-up */
    co_nmt_set(n, CO_NMT_PRE_OPERATIONAL);
}

int co_node_on_frame(co_node_t *n, const hal_can_frame_t *f)
{
    uint32_t id;
    int mine = 1;

    if (n == NULL || f == NULL || !n->started || f->dlc > HAL_CAN_MAX_DLC) {
        return 0;
    }
    id = f->id;
    if (id == CO_LSS_REQUEST_ID) {
        n->stats.rx_frames++;
        co_lss_rx(n, f);
        return 1;
    }
    if (n->node_id == CO_NODE_ID_UNCONFIGURED) {
        return 0; /* LSS only */
    }
    if (id == 0x000u) {
        n->stats.rx_frames++;
        if (co_nmt_rx(n, f)) {
            co_pdo_events(n); /* entering operational sends the event-driven TPDOs */
        }
        return 1; /* after a reset node the application owns the node: nothing more */
    }
    if (id == (n->ram.sync_cob_id & CO_COB_ID_MASK)) {
        co_sync_rx(n, f);
    } else if (id == 0x600u + n->node_id) {
        co_sdo_rx(n, f);
    } else if (!co_pdo_rx(n, f) && !co_hb_rx(n, f)) {
        mine = 0;
    }
    if (mine) {
        n->stats.rx_frames++;
    }
    co_pdo_events(n);
    co_emcy_tick(n, 0u);
    return mine;
}

void co_node_tick(co_node_t *n, uint32_t elapsed_us)
{
    if (n == NULL || !n->started || n->node_id == CO_NODE_ID_UNCONFIGURED) {
        return;
    }
    co_hb_tick(n, elapsed_us);
    co_sdo_tick(n, elapsed_us);
    co_pdo_tick(n, elapsed_us);
    co_emcy_tick(n, elapsed_us);
    co_pdo_events(n);
}

uint32_t co_node_rx_ids(const co_node_t *n, uint16_t *id, uint32_t max)
{
    uint16_t all[CO_RX_IDS_MAX];
    uint32_t k = 0u;
    uint32_t i;

    all[k++] = (uint16_t)CO_LSS_REQUEST_ID;
    if (n->node_id != CO_NODE_ID_UNCONFIGURED) { /* else LSS only */
        all[k++] = 0x000u;
        all[k++] = (uint16_t)(n->ram.sync_cob_id & CO_COB_ID_MASK);
        all[k++] = (uint16_t)(0x600u + n->node_id);
        for (i = 0u; i < CO_RPDO_COUNT; i++) {
            if (n->rpdo[i].valid) {
                all[k++] = (uint16_t)(n->ram.rpdo_comm[i].cob_id & CO_COB_ID_MASK);
            }
        }
        for (i = 0u; i < CO_HB_CONSUMERS; i++) {
            if (n->hb[i].state != 0u) {
                all[k++] = (uint16_t)(0x700u + n->hb[i].node);
            }
        }
    }
    if (k > max) {
        k = max;
    }
    for (i = 0u; i < k; i++) {
        id[i] = all[i];
    }
    return k;
}

void co_node_tpdo_check(co_node_t *n)
{
    if (n != NULL && n->started) {
        co_pdo_events(n);
    }
}

void co_node_tpdo_send(co_node_t *n, uint16_t index)
{
    if (n != NULL && n->started) {
        co_pdo_send_now(n, index);
    }
}

uint32_t co_node_read(co_node_t *n, uint16_t index, uint8_t sub, uint8_t *buf, uint8_t *len)
{
    uint32_t abort;
    const co_od_entry_t *e;

    *len = 0u;
    e = co_od_find(n->od.def, index, sub, &abort);
    if (e == NULL) {
        return abort;
    }
    if ((e->flags & CO_F_READ) == 0u) {
        return CO_ABORT_WRITE_ONLY;
    }
    if (e->type == CO_DOMAIN) {
        return CO_ABORT_ACCESS; /* streamed by SDO only (co_sdo.c) */
    }
    if (e->loc == CO_LOC_APP) {
        abort = n->app.read(n->app.user, e, buf, len);
        if (abort == CO_ABORT_NONE && *len > e->size) {
            *len = e->size;
        }
        return abort;
    }
    *len = co_od_get(&n->od, e, buf);
    return CO_ABORT_NONE;
}

/* Checks of the communication objects the node owns (0x1000-0x1FFF). */
static uint32_t comm_check(co_node_t *n, const co_od_entry_t *e, const uint8_t *buf)
{
    uint32_t v = e->size == 4u ? co_get_u32(buf) : (e->size == 2u ? co_get_u16(buf) : buf[0]);

    switch (e->index) {
    case HAAC_OD_ERROR_FIELD:
        return (e->sub == 0u && v == 0u) ? CO_ABORT_NONE : CO_ABORT_VALUE; /* 0 clears */
    case HAAC_OD_SYNC_COB_ID:
        if ((v & (CO_COB_GEN | CO_COB_EXTENDED)) != 0u || co_id_restricted(v & CO_COB_ID_MASK) ||
            (v & 0x1FFFF800u) != 0u || co_cob_taken(n, v, CO_USER_SYNC)) {
            return CO_ABORT_VALUE;
        }
        return CO_ABORT_NONE;
    case HAAC_OD_EMCY_COB_ID: {
        uint32_t old = n->ram.emcy_cob_id;
        if ((v & (CO_COB_EXTENDED | CO_COB_GEN)) != 0u || (v & 0x1FFFF800u) != 0u) {
            return CO_ABORT_VALUE;
        }
        if ((v & CO_COB_INVALID) == 0u && (old & CO_COB_INVALID) == 0u &&
            (v & CO_COB_ID_MASK) != (old & CO_COB_ID_MASK)) {
            return CO_ABORT_VALUE; /* the id changes only while invalid */
        }
        if ((v & CO_COB_INVALID) == 0u &&
            (co_id_restricted(v & CO_COB_ID_MASK) || co_cob_taken(n, v, CO_USER_EMCY) ||
             (v & CO_COB_ID_MASK) == (n->ram.sync_cob_id & CO_COB_ID_MASK))) {
            return CO_ABORT_VALUE; /* CiA 301's reserved ids; the SYNC's would be a SYNC to every node */
        }
        return CO_ABORT_NONE;
    }
    case HAAC_OD_HB_CONSUMER:
    case HAAC_OD_HB_PRODUCER_MS:
        return co_hb_check(n, e, buf);
    case HAAC_OD_SYNC_OVERFLOW:
        if (v == 1u || v > 240u) {
            return CO_ABORT_VALUE;
        }
        return n->nmt == CO_NMT_OPERATIONAL ? CO_ABORT_STATE : CO_ABORT_NONE;
    default:
        if (e->index >= 0x1400u && e->index <= 0x1BFFu) {
            return co_pdo_check(n, e, buf);
        }
        return CO_ABORT_NONE;
    }
}

static void comm_after_write(co_node_t *n, const co_od_entry_t *e)
{
    if (e->index == HAAC_OD_ERROR_FIELD) {
        co_emcy_clear_history(n);
    } else if (e->index == HAAC_OD_HB_CONSUMER || e->index == HAAC_OD_HB_PRODUCER_MS) {
        co_hb_configure(n);
    } else if (e->index >= 0x1400u && e->index <= 0x1BFFu) {
        co_pdo_after_write(n, e);
    }
    co_emcy_update(n); /* a reconfigured consumer or RPDO ends its error */
}

uint32_t co_node_write(co_node_t *n, uint16_t index, uint8_t sub, const uint8_t *buf, uint8_t len)
{
    uint32_t abort;
    const co_od_entry_t *e = co_od_find(n->od.def, index, sub, &abort);
    int comm = index >= 0x1000u && index <= 0x1FFFu;

    if (e == NULL) {
        return abort;
    }
    if ((e->flags & CO_F_WRITE) == 0u) {
        return CO_ABORT_READ_ONLY;
    }
    if (e->type == CO_DOMAIN) {
        return CO_ABORT_ACCESS; /* streamed by SDO only (co_sdo.c) */
    }
    abort = co_od_check(n->od.def, e, buf, len);
    if (abort != CO_ABORT_NONE) {
        return abort;
    }
    if (comm && e->loc != CO_LOC_APP && (e->flags & CO_F_HOOK) != 0u) {
        abort = comm_check(n, e, buf);
    } else if (e->loc == CO_LOC_APP || (e->flags & CO_F_HOOK) != 0u) {
        abort = n->app.write(n->app.user, e, buf, len);
    }
    if (abort != CO_ABORT_NONE) {
        return abort;
    }
    co_od_put(&n->od, e, buf, len);
    if (comm) {
        comm_after_write(n, e);
    }
    return CO_ABORT_NONE;
}

uint32_t co_node_restore(co_node_t *n, const co_od_entry_t *e, const uint8_t *buf, uint8_t len)
{
    uint32_t abort;

    if (n == NULL || e == NULL || (e->flags & (CO_F_STORE_COMM | CO_F_STORE_APP)) == 0u) {
        return CO_ABORT_ACCESS;
    }
    abort = co_od_check(n->od.def, e, buf, len);
    if (abort != CO_ABORT_NONE) {
        return abort;
    }
    if (e->loc == CO_LOC_APP) {
        return n->app.write(n->app.user, e, buf, len);
    }
    if ((e->flags & CO_F_HOOK) != 0u && (e->index < 0x1000u || e->index > 0x1FFFu)) {
        abort = n->app.write(n->app.user, e, buf, len); /* the application takes the value in force */
        if (abort != CO_ABORT_NONE) {
            return abort;
        }
    }
    co_od_put(&n->od, e, buf, len);
    return CO_ABORT_NONE;
}
