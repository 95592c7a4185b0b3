/*
 * trace.c - the capture and the post-mortem record (see trace.h).
 */
#include <stddef.h>
#include <string.h>
#include "trace.h"

/* ---- typed comparison of raw words ---- */

static float as_f32(uint32_t w)
{
    float f;
    memcpy(&f, &w, sizeof f);
    return f;
}

/* -1, 0, 1 for a < b, a == b, a > b in type; 2 when unordered (a NaN). */
static int compare(uint8_t type, uint32_t a, uint32_t b)
{
    switch (type) {
    case TRACE_T_F32: {
        float fa = as_f32(a);
        float fb = as_f32(b);
        if (fa < fb) {
            return -1;
        }
        if (fa > fb) {
            return 1;
        }
        return fa == fb ? 0 : 2;
    }
    case TRACE_T_I32:
        return (int32_t)a < (int32_t)b ? -1 : ((int32_t)a > (int32_t)b ? 1 : 0);
    default:
        return a < b ? -1 : (a > b ? 1 : 0);
    }
}

/* ---- the capture ---- */

void trace_init(trace_t *t)
{
    memset(t, 0, offsetof(trace_t, buf));
    t->state = TRACE_IDLE;
    t->trigger_rec = TRACE_NONE;
}

haac_err_t trace_arm(trace_t *t, const trace_setup_t *s)
{
    uint32_t i;
    uint32_t rec_words;
    uint32_t capacity;
    uint32_t pre;

    if (t->state == TRACE_ARMED || t->state == TRACE_TRIGGERED) {
        return HAAC_ESTATE;
    }
    if (s->channels == 0u || s->channels > TRACE_MAX_CHANNELS || s->mode > TRACE_MINMAX ||
        s->trigger > TRACE_TRIG_SYNC || s->direction > TRACE_EITHER) {
        return HAAC_EINVAL;
    }
    for (i = 0u; i < s->channels; i++) {
        if (s->type[i] > TRACE_T_U32) {
            return HAAC_EINVAL;
        }
    }
    if ((s->trigger == TRACE_TRIG_LEVEL || s->trigger == TRACE_TRIG_EDGE) && s->trigger_channel >= s->channels) {
        return HAAC_EINVAL;
    }
    if (s->trigger == TRACE_TRIG_LEVEL && s->direction == TRACE_EITHER) {
        return HAAC_EINVAL;
    }
    if (s->decimation == 0u || s->decimation > TRACE_DECIMATION_MAX || s->pre_pct > 100u) {
        return HAAC_ERANGE;
    }
    rec_words = (uint32_t)s->channels * (s->mode == TRACE_MINMAX ? 2u : 1u);
    capacity = HAAC_TRACE_WORDS / rec_words;
    pre = capacity * s->pre_pct / 100u;
    if (pre >= capacity) {
        pre = capacity - 1u; /* the trigger's own record is always taken */
    }
    trace_init(t);
    t->setup = *s;
    t->rec_words = rec_words;
    t->capacity = capacity;
    t->pre = pre;
    t->state = TRACE_ARMED;
    return HAAC_OK;
}

/* Does the step's trigger channel value v (with its tag) fire the trigger? */
static int fires(const trace_t *t, const uint32_t *v, uint32_t tag)
{
    const trace_setup_t *s = &t->setup;
    uint8_t type;
    int now;
    int was;

    switch (s->trigger) {
    case TRACE_TRIG_IMMEDIATE:
        return t->count >= t->pre;
    case TRACE_TRIG_SYNC:
        return tag == s->level;
    case TRACE_TRIG_LEVEL:
        now = compare(s->type[s->trigger_channel], v[s->trigger_channel], s->level);
        return s->direction == TRACE_RISING ? (now == 0 || now == 1) : (now == 0 || now == -1);
    case TRACE_TRIG_EDGE:
        if (!t->have_prev) {
            return 0;
        }
        type = s->type[s->trigger_channel];
        was = compare(type, t->prev, s->level);
        now = compare(type, v[s->trigger_channel], s->level);
        if (was == 2 || now == 2) {
            return 0;
        }
        if (s->direction != TRACE_FALLING && was < 0 && now >= 0) {
            return 1;
        }
        return s->direction != TRACE_RISING && was > 0 && now <= 0;
    default:
        return 0; /* events: trace_event */
    }
}

/* The bin becomes a record. */
static void commit(trace_t *t)
{
    uint32_t *rec = &t->buf[t->head * t->rec_words];
    uint32_t n = t->setup.channels;

    if (t->setup.mode == TRACE_MINMAX) {
        memcpy(rec, t->acc, 2u * n * sizeof *rec);
    } else {
        uint32_t i;
        for (i = 0u; i < n; i++) {
            rec[i] = t->acc[2u * i];
        }
    }
    t->head = t->head + 1u == t->capacity ? 0u : t->head + 1u;
    if (t->count < t->capacity) {
        t->count++;
    }
    t->written++;
    t->bin = 0u;
    if (t->state == TRACE_ARMED && t->pending) {
        t->pending = 0u;
        t->state = TRACE_TRIGGERED;
        t->trigger_rec = t->written - 1u;
        t->post_left = t->capacity - t->pre;
    }
    if (t->state == TRACE_TRIGGERED && --t->post_left == 0u) {
        t->state = TRACE_DONE;
    }
}

void trace_step(trace_t *t, const uint32_t *v, uint32_t step, uint32_t tag)
{
    const trace_setup_t *s = &t->setup;
    uint32_t i;

    if (t->state != TRACE_ARMED && t->state != TRACE_TRIGGERED) {
        return;
    }
    if (t->state == TRACE_ARMED && !t->pending && fires(t, v, tag)) {
        t->pending = 1u;
        t->trigger_step = step;
        t->trigger_phase = t->bin;
    }
    if (s->trigger == TRACE_TRIG_EDGE) {
        t->prev = v[s->trigger_channel];
        t->have_prev = 1u;
    }
    if (t->bin == 0u) {
        t->bin_step = step;
        for (i = 0u; i < s->channels; i++) {
            t->acc[2u * i] = v[i];
            t->acc[2u * i + 1u] = v[i];
        }
    } else if (s->mode == TRACE_MINMAX) {
        for (i = 0u; i < s->channels; i++) {
            if (compare(s->type[i], v[i], t->acc[2u * i]) == -1) {
                t->acc[2u * i] = v[i];
            }
            if (compare(s->type[i], v[i], t->acc[2u * i + 1u]) == 1) {
                t->acc[2u * i + 1u] = v[i];
            }
        }
    }
    if (++t->bin >= s->decimation) {
        commit(t);
    }
}

void trace_event(trace_t *t, trace_trig_t ev)
{
    if (t->state == TRACE_ARMED && t->setup.trigger == (uint8_t)ev && !t->pending &&
        (ev == TRACE_TRIG_FAULT || ev == TRACE_TRIG_EMCY)) {
        if (t->bin == 0u && t->written != 0u) {
            /* between steps: the trigger's record is the last one taken */
            t->state = TRACE_TRIGGERED;
            t->trigger_rec = t->written - 1u;
            t->trigger_step = t->bin_step + t->setup.decimation - 1u; /* the last step taken */
            t->trigger_phase = t->setup.decimation - 1u;
            t->post_left = t->capacity - t->pre - 1u;
            if (t->post_left == 0u) {
                t->state = TRACE_DONE;
            }
        } else {
            t->pending = 1u; /* the record being binned, or the next one */
            t->trigger_step = t->bin > 0u ? t->bin_step + t->bin - 1u : 0u;
            t->trigger_phase = t->bin > 0u ? t->bin - 1u : 0u;
        }
    }
    if (ev == TRACE_TRIG_FAULT) {
        trace_stop(t);
    }
}

void trace_stop(trace_t *t)
{
    if (t->state != TRACE_ARMED && t->state != TRACE_TRIGGERED) {
        return;
    }
    if (t->bin > 0u) {
        commit(t); /* the partly filled bin (a fault's own: the trigger's record) */
    }
    if (t->state == TRACE_DONE) {
        return;
    }
    if (t->count == 0u) {
        trace_init(t); /* nothing taken */
        return;
    }
    t->state = TRACE_DONE;
    t->ended_early = 1u;
}

trace_state_t trace_state(const trace_t *t) { return (trace_state_t)t->state; }

uint32_t trace_records(const trace_t *t) { return t->count; }

const uint32_t *trace_record(const trace_t *t, uint32_t i)
{
    uint32_t oldest = t->count < t->capacity ? 0u : t->head;
    uint32_t slot = oldest + i;

    if (slot >= t->capacity) {
        slot -= t->capacity;
    }
    return &t->buf[slot * t->rec_words];
}

uint32_t trace_trigger_index(const trace_t *t)
{
    uint32_t oldest = t->written - t->count;

    if (t->trigger_rec == TRACE_NONE || t->trigger_rec < oldest) {
        return TRACE_NONE;
    }
    return t->trigger_rec - oldest;
}

/* ---- CRC-32 ---- */

static const uint32_t crc_nibble[16] = {
    0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u, 0x4DB26158u, 0x5005713Cu,
    0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu, 0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu,
};

uint32_t trace_crc32_words(uint32_t crc, const uint32_t *w, uint32_t n)
{
    uint32_t i;
    uint32_t b;

    crc = ~crc;
    for (i = 0u; i < n; i++) {
        for (b = 0u; b < 32u; b += 4u) {
            crc = crc_nibble[(crc ^ (w[i] >> b)) & 0x0Fu] ^ (crc >> 4);
        }
    }
    return ~crc;
}

/* ---- the post-mortem record ---- */

#define PM_LAYOUT (TRACE_PM_VERSION << 24 | (uint32_t)TRACE_PM_CHANNELS << 16 | (uint32_t)HAAC_TRACE_PM_SLOTS)

static uint32_t header_check(const trace_pm_t *pm) { return trace_crc32_words(0u, &pm->magic, 3u); }

static uint32_t slot_check(const trace_pm_slot_t *s) { return trace_crc32_words(0u, &s->seq, 1u + TRACE_PM_CHANNELS); }

void trace_pm_scan(const trace_pm_t *pm, trace_pm_view_t *view)
{
    uint32_t i;
    uint32_t j;
    uint32_t n = 0u;

    memset(view, 0, sizeof *view);
    view->state = TRACE_PM_NONE;
    if (pm->magic != TRACE_PM_MAGIC || pm->layout != PM_LAYOUT || pm->header_check != header_check(pm)) {
        return;
    }
    for (i = 0u; i < HAAC_TRACE_PM_SLOTS; i++) {
        const trace_pm_slot_t *s = &pm->slot[i];
        if (s->check != slot_check(s)) {
            continue;
        }
        /* insertion by sequence number: few slots, once per boot */
        j = n;
        while (j > 0u && pm->slot[view->order[j - 1u]].seq > s->seq) {
            view->order[j] = view->order[j - 1u];
            j--;
        }
        view->order[j] = (uint8_t)i;
        n++;
    }
    view->count = n;
    if (n > 0u) {
        const trace_pm_slot_t *last = &pm->slot[view->order[n - 1u]];
        view->next_seq = last->seq + 1u;
        view->head = (uint32_t)view->order[n - 1u] + 1u == HAAC_TRACE_PM_SLOTS ? 0u : view->order[n - 1u] + 1u;
    }
    if (pm->reason != 0u && pm->reason_check == ~(pm->reason ^ pm->magic)) {
        view->state = TRACE_PM_PRESENT;
        view->reason = pm->reason;
    } else if (n > 0u) {
        view->state = TRACE_PM_UNCLAIMED;
    }
}

void trace_pm_start(trace_pm_t *pm, trace_pm_view_t *view, uint32_t period_us)
{
    memset(pm, 0, sizeof *pm);
    pm->magic = TRACE_PM_MAGIC;
    pm->layout = PM_LAYOUT;
    pm->period_us = period_us;
    pm->header_check = header_check(pm);
    memset(view, 0, sizeof *view);
    view->state = TRACE_PM_NONE;
}

void trace_pm_write(trace_pm_t *pm, trace_pm_view_t *view, const uint32_t *v)
{
    trace_pm_slot_t *s = &pm->slot[view->head];

    if (view->state == TRACE_PM_PRESENT) {
        return;
    }
    s->check = 0u; /* a reset from here on leaves this slot invalid */
    s->seq = view->next_seq;
    memcpy(s->v, v, sizeof s->v);
    s->check = slot_check(s);
    view->next_seq++;
    view->head = view->head + 1u == HAAC_TRACE_PM_SLOTS ? 0u : view->head + 1u;
    view->written++;
}

void trace_pm_freeze(trace_pm_t *pm, trace_pm_view_t *view, uint32_t reason)
{
    if (reason == 0u || pm->magic != TRACE_PM_MAGIC) {
        return;
    }
    pm->reason = reason;
    pm->reason_check = ~(reason ^ pm->magic);
    if (view != NULL) {
        trace_pm_scan(pm, view); /* the valid slots in order, for the readout */
    }
}

const trace_pm_slot_t *trace_pm_slot(const trace_pm_t *pm, const trace_pm_view_t *view, uint32_t i)
{
    return &pm->slot[view->order[i]];
}
