/*
 * test_sampler.c - the accelerometer sampler: SPSC ring, sample indices,
 * overrun counting, batching into AccelBatch frames (backend-neutral).
 */
#include <string.h>
#include "test_support.h"
#include "sampler.h"

static void test_batches_are_consecutive(void **state)
{
    sampler_t s;
    uint32_t first, i, next = 0;
    int16_t raw[SAMPLER_BATCH];
    int n = 0;
    (void)state;
    sampler_init(&s);
    for (i = 0; i < 30000; i++) {
        sampler_push(&s, (int32_t)(i % 1000) * 62 + 31); /* rounds to i % 1000 (x 62.5 ug) */
        while (sampler_next_batch(&s, 0, &first, raw)) {
            uint32_t j;
            assert_int_equal(first, next);
            for (j = 0; j < SAMPLER_BATCH; j++) {
                assert_int_not_equal(raw[j], SAMPLER_NO_SAMPLE);
            }
            next += SAMPLER_BATCH;
            n++;
        }
    }
    assert_int_equal(n, 10000);
    assert_int_equal(s.overruns, 0);
    assert_int_equal(s.consumed, 30000);
}

/* A starved consumer: the ring (64) fills, further samples are counted as
 * overruns, and the gap appears exactly in the batch indices. */
static void test_overrun_is_counted_and_visible(void **state)
{
    sampler_t s;
    uint32_t first, i, got = 0, last_end = 0, gaps = 0;
    int16_t raw[SAMPLER_BATCH];
    (void)state;
    sampler_init(&s);
    for (i = 0; i < 100; i++) {
        sampler_push(&s, 1000);
    }
    assert_int_equal(s.overruns, 100 - SAMPLER_RING_LEN);
    assert_int_equal(sampler_pending(&s), SAMPLER_RING_LEN);
    for (i = 0; i < 10; i++) {
        sampler_push(&s, 1000); /* still full */
    }
    while (sampler_next_batch(&s, 0, &first, raw)) {
        assert_int_equal(first, last_end);
        last_end = first + SAMPLER_BATCH;
        got++;
    }
    /* index 63 waits in the open batch; the gap after it closes that batch */
    for (i = 0; i < 10; i++) {
        sampler_push(&s, 2000); /* indices 110..119 */
    }
    while (sampler_next_batch(&s, 1, &first, raw)) {
        if (first != last_end) {
            gaps++;
            assert_int_equal(first, 110); /* 64..109 were lost */
        }
        last_end = first + SAMPLER_BATCH;
    }
    assert_int_equal(s.overruns, 110 - SAMPLER_RING_LEN);
    assert_int_equal(gaps, 1);
    assert_int_equal(got, SAMPLER_RING_LEN / SAMPLER_BATCH); /* 21 full batches */
}

/* A failed read loses its sample like an overrun: its index is skipped, so
 * the batches show the gap (it was invisible when the index stayed). */
static void test_read_error_is_a_gap(void **state)
{
    sampler_t s;
    uint32_t first;
    int16_t raw[SAMPLER_BATCH];
    (void)state;
    sampler_init(&s);
    sampler_push(&s, 625);        /* index 0 */
    sampler_read_error(&s);       /* index 1: lost */
    sampler_push(&s, 625);        /* index 2 */
    sampler_push(&s, 625);        /* index 3 */
    sampler_push(&s, 625);        /* index 4 */
    assert_int_equal(s.read_errors, 1);
    assert_true(sampler_next_batch(&s, 0, &first, raw)); /* closed by the gap */
    assert_int_equal(first, 0);
    assert_int_equal(raw[1], SAMPLER_NO_SAMPLE);
    assert_true(sampler_next_batch(&s, 0, &first, raw));
    assert_int_equal(first, 2);
}

/* A partial batch is closed by a flush; missing slots carry NO_SAMPLE. */
static void test_flush_pads(void **state)
{
    sampler_t s;
    uint32_t first;
    int16_t raw[SAMPLER_BATCH];
    (void)state;
    sampler_init(&s);
    sampler_push(&s, 625);
    assert_int_equal(sampler_next_batch(&s, 0, &first, raw), 0);
    assert_int_equal(sampler_next_batch(&s, 1, &first, raw), 1);
    assert_int_equal(first, 0);
    assert_int_equal(raw[0], 10);
    assert_int_equal(raw[1], SAMPLER_NO_SAMPLE);
    assert_int_equal(raw[2], SAMPLER_NO_SAMPLE);
}

static void test_raw_scaling(void **state)
{
    (void)state;
    assert_int_equal(sampler_raw(0), 0);
    assert_int_equal(sampler_raw(62), 1);     /* 62 ug -> 0.992 LSB */
    assert_int_equal(sampler_raw(-94), -2);   /* -1.504 LSB */
    assert_int_equal(sampler_raw(1000000), 16000);
    assert_int_equal(sampler_raw(5000000), 32767);   /* saturates, never NO_SAMPLE */
    assert_int_equal(sampler_raw(-5000000), -32767);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_batches_are_consecutive),
        cmocka_unit_test(test_overrun_is_counted_and_visible),
        cmocka_unit_test(test_read_error_is_a_gap),
        cmocka_unit_test(test_flush_pads),
        cmocka_unit_test(test_raw_scaling),
    };
    return cmocka_run_group_tests_name("sampler", tests, NULL, NULL);
}
