/*
 * test_canopen.c - the CiA 301 services of firmware/canopen over the
 * generated dictionary: OD access, NMT, heartbeat, SDO (expedited,
 * segmented, aborts, timeout), PDO (mapping by SDO as a master writes it,
 * synchronous and event-driven), SYNC with counter, EMCY. Frames in, frames
 * out, through a recording application.
 */
#include <string.h>
#include "test_support.h"
#include "co_node.h"
#include "co_int.h"

#define NODE 5u
#define MAX_TX 64

typedef struct {
    hal_can_frame_t tx[MAX_TX];
    int n_tx;
    int syncs;
    uint32_t last_cycles;
    int events[8];
    uint32_t last_arg[8];
    int writes;
    uint16_t last_write_index;
    float app_real;     /* stands in for every APP REAL32 object */
    uint8_t app_u8;
    uint32_t refuse;    /* abort code the application gives to writes */
} rec_t;

static rec_t rec;
static co_node_t node;

static void app_send(void *user, const hal_can_frame_t *f)
{
    rec_t *r = user;
    if (r->n_tx < MAX_TX) {
        r->tx[r->n_tx++] = *f;
    }
}

static uint32_t app_read(void *user, const co_od_entry_t *e, uint8_t *buf, uint8_t *len)
{
    rec_t *r = user;
    if (e->type == CO_REAL32) {
        memcpy(buf, &r->app_real, 4);
        *len = 4;
    } else if (e->type == CO_VISIBLE_STRING) {
        memcpy(buf, "test-bench", 10);
        *len = 10;
    } else {
        memset(buf, 0, 4);
        buf[0] = r->app_u8;
        *len = e->size;
    }
    return 0;
}

static uint32_t app_write(void *user, const co_od_entry_t *e, const uint8_t *buf, uint8_t len)
{
    rec_t *r = user;
    (void)len;
    r->writes++;
    r->last_write_index = e->index;
    if (r->refuse != 0u) {
        return r->refuse;
    }
    if (e->loc == CO_LOC_APP && e->type == CO_REAL32) {
        memcpy(&r->app_real, buf, 4);
    } else if (e->loc == CO_LOC_APP) {
        r->app_u8 = buf[0];
    }
    return 0;
}

static void app_sync(void *user, uint32_t cycles, uint8_t counter)
{
    rec_t *r = user;
    (void)counter;
    r->syncs++;
    r->last_cycles = cycles;
}

static void app_event(void *user, co_event_t ev, uint32_t arg)
{
    rec_t *r = user;
    r->events[ev]++;
    r->last_arg[ev] = arg;
}

static const co_app_t app = {&rec, app_send, app_read, app_write, app_sync, app_event};

static int setup(void **state)
{
    (void)state;
    memset(&rec, 0, sizeof rec);
    assert_int_equal(co_node_init(&node, NODE, &app), HAAC_OK);
    co_node_start(&node);
    return 0;
}

static void rx(uint32_t id, uint8_t dlc, const uint8_t *data)
{
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    if (dlc > 0u && data != NULL) {
        memcpy(f.data, data, dlc);
    }
    (void)co_node_on_frame(&node, &f);
}

static void nmt(uint8_t cs, uint8_t id)
{
    uint8_t d[2] = {cs, id};
    rx(0x000, 2, d);
}

/* the frames sent since the last call with this id, the last one in *out */
static int sent(uint32_t id, hal_can_frame_t *out)
{
    int i, n = 0;
    for (i = 0; i < rec.n_tx; i++) {
        if (rec.tx[i].id == id) {
            n++;
            if (out != NULL) {
                *out = rec.tx[i];
            }
        }
    }
    return n;
}

static void clear_tx(void) { rec.n_tx = 0; }

/* ---- an SDO client ---- */

static hal_can_frame_t sdo_request(const uint8_t *req)
{
    hal_can_frame_t r;
    clear_tx();
    rx(0x600 + NODE, 8, req);
    assert_int_equal(sent(0x580 + NODE, &r), 1);
    return r;
}

static uint32_t sdo_abort_code(const hal_can_frame_t *r)
{
    return r->data[0] == 0x80u ? co_get_u32(&r->data[4]) : 0u;
}

/* expedited download of len (1..4) bytes; the abort code or 0 */
static uint32_t sdo_write(uint16_t index, uint8_t sub, uint32_t value, uint8_t len)
{
    uint8_t d[8] = {0};
    hal_can_frame_t r;
    d[0] = (uint8_t)(0x23u | ((4u - len) << 2));
    co_put_u16(&d[1], index);
    d[3] = sub;
    co_put_u32(&d[4], value);
    r = sdo_request(d);
    if (r.data[0] == 0x80u) {
        return sdo_abort_code(&r);
    }
    assert_int_equal(r.data[0], 0x60);
    assert_int_equal(co_get_u16(&r.data[1]), index);
    assert_int_equal(r.data[3], sub);
    return 0;
}

static uint32_t sdo_read(uint16_t index, uint8_t sub, uint32_t *value)
{
    uint8_t d[8] = {0x40, 0, 0, 0, 0, 0, 0, 0};
    hal_can_frame_t r;
    co_put_u16(&d[1], index);
    d[3] = sub;
    r = sdo_request(d);
    if (r.data[0] == 0x80u) {
        return sdo_abort_code(&r);
    }
    assert_int_equal(r.data[0] & 0xE3, 0x43); /* expedited, size indicated */
    *value = co_get_u32(&r.data[4]);
    return 0;
}

/* segmented upload into buf; returns the length or -abort */
static long sdo_read_segmented(uint16_t index, uint8_t sub, uint8_t *buf, int max)
{
    uint8_t d[8] = {0x40, 0, 0, 0, 0, 0, 0, 0};
    hal_can_frame_t r;
    uint32_t size;
    int got = 0;
    uint8_t toggle = 0;
    co_put_u16(&d[1], index);
    d[3] = sub;
    r = sdo_request(d);
    if (r.data[0] == 0x80u) {
        return -(long)sdo_abort_code(&r);
    }
    assert_int_equal(r.data[0], 0x41);
    size = co_get_u32(&r.data[4]);
    for (;;) {
        uint8_t s[8] = {0};
        int n;
        s[0] = (uint8_t)(0x60u | ((uint32_t)toggle << 4));
        r = sdo_request(s);
        if (r.data[0] == 0x80u) {
            return -(long)sdo_abort_code(&r);
        }
        assert_int_equal((r.data[0] >> 4) & 1, toggle);
        assert_int_equal(r.data[0] >> 5, 0);
        n = 7 - ((r.data[0] >> 1) & 7);
        assert_true(got + n <= max);
        memcpy(buf + got, &r.data[1], (size_t)n);
        got += n;
        toggle ^= 1u;
        if (r.data[0] & 1) {
            break;
        }
    }
    assert_int_equal(got, (int)size);
    return got;
}

/* segmented download with the size indicated; the abort code or 0 */
static uint32_t sdo_write_segmented(uint16_t index, uint8_t sub, const uint8_t *data, int len)
{
    uint8_t d[8] = {0x21, 0, 0, 0, 0, 0, 0, 0};
    hal_can_frame_t r;
    int done = 0;
    uint8_t toggle = 0;
    co_put_u16(&d[1], index);
    d[3] = sub;
    co_put_u32(&d[4], (uint32_t)len);
    r = sdo_request(d);
    if (r.data[0] == 0x80u) {
        return sdo_abort_code(&r);
    }
    assert_int_equal(r.data[0], 0x60);
    while (done < len) {
        uint8_t s[8] = {0};
        int n = len - done > 7 ? 7 : len - done;
        int last = done + n >= len;
        s[0] = (uint8_t)((toggle << 4) | ((7 - n) << 1) | (last ? 1 : 0));
        memcpy(&s[1], data + done, (size_t)n);
        r = sdo_request(s);
        if (r.data[0] == 0x80u) {
            return sdo_abort_code(&r);
        }
        assert_int_equal(r.data[0], 0x20 | (toggle << 4));
        done += n;
        toggle ^= 1u;
    }
    return 0;
}

/* ------------------------------------------------------------------ OD */

static void test_od_table_sorted_and_findable(void **state)
{
    uint32_t i, abort;
    (void)state;
    for (i = 1; i < haac_od.count; i++) {
        uint32_t a = ((uint32_t)haac_od.entries[i - 1].index << 8) | haac_od.entries[i - 1].sub;
        uint32_t b = ((uint32_t)haac_od.entries[i].index << 8) | haac_od.entries[i].sub;
        assert_true(a < b);
    }
    for (i = 0; i < haac_od.count; i++) {
        const co_od_entry_t *e = &haac_od.entries[i];
        assert_ptr_equal(co_od_find(&haac_od, e->index, e->sub, NULL), e);
        assert_true((e->size >= 1 && e->size <= CO_OD_MAX_SIZE) || (e->type == CO_DOMAIN && e->size == 0));
        if (e->loc == CO_LOC_RAM) {
            assert_true((uint32_t)e->offset + co_od_storage_size(e) <= haac_od.ram_size);
        }
    }
    assert_null(co_od_find(&haac_od, 0x1234, 0, &abort));
    assert_int_equal(abort, CO_ABORT_NO_OBJECT);
    assert_null(co_od_find(&haac_od, 0x1018, 9, &abort));
    assert_int_equal(abort, CO_ABORT_NO_SUB);
    assert_non_null(co_od_find(&haac_od, 0x6877, 0, NULL)); /* axis 2 at +0x800 */
}

static void test_od_integer24_round_trip(void **state)
{
    const co_od_entry_t *e = co_od_find(&haac_od, 0x2310, 1, NULL);
    uint8_t in[3] = {0x01, 0x00, 0x80}; /* -8388607 */
    uint8_t out[4] = {0};
    (void)state;
    assert_non_null(e);
    assert_int_equal(e->size, 3);
    co_od_put(&node.od, e, in, 3);
    assert_int_equal(node.ram.torque_demand.value[0], -8388607);
    assert_int_equal(co_od_get(&node.od, e, out), 3);
    assert_memory_equal(in, out, 3);
    assert_int_equal(co_od_int(&node.od, e), -8388607);
}

static void test_od_limits_and_access(void **state)
{
    uint32_t v;
    (void)state;
    assert_int_equal(sdo_write(0x2000, 0, 0, 1), CO_ABORT_VALUE_LOW);
    /* 128..254 pass the table's limits (1..255) and are the drive's to refuse (test_drive_canopen.c) */
    assert_int_equal(sdo_write(0x2000, 0, 42, 1), 0);
    assert_int_equal(node.ram.node_id, 42);
    assert_int_equal(sdo_write(0x1000, 0, 1, 4), CO_ABORT_READ_ONLY);
    assert_int_equal(sdo_write(0x1017, 0, 5, 4), CO_ABORT_LEN_HIGH);
    assert_int_equal(sdo_write(0x1017, 0, 5, 1), CO_ABORT_LEN_LOW);
    assert_int_equal(sdo_read(0x2010, 3, &v), CO_ABORT_WRITE_ONLY);
    assert_int_equal(sdo_read(0x1234, 0, &v), CO_ABORT_NO_OBJECT);
    assert_int_equal(sdo_read(0x1018, 7, &v), CO_ABORT_NO_SUB);
    assert_int_equal(sdo_read(0x1000, 0, &v), 0);
    assert_int_equal(v, 0x00020192u);
    assert_int_equal(sdo_read(0x1018, 2, &v), 0);
    assert_int_equal(v, HAAC_OD_PRODUCT_CODE);
    assert_int_equal(sdo_read(0x1018, 0, &v), 0);
    assert_int_equal(v, 4);
    assert_int_equal(sdo_read(0x1200, 1, &v), 0);
    assert_int_equal(v, 0x600 + NODE);
}

static void test_od_app_objects_reach_the_application(void **state)
{
    float x = 2.5f;
    uint32_t bits, v;
    (void)state;
    memcpy(&bits, &x, 4);
    assert_int_equal(sdo_write(0x2103, 1, bits, 4), 0); /* Lambda[0] */
    assert_int_equal(rec.last_write_index, 0x2103);
    assert_true(rec.app_real == 2.5f);
    assert_int_equal(sdo_read(0x2103, 2, &v), 0);
    assert_int_equal(v, bits);
    rec.refuse = CO_ABORT_STATE;
    assert_int_equal(sdo_write(0x2103, 1, 0, 4), CO_ABORT_STATE);
    /* a hooked RAM object: refused by the application, the value stays */
    node.ram.controlword = 0x1234;
    assert_int_equal(sdo_write(0x6040, 0, 6, 2), CO_ABORT_STATE);
    assert_int_equal(node.ram.controlword, 0x1234);
    rec.refuse = 0;
    assert_int_equal(sdo_write(0x6040, 0, 6, 2), 0);
    assert_int_equal(node.ram.controlword, 6);
}

/* ----------------------------------------------------------------- NMT */

static void test_nmt_bootup_and_commands(void **state)
{
    hal_can_frame_t f;
    uint32_t v;
    (void)state;
    assert_int_equal(sent(0x700 + NODE, &f), 1); /* boot-up */
    assert_int_equal(f.dlc, 1);
    assert_int_equal(f.data[0], 0x00);
    assert_int_equal(node.nmt, CO_NMT_PRE_OPERATIONAL);
    nmt(CO_NMT_CS_START, NODE + 1); /* another node */
    assert_int_equal(node.nmt, CO_NMT_PRE_OPERATIONAL);
    nmt(CO_NMT_CS_START, 0); /* all nodes */
    assert_int_equal(node.nmt, CO_NMT_OPERATIONAL);
    nmt(CO_NMT_CS_STOP, NODE);
    assert_int_equal(node.nmt, CO_NMT_STOPPED);
    {   /* no SDO in stopped */
        uint8_t d[8] = {0x40, 0x00, 0x10, 0, 0, 0, 0, 0};
        clear_tx();
        rx(0x600 + NODE, 8, d);
        assert_int_equal(sent(0x580 + NODE, NULL), 0);
    }
    nmt(CO_NMT_CS_PRE_OP, NODE);
    assert_int_equal(node.nmt, CO_NMT_PRE_OPERATIONAL);
    assert_int_equal(sdo_write(0x1017, 0, 250, 2), 0);
    clear_tx();
    nmt(CO_NMT_CS_RESET_COMM, NODE);
    assert_int_equal(rec.events[CO_EV_RESET_COMM], 1);
    assert_int_equal(sent(0x700 + NODE, &f), 1);
    assert_int_equal(f.data[0], 0x00); /* boot-up again */
    nmt(CO_NMT_CS_RESET_NODE, NODE);
    assert_int_equal(rec.events[CO_EV_RESET_NODE], 1);
    {   /* a wrong length is ignored */
        uint8_t d[3] = {CO_NMT_CS_START, NODE, 0};
        rx(0x000, 3, d);
        assert_int_equal(node.nmt, CO_NMT_PRE_OPERATIONAL);
    }
    assert_int_equal(sdo_read(0x1017, 0, &v), 0);
}

static void test_heartbeat_producer(void **state)
{
    hal_can_frame_t f;
    int i;
    (void)state;
    clear_tx();
    for (i = 0; i < 79; i++) {
        co_node_tick(&node, 1250); /* 98.75 ms */
    }
    assert_int_equal(sent(0x700 + NODE, NULL), 0);
    co_node_tick(&node, 1250);
    assert_int_equal(sent(0x700 + NODE, &f), 1);
    assert_int_equal(f.data[0], 0x7F);
    nmt(CO_NMT_CS_START, NODE);
    clear_tx();
    for (i = 0; i < 80; i++) {
        co_node_tick(&node, 1250);
    }
    assert_int_equal(sent(0x700 + NODE, &f), 1);
    assert_int_equal(f.data[0], 0x05);
    assert_int_equal(sdo_write(0x1017, 0, 0, 2), 0); /* off */
    clear_tx();
    for (i = 0; i < 400; i++) {
        co_node_tick(&node, 1250);
    }
    assert_int_equal(sent(0x700 + NODE, NULL), 0);
}

static void test_heartbeat_consumer_is_the_watchdog(void **state)
{
    uint8_t op = 0x05;
    hal_can_frame_t f;
    int i;
    (void)state;
    assert_int_equal(sdo_write(0x1016, 1, (0x7Fu << 16) | 50u, 4), 0);
    assert_int_equal(sdo_write(0x1016, 2, (0x7Fu << 16) | 80u, 4), CO_ABORT_INCOMPATIBLE);
    assert_int_equal(sdo_write(0x1016, 1, 0x01000000u, 4), CO_ABORT_VALUE);
    /* not monitored before its first heartbeat */
    for (i = 0; i < 200; i++) {
        co_node_tick(&node, 1000);
    }
    assert_int_equal(rec.events[CO_EV_HB_LOST], 0);
    rx(0x77F, 1, &op);
    for (i = 0; i < 49; i++) {
        co_node_tick(&node, 1000);
    }
    rx(0x77F, 1, &op); /* in time */
    for (i = 0; i < 49; i++) {
        co_node_tick(&node, 1000);
    }
    assert_int_equal(rec.events[CO_EV_HB_LOST], 0);
    clear_tx();
    co_node_tick(&node, 1000);
    assert_int_equal(rec.events[CO_EV_HB_LOST], 1);
    assert_int_equal(rec.last_arg[CO_EV_HB_LOST], 0x7F);
    assert_int_equal(sent(0x80 + NODE, &f), 1);
    assert_int_equal(co_get_u16(f.data), CO_EMCY_HEARTBEAT);
    assert_int_equal(f.data[2], CO_ERR_REG_COMM | CO_ERR_REG_GENERIC);
    assert_int_equal(f.data[3], 0x7F);
    assert_int_equal(node.ram.error_register, 0x11);
    /* once */
    for (i = 0; i < 200; i++) {
        co_node_tick(&node, 1000);
    }
    assert_int_equal(rec.events[CO_EV_HB_LOST], 1);
    clear_tx();
    rx(0x77F, 1, &op);
    assert_int_equal(rec.events[CO_EV_HB_BACK], 1);
    assert_int_equal(sent(0x80 + NODE, &f), 1);
    assert_int_equal(co_get_u16(f.data), CO_EMCY_NONE);
    assert_int_equal(f.data[2], 0);
    assert_int_equal(node.ram.error_register, 0);
}

/* ----------------------------------------------------------------- SDO */

static void test_sdo_segmented_upload_of_a_string(void **state)
{
    uint8_t buf[64];
    long n;
    (void)state;
    n = sdo_read_segmented(0x1008, 0, buf, sizeof buf);
    assert_int_equal(n, 16);
    assert_memory_equal(buf, "HAAC joint drive", 16);
    n = sdo_read_segmented(0x1009, 0, buf, sizeof buf); /* from the application */
    assert_int_equal(n, 10);
    assert_memory_equal(buf, "test-bench", 10);
}

static void test_sdo_segmented_download_and_back(void **state)
{
    const char *label = "shoulder joint, left";
    uint8_t buf[64];
    uint8_t big[25];
    long n;
    (void)state;
    assert_int_equal(sdo_write_segmented(0x2003, 0, (const uint8_t *)label, (int)strlen(label)), 0);
    n = sdo_read_segmented(0x2003, 0, buf, sizeof buf);
    assert_int_equal(n, (long)strlen(label));
    assert_memory_equal(buf, label, strlen(label));
    memset(big, 'x', sizeof big);
    assert_int_equal(sdo_write_segmented(0x2003, 0, big, sizeof big), CO_ABORT_LEN_HIGH);
    /* a short expedited string */
    assert_int_equal(sdo_write(0x2003, 0, 0x00636261u, 3), 0);
    {
        uint32_t v;
        assert_int_equal(sdo_read(0x2003, 0, &v), 0); /* 3 bytes: an expedited answer */
        assert_int_equal(v, 0x00636261u);
        assert_int_equal(rec.tx[0].data[0], 0x47); /* n = 1 byte without data */
    }
    /* a numeric object by segments: the size must match */
    {
        uint8_t four[4] = {0x2C, 0x01, 0, 0};
        uint8_t two[2] = {0x2C, 0x01};
        uint32_t v;
        assert_int_equal(sdo_write_segmented(0x1014, 0, two, 2), CO_ABORT_LEN_LOW);
        assert_int_equal(sdo_write_segmented(0x1015, 0, two, 2), 0);
        assert_int_equal(sdo_read(0x1015, 0, &v), 0);
        assert_int_equal(v, 300);
        (void)four;
    }
}

static void test_sdo_toggle_timeout_and_unknown_commands(void **state)
{
    uint8_t init[8] = {0x21, 0x03, 0x20, 0x00, 10, 0, 0, 0};
    uint8_t seg[8] = {0x10, 'a', 'b', 'c', 'd', 'e', 'f', 'g'}; /* toggle 1 first: wrong */
    uint8_t block[8] = {0xC0, 0x08, 0x10, 0, 0, 0, 0, 0};
    hal_can_frame_t r;
    int i;
    (void)state;
    /* a segment before any transfer since boot (found by fuzz_canopen: the
     * server read the entry of a transfer that never was) */
    r = sdo_request(seg);
    assert_int_equal(sdo_abort_code(&r), CO_ABORT_COMMAND);
    r = sdo_request(init);
    assert_int_equal(r.data[0], 0x60);
    r = sdo_request(seg);
    assert_int_equal(sdo_abort_code(&r), CO_ABORT_TOGGLE);
    /* a segment with no transfer running */
    seg[0] = 0x00;
    r = sdo_request(seg);
    assert_int_equal(sdo_abort_code(&r), CO_ABORT_COMMAND);
    /* a block download of a constant: refused as any download of it
     * (block transfer: tests/unit/test_canopen_block.c) */
    r = sdo_request(block);
    assert_int_equal(sdo_abort_code(&r), CO_ABORT_READ_ONLY);
    /* a transfer left alone times out after 1 s */
    r = sdo_request(init);
    clear_tx();
    for (i = 0; i < 799; i++) {
        co_node_tick(&node, 1250);
    }
    assert_int_equal(sent(0x580 + NODE, NULL), 0);
    co_node_tick(&node, 1250);
    assert_int_equal(sent(0x580 + NODE, &r), 1);
    assert_int_equal(sdo_abort_code(&r), CO_ABORT_TIMEOUT);
    assert_int_equal(co_get_u16(&r.data[1]), 0x2003);
    /* the client's abort ends a transfer silently */
    r = sdo_request(init);
    {
        uint8_t ab[8] = {0x80, 0x03, 0x20, 0, 0, 0, 0, 0};
        clear_tx();
        rx(0x600 + NODE, 8, ab);
        assert_int_equal(sent(0x580 + NODE, NULL), 0);
    }
    /* a frame shorter than 8 bytes is not an SDO request */
    clear_tx();
    rx(0x600 + NODE, 4, init);
    assert_int_equal(sent(0x580 + NODE, NULL), 0);
}

/* ----------------------------------------------------------------- PDO */

/* the sequence of canopen's PdoMap.save(): disable, type, clear, entries,
 * count, enable */
static void map_pdo(uint16_t comm, uint16_t map, uint32_t cob, uint8_t type, const uint32_t *entries, uint8_t n)
{
    uint8_t k;
    assert_int_equal(sdo_write(comm, 1, cob | 0x80000000u, 4), 0);
    assert_int_equal(sdo_write(comm, 2, type, 1), 0);
    assert_int_equal(sdo_write(map, 0, 0, 1), 0);
    for (k = 0; k < n; k++) {
        assert_int_equal(sdo_write(map, (uint8_t)(k + 1), entries[k], 4), 0);
    }
    assert_int_equal(sdo_write(map, 0, n, 1), 0);
    assert_int_equal(sdo_write(comm, 1, cob, 4), 0);
}

static void test_pdo_mapping_rules(void **state)
{
    (void)state;
    /* the mapping changes only while the PDO is invalid */
    assert_int_equal(sdo_write(0x1600, 0, 0, 1), CO_ABORT_ACCESS);
    /* the COB-ID changes only while invalid */
    assert_int_equal(sdo_write(0x1400, 1, 0x222, 4), CO_ABORT_VALUE);
    assert_int_equal(sdo_write(0x1400, 1, 0x80000222u, 4), 0);
    /* entries only while sub 0 is 0 */
    assert_int_equal(sdo_write(0x1600, 1, 0x60400010u, 4), CO_ABORT_ACCESS);
    assert_int_equal(sdo_write(0x1600, 0, 0, 1), 0);
    /* not mappable, not this way, not its length, not existing */
    assert_int_equal(sdo_write(0x1600, 1, 0x10000020u, 4), CO_ABORT_NO_MAP);
    assert_int_equal(sdo_write(0x1600, 1, 0x60410010u, 4), CO_ABORT_NO_MAP);
    assert_int_equal(sdo_write(0x1600, 1, 0x60400008u, 4), CO_ABORT_NO_MAP);
    assert_int_equal(sdo_write(0x1600, 1, 0x50000020u, 4), CO_ABORT_NO_MAP);
    /* three 32-bit objects are more than 64 bits */
    assert_int_equal(sdo_write(0x1600, 1, 0x607A0020u, 4), 0);
    assert_int_equal(sdo_write(0x1600, 2, 0x687A0020u, 4), 0);
    assert_int_equal(sdo_write(0x1600, 3, 0x23000120u, 4), 0);
    assert_int_equal(sdo_write(0x1600, 0, 3, 1), CO_ABORT_MAP_LEN);
    assert_int_equal(sdo_write(0x1600, 0, 9, 1), CO_ABORT_VALUE_HIGH);
    assert_int_equal(sdo_write(0x1600, 0, 2, 1), 0);
    /* reserved transmission types, restricted ids */
    assert_int_equal(sdo_write(0x1400, 2, 241, 1), CO_ABORT_VALUE);
    assert_int_equal(sdo_write(0x1800, 2, 252, 1), CO_ABORT_VALUE);
    assert_int_equal(sdo_write(0x1400, 1, 0x585, 4), CO_ABORT_VALUE);
    assert_int_equal(sdo_write(0x1400, 1, 0x20000222u, 4), CO_ABORT_VALUE);
    assert_int_equal(sdo_write(0x1400, 1, 0x222, 4), 0);
    assert_true(node.rpdo[0].valid);
    assert_int_equal(node.rpdo[0].bytes, 8);
    /* the inhibit time only while invalid */
    assert_int_equal(sdo_write(0x1800, 3, 10, 2), CO_ABORT_VALUE);
    /* an identifier another object of the node uses (found by fuzz_canopen:
     * TPDO3 on TPDO1's COB-ID) */
    assert_int_equal(sdo_write(0x1802, 1, 0x180 + NODE, 4), CO_ABORT_VALUE);
    assert_int_equal(sdo_write(0x1802, 1, 0x80 + NODE, 4), CO_ABORT_VALUE);   /* the EMCY's */
    assert_int_equal(sdo_write(0x1401, 1, 0x80000222u, 4), 0);
    assert_int_equal(sdo_write(0x1401, 1, 0x222, 4), CO_ABORT_VALUE);          /* RPDO1's */
    assert_int_equal(sdo_write(0x1401, 1, 0x080, 4), CO_ABORT_VALUE);          /* the SYNC's */
    assert_int_equal(sdo_write(0x1005, 0, 0x222, 4), CO_ABORT_VALUE);
    assert_int_equal(sdo_write(0x1802, 1, 0x80000390u, 4), 0);                 /* invalid: any id */
}

static void test_pdo_synchronous_rpdo_applied_at_sync(void **state)
{
    const uint32_t enc[2] = {0x23000120u, 0x23010120u};
    uint8_t d[8];
    (void)state;
    map_pdo(0x1402, 0x1602, 0x1A0, 1, enc, 2);
    nmt(CO_NMT_CS_START, NODE);
    co_put_u32(&d[0], (uint32_t)-12345);
    co_put_u32(&d[4], 777);
    rx(0x1A0, 8, d);
    assert_int_equal(node.ram.joint_q.value[0], 0); /* not before the SYNC */
    co_put_u32(&d[0], (uint32_t)-54321); /* the last frame before SYNC counts */
    rx(0x1A0, 8, d);
    rx(0x080, 0, NULL);
    assert_int_equal(node.ram.joint_q.value[0], -54321);
    assert_int_equal(node.ram.joint_qdot.value[0], 777);
    assert_int_equal(rec.syncs, 1);
    assert_int_equal(rec.writes, 2); /* both are hooked */
    /* not in pre-operational */
    nmt(CO_NMT_CS_PRE_OP, NODE);
    co_put_u32(&d[0], 1);
    rx(0x1A0, 8, d);
    rx(0x080, 0, NULL);
    assert_int_equal(node.ram.joint_q.value[0], -54321);
    assert_int_equal(rec.syncs, 1);
}

static void test_pdo_asynchronous_rpdo_applied_at_once(void **state)
{
    uint8_t d[3] = {0x0F, 0x00, 10};
    (void)state;
    nmt(CO_NMT_CS_START, NODE);
    rx(0x200 + NODE, 3, d); /* RPDO1: controlword + mode, type 255 */
    assert_int_equal(node.ram.controlword, 0x0F);
    assert_int_equal(node.ram.mode, 10);
}

static void test_pdo_wrong_lengths(void **state)
{
    uint8_t d[8] = {0x06, 0x00, 8, 0xAA, 0, 0, 0, 0};
    hal_can_frame_t f;
    (void)state;
    nmt(CO_NMT_CS_START, NODE);
    clear_tx();
    rx(0x200 + NODE, 2, d); /* too short: dropped */
    assert_int_equal(node.ram.controlword, 0);
    assert_int_equal(sent(0x80 + NODE, &f), 1);
    assert_int_equal(co_get_u16(f.data), CO_EMCY_PDO_LENGTH);
    rx(0x200 + NODE, 2, d); /* one EMCY until a good frame */
    assert_int_equal(sent(0x80 + NODE, NULL), 1);
    rx(0x200 + NODE, 3, d);
    assert_int_equal(node.ram.controlword, 6);
    clear_tx();
    d[0] = 0x07;
    rx(0x200 + NODE, 8, d); /* too long: used */
    assert_int_equal(node.ram.controlword, 7);
    assert_int_equal(sent(0x80 + NODE, &f), 1);
    assert_int_equal(co_get_u16(f.data), CO_EMCY_PDO_LONG);
    assert_int_equal(rec.events[CO_EV_RPDO_BAD], 2);
}

static void test_pdo_synchronous_tpdo_every_nth_sync(void **state)
{
    hal_can_frame_t f;
    int i;
    (void)state;
    nmt(CO_NMT_CS_START, NODE);
    node.ram.torque_demand.value[0] = -2;
    node.ram.torque_demand.value[1] = 0x123456;
    node.ram.statusword = 0x0627;
    clear_tx();
    rx(0x080, 0, NULL);
    assert_int_equal(sent(0x280 + NODE, &f), 1); /* TPDO2, type 1 */
    assert_int_equal(f.dlc, 8);
    {
        const uint8_t want[8] = {0xFE, 0xFF, 0xFF, 0x56, 0x34, 0x12, 0x27, 0x06};
        assert_memory_equal(f.data, want, 8);
    }
    /* type 3: every third SYNC, the first at once */
    nmt(CO_NMT_CS_PRE_OP, NODE);
    assert_int_equal(sdo_write(0x1801, 1, 0x80000280u + NODE, 4), 0);
    assert_int_equal(sdo_write(0x1801, 2, 3, 1), 0);
    assert_int_equal(sdo_write(0x1801, 1, 0x280u + NODE, 4), 0);
    nmt(CO_NMT_CS_START, NODE);
    clear_tx();
    for (i = 0; i < 9; i++) {
        rx(0x080, 0, NULL);
    }
    assert_int_equal(sent(0x280 + NODE, NULL), 3);
}

static void test_pdo_event_driven_tpdo(void **state)
{
    hal_can_frame_t f;
    int i;
    (void)state;
    clear_tx();
    nmt(CO_NMT_CS_START, NODE);
    assert_int_equal(sent(0x180 + NODE, &f), 1); /* once on entering operational */
    assert_int_equal(f.dlc, 5);
    co_node_tick(&node, 1250);
    assert_int_equal(sent(0x180 + NODE, NULL), 1); /* no change, nothing */
    node.ram.statusword = 0x0021;
    co_node_tick(&node, 1250);
    assert_int_equal(sent(0x180 + NODE, &f), 2);
    assert_int_equal(co_get_u16(f.data), 0x0021);
    /* inhibit 10 ms: a change 5 ms later waits */
    nmt(CO_NMT_CS_PRE_OP, NODE);
    assert_int_equal(sdo_write(0x1800, 1, 0x80000180u + NODE, 4), 0);
    assert_int_equal(sdo_write(0x1800, 3, 100, 2), 0);
    assert_int_equal(sdo_write(0x1800, 1, 0x180u + NODE, 4), 0);
    clear_tx();
    nmt(CO_NMT_CS_START, NODE);
    assert_int_equal(sent(0x180 + NODE, NULL), 1);
    node.ram.statusword = 0x0023;
    for (i = 0; i < 4; i++) {
        co_node_tick(&node, 1250);
    }
    assert_int_equal(sent(0x180 + NODE, NULL), 1);
    for (i = 0; i < 4; i++) {
        co_node_tick(&node, 1250);
    }
    assert_int_equal(sent(0x180 + NODE, &f), 2);
    assert_int_equal(co_get_u16(f.data), 0x0023);
    /* event timer 20 ms: repeats without a change */
    assert_int_equal(sdo_write(0x1800, 5, 20, 2), 0);
    clear_tx();
    for (i = 0; i < 80; i++) {
        co_node_tick(&node, 1250); /* 100 ms */
    }
    assert_int_equal(sent(0x180 + NODE, NULL), 5);
}

/* remote frames are not served, and every TPDO COB-ID says so: bit 30 in
 * the defaults and in whatever a master writes (issue 22 defect 13) */
static void test_tpdo_cob_ids_say_no_rtr(void **state)
{
    uint32_t v;
    uint16_t i;
    (void)state;
    for (i = 0; i < 4; i++) {
        assert_int_equal(sdo_read((uint16_t)(0x1800u + i), 1, &v), 0);
        assert_int_equal(v & 0x40000000u, 0x40000000u);
    }
    assert_int_equal(sdo_write(0x1800, 1, 0x80000185u, 4), 0);
    assert_int_equal(sdo_read(0x1800, 1, &v), 0);
    assert_int_equal(v, 0xC0000185u);
    assert_int_equal(sdo_write(0x1800, 1, 0x185u, 4), 0);
    assert_int_equal(sdo_read(0x1800, 1, &v), 0);
    assert_int_equal(v, 0x40000185u);
}

/* ---------------------------------------------------------------- SYNC */

static void test_sync_counter_and_lost_cycles(void **state)
{
    uint8_t c;
    hal_can_frame_t f;
    (void)state;
    assert_int_equal(sdo_write(0x1019, 0, 1, 1), CO_ABORT_VALUE);
    assert_int_equal(sdo_write(0x1019, 0, 241, 1), CO_ABORT_VALUE);
    assert_int_equal(sdo_write(0x1019, 0, 10, 1), 0);
    nmt(CO_NMT_CS_START, NODE);
    assert_int_equal(sdo_write(0x1019, 0, 12, 1), CO_ABORT_STATE);
    c = 1;
    rx(0x080, 1, &c);
    assert_int_equal(rec.last_cycles, 1);
    c = 2;
    rx(0x080, 1, &c);
    assert_int_equal(rec.last_cycles, 1);
    c = 5; /* 3 and 4 lost */
    rx(0x080, 1, &c);
    assert_int_equal(rec.last_cycles, 3);
    c = 1; /* 6..10 lost, wrapped */
    rx(0x080, 1, &c);
    assert_int_equal(rec.last_cycles, 6);
    assert_int_equal(node.stats.sync_lost, 7);
    clear_tx();
    rx(0x080, 0, NULL); /* no counter: wrong length */
    assert_int_equal(rec.syncs, 4);
    assert_int_equal(sent(0x80 + NODE, &f), 1);
    assert_int_equal(co_get_u16(f.data), CO_EMCY_SYNC_LENGTH);
    /* a SYNC start value: TPDO2 begins at counter 3 */
    nmt(CO_NMT_CS_PRE_OP, NODE);
    assert_int_equal(sdo_write(0x1801, 1, 0x80000280u + NODE, 4), 0);
    assert_int_equal(sdo_write(0x1801, 6, 3, 1), 0);
    assert_int_equal(sdo_write(0x1801, 1, 0x280u + NODE, 4), 0);
    nmt(CO_NMT_CS_START, NODE);
    clear_tx();
    for (c = 1; c <= 4; c++) {
        rx(0x080, 1, &c);
        assert_int_equal(sent(0x280 + NODE, NULL), c >= 3 ? c - 2 : 0);
    }
}

/* ---------------------------------------------------------------- EMCY */

static void test_emcy_history_and_clear(void **state)
{
    uint8_t mfr[5] = {0x07, 0x01, 3, 4, 5};
    hal_can_frame_t f;
    uint32_t v;
    (void)state;
    clear_tx();
    co_node_emcy(&node, 0x7300, CO_ERR_REG_PROFILE, mfr);
    assert_int_equal(sent(0x80 + NODE, &f), 1);
    {
        const uint8_t want[8] = {0x00, 0x73, 0x21, 0x07, 0x01, 3, 4, 5};
        assert_memory_equal(f.data, want, 8);
    }
    co_node_emcy(&node, 0x6100, CO_ERR_REG_MANUFACTURER, NULL);
    assert_int_equal(sdo_read(0x1003, 0, &v), 0);
    assert_int_equal(v, 2);
    assert_int_equal(sdo_read(0x1003, 1, &v), 0);
    assert_int_equal(v, 0x6100); /* newest first */
    assert_int_equal(sdo_read(0x1003, 2, &v), 0);
    assert_int_equal(v, 0x01077300u);
    assert_int_equal(sdo_read(0x1001, 0, &v), 0);
    assert_int_equal(v, 0xA1);
    assert_int_equal(sdo_write(0x1003, 0, 1, 1), CO_ABORT_VALUE);
    assert_int_equal(sdo_write(0x1003, 0, 0, 1), 0);
    assert_int_equal(sdo_read(0x1003, 0, &v), 0);
    assert_int_equal(v, 0);
    clear_tx();
    co_node_emcy_clear(&node, CO_ERR_REG_PROFILE);
    assert_int_equal(sent(0x80 + NODE, NULL), 0); /* the manufacturer bit is still set */
    co_node_emcy_clear(&node, CO_ERR_REG_MANUFACTURER);
    assert_int_equal(sent(0x80 + NODE, &f), 1);
    assert_int_equal(co_get_u16(f.data), 0);
    assert_int_equal(f.data[2], 0);
    /* the inhibit time holds the next ones back, in order, none lost
     * (issue 22 defect 8); a full queue keeps the newest in its last place */
    assert_int_equal(sdo_write(0x1015, 0, 50, 2), 0); /* 5 ms */
    clear_tx();
    co_node_emcy(&node, 0x1000, 0, NULL);
    co_node_emcy(&node, 0x2000, 0, NULL);
    assert_int_equal(sent(0x80 + NODE, NULL), 0);
    co_node_tick(&node, 5000);
    assert_int_equal(sent(0x80 + NODE, &f), 1);
    assert_int_equal(co_get_u16(f.data), 0x1000);
    co_node_tick(&node, 4900);
    assert_int_equal(sent(0x80 + NODE, NULL), 1);
    co_node_tick(&node, 100);
    assert_int_equal(sent(0x80 + NODE, &f), 2);
    assert_int_equal(co_get_u16(f.data), 0x2000);
    clear_tx();
    {
        static const uint16_t raised[6] = {0x3001, 0x3002, 0x3003, 0x3004, 0x3005, 0x3006};
        static const uint16_t want[CO_EMCY_QUEUE] = {0x3001, 0x3002, 0x3003, 0x3006};
        int k, e = 0;
        for (k = 0; k < 6; k++) {
            co_node_emcy(&node, raised[k], 0, NULL);
        }
        assert_int_equal(node.stats.emcy_merged, 2);
        for (k = 0; k < 10; k++) {
            co_node_tick(&node, 5000);
        }
        assert_int_equal(sent(0x80 + NODE, NULL), CO_EMCY_QUEUE);
        for (k = 0; k < rec.n_tx; k++) {
            if (rec.tx[k].id == 0x80 + NODE) {
                assert_int_equal(co_get_u16(rec.tx[k].data), want[e++]);
            }
        }
    }
    /* an invalid COB-ID: none */
    assert_int_equal(sdo_write(0x1014, 0, 0x80000085u, 4), 0);
    clear_tx();
    co_node_tick(&node, 10000);
    co_node_emcy(&node, 0x3000, 0, NULL);
    assert_int_equal(sent(0x80 + NODE, NULL), 0);
    /* the EMCY COB-ID changes only while invalid */
    assert_int_equal(sdo_write(0x1014, 0, 0x90, 4), 0);
    assert_int_equal(sdo_write(0x1014, 0, 0x91, 4), CO_ABORT_VALUE);
    /* reserved identifiers and the SYNC's refused (issue 22 defect 12) */
    assert_int_equal(sdo_write(0x1014, 0, 0x80000090u, 4), 0);
    {
        static const uint32_t reserved[] = {0x000, 0x001, 0x07F, 0x080, 0x101, 0x180, 0x581, 0x601, 0x6E0,
                                            0x701, 0x7FF};
        size_t k;
        for (k = 0; k < sizeof reserved / sizeof reserved[0]; k++) {
            assert_int_equal(sdo_write(0x1014, 0, reserved[k], 4), CO_ABORT_VALUE);
        }
    }
    assert_int_equal(sdo_write(0x1014, 0, 0x0A0, 4), 0);
}

/* the communication bit is set while any of the stack's own errors is
 * active, and EMCY 0x0000 goes out only when none is left (issue 22 defect 6) */
static void test_emcy_comm_bit_from_active_errors(void **state)
{
    uint8_t op = 0x05;
    uint8_t d[3] = {0x06, 0x00, 8};
    uint8_t c = 1;
    hal_can_frame_t f;
    int i;
    (void)state;
    assert_int_equal(sdo_write(0x1016, 1, (0x7Fu << 16) | 50u, 4), 0);
    nmt(CO_NMT_CS_START, NODE);
    rx(0x77F, 1, &op);
    for (i = 0; i < 50; i++) {
        co_node_tick(&node, 1000);
    }
    assert_int_equal(rec.events[CO_EV_HB_LOST], 1);
    rx(0x200 + NODE, 1, d); /* RPDO1 too short */
    assert_int_equal(node.ram.error_register, 0x11);
    clear_tx();
    rx(0x200 + NODE, 3, d); /* its error ends; the heartbeat's does not */
    assert_int_equal(node.ram.error_register, 0x11);
    assert_int_equal(sent(0x80 + NODE, NULL), 0);
    rx(0x77F, 1, &op);
    assert_int_equal(sent(0x80 + NODE, &f), 1);
    assert_int_equal(co_get_u16(f.data), CO_EMCY_NONE);
    assert_int_equal(node.ram.error_register, 0);
    /* a SYNC of the wrong length, then a right one */
    clear_tx();
    rx(0x080, 1, &c);
    assert_int_equal(node.ram.error_register, 0x11);
    rx(0x080, 0, NULL);
    assert_int_equal(node.ram.error_register, 0);
    assert_int_equal(sent(0x80 + NODE, &f), 2);
    assert_int_equal(co_get_u16(f.data), CO_EMCY_NONE);
    /* an application's error outlives the stack's */
    co_node_emcy(&node, 0x7300, CO_ERR_REG_PROFILE, NULL);
    rx(0x080, 1, &c);
    rx(0x080, 0, NULL);
    assert_int_equal(node.ram.error_register, 0x21);
    co_node_emcy_clear(&node, CO_ERR_REG_PROFILE);
    assert_int_equal(node.ram.error_register, 0);
}

static void test_restore_respects_store_flags(void **state)
{
    const co_od_entry_t *hb = co_od_find(&haac_od, 0x1017, 0, NULL);
    const co_od_entry_t *sw = co_od_find(&haac_od, 0x6041, 0, NULL);
    uint8_t v[2] = {0x2C, 0x01};
    (void)state;
    assert_int_equal(co_node_restore(&node, hb, v, 2), 0);
    assert_int_equal(node.ram.hb_producer_ms, 300);
    assert_int_equal(co_node_restore(&node, sw, v, 2), CO_ABORT_ACCESS);
    assert_int_equal(co_node_restore(&node, hb, v, 1), CO_ABORT_LEN_LOW);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_od_table_sorted_and_findable, setup),
        cmocka_unit_test_setup(test_od_integer24_round_trip, setup),
        cmocka_unit_test_setup(test_od_limits_and_access, setup),
        cmocka_unit_test_setup(test_od_app_objects_reach_the_application, setup),
        cmocka_unit_test_setup(test_nmt_bootup_and_commands, setup),
        cmocka_unit_test_setup(test_heartbeat_producer, setup),
        cmocka_unit_test_setup(test_heartbeat_consumer_is_the_watchdog, setup),
        cmocka_unit_test_setup(test_sdo_segmented_upload_of_a_string, setup),
        cmocka_unit_test_setup(test_sdo_segmented_download_and_back, setup),
        cmocka_unit_test_setup(test_sdo_toggle_timeout_and_unknown_commands, setup),
        cmocka_unit_test_setup(test_pdo_mapping_rules, setup),
        cmocka_unit_test_setup(test_pdo_synchronous_rpdo_applied_at_sync, setup),
        cmocka_unit_test_setup(test_pdo_asynchronous_rpdo_applied_at_once, setup),
        cmocka_unit_test_setup(test_pdo_wrong_lengths, setup),
        cmocka_unit_test_setup(test_pdo_synchronous_tpdo_every_nth_sync, setup),
        cmocka_unit_test_setup(test_pdo_event_driven_tpdo, setup),
        cmocka_unit_test_setup(test_tpdo_cob_ids_say_no_rtr, setup),
        cmocka_unit_test_setup(test_sync_counter_and_lost_cycles, setup),
        cmocka_unit_test_setup(test_emcy_history_and_clear, setup),
        cmocka_unit_test_setup(test_emcy_comm_bit_from_active_errors, setup),
        cmocka_unit_test_setup(test_restore_respects_store_flags, setup),
    };
    return cmocka_run_group_tests_name("canopen", tests, NULL, NULL);
}
