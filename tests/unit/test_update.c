/*
 * test_update.c - the drive's side of an update on the DBC protocol
 * (firmware/app/update.c) with the drive on the HAL in memory and two slots
 * in memory: a whole update and the new image's trial and confirm, the
 * refusals with their reasons, a resumed transfer, and a power cut at every
 * flash operation of the transfer, the check, the install, the first boot and
 * the confirm, after each of which the drive boots a valid image; the same
 * update by the operations CiA 302-3's objects call (drive_canopen.c), and
 * their refusals with 0x1F57's error.
 */
#include <string.h>
#include "test_support.h"
#include "boot.h"
#include "image.h"
#include "sha256.h"
#include "ed25519.h"
#include "update.h"
#include "drive_int.h"
#include "hal_mem.h"
#include "gen/haac_can.h"
#include "gen/haac_layout.h"

#define SLOT_BYTES 0x4000u
#define SECTOR_BYTES 0x1000u
#define BOARD 0x04050001u
#define CODE_BYTES 1000u
#define MAX_TX 4096

/* ---- two slots in memory, NOR rules, a power cut after n operations ---- */
struct hal_slots {
    uint8_t mem[HAL_SLOTS][SLOT_BYTES];
    long cut_at; /* the operation (program, erase) the power fails in, counted in ops; -1: never */
    int off;     /* the power failed: every operation refused */
    long ops;
};

static struct hal_slots slots;

uint32_t hal_slot_size(hal_slots_t *s, uint8_t slot)
{
    (void)s;
    return slot < HAL_SLOTS ? SLOT_BYTES : 0u;
}

haac_err_t hal_slot_read(hal_slots_t *s, uint8_t slot, uint32_t off, void *buf, uint32_t n)
{
    if (slot >= HAL_SLOTS || off > SLOT_BYTES || n > SLOT_BYTES - off) {
        return HAAC_EINVAL;
    }
    memcpy(buf, &s->mem[slot][off], n);
    return HAAC_OK;
}

/* 1 if this operation is the one the power fails in */
static int cut_now(struct hal_slots *s)
{
    if (s->cut_at >= 0 && s->ops == s->cut_at) {
        s->off = 1;
        s->cut_at = -1;
        return 1;
    }
    s->ops++;
    return 0;
}

haac_err_t hal_slot_program(hal_slots_t *s, uint8_t slot, uint32_t off, uint32_t value)
{
    uint32_t w;

    if (slot >= HAL_SLOTS || off > SLOT_BYTES - 4u || (off & 3u) != 0u) {
        return HAAC_EINVAL;
    }
    if (s->off) {
        return HAAC_EIO;
    }
    memcpy(&w, &s->mem[slot][off], 4u);
    w &= cut_now(s) ? (value | 0xFFFF0000u) : value; /* a cut word: half of its bits */
    memcpy(&s->mem[slot][off], &w, 4u);
    return s->off ? HAAC_EIO : HAAC_OK;
}

haac_err_t hal_slot_erase(hal_slots_t *s, uint8_t slot, uint32_t off, uint32_t *end)
{
    uint32_t start = off / SECTOR_BYTES * SECTOR_BYTES;

    if (slot >= HAL_SLOTS || off >= SLOT_BYTES) {
        return HAAC_EINVAL;
    }
    if (s->off) {
        return HAAC_EIO;
    }
    /* a cut erase: half of the sector */
    memset(&s->mem[slot][start], 0xFF, cut_now(s) ? SECTOR_BYTES / 2u : SECTOR_BYTES);
    *end = start + SECTOR_BYTES;
    return s->off ? HAAC_EIO : HAAC_OK;
}

/* ---- the drive, its update, the host's frames ---- */
static drive_t drv;
static update_t upd;
static hal_can_frame_t sent[MAX_TX];
static struct hal_can can;
static struct hal_tick tick;
static struct hal_accel accel;
static struct hal_power power;
static uint8_t pub[32], priv[64], other_pub[32], other_priv[64];
static const uint32_t load[HAL_SLOTS] = {0x08010200u, 0x08080200u};
static int resets;
static drive_protocol_t protocol = DRIVE_PROTOCOL_DBC;
static int no_confirm;
static uint8_t node = 1u;       /* the drive's node-ID: its ids are node 1's + HAAC_CAN_NODE_OFFSET */
static uint8_t begin_flags;     /* UpdateBegin's Flags (UPDATE_FLAG_GROUP: group mode) */
static int via_group;           /* data() sends UpdateGroupData, not this node's UpdateData */

static void on_reset(void *ctx)
{
    (void)ctx;
    resets++;
}

static void ticks(int n)
{
    int i;
    for (i = 0; i < n; i++) {
        hal_mem_tick(&tick);
        drive_on_tick(&drv);
        update_poll(&upd, &drv);
    }
}

/* Power on: the boot decision (as the bootloader), then the drive and its update. HAAC_OK or the
 * decision's error (the power failed in it). */
static haac_err_t boot_try(boot_result_t *out)
{
    boot_result_t br;
    drive_config_t cfg;
    drive_hal_t hal;
    haac_err_t err;

    slots.off = 0;
    err = boot_decide(&slots, BOARD, load, pub, 0u, &br);
    *out = br;
    if (err != HAAC_OK) {
        return err;
    }
    memset(&drv, 0, sizeof drv);
    hal_mem_can_init(&can, sent, MAX_TX);
    memset(&tick, 0, sizeof tick);
    drive_config_default(&cfg, ctrl_backend_find("f32"));
    cfg.protocol = protocol;
    cfg.node_id = node;
    update_init(&upd, &slots, BOARD, load, pub, br.slot, br.reason);
    upd.reset = on_reset;
    upd.no_confirm = no_confirm;
    memset(&hal, 0, sizeof hal);
    hal.can = &can;
    hal.tick = &tick;
    hal.accel = &accel;
    hal.power = &power;
    hal.update = update_ops(&upd);
    assert_int_equal(drive_init(&drv, &cfg, &hal), HAAC_OK);
    return HAAC_OK;
}

static boot_result_t boot(void)
{
    boot_result_t br;
    assert_int_equal(boot_try(&br), HAAC_OK);
    return br;
}

static void rx(uint32_t id, uint8_t dlc, const uint8_t *data)
{
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    memcpy(f.data, data, dlc);
    drive_on_frame(&drv, &f);
}

/* The last UpdateAck of op since frame from: 1 and it, else 0. */
static int last_ack(uint32_t from, uint8_t op, struct haac_can_update_ack_t *m)
{
    uint32_t i;
    int found = 0;
    for (i = from; i < can.head; i++) {
        struct haac_can_update_ack_t a;
        if (sent[i % MAX_TX].id == HAAC_CAN_UPDATE_ACK_FRAME_ID + HAAC_CAN_NODE_OFFSET(node) &&
            haac_can_update_ack_unpack(&a, sent[i % MAX_TX].data, sent[i % MAX_TX].dlc) == 0 && a.op == op) {
            *m = a;
            found = 1;
        }
    }
    return found;
}

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

/* The stream of a signed image (header || code || trailer) for slot; returns its bytes. */
static uint32_t make_image(uint8_t *out, uint8_t slot, uint32_t version, uint32_t board, const uint8_t *pk,
                           const uint8_t *sk)
{
    uint8_t hash[32];
    uint8_t msg[40];
    uint32_t i;

    memset(out, 0, IMAGE_HEADER_BYTES);
    put_u32(&out[0], IMAGE_MAGIC);
    out[4] = IMAGE_FORMAT;
    out[6] = (uint8_t)IMAGE_HEADER_BYTES;
    out[7] = (uint8_t)(IMAGE_HEADER_BYTES >> 8);
    put_u32(&out[8], CODE_BYTES);
    put_u32(&out[12], board);
    put_u32(&out[16], version);
    put_u32(&out[28], load[slot]);
    for (i = 0u; i < CODE_BYTES; i++) {
        out[IMAGE_HEADER_BYTES + i] = (uint8_t)(i * 13u + version);
    }
    assert_int_equal(haac_sha256_begin(), HAAC_OK);
    haac_sha256_update(out, IMAGE_HEADER_BYTES + CODE_BYTES);
    haac_sha256_end(hash);
    memcpy(&out[IMAGE_HEADER_BYTES + CODE_BYTES], hash, 32u);
    memcpy(msg, IMAGE_SIG_TAG, 8u);
    memcpy(&msg[8], hash, 32u);
    ed25519_sign(&out[IMAGE_HEADER_BYTES + CODE_BYTES + 32u], msg, sizeof msg, pk, sk);
    return IMAGE_HEADER_BYTES + CODE_BYTES + IMAGE_TRAILER_BYTES;
}

/* UpdateBegin, then the main loop until its ack: its Result. */
static int begin(const uint8_t *img, uint32_t n, uint32_t *offset)
{
    const uint8_t *h = &img[IMAGE_HEADER_BYTES + CODE_BYTES];
    struct haac_can_update_begin_t m = {.size = n, .flags = begin_flags,
                                        .image_id = (uint32_t)h[0] | ((uint32_t)h[1] << 8) | ((uint32_t)h[2] << 16) |
                                                    ((uint32_t)h[3] << 24)};
    struct haac_can_update_ack_t a;
    uint8_t buf[8];
    uint32_t from = can.head;
    int k;

    (void)haac_can_update_begin_pack(buf, &m, sizeof buf);
    rx(HAAC_CAN_UPDATE_BEGIN_FRAME_ID + HAAC_CAN_NODE_OFFSET(node), 8u, buf);
    for (k = 0; k < 50 && !last_ack(from, 0u, &a); k++) {
        ticks(1);
    }
    assert_true(last_ack(from, 0u, &a));
    *offset = a.offset;
    return a.result;
}

/* Frames from byte offset to byte end (a multiple of 7, or n). */
static void data(const uint8_t *img, uint32_t n, uint32_t offset, uint32_t end)
{
    uint32_t o;
    for (o = offset; o < end && o < n; o += 7u) {
        uint8_t f[8];
        uint32_t k = n - o < 7u ? n - o : 7u;
        f[0] = (uint8_t)(o / 7u);
        memcpy(&f[1], &img[o], k);
        rx(via_group ? HAAC_CAN_UPDATE_GROUP_DATA_FRAME_ID : HAAC_CAN_UPDATE_DATA_FRAME_ID + HAAC_CAN_NODE_OFFSET(node),
           (uint8_t)(1u + k), f);
    }
}

/* UpdateEnd(op); for Verify the main loop until its ack. The ack's Result, *reason its Reason. */
static int end(uint8_t op, uint8_t flags, uint8_t *reason)
{
    uint8_t m[2] = {op, flags};
    struct haac_can_update_ack_t a;
    uint32_t from = can.head;
    uint8_t want = (uint8_t)(op + 2u);
    int k;

    rx(HAAC_CAN_UPDATE_END_FRAME_ID + HAAC_CAN_NODE_OFFSET(node), 2u, m);
    for (k = 0; k < 20 && !last_ack(from, want, &a); k++) {
        ticks(1);
    }
    if (!last_ack(from, want, &a)) {
        return 1; /* no ack */
    }
    if (reason != NULL) {
        *reason = a.reason;
    }
    return a.result;
}

/* A whole transfer and check: the Verify's Result. */
static int update(const uint8_t *img, uint32_t n, uint8_t *reason)
{
    uint32_t off = 0u;
    int r = begin(img, n, &off);
    if (r != 0) {
        return r;
    }
    data(img, n, off, n);
    return end(0u, 0u, reason);
}

/* Boot, and run long enough for a trial image to confirm itself. */
static boot_result_t boot_and_run(void)
{
    boot_result_t br = boot();
    ticks((int)drv.hb_every + 2);
    return br;
}

static uint8_t img1[2048], img2[2048];

/* Erased slots, no cut planned. */
static void wipe(void)
{
    memset(slots.mem, 0xFF, sizeof slots.mem);
    slots.cut_at = -1;
    slots.off = 0;
    slots.ops = 0;
}

static int setup(void **state)
{
    static const uint8_t seed[32] = {9, 8, 7};
    static const uint8_t seed2[32] = {42};
    (void)state;
    ed25519_create_keypair(pub, priv, seed);
    ed25519_create_keypair(other_pub, other_priv, seed2);
    wipe();
    resets = 0;
    protocol = DRIVE_PROTOCOL_DBC;
    no_confirm = 0;
    node = 1u;
    begin_flags = 0u;
    via_group = 0;
    return 0;
}

/* Empty slots: 1.0 to B, activate, the trial boot confirms itself; 2.0 to A likewise. */
static void test_update_trial_confirm(void **state)
{
    uint32_t n1, n2;
    boot_result_t br;
    uint8_t reason = 0xFF;
    (void)state;
    br = boot();
    assert_int_equal(br.slot, BOOT_NONE);
    n1 = make_image(img1, 1u, 0x01000000u, BOARD, pub, priv);
    assert_int_equal(update(img1, n1, &reason), 0);
    assert_int_equal(end(2u, 0u, NULL), 0); /* Activate */
    ticks(10);
    assert_int_equal(resets, 1);
    br = boot();
    assert_int_equal(br.slot, 1u);
    assert_int_equal(br.reason, BOOT_REASON_TRIAL);
    assert_true(upd.trial);
    ticks((int)drv.hb_every + 2);
    assert_false(upd.trial); /* confirmed itself in IDLE after a heartbeat period */
    br = boot();
    assert_int_equal(br.slot, 1u);
    assert_int_equal(br.reason, BOOT_REASON_NONE);
    n2 = make_image(img2, 0u, 0x02000000u, BOARD, pub, priv);
    assert_int_equal(update(img2, n2, &reason), 0);
    br = boot_and_run();
    assert_int_equal(br.slot, 0u);
    assert_int_equal(br.version, 0x02000000u);
    br = boot();
    assert_int_equal(br.reason, BOOT_REASON_NONE);
}

/* Another key, another board, a changed byte, an older version, a short transfer, the wrong slot:
 * each refused with its reason; the confirmed image boots. */
static void test_refusals(void **state)
{
    uint32_t n;
    uint8_t reason = 0;
    boot_result_t br;
    (void)state;
    boot();
    n = make_image(img1, 1u, 0x02000000u, BOARD, pub, priv);
    assert_int_equal(update(img1, n, &reason), 0);
    boot_and_run();
    n = make_image(img2, 0u, 0x03000000u, BOARD, other_pub, other_priv);
    assert_int_equal(update(img2, n, &reason), HAAC_EINVAL);
    assert_int_equal(reason, IMAGE_BAD_SIGNATURE);
    n = make_image(img2, 0u, 0x03000000u, 0x02050001u, pub, priv);
    assert_int_equal(update(img2, n, &reason), HAAC_EINVAL);
    assert_int_equal(reason, IMAGE_BAD_BOARD);
    n = make_image(img2, 1u, 0x03000000u, BOARD, pub, priv); /* linked for B, which runs */
    assert_int_equal(update(img2, n, &reason), HAAC_EINVAL);
    assert_int_equal(reason, IMAGE_BAD_SLOT);
    n = make_image(img2, 0u, 0x03000000u, BOARD, pub, priv);
    img2[IMAGE_HEADER_BYTES + 10u] ^= 0x40u;
    assert_int_equal(update(img2, n, &reason), HAAC_EINVAL);
    assert_int_equal(reason, IMAGE_BAD_HASH);
    n = make_image(img2, 0u, 0x01000000u, BOARD, pub, priv);
    assert_int_equal(update(img2, n, &reason), HAAC_EINVAL);
    assert_int_equal(reason, IMAGE_DOWNGRADE);
    n = make_image(img2, 0u, 0x03000000u, BOARD, pub, priv);
    {
        uint32_t off = 1u;
        assert_int_equal(begin(img2, n, &off), 0);
        data(img2, n, 0u, 7u * 40u);
        assert_int_not_equal(end(0u, 0u, &reason), 0);
        assert_int_equal(reason, IMAGE_TRUNCATED);
    }
    br = boot();
    assert_int_equal(br.slot, 1u);
    assert_int_equal(br.version, 0x02000000u);
    assert_int_equal(br.reason, BOOT_REASON_NONE);
    /* allowed downgrade: Flags bit 0 */
    n = make_image(img2, 0u, 0x01000000u, BOARD, pub, priv);
    {
        uint32_t off = 1u;
        assert_int_equal(begin(img2, n, &off), 0);
        data(img2, n, 0u, n);
        assert_int_equal(end(0u, IMAGE_FLAG_ALLOW_DOWNGRADE, &reason), 0);
    }
}

/* A gap in the frames is NAKed with the offset reached; UpdateBegin again resumes there, and the
 * acks come at whole multiples of 16 frames again. */
static void test_gap_and_resume(void **state)
{
    uint32_t n, off = 1u;
    uint8_t reason = 0;
    struct haac_can_update_ack_t a;
    uint32_t from;
    (void)state;
    boot();
    n = make_image(img1, 1u, 0x01000000u, BOARD, pub, priv);
    assert_int_equal(begin(img1, n, &off), 0);
    assert_int_equal(off, 0u);
    data(img1, n, 0u, 7u * 50u);
    from = can.head;
    data(img1, n, 7u * 52u, 7u * 60u); /* frames 50, 51 lost */
    assert_true(last_ack(from, 1u, &a));
    assert_int_equal(a.result, HAAC_EPROTO);
    assert_int_equal(a.offset, 7u * 50u);
    assert_int_equal(begin(img1, n, &off), 0); /* resume */
    assert_int_equal(off, 7u * 50u);
    from = can.head;
    data(img1, n, off, 7u * 64u); /* the acks stay at multiples of 16 frames: a host's pause ends on one */
    assert_true(last_ack(from, 1u, &a));
    assert_int_equal(a.result, HAAC_OK);
    assert_int_equal(a.offset, 7u * 64u);
    data(img1, n, 7u * 64u, n);
    assert_int_equal(end(0u, 0u, &reason), 0);
}

/* UpdateAcks of op with result since frame from. */
/* The MCU's hold (update_hold_plan, _take, _done; docs/update.md "Data during the erase"): the
 * plan's answers and identifiers; the begin ack left to the holder (the erase's end sends none);
 * held bytes taken as UpdateData would, the rest by frames from the Seq the hold reached. */
static void test_hold_plan(void **state)
{
    update_hold_plan_t plan;
    struct haac_can_update_ack_t a;
    uint8_t buf[8];
    uint8_t reason = 0xFF;
    uint32_t n;
    uint32_t half;
    uint32_t from;
    const uint8_t *h;
    struct haac_can_update_begin_t m;
    int k;
    (void)state;
    (void)boot();
    n = make_image(img1, 1u, 0x01000000u, BOARD, pub, priv);
    h = &img1[IMAGE_HEADER_BYTES + CODE_BYTES];
    m.size = n;
    m.flags = 0u;
    m.image_id = (uint32_t)h[0] | ((uint32_t)h[1] << 8) | ((uint32_t)h[2] << 16) | ((uint32_t)h[3] << 24);
    (void)haac_can_update_begin_pack(buf, &m, sizeof buf);
    assert_int_equal(update_hold_plan(&upd, &drv, &plan), 0); /* nothing erasing */
    from = can.head;
    rx(HAAC_CAN_UPDATE_BEGIN_FRAME_ID + HAAC_CAN_NODE_OFFSET(node), 8u, buf);
    assert_int_equal(update_hold_plan(&upd, &drv, &plan), 1);
    assert_int_equal(update_hold_plan(&upd, &drv, &plan), 0); /* once */
    assert_int_equal(plan.base, 0u);
    assert_int_equal(plan.total, n);
    assert_int_equal(plan.data_id, HAAC_CAN_UPDATE_DATA_FRAME_ID + HAAC_CAN_NODE_OFFSET(node));
    assert_int_equal(plan.group_id, 0u);
    assert_int_equal(plan.control_id[0], HAAC_CAN_UPDATE_BEGIN_FRAME_ID + HAAC_CAN_NODE_OFFSET(node));
    assert_int_equal(plan.control_id[1], HAAC_CAN_UPDATE_END_FRAME_ID + HAAC_CAN_NODE_OFFSET(node));
    assert_int_equal(plan.begin.id, HAAC_CAN_UPDATE_ACK_FRAME_ID + HAAC_CAN_NODE_OFFSET(node));
    assert_int_equal(haac_can_update_ack_unpack(&a, plan.begin.data, plan.begin.dlc), 0);
    assert_int_equal(a.op, 0u);
    assert_int_equal(a.result, 0);
    assert_int_equal(a.slot, 1u);
    assert_int_equal(haac_can_update_ack_unpack(&a, plan.ack.data, plan.ack.dlc), 0);
    assert_int_equal(a.op, 1u);
    assert_int_equal(a.result, 0);
    assert_int_equal(haac_can_update_ack_unpack(&a, plan.nak.data, plan.nak.dlc), 0);
    assert_int_equal(a.op, 1u);
    assert_int_equal(a.result, HAAC_EPROTO);
    assert_int_equal(update_hold_take(&upd, &drv, img1, 7u), HAAC_ESTATE); /* the slot not erased yet */
    for (k = 0; k < 50 && upd.state == UPDATE_ERASING; k++) {
        ticks(1);
    }
    assert_int_equal(upd.state, UPDATE_RECEIVING);
    assert_false(last_ack(from, 0u, &a)); /* the holder sent it */
    half = n / 2u / 7u * 7u;
    assert_int_equal(update_hold_take(&upd, &drv, img1, half - 7u), HAAC_OK);
    assert_int_equal(update_hold_take(&upd, &drv, &img1[half - 7u], 7u), HAAC_OK);
    assert_int_equal(update_hold_take(&upd, &drv, img1, n), HAAC_ESTATE); /* past the image */
    update_hold_done(&upd, (uint8_t)(half / 7u), 0u);
    data(img1, n, half, n);
    assert_int_equal(end(0u, 0u, &reason), 0);
    assert_int_equal(reason, 0u);
    assert_int_equal(end(2u, 0u, NULL), 0);
    ticks(10);
    assert_int_equal(boot_and_run().slot, 1u);
}

static int count_acks(uint32_t from, uint8_t op, int result)
{
    uint32_t i;
    int k = 0;
    for (i = from; i < can.head; i++) {
        struct haac_can_update_ack_t a;
        if (sent[i % MAX_TX].id == HAAC_CAN_UPDATE_ACK_FRAME_ID + HAAC_CAN_NODE_OFFSET(node) &&
            haac_can_update_ack_unpack(&a, sent[i % MAX_TX].data, sent[i % MAX_TX].dlc) == 0 && a.op == op &&
            a.result == result) {
            k++;
        }
    }
    return k;
}

/* The group transfer on node 3: UpdateGroupData (one identifier for every node, not offset) is
 * ignored without the Group flag and taken with it; the acks go out on the node's own UpdateAck; a
 * frame behind the offset (the host rewound the stream for a slower drive) is ignored silently; a
 * gap is NAKed once with the offset; UpdateBegin again resumes; the image verifies. */
static void test_group_stream(void **state)
{
    uint32_t n, off = 1u, from, ignored;
    uint8_t reason = 0;
    struct haac_can_update_ack_t a;
    (void)state;
    node = 3u;
    boot();
    n = make_image(img1, 1u, 0x01000000u, BOARD, pub, priv);
    /* not in group mode: the group's frames are someone else's */
    assert_int_equal(begin(img1, n, &off), 0);
    assert_int_equal(off, 0u);
    via_group = 1;
    from = can.head;
    ignored = drv.stats.rx_ignored;
    data(img1, n, 0u, 7u * 40u);
    assert_int_equal(upd.received, 0u);
    assert_int_equal(can.head, from); /* no ack, no NAK */
    assert_int_equal(drv.stats.rx_ignored, ignored + 40u);
    assert_int_equal(end(1u, 0u, NULL), 0); /* abort */
    /* group mode */
    begin_flags = UPDATE_FLAG_GROUP;
    assert_int_equal(begin(img1, n, &off), 0);
    assert_int_equal(off, 0u);
    from = can.head;
    data(img1, n, 0u, 7u * 50u);
    assert_int_equal(upd.received, 7u * 50u);
    assert_int_equal(count_acks(from, 1u, HAAC_OK), 3); /* at 16, 32, 48 frames, on node 3's UpdateAck */
    assert_true(last_ack(from, 1u, &a));
    assert_int_equal(a.offset, 7u * 48u);
    from = can.head;
    data(img1, n, 7u * 20u, 7u * 50u); /* duplicates: the stream rewound for another drive */
    assert_int_equal(can.head, from);
    assert_int_equal(upd.received, 7u * 50u);
    data(img1, n, 7u * 52u, 7u * 60u); /* a gap: frames 50, 51 lost */
    assert_int_equal(count_acks(from, 1u, HAAC_EPROTO), 1);
    assert_true(last_ack(from, 1u, &a));
    assert_int_equal(a.offset, 7u * 50u);
    data(img1, n, 7u * 50u, 7u * 70u); /* the host rewinds to it */
    assert_int_equal(upd.received, 7u * 70u);
    assert_int_equal(begin(img1, n, &off), 0); /* interrupted: UpdateBegin again resumes */
    assert_int_equal(off, 7u * 70u);
    from = can.head;
    data(img1, n, off, n);
    assert_int_equal(upd.received, n);
    assert_true(last_ack(from, 1u, &a));
    assert_int_equal(a.offset, n);
    assert_int_equal(end(0u, 0u, &reason), 0);
    assert_int_equal(reason, 0);
}

/* A power cut at each flash operation of an update of 2.0 over a confirmed 1.0, from UpdateBegin to
 * the confirm of the new image: after each, the drive boots a valid image (1.0 or 2.0), and an update
 * after the cut succeeds. */
static void test_power_cut_at_every_operation(void **state)
{
    uint32_t n1, n2;
    long total_ops, cut;
    uint8_t reason = 0;
    uint32_t saw_new = 0u, saw_old = 0u;
    (void)state;
    n1 = make_image(img1, 1u, 0x01000000u, BOARD, pub, priv);
    n2 = make_image(img2, 0u, 0x02000000u, BOARD, pub, priv);
    for (cut = -1, total_ops = 0; cut < total_ops; cut++) {
        boot_result_t br;
        wipe();
        boot();
        assert_int_equal(update(img1, n1, &reason), 0);
        boot_and_run();
        boot();
        slots.ops = 0;
        slots.cut_at = cut; /* -1: the uncut run, which counts the operations */
        (void)update(img2, n2, &reason);
        if (!slots.off && boot_try(&br) == HAAC_OK && !slots.off) {
            ticks((int)drv.hb_every + 2); /* the first boot and the confirm */
        }
        if (cut < 0) {
            total_ops = slots.ops;
            assert_int_equal(slots.off, 0);
            assert_true(total_ops > 250); /* a program per word, the erases, the status words */
            continue;
        }
        assert_int_equal(slots.off, 1); /* the power failed in operation cut */
        br = boot_and_run();
        if (br.slot == BOOT_NONE || (br.version != 0x01000000u && br.version != 0x02000000u)) {
            fail_msg("cut at operation %ld of %ld: boots slot %u version 0x%08X", cut, total_ops, (unsigned)br.slot,
                     (unsigned)br.version);
        }
        saw_new += br.version == 0x02000000u;
        saw_old += br.version == 0x01000000u;
        br = boot(); /* confirmed now */
        assert_false(upd.trial);
        if (br.version == 0x01000000u) {
            assert_int_equal(update(img2, n2, &reason), 0); /* the update after the cut */
        }
    }
    assert_true(saw_new > 0u && saw_old > 0u);
    print_message("power cuts: %ld operations cut, all booted a valid image (%u the old, %u the new)\n", total_ops,
                  (unsigned)saw_old, (unsigned)saw_new);
}

/* ---- CiA 302-3: the operations behind 0x1F50/0x1F51/0x1F56/0x1F57 ---- */

static drive_update_info_t info(void)
{
    drive_update_info_t i;
    drv.hal.update->info(drv.hal.update->ctx, &i);
    return i;
}

static uint32_t status_state(void) { return (info().flash_status >> 16) & 0xFFu; }
static uint32_t status_error(void) { return (info().flash_status >> 1) & 0x7Fu; }

/* 0x1F51 = 3, then the main loop until 0x1F57 is no longer busy: the command's result. */
static haac_err_t clear(void)
{
    const drive_update_ops_t *ops = drv.hal.update;
    haac_err_t err = ops->control(ops->ctx, &drv, DRIVE_PROGRAM_CLEAR);
    int k;
    for (k = 0; k < 100 && (info().flash_status & 1u); k++) {
        ticks(1);
    }
    assert_false(info().flash_status & 1u);
    return err;
}

/* 0x1F50 downloaded in chunks of 100 bytes (the SDO server's calls), then the check: HAAC_OK or
 * the first refusal. */
static haac_err_t download(const uint8_t *img, uint32_t n, uint32_t size)
{
    const drive_update_ops_t *ops = drv.hal.update;
    haac_err_t err = ops->program_begin(ops->ctx, &drv, size);
    uint32_t o;
    int k;
    for (o = 0u; err == HAAC_OK && o < n; o += 100u) {
        err = ops->program_write(ops->ctx, o, &img[o], n - o < 100u ? n - o : 100u);
    }
    if (err == HAAC_OK) {
        err = ops->program_end(ops->ctx, 1);
    }
    for (k = 0; k < 20 && (info().flash_status & 1u); k++) {
        ticks(1);
    }
    return err;
}

static uint32_t le32_at(const uint8_t *p) { return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24); }

/* Clear, download, check, 0x1F56 the SHA-256 prefix, start, the trial boot confirmed by 0x80; no
 * DBC frame is sent on the way. */
static void test_cia302_3_download(void **state)
{
    const drive_update_ops_t *ops;
    uint32_t n, from;
    boot_result_t br;
    (void)state;
    boot();
    ops = drv.hal.update;
    n = make_image(img1, 1u, 0x01020003u, BOARD, pub, priv);
    from = can.head;
    assert_int_equal(clear(), HAAC_OK);
    assert_int_equal(status_state(), UPDATE_CLEARED);
    assert_int_equal(download(img1, n, n), HAAC_OK);
    assert_int_equal(status_state(), UPDATE_INSTALLED);
    assert_int_equal(status_error(), UPDATE_FLASH_OK);
    assert_int_equal(info().ident, le32_at(&img1[IMAGE_HEADER_BYTES + CODE_BYTES]));
    for (; from < can.head; from++) { /* no UpdateAck or UpdateHash: the master polls 0x1F57 */
        assert_int_not_equal(sent[from % MAX_TX].id, HAAC_CAN_UPDATE_ACK_FRAME_ID);
        assert_int_not_equal(sent[from % MAX_TX].id, HAAC_CAN_UPDATE_HASH_FRAME_ID);
    }
    assert_int_equal(ops->control(ops->ctx, &drv, DRIVE_PROGRAM_START), HAAC_OK);
    ticks(10);
    assert_int_equal(resets, 1);
    br = boot();
    ops = drv.hal.update;
    assert_int_equal(br.slot, 1u);
    assert_true(info().trial);
    assert_int_equal(info().version, 0x01020003u);
    assert_int_equal(info().ident, le32_at(&img1[IMAGE_HEADER_BYTES + CODE_BYTES])); /* from the trailer */
    assert_int_equal(ops->control(ops->ctx, &drv, DRIVE_PROGRAM_CONFIRM), HAAC_OK);
    assert_false(info().trial);
    br = boot();
    assert_int_equal(br.reason, BOOT_REASON_NONE);
}

/* Without a clear, a size that does not fit, a gap, a short image, another key, in Run, a second
 * clear while erasing, start before a check: each refused, 0x1F57 says why, the image runs on. */
static void test_cia302_3_refusals(void **state)
{
    const drive_update_ops_t *ops;
    uint32_t n;
    (void)state;
    boot();
    ops = drv.hal.update;
    n = make_image(img1, 1u, 0x01000000u, BOARD, pub, priv);
    assert_int_equal(ops->program_begin(ops->ctx, &drv, n), HAAC_ESTATE);
    assert_int_equal(status_error(), UPDATE_FLASH_NOT_CLEARED);
    assert_int_equal(ops->control(ops->ctx, &drv, DRIVE_PROGRAM_START), HAAC_ESTATE);
    assert_int_equal(ops->control(ops->ctx, &drv, 2u), HAAC_EINVAL);
    assert_int_equal(ops->control(ops->ctx, &drv, DRIVE_PROGRAM_CLEAR), HAAC_OK);
    assert_int_equal(ops->control(ops->ctx, &drv, DRIVE_PROGRAM_CLEAR), HAAC_ESTATE); /* erasing */
    ticks(20);
    assert_int_equal(ops->program_begin(ops->ctx, &drv, SLOT_BYTES), HAAC_ERANGE);
    assert_int_equal(ops->program_begin(ops->ctx, &drv, n), HAAC_OK);
    assert_int_equal(ops->program_write(ops->ctx, 0u, img1, 100u), HAAC_OK);
    assert_int_equal(ops->program_write(ops->ctx, 200u, &img1[200], 100u), HAAC_ESTATE); /* a gap */
    assert_int_equal(ops->program_end(ops->ctx, 0), HAAC_OK);                           /* aborted */
    assert_int_equal(status_state(), UPDATE_IDLE);
    assert_int_equal(clear(), HAAC_OK);
    assert_int_equal(download(img1, n - 2u, UINT32_MAX), HAAC_EPROTO); /* unknown size, not whole words */
    assert_int_equal(status_error(), UPDATE_FLASH_FORMAT_ERROR);
    n = make_image(img2, 1u, 0x01000000u, BOARD, other_pub, other_priv);
    assert_int_equal(clear(), HAAC_OK);
    assert_int_equal(download(img2, n, n), HAAC_OK); /* taken; the check refuses it */
    assert_int_equal(status_state(), UPDATE_IDLE);
    assert_int_equal(status_error(), UPDATE_FLASH_FORMAT_ERROR);
    assert_int_equal((info().flash_status >> 8) & 0xFFu, IMAGE_BAD_SIGNATURE);
    assert_int_equal(ops->control(ops->ctx, &drv, DRIVE_PROGRAM_START), HAAC_ESTATE);
    assert_int_equal(drive_enable(&drv), HAAC_OK);
    assert_int_equal(ops->control(ops->ctx, &drv, DRIVE_PROGRAM_CLEAR), HAAC_ESTATE); /* in Run */
    assert_int_equal(resets, 0);
}

/* On CANopen: a trial image that never confirms is reverted after its trials, and that boot sends
 * EMCY 0x6200 with the reason and the slot, then 0x0000. */
static void test_cia302_3_revert_sends_emcy(void **state)
{
    const drive_update_ops_t *ops;
    uint32_t n, i;
    boot_result_t br;
    int boots, emcy = 0, reset_after = 0;
    (void)state;
    protocol = DRIVE_PROTOCOL_CANOPEN;
    boot();
    n = make_image(img1, 1u, 0x01000000u, BOARD, pub, priv);
    assert_int_equal(clear(), HAAC_OK);
    assert_int_equal(download(img1, n, n), HAAC_OK);
    ops = drv.hal.update;
    assert_int_equal(ops->control(ops->ctx, &drv, DRIVE_PROGRAM_START), HAAC_OK);
    br = boot_and_run(); /* 1.0 in B, confirmed */
    assert_int_equal(br.slot, 1u);
    assert_false(info().trial);
    n = make_image(img2, 0u, 0x02000000u, BOARD, pub, priv);
    assert_int_equal(clear(), HAAC_OK);
    assert_int_equal(download(img2, n, n), HAAC_OK);
    ops = drv.hal.update;
    assert_int_equal(ops->control(ops->ctx, &drv, DRIVE_PROGRAM_START), HAAC_OK);
    ticks(10);
    no_confirm = 1; /* 2.0 in A never confirms itself */
    for (boots = 0; boots < 10; boots++) {
        br = boot_and_run(); /* each boot starts the bus log again */
        if (br.reason != BOOT_REASON_TRIAL) {
            break;
        }
    }
    assert_int_equal(br.reason, BOOT_REASON_UNCONFIRMED);
    assert_int_equal(br.slot, 1u); /* back to 1.0 */
    assert_int_equal(info().reason, BOOT_REASON_UNCONFIRMED);
    for (i = 0u; i < can.head; i++) {
        const hal_can_frame_t *f = &sent[i % MAX_TX];
        if (f->id == 0x81u && f->dlc == 8u && f->data[0] == 0x00u && f->data[1] == 0x62u) {
            assert_int_equal(f->data[3], BOOT_REASON_UNCONFIRMED);
            assert_int_equal(f->data[4], 1u);
            emcy++;
        } else if (f->id == 0x81u && emcy == 1 && f->data[0] == 0u && f->data[1] == 0u) {
            reset_after = 1;
        }
    }
    assert_int_equal(emcy, 1);
    assert_true(reset_after);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_update_trial_confirm, setup),
        cmocka_unit_test_setup(test_refusals, setup),
        cmocka_unit_test_setup(test_gap_and_resume, setup),
        cmocka_unit_test_setup(test_group_stream, setup),
        cmocka_unit_test_setup(test_hold_plan, setup),
        cmocka_unit_test_setup(test_power_cut_at_every_operation, setup),
        cmocka_unit_test_setup(test_cia302_3_download, setup),
        cmocka_unit_test_setup(test_cia302_3_refusals, setup),
        cmocka_unit_test_setup(test_cia302_3_revert_sends_emcy, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
