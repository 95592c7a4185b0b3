/*
 * test_canopen_lss.c - the LSS slave (CiA 305) of firmware/canopen/co_lss.c
 * against a master written here from the standard's frames: a node without
 * a node-ID (LSS only), fastscan as a master runs it (bit by bit, the
 * confirmation after each part), configure node-ID and the boot-up that
 * follows, switch state selective, inquire, identify remote slave and
 * non-configured slave, bit timing and store through the application,
 * requests out of state and of the wrong length (no answer).
 */
#include <string.h>
#include "test_support.h"
#include "co_node.h"
#include "co_int.h"

#define MAX_TX 64
#define SERIAL 0x00C0FFEEu

typedef struct {
    hal_can_frame_t tx[MAX_TX];
    int n_tx;
    int reset_comm;
    uint32_t serial;
    int stores;
    uint8_t stored_id;
    uint16_t stored_kbit;
    uint8_t store_result;
    uint8_t pending_id;
    uint16_t pending_kbit;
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
    memset(buf, 0, 4);
    if (e->index == 0x1018 && e->sub == 4) {
        co_put_u32(buf, r->serial);
    }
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

static void app_event(void *user, co_event_t ev, uint32_t arg)
{
    rec_t *r = user;
    (void)arg;
    if (ev == CO_EV_RESET_COMM) {
        r->reset_comm++;
    }
}

static int rate_ok(void *user, uint16_t kbit)
{
    (void)user;
    return kbit == 1000 || kbit == 500 || kbit == 250 || kbit == 125;
}

static void pending(void *user, uint8_t node_id, uint16_t kbit)
{
    rec_t *r = user;
    r->pending_id = node_id;
    r->pending_kbit = kbit;
}

static uint8_t store(void *user, uint8_t node_id, uint16_t kbit)
{
    rec_t *r = user;
    r->stores++;
    r->stored_id = node_id;
    r->stored_kbit = kbit;
    return r->store_result;
}

static const co_app_t app = {&rec, app_send, app_read, app_write, NULL, app_event};
static const co_lss_ops_t lss_ops = {rate_ok, pending, store};

static void boot(uint8_t node_id)
{
    rec.n_tx = 0;
    assert_int_equal(co_node_init(&node, node_id, &app), HAAC_OK);
    co_node_lss(&node, &lss_ops, &rec);
    co_node_start(&node);
}

static int setup(void **state)
{
    (void)state;
    memset(&rec, 0, sizeof rec);
    rec.serial = SERIAL;
    boot(CO_NODE_ID_UNCONFIGURED);
    return 0;
}

static void rx(uint32_t id, uint8_t dlc, const uint8_t *d)
{
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    memcpy(f.data, d, dlc);
    (void)co_node_on_frame(&node, &f);
}

/* One LSS request (cs, then bytes 1..7); the answer on 0x7E4 into *out: 1, or 0 none. */
static int lss(const uint8_t *d, hal_can_frame_t *out)
{
    int i, n = 0;
    rec.n_tx = 0;
    rx(0x7E5, 8, d);
    for (i = 0; i < rec.n_tx; i++) {
        if (rec.tx[i].id == 0x7E4) {
            n++;
            if (out != NULL) {
                *out = rec.tx[i];
            }
        }
    }
    return n;
}

static int lss_u32(uint8_t cs, uint32_t v, hal_can_frame_t *out)
{
    uint8_t d[8] = {cs, 0, 0, 0, 0, 0, 0, 0};
    co_put_u32(&d[1], v);
    return lss(d, out);
}

static int lss_b(uint8_t cs, uint8_t b1, uint8_t b2, hal_can_frame_t *out)
{
    uint8_t d[8] = {cs, b1, b2, 0, 0, 0, 0, 0};
    return lss(d, out);
}

static int fastscan_msg(uint32_t id, uint8_t bit, uint8_t sub, uint8_t next)
{
    uint8_t d[8] = {0x51, 0, 0, 0, 0, bit, sub, next};
    hal_can_frame_t r;
    co_put_u32(&d[1], id);
    if (lss(d, &r) != 1) {
        return 0;
    }
    assert_int_equal(r.data[0], 0x4F);
    return 1;
}

/* The master's fastscan (CiA 305): 1 and the address found, or 0. */
static int fastscan(uint32_t addr[4])
{
    int sub;
    if (!fastscan_msg(0, 0x80, 0, 0)) {
        return 0;
    }
    for (sub = 0; sub < 4; sub++) {
        int bit;
        addr[sub] = 0;
        for (bit = 31; bit >= 0; bit--) {
            if (!fastscan_msg(addr[sub], (uint8_t)bit, (uint8_t)sub, (uint8_t)sub)) {
                addr[sub] |= 1u << bit;
            }
        }
        if (!fastscan_msg(addr[sub], 0, (uint8_t)sub, (uint8_t)((sub + 1) & 3))) {
            return 0;
        }
    }
    return 1;
}

static int sent_on(uint32_t id)
{
    int i, n = 0;
    for (i = 0; i < rec.n_tx; i++) {
        n += rec.tx[i].id == id;
    }
    return n;
}

static int sdo_answered(uint8_t node_id)
{
    uint8_t d[8] = {0x40, 0x00, 0x10, 0, 0, 0, 0, 0}; /* upload 0x1000 */
    rec.n_tx = 0;
    rx(0x600u + node_id, 8, d);
    return sent_on(0x580u + node_id);
}

/* ------------------------------------------------------------------ tests */

static void test_unconfigured_node_is_lss_only(void **state)
{
    uint16_t ids[CO_RX_IDS_MAX];
    uint8_t nmt[2] = {CO_NMT_CS_START, 0};
    int i;
    (void)state;
    assert_int_equal(rec.n_tx, 0); /* no boot-up */
    assert_int_equal(co_node_rx_ids(&node, ids, CO_RX_IDS_MAX), 1);
    assert_int_equal(ids[0], 0x7E5);
    rx(0x000, 2, nmt);
    for (i = 0; i < 1000; i++) {
        co_node_tick(&node, 1000);
    }
    assert_int_equal(rec.n_tx, 0); /* no heartbeat, no NMT change */
    assert_int_equal(node.nmt, CO_NMT_INITIALISING);
    assert_int_equal(sdo_answered(0x7F), 0);
    /* it says it is not configured */
    assert_int_equal(lss_b(0x4C, 0, 0, NULL), 1);
    assert_int_equal(rec.tx[0].data[0], 0x50);
}

static void test_fastscan_then_node_id_and_boot_up(void **state)
{
    uint32_t addr[4];
    hal_can_frame_t r;
    uint16_t ids[CO_RX_IDS_MAX];
    (void)state;
    assert_int_equal(fastscan(addr), 1);
    assert_int_equal(addr[0], HAAC_OD_VENDOR_ID);
    assert_int_equal(addr[1], HAAC_OD_PRODUCT_CODE);
    assert_int_equal(addr[2], HAAC_OD_REVISION);
    assert_int_equal(addr[3], SERIAL);
    /* found: in configuration, it answers inquiries */
    assert_int_equal(lss_b(0x5E, 0, 0, &r), 1);
    assert_int_equal(r.data[1], CO_NODE_ID_UNCONFIGURED);
    assert_int_equal(lss_b(0x5D, 0, 0, &r), 1);
    assert_int_equal(co_get_u32(&r.data[1]), SERIAL);
    /* out of range, then 12 */
    assert_int_equal(lss_b(0x11, 0, 0, &r), 1);
    assert_int_equal(r.data[1], 1);
    assert_int_equal(lss_b(0x11, 128, 0, &r), 1);
    assert_int_equal(r.data[1], 1);
    assert_int_equal(lss_b(0x11, 12, 0, &r), 1);
    assert_int_equal(r.data[1], 0);
    assert_int_equal(rec.pending_id, 12);
    /* back to waiting: reset communication with node-ID 12, boot-up */
    assert_int_equal(lss_b(0x04, 0, 0, NULL), 0);
    assert_int_equal(sent_on(0x70C), 1);
    assert_int_equal(rec.reset_comm, 1);
    assert_int_equal(node.node_id, 12);
    assert_int_equal(node.nmt, CO_NMT_PRE_OPERATIONAL);
    assert_int_equal(sdo_answered(12), 1);
    assert_int_equal(co_node_rx_ids(&node, ids, CO_RX_IDS_MAX), 6); /* LSS, NMT, SYNC, SDO, RPDO1, RPDO2 */
    assert_int_equal(ids[0], 0x7E5);
    assert_int_equal(ids[3], 0x60C);
    /* configured: no longer answers fastscan or "non-configured" */
    assert_int_equal(fastscan_msg(0, 0x80, 0, 0), 0);
    assert_int_equal(lss_b(0x4C, 0, 0, NULL), 0);
}

static void test_fastscan_skips_other_addresses(void **state)
{
    (void)state;
    /* a wrong bit of the serial: silent from there */
    assert_int_equal(fastscan_msg(0, 0x80, 0, 0), 1);
    assert_int_equal(fastscan_msg(HAAC_OD_VENDOR_ID, 0, 0, 1), 1);
    assert_int_equal(fastscan_msg(HAAC_OD_PRODUCT_CODE, 0, 1, 2), 1);
    assert_int_equal(fastscan_msg(HAAC_OD_REVISION, 0, 2, 3), 1);
    assert_int_equal(fastscan_msg(SERIAL ^ 0x100u, 0, 3, 0), 0);
    assert_int_equal(fastscan_msg(SERIAL ^ 0x100u, 9, 3, 3), 1); /* bits 31..9 match */
    assert_int_equal(fastscan_msg(SERIAL ^ 0x100u, 8, 3, 3), 0);
    /* still waiting: configure is not answered */
    assert_int_equal(lss_b(0x11, 5, 0, NULL), 0);
    /* a part out of turn */
    assert_int_equal(fastscan_msg(HAAC_OD_REVISION, 0, 2, 3), 0);
    /* invalid fields */
    assert_int_equal(fastscan_msg(0, 32, 0, 0), 0);
    assert_int_equal(fastscan_msg(0, 0x80, 4, 0), 0);
    /* the full match ends in configuration */
    assert_int_equal(fastscan_msg(SERIAL, 0, 3, 0), 1);
    assert_int_equal(lss_b(0x11, 5, 0, NULL), 1);
}

static void test_switch_selective_and_inquire(void **state)
{
    hal_can_frame_t r;
    (void)state;
    boot(7); /* a configured node */
    assert_int_equal(sent_on(0x707), 1);
    /* inquiries in waiting: no answer */
    assert_int_equal(lss_b(0x5A, 0, 0, NULL), 0);
    /* a wrong serial: no answer, still waiting */
    assert_int_equal(lss_u32(0x40, HAAC_OD_VENDOR_ID, NULL), 0);
    assert_int_equal(lss_u32(0x41, HAAC_OD_PRODUCT_CODE, NULL), 0);
    assert_int_equal(lss_u32(0x42, HAAC_OD_REVISION, NULL), 0);
    assert_int_equal(lss_u32(0x43, SERIAL + 1u, NULL), 0);
    assert_int_equal(lss_b(0x5E, 0, 0, NULL), 0);
    /* out of order: the serial alone */
    assert_int_equal(lss_u32(0x43, SERIAL, NULL), 0);
    /* the address */
    assert_int_equal(lss_u32(0x40, HAAC_OD_VENDOR_ID, NULL), 0);
    assert_int_equal(lss_u32(0x41, HAAC_OD_PRODUCT_CODE, NULL), 0);
    assert_int_equal(lss_u32(0x42, HAAC_OD_REVISION, NULL), 0);
    assert_int_equal(lss_u32(0x43, SERIAL, &r), 1);
    assert_int_equal(r.data[0], 0x44);
    assert_int_equal(lss_b(0x5A, 0, 0, &r), 1);
    assert_int_equal(co_get_u32(&r.data[1]), HAAC_OD_VENDOR_ID);
    assert_int_equal(lss_b(0x5B, 0, 0, &r), 1);
    assert_int_equal(co_get_u32(&r.data[1]), HAAC_OD_PRODUCT_CODE);
    assert_int_equal(lss_b(0x5C, 0, 0, &r), 1);
    assert_int_equal(co_get_u32(&r.data[1]), HAAC_OD_REVISION);
    assert_int_equal(lss_b(0x5E, 0, 0, &r), 1);
    assert_int_equal(r.data[1], 7);
    /* a configured node's new node-ID waits for reset communication */
    assert_int_equal(lss_b(0x11, 9, 0, &r), 1);
    assert_int_equal(r.data[1], 0);
    assert_int_equal(lss_b(0x04, 0, 0, NULL), 0);
    assert_int_equal(node.node_id, 7);
    assert_int_equal(sdo_answered(7), 1);
    {
        uint8_t nmt[2] = {CO_NMT_CS_RESET_COMM, 7};
        rec.n_tx = 0;
        rx(0x000, 2, nmt);
    }
    assert_int_equal(sent_on(0x709), 1);
    assert_int_equal(node.node_id, 9);
}

static void test_identify_remote_slave(void **state)
{
    hal_can_frame_t r;
    (void)state;
    /* the ranges hold the revision and the serial */
    assert_int_equal(lss_u32(0x46, HAAC_OD_VENDOR_ID, NULL), 0);
    assert_int_equal(lss_u32(0x47, HAAC_OD_PRODUCT_CODE, NULL), 0);
    assert_int_equal(lss_u32(0x48, 0, NULL), 0);
    assert_int_equal(lss_u32(0x49, 0xFFFFFFFFu, NULL), 0);
    assert_int_equal(lss_u32(0x4A, SERIAL - 5u, NULL), 0);
    assert_int_equal(lss_u32(0x4B, SERIAL, &r), 1);
    assert_int_equal(r.data[0], 0x4F);
    /* a serial range without it */
    assert_int_equal(lss_u32(0x46, HAAC_OD_VENDOR_ID, NULL), 0);
    assert_int_equal(lss_u32(0x47, HAAC_OD_PRODUCT_CODE, NULL), 0);
    assert_int_equal(lss_u32(0x48, 0, NULL), 0);
    assert_int_equal(lss_u32(0x49, 0xFFFFFFFFu, NULL), 0);
    assert_int_equal(lss_u32(0x4A, SERIAL + 1u, NULL), 0);
    assert_int_equal(lss_u32(0x4B, SERIAL + 9u, NULL), 0);
    /* another product */
    assert_int_equal(lss_u32(0x46, HAAC_OD_VENDOR_ID, NULL), 0);
    assert_int_equal(lss_u32(0x47, HAAC_OD_PRODUCT_CODE + 1u, NULL), 0);
    assert_int_equal(lss_u32(0x48, 0, NULL), 0);
    assert_int_equal(lss_u32(0x49, 0xFFFFFFFFu, NULL), 0);
    assert_int_equal(lss_u32(0x4A, 0, NULL), 0);
    assert_int_equal(lss_u32(0x4B, 0xFFFFFFFFu, NULL), 0);
}

static void test_bit_timing_and_store(void **state)
{
    hal_can_frame_t r;
    (void)state;
    assert_int_equal(lss_b(0x04, 1, 0, NULL), 0); /* all to configuration */
    /* 500 kbit/s (index 2) taken, 800 (1) and the reserved 5 not, nor another table */
    assert_int_equal(lss_b(0x13, 0, 2, &r), 1);
    assert_int_equal(r.data[1], 0);
    assert_int_equal(rec.pending_kbit, 500);
    assert_int_equal(lss_b(0x13, 0, 1, &r), 1);
    assert_int_equal(r.data[1], 1);
    assert_int_equal(lss_b(0x13, 0, 5, &r), 1);
    assert_int_equal(r.data[1], 1);
    assert_int_equal(lss_b(0x13, 0, 9, &r), 1);
    assert_int_equal(r.data[1], 1);
    assert_int_equal(lss_b(0x13, 1, 2, &r), 1);
    assert_int_equal(r.data[1], 1);
    assert_int_equal(rec.pending_kbit, 500);
    /* activate: no answer */
    assert_int_equal(lss_b(0x15, 100, 0, NULL), 0);
    /* store: the pending values through the application, its result */
    assert_int_equal(lss_b(0x11, 3, 0, &r), 1);
    assert_int_equal(lss_b(0x17, 0, 0, &r), 1);
    assert_int_equal(r.data[1], 0);
    assert_int_equal(rec.stores, 1);
    assert_int_equal(rec.stored_id, 3);
    assert_int_equal(rec.stored_kbit, 500);
    rec.store_result = 2;
    assert_int_equal(lss_b(0x17, 0, 0, &r), 1);
    assert_int_equal(r.data[1], 2);
    /* without the application's LSS configuration: refused */
    co_node_lss(&node, NULL, NULL);
    assert_int_equal(lss_b(0x17, 0, 0, &r), 1);
    assert_int_equal(r.data[1], 1);
    assert_int_equal(lss_b(0x13, 0, 0, &r), 1);
    assert_int_equal(r.data[1], 1);
}

static void test_bad_frames_get_no_answer(void **state)
{
    uint8_t d[8] = {0x4C, 0, 0, 0, 0, 0, 0, 0};
    uint32_t bad;
    int cs;
    (void)state;
    bad = node.stats.rx_bad;
    rec.n_tx = 0;
    rx(0x7E5, 7, d); /* LSS frames have 8 bytes */
    rx(0x7E5, 0, d);
    assert_int_equal(rec.n_tx, 0);
    assert_int_equal(node.stats.rx_bad, bad + 2);
    /* every command specifier, both states: nothing but the defined answers, and no crash */
    for (cs = 0; cs < 256; cs++) {
        uint8_t f[8] = {(uint8_t)cs, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
        hal_can_frame_t r;
        if (cs == 0x04) {
            continue;
        }
        if (lss(f, &r) == 1) {
            assert_true(r.data[0] == cs || r.data[0] == 0x50 || r.data[0] == 0x4F);
        }
    }
    assert_int_equal(lss_b(0x04, 1, 0, NULL), 0);
    for (cs = 0; cs < 256; cs++) {
        uint8_t f[8] = {(uint8_t)cs, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
        hal_can_frame_t r;
        if (cs == 0x04) {
            continue;
        }
        if (lss(f, &r) == 1) {
            assert_true(r.data[0] == cs || r.data[0] == 0x50 || r.data[0] == 0x4F);
        }
    }
    /* a switch to an undefined state is ignored */
    assert_int_equal(lss_b(0x04, 2, 0, NULL), 0);
    assert_int_equal(lss_b(0x5E, 0, 0, NULL), 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_unconfigured_node_is_lss_only, setup),
        cmocka_unit_test_setup(test_fastscan_then_node_id_and_boot_up, setup),
        cmocka_unit_test_setup(test_fastscan_skips_other_addresses, setup),
        cmocka_unit_test_setup(test_switch_selective_and_inquire, setup),
        cmocka_unit_test_setup(test_identify_remote_slave, setup),
        cmocka_unit_test_setup(test_bit_timing_and_store, setup),
        cmocka_unit_test_setup(test_bad_frames_get_no_answer, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
