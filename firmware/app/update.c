/*
 * update.c - the drive's side of a firmware update (update.h).
 */
#include <stddef.h>
#include <string.h>
#include "update.h"
#include "drive_int.h"
#include "gen/haac_can.h"

#define OP_BEGIN 0u
#define OP_DATA 1u
#define OP_VERIFY 2u
#define OP_ABORT 3u
#define OP_ACTIVATE 4u
#define END_VERIFY 0u
#define END_ABORT 1u
#define END_ACTIVATE 2u
#define END_INFO 3u
#define ACTIVATE_DELAY_TICKS 8u /* the Ack goes out before the reset */
#define HASH_FRAMES 6u
#define HASH_BYTES_PER_FRAME 6u

static uint32_t le32(const uint8_t *b)
{
    return (uint32_t)b[0] | ((uint32_t)b[1] << 8) | ((uint32_t)b[2] << 16) | ((uint32_t)b[3] << 24);
}

/* Slot offset of stream byte o: the header, then past the status words. */
static uint32_t slot_off(uint32_t o) { return o < IMAGE_HEADER_BYTES ? o : o + (IMAGE_CODE_OFFSET - IMAGE_HEADER_BYTES); }

static void send_frame(drive_t *d, uint32_t node1_id, uint8_t dlc, const uint8_t *data)
{
    hal_can_frame_t f;

    memset(&f, 0, sizeof f);
    f.id = drive_can_id(d, node1_id);
    f.dlc = dlc;
    memcpy(f.data, data, dlc);
    (void)drive_send(d, &f);
}

static void ack_frame(const update_t *u, drive_t *d, uint8_t op, haac_err_t result, uint8_t reason, uint32_t offset,
                      hal_can_frame_t *f)
{
    struct haac_can_update_ack_t m;

    memset(&m, 0, sizeof m);
    m.op = op;
    m.result = (int8_t)result;
    m.reason = reason;
    m.slot = u->state == UPDATE_IDLE && op == OP_BEGIN && result != HAAC_OK ? BOOT_NONE : u->target;
    m.offset = offset;
    memset(f, 0, sizeof *f);
    f->id = drive_can_id(d, HAAC_CAN_UPDATE_ACK_FRAME_ID);
    f->dlc = HAAC_CAN_UPDATE_ACK_LENGTH;
    (void)haac_can_update_ack_pack(f->data, &m, sizeof f->data);
}

static void ack(update_t *u, drive_t *d, uint8_t op, haac_err_t result, uint8_t reason)
{
    hal_can_frame_t f;

    if (u->canopen) {
        return; /* CiA 302-3: the master polls 0x1F57 */
    }
    ack_frame(u, d, op, result, reason, u->received, &f);
    (void)drive_send(d, &f);
}

void update_send_info(update_t *u, drive_t *d)
{
    struct haac_can_firmware_info_t m;
    uint8_t buf[HAAC_CAN_FIRMWARE_INFO_LENGTH];

#if HAAC_CANOPEN
    if (drive_is_canopen(d)) {
        return; /* no FirmwareInfo: its id is node 4's heartbeat there; 0x2008 and the revert EMCY (drive_canopen.c) */
    }
#endif
    memset(&m, 0, sizeof m);
    m.slot = u->running;
    m.trial = u->trial;
    m.reason = (uint8_t)u->reason;
    m.param_layout = u->param_layout;
    m.version = u->version;
    (void)haac_can_firmware_info_pack(buf, &m, sizeof buf);
    send_frame(d, HAAC_CAN_FIRMWARE_INFO_FRAME_ID, sizeof buf, buf);
}

void update_init(update_t *u, hal_slots_t *slots, uint32_t board_id, const uint32_t *load_address,
                 const uint8_t *key, uint8_t running, boot_reason_t reason)
{
    uint8_t raw[IMAGE_HEADER_BYTES];
    image_header_t h;
    int header = 0;

    memset(u, 0, sizeof *u);
    u->slots = slots;
    u->board_id = board_id;
    u->load_address = load_address;
    u->key = key;
    u->running = running;
    u->reason = reason;
    u->target = BOOT_NONE;
    if (running < HAL_SLOTS && hal_slot_read(slots, running, 0u, raw, sizeof raw) == HAAC_OK) {
        image_header_decode(raw, &h);
        if (h.magic == IMAGE_MAGIC) {
            uint8_t hash[4];
            header = 1;
            u->version = h.version;
            u->param_layout = (uint8_t)h.param_layout;
            if (hal_slot_read(slots, running, IMAGE_CODE_OFFSET + h.image_bytes, hash, sizeof hash) == HAAC_OK) {
                u->running_ident = le32(hash);
            }
        }
    }
    if (running < HAL_SLOTS && !header) {
        u->running = BOOT_NONE; /* no header: not started by the bootloader (a bench, a debugger) */
        u->reason = BOOT_REASON_NO_IMAGE;
    }
    u->trial = u->running < HAL_SLOTS && u->reason == BOOT_REASON_TRIAL;
}

static int size_fits(const update_t *u, uint8_t target, uint32_t size)
{
    return size >= IMAGE_HEADER_BYTES + IMAGE_TRAILER_BYTES + 4u && (size & 3u) == 0u &&
           slot_off(size) <= hal_slot_size(u->slots, target);
}

/* A transfer to slot target: the main loop erases it up to need_to first. */
static void start(update_t *u, uint8_t target, uint32_t size, uint32_t need_to, uint8_t canopen)
{
    u->target = target;
    u->total = size;
    u->image_id = 0u;
    u->received = 0u;
    u->erased_to = 0u;
    u->need_to = need_to;
    u->seq = 0u;
    u->nak_sent = 0u;
    u->group = 0u;
    u->word_fill = 0u;
    u->canopen = canopen;
    u->begin_acked = 0u;
    u->flash_error = UPDATE_FLASH_OK;
    u->error = HAAC_OK;
    u->verdict = IMAGE_OK;
    u->state = UPDATE_ERASING; /* the main loop erases, then acks (DBC) or clears (CANopen) */
}

/* n stream bytes into the slot, a word at a time. */
static haac_err_t take(update_t *u, const uint8_t *b, uint32_t n)
{
    uint32_t i;

    for (i = 0u; i < n; i++) {
        u->word[u->word_fill++] = b[i];
        if (u->word_fill == 4u) {
            haac_err_t err = hal_slot_program(u->slots, u->target, slot_off(u->received + i - 3u), le32(u->word));
            u->word_fill = 0u;
            if (err != HAAC_OK) {
                u->error = err;
                u->flash_error = UPDATE_FLASH_WRITE_ERROR;
                u->state = UPDATE_IDLE;
                return err;
            }
        }
    }
    u->received += n;
    return HAAC_OK;
}

static uint8_t other_slot(const update_t *u) { return (uint8_t)(u->running == 1u ? 0u : 1u); }

static void begin(update_t *u, drive_t *d, const hal_can_frame_t *f)
{
    struct haac_can_update_begin_t m;
    uint8_t target = other_slot(u);

    if (haac_can_update_begin_unpack(&m, f->data, f->dlc) != 0) {
        ack(u, d, OP_BEGIN, HAAC_EPROTO, IMAGE_OK);
        return;
    }
    if ((m.flags & (uint8_t)~UPDATE_FLAG_GROUP) != 0u) {
        ack(u, d, OP_BEGIN, HAAC_EINVAL, IMAGE_OK); /* a flag this drive does not know */
        return;
    }
    if ((u->state == UPDATE_RECEIVING || u->state == UPDATE_ERASING) && !u->canopen && m.size == u->total &&
        m.image_id == u->image_id) {
        u->group = (uint8_t)(m.flags & UPDATE_FLAG_GROUP);
        if (u->state == UPDATE_RECEIVING) { /* resume where it stopped */
            u->seq = (uint8_t)(u->received / UPDATE_BYTES_PER_FRAME);
            u->nak_sent = 0u;
            ack(u, d, OP_BEGIN, HAAC_OK, IMAGE_OK);
        }
        return; /* erasing: the ack comes when the slot is erased */
    }
    if (drive_state(d) == DRIVE_RUN || u->trial || u->state == UPDATE_VERIFYING || u->state == UPDATE_ACTIVATING) {
        ack(u, d, OP_BEGIN, HAAC_ESTATE, IMAGE_OK); /* running, or this image not confirmed yet */
        return;
    }
    if (!size_fits(u, target, m.size)) {
        ack(u, d, OP_BEGIN, HAAC_ERANGE, IMAGE_BAD_HEADER);
        return;
    }
    start(u, target, m.size, slot_off(m.size), 0u);
    u->image_id = m.image_id;
    u->group = (uint8_t)(m.flags & UPDATE_FLAG_GROUP);
}

static void data(update_t *u, drive_t *d, const hal_can_frame_t *f, int from_group)
{
    uint32_t n;
    haac_err_t err;

    if (from_group && (u->state != UPDATE_RECEIVING || !u->group)) {
        drive_count_rx_ignored(d); /* the group stream of other drives */
        return;
    }
    if (u->state != UPDATE_RECEIVING || u->canopen || f->dlc < 2u) {
        return;
    }
    if (u->group && (uint8_t)(u->seq - f->data[0]) != 0u &&
        (uint8_t)(u->seq - f->data[0]) <= UPDATE_GROUP_BEHIND_FRAMES) {
        return; /* a frame it has: the host rewound the shared stream for a slower drive */
    }
    if (f->data[0] != u->seq) {
        if (!u->nak_sent) { /* one NAK per gap: the host resends from Offset */
            u->nak_sent = 1u;
            ack(u, d, OP_DATA, HAAC_EPROTO, IMAGE_OK);
        }
        return;
    }
    n = u->total - u->received;
    n = n < UPDATE_BYTES_PER_FRAME ? n : UPDATE_BYTES_PER_FRAME;
    if (n > (uint32_t)f->dlc - 1u) {
        return; /* a short frame before the end: wait for it again */
    }
    err = take(u, &f->data[1], n);
    if (err != HAAC_OK) {
        ack(u, d, OP_DATA, err, IMAGE_OK);
        return;
    }
    u->seq++;
    u->nak_sent = 0u;
    if (u->received % (UPDATE_ACK_EVERY * UPDATE_BYTES_PER_FRAME) == 0u || u->received == u->total) {
        ack(u, d, OP_DATA, HAAC_OK, IMAGE_OK); /* at whole multiples: a host's pause ends on one */
    }
}

static void end(update_t *u, drive_t *d, const hal_can_frame_t *f)
{
    struct haac_can_update_end_t m;

    if (haac_can_update_end_unpack(&m, f->data, f->dlc) != 0) {
        return;
    }
    switch (m.op) {
    case END_VERIFY:
        if (u->state == UPDATE_INSTALLED) {
            ack(u, d, OP_VERIFY, HAAC_OK, IMAGE_OK); /* verified before: the ack was lost */
        } else if (u->state != UPDATE_RECEIVING) {
            ack(u, d, OP_VERIFY, HAAC_ESTATE, IMAGE_OK);
        } else if (u->received != u->total) {
            ack(u, d, OP_VERIFY, HAAC_EPROTO, IMAGE_TRUNCATED);
        } else {
            u->flags = m.flags;
            u->state = UPDATE_VERIFYING;
        }
        break;
    case END_ABORT:
        if (u->state != UPDATE_VERIFYING && u->state != UPDATE_ACTIVATING) {
            u->state = UPDATE_IDLE;
        }
        ack(u, d, OP_ABORT, HAAC_OK, IMAGE_OK);
        break;
    case END_ACTIVATE:
        if (u->state != UPDATE_INSTALLED || u->reset == NULL) {
            ack(u, d, OP_ACTIVATE, u->reset == NULL ? HAAC_EUNSUPPORTED : HAAC_ESTATE, IMAGE_OK);
            break;
        }
        ack(u, d, OP_ACTIVATE, HAAC_OK, IMAGE_OK);
        u->activate_ticks = drive_ticks(d);
        u->state = UPDATE_ACTIVATING;
        break;
    case END_INFO: update_send_info(u, d); break;
    default: break;
    }
}

static int op_on_frame(void *ctx, drive_t *d, const hal_can_frame_t *f)
{
    update_t *u = ctx;

    if (f->id == HAAC_CAN_UPDATE_GROUP_DATA_FRAME_ID) { /* node-independent: never offset */
        data(u, d, f, 1);
        return 1;
    }
    switch (f->id - drive_can_id(d, 0u)) {
    case HAAC_CAN_UPDATE_BEGIN_FRAME_ID: begin(u, d, f); return 1;
    case HAAC_CAN_UPDATE_DATA_FRAME_ID: data(u, d, f, 0); return 1;
    case HAAC_CAN_UPDATE_END_FRAME_ID: end(u, d, f); return 1;
    default: return 0;
    }
}

static int op_busy(void *ctx)
{
    const update_t *u = ctx;
    return u->state != UPDATE_IDLE;
}

static haac_err_t confirm(update_t *u, drive_t *d)
{
    haac_err_t err;

    if (!u->trial || u->running >= HAL_SLOTS) {
        return HAAC_OK;
    }
    err = boot_confirm(u->slots, u->running);
    if (err == HAAC_OK) {
        u->trial = 0u;
        u->confirmed_now = 1u;
        u->reason = BOOT_REASON_NONE;
        if (drive_protocol(d) == DRIVE_PROTOCOL_DBC) {
            update_send_info(u, d);
        }
    }
    return err;
}

/* ---- CiA 302-3 (0x1F50, 0x1F51, 0x1F56, 0x1F57) ---- */

static haac_err_t op_control(void *ctx, drive_t *d, uint8_t command)
{
    update_t *u = ctx;

    switch (command) {
    case DRIVE_PROGRAM_CLEAR:
        if (drive_state(d) == DRIVE_RUN || u->trial || u->state == UPDATE_ERASING || u->state == UPDATE_VERIFYING ||
            u->state == UPDATE_ACTIVATING) {
            return HAAC_ESTATE;
        }
        start(u, other_slot(u), UINT32_MAX, hal_slot_size(u->slots, other_slot(u)), 1u);
        return HAAC_OK;
    case DRIVE_PROGRAM_STOP:
        if (u->state == UPDATE_VERIFYING || u->state == UPDATE_ACTIVATING) {
            return HAAC_ESTATE;
        }
        u->state = u->state == UPDATE_INSTALLED ? UPDATE_INSTALLED : UPDATE_IDLE;
        return HAAC_OK;
    case DRIVE_PROGRAM_START:
        if (u->reset == NULL) {
            return HAAC_EUNSUPPORTED;
        }
        if (u->state != UPDATE_INSTALLED) {
            return HAAC_ESTATE;
        }
        u->activate_ticks = drive_ticks(d);
        u->state = UPDATE_ACTIVATING;
        return HAAC_OK;
    case DRIVE_PROGRAM_CONFIRM: return confirm(u, d);
    default: return HAAC_EINVAL;
    }
}

static haac_err_t op_program_begin(void *ctx, drive_t *d, uint32_t size)
{
    update_t *u = ctx;

    if (drive_state(d) == DRIVE_RUN || u->state != UPDATE_CLEARED) {
        if (u->state == UPDATE_IDLE || u->state == UPDATE_INSTALLED) {
            u->flash_error = UPDATE_FLASH_NOT_CLEARED;
        }
        return HAAC_ESTATE;
    }
    if (size != UINT32_MAX && !size_fits(u, u->target, size)) {
        u->flash_error = UPDATE_FLASH_ADDRESS_ERROR;
        return HAAC_ERANGE;
    }
    u->total = size;
    u->received = 0u;
    u->word_fill = 0u;
    u->flash_error = UPDATE_FLASH_OK;
    u->state = UPDATE_RECEIVING;
    return HAAC_OK;
}

static haac_err_t op_program_write(void *ctx, uint32_t offset, const uint8_t *buf, uint32_t len)
{
    update_t *u = ctx;

    if (u->state != UPDATE_RECEIVING || offset != u->received) {
        return HAAC_ESTATE;
    }
    if (len > u->total - u->received || slot_off(u->received + len) > hal_slot_size(u->slots, u->target)) {
        u->flash_error = UPDATE_FLASH_ADDRESS_ERROR;
        u->state = UPDATE_IDLE;
        return HAAC_EOVERFLOW;
    }
    return take(u, buf, len);
}

static haac_err_t op_program_end(void *ctx, int complete)
{
    update_t *u = ctx;

    if (u->state != UPDATE_RECEIVING) {
        return HAAC_ESTATE;
    }
    if (!complete) {
        u->state = UPDATE_IDLE; /* the slot is written in part: clear it again */
        return HAAC_OK;
    }
    if (!size_fits(u, u->target, u->received) || u->word_fill != 0u) {
        u->flash_error = UPDATE_FLASH_FORMAT_ERROR;
        u->state = UPDATE_IDLE;
        return HAAC_EPROTO;
    }
    u->total = u->received;
    u->flags = 0u;
    u->state = UPDATE_VERIFYING; /* the main loop checks it: 0x1F57 */
    return HAAC_OK;
}

static void op_info(void *ctx, drive_update_info_t *out)
{
    const update_t *u = ctx;
    uint32_t busy_bit = u->state == UPDATE_ERASING || u->state == UPDATE_VERIFYING ? 1u : 0u;

    out->version = u->version;
    out->slot = u->running;
    out->trial = u->trial;
    out->reason = (uint8_t)u->reason;
    out->ident = u->state == UPDATE_INSTALLED || u->state == UPDATE_ACTIVATING ? le32(u->digest) : u->running_ident;
    out->flash_status = busy_bit | ((uint32_t)u->flash_error << 1) | ((uint32_t)u->verdict << 8) |
                        ((uint32_t)u->state << 16);
}

const drive_update_ops_t *update_ops(update_t *u)
{
    u->ops.on_frame = op_on_frame;
    u->ops.busy = op_busy;
    u->ops.control = op_control;
    u->ops.program_begin = op_program_begin;
    u->ops.program_write = op_program_write;
    u->ops.program_end = op_program_end;
    u->ops.info = op_info;
    u->ops.ctx = u;
    return &u->ops;
}

static void send_hash(update_t *u, drive_t *d)
{
    uint32_t k;

    if (u->canopen) {
        return; /* CiA 302-3: 0x1F56 */
    }
    for (k = 0u; k < HASH_FRAMES; k++) {
        struct haac_can_update_hash_t m;
        uint8_t buf[HAAC_CAN_UPDATE_HASH_LENGTH];
        uint32_t i;

        m.index = (uint8_t)k;
        m.bytes = 0u;
        for (i = 0u; i < HASH_BYTES_PER_FRAME && k * HASH_BYTES_PER_FRAME + i < IMAGE_HASH_BYTES; i++) {
            m.bytes |= (uint64_t)u->digest[k * HASH_BYTES_PER_FRAME + i] << (8u * i);
        }
        (void)haac_can_update_hash_pack(buf, &m, sizeof buf);
        send_frame(d, HAAC_CAN_UPDATE_HASH_FRAME_ID, sizeof buf, buf);
    }
}

static update_flash_error_t flash_error_of(image_result_t r)
{
    switch (r) {
    case IMAGE_OK: return UPDATE_FLASH_OK;
    case IMAGE_BAD_HEADER:
    case IMAGE_BAD_BOARD: return UPDATE_FLASH_FORMAT_UNKNOWN;
    case IMAGE_BAD_SLOT: return UPDATE_FLASH_ADDRESS_ERROR;
    case IMAGE_TRUNCATED:
    case IMAGE_BAD_HASH:
    case IMAGE_BAD_SIGNATURE: return UPDATE_FLASH_FORMAT_ERROR;
    default: return UPDATE_FLASH_UNSPECIFIED; /* a downgrade */
    }
}

static void verify(update_t *u, drive_t *d)
{
    image_header_t h;
    image_result_t r;

    memset(u->digest, 0, sizeof u->digest);
    r = image_verify_slot(u->slots, u->target, u->board_id, u->load_address[u->target], u->key, &h, u->digest);
    if (r == IMAGE_OK && u->running < HAL_SLOTS && h.version < u->version &&
        (h.flags & IMAGE_FLAG_ALLOW_DOWNGRADE) == 0u && (u->flags & IMAGE_FLAG_ALLOW_DOWNGRADE) == 0u) {
        r = IMAGE_DOWNGRADE;
    }
    send_hash(u, d);
    u->verdict = r;
    u->flash_error = (uint8_t)flash_error_of(r);
    if (r != IMAGE_OK) {
        u->state = UPDATE_IDLE; /* never installed: the next boot ignores the slot */
        ack(u, d, OP_VERIFY, HAAC_EINVAL, (uint8_t)r);
        return;
    }
    if (boot_install(u->slots, u->target, (u->flags & IMAGE_FLAG_ALLOW_DOWNGRADE) != 0u) != HAAC_OK) {
        u->flash_error = UPDATE_FLASH_WRITE_ERROR;
        u->state = UPDATE_IDLE;
        ack(u, d, OP_VERIFY, HAAC_EIO, IMAGE_OK);
        return;
    }
    u->state = UPDATE_INSTALLED;
    ack(u, d, OP_VERIFY, HAAC_OK, IMAGE_OK);
}

void update_poll(update_t *u, drive_t *d)
{
    switch (u->state) {
    case UPDATE_ERASING:
        if (u->erased_to < u->need_to) {
            uint32_t end_off = 0u;
            haac_err_t err = hal_slot_erase(u->slots, u->target, u->erased_to, &end_off);
            if (err != HAAC_OK) {
                u->flash_error = UPDATE_FLASH_WRITE_ERROR;
                u->state = UPDATE_IDLE;
                ack(u, d, OP_BEGIN, err, IMAGE_OK);
                return;
            }
            u->erased_to = end_off;
        }
        if (u->erased_to >= u->need_to) {
            u->state = u->canopen ? UPDATE_CLEARED : UPDATE_RECEIVING;
            if (!u->begin_acked) {
                ack(u, d, OP_BEGIN, HAAC_OK, IMAGE_OK);
            }
        }
        break;
    case UPDATE_VERIFYING: verify(u, d); break;
    case UPDATE_ACTIVATING:
        if (drive_ticks(d) - u->activate_ticks >= ACTIVATE_DELAY_TICKS) {
            u->state = UPDATE_IDLE;
            u->reset(u->reset_ctx);
        }
        break;
    default: break;
    }
    /* the running image confirms itself: its self-checks passed (it is IDLE,
     * not FAULT) and it ran one heartbeat period */
    if (u->trial && !u->no_confirm && drive_state(d) == DRIVE_IDLE && drive_ticks(d) >= drive_heartbeat_ticks(d) && drive_heartbeat_ticks(d) > 0u) {
        (void)confirm(u, d);
    }
}

int update_hold_plan(update_t *u, drive_t *d, update_hold_plan_t *plan)
{
    if (u->state != UPDATE_ERASING || u->canopen || u->begin_acked) {
        return 0;
    }
    u->begin_acked = 1u;
    plan->base = u->received;
    plan->total = u->total;
    plan->data_id = drive_can_id(d, HAAC_CAN_UPDATE_DATA_FRAME_ID);
    plan->group_id = u->group ? HAAC_CAN_UPDATE_GROUP_DATA_FRAME_ID : 0u;
    plan->control_id[0] = drive_can_id(d, HAAC_CAN_UPDATE_BEGIN_FRAME_ID);
    plan->control_id[1] = drive_can_id(d, HAAC_CAN_UPDATE_END_FRAME_ID);
    plan->seq = u->seq;
    ack_frame(u, d, OP_BEGIN, HAAC_OK, IMAGE_OK, 0u, &plan->begin);
    ack_frame(u, d, OP_DATA, HAAC_OK, IMAGE_OK, 0u, &plan->ack);
    ack_frame(u, d, OP_DATA, HAAC_EPROTO, IMAGE_OK, 0u, &plan->nak);
    return 1;
}

haac_err_t update_hold_take(update_t *u, drive_t *d, const uint8_t *b, uint32_t n)
{
    haac_err_t err;

    if (u->state != UPDATE_RECEIVING || n > u->total - u->received) {
        return HAAC_ESTATE;
    }
    err = take(u, b, n);
    if (err != HAAC_OK) {
        ack(u, d, OP_DATA, err, IMAGE_OK);
    }
    return err;
}

void update_hold_done(update_t *u, uint8_t seq, uint8_t nak_sent)
{
    u->seq = seq;
    u->nak_sent = nak_sent;
}
