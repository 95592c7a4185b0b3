#include <stddef.h>
#include "sampler.h"

void sampler_init(sampler_t *s)
{
    uint32_t i;

    s->head = 0;
    s->tail = 0;
    s->seen = 0;
    s->overruns = 0;
    s->read_errors = 0;
    for (i = 0; i < SAMPLER_RING_LEN; i++) {
        s->ring[i].circ_ug = 0;
        s->ring[i].index = 0;
    }
    for (i = 0; i < SAMPLER_BATCH; i++) {
        s->batch[i] = SAMPLER_NO_SAMPLE;
    }
    s->batch_first = 0;
    s->batch_n = 0;
    s->consumed = 0;
}

void sampler_push(sampler_t *s, int32_t circ_ug)
{
    uint32_t head = s->head;
    uint32_t index = s->seen;

    s->seen = index + 1u;
    if (head - s->tail >= SAMPLER_RING_LEN) {
        s->overruns = s->overruns + 1u;
        return;
    }
    s->ring[head % SAMPLER_RING_LEN].circ_ug = circ_ug;
    s->ring[head % SAMPLER_RING_LEN].index = index;
    s->head = head + 1u; /* publish after the slot is written */
}

void sampler_read_error(sampler_t *s)
{
    s->seen = s->seen + 1u; /* the sample existed: its index is skipped, a gap the host sees */
    s->read_errors = s->read_errors + 1u;
}

uint32_t sampler_pending(const sampler_t *s)
{
    return s->head - s->tail;
}

int16_t sampler_raw(int32_t circ_ug)
{
    /* raw = round(ug / 62.5) = round(ug * 2 / 125) */
    int64_t v = (int64_t)circ_ug * 2;
    int64_t r = v >= 0 ? (v + 62) / 125 : -((-v + 62) / 125);
    if (r > 32767) {
        r = 32767;
    }
    if (r < -32767) {
        r = -32767;
    }
    return (int16_t)r;
}

static void batch_take(sampler_t *s, uint32_t *first, int16_t raw[SAMPLER_BATCH])
{
    uint32_t i;

    *first = s->batch_first;
    for (i = 0; i < SAMPLER_BATCH; i++) {
        raw[i] = i < s->batch_n ? s->batch[i] : SAMPLER_NO_SAMPLE;
        s->batch[i] = SAMPLER_NO_SAMPLE;
    }
    s->batch_n = 0;
}

int sampler_next_batch(sampler_t *s, int flush, uint32_t *first, int16_t raw[SAMPLER_BATCH])
{
    while (s->tail != s->head) {
        uint32_t tail = s->tail;
        int32_t ug = s->ring[tail % SAMPLER_RING_LEN].circ_ug;
        uint32_t index = s->ring[tail % SAMPLER_RING_LEN].index;

        if (s->batch_n > 0u && index != s->batch_first + s->batch_n) {
            /* gap (overrun): close the open batch, keep this sample for the next */
            batch_take(s, first, raw);
            return 1;
        }
        s->tail = tail + 1u; /* slot consumed */
        s->consumed++;
        if (s->batch_n == 0u) {
            s->batch_first = index;
        }
        s->batch[s->batch_n++] = sampler_raw(ug);
        if (s->batch_n == SAMPLER_BATCH) {
            batch_take(s, first, raw);
            return 1;
        }
    }
    if (flush && s->batch_n > 0u) {
        batch_take(s, first, raw);
        return 1;
    }
    return 0;
}
