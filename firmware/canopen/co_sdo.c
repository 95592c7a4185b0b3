/*
 * co_sdo.c - SDO server (CiA 301 section 7.2.4): expedited, segmented and
 * block download and upload (block with the CRC of CiA 301), aborts both
 * ways, a timeout between frames (sdo_timeout_us, 1 s unless the application
 * sets another; a block upload's segments restart it as they go out).
 *
 * Requests arrive on 0x600 + node-ID with 8 data bytes (others are
 * counted and ignored), answers go out on 0x580 + node-ID. Objects are
 * reached through co_node_read / co_node_write: the same rights and checks
 * as every other writer; a download is written once, whole, after its last
 * frame. A DOMAIN object streams through its provider instead (co_node.h):
 * each chunk as it comes (download) or as it is sent (upload), so a domain
 * of any length passes without a buffer in the node.
 *
 * Block download: the server asks for CO_SDO_BLOCK_SIZE segments per block
 * and takes them in sequence; a segment out of sequence and those after it
 * are dropped, and the block's acknowledgement names the last good one, so
 * that the client repeats from there. The segment that carries the last
 * data (c = 1) is held until the end request says how many of its bytes
 * count. Block upload: the segments of a block go out CO_SDO_BLOCK_BURST
 * per call (the request, then each tick), so that a block of 127 does not
 * flood the transmit queue; an acknowledgement of fewer segments than were
 * sent repeats from the first one missing (the data are read again from
 * the source: a domain is read, never copied). docs/canopen.md, "SDO".
 */
#include <string.h>
#include "co_int.h"

#define SDO_IDLE 0u
#define SDO_DOWNLOAD 1u     /* segmented download                        */
#define SDO_UPLOAD 2u       /* segmented upload                          */
#define SDO_BLK_DOWN 3u     /* block download: receiving sub-blocks      */
#define SDO_BLK_DOWN_END 4u /* block download: the last segment came     */
#define SDO_BLK_UP_START 5u /* block upload: initiated, start expected   */
#define SDO_BLK_UP 6u       /* block upload: sending a block             */
#define SDO_BLK_UP_ACK 7u   /* block upload: the block's ack expected    */
#define SDO_BLK_UP_END 8u   /* block upload: end sent, its response expected */

#define CS_ABORT 0x80u

/* CRC-16 of CiA 301 (x^16 + x^12 + x^5 + 1, initial 0, not reflected), a nibble at a time. */
static const uint16_t crc16_nibble[16] = {0x0000u, 0x1021u, 0x2042u, 0x3063u, 0x4084u, 0x50A5u, 0x60C6u, 0x70E7u,
                                          0x8108u, 0x9129u, 0xA14Au, 0xB16Bu, 0xC18Cu, 0xD1ADu, 0xE1CEu, 0xF1EFu};

uint16_t co_crc16(uint16_t crc, const uint8_t *p, uint32_t len)
{
    uint32_t i;

    for (i = 0u; i < len; i++) {
        crc = (uint16_t)((crc << 4) ^ crc16_nibble[((uint32_t)(crc >> 12) ^ ((uint32_t)p[i] >> 4)) & 0x0Fu]);
        crc = (uint16_t)((crc << 4) ^ crc16_nibble[((uint32_t)(crc >> 12) ^ p[i]) & 0x0Fu]);
    }
    return crc;
}

void co_sdo_reset(co_node_t *n)
{
    if (n->sdo.domain != NULL && (n->sdo.state == SDO_DOWNLOAD || n->sdo.state == SDO_BLK_DOWN ||
                                  n->sdo.state == SDO_BLK_DOWN_END)) {
        (void)n->sdo.domain->ops->end(n->sdo.domain->user, n->sdo.done, 0);
    }
    memset(&n->sdo, 0, sizeof n->sdo);
}

haac_err_t co_node_domain(co_node_t *n, uint16_t index, uint8_t sub, const co_domain_ops_t *ops, void *user)
{
    const co_od_entry_t *e;
    uint8_t i;

    if (n == NULL || ops == NULL) {
        return HAAC_EINVAL;
    }
    e = co_od_find(n->od.def, index, sub, NULL);
    if (e == NULL || e->type != CO_DOMAIN) {
        return HAAC_EINVAL;
    }
    for (i = 0u; i < CO_DOMAINS_MAX; i++) {
        co_domain_t *d = &n->domain[i];
        if (d->ops == NULL || (d->index == index && d->sub == sub)) {
            d->index = index;
            d->sub = sub;
            d->ops = ops;
            d->user = user;
            return HAAC_OK;
        }
    }
    return HAAC_EOVERFLOW;
}

static const co_domain_t *domain_of(const co_node_t *n, const co_od_entry_t *e)
{
    uint8_t i;

    for (i = 0u; i < CO_DOMAINS_MAX; i++) {
        const co_domain_t *d = &n->domain[i];
        if (d->ops != NULL && d->index == e->index && d->sub == e->sub) {
            return d;
        }
    }
    return NULL;
}

static void reply(co_node_t *n, const uint8_t *d)
{
    co_send(n, 0x580u + n->node_id, 8u, d);
}

static void abort_transfer(co_node_t *n, uint16_t index, uint8_t sub, uint32_t code)
{
    uint8_t d[8];

    co_sdo_reset(n); /* a domain download that began is dropped */
    d[0] = CS_ABORT;
    co_put_u16(&d[1], index);
    d[3] = sub;
    co_put_u32(&d[4], code);
    n->stats.sdo_aborts++;
    reply(n, d);
}

static void abort_here(co_node_t *n, uint32_t code)
{
    abort_transfer(n, n->sdo.index, n->sdo.sub, code);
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

/* A new transfer of (index, sub): the old one is forgotten (a domain
 * download that did not end is dropped). */
static void begin(co_node_t *n, uint16_t index, uint8_t sub)
{
    co_sdo_reset(n);
    n->sdo.index = index;
    n->sdo.sub = sub;
}

/* ---- the data of a download: into buf, or the domain's provider ---- */

/* The object of a download: its entry, with a writable right; 0 or an abort code. */
static uint32_t down_entry(co_node_t *n, uint16_t index, uint8_t sub, const co_od_entry_t **e)
{
    uint32_t abort;

    *e = co_od_find(n->od.def, index, sub, &abort);
    if (*e == NULL) {
        return abort;
    }
    return ((*e)->flags & CO_F_WRITE) == 0u ? CO_ABORT_READ_ONLY : CO_ABORT_NONE;
}

/* The download begins: size indicated (sized) or not. 0 or an abort code. */
static uint32_t down_start(co_node_t *n, const co_od_entry_t *e, int sized, uint32_t size)
{
    co_sdo_t *s = &n->sdo;

    s->entry = e;
    s->sized = (uint8_t)(sized ? 1u : 0u);
    s->size = sized ? size : 0u;
    s->done = 0u;
    s->idle_us = 0u;
    if (e->type == CO_DOMAIN) {
        const co_domain_t *d = domain_of(n, e);
        uint32_t abort;
        if (d == NULL || d->ops->begin == NULL || d->ops->write == NULL || d->ops->end == NULL) {
            return CO_ABORT_NO_DATA;
        }
        abort = d->ops->begin(d->user, sized ? size : CO_DOMAIN_SIZE_UNKNOWN);
        if (abort == CO_ABORT_NONE) {
            s->domain = d; /* from now on its end is called, whatever happens */
        }
        return abort;
    }
    if (sized) {
        if (size > e->size || size > CO_OD_MAX_SIZE) {
            return CO_ABORT_LEN_HIGH;
        }
        if (!co_od_is_string(e) && size != e->size) {
            return size < e->size ? CO_ABORT_LEN_LOW : CO_ABORT_LEN_HIGH;
        }
    }
    return CO_ABORT_NONE;
}

/* len more bytes of the download. 0 or an abort code. */
static uint32_t down_put(co_node_t *n, const uint8_t *p, uint32_t len)
{
    co_sdo_t *s = &n->sdo;
    uint32_t abort = CO_ABORT_NONE;

    if (s->sized && len > s->size - s->done) {
        return CO_ABORT_LEN_HIGH;
    }
    if (s->domain != NULL) {
        if (len > 0u) {
            abort = s->domain->ops->write(s->domain->user, s->done, p, len);
        }
    } else {
        uint32_t cap = s->entry->size < CO_OD_MAX_SIZE ? s->entry->size : CO_OD_MAX_SIZE;
        if (len > cap - s->done) {
            return CO_ABORT_LEN_HIGH;
        }
        memcpy(&s->buf[s->done], p, len);
    }
    s->done += len;
    return abort;
}

/* The download is complete: written through the object's checks, or the
 * domain's commit. 0 or an abort code; the transfer is over either way. */
static uint32_t down_commit(co_node_t *n)
{
    co_sdo_t *s = &n->sdo;
    const co_domain_t *d = s->domain;

    if (s->sized && s->done != s->size) {
        return s->done < s->size ? CO_ABORT_LEN_LOW : CO_ABORT_LEN_HIGH;
    }
    s->state = SDO_IDLE;
    s->domain = NULL;
    if (d != NULL) {
        return d->ops->end(d->user, s->done, 1);
    }
    return co_node_write(n, s->index, s->sub, s->buf, (uint8_t)s->done);
}

/* ---- the data of an upload: from buf, or the domain's provider ---- */

/* The object of an upload and its size; buf holds a non-domain value. */
static uint32_t up_start(co_node_t *n, uint16_t index, uint8_t sub, uint32_t *size)
{
    co_sdo_t *s = &n->sdo;
    uint32_t abort;
    const co_od_entry_t *e = co_od_find(n->od.def, index, sub, &abort);

    *size = 0u;
    if (e == NULL) {
        return abort;
    }
    if (e->type == CO_DOMAIN) {
        const co_domain_t *d = domain_of(n, e);
        if ((e->flags & CO_F_READ) == 0u) {
            return CO_ABORT_WRITE_ONLY;
        }
        if (d == NULL || d->ops->size == NULL || d->ops->read == NULL) {
            return CO_ABORT_NO_DATA;
        }
        abort = d->ops->size(d->user, size);
        if (abort == CO_ABORT_NONE) {
            s->domain = d;
        }
        return abort;
    }
    {
        uint8_t len = 0u;
        abort = co_node_read(n, index, sub, s->buf, &len);
        *size = len;
        return abort;
    }
}

static uint32_t up_read(co_node_t *n, uint32_t offset, uint8_t *p, uint32_t len)
{
    co_sdo_t *s = &n->sdo;

    if (len == 0u) {
        return CO_ABORT_NONE;
    }
    if (s->domain != NULL) {
        return s->domain->ops->read(s->domain->user, offset, p, len);
    }
    memcpy(p, &s->buf[offset], len);
    return CO_ABORT_NONE;
}

/* ---- expedited and segmented ---- */

static void initiate_download(co_node_t *n, const uint8_t *d)
{
    uint16_t index = co_get_u16(&d[1]);
    uint8_t sub = d[3];
    uint8_t expedited = (uint8_t)((d[0] >> 1) & 1u);
    uint8_t sized = (uint8_t)(d[0] & 1u);
    const co_od_entry_t *e;
    uint32_t abort;

    begin(n, index, sub);
    abort = down_entry(n, index, sub, &e);
    if (abort == CO_ABORT_NONE && expedited) {
        uint32_t len = sized ? 4u - ((d[0] >> 2) & 3u) : (e->size != 0u && e->size < 4u ? e->size : 4u);
        abort = down_start(n, e, 1, len);
        if (abort == CO_ABORT_NONE) {
            abort = down_put(n, &d[4], len);
        }
        if (abort == CO_ABORT_NONE) {
            abort = down_commit(n);
        }
        if (abort == CO_ABORT_NONE) {
            answer(n, 0x60u, index, sub, NULL);
            return;
        }
    } else if (abort == CO_ABORT_NONE) {
        abort = down_start(n, e, sized, sized ? co_get_u32(&d[4]) : 0u);
        if (abort == CO_ABORT_NONE) {
            n->sdo.state = SDO_DOWNLOAD;
            n->sdo.toggle = 0u;
            answer(n, 0x60u, index, sub, NULL);
            return;
        }
    }
    abort_transfer(n, index, sub, abort);
}

static void download_segment(co_node_t *n, const uint8_t *d)
{
    co_sdo_t *s = &n->sdo;
    uint8_t toggle = (uint8_t)((d[0] >> 4) & 1u);
    uint8_t count = (uint8_t)(7u - ((d[0] >> 1) & 7u));
    uint8_t last = (uint8_t)(d[0] & 1u);
    uint32_t abort;
    uint8_t r[8];

    if (s->state != SDO_DOWNLOAD) {
        abort_transfer(n, 0u, 0u, CO_ABORT_COMMAND);
        return;
    }
    if (toggle != s->toggle) {
        abort_here(n, CO_ABORT_TOGGLE);
        return;
    }
    abort = down_put(n, &d[1], count);
    if (abort == CO_ABORT_NONE && last) {
        abort = down_commit(n);
    }
    if (abort != CO_ABORT_NONE) {
        abort_here(n, abort);
        return;
    }
    s->idle_us = 0u;
    memset(r, 0, sizeof r);
    r[0] = (uint8_t)(0x20u | ((uint32_t)toggle << 4));
    s->toggle ^= 1u;
    reply(n, r);
}

/* The answer to an upload request once the source is open: expedited up to
 * 4 bytes, else segmented with the size indicated. */
static void upload_answer(co_node_t *n, uint32_t size)
{
    co_sdo_t *s = &n->sdo;
    uint8_t data[4] = {0u, 0u, 0u, 0u};
    uint32_t abort;

    if (size >= 1u && size <= 4u) {
        abort = up_read(n, 0u, data, size);
        if (abort != CO_ABORT_NONE) {
            abort_here(n, abort);
            return;
        }
        s->domain = NULL;
        answer(n, (uint8_t)(0x43u | ((4u - size) << 2)), s->index, s->sub, data);
        return;
    }
    co_put_u32(data, size);
    s->state = SDO_UPLOAD;
    s->toggle = 0u;
    s->size = size;
    s->done = 0u;
    s->idle_us = 0u;
    answer(n, 0x41u, s->index, s->sub, data);
}

static void initiate_upload(co_node_t *n, const uint8_t *d)
{
    uint16_t index = co_get_u16(&d[1]);
    uint8_t sub = d[3];
    uint32_t size;
    uint32_t abort;

    begin(n, index, sub);
    abort = up_start(n, index, sub, &size);
    if (abort != CO_ABORT_NONE) {
        abort_transfer(n, index, sub, abort);
        return;
    }
    upload_answer(n, size);
}

static void upload_segment(co_node_t *n, const uint8_t *d)
{
    co_sdo_t *s = &n->sdo;
    uint8_t toggle = (uint8_t)((d[0] >> 4) & 1u);
    uint8_t r[8];
    uint32_t count;
    uint8_t last;
    uint32_t abort;

    if (s->state != SDO_UPLOAD) {
        abort_transfer(n, 0u, 0u, CO_ABORT_COMMAND);
        return;
    }
    if (toggle != s->toggle) {
        abort_here(n, CO_ABORT_TOGGLE);
        return;
    }
    count = s->size - s->done > 7u ? 7u : s->size - s->done;
    last = (uint8_t)(s->done + count >= s->size ? 1u : 0u);
    memset(r, 0, sizeof r);
    r[0] = (uint8_t)(((uint32_t)toggle << 4) | ((7u - count) << 1) | last);
    abort = up_read(n, s->done, &r[1], count);
    if (abort != CO_ABORT_NONE) {
        abort_here(n, abort);
        return;
    }
    s->done += count;
    s->toggle ^= 1u;
    s->idle_us = 0u;
    if (last) {
        s->state = SDO_IDLE;
        s->domain = NULL;
    }
    reply(n, r);
}

/* ---- block download ---- */

static void block_download_initiate(co_node_t *n, const uint8_t *d)
{
    uint16_t index = co_get_u16(&d[1]);
    uint8_t sub = d[3];
    int sized = (d[0] & 0x02u) != 0u;
    const co_od_entry_t *e;
    uint32_t abort;
    uint8_t r[8];

    begin(n, index, sub);
    if ((d[0] & 0x01u) != 0u) { /* an end request outside a transfer */
        abort_transfer(n, index, sub, CO_ABORT_COMMAND);
        return;
    }
    abort = down_entry(n, index, sub, &e);
    if (abort == CO_ABORT_NONE) {
        abort = down_start(n, e, sized, sized ? co_get_u32(&d[4]) : 0u);
    }
    if (abort != CO_ABORT_NONE) {
        abort_transfer(n, index, sub, abort);
        return;
    }
    n->sdo.state = SDO_BLK_DOWN;
    n->sdo.crc_on = (uint8_t)((d[0] >> 2) & 1u);
    n->sdo.crc = 0u;
    n->sdo.seq = 0u;
    n->sdo.blksize = (uint8_t)CO_SDO_BLOCK_SIZE;
    memset(r, 0, sizeof r);
    r[0] = 0xA4u; /* scs 5, the server's CRC supported, initiate */
    co_put_u16(&r[1], index);
    r[3] = sub;
    r[4] = n->sdo.blksize;
    reply(n, r);
}

static void block_download_segment(co_node_t *n, const uint8_t *d)
{
    co_sdo_t *s = &n->sdo;
    uint8_t seqno = (uint8_t)(d[0] & 0x7Fu);
    uint8_t last = (uint8_t)(d[0] >> 7);

    if (d[0] == CS_ABORT) {
        co_sdo_reset(n); /* the client aborted */
        return;
    }
    if (seqno == 0u || seqno > s->blksize) {
        abort_here(n, CO_ABORT_SEQUENCE);
        return;
    }
    s->idle_us = 0u;
    if (seqno == (uint8_t)(s->seq + 1u)) {
        s->seq = seqno;
        if (last) {
            memcpy(s->last, &d[1], 7u); /* its length comes with the end request */
            s->state = SDO_BLK_DOWN_END;
        } else {
            uint32_t abort = down_put(n, &d[1], 7u);
            if (abort != CO_ABORT_NONE) {
                abort_here(n, abort);
                return;
            }
            if (s->crc_on) {
                s->crc = co_crc16(s->crc, &d[1], 7u);
            }
        }
    } else if (!last && seqno != s->blksize) {
        return; /* out of sequence: dropped; the acknowledgement says where to repeat from */
    }
    if (last || seqno == s->blksize) {
        uint8_t r[8];
        memset(r, 0, sizeof r);
        r[0] = 0xA2u; /* block download response */
        r[1] = s->seq;
        r[2] = (uint8_t)CO_SDO_BLOCK_SIZE;
        s->blksize = (uint8_t)CO_SDO_BLOCK_SIZE;
        s->seq = 0u;
        reply(n, r);
    }
}

static void block_download_end(co_node_t *n, const uint8_t *d)
{
    co_sdo_t *s = &n->sdo;
    uint8_t valid = (uint8_t)(7u - ((d[0] >> 2) & 7u));
    uint32_t abort;
    uint8_t r[8];

    if (d[0] == CS_ABORT) {
        co_sdo_reset(n);
        return;
    }
    if ((d[0] & 0xE3u) != 0xC1u) {
        abort_here(n, CO_ABORT_COMMAND);
        return;
    }
    abort = down_put(n, s->last, valid);
    if (abort == CO_ABORT_NONE && s->crc_on) {
        s->crc = co_crc16(s->crc, s->last, valid);
        if (s->crc != co_get_u16(&d[1])) {
            abort = CO_ABORT_CRC;
        }
    }
    if (abort == CO_ABORT_NONE) {
        abort = down_commit(n);
    }
    if (abort != CO_ABORT_NONE) {
        abort_here(n, abort);
        return;
    }
    memset(r, 0, sizeof r);
    r[0] = 0xA1u; /* block download end response */
    reply(n, r);
}

/* ---- block upload ---- */

/* Up to max segments of the block in progress. */
static void block_upload_send(co_node_t *n, uint32_t max)
{
    co_sdo_t *s = &n->sdo;
    uint32_t k;

    for (k = 0u; k < max && s->state == SDO_BLK_UP; k++) {
        uint32_t offset = s->done + 7u * s->seq;
        uint32_t count = s->size - offset > 7u ? 7u : s->size - offset;
        uint8_t last = (uint8_t)(offset + count >= s->size ? 1u : 0u);
        uint8_t r[8];
        uint32_t abort;

        memset(r, 0, sizeof r);
        s->seq++;
        r[0] = (uint8_t)((last ? 0x80u : 0u) | s->seq);
        abort = up_read(n, offset, &r[1], count);
        if (abort != CO_ABORT_NONE) {
            abort_here(n, abort);
            return;
        }
        if (s->crc_on && offset + count > s->crc_upto) { /* a repeated segment is in the CRC already */
            s->crc = co_crc16(s->crc, &r[1], count);
            s->crc_upto = offset + count;
        }
        s->last_len = last;
        s->idle_us = 0u;
        if (last || s->seq == s->blksize) {
            s->state = SDO_BLK_UP_ACK;
        }
        reply(n, r);
    }
}

static void block_upload_initiate(co_node_t *n, const uint8_t *d)
{
    uint16_t index = co_get_u16(&d[1]);
    uint8_t sub = d[3];
    uint8_t blksize = d[4];
    uint8_t pst = d[5];
    uint32_t size;
    uint32_t abort;
    uint8_t r[8];

    begin(n, index, sub);
    if ((d[0] & 0x03u) != 0u) { /* start, ack or end outside a transfer */
        abort_transfer(n, index, sub, CO_ABORT_COMMAND);
        return;
    }
    if (blksize == 0u || blksize > 127u) {
        abort_transfer(n, index, sub, CO_ABORT_BLOCK_SIZE);
        return;
    }
    abort = up_start(n, index, sub, &size);
    if (abort != CO_ABORT_NONE) {
        abort_transfer(n, index, sub, abort);
        return;
    }
    if (pst != 0u && size <= pst) {
        upload_answer(n, size); /* the protocol switch: a normal upload */
        return;
    }
    n->sdo.state = SDO_BLK_UP_START;
    n->sdo.crc_on = (uint8_t)((d[0] >> 2) & 1u);
    n->sdo.crc = 0u;
    n->sdo.crc_upto = 0u;
    n->sdo.blksize = blksize;
    n->sdo.size = size;
    n->sdo.done = 0u;
    n->sdo.seq = 0u;
    n->sdo.idle_us = 0u;
    r[0] = 0xC6u; /* scs 6, CRC supported, size indicated, initiate */
    co_put_u16(&r[1], index);
    r[3] = sub;
    co_put_u32(&r[4], size);
    reply(n, r);
}

static void block_upload_rx(co_node_t *n, const uint8_t *d)
{
    co_sdo_t *s = &n->sdo;

    if (d[0] == CS_ABORT) {
        co_sdo_reset(n);
        return;
    }
    s->idle_us = 0u;
    if (s->state == SDO_BLK_UP_START && d[0] == 0xA3u) { /* start upload */
        s->state = SDO_BLK_UP;
        block_upload_send(n, CO_SDO_BLOCK_BURST);
    } else if (s->state == SDO_BLK_UP_ACK && (d[0] & 0xE3u) == 0xA2u) { /* block acknowledged */
        uint8_t ackseq = d[1];
        uint8_t blksize = d[2];
        uint32_t acked;
        if (ackseq > s->seq) {
            abort_here(n, CO_ABORT_SEQUENCE);
            return;
        }
        if (blksize == 0u || blksize > 127u) {
            abort_here(n, CO_ABORT_BLOCK_SIZE);
            return;
        }
        acked = 7u * ackseq;
        s->done = acked > s->size - s->done ? s->size : s->done + acked;
        if (s->last_len && ackseq == s->seq) { /* the last segment is acknowledged: the end */
            uint8_t r[8];
            uint8_t unused = (uint8_t)(s->size == 0u ? 7u : (7u - s->size % 7u) % 7u);
            memset(r, 0, sizeof r);
            r[0] = (uint8_t)(0xC1u | ((uint32_t)unused << 2));
            co_put_u16(&r[1], s->crc_on ? s->crc : 0u);
            s->state = SDO_BLK_UP_END;
            reply(n, r);
            return;
        }
        s->blksize = blksize;
        s->seq = 0u;
        s->state = SDO_BLK_UP;
        block_upload_send(n, CO_SDO_BLOCK_BURST);
    } else if (s->state == SDO_BLK_UP_END && d[0] == 0xA1u) { /* end response */
        co_sdo_reset(n);
    } else {
        abort_here(n, CO_ABORT_COMMAND);
    }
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
    switch (n->sdo.state) {
    case SDO_BLK_DOWN: block_download_segment(n, d); return;
    case SDO_BLK_DOWN_END: block_download_end(n, d); return;
    case SDO_BLK_UP_START:
    case SDO_BLK_UP:
    case SDO_BLK_UP_ACK:
    case SDO_BLK_UP_END: block_upload_rx(n, d); return;
    default: break;
    }
    switch (d[0] >> 5) {
    case 1u: initiate_download(n, d); break;
    case 0u: download_segment(n, d); break;
    case 2u: initiate_upload(n, d); break;
    case 3u: upload_segment(n, d); break;
    case 4u: co_sdo_reset(n); break; /* the client aborted */
    case 5u: block_upload_initiate(n, d); break;
    case 6u: block_download_initiate(n, d); break;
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
    if (s->idle_us >= n->sdo_timeout_us) {
        abort_here(n, CO_ABORT_TIMEOUT);
        return;
    }
    if (s->state == SDO_BLK_UP) {
        block_upload_send(n, CO_SDO_BLOCK_BURST);
    }
}
