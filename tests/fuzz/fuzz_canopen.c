/*
 * fuzz_canopen.c - libFuzzer harness over the CANopen stack's receive paths
 * (firmware/canopen: NMT, SDO server, RPDO, SYNC, heartbeat consumer) with
 * the generated dictionary, behind an application that records what the
 * node sends and reacts to the node's events as the drive does (an exit's
 * TPDOs at once, reset communication). The drive on CANopen is fuzzed through the drive's own
 * harness (fuzz_drive.c, protocol bit); this one reaches the stack's corners
 * faster and checks the stack's own invariants after every event:
 *
 *   - every frame sent has an 11-bit id and DLC <= 8; SDO answers go to
 *     0x580 + node-ID with DLC 8, at most one per request, none for a
 *     client abort and none outside pre-operational / operational; an abort
 *     carries one of the codes co_od.h names;
 *   - PDO frames go out in operational only, with the length of their
 *     mapping; heartbeats carry a valid NMT state; EMCY frames have DLC 8;
 *   - every RAM entry with limits holds a value within them; the error
 *     register's generic bit is set exactly when another bit is;
 *   - a valid PDO's mapping resolves to mappable RAM objects of its
 *     direction and at most 8 bytes;
 *   - the receive filters' list (co_node_rx_ids) holds the SYNC COB-ID
 *     and every valid RPDO's (LSS-only: 0x7E5 alone);
 *   - a DOMAIN (0x2006, a buffer of the harness) is written in order
 *     without gaps and read within its size, begin/end paired; a block
 *     download the server ends with success put exactly its bytes there,
 *     and had the right CRC if it had one;
 *   - LSS answers go to 0x7E4 with DLC 8, at most one per request; a node
 *     without a node-ID (LSS-only) sends nothing else.
 *
 * Input: byte 0 node-ID (1 + b % 127), byte 1 bit 0 start operational,
 * bit 1 no node-ID (LSS-only), bit 2 the LSS store fails, bits 3-7 the
 * DOMAIN's length (x 13 bytes), then operations (op = byte % OP_COUNT) with
 * their arguments (missing bytes read 0):
 *   OP_FRAME   sel, dlc, data[8]: id = ids[sel % N] (+ raw 11-bit if sel >= 0xF0)
 *   OP_TICKS   n: 1 + n % 64 periods of 1250 us
 *   OP_WRITE   entry u16, len, data[4]: an expedited SDO download of an entry
 *   OP_READ    entry u16, segments: an SDO upload and up to segments % 8 segments
 *   OP_SEG     len, data[...]: a segmented SDO download of the next entry
 *   OP_NMT     cs selector, target (0 all, 1 this node, 2 another)
 *   OP_SYNC    counter
 *   OP_LSS     cs selector (raw if >= 0xE0), dlc selector, data[7]: to 0x7E5
 *   OP_BLKDN   entry u16, len, flags: a block download (flags bit 0 CRC,
 *              1 size indicated, 2 a wrong CRC, 3 a sequence number skipped,
 *              4 a wrong unused-byte count in the end), the blocks as the
 *              server acknowledges them
 *   OP_BLKUP   entry u16, blksize, flags: a block upload (bit 0 CRC, bit 1
 *              protocol switch threshold 4, bit 2 acknowledge a lower
 *              sequence number once), ticks until the server's end
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "co_node.h"
#include "co_int.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define CHECK(cond, ...)                                                                 \
    do {                                                                                 \
        if (!(cond)) {                                                                   \
            fprintf(stderr, "fuzz_canopen: invariant violated: %s\n  ", #cond);          \
            fprintf(stderr, __VA_ARGS__);                                                \
            fprintf(stderr, "\n");                                                       \
            abort();                                                                     \
        }                                                                                \
    } while (0)

enum { OP_FRAME, OP_TICKS, OP_WRITE, OP_READ, OP_SEG, OP_NMT, OP_SYNC, OP_LSS, OP_BLKDN, OP_BLKUP, OP_COUNT };

static co_node_t g_node;
static hal_can_frame_t g_tx[256];
static uint32_t g_n_tx;
static float g_app_real[0x200][5];
static uint8_t g_app_u8[0x100];
static const uint8_t *g_in;
static size_t g_len;
static size_t g_pos;
static int g_trace = -1; /* FUZZ_TRACE=1: print every frame in and out */
static uint8_t g_dom[416];     /* the DOMAIN's bytes                        */
static uint32_t g_dom_len;     /* its length (upload)                       */
static uint32_t g_dom_at;      /* download: bytes written since begin       */
static int g_dom_open;         /* download: between begin and end           */
static uint8_t g_lss_fail;     /* the LSS store answers 2                   */
static int g_lss_only;         /* no node-ID before and after the event     */

static uint8_t next(void) { return g_pos < g_len ? g_in[g_pos++] : 0u; }

static void app_send(void *user, const hal_can_frame_t *f)
{
    (void)user;
    CHECK(f->id <= 0x7FFu && f->dlc <= 8u, "frame id 0x%X dlc %u", (unsigned)f->id, f->dlc);
    if (g_n_tx < sizeof g_tx / sizeof g_tx[0]) {
        g_tx[g_n_tx++] = *f;
    }
}

static uint32_t app_read(void *user, const co_od_entry_t *e, uint8_t *buf, uint8_t *len)
{
    (void)user;
    memset(buf, 0, 4);
    if (e->type == CO_REAL32 && e->index >= 0x2100u && e->index < 0x2300u) {
        memcpy(buf, &g_app_real[e->index - 0x2100u][e->sub % 5u], 4);
    } else if (e->type == CO_VISIBLE_STRING) {
        memcpy(buf, "fuzz", 4);
        *len = 4;
        return 0;
    } else {
        buf[0] = g_app_u8[e->index & 0xFFu];
    }
    *len = e->size;
    return 0;
}

static uint32_t app_write(void *user, const co_od_entry_t *e, const uint8_t *buf, uint8_t len)
{
    (void)user;
    CHECK(len <= CO_OD_MAX_SIZE, "write of %u bytes", len);
    if (e->type == CO_REAL32 && e->index >= 0x2100u && e->index < 0x2300u && len == 4u) {
        float f;
        memcpy(&f, buf, 4);
        if (!(f == f)) {
            return CO_ABORT_VALUE; /* as the drive refuses NaN */
        }
        g_app_real[e->index - 0x2100u][e->sub % 5u] = f;
    } else if (e->loc == CO_LOC_APP && len >= 1u) {
        g_app_u8[e->index & 0xFFu] = buf[0];
    }
    return 0;
}

static void app_sync(void *user, uint32_t cycles, uint8_t counter)
{
    (void)user;
    (void)counter;
    CHECK(g_node.nmt == CO_NMT_OPERATIONAL && cycles >= 1u && cycles <= 240u, "SYNC to the application: %u cycles",
          (unsigned)cycles);
}

/* As the drive reacts: leaving operational or the master's heartbeat lost
 * sends the torque demand's TPDOs at once; reset communication reloads the
 * communication area. */
static void app_event(void *user, co_event_t ev, uint32_t arg)
{
    (void)user;
    if ((ev == CO_EV_NMT && arg != (uint32_t)CO_NMT_OPERATIONAL) || ev == CO_EV_HB_LOST) {
        co_node_tpdo_send(&g_node, HAAC_OD_TORQUE_DEMAND);
    } else if (ev == CO_EV_RESET_COMM) {
        co_node_tpdo_send(&g_node, HAAC_OD_TORQUE_DEMAND);
        haac_od_defaults(&g_node.ram, g_node.node_id, HAAC_OD_AREA_COMM);
    }
}

static const co_app_t app = {NULL, app_send, app_read, app_write, app_sync, app_event};

static uint32_t dom_size(void *user, uint32_t *size)
{
    (void)user;
    *size = g_dom_len;
    return g_dom_len == 0u ? CO_ABORT_NO_DATA : CO_ABORT_NONE;
}

static uint32_t dom_read(void *user, uint32_t offset, uint8_t *buf, uint32_t len)
{
    (void)user;
    CHECK(offset <= g_dom_len && len <= g_dom_len - offset, "domain read %u at %u of %u", (unsigned)len,
          (unsigned)offset, (unsigned)g_dom_len);
    memcpy(buf, &g_dom[offset], len);
    return CO_ABORT_NONE;
}

static uint32_t dom_begin(void *user, uint32_t size)
{
    (void)user;
    CHECK(!g_dom_open, "domain begin twice");
    if (size != CO_DOMAIN_SIZE_UNKNOWN && size > sizeof g_dom) {
        return CO_ABORT_LEN_HIGH;
    }
    g_dom_open = 1;
    g_dom_at = 0u;
    return CO_ABORT_NONE;
}

static uint32_t dom_write(void *user, uint32_t offset, const uint8_t *buf, uint32_t len)
{
    (void)user;
    CHECK(g_dom_open && offset == g_dom_at, "domain write at %u, %u written", (unsigned)offset, (unsigned)g_dom_at);
    if (len > sizeof g_dom - offset) {
        return CO_ABORT_LEN_HIGH;
    }
    memcpy(&g_dom[offset], buf, len);
    g_dom_at += len;
    return CO_ABORT_NONE;
}

static uint32_t dom_end(void *user, uint32_t size, int complete)
{
    (void)user;
    CHECK(g_dom_open, "domain end without begin");
    g_dom_open = 0;
    if (complete) {
        CHECK(size == g_dom_at, "domain complete with %u bytes, %u written", (unsigned)size, (unsigned)g_dom_at);
        g_dom_len = size;
    }
    return CO_ABORT_NONE;
}

static const co_domain_ops_t dom_ops = {dom_size, dom_read, dom_begin, dom_write, dom_end};

static int lss_rate_ok(void *user, uint16_t kbit)
{
    (void)user;
    return kbit == 1000u || kbit == 500u || kbit == 250u || kbit == 125u;
}

static void lss_pending(void *user, uint8_t node_id, uint16_t kbit)
{
    (void)user;
    CHECK((node_id >= 1u && node_id <= 127u) || node_id == CO_NODE_ID_UNCONFIGURED, "LSS pending node-ID %u",
          node_id);
    CHECK(kbit == 0u || lss_rate_ok(NULL, kbit), "LSS pending %u kbit/s", kbit);
}

static uint8_t lss_store(void *user, uint8_t node_id, uint16_t kbit)
{
    lss_pending(user, node_id, kbit);
    return g_lss_fail ? 2u : 0u;
}

static const co_lss_ops_t lss_ops = {lss_rate_ok, lss_pending, lss_store};

static const uint32_t known_abort[] = {
    CO_ABORT_TOGGLE, CO_ABORT_TIMEOUT, CO_ABORT_COMMAND, CO_ABORT_ACCESS, CO_ABORT_WRITE_ONLY,
    CO_ABORT_READ_ONLY, CO_ABORT_NO_OBJECT, CO_ABORT_NO_MAP, CO_ABORT_MAP_LEN, CO_ABORT_INCOMPATIBLE,
    CO_ABORT_HARDWARE, CO_ABORT_TYPE_LEN, CO_ABORT_LEN_HIGH, CO_ABORT_LEN_LOW, CO_ABORT_NO_SUB, CO_ABORT_VALUE,
    CO_ABORT_VALUE_HIGH, CO_ABORT_VALUE_LOW, CO_ABORT_GENERAL, CO_ABORT_STORE, CO_ABORT_STATE,
    CO_ABORT_BLOCK_SIZE, CO_ABORT_SEQUENCE, CO_ABORT_CRC, CO_ABORT_NO_DATA,
};

static int pdo_cob(const co_node_t *n, uint32_t id, uint8_t *bytes)
{
    uint8_t i;
    for (i = 0u; i < CO_TPDO_COUNT; i++) {
        if (n->tpdo[i].valid && (n->ram.tpdo_comm[i].cob_id & CO_COB_ID_MASK) == id) {
            *bytes = n->tpdo[i].bytes;
            return 1;
        }
    }
    return 0;
}

/* The invariants after an event; sdo_request: 1 if the event was an SDO
 * request that needs an answer, 0 if none may come, -1 unknown. */
static void check(co_nmt_state_t nmt_before, int sdo_request)
{
    const co_node_t *n = &g_node;
    uint32_t i;
    int answers = 0;
    int lss_answers = 0;

    for (i = 0; i < g_n_tx; i++) {
        const hal_can_frame_t *f = &g_tx[i];
        uint8_t bytes;
        if (f->id == CO_LSS_RESPONSE_ID) {
            lss_answers++;
            CHECK(f->dlc == 8u, "LSS answer with DLC %u", f->dlc);
        } else if (g_lss_only) {
            CHECK(0, "an LSS-only node sent 0x%03X", (unsigned)f->id);
        } else if (f->id == 0x580u + n->node_id) {
            answers++;
            CHECK(f->dlc == 8u, "SDO answer with DLC %u", f->dlc);
            if (f->data[0] == 0x80u) {
                uint32_t code = co_get_u32(&f->data[4]);
                size_t k;
                int known = 0;
                for (k = 0; k < sizeof known_abort / sizeof known_abort[0]; k++) {
                    known |= code == known_abort[k];
                }
                CHECK(known, "SDO abort code 0x%08X", (unsigned)code);
            }
        } else if (f->id == 0x700u + n->node_id) {
            CHECK(f->dlc == 1u && (f->data[0] == 0x00u || f->data[0] == 0x04u || f->data[0] == 0x05u ||
                                   f->data[0] == 0x7Fu),
                  "heartbeat DLC %u state 0x%02X", f->dlc, f->data[0]);
        } else if (f->id == (n->ram.emcy_cob_id & CO_COB_ID_MASK)) {
            /* 0x1014 may share a TPDO's COB-ID (CiA 301 leaves that to the master): either frame */
            CHECK(f->dlc == 8u || (pdo_cob(n, f->id, &bytes) && f->dlc == bytes), "EMCY with DLC %u", f->dlc);
        } else if (pdo_cob(n, f->id, &bytes)) {
            CHECK(nmt_before == CO_NMT_OPERATIONAL || n->nmt == CO_NMT_OPERATIONAL, "TPDO 0x%X outside operational",
                  (unsigned)f->id);
            CHECK(f->dlc == bytes, "TPDO 0x%X with DLC %u, mapped %u", (unsigned)f->id, f->dlc, bytes);
        }
    }
    CHECK(lss_answers <= 1, "%d LSS answers to one event", lss_answers);
    if (sdo_request >= 0) {
        int serving = nmt_before == CO_NMT_PRE_OPERATIONAL || nmt_before == CO_NMT_OPERATIONAL;
        CHECK(answers == (serving ? sdo_request : 0), "%d SDO answers to a request (expected %d, NMT 0x%02X)",
              answers, serving ? sdo_request : 0, nmt_before);
    }
    /* the dictionary's values within their limits */
    for (i = 0; i < n->od.def->count; i++) {
        const co_od_entry_t *e = &n->od.def->entries[i];
        if (e->loc == CO_LOC_RAM && e->limit != 0u) {
            int64_t v = co_od_int(&n->od, e);
            const co_od_limit_t *l = &n->od.def->limits[e->limit];
            CHECK(v >= l->min && v <= l->max, "0x%04X:%u = %lld outside [%lld, %lld]", e->index, e->sub,
                  (long long)v, (long long)l->min, (long long)l->max);
        }
    }
    { /* the receive filters' list holds SYNC and every valid RPDO's identifier */
        uint16_t ids[CO_RX_IDS_MAX];
        uint32_t k, count = co_node_rx_ids(n, ids, CO_RX_IDS_MAX);
        if (n->node_id == CO_NODE_ID_UNCONFIGURED) { /* LSS only: its requests alone */
            CHECK(count == 1u && ids[0] == CO_LSS_REQUEST_ID, "LSS-only receive list: %u ids", (unsigned)count);
        }
        for (i = 0; i < (n->node_id == CO_NODE_ID_UNCONFIGURED ? 0u : 1u + CO_RPDO_COUNT); i++) {
            uint32_t want = (i == 0u ? n->ram.sync_cob_id : n->ram.rpdo_comm[i - 1u].cob_id) & CO_COB_ID_MASK;
            int found = 0;
            if (i > 0u && !n->rpdo[i - 1u].valid) {
                continue;
            }
            for (k = 0; k < count; k++) {
                found |= ids[k] == want;
            }
            CHECK(found, "receive filter list (%u ids) without 0x%03X", (unsigned)count, (unsigned)want);
        }
    }
    CHECK(((n->ram.error_register & 0xFEu) != 0u) == ((n->ram.error_register & 1u) != 0u),
          "error register 0x%02X", n->ram.error_register);
    for (i = 0; i < CO_RPDO_COUNT + CO_TPDO_COUNT; i++) {
        int tx = i >= CO_RPDO_COUNT;
        const co_pdo_t *p = tx ? &n->tpdo[i - CO_RPDO_COUNT] : &n->rpdo[i];
        uint32_t k, bytes = 0;
        if (!p->valid) {
            continue;
        }
        for (k = 0; k < p->n_mapped; k++) {
            CHECK(p->map[k] != NULL && p->map[k]->loc == CO_LOC_RAM &&
                      (p->map[k]->flags & (tx ? CO_F_TPDO : CO_F_RPDO)) != 0u,
                  "PDO %u maps an entry that is not mappable", (unsigned)i);
            bytes += p->map[k]->size;
        }
        CHECK(bytes == p->bytes && bytes <= 8u, "PDO %u: %u mapped bytes, %u recorded", (unsigned)i, (unsigned)bytes,
              p->bytes);
    }
}

static void deliver(uint32_t id, uint8_t dlc, const uint8_t *d, int sdo_request)
{
    hal_can_frame_t f;
    co_nmt_state_t before = g_node.nmt;
    int unconfigured = g_node.node_id == CO_NODE_ID_UNCONFIGURED;
    /* inside a block download's sub-block (co_sdo.c SDO_BLK_DOWN, 3) any frame is a segment, answered
     * only at the sub-block's end: no exact count of answers, whatever the frame looks like outside it
     * (0x84, an abort's command specifier, is there segment 4, the last: answered with the block ack) */
    int in_sub_block = g_node.sdo.state == 3u;

    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    memcpy(f.data, d, dlc > 8u ? 8u : dlc);
    g_n_tx = 0;
    (void)co_node_on_frame(&g_node, &f);
    g_lss_only = unconfigured && g_node.node_id == CO_NODE_ID_UNCONFIGURED;
    if (g_trace) {
        uint32_t i;
        fprintf(stderr, "rx %03X [%u] %02X %02X %02X %02X %02X %02X %02X %02X ->", (unsigned)id, dlc, f.data[0],
                f.data[1], f.data[2], f.data[3], f.data[4], f.data[5], f.data[6], f.data[7]);
        for (i = 0; i < g_n_tx; i++) {
            fprintf(stderr, " %03X[%u]:%02X%02X%02X%02X%02X%02X%02X%02X", (unsigned)g_tx[i].id, g_tx[i].dlc,
                    g_tx[i].data[0], g_tx[i].data[1], g_tx[i].data[2], g_tx[i].data[3], g_tx[i].data[4],
                    g_tx[i].data[5], g_tx[i].data[6], g_tx[i].data[7]);
        }
        fprintf(stderr, "\n");
    }
    check(before, in_sub_block && sdo_request >= 0 ? -1 : sdo_request);
}

static const co_od_entry_t *entry_sel(uint16_t sel)
{
    if (sel == 0xFFFFu) {
        uint32_t abort_code;
        return co_od_find(g_node.od.def, HAAC_OD_PARAM_RECORD, 0u, &abort_code); /* the DOMAIN */
    }
    return &g_node.od.def->entries[sel % g_node.od.def->count];
}

/* The server's last SDO answer of the event just delivered (NULL: none). */
static const hal_can_frame_t *sdo_answer(void)
{
    uint32_t i;
    const hal_can_frame_t *got = NULL;
    for (i = 0; i < g_n_tx; i++) {
        if (g_tx[i].id == 0x580u + g_node.node_id) {
            got = &g_tx[i];
        }
    }
    return got;
}

static void block_download(uint8_t node_id)
{
    const co_od_entry_t *e = entry_sel((uint16_t)(next() | (next() << 8)));
    uint32_t len = next();
    uint8_t flags = next();
    uint8_t payload[256];
    uint8_t d[8];
    const hal_can_frame_t *a;
    uint32_t at = 0u, i;
    uint8_t blksize;
    uint16_t crc;

    for (i = 0; i < len; i++) {
        payload[i] = next();
    }
    memset(d, 0, sizeof d);
    d[0] = (uint8_t)(0xC0u | ((flags & 1u) << 2) | (flags & 2u));
    co_put_u16(&d[1], e->index);
    d[3] = e->sub;
    co_put_u32(&d[4], len);
    deliver(0x600u + node_id, 8, d, 1);
    a = sdo_answer();
    if (a == NULL || (a->data[0] & 0xE3u) != 0xA0u) {
        return;
    }
    blksize = a->data[4];
    CHECK(blksize >= 1u && blksize <= 127u, "block download: blksize %u", blksize);
    while (1) {
        uint32_t start = at;
        uint8_t seq;
        int last = 0;
        for (seq = 1u; seq <= blksize && !last; seq++) {
            uint32_t n = len - at > 7u ? 7u : len - at;
            last = at + n >= len;
            memset(d, 0, sizeof d);
            d[0] = (uint8_t)((last ? 0x80u : 0u) | ((flags & 8u) != 0u && seq == 2u ? seq + 1u : seq));
            memcpy(&d[1], &payload[at], n);
            at += n;
            deliver(0x600u + node_id, 8, d, -1);
            if (sdo_answer() != NULL && sdo_answer()->data[0] == 0x80u) {
                return;
            }
        }
        a = sdo_answer();
        if (a == NULL || a->data[0] != 0xA2u) {
            return; /* no acknowledgement: the server waits for more or timed out */
        }
        CHECK(a->data[1] < seq, "block download: ack of segment %u, %u sent", a->data[1], seq - 1u);
        at = start + 7u * a->data[1];
        if (at > len) {
            at = len;
        }
        blksize = a->data[2];
        CHECK(blksize >= 1u && blksize <= 127u, "block download: next blksize %u", blksize);
        if (last && a->data[1] == seq - 1u) {
            break;
        }
        if (g_pos >= g_len && (flags & 8u) != 0u) {
            return;
        }
    }
    crc = co_crc16(0u, payload, len);
    if ((flags & 4u) != 0u) {
        crc ^= 0x1234u;
    }
    memset(d, 0, sizeof d);
    d[0] = (uint8_t)(0xC1u | (((flags & 16u) != 0u ? 3u : (7u - (len % 7u == 0u && len ? 7u : len % 7u))) << 2));
    co_put_u16(&d[1], crc);
    deliver(0x600u + node_id, 8, d, 1);
    a = sdo_answer();
    if (a != NULL && a->data[0] == 0xA1u) { /* the server took it */
        CHECK((flags & 5u) != 5u, "block download with a wrong CRC taken");
        /* a wrong unused count (flags 16) is undetectable without a size (flags 2): the CRC of
         * zero bytes is zero whatever their number */
        CHECK(e->type != CO_DOMAIN || ((flags & 18u) == 16u) ||
                  (g_dom_len == len && memcmp(g_dom, payload, len) == 0),
              "block download: the DOMAIN holds other bytes than were sent");
    }
}

static void block_upload(uint8_t node_id)
{
    const co_od_entry_t *e = entry_sel((uint16_t)(next() | (next() << 8)));
    uint8_t blksize = next();
    uint8_t flags = next();
    uint8_t d[8];
    const hal_can_frame_t *a;
    uint32_t round;
    uint8_t got = 0u;
    int low_ack = (flags & 4u) != 0u;

    memset(d, 0, sizeof d);
    d[0] = (uint8_t)(0xA0u | ((flags & 1u) << 2));
    co_put_u16(&d[1], e->index);
    d[3] = e->sub;
    d[4] = blksize;
    d[5] = (flags & 2u) != 0u ? 4u : 0u;
    deliver(0x600u + node_id, 8, d, 1);
    a = sdo_answer();
    if (a == NULL || (a->data[0] & 0xF9u) != 0xC0u) {
        return; /* an abort, or an expedited/segmented answer by the protocol switch */
    }
    memset(d, 0, sizeof d);
    d[0] = 0xA3u;
    deliver(0x600u + node_id, 8, d, -1);
    for (round = 0u; round < 200u; round++) {
        uint32_t i;
        int last = 0, end = 0;
        for (i = 0; i < g_n_tx; i++) {
            const hal_can_frame_t *f = &g_tx[i];
            if (f->id != 0x580u + node_id) {
                continue;
            }
            if (f->data[0] == 0x80u) {
                return;
            }
            if ((f->data[0] & 0xE3u) == 0xC1u) {
                end = 1;
            } else {
                got = (uint8_t)(f->data[0] & 0x7Fu);
                CHECK(got >= 1u && got <= blksize, "block upload: segment %u of %u", got, blksize);
                last |= (f->data[0] & 0x80u) != 0u;
            }
        }
        if (end) {
            memset(d, 0, sizeof d);
            d[0] = 0xA1u;
            deliver(0x600u + node_id, 8, d, 0);
            return;
        }
        if (last || (got == blksize && got != 0u)) {
            memset(d, 0, sizeof d);
            d[0] = 0xA2u;
            d[1] = low_ack && got > 1u ? (uint8_t)(got - 1u) : got;
            low_ack = 0;
            d[2] = blksize; /* the same size again, as canopen's client asks */
            got = 0u;
            deliver(0x600u + node_id, 8, d, -1);
            continue;
        }
        g_n_tx = 0;
        g_lss_only = g_node.node_id == CO_NODE_ID_UNCONFIGURED;
        co_node_tick(&g_node, 1250u);
        check(g_node.nmt, -1);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t node_id;
    uint8_t d[8];
    uint32_t guard = 0;

    if (g_trace < 0) {
        g_trace = getenv("FUZZ_TRACE") != NULL;
    }
    g_in = data;
    g_len = size;
    g_pos = 0;
    memset(g_app_real, 0, sizeof g_app_real);
    memset(g_app_u8, 0, sizeof g_app_u8);
    node_id = (uint8_t)(1u + next() % 127u);
    {
        uint8_t b = next();
        uint32_t i;
        if ((b & 2u) != 0u) {
            node_id = CO_NODE_ID_UNCONFIGURED;
        }
        g_lss_fail = (uint8_t)((b & 4u) != 0u);
        g_dom_len = 13u * (uint32_t)(b >> 3);
        g_dom_open = 0;
        for (i = 0; i < sizeof g_dom; i++) {
            g_dom[i] = (uint8_t)(i * 7u + 1u);
        }
        CHECK(co_node_init(&g_node, node_id, &app) == HAAC_OK, "init");
        CHECK(co_node_domain(&g_node, HAAC_OD_PARAM_RECORD, 0u, &dom_ops, NULL) == HAAC_OK, "domain");
        co_node_lss(&g_node, &lss_ops, NULL);
        g_n_tx = 0;
        g_lss_only = node_id == CO_NODE_ID_UNCONFIGURED;
        co_node_start(&g_node);
        check(CO_NMT_PRE_OPERATIONAL, -1);
        if ((b & 1u) != 0u) {
            uint8_t start[2] = {CO_NMT_CS_START, 0};
            deliver(0x000, 2, start, -1);
        }
    }
    while (g_pos < g_len && guard++ < 4096u) {
        uint8_t op = (uint8_t)(next() % OP_COUNT);
        uint8_t i;
        switch (op) {
        case OP_FRAME: {
            static const uint16_t ids_base[] = {0x000, 0x080, 0x600, 0x200, 0x300, 0x400, 0x500, 0x700, 0x77F};
            uint8_t sel = next();
            uint8_t dlc = (uint8_t)(next() % 10u);
            uint32_t id;
            for (i = 0; i < 8u; i++) {
                d[i] = next();
            }
            if (sel >= 0xF0u) {
                id = ((uint32_t)next() | ((uint32_t)next() << 8)) & 0x7FFu;
            } else {
                id = ids_base[sel % (sizeof ids_base / sizeof ids_base[0])];
                if (id >= 0x200u && id < 0x700u) {
                    id += g_node.node_id;
                }
                if (sel % 16u == 15u) {
                    id = g_node.ram.rpdo_comm[sel % CO_RPDO_COUNT].cob_id & CO_COB_ID_MASK;
                }
            }
            deliver(id, dlc, d, id == 0x600u + g_node.node_id && dlc == 8u && (d[0] >> 5) != 4u ? 1 : (id == 0x600u + g_node.node_id ? 0 : -1));
            break;
        }
        case OP_TICKS: {
            uint8_t n = (uint8_t)(1u + next() % 64u);
            co_nmt_state_t before = g_node.nmt;
            g_n_tx = 0;
            g_lss_only = g_node.node_id == CO_NODE_ID_UNCONFIGURED;
            for (i = 0; i < n; i++) {
                co_node_tick(&g_node, 1250u);
            }
            check(before, -1);
            break;
        }
        case OP_WRITE: {
            const co_od_entry_t *e = entry_sel((uint16_t)(next() | (next() << 8)));
            uint8_t len = (uint8_t)(1u + next() % 4u);
            memset(d, 0, sizeof d);
            d[0] = (uint8_t)(0x23u | ((4u - len) << 2));
            co_put_u16(&d[1], e->index);
            d[3] = e->sub;
            for (i = 0; i < 4u; i++) {
                d[4 + i] = next();
            }
            deliver(0x600u + g_node.node_id, 8, d, 1);
            break;
        }
        case OP_READ: {
            const co_od_entry_t *e = entry_sel((uint16_t)(next() | (next() << 8)));
            uint8_t segs = (uint8_t)(next() % 8u);
            uint8_t t = 0;
            memset(d, 0, sizeof d);
            d[0] = 0x40u;
            co_put_u16(&d[1], e->index);
            d[3] = e->sub;
            deliver(0x600u + g_node.node_id, 8, d, 1);
            for (i = 0; i < segs; i++) {
                memset(d, 0, sizeof d);
                d[0] = (uint8_t)(0x60u | ((uint32_t)t << 4));
                t ^= 1u;
                deliver(0x600u + g_node.node_id, 8, d, 1);
            }
            break;
        }
        case OP_SEG: {
            const co_od_entry_t *e = entry_sel((uint16_t)(next() | (next() << 8)));
            uint8_t len = (uint8_t)(next() % 40u);
            uint8_t done = 0, t = 0;
            memset(d, 0, sizeof d);
            d[0] = 0x21u;
            co_put_u16(&d[1], e->index);
            d[3] = e->sub;
            co_put_u32(&d[4], len);
            deliver(0x600u + g_node.node_id, 8, d, 1);
            while (done < len) {
                uint8_t n = (uint8_t)(len - done > 7u ? 7u : len - done);
                memset(d, 0, sizeof d);
                d[0] = (uint8_t)(((uint32_t)t << 4) | ((7u - n) << 1) | (done + n >= len ? 1u : 0u));
                for (i = 0; i < n; i++) {
                    d[1 + i] = next();
                }
                done = (uint8_t)(done + n);
                t ^= 1u;
                deliver(0x600u + g_node.node_id, 8, d, 1);
            }
            break;
        }
        case OP_NMT: {
            static const uint8_t cs[] = {CO_NMT_CS_START, CO_NMT_CS_STOP, CO_NMT_CS_PRE_OP, CO_NMT_CS_RESET_COMM,
                                         CO_NMT_CS_RESET_NODE, 0x55};
            uint8_t c = cs[next() % sizeof cs];
            uint8_t target = next() % 3u;
            uint8_t m[2];
            m[0] = c;
            m[1] = target == 0u ? 0u : (target == 1u ? g_node.node_id : (uint8_t)(g_node.node_id % 127u + 1u));
            deliver(0x000, 2, m, -1);
            break;
        }
        case OP_SYNC: {
            uint8_t c = next();
            deliver(g_node.ram.sync_cob_id & CO_COB_ID_MASK, g_node.ram.sync_overflow >= 2u ? 1u : 0u, &c, -1);
            break;
        }
        case OP_LSS: {
            static const uint8_t lss_cs[] = {0x04, 0x11, 0x13, 0x15, 0x17, 0x40, 0x41, 0x42, 0x43, 0x46, 0x47,
                                             0x48, 0x49, 0x4A, 0x4B, 0x4C, 0x51, 0x5A, 0x5B, 0x5C, 0x5D, 0x5E};
            uint8_t c = next();
            uint8_t dl = next();
            d[0] = c >= 0xE0u ? next() : lss_cs[c % sizeof lss_cs];
            for (i = 1; i < 8u; i++) {
                d[i] = next();
            }
            deliver(CO_LSS_REQUEST_ID, dl >= 0xF0u ? (uint8_t)(dl % 9u) : 8u, d, -1);
            break;
        }
        case OP_BLKDN:
            block_download(g_node.node_id);
            break;
        case OP_BLKUP:
            block_upload(g_node.node_id);
            break;
        default:
            break;
        }
    }
    return 0;
}
