/*
 * sampler.h - accelerometer sampler: a lock-free single-producer /
 * single-consumer ring between the data-ready event (producer, may be an
 * interrupt) and the application (consumer), a sample index, overrun
 * counting, and batching into AccelBatch frames (three samples each).
 *
 * Every sample the sensor signals gets the next index, whether it is stored,
 * dropped because the ring is full (an overrun) or lost to a failed read;
 * the consumer therefore
 * sees a gap in the indices exactly where samples were lost, and the host
 * sees it in AccelBatch.Seq. Batches are of three consecutive indices; a gap
 * or a stop closes the batch early and the missing slots carry
 * SAMPLER_NO_SAMPLE.
 *
 * Ordering: the producer writes the slot, then head; the consumer reads the
 * slot, then writes tail. All shared fields are volatile and the targets
 * are single-core, so program order is the memory order.
 */
#ifndef HAAC_SAMPLER_H
#define HAAC_SAMPLER_H

#include <stdint.h>
#include "hal_accel.h"

#define SAMPLER_RING_LEN 64u /* power of two; 80 ms at 800 Hz */
#define SAMPLER_BATCH 3u
#define SAMPLER_NO_SAMPLE INT16_MIN /* raw value outside the DBC range */

typedef struct {
    int32_t circ_ug;
    uint32_t index;
} sampler_slot_t;

typedef struct {
    volatile sampler_slot_t ring[SAMPLER_RING_LEN];
    volatile uint32_t head;      /* producer: next slot to write        */
    volatile uint32_t tail;      /* consumer: next slot to read         */
    volatile uint32_t seen;      /* producer: samples signalled         */
    volatile uint32_t overruns;  /* producer: dropped, ring full        */
    volatile uint32_t read_errors;
    /* consumer side */
    int16_t batch[SAMPLER_BATCH];
    uint32_t batch_first;        /* index of batch[0]                   */
    uint32_t batch_n;            /* samples in the open batch           */
    uint32_t consumed;
} sampler_t;

void sampler_init(sampler_t *s);

/* Producer: one sample signalled by the sensor. Never blocks. */
void sampler_push(sampler_t *s, int32_t circ_ug);

/* Producer: the sensor signalled data-ready but the read failed. The
 * sample's index is used up, like an overrun's: the batches show the gap. */
void sampler_read_error(sampler_t *s);

/* Consumer: samples waiting in the ring. */
uint32_t sampler_pending(const sampler_t *s);

/*
 * Consumer: move samples from the ring into the open batch. Returns 1 and
 * fills *first (index of raw[0]) and raw[] when a batch is complete (or
 * closed by a gap, or by flush != 0 with a partial batch open), else 0.
 * Call until it returns 0.
 */
int sampler_next_batch(sampler_t *s, int flush, uint32_t *first, int16_t raw[SAMPLER_BATCH]);

/* AccelBatch raw value (62.5 micro-g) of a sample in micro-g, saturated to
 * the DBC range. */
int16_t sampler_raw(int32_t circ_ug);

#endif /* HAAC_SAMPLER_H */
