/*
 * test_canopen_block.c - SDO block transfer (CiA 301 7.2.4.3.9-17) and DOMAIN
 * objects streamed through their provider (co_node_domain), against a
 * client written here from the standard's frame layouts: download and
 * upload with the CRC, a lost segment repeated, the abort codes of invalid
 * block size, invalid sequence number, CRC error and timeout, the size
 * checks, the protocol switch, the upload's pacing; expedited and segmented
 * transfers of a domain.
 *
 * The dictionary is the drive's with two DOMAIN objects added (0x5F00 rw,
 * 0x5F01 ro), whose provider is a 4 KiB array here.
 */
#include <string.h>
#include "test_support.h"
#include "co_node.h"
#include "co_int.h"

#define NODE 9u
#define MAX_TX 256
#define DOM_RW 0x5F00u
#define DOM_RO 0x5F01u
#define DOM_CAP 4096u

typedef struct {
    hal_can_frame_t tx[MAX_TX];
    int n_tx;
} rec_t;

typedef struct {
    uint8_t data[DOM_CAP];
    uint32_t size;         /* upload: the content's length */
    uint32_t begun;        /* begin calls */
    uint32_t begin_size;
    uint32_t ends_ok, ends_dropped;
    uint32_t end_size;
    uint32_t next_offset;  /* the offset the next chunk must have */
    uint32_t out_of_order; /* chunks not at next_offset */
    uint32_t refuse_at;    /* a write that reaches this offset is refused (0: never) */
    uint32_t reads;
} domain_t;

static rec_t rec;
static domain_t dom;
static co_node_t node;
static co_od_entry_t entries[HAAC_OD_ENTRY_COUNT + 2];
static co_od_def_t def;

static void app_send(void *user, const hal_can_frame_t *f)
{
    rec_t *r = user;
    if (r->n_tx < MAX_TX) {
        r->tx[r->n_tx++] = *f;
    }
}

static uint32_t app_read(void *user, const co_od_entry_t *e, uint8_t *buf, uint8_t *len)
{
    (void)user;
    memset(buf, 0, 4);
    *len = e->size;
    return 0;
}

static uint32_t app_write(void *user, const co_od_entry_t *e, const uint8_t *buf, uint8_t len)
{
    (void)user;
    (void)e;
    (void)buf;
    (void)len;
    return 0;
}

static const co_app_t app = {&rec, app_send, app_read, app_write, NULL, NULL};

/* ---- the test domain's provider ---- */

static uint32_t dom_size(void *user, uint32_t *size)
{
    *size = ((domain_t *)user)->size;
    return 0;
}

static uint32_t dom_read(void *user, uint32_t offset, uint8_t *buf, uint32_t len)
{
    domain_t *d = user;
    assert_true(offset + len <= d->size);
    memcpy(buf, &d->data[offset], len);
    d->reads++;
    return 0;
}

static uint32_t dom_begin(void *user, uint32_t size)
{
    domain_t *d = user;
    if (size != CO_DOMAIN_SIZE_UNKNOWN && size > DOM_CAP) {
        return CO_ABORT_LEN_HIGH;
    }
    d->begun++;
    d->begin_size = size;
    d->next_offset = 0;
    return 0;
}

static uint32_t dom_write(void *user, uint32_t offset, const uint8_t *buf, uint32_t len)
{
    domain_t *d = user;
    if (offset != d->next_offset) {
        d->out_of_order++;
    }
    if (offset + len > DOM_CAP) {
        return CO_ABORT_LEN_HIGH;
    }
    if (d->refuse_at != 0u && offset + len > d->refuse_at) {
        return CO_ABORT_HARDWARE;
    }
    memcpy(&d->data[offset], buf, len);
    d->next_offset = offset + len;
    return 0;
}

static uint32_t dom_end(void *user, uint32_t size, int complete)
{
    domain_t *d = user;
    if (complete) {
        d->ends_ok++;
        d->end_size = size;
        d->size = size;
    } else {
        d->ends_dropped++;
    }
    return 0;
}

static const co_domain_ops_t dom_ops = {dom_size, dom_read, dom_begin, dom_write, dom_end};

/* The drive's table with the two domains, in order. */
static void make_def(void)
{
    uint32_t i, k = 0;
    co_od_entry_t rw = {DOM_RW, 0, CO_DOMAIN, CO_F_READ | CO_F_WRITE, CO_LOC_APP, 0, 0, 0};
    co_od_entry_t ro = {DOM_RO, 0, CO_DOMAIN, CO_F_READ, CO_LOC_APP, 0, 0, 0};
    int placed = 0;

    for (i = 0; i < haac_od.count; i++) {
        if (!placed && haac_od.entries[i].index > DOM_RO) {
            entries[k++] = rw;
            entries[k++] = ro;
            placed = 1;
        }
        entries[k++] = haac_od.entries[i];
    }
    assert_true(placed);
    def = haac_od;
    def.entries = entries;
    def.count = (uint16_t)k;
}

static int setup(void **state)
{
    (void)state;
    memset(&rec, 0, sizeof rec);
    memset(&dom, 0, sizeof dom);
    assert_int_equal(co_node_init(&node, NODE, &app), HAAC_OK);
    make_def();
    node.od.def = &def;
    assert_int_equal(co_node_domain(&node, DOM_RW, 0, &dom_ops, &dom), HAAC_OK);
    assert_int_equal(co_node_domain(&node, DOM_RO, 0, &dom_ops, &dom), HAAC_OK);
    co_node_start(&node);
    rec.n_tx = 0;
    return 0;
}

/* ---- frames ---- */

static void rx8(const uint8_t *d)
{
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = 0x600 + NODE;
    f.dlc = 8;
    memcpy(f.data, d, 8);
    (void)co_node_on_frame(&node, &f);
}

/* the SDO answers since the last call, into out (at most max) */
static int answers(hal_can_frame_t *out, int max)
{
    int i, n = 0;
    for (i = 0; i < rec.n_tx; i++) {
        if (rec.tx[i].id == 0x580 + NODE && n < max) {
            out[n++] = rec.tx[i];
        }
    }
    rec.n_tx = 0;
    return n;
}

/* the single answer to a request */
static hal_can_frame_t request(const uint8_t *d)
{
    hal_can_frame_t r[4];
    rec.n_tx = 0;
    rx8(d);
    assert_int_equal(answers(r, 4), 1);
    return r[0];
}

static int no_answer(const uint8_t *d)
{
    hal_can_frame_t r[4];
    rec.n_tx = 0;
    rx8(d);
    return answers(r, 4) == 0;
}

static uint32_t abort_code(const hal_can_frame_t *r)
{
    return r->data[0] == 0x80u ? co_get_u32(&r->data[4]) : 0u;
}

/* a bitwise CRC-16 of CiA 301, independent of the table in co_sdo.c */
static uint16_t crc_ref(const uint8_t *p, uint32_t len)
{
    uint16_t crc = 0;
    uint32_t i;
    int b;
    for (i = 0; i < len; i++) {
        crc ^= (uint16_t)(p[i] << 8);
        for (b = 0; b < 8; b++) {
            crc = (uint16_t)((crc & 0x8000u) ? ((uint32_t)crc << 1) ^ 0x1021u : (uint32_t)crc << 1);
        }
    }
    return crc;
}

/* ---- a block download client ----
 * drop_seq: the segment of the first block not delivered the first time (0: none);
 * crc_delta: added to the CRC sent; sized: the size indicated. */
typedef struct {
    int drop_seq;
    uint16_t crc_delta;
    int sized;
    int no_crc;
    uint32_t indicated; /* 0: the real length */
} dl_opts_t;

static uint32_t block_download(uint16_t index, uint8_t sub, const uint8_t *data, uint32_t len, const dl_opts_t *o)
{
    uint8_t d[8] = {0};
    hal_can_frame_t r;
    hal_can_frame_t acks[4];
    uint32_t pos = 0;
    uint8_t blksize;
    int dropped = 0;
    int server_crc;

    d[0] = (uint8_t)(0xC0u | (o->no_crc ? 0u : 0x04u) | (o->sized ? 0x02u : 0u));
    co_put_u16(&d[1], index);
    d[3] = sub;
    co_put_u32(&d[4], o->indicated != 0u ? o->indicated : len);
    r = request(d);
    if (r.data[0] == 0x80u) {
        return abort_code(&r);
    }
    assert_int_equal(r.data[0] & 0xFB, 0xA0); /* scs 5, ss 0 */
    server_crc = (r.data[0] & 0x04) != 0;
    assert_true(server_crc);
    assert_int_equal(co_get_u16(&r.data[1]), index);
    blksize = r.data[4];
    assert_true(blksize >= 1 && blksize <= 127);
    for (;;) {
        uint32_t start = pos;
        uint8_t seq;
        int last = 0;
        for (seq = 1; seq <= blksize && !last; seq++) {
            uint32_t off = start + (uint32_t)(seq - 1) * 7u;
            uint32_t n = len - off > 7u ? 7u : len - off;
            last = off + n >= len;
            memset(d, 0, sizeof d);
            d[0] = (uint8_t)((last ? 0x80u : 0u) | seq);
            memcpy(&d[1], data + off, n);
            if (o->drop_seq == seq && !dropped) {
                dropped = 1;
                continue;
            }
            rec.n_tx = 0;
            rx8(d);
            if (!(last || seq == blksize)) {
                int k = answers(acks, 4);
                if (k == 1 && acks[0].data[0] == 0x80u) {
                    return abort_code(&acks[0]);
                }
                assert_int_equal(k, 0);
            }
        }
        seq--;
        assert_int_equal(answers(acks, 4), 1);
        r = acks[0];
        if (r.data[0] == 0x80u) {
            return abort_code(&r);
        }
        assert_int_equal(r.data[0], 0xA2);
        assert_true(r.data[1] <= seq);
        pos = start + 7u * r.data[1];
        blksize = r.data[2];
        if (last && r.data[1] == seq) {
            break;
        }
        assert_true(r.data[1] < seq || !last);
    }
    memset(d, 0, sizeof d);
    d[0] = (uint8_t)(0xC1u | ((7u - (len - 7u * ((len + 6u) / 7u - 1u))) << 2));
    if (len == 0) {
        d[0] = 0xC1u | (7u << 2);
    }
    co_put_u16(&d[1], (uint16_t)(crc_ref(data, len) + o->crc_delta));
    r = request(d);
    if (r.data[0] == 0x80u) {
        return abort_code(&r);
    }
    assert_int_equal(r.data[0], 0xA1);
    return 0;
}

/* ---- a block upload client ----
 * short_ack: in the first block, acknowledge only this many (0: all). */
static long block_upload(uint16_t index, uint8_t sub, uint8_t *buf, uint32_t max, uint8_t blksize, int short_ack)
{
    uint8_t d[8] = {0};
    hal_can_frame_t seg[160];
    hal_can_frame_t r;
    uint32_t size, got = 0;
    int first = 1;
    int crc_on;

    d[0] = 0xA4; /* ccs 5, client CRC, initiate */
    co_put_u16(&d[1], index);
    d[3] = sub;
    d[4] = blksize;
    d[5] = 0; /* no protocol switch */
    r = request(d);
    if (r.data[0] == 0x80u) {
        return -(long)abort_code(&r);
    }
    assert_int_equal(r.data[0] & 0xF9, 0xC0);
    crc_on = (r.data[0] & 0x04) != 0;
    assert_true(r.data[0] & 0x02); /* size indicated */
    size = co_get_u32(&r.data[4]);
    assert_true(size <= max);
    memset(d, 0, sizeof d);
    d[0] = 0xA3; /* start */
    rec.n_tx = 0;
    rx8(d);
    for (;;) {
        int n = 0, k, i;
        int last = 0;
        uint8_t ackseq = 0;
        /* collect the block: ticks until the server stops (paced per tick) */
        for (i = 0; i < 400; i++) {
            k = answers(&seg[n], 160 - n);
            n += k;
            if (n > 0 && ((seg[n - 1].data[0] & 0x80u) || (seg[n - 1].data[0] & 0x7Fu) == blksize)) {
                break;
            }
            co_node_tick(&node, 1250);
        }
        assert_true(n >= 1 && n <= blksize);
        for (i = 0; i < n; i++) {
            uint8_t s = seg[i].data[0] & 0x7Fu;
            if (seg[i].data[0] == 0x80u) { /* seqno 0 does not exist: an abort */
                return -(long)abort_code(&seg[i]);
            }
            assert_int_equal(s, i + 1);
            if (first && short_ack != 0 && s > short_ack) {
                continue;
            }
            ackseq = s;
            memcpy(buf + got, &seg[i].data[1], 7);
            got += 7;
            last = (seg[i].data[0] & 0x80u) != 0;
        }
        first = 0;
        memset(d, 0, sizeof d);
        d[0] = 0xA2;
        d[1] = ackseq;
        d[2] = blksize;
        rec.n_tx = 0;
        rx8(d);
        if (last) {
            break;
        }
    }
    assert_int_equal(answers(&r, 1), 1);
    assert_int_equal(r.data[0] & 0xE3, 0xC1);
    got -= (r.data[0] >> 2) & 7u;
    assert_int_equal(got, size);
    if (crc_on) {
        assert_int_equal(co_get_u16(&r.data[1]), crc_ref(buf, got));
    }
    memset(d, 0, sizeof d);
    d[0] = 0xA1;
    assert_true(no_answer(d));
    return (long)got;
}

static void fill(uint8_t *p, uint32_t n, uint32_t seed)
{
    uint32_t i;
    for (i = 0; i < n; i++) {
        seed = seed * 1103515245u + 12345u;
        p[i] = (uint8_t)(seed >> 16);
    }
}

/* ------------------------------------------------------------------ tests */

static void test_crc16_is_cia301s(void **state)
{
    (void)state;
    /* the check value of x^16 + x^12 + x^5 + 1 from 0, not reflected */
    assert_int_equal(co_crc16(0, (const uint8_t *)"123456789", 9), 0x31C3);
    assert_int_equal(co_crc16(co_crc16(0, (const uint8_t *)"1234", 4), (const uint8_t *)"56789", 5), 0x31C3);
}

static void test_block_download_to_a_domain(void **state)
{
    static uint8_t data[2000];
    dl_opts_t o = {0, 0, 1, 0, 0};
    (void)state;
    fill(data, sizeof data, 1);
    assert_int_equal(block_download(DOM_RW, 0, data, sizeof data, &o), 0);
    assert_int_equal(dom.begun, 1);
    assert_int_equal(dom.begin_size, sizeof data);
    assert_int_equal(dom.ends_ok, 1);
    assert_int_equal(dom.ends_dropped, 0);
    assert_int_equal(dom.end_size, sizeof data);
    assert_int_equal(dom.out_of_order, 0);
    assert_memory_equal(dom.data, data, sizeof data);
    /* without the size indicated, without CRC; a length of a multiple of 7 */
    o.sized = 0;
    o.no_crc = 1;
    fill(data, 889, 2);
    assert_int_equal(block_download(DOM_RW, 0, data, 889, &o), 0);
    assert_int_equal(dom.begin_size, CO_DOMAIN_SIZE_UNKNOWN);
    assert_int_equal(dom.end_size, 889);
    assert_memory_equal(dom.data, data, 889);
}

static void test_block_download_repeats_a_lost_segment(void **state)
{
    static uint8_t data[1500];
    dl_opts_t o = {10, 0, 1, 0, 0};
    (void)state;
    fill(data, sizeof data, 3);
    assert_int_equal(block_download(DOM_RW, 0, data, sizeof data, &o), 0);
    assert_int_equal(dom.out_of_order, 0);
    assert_int_equal(dom.ends_ok, 1);
    assert_memory_equal(dom.data, data, sizeof data);
}

static void test_block_download_crc_error(void **state)
{
    static uint8_t data[300];
    dl_opts_t o = {0, 1, 1, 0, 0};
    (void)state;
    fill(data, sizeof data, 4);
    assert_int_equal(block_download(DOM_RW, 0, data, sizeof data, &o), CO_ABORT_CRC);
    assert_int_equal(dom.ends_ok, 0);
    assert_int_equal(dom.ends_dropped, 1);
    /* a client without CRC: the CRC field is not checked */
    o.no_crc = 1;
    assert_int_equal(block_download(DOM_RW, 0, data, sizeof data, &o), 0);
    assert_int_equal(dom.ends_ok, 1);
}

static void test_block_download_sizes_and_sequence_numbers(void **state)
{
    static uint8_t data[100];
    dl_opts_t o = {0, 0, 1, 0, 60};
    uint8_t d[8] = {0xC6, 0, 0, 0, 0, 0, 0, 0};
    hal_can_frame_t r;
    (void)state;
    fill(data, sizeof data, 5);
    /* more data than indicated */
    assert_int_equal(block_download(DOM_RW, 0, data, sizeof data, &o), CO_ABORT_LEN_HIGH);
    assert_int_equal(dom.ends_dropped, 1);
    /* less */
    o.indicated = 150;
    assert_int_equal(block_download(DOM_RW, 0, data, sizeof data, &o), CO_ABORT_LEN_LOW);
    /* the provider refuses the indicated size */
    o.indicated = DOM_CAP + 1;
    assert_int_equal(block_download(DOM_RW, 0, data, sizeof data, &o), CO_ABORT_LEN_HIGH);
    /* the provider refuses a chunk */
    o.indicated = 0;
    dom.refuse_at = 50;
    assert_int_equal(block_download(DOM_RW, 0, data, sizeof data, &o), CO_ABORT_HARDWARE);
    dom.refuse_at = 0;
    /* sequence numbers 0 and above the block size */
    co_put_u16(&d[1], DOM_RW);
    co_put_u32(&d[4], 100);
    r = request(d);
    assert_int_equal(r.data[0], 0xA4);
    memset(d, 0, sizeof d);
    d[0] = 0x00;
    r = request(d);
    assert_int_equal(abort_code(&r), CO_ABORT_SEQUENCE);
    /* the server asks for 127 segments per block: a larger number cannot be sent */
    d[0] = 0xC6;
    co_put_u16(&d[1], DOM_RW);
    co_put_u32(&d[4], 100);
    r = request(d);
    assert_int_equal(r.data[4], 127);
    memset(d, 0, sizeof d);
    d[0] = 0x80; /* the client aborts */
    assert_true(no_answer(d));
    /* a read-only domain */
    o.indicated = 0;
    assert_int_equal(block_download(DOM_RO, 0, data, 10, &o), CO_ABORT_READ_ONLY);
}

static void test_block_download_of_ordinary_objects(void **state)
{
    dl_opts_t o = {0, 0, 1, 0, 0};
    uint8_t buf[CO_OD_MAX_SIZE];
    uint8_t len = 0;
    uint8_t four[4] = {0x34, 0x12, 0, 0};
    (void)state;
    /* a string: written whole, through the object's checks, at the end */
    assert_int_equal(block_download(0x2003, 0, (const uint8_t *)"joint-1-shoulder", 16, &o), 0);
    assert_int_equal(co_node_read(&node, 0x2003, 0, buf, &len), 0);
    assert_int_equal(len, 16);
    assert_memory_equal(buf, "joint-1-shoulder", 16);
    /* longer than the object */
    assert_int_equal(block_download(0x2003, 0, (const uint8_t *)"0123456789012345678901234567", 28, &o),
                     CO_ABORT_LEN_HIGH);
    assert_int_equal(co_node_read(&node, 0x2003, 0, buf, &len), 0);
    assert_memory_equal(buf, "joint-1-shoulder", 16); /* unchanged */
    /* a number of the wrong length, and of the right one */
    assert_int_equal(block_download(0x1017, 0, four, 4, &o), CO_ABORT_LEN_HIGH);
    assert_int_equal(block_download(0x1017, 0, four, 2, &o), 0);
    assert_int_equal(node.ram.hb_producer_ms, 0x1234);
    /* unknown object, constant */
    assert_int_equal(block_download(0x5FFF, 0, four, 2, &o), CO_ABORT_NO_OBJECT);
    assert_int_equal(block_download(0x1008, 0, four, 2, &o), CO_ABORT_READ_ONLY);
}

static void test_block_upload_of_a_domain(void **state)
{
    static uint8_t out[2100];
    long got;
    (void)state;
    dom.size = 2000;
    fill(dom.data, dom.size, 6);
    got = block_upload(DOM_RO, 0, out, sizeof out, 127, 0);
    assert_int_equal(got, 2000);
    assert_memory_equal(out, dom.data, 2000);
    /* small blocks, a length that fills the last segment */
    dom.size = 700;
    got = block_upload(DOM_RW, 0, out, sizeof out, 9, 0);
    assert_int_equal(got, 700);
    assert_memory_equal(out, dom.data, 700);
    /* empty */
    dom.size = 0;
    assert_int_equal(block_upload(DOM_RO, 0, out, sizeof out, 127, 0), 0);
}

static void test_block_upload_repeats_what_was_not_acknowledged(void **state)
{
    static uint8_t out[1100];
    long got;
    (void)state;
    dom.size = 1000;
    fill(dom.data, dom.size, 7);
    got = block_upload(DOM_RO, 0, out, sizeof out, 40, 25); /* 15 of the first 40 repeated */
    assert_int_equal(got, 1000);
    assert_memory_equal(out, dom.data, 1000); /* and the CRC (checked by the client) is of each byte once */
}

static void test_block_upload_paced_per_tick(void **state)
{
    uint8_t d[8] = {0xA4, 0, 0, 0, 127, 0, 0, 0};
    hal_can_frame_t seg[160];
    hal_can_frame_t r;
    int n;
    (void)state;
    dom.size = 2000;
    co_put_u16(&d[1], DOM_RO);
    r = request(d);
    assert_int_equal(r.data[0], 0xC6);
    assert_int_equal(co_get_u32(&r.data[4]), 2000);
    memset(d, 0, sizeof d);
    d[0] = 0xA3;
    rx8(d);
    n = answers(seg, 160);
    assert_int_equal(n, CO_SDO_BLOCK_BURST);
    co_node_tick(&node, 1250);
    assert_int_equal(answers(seg, 160), CO_SDO_BLOCK_BURST);
}

static void test_block_upload_aborts(void **state)
{
    uint8_t d[8] = {0xA4, 0, 0, 0, 0, 0, 0, 0};
    hal_can_frame_t r;
    int i;
    (void)state;
    dom.size = 100;
    co_put_u16(&d[1], DOM_RO);
    /* block sizes 0 and 128 */
    r = request(d);
    assert_int_equal(abort_code(&r), CO_ABORT_BLOCK_SIZE);
    d[4] = 128;
    r = request(d);
    assert_int_equal(abort_code(&r), CO_ABORT_BLOCK_SIZE);
    /* an acknowledgement of more segments than were sent, of block size 0 */
    d[4] = 5;
    r = request(d);
    assert_int_equal(r.data[0], 0xC6);
    memset(d, 0, sizeof d);
    d[0] = 0xA3;
    rx8(d);
    for (i = 0; i < 4; i++) {
        co_node_tick(&node, 1250);
    }
    rec.n_tx = 0;
    d[0] = 0xA2;
    d[1] = 6;
    d[2] = 5;
    r = request(d);
    assert_int_equal(abort_code(&r), CO_ABORT_SEQUENCE);
    d[0] = 0xA4;
    co_put_u16(&d[1], DOM_RO);
    d[3] = 0;
    d[4] = 5;
    r = request(d);
    memset(d, 0, sizeof d);
    d[0] = 0xA3;
    rx8(d);
    for (i = 0; i < 4; i++) {
        co_node_tick(&node, 1250);
    }
    rec.n_tx = 0;
    d[0] = 0xA2;
    d[1] = 5;
    d[2] = 0;
    r = request(d);
    assert_int_equal(abort_code(&r), CO_ABORT_BLOCK_SIZE);
    /* a request that does not belong to the state: an expedited download in the middle */
    d[0] = 0xA4;
    co_put_u16(&d[1], DOM_RO);
    d[4] = 5;
    r = request(d);
    d[0] = 0x23;
    r = request(d);
    assert_int_equal(abort_code(&r), CO_ABORT_COMMAND);
    /* a write-only direction: the read-only domain downloaded; a domain without a provider */
    node.domain[1].ops = NULL;
    memset(d, 0, sizeof d);
    d[0] = 0xA4;
    co_put_u16(&d[1], DOM_RO);
    d[4] = 5;
    r = request(d);
    assert_int_equal(abort_code(&r), CO_ABORT_NO_DATA);
}

static void test_block_timeouts_and_client_aborts(void **state)
{
    uint8_t d[8] = {0xC6, 0, 0, 0, 100, 0, 0, 0};
    hal_can_frame_t r;
    int i;
    (void)state;
    co_put_u16(&d[1], DOM_RW);
    r = request(d);
    assert_int_equal(r.data[0], 0xA4);
    memset(d, 0, sizeof d);
    d[0] = 1;
    assert_true(no_answer(d));
    for (i = 0; i < 799; i++) {
        co_node_tick(&node, 1250);
    }
    assert_int_equal(answers(&r, 1), 0);
    co_node_tick(&node, 1250);
    assert_int_equal(answers(&r, 1), 1);
    assert_int_equal(abort_code(&r), CO_ABORT_TIMEOUT);
    assert_int_equal(dom.ends_dropped, 1);
    /* the client aborts in the middle: no answer, the domain drops it */
    d[0] = 0xC6;
    co_put_u16(&d[1], DOM_RW);
    d[3] = 0;
    co_put_u32(&d[4], 100);
    r = request(d);
    memset(d, 0, sizeof d);
    d[0] = 1;
    assert_true(no_answer(d));
    d[0] = 0x80;
    co_put_u32(&d[4], 0x08000000u);
    assert_true(no_answer(d));
    assert_int_equal(dom.ends_dropped, 2);
    /* the server is idle again: a segment is a protocol error */
    memset(d, 0, sizeof d);
    d[0] = 0x01;
    r = request(d);
    assert_int_equal(abort_code(&r), CO_ABORT_COMMAND);
    /* upload: time out while waiting for the acknowledgement */
    dom.size = 20;
    d[0] = 0xA4;
    co_put_u16(&d[1], DOM_RO);
    d[3] = 0;
    d[4] = 10;
    r = request(d);
    memset(d, 0, sizeof d);
    d[0] = 0xA3;
    rx8(d);
    rec.n_tx = 0;
    for (i = 0; i < 800; i++) {
        co_node_tick(&node, 1250);
    }
    assert_int_equal(answers(&r, 1), 1);
    assert_int_equal(abort_code(&r), CO_ABORT_TIMEOUT);
    /* NMT reset communication drops a domain download in progress */
    d[0] = 0xC6;
    co_put_u16(&d[1], DOM_RW);
    d[3] = 0;
    co_put_u32(&d[4], 100);
    r = request(d);
    {
        hal_can_frame_t f;
        memset(&f, 0, sizeof f);
        f.dlc = 2;
        f.data[0] = CO_NMT_CS_RESET_COMM;
        f.data[1] = NODE;
        (void)co_node_on_frame(&node, &f);
    }
    assert_int_equal(dom.ends_dropped, 3);
}

/* a block upload of 127 segments of a 2,000-byte domain, ticked every tick_us until the block is out;
 * then idle for idle_ticks ticks (no answer), and one more: the timeout's abort */
static void block_out_then_timeout(uint32_t tick_us, int idle_ticks)
{
    uint8_t d[8] = {0xA4, 0, 0, 0, 127, 0, 0, 0};
    hal_can_frame_t seg[160];
    hal_can_frame_t r;
    int got;
    int i;
    dom.size = 2000;
    co_put_u16(&d[1], DOM_RO);
    r = request(d);
    assert_int_equal(r.data[0], 0xC6);
    memset(d, 0, sizeof d);
    d[0] = 0xA3;
    rx8(d);
    got = answers(seg, 160);
    for (i = 0; i < 40 && got < 127; i++) {
        co_node_tick(&node, tick_us);
        got += answers(&seg[got], 160 - got);
    }
    assert_int_equal(got, 127);
    assert_int_equal(seg[126].data[0], 127);
    for (i = 0; i < idle_ticks; i++) {
        co_node_tick(&node, tick_us);
    }
    assert_int_equal(answers(&r, 1), 0);
    co_node_tick(&node, tick_us);
    assert_int_equal(answers(&r, 1), 1);
    assert_int_equal(abort_code(&r), CO_ABORT_TIMEOUT);
}

static void test_sdo_timeout_counts_from_the_last_frame(void **state)
{
    (void)state;
    /* 127 segments paced CO_SDO_BLOCK_BURST a tick take 1.24 s at 40 ms a tick (a late loop's
     * catch-up): the block goes out whole, then the ack has the full second */
    block_out_then_timeout(40000u, 24);
    /* the application's limit: 3 s */
    node.sdo_timeout_us = 3000000u;
    block_out_then_timeout(40000u, 74);
}

static void test_protocol_switch_and_ordinary_upload(void **state)
{
    uint8_t d[8] = {0xA4, 0, 0, 0, 20, 16, 0, 0};
    static uint8_t out[64];
    hal_can_frame_t r;
    (void)state;
    /* 0x1008 (16 bytes) with a switch threshold of 16: a normal segmented upload */
    co_put_u16(&d[1], 0x1008);
    r = request(d);
    assert_int_equal(r.data[0], 0x41);
    assert_int_equal(co_get_u32(&r.data[4]), 16);
    /* and by block */
    assert_int_equal(block_upload(0x1008, 0, out, sizeof out, 127, 0), 16);
    assert_memory_equal(out, "HAAC joint drive", 16);
    /* a 4-byte value by block */
    assert_int_equal(block_upload(0x1000, 0, out, sizeof out, 127, 0), 4);
    assert_int_equal(co_get_u32(out), 0x00020192u);
    assert_int_equal(block_upload(0x5FFF, 0, out, sizeof out, 127, 0), -(long)CO_ABORT_NO_OBJECT);
}

static void test_domain_by_expedited_and_segmented_sdo(void **state)
{
    uint8_t d[8];
    hal_can_frame_t r;
    uint32_t i, toggle = 0;
    (void)state;
    /* expedited download of 3 bytes */
    memset(d, 0, sizeof d);
    d[0] = 0x27; /* e, s, n = 1 */
    co_put_u16(&d[1], DOM_RW);
    d[4] = 0xAA;
    d[5] = 0xBB;
    d[6] = 0xCC;
    r = request(d);
    assert_int_equal(r.data[0], 0x60);
    assert_int_equal(dom.end_size, 3);
    assert_int_equal(dom.data[2], 0xCC);
    /* segmented download of 20 bytes: three chunks, in order */
    d[0] = 0x21;
    co_put_u32(&d[4], 20);
    r = request(d);
    assert_int_equal(r.data[0], 0x60);
    for (i = 0; i < 20; i += 7) {
        uint32_t n = 20 - i > 7 ? 7 : 20 - i;
        memset(d, 0, sizeof d);
        d[0] = (uint8_t)((toggle << 4) | ((7 - n) << 1) | (i + n >= 20 ? 1 : 0));
        memset(&d[1], (int)(0x10 + i), n);
        r = request(d);
        assert_int_equal(r.data[0], 0x20 | (toggle << 4));
        toggle ^= 1u;
    }
    assert_int_equal(dom.end_size, 20);
    assert_int_equal(dom.out_of_order, 0);
    assert_int_equal(dom.data[19], 0x10 + 14);
    /* expedited upload of 3 bytes, segmented of 20 */
    dom.size = 3;
    memset(d, 0, sizeof d);
    d[0] = 0x40;
    co_put_u16(&d[1], DOM_RO);
    r = request(d);
    assert_int_equal(r.data[0], 0x47); /* e, s, n = 1 */
    dom.size = 20;
    r = request(d);
    assert_int_equal(r.data[0], 0x41);
    assert_int_equal(co_get_u32(&r.data[4]), 20);
    /* the domain through the node's own access path: refused */
    {
        uint8_t buf[CO_OD_MAX_SIZE];
        uint8_t len;
        assert_int_equal(co_node_read(&node, DOM_RO, 0, buf, &len), CO_ABORT_ACCESS);
        assert_int_equal(co_node_write(&node, DOM_RW, 0, buf, 1), CO_ABORT_ACCESS);
    }
    /* a provider on something that is not a domain */
    assert_int_equal(co_node_domain(&node, 0x1017, 0, &dom_ops, &dom), HAAC_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc16_is_cia301s),
        cmocka_unit_test_setup(test_block_download_to_a_domain, setup),
        cmocka_unit_test_setup(test_block_download_repeats_a_lost_segment, setup),
        cmocka_unit_test_setup(test_block_download_crc_error, setup),
        cmocka_unit_test_setup(test_block_download_sizes_and_sequence_numbers, setup),
        cmocka_unit_test_setup(test_block_download_of_ordinary_objects, setup),
        cmocka_unit_test_setup(test_block_upload_of_a_domain, setup),
        cmocka_unit_test_setup(test_block_upload_repeats_what_was_not_acknowledged, setup),
        cmocka_unit_test_setup(test_block_upload_paced_per_tick, setup),
        cmocka_unit_test_setup(test_block_upload_aborts, setup),
        cmocka_unit_test_setup(test_block_timeouts_and_client_aborts, setup),
        cmocka_unit_test_setup(test_sdo_timeout_counts_from_the_last_frame, setup),
        cmocka_unit_test_setup(test_protocol_switch_and_ordinary_upload, setup),
        cmocka_unit_test_setup(test_domain_by_expedited_and_segmented_sdo, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
