/*
 * test_canopen_store.c - persistent parameters (firmware/app/store.c) on a
 * RAM model of NOR flash with two copies: the record format, copy
 * selection, bad CRC and unknown version, the CANopen store/restore sets,
 * and a power cut at every erase and word of a store (the cut word is
 * left half-programmed): the parameters that load afterwards are always
 * the previous set or the new one, whole.
 */
#include <string.h>
#include "test_support.h"
#include "store.h"
#include "ctrl_params.h"

#define WORDS 512u

/* ---- NOR flash with two copies, a power cut after a number of operations ---- */
struct hal_nvm {
    uint32_t mem[STORE_COPIES][WORDS];
    uint32_t words;
    long ops_left;  /* <0: no cut; the op that brings it to 0 is torn, the rest fail */
    rng_t rng;
    uint32_t ops;
};

static struct hal_nvm nvm;

uint32_t hal_nvm_words(hal_nvm_t *d) { return d->words; }

static int powered(hal_nvm_t *d, int *torn)
{
    *torn = 0;
    d->ops++;
    if (d->ops_left < 0) {
        return 1;
    }
    if (d->ops_left == 0) {
        return 0;
    }
    if (--d->ops_left == 0) {
        *torn = 1;
    }
    return 1;
}

haac_err_t hal_nvm_erase(hal_nvm_t *d, uint8_t copy)
{
    int torn;
    uint32_t i, n = d->words;
    if (copy >= STORE_COPIES) {
        return HAAC_EINVAL;
    }
    if (!powered(d, &torn)) {
        return HAAC_EIO;
    }
    if (torn) {
        n = (uint32_t)(rng_next(&d->rng) % d->words); /* erased part-way */
    }
    for (i = 0; i < n; i++) {
        d->mem[copy][i] = 0xFFFFFFFFu;
    }
    return torn ? HAAC_EIO : HAAC_OK;
}

haac_err_t hal_nvm_program(hal_nvm_t *d, uint8_t copy, uint32_t word, uint32_t value)
{
    int torn;
    if (copy >= STORE_COPIES || word >= d->words) {
        return HAAC_EINVAL;
    }
    if (!powered(d, &torn)) {
        return HAAC_EIO;
    }
    if (torn) {
        value |= (uint32_t)rng_next(&d->rng); /* some of the bits did not make it */
    }
    d->mem[copy][word] &= value;
    return torn ? HAAC_EIO : HAAC_OK;
}

haac_err_t hal_nvm_flush(hal_nvm_t *d, uint8_t copy)
{
    (void)d;
    (void)copy;
    return HAAC_OK;
}

haac_err_t hal_nvm_read(hal_nvm_t *d, uint8_t copy, uint32_t word, uint32_t *value)
{
    if (copy >= STORE_COPIES || word >= d->words) {
        return HAAC_EINVAL;
    }
    *value = d->mem[copy][word];
    return HAAC_OK;
}

/* ---- a node whose application objects live in a table ---- */
static float app_real[0x200][5];
static uint8_t app_kind;

static void app_send(void *user, const hal_can_frame_t *f) { (void)user; (void)f; }

static uint32_t app_read(void *user, const co_od_entry_t *e, uint8_t *buf, uint8_t *len)
{
    (void)user;
    if (e->type == CO_REAL32 && e->index >= 0x2100 && e->index < 0x2300) {
        memcpy(buf, &app_real[e->index - 0x2100][e->sub], 4);
        *len = 4;
        return 0;
    }
    memset(buf, 0, 4);
    buf[0] = app_kind;
    *len = e->size;
    return 0;
}

static uint32_t app_write(void *user, const co_od_entry_t *e, const uint8_t *buf, uint8_t len)
{
    (void)user;
    (void)len;
    if (e->type == CO_REAL32 && e->index >= 0x2100 && e->index < 0x2300) {
        memcpy(&app_real[e->index - 0x2100][e->sub], buf, 4);
    } else if (e->loc == CO_LOC_APP) {
        app_kind = buf[0];
    }
    return 0;
}

static const co_app_t app = {NULL, app_send, app_read, app_write, NULL, NULL};

static co_node_t node;

static void fresh_node(void)
{
    memset(app_real, 0, sizeof app_real);
    app_kind = 0;
    assert_int_equal(co_node_init(&node, 3, &app), HAAC_OK);
}

/* A parameter set derived from a number, on the node and its application. */
static void set_values(uint32_t v)
{
    node.ram.hb_producer_ms = (uint16_t)(100 + v);
    node.ram.tpdo_map[1].value[0] = 0x23100118u;
    node.ram.tpdo_comm[3].event_ms = (uint16_t)(7 * v);
    node.ram.rated_torque[1] = 1000u + v;
    memset(node.ram.label, 0, sizeof node.ram.label);
    memcpy(node.ram.label, v & 1 ? "odd set" : "even set, longer", v & 1 ? 7 : 16);
    app_real[0x0C][1] = 200.0f + (float)v; /* Kf[0], 0x210C sub 1 */
    app_real[0x101][2] = -1.5f * (float)v; /* trajectory amplitude of joint 2, 0x2201 sub 2 */
    app_kind = (uint8_t)(v % 3);
}

static int has_values(uint32_t v)
{
    return node.ram.hb_producer_ms == (uint16_t)(100 + v) && node.ram.tpdo_comm[3].event_ms == (uint16_t)(7 * v) &&
           node.ram.rated_torque[1] == 1000u + v &&
           memcmp(node.ram.label, v & 1 ? "odd set" : "even set, longer", v & 1 ? 7 : 16) == 0 &&
           app_real[0x0C][1] == 200.0f + (float)v && app_real[0x101][2] == -1.5f * (float)v && app_kind == v % 3;
}

static void blank_nvm(void)
{
    memset(&nvm, 0xFF, sizeof nvm.mem);
    nvm.words = WORDS;
    nvm.ops_left = -1;
    nvm.rng.s = 0x9E3779B97F4A7C15ull;
}

/* boot: a fresh node, scan, load */
static store_t reboot(void)
{
    store_t s;
    fresh_node();
    assert_int_equal(store_scan(&s, &nvm), HAAC_OK);
    assert_int_equal(store_load(&s, &nvm, &node), HAAC_OK);
    return s;
}

static void test_crc32_is_zlibs(void **state)
{
    (void)state;
    assert_int_equal(store_crc32(0, (const uint8_t *)"123456789", 9), 0xCBF43926u);
    assert_int_equal(store_crc32(store_crc32(0, (const uint8_t *)"1234", 4), (const uint8_t *)"56789", 5),
                     0xCBF43926u);
}

static void test_save_load_and_alternate_copies(void **state)
{
    store_t s;
    (void)state;
    blank_nvm();
    s = reboot();
    assert_int_equal(s.source, STORE_SRC_DEFAULTS);
    assert_int_equal(node.ram.hb_producer_ms, 100); /* the default */
    set_values(5);
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    assert_int_equal(s.copy, 0);
    assert_int_equal(s.seq, 1);
    s = reboot();
    assert_int_equal(s.source, STORE_SRC_COPY_A);
    assert_int_equal(s.refused, 0);
    assert_true(has_values(5));
    set_values(6);
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    assert_int_equal(s.copy, 1);
    set_values(7);
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    assert_int_equal(s.copy, 0);
    assert_int_equal(s.seq, 3);
    s = reboot();
    assert_int_equal(s.source, STORE_SRC_COPY_A);
    assert_true(has_values(7));
    /* not stored: the statusword and the live values */
    node.ram.statusword = 0x27;
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    s = reboot();
    assert_int_equal(node.ram.statusword, 0);
    assert_int_equal(s.source, STORE_SRC_COPY_B);
}

/* The copies before the cut: what the interrupted store leaves must load as before or as after. */
static void power_cut_everywhere(uint32_t before, uint32_t after, int two_records)
{
    static uint32_t saved[STORE_COPIES][WORDS];
    store_t s;
    uint32_t ops, cut, n_before = 0, n_after = 0;

    blank_nvm();
    s = reboot();
    if (two_records) {
        set_values(before + 100);
        assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    }
    set_values(before);
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    memcpy(saved, nvm.mem, sizeof saved);
    /* how many operations a whole store takes */
    set_values(after);
    nvm.ops = 0;
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    ops = nvm.ops;
    assert_true(ops > 40); /* an erase and every word */
    for (cut = 1; cut <= ops; cut++) {
        store_t boot;
        memcpy(nvm.mem, saved, sizeof saved);
        fresh_node();
        assert_int_equal(store_scan(&s, &nvm), HAAC_OK);
        set_values(after);
        nvm.ops_left = (long)cut; /* operation number cut is torn, the power is gone */
        (void)store_save(&s, &nvm, &node, STORE_SET_ALL, 0);
        nvm.ops_left = -1;
        boot = reboot();
        assert_true(boot.source == STORE_SRC_COPY_A || boot.source == STORE_SRC_COPY_B);
        assert_int_equal(boot.refused, 0);
        if (has_values(before)) {
            n_before++;
        } else if (has_values(after)) {
            n_after++;
            assert_int_equal(cut, ops); /* only the commit word, if its bits all made it */
        } else {
            fail_msg("power cut at operation %u of %u: neither the old nor the new parameters", cut, ops);
        }
    }
    assert_int_equal(n_before + n_after, ops);
    assert_true(n_before >= ops - 1);
    print_message("power cut at each of %u operations: %u loaded the previous set, %u the new one\n", ops,
                  n_before, n_after);
}

static void test_power_cut_at_every_word(void **state)
{
    (void)state;
    power_cut_everywhere(1, 2, 0); /* copy A holds the only record, B is written */
    power_cut_everywhere(3, 4, 1); /* both hold records, the older is overwritten */
}

static void test_bad_crc_and_unknown_version(void **state)
{
    store_t s;
    uint32_t crc = 0, i, L;
    (void)state;
    blank_nvm();
    s = reboot();
    set_values(1);
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    nvm.mem[0][10] ^= 0x00010000u; /* one bit of the payload */
    s = reboot();
    assert_int_equal(s.source, STORE_SRC_BAD_CRC);
    assert_int_equal(node.ram.hb_producer_ms, 100);
    /* a valid record of another format version */
    nvm.mem[0][10] ^= 0x00010000u;
    nvm.mem[0][1] = 99u;
    L = nvm.mem[0][3];
    for (i = 0; i < STORE_HEADER_WORDS + L; i++) {
        uint8_t b[4];
        co_put_u32(b, nvm.mem[0][i]);
        crc = store_crc32(crc, b, 4);
    }
    nvm.mem[0][STORE_HEADER_WORDS + L] = crc;
    s = reboot();
    assert_int_equal(s.source, STORE_SRC_BAD_VERSION);
    assert_false(s.valid);
    /* a good copy next to a bad one is used */
    set_values(2);
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    assert_int_equal(s.copy, 0); /* nothing valid before: copy A */
    nvm.mem[1][0] = 0x12345678u;  /* garbage in B */
    s = reboot();
    assert_int_equal(s.source, STORE_SRC_COPY_A);
    assert_true(has_values(2));
}

/* Word 1 of copy 0 set to w, the CRC made to match. */
static void set_word1(uint32_t w)
{
    uint32_t crc = 0, i, L = nvm.mem[0][3];
    nvm.mem[0][1] = w;
    for (i = 0; i < STORE_HEADER_WORDS + L; i++) {
        uint8_t b[4];
        co_put_u32(b, nvm.mem[0][i]);
        crc = store_crc32(crc, b, 4);
    }
    nvm.mem[0][STORE_HEADER_WORDS + L] = crc;
}

/* Give entry (index, sub) of copy 0 another index (a parameter the table no longer has). */
static void move_entry(uint16_t index, uint8_t sub, uint16_t to)
{
    uint32_t pos = STORE_HEADER_WORDS, end = STORE_HEADER_WORDS + nvm.mem[0][3];
    while (pos < end) {
        uint32_t hdr = nvm.mem[0][pos];
        if ((hdr >> 16) == index && (uint8_t)(hdr >> 8) == sub) {
            nvm.mem[0][pos] = ((uint32_t)to << 16) | (hdr & 0xFFFFu);
            set_word1(nvm.mem[0][1]);
            return;
        }
        pos += 1u + ((hdr & 0x7Fu) + 3u) / 4u;
    }
    fail_msg("no entry 0x%04X sub %u", index, sub);
}

/* Of a record of another parameter table only the communication set is loaded. */
static void app_defaults_comm_kept(uint32_t v)
{
    assert_int_equal(node.ram.hb_producer_ms, 100 + v);       /* comm */
    assert_int_equal(node.ram.tpdo_comm[3].event_ms, 7 * v); /* comm */
    assert_int_equal(node.ram.node_id, 42);                  /* comm */
    assert_int_equal(node.ram.rated_torque[1], 600000u);     /* app: the default */
    assert_true(app_real[0x0C][1] == 0.0f);                  /* a parameter: the default */
    assert_int_equal(app_kind, 0);
}

static void test_a_record_of_another_parameter_layout_keeps_only_its_comm_set(void **state)
{
    store_t s;
    uint32_t w;
    (void)state;
    blank_nvm();
    s = reboot();
    set_values(1);
    node.ram.node_id = 42;
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    w = nvm.mem[0][1];
    assert_int_equal(w & 0xFFFFu, HAAC_OD_STORE_FORMAT);
    assert_int_equal(w >> 24, CTRL_PARAMS_LAYOUT_ID);
    /* the same format version, the layout byte of another table, or none (older records) */
    set_word1((w & 0x00FFFFFFu) | ((uint32_t)(CTRL_PARAMS_LAYOUT_ID ^ 0x01u) << 24));
    s = reboot();
    assert_int_equal(s.source, STORE_SRC_BAD_VERSION);
    assert_true(s.valid);
    assert_int_equal(s.refused, 0);
    app_defaults_comm_kept(1);
    set_word1(w & 0x00FFFFFFu);
    s = reboot();
    assert_int_equal(s.source, STORE_SRC_BAD_VERSION);
    app_defaults_comm_kept(1);
    /* a parameter the other table had and this one has not is no refusal */
    move_entry(0x210C, 1, 0x21FE);
    s = reboot();
    assert_int_equal(s.refused, 0);
    app_defaults_comm_kept(1);
    /* a store of the communication set carries no application value of the other table over */
    node.ram.hb_producer_ms = 103;
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_COMM, 0), HAAC_OK);
    assert_int_equal(nvm.mem[1][1] >> 24, CTRL_PARAMS_LAYOUT_ID);
    s = reboot();
    assert_int_equal(s.source, STORE_SRC_COPY_B);
    assert_int_equal(node.ram.hb_producer_ms, 103);
    assert_int_equal(node.ram.rated_torque[1], 600000u);
    assert_true(app_real[0x0C][1] == 0.0f);
    /* the record of this table: everything */
    blank_nvm();
    s = reboot();
    set_values(1);
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    s = reboot();
    assert_int_equal(s.source, STORE_SRC_COPY_A);
    assert_true(has_values(1));
}

static void test_sets_and_restore(void **state)
{
    store_t s;
    (void)state;
    blank_nvm();
    s = reboot();
    set_values(1);
    node.ram.node_id = 42;
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    /* store the communication set only: the application values stay as stored */
    set_values(2);
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_COMM, 0), HAAC_OK);
    s = reboot();
    assert_int_equal(node.ram.hb_producer_ms, 102);     /* comm: the new value */
    assert_int_equal(node.ram.rated_torque[1], 1001u);  /* app: the old one */
    assert_true(app_real[0x0C][1] == 201.0f);
    assert_int_equal(node.ram.node_id, 42);
    /* restore every default: the node-ID stays */
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 1), HAAC_OK);
    s = reboot();
    assert_int_equal(s.source, STORE_SRC_RESTORED);
    assert_int_equal(node.ram.hb_producer_ms, 100);
    assert_int_equal(node.ram.rated_torque[1], 600000u);
    assert_true(app_real[0x0C][1] == 0.0f);
    assert_int_equal(node.ram.node_id, 42);
}

/* A stored node-ID moves the predefined COB-IDs; a COB-ID set by the master stays. */
static void test_cob_ids_follow_a_new_node_id(void **state)
{
    store_t s;
    uint8_t buf[CO_OD_MAX_SIZE], len = 0;
    (void)state;
    blank_nvm();
    s = reboot(); /* node 3 */
    assert_int_equal(node.ram.tpdo_comm[0].cob_id, 0x40000183u);
    node.ram.rpdo_comm[2].cob_id = 0x1C0u; /* the encoder's TPDO1: not this node's */
    node.ram.node_id = 9;                  /* the node-ID after the next reset */
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    assert_int_equal(store_scan(&s, &nvm), HAAC_OK);
    assert_true(store_find(&s, &nvm, 0x2000, 0, buf, &len));
    assert_int_equal(len, 1);
    assert_int_equal(buf[0], 9);
    memset(app_real, 0, sizeof app_real);
    assert_int_equal(co_node_init(&node, buf[0], &app), HAAC_OK);
    assert_int_equal(store_load(&s, &nvm, &node), HAAC_OK);
    assert_int_equal(s.refused, 0);
    assert_int_equal(node.ram.tpdo_comm[0].cob_id, 0x40000189u);
    assert_int_equal(node.ram.tpdo_comm[3].cob_id, 0xC0000489u);
    assert_int_equal(node.ram.emcy_cob_id, 0x89u);
    assert_int_equal(node.ram.rpdo_comm[2].cob_id, 0x1C0u);
    assert_false(store_find(&s, &nvm, 0x6041, 0, buf, &len));
}

static void test_unknown_entries_and_overflow(void **state)
{
    store_t s;
    uint32_t crc = 0, i, L;
    (void)state;
    blank_nvm();
    s = reboot();
    set_values(1);
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    /* rename the first entry to an object this firmware does not have */
    nvm.mem[0][4] = (0x5FFFu << 16) | (nvm.mem[0][4] & 0xFFFFu);
    L = nvm.mem[0][3];
    for (i = 0; i < STORE_HEADER_WORDS + L; i++) {
        uint8_t b[4];
        co_put_u32(b, nvm.mem[0][i]);
        crc = store_crc32(crc, b, 4);
    }
    nvm.mem[0][STORE_HEADER_WORDS + L] = crc;
    s = reboot();
    assert_int_equal(s.source, STORE_SRC_COPY_A);
    assert_int_equal(s.refused, 1);
    /* a copy too small for the record: nothing erased */
    blank_nvm();
    s = reboot();
    set_values(3);
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_OK);
    nvm.words = 40;
    nvm.ops = 0;
    assert_int_equal(store_save(&s, &nvm, &node, STORE_SET_ALL, 0), HAAC_EOVERFLOW);
    assert_int_equal(nvm.ops, 0);
    nvm.words = WORDS;
    print_message("a record of every stored object: %u words of %u\n", s.words + STORE_HEADER_WORDS + 1u, WORDS);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc32_is_zlibs),
        cmocka_unit_test(test_save_load_and_alternate_copies),
        cmocka_unit_test(test_power_cut_at_every_word),
        cmocka_unit_test(test_bad_crc_and_unknown_version),
        cmocka_unit_test(test_a_record_of_another_parameter_layout_keeps_only_its_comm_set),
        cmocka_unit_test(test_sets_and_restore),
        cmocka_unit_test(test_cob_ids_follow_a_new_node_id),
        cmocka_unit_test(test_unknown_entries_and_overflow),
    };
    return cmocka_run_group_tests_name("store", tests, NULL, NULL);
}
