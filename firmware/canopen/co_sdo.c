/*
 * co_sdo.c - SDO server (CiA 301 section 7.2.4): expedited and segmented
 * download and upload, aborts both ways, a 1 s timeout between segments.
 * Block transfer is not implemented (abort "command specifier not valid").
 *
 * Requests arrive on 0x600 + node-ID with 8 data bytes (others are
 * counted and ignored), answers go out on 0x580 + node-ID. Objects are
 * reached through co_node_read / co_node_write: the same rights and checks
 * as every other writer; a segmented download is written once, whole,
 * after its last segment.
 */
#include <string.h>
#include "co_int.h"

#define SDO_IDLE 0u
#define SDO_DOWNLOAD 1u
#define SDO_UPLOAD 2u

void co_sdo_reset(co_node_t *n)
{
    memset(&n->sdo, 0, sizeof n->sdo);
}

static void reply(co_node_t *n, const uint8_t *d)
{
    co_send(n, 0x580u + n->node_id, 8u, d);
}

static void abort_transfer(co_node_t *n, uint16_t index, uint8_t sub, uint32_t code)
{
    uint8_t d[8];

    d[0] = 0x80u;
    co_put_u16(&d[1], index);
    d[3] = sub;
    co_put_u32(&d[4], code);
    n->stats.sdo_aborts++;
    n->sdo.state = SDO_IDLE;
    reply(n, d);
}

static void answer(co_node_t *n, uint8_t cs, uint16_t index, uint8_t sub, const uint8_t *data4)
{
    uint8_t d[8];

    d[0] = cs;
    co_put_u16(&d[1], index);
    d[3] = sub;
    if (data4 != NULL) {
        memcpy(&d[4], data4, 4u);
    } else {
        memset(&d[4], 0, 4u);
    }
    reply(n, d);
}

static void initiate_download(co_node_t *n, const uint8_t *d)
{
    uint16_t index = co_get_u16(&d[1]);
    uint8_t sub = d[3];
    uint8_t expedited = (uint8_t)((d[0] >> 1) & 1u);
    uint8_t sized = (uint8_t)(d[0] & 1u);
    uint32_t abort;
    const co_od_entry_t *e = co_od_find(n->od.def, index, sub, &abort);

    n->sdo.state = SDO_IDLE;
    if (e == NULL) {
        abort_transfer(n, index, sub, abort);
        return;
    }
    if ((e->flags & CO_F_WRITE) == 0u) {
        abort_transfer(n, index, sub, CO_ABORT_READ_ONLY);
        return;
    }
    if (expedited) {
        uint8_t len = sized ? (uint8_t)(4u - ((d[0] >> 2) & 3u)) : (e->size < 4u ? e->size : 4u);
        abort = co_node_write(n, index, sub, &d[4], len);
        if (abort != CO_ABORT_NONE) {
            abort_transfer(n, index, sub, abort);
            return;
        }
        answer(n, 0x60u, index, sub, NULL);
        return;
    }
    n->sdo.size = 0u;
    if (sized) {
        uint32_t size = co_get_u32(&d[4]);
        if (size > e->size || size > CO_OD_MAX_SIZE) {
            abort_transfer(n, index, sub, CO_ABORT_LEN_HIGH);
            return;
        }
        if (!co_od_is_string(e) && size != e->size) {
            abort_transfer(n, index, sub, size < e->size ? CO_ABORT_LEN_LOW : CO_ABORT_LEN_HIGH);
            return;
        }
        n->sdo.size = (uint8_t)size;
    }
    n->sdo.state = SDO_DOWNLOAD;
    n->sdo.toggle = 0u;
    n->sdo.index = index;
    n->sdo.sub = sub;
    n->sdo.entry = e;
    n->sdo.sized = sized;
    n->sdo.done = 0u;
    n->sdo.idle_us = 0u;
    answer(n, 0x60u, index, sub, NULL);
}

static void download_segment(co_node_t *n, const uint8_t *d)
{
    co_sdo_t *s = &n->sdo;
    uint8_t toggle = (uint8_t)((d[0] >> 4) & 1u);
    uint8_t count = (uint8_t)(7u - ((d[0] >> 1) & 7u));
    uint8_t last = (uint8_t)(d[0] & 1u);
    uint8_t cap;
    uint32_t abort;
    uint8_t r[8];

    if (s->state != SDO_DOWNLOAD || s->entry == NULL) {
        abort_transfer(n, 0u, 0u, CO_ABORT_COMMAND);
        return;
    }
    cap = s->entry->size < CO_OD_MAX_SIZE ? s->entry->size : (uint8_t)CO_OD_MAX_SIZE;
    if (toggle != s->toggle) {
        abort_transfer(n, s->index, s->sub, CO_ABORT_TOGGLE);
        return;
    }
    if ((uint32_t)s->done + count > cap) {
        abort_transfer(n, s->index, s->sub, CO_ABORT_LEN_HIGH);
        return;
    }
    memcpy(&s->buf[s->done], &d[1], count);
    s->done = (uint8_t)(s->done + count);
    s->idle_us = 0u;
    memset(r, 0, sizeof r);
    r[0] = (uint8_t)(0x20u | ((uint32_t)toggle << 4));
    s->toggle ^= 1u;
    if (!last) {
        reply(n, r);
        return;
    }
    if (s->sized && s->done != s->size) {
        abort_transfer(n, s->index, s->sub, s->done < s->size ? CO_ABORT_LEN_LOW : CO_ABORT_LEN_HIGH);
        return;
    }
    s->state = SDO_IDLE;
    abort = co_node_write(n, s->index, s->sub, s->buf, s->done);
    if (abort != CO_ABORT_NONE) {
        abort_transfer(n, s->index, s->sub, abort);
        return;
    }
    reply(n, r);
}

static void initiate_upload(co_node_t *n, const uint8_t *d)
{
    uint16_t index = co_get_u16(&d[1]);
    uint8_t sub = d[3];
    uint8_t len = 0u;
    uint32_t abort;
    co_sdo_t *s = &n->sdo;

    s->state = SDO_IDLE;
    abort = co_node_read(n, index, sub, s->buf, &len);
    if (abort != CO_ABORT_NONE) {
        abort_transfer(n, index, sub, abort);
        return;
    }
    if (len >= 1u && len <= 4u) {
        uint8_t data[4] = {0u, 0u, 0u, 0u};
        memcpy(data, s->buf, len);
        answer(n, (uint8_t)(0x43u | ((4u - len) << 2)), index, sub, data);
        return;
    }
    {
        uint8_t size[4];
        co_put_u32(size, len);
        s->state = SDO_UPLOAD;
        s->toggle = 0u;
        s->index = index;
        s->sub = sub;
        s->size = len;
        s->done = 0u;
        s->idle_us = 0u;
        answer(n, 0x41u, index, sub, size);
    }
}

static void upload_segment(co_node_t *n, const uint8_t *d)
{
    co_sdo_t *s = &n->sdo;
    uint8_t toggle = (uint8_t)((d[0] >> 4) & 1u);
    uint8_t r[8];
    uint8_t count;
    uint8_t last;

    if (s->state != SDO_UPLOAD) {
        abort_transfer(n, 0u, 0u, CO_ABORT_COMMAND);
        return;
    }
    if (toggle != s->toggle) {
        abort_transfer(n, s->index, s->sub, CO_ABORT_TOGGLE);
        return;
    }
    count = (uint8_t)((uint32_t)s->size - s->done > 7u ? 7u : (uint32_t)s->size - s->done);
    last = (uint8_t)(s->done + count >= s->size ? 1u : 0u);
    memset(r, 0, sizeof r);
    r[0] = (uint8_t)(((uint32_t)toggle << 4) | ((7u - count) << 1) | last);
    memcpy(&r[1], &s->buf[s->done], count);
    s->done = (uint8_t)(s->done + count);
    s->toggle ^= 1u;
    s->idle_us = 0u;
    if (last) {
        s->state = SDO_IDLE;
    }
    reply(n, r);
}

void co_sdo_rx(co_node_t *n, const hal_can_frame_t *f)
{
    const uint8_t *d = f->data;

    if (n->nmt != CO_NMT_PRE_OPERATIONAL && n->nmt != CO_NMT_OPERATIONAL) {
        n->stats.rx_ignored++;
        return;
    }
    if (f->dlc != 8u) {
        n->stats.rx_bad++;
        return;
    }
    switch (d[0] >> 5) {
    case 1u: initiate_download(n, d); break;
    case 0u: download_segment(n, d); break;
    case 2u: initiate_upload(n, d); break;
    case 3u: upload_segment(n, d); break;
    case 4u: n->sdo.state = SDO_IDLE; break; /* the client aborted */
    default: abort_transfer(n, co_get_u16(&d[1]), d[3], CO_ABORT_COMMAND); break;
    }
}

void co_sdo_tick(co_node_t *n, uint32_t elapsed_us)
{
    co_sdo_t *s = &n->sdo;

    if (s->state == SDO_IDLE) {
        return;
    }
    s->idle_us += elapsed_us;
    if (s->idle_us >= CO_SDO_TIMEOUT_US) {
        abort_transfer(n, s->index, s->sub, CO_ABORT_TIMEOUT);
    }
}
