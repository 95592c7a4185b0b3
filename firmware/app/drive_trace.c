/*
 * drive_trace.c - the trace and the post-mortem record in the drive (see
 * drive_trace.h and docs/trace.md).
 */
#include <string.h>
#include "drive_int.h"
#include "proto.h"
#include "gen/haac_can.h"
#include "gen/haac_trace.h"
#if HAAC_CANOPEN
#include "gen/haac_od.h"
#endif

#if HAAC_TRACE

#define REQ_CHANNEL 1u
#define REQ_TRIGGER 2u
#define REQ_READ 7u
#define REQ_BOOT 8u

static drive_trace_t *tr_of(struct drive *d) { return &d->trace; }
static const drive_trace_t *tr_of_const(const struct drive *d) { return &d->trace; }

/* ---- sources ---- */

/* Type and scale of a source, and its dictionary entry; HAAC_OK or why not. */
static haac_err_t resolve(struct drive *d, uint32_t source, uint8_t *type, float *scale, const void **entry)
{
    *entry = NULL;
    if (source >= 1u && source <= HAAC_TRACE_TELEM_COUNT) {
        *type = haac_trace_signals[source - 1u].type;
        *scale = haac_trace_signals[source - 1u].scale;
        return HAAC_OK;
    }
    if (source == HAAC_TRACE_SOURCE_K) {
        *type = TRACE_T_U32;
        *scale = 1.0f;
        return HAAC_OK;
    }
#if HAAC_CANOPEN
    if (source >= 0x100000u && source <= 0xFFFFFFu) {
        const co_od_entry_t *e = drive_canopen_entry(d, (uint16_t)(source >> 8), (uint8_t)source);
        if (e == NULL) {
            return HAAC_EINVAL;
        }
        if (e->loc != CO_LOC_RAM || co_od_is_string(e) || e->size > 4u) {
            return HAAC_EUNSUPPORTED;
        }
        *type = e->type == CO_REAL32 ? TRACE_T_F32
                : (e->type == CO_INTEGER8 || e->type == CO_INTEGER16 || e->type == CO_INTEGER24 ||
                   e->type == CO_INTEGER32)
                    ? TRACE_T_I32
                    : TRACE_T_U32;
        *scale = haac_trace_od_scale(source);
        *entry = e;
        return HAAC_OK;
    }
#else
    (void)d;
#endif
    return HAAC_EINVAL;
}

#if HAAC_CANOPEN
/* A dictionary entry's value as a raw word (signed types sign-extended). */
static uint32_t od_word(struct drive *d, const co_od_entry_t *e)
{
    uint8_t b[CO_OD_MAX_SIZE];
    uint32_t w = 0u;
    uint8_t n = drive_canopen_get(d, e, b);
    uint8_t i;

    for (i = 0u; i < n && i < 4u; i++) {
        w |= (uint32_t)b[i] << (8u * i);
    }
    if (e->type != CO_REAL32 && n < 4u && n > 0u && (b[n - 1u] & 0x80u) != 0u &&
        (e->type == CO_INTEGER8 || e->type == CO_INTEGER16 || e->type == CO_INTEGER24)) {
        w |= 0xFFFFFFFFu << (8u * n);
    }
    return w;
}
#endif

static uint32_t bits_of(float f)
{
    uint32_t w;
    memcpy(&w, &f, sizeof w);
    return w;
}

/* ---- hooks ---- */

static void send_ack(struct drive *d, uint32_t request, haac_err_t result, uint32_t value)
{
    drive_trace_t *t = tr_of(d);
    struct haac_can_trace_ack_t m;
    hal_can_frame_t f;

    if (drive_is_canopen(d)) {
        return;
    }
    m.request = (uint8_t)request;
    m.result = (int8_t)result;
    m.state = t->cap.state;
    m.post_mortem = (uint8_t)drive_trace_pm_reason(d, NULL);
    m.value = value;
    memset(&f, 0, sizeof f);
    f.id = drive_can_id(d, HAAC_CAN_TRACE_ACK_FRAME_ID);
    f.dlc = HAAC_CAN_TRACE_ACK_LENGTH;
    (void)haac_can_trace_ack_pack(f.data, &m, sizeof f.data);
    (void)drive_send(d, &f);
}

void drive_trace_init(struct drive *d)
{
    drive_trace_t *t = tr_of(d);

    trace_init(&t->cap);
    memset(&t->next, 0, sizeof t->next);
    t->next.decimation = 1u;
    t->next.channels = 1u;
    memset(t->source, 0, sizeof t->source);
    t->win_active = 0u;
    t->pm = drive_hal(d)->pm;
    t->pm_recording = 0u;
    if (t->pm != NULL) {
        trace_pm_scan(t->pm, &t->pm_view);
        if (t->pm_view.state == TRACE_PM_PRESENT) {
            send_ack(d, REQ_BOOT, HAAC_OK, t->pm_view.count);
        }
    } else {
        memset(&t->pm_view, 0, sizeof t->pm_view);
    }
}

void drive_trace_step(struct drive *d, const ctrl_result_t *r)
{
    drive_trace_t *t = tr_of(d);
    uint32_t v[TRACE_MAX_CHANNELS > TRACE_PM_CHANNELS ? TRACE_MAX_CHANNELS : TRACE_PM_CHANNELS];
    uint32_t tag = drive_last_seq(d);
    uint32_t i;
    uint32_t j;

    if (t->cap.state == TRACE_ARMED || t->cap.state == TRACE_TRIGGERED) {
        haac_telem_drive_t drv;
        drive_telem_fields(d, &drv);
        for (i = 0u; i < t->cap.setup.channels; i++) {
            uint32_t s = t->armed[i];
#if HAAC_CANOPEN
            if (t->entry[i] != NULL) {
                v[i] = od_word(d, t->entry[i]);
                continue;
            }
#endif
            v[i] = s == HAAC_TRACE_SOURCE_K ? drive_k(d) : haac_trace_telem(s, r, &drv);
        }
#if HAAC_CANOPEN
        if (drive_is_canopen(d)) {
            tag = drive_canopen_sync_counter(d);
        }
#endif
        trace_step(&t->cap, v, drive_k(d), tag);
    }
    if (t->pm == NULL) {
        return;
    }
    if (!t->pm_recording) {
        if (t->pm_view.state == TRACE_PM_PRESENT) {
            return; /* held until the host clears it */
        }
        trace_pm_start(t->pm, &t->pm_view, drive_cfg(d)->params.period_us); /* an unclaimed one is gone */
        t->pm_recording = 1u;
    }
    if (t->pm_view.state == TRACE_PM_PRESENT) {
        return;
    }
    v[0] = drive_k(d);
    for (j = 0u; j < HAAC_MAX_JOINTS; j++) {
        v[1u + j] = (uint32_t)drive_sample(d)->q_q16[j];
        v[1u + HAAC_MAX_JOINTS + j] = (uint32_t)drive_sample(d)->qdot_q16[j];
        v[1u + 2u * HAAC_MAX_JOINTS + j] = (uint32_t)proto_torque_raw(r->torque_q16[j]);
        v[1u + 3u * HAAC_MAX_JOINTS + j] = bits_of(r->s[j]);
    }
    trace_pm_write(t->pm, &t->pm_view, v);
}

void drive_trace_fault(struct drive *d)
{
    drive_trace_t *t = tr_of(d);

    trace_event(&t->cap, TRACE_TRIG_FAULT);
    if (t->pm == NULL || t->pm_view.state == TRACE_PM_PRESENT) {
        return;
    }
    if (t->pm_recording || (t->pm_view.state == TRACE_PM_UNCLAIMED &&
                            (drive_fault_code(d) == DRIVE_FAULT_HARD || drive_fault_code(d) == DRIVE_FAULT_WATCHDOG))) {
        /* this run's periods, or those a watchdog reset or HardFault cut short */
        int at_boot = !t->pm_recording;
        trace_pm_freeze(t->pm, &t->pm_view, (uint32_t)drive_fault_code(d));
        t->pm_recording = 0u;
        if (at_boot) {
            send_ack(d, REQ_BOOT, HAAC_OK, t->pm_view.count); /* the port's boot fault claimed it */
        }
    }
}

void drive_trace_sent(struct drive *d, const hal_can_frame_t *f)
{
    uint32_t emergency = drive_can_id(d, HAAC_CAN_DRIVE_FAULT_FRAME_ID);

#if HAAC_CANOPEN
    if (drive_is_canopen(d)) {
        emergency = drive_canopen_emcy_id(d);
    }
#endif
    if (f->id == emergency) {
        trace_event(&tr_of(d)->cap, TRACE_TRIG_EMCY);
    }
}

void drive_trace_tick(struct drive *d)
{
    drive_trace_t *t = tr_of(d);
    uint32_t budget = drive_state(d) == DRIVE_RUN ? DRIVE_TRACE_FRAMES_RUN : DRIVE_TRACE_FRAMES_IDLE;

    if (drive_tx_backlog(d) != 0u) {
        budget = 0u; /* the last period's frames are not all out: the readout waits (docs/trace.md, "Readout") */
    }
    if (t->cap.state == TRACE_TRIGGERED && drive_state(d) != DRIVE_RUN) {
        trace_stop(&t->cap); /* no step follows: the capture ends with what it has */
    }
    while (t->win_active && budget-- > 0u) {
        hal_can_frame_t f;
        uint32_t off = t->win_offset + DRIVE_TRACE_DATA_BYTES * t->win_sent;
        memset(&f, 0, sizeof f);
        if (drive_trace_bytes(d, t->win_buffer, off, &f.data[1], DRIVE_TRACE_DATA_BYTES) == 0u) {
            t->win_active = 0u; /* the buffer's end */
            break;
        }
        f.id = drive_can_id(d, HAAC_CAN_TRACE_DATA_FRAME_ID);
        f.dlc = HAAC_CAN_TRACE_DATA_LENGTH;
        f.data[0] = t->win_sent;
        if (drive_send(d, &f) != HAAC_OK) {
            break; /* the queue is full: this frame again at the next period */
        }
        if (++t->win_sent >= t->win_frames) {
            t->win_active = 0u;
        }
    }
}

/* ---- setup ---- */

static int capturing(const drive_trace_t *t)
{
    return t->cap.state == TRACE_ARMED || t->cap.state == TRACE_TRIGGERED;
}

haac_err_t drive_trace_set_source(struct drive *d, uint32_t slot, uint32_t source)
{
    drive_trace_t *t = tr_of(d);
    uint8_t type;
    float scale;
    const void *entry;

    if (slot >= TRACE_MAX_CHANNELS) {
        return HAAC_EINVAL;
    }
    if (capturing(t)) {
        return HAAC_ESTATE;
    }
    if (source != 0u) {
        haac_err_t err = resolve(d, source, &type, &scale, &entry);
        if (err != HAAC_OK) {
            return err;
        }
        t->next.type[slot] = type;
    }
    t->source[slot] = source;
    return HAAC_OK;
}

haac_err_t drive_trace_set_trigger(struct drive *d, uint32_t kind, uint32_t channel, uint32_t direction,
                                   uint32_t level)
{
    drive_trace_t *t = tr_of(d);

    if (kind > TRACE_TRIG_SYNC || channel >= TRACE_MAX_CHANNELS || direction > TRACE_EITHER) {
        return HAAC_EINVAL;
    }
    if (capturing(t)) {
        return HAAC_ESTATE;
    }
    t->next.trigger = (uint8_t)kind;
    t->next.trigger_channel = (uint8_t)channel;
    t->next.direction = (uint8_t)direction;
    t->next.level = level;
    return HAAC_OK;
}

haac_err_t drive_trace_arm(struct drive *d, uint32_t channels, uint32_t mode, uint32_t pre_pct, uint32_t decimation)
{
    drive_trace_t *t = tr_of(d);
    float scale[TRACE_MAX_CHANNELS];
    const void *entry[TRACE_MAX_CHANNELS];
    uint32_t i;
    haac_err_t err;

    if (capturing(t)) {
        return HAAC_ESTATE;
    }
    if (channels == 0u || channels > TRACE_MAX_CHANNELS || mode > 255u || pre_pct > 255u) {
        return HAAC_EINVAL;
    }
    for (i = 0u; i < channels; i++) {
        if (t->source[i] == 0u) {
            return HAAC_EINVAL; /* a slot without a source */
        }
        err = resolve(d, t->source[i], &t->next.type[i], &scale[i], &entry[i]);
        if (err != HAAC_OK) {
            return err;
        }
    }
#if HAAC_CANOPEN
    if (t->next.trigger == TRACE_TRIG_SYNC && drive_is_canopen(d) && !drive_canopen_sync_counts(d)) {
        return HAAC_EUNSUPPORTED; /* SYNC carries no counter */
    }
#endif
    t->next.channels = (uint8_t)channels;
    t->next.mode = (uint8_t)mode;
    t->next.pre_pct = (uint8_t)pre_pct;
    t->next.decimation = decimation;
    err = trace_arm(&t->cap, &t->next);
    if (err != HAAC_OK) {
        return err;
    }
    for (i = 0u; i < channels; i++) {
        t->armed[i] = t->source[i];
        t->scale[i] = scale[i];
#if HAAC_CANOPEN
        t->entry[i] = entry[i];
#endif
    }
    t->period_us = drive_cfg(d)->params.period_us;
    t->win_active = 0u;
    return HAAC_OK;
}

haac_err_t drive_trace_command(struct drive *d, uint32_t cmd)
{
    drive_trace_t *t = tr_of(d);

    switch (cmd) {
    case DRIVE_TRACE_CMD_STOP:
        trace_stop(&t->cap);
        return HAAC_OK;
    case DRIVE_TRACE_CMD_STATUS:
        return HAAC_OK;
    case DRIVE_TRACE_CMD_CLEAR_PM:
        if (t->pm != NULL) {
            trace_pm_start(t->pm, &t->pm_view, drive_cfg(d)->params.period_us);
            t->pm_recording = 1u;
        }
        return HAAC_OK;
    default:
        return HAAC_EINVAL;
    }
}

trace_state_t drive_trace_state(const struct drive *d) { return trace_state(&tr_of_const(d)->cap); }

uint32_t drive_trace_records(const struct drive *d) { return trace_records(&tr_of_const(d)->cap); }

uint32_t drive_trace_pm_reason(const struct drive *d, uint32_t *periods)
{
    const drive_trace_t *t = tr_of_const(d);
    int held = t->pm != NULL && t->pm_view.state == TRACE_PM_PRESENT;

    if (periods != NULL) {
        *periods = held ? t->pm_view.count : 0u;
    }
    return held ? t->pm_view.reason : 0u;
}

/* ---- readout ---- */

/* Channels and words per record of buffer. */
static uint32_t buf_channels(const drive_trace_t *t, uint32_t buffer)
{
    return buffer == DRIVE_TRACE_POST_MORTEM ? TRACE_PM_CHANNELS : t->cap.setup.channels;
}

static uint32_t header_words(const drive_trace_t *t, uint32_t buffer)
{
    return DRIVE_TRACE_HEADER_WORDS + 3u * buf_channels(t, buffer);
}

uint32_t drive_trace_size(const struct drive *d, uint32_t buffer, haac_err_t *err)
{
    const drive_trace_t *t = tr_of_const(d);

    *err = HAAC_OK;
    if (buffer == DRIVE_TRACE_CAPTURE) {
        if (capturing(t)) {
            *err = HAAC_ESTATE;
            return 0u;
        }
        if (t->cap.state != TRACE_DONE) {
            *err = HAAC_EINVAL; /* nothing captured */
            return 0u;
        }
        return 4u * (header_words(t, buffer) + trace_records(&t->cap) * t->cap.rec_words);
    }
    if (buffer == DRIVE_TRACE_POST_MORTEM && t->pm != NULL && t->pm_view.state == TRACE_PM_PRESENT) {
        return 4u * (header_words(t, buffer) + t->pm_view.count * TRACE_PM_CHANNELS);
    }
    *err = HAAC_EINVAL;
    return 0u;
}

/* The post-mortem record's channel i: k, q, qdot, torque, s per joint. */
static uint32_t pm_source(uint32_t i, uint8_t *type, float *scale)
{
    uint32_t j;

    if (i == 0u) {
        *type = TRACE_T_U32;
        *scale = 1.0f;
        return HAAC_TRACE_SOURCE_K;
    }
    j = (i - 1u) % HAAC_MAX_JOINTS;
    *type = TRACE_T_I32;
    switch ((i - 1u) / HAAC_MAX_JOINTS) {
    case 0u: *scale = 1.0f / 65536.0f; return (0x6064u + 0x800u * j) << 8;            /* position actual */
    case 1u: *scale = 1.0f / 65536.0f; return (0x606Cu + 0x800u * j) << 8;            /* velocity actual */
    case 2u: *scale = 1.0f / 256.0f; return 0x231000u | (j + 1u);                       /* torque demand   */
    default: *type = TRACE_T_F32; *scale = 1.0f; return 1u + j;                         /* S1, S2, ...     */
    }
}

/* Word w of buffer's readout (w within its size). */
static uint32_t word_at(const drive_trace_t *t, uint32_t buffer, uint32_t w)
{
    uint32_t pm = buffer == DRIVE_TRACE_POST_MORTEM;
    uint32_t n = buf_channels(t, buffer);
    uint32_t hw = header_words(t, buffer);
    uint32_t records = pm ? t->pm_view.count : trace_records(&t->cap);
    uint32_t trig = pm ? (records > 0u ? records - 1u : TRACE_NONE) : trace_trigger_index(&t->cap);
    const trace_setup_t *s = &t->cap.setup;

    if (w >= hw) {
        uint32_t rw = pm ? n : t->cap.rec_words;
        uint32_t r = (w - hw) / rw;
        uint32_t k = (w - hw) % rw;
        return pm ? trace_pm_slot(t->pm, &t->pm_view, r)->v[k] : trace_record(&t->cap, r)[k];
    }
    switch (w) {
    case 0u: return DRIVE_TRACE_MAGIC;
    case 1u: {
        uint32_t flags = (pm ? DRIVE_TRACE_FLAG_POST_MORTEM : 0u) |
                         (!pm && t->cap.ended_early ? DRIVE_TRACE_FLAG_ENDED_EARLY : 0u) |
                         (trig != TRACE_NONE ? DRIVE_TRACE_FLAG_TRIGGERED : 0u);
        return DRIVE_TRACE_VERSION | n << 8 | (pm ? 0u : (uint32_t)s->mode) << 16 | flags << 24;
    }
    case 2u: return pm ? 1u : s->decimation;
    case 3u: return records;
    case 4u: return trig;
    case 5u:
        return pm ? (uint32_t)TRACE_TRIG_FAULT | t->pm_view.reason << 24
                  : (uint32_t)s->trigger | (uint32_t)s->direction << 8 | (uint32_t)s->pre_pct << 16 |
                        (uint32_t)s->trigger_channel << 24;
    case 6u: return pm ? t->pm->period_us : t->period_us;
    case 7u: return pm ? (records > 0u ? trace_pm_slot(t->pm, &t->pm_view, records - 1u)->v[0] : 0u)
                       : t->cap.trigger_step;
    case 8u: return pm ? 0u : t->cap.trigger_phase;
    case 9u: return pm ? 0u : s->level;
    default: {
        uint32_t c = (w - DRIVE_TRACE_HEADER_WORDS) / 3u;
        uint8_t type = 0u;
        float scale = 1.0f;
        uint32_t src;
        if (pm) {
            src = pm_source(c, &type, &scale);
        } else {
            src = t->armed[c];
            type = s->type[c];
            scale = t->scale[c];
        }
        switch ((w - DRIVE_TRACE_HEADER_WORDS) % 3u) {
        case 0u: return src;
        case 1u: return type;
        default: return bits_of(scale);
        }
    }
    }
}

uint32_t drive_trace_bytes(const struct drive *d, uint32_t buffer, uint32_t offset, uint8_t *out, uint32_t n)
{
    const drive_trace_t *t = tr_of_const(d);
    haac_err_t err;
    uint32_t size = drive_trace_size(d, buffer, &err);
    uint32_t i;

    memset(out, 0, n);
    if (err != HAAC_OK || offset >= size) {
        return 0u;
    }
    if (n > size - offset) {
        n = size - offset;
    }
    for (i = 0u; i < n; i++) {
        uint32_t b = offset + i;
        out[i] = (uint8_t)(word_at(t, buffer, b / 4u) >> (8u * (b % 4u)));
    }
    return n;
}

#if HAAC_CANOPEN
/* ---- the CANopen readout: 0x2009 sub 1 (capture), sub 2 (post-mortem) by SDO upload ---- */

static uint32_t domain_size(struct drive *d, uint32_t buffer, uint32_t *size)
{
    haac_err_t err;

    *size = drive_trace_size(d, buffer, &err);
    return err == HAAC_OK ? CO_ABORT_NONE : err == HAAC_ESTATE ? CO_ABORT_STATE : CO_ABORT_NO_DATA;
}

static uint32_t domain_read(struct drive *d, uint32_t buffer, uint32_t offset, uint8_t *buf, uint32_t len)
{
    return drive_trace_bytes(d, buffer, offset, buf, len) == len ? CO_ABORT_NONE : CO_ABORT_STATE;
}

static uint32_t capture_size(void *user, uint32_t *size) { return domain_size(user, DRIVE_TRACE_CAPTURE, size); }

static uint32_t capture_read(void *user, uint32_t offset, uint8_t *buf, uint32_t len)
{
    return domain_read(user, DRIVE_TRACE_CAPTURE, offset, buf, len);
}

static uint32_t pm_size(void *user, uint32_t *size) { return domain_size(user, DRIVE_TRACE_POST_MORTEM, size); }

static uint32_t pm_read(void *user, uint32_t offset, uint8_t *buf, uint32_t len)
{
    return domain_read(user, DRIVE_TRACE_POST_MORTEM, offset, buf, len);
}

static const co_domain_ops_t capture_ops = {capture_size, capture_read, NULL, NULL, NULL};
static const co_domain_ops_t pm_ops = {pm_size, pm_read, NULL, NULL, NULL};

/* ---- the CANopen setup: 0x200A, a sub-index each of the DBC requests' fields ---- */

haac_err_t drive_trace_setup_get(struct drive *d, uint32_t sub, uint32_t *v)
{
    drive_trace_t *t = tr_of(d);
    const trace_setup_t *n = &t->next;

    if (sub >= DRIVE_TRACE_SUB_SOURCE && sub < DRIVE_TRACE_SUB_SOURCE + TRACE_MAX_CHANNELS) {
        *v = t->source[sub - DRIVE_TRACE_SUB_SOURCE];
        return HAAC_OK;
    }
    switch (sub) {
    case DRIVE_TRACE_SUB_TRIGGER: *v = n->trigger; break;
    case DRIVE_TRACE_SUB_TRIGGER_CHANNEL: *v = n->trigger_channel; break;
    case DRIVE_TRACE_SUB_DIRECTION: *v = n->direction; break;
    case DRIVE_TRACE_SUB_LEVEL: *v = n->level; break;
    case DRIVE_TRACE_SUB_CHANNELS: *v = n->channels; break;
    case DRIVE_TRACE_SUB_MODE: *v = n->mode; break;
    case DRIVE_TRACE_SUB_PRE_PCT: *v = n->pre_pct; break;
    case DRIVE_TRACE_SUB_DECIMATION: *v = n->decimation; break;
    case DRIVE_TRACE_SUB_STATE: *v = trace_state(&t->cap); break;
    case DRIVE_TRACE_SUB_RECORDS: *v = trace_records(&t->cap); break;
    default: return HAAC_EINVAL;
    }
    return HAAC_OK;
}

haac_err_t drive_trace_setup_set(struct drive *d, uint32_t sub, uint32_t v)
{
    drive_trace_t *t = tr_of(d);
    trace_setup_t *n = &t->next;

    if (sub >= DRIVE_TRACE_SUB_SOURCE && sub < DRIVE_TRACE_SUB_SOURCE + TRACE_MAX_CHANNELS) {
        return drive_trace_set_source(d, sub - DRIVE_TRACE_SUB_SOURCE, v);
    }
    switch (sub) {
    case DRIVE_TRACE_SUB_TRIGGER: return drive_trace_set_trigger(d, v, n->trigger_channel, n->direction, n->level);
    case DRIVE_TRACE_SUB_TRIGGER_CHANNEL: return drive_trace_set_trigger(d, n->trigger, v, n->direction, n->level);
    case DRIVE_TRACE_SUB_DIRECTION: return drive_trace_set_trigger(d, n->trigger, n->trigger_channel, v, n->level);
    case DRIVE_TRACE_SUB_LEVEL: return drive_trace_set_trigger(d, n->trigger, n->trigger_channel, n->direction, v);
    case DRIVE_TRACE_SUB_COMMAND:
        return v == DRIVE_TRACE_CMD_ARM ? drive_trace_arm(d, n->channels, n->mode, n->pre_pct, n->decimation)
                                        : drive_trace_command(d, v);
    default: break;
    }
    if (capturing(t)) {
        return HAAC_ESTATE;
    }
    switch (sub) {
    case DRIVE_TRACE_SUB_CHANNELS:
        if (v == 0u || v > TRACE_MAX_CHANNELS) {
            return HAAC_EINVAL;
        }
        n->channels = (uint8_t)v;
        return HAAC_OK;
    case DRIVE_TRACE_SUB_MODE:
        if (v > TRACE_MINMAX) {
            return HAAC_EINVAL;
        }
        n->mode = (uint8_t)v;
        return HAAC_OK;
    case DRIVE_TRACE_SUB_PRE_PCT:
        if (v > 100u) {
            return HAAC_EINVAL;
        }
        n->pre_pct = (uint8_t)v;
        return HAAC_OK;
    case DRIVE_TRACE_SUB_DECIMATION:
        if (v == 0u || v > TRACE_DECIMATION_MAX) {
            return HAAC_EINVAL;
        }
        n->decimation = v;
        return HAAC_OK;
    default: return HAAC_EINVAL; /* read-only or none */
    }
}

haac_err_t drive_trace_canopen(struct drive *d)
{
    haac_err_t err = drive_canopen_domain(d, HAAC_OD_TRACE, 1u, &capture_ops, d);
    return err != HAAC_OK ? err : drive_canopen_domain(d, HAAC_OD_TRACE, 2u, &pm_ops, d);
}
#endif

/* ---- the DBC protocol's requests ---- */

int drive_trace_on_frame(struct drive *d, uint32_t id1, const hal_can_frame_t *f)
{
    drive_trace_t *t = tr_of(d);
    haac_err_t err;

    switch (id1) {
    case HAAC_CAN_TRACE_CHANNEL_FRAME_ID: {
        struct haac_can_trace_channel_t m;
        if (f->dlc != HAAC_CAN_TRACE_CHANNEL_LENGTH || haac_can_trace_channel_unpack(&m, f->data, f->dlc) != 0) {
            drive_count_rx_bad_dlc(d);
            return 1;
        }
        err = drive_trace_set_source(d, m.slot, m.source);
        send_ack(d, REQ_CHANNEL, err, m.source);
        break;
    }
    case HAAC_CAN_TRACE_TRIGGER_FRAME_ID: {
        struct haac_can_trace_trigger_t m;
        if (f->dlc != HAAC_CAN_TRACE_TRIGGER_LENGTH || haac_can_trace_trigger_unpack(&m, f->data, f->dlc) != 0) {
            drive_count_rx_bad_dlc(d);
            return 1;
        }
        err = drive_trace_set_trigger(d, m.kind, m.channel, m.direction, m.level);
        send_ack(d, REQ_TRIGGER, err, m.level);
        break;
    }
    case HAAC_CAN_TRACE_ARM_FRAME_ID: {
        struct haac_can_trace_arm_t m;
        if (f->dlc != HAAC_CAN_TRACE_ARM_LENGTH || haac_can_trace_arm_unpack(&m, f->data, f->dlc) != 0) {
            drive_count_rx_bad_dlc(d);
            return 1;
        }
        err = m.cmd == DRIVE_TRACE_CMD_ARM ? drive_trace_arm(d, m.channels, m.mode, m.pre_pct, m.decimation)
                                           : drive_trace_command(d, m.cmd);
        send_ack(d, (uint32_t)m.cmd + 2u, err, trace_records(&t->cap));
        break;
    }
    case HAAC_CAN_TRACE_READ_FRAME_ID: {
        struct haac_can_trace_read_t m;
        uint32_t size;
        if (f->dlc != HAAC_CAN_TRACE_READ_LENGTH || haac_can_trace_read_unpack(&m, f->data, f->dlc) != 0) {
            drive_count_rx_bad_dlc(d);
            return 1;
        }
        t->win_active = 0u;
        size = drive_trace_size(d, m.buffer, &err);
        if (err == HAAC_OK && (m.frames == 0u || m.offset >= size)) {
            err = HAAC_ERANGE;
        }
        if (err == HAAC_OK) {
            t->win_buffer = m.buffer;
            t->win_frames = m.frames;
            t->win_offset = m.offset;
            t->win_sent = 0u;
            t->win_active = 1u;
        }
        send_ack(d, REQ_READ, err, size);
        break;
    }
    default:
        return 0;
    }
    if (err != HAAC_OK) {
        drive_count_rx_rejected(d);
    }
    return 1;
}

#else
typedef int drive_trace_absent_t; /* ISO C: no empty translation unit */
#endif /* HAAC_TRACE */
