/*
 * test_trace.c - the trace's capture and the post-mortem record
 * (firmware/app/trace.c): triggers, the pre-trigger part, decimation and
 * min/max bins, the refusals of a bad setup, and the record's CRCs (a torn
 * slot, a damaged header, a frozen and an unclaimed record).
 */
#include <string.h>
#include "test_support.h"
#include "trace.h"

static trace_t t;

static uint32_t f32_bits(float f)
{
    uint32_t w;
    memcpy(&w, &f, sizeof w);
    return w;
}

static float f32_of(uint32_t w)
{
    float f;
    memcpy(&f, &w, sizeof f);
    return f;
}

static trace_setup_t setup1(uint8_t type, uint8_t trigger, uint8_t pre)
{
    trace_setup_t s;
    memset(&s, 0, sizeof s);
    s.channels = 1u;
    s.type[0] = type;
    s.mode = TRACE_SAMPLE;
    s.pre_pct = pre;
    s.trigger = trigger;
    s.decimation = 1u;
    return s;
}

/* step k with the value k on channel 0 */
static void steps_counting(uint32_t from, uint32_t n)
{
    uint32_t k;
    for (k = from; k < from + n; k++) {
        trace_step(&t, &k, k, k & 0xFFu);
    }
}

static void test_immediate_fills_the_pre_part_first(void **state)
{
    trace_setup_t s = setup1(TRACE_T_U32, TRACE_TRIG_IMMEDIATE, 25u);
    uint32_t cap = HAAC_TRACE_WORDS;
    uint32_t pre = cap / 4u;
    uint32_t i;
    (void)state;
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    steps_counting(0u, pre);
    assert_int_equal(trace_state(&t), TRACE_ARMED);
    steps_counting(pre, 1u);
    assert_int_equal(trace_state(&t), TRACE_TRIGGERED);
    steps_counting(pre + 1u, cap - pre - 2u);
    assert_int_equal(trace_state(&t), TRACE_TRIGGERED);
    steps_counting(cap - 1u, 1u);
    assert_int_equal(trace_state(&t), TRACE_DONE);
    steps_counting(cap, 10u); /* nothing after the end */
    assert_int_equal(trace_records(&t), cap);
    assert_int_equal(trace_trigger_index(&t), pre);
    for (i = 0u; i < cap; i++) {
        assert_int_equal(trace_record(&t, i)[0], i);
    }
}

static void test_level_trigger_keeps_pre_records(void **state)
{
    trace_setup_t s = setup1(TRACE_T_F32, TRACE_TRIG_LEVEL, 50u);
    uint32_t cap = HAAC_TRACE_WORDS;
    uint32_t k;
    uint32_t trig;
    (void)state;
    s.level = f32_bits((float)cap + 0.5f); /* beyond the pre-trigger part's fill */
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    for (k = 0u; k < 3u * cap && trace_state(&t) != TRACE_DONE; k++) {
        uint32_t v = f32_bits((float)k);
        trace_step(&t, &v, k, 0u);
    }
    assert_int_equal(trace_state(&t), TRACE_DONE);
    assert_int_equal(trace_records(&t), cap);
    trig = trace_trigger_index(&t);
    assert_int_equal(trig, cap / 2u);
    assert_true(f32_of(trace_record(&t, trig)[0]) == (float)(cap + 1u)); /* the first value at or above */
    assert_true(f32_of(trace_record(&t, trig - 1u)[0]) == (float)cap);
    assert_true(f32_of(trace_record(&t, 0u)[0]) == (float)(cap + 1u - cap / 2u));
    assert_int_equal(t.trigger_step, cap + 1u);
}

static void test_level_falling_fires_at_once_when_below(void **state)
{
    trace_setup_t s = setup1(TRACE_T_I32, TRACE_TRIG_LEVEL, 0u);
    int32_t v = -5;
    (void)state;
    s.direction = TRACE_FALLING;
    s.level = (uint32_t)(int32_t)-3;
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    trace_step(&t, (const uint32_t *)&v, 0u, 0u);
    assert_int_equal(trace_state(&t), TRACE_TRIGGERED);
    assert_int_equal(trace_trigger_index(&t), 0u);
}

/* An edge needs a crossing: a signal that starts beyond the level does not
 * fire until it comes back and crosses. */
static void test_edge_needs_a_crossing(void **state)
{
    static const int32_t wave[] = {10, 8, 6, 4, 6, 8, 10, 12};
    trace_setup_t s = setup1(TRACE_T_I32, TRACE_TRIG_EDGE, 0u);
    uint32_t i;
    (void)state;
    s.level = 9u;
    s.direction = TRACE_RISING;
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    for (i = 0u; i < 6u; i++) {
        trace_step(&t, (const uint32_t *)&wave[i], i, 0u);
    }
    assert_int_equal(trace_state(&t), TRACE_ARMED); /* 10 > 9 at the start is no edge */
    trace_step(&t, (const uint32_t *)&wave[6], 6u, 0u);
    assert_int_equal(trace_state(&t), TRACE_TRIGGERED);
    assert_int_equal(trace_record(&t, trace_trigger_index(&t))[0], 10u);
    assert_int_equal(t.trigger_step, 6u);
    /* falling: 10 -> 8 crosses 9 at step 1 */
    s.direction = TRACE_FALLING;
    trace_stop(&t);
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    for (i = 0u; i < 3u; i++) {
        trace_step(&t, (const uint32_t *)&wave[i], i, 0u);
    }
    assert_int_equal(trace_state(&t), TRACE_TRIGGERED);
    assert_int_equal(t.trigger_step, 1u);
}

static void test_decimation_takes_every_nth_step(void **state)
{
    trace_setup_t s = setup1(TRACE_T_U32, TRACE_TRIG_IMMEDIATE, 0u);
    uint32_t i;
    (void)state;
    s.decimation = 4u;
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    steps_counting(0u, 4u * 10u + 3u);
    assert_int_equal(trace_records(&t), 10u); /* the 11th bin is not complete */
    for (i = 0u; i < 10u; i++) {
        assert_int_equal(trace_record(&t, i)[0], 4u * i);
    }
}

static void test_minmax_bins(void **state)
{
    trace_setup_t s;
    uint32_t k;
    (void)state;
    memset(&s, 0, sizeof s);
    s.channels = 2u;
    s.type[0] = TRACE_T_I32;
    s.type[1] = TRACE_T_F32;
    s.mode = TRACE_MINMAX;
    s.decimation = 5u;
    s.trigger = TRACE_TRIG_IMMEDIATE;
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    assert_int_equal(t.capacity, HAAC_TRACE_WORDS / 4u);
    for (k = 0u; k < 10u; k++) {
        /* a sawtooth around 0: -2 -1 0 1 2, twice; the float falls */
        uint32_t v[2];
        v[0] = (uint32_t)((int32_t)(k % 5u) - 2);
        v[1] = f32_bits(-0.5f * (float)k);
        trace_step(&t, v, k, 0u);
    }
    assert_int_equal(trace_records(&t), 2u);
    assert_int_equal((int32_t)trace_record(&t, 0u)[0], -2);
    assert_int_equal((int32_t)trace_record(&t, 0u)[1], 2);
    assert_true(f32_of(trace_record(&t, 0u)[2]) == -2.0f);
    assert_true(f32_of(trace_record(&t, 0u)[3]) == 0.0f);
    assert_true(f32_of(trace_record(&t, 1u)[2]) == -4.5f);
    assert_true(f32_of(trace_record(&t, 1u)[3]) == -2.5f);
}

/* A fault with 100 % pre-trigger: the capture ends at the fault, the last
 * step taken is the trigger's record and the whole buffer lies before it. */
static void test_fault_ends_the_capture_with_the_last_periods(void **state)
{
    trace_setup_t s = setup1(TRACE_T_U32, TRACE_TRIG_FAULT, 100u);
    uint32_t cap = HAAC_TRACE_WORDS;
    (void)state;
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    steps_counting(0u, cap + 77u);
    assert_int_equal(trace_state(&t), TRACE_ARMED);
    trace_event(&t, TRACE_TRIG_EMCY); /* another trigger's event */
    assert_int_equal(trace_state(&t), TRACE_ARMED);
    trace_event(&t, TRACE_TRIG_FAULT);
    assert_int_equal(trace_state(&t), TRACE_DONE);
    assert_int_equal(trace_records(&t), cap);
    assert_int_equal(trace_trigger_index(&t), cap - 1u);
    assert_int_equal(trace_record(&t, cap - 1u)[0], cap + 76u);
    assert_int_equal(trace_record(&t, 0u)[0], 77u);
    assert_int_equal(t.ended_early, 0u);
}

/* An emergency frame between two steps: the last step taken is the trigger's
 * record, the drive goes on stepping, the post part fills. */
static void test_emcy_trigger_with_post_part(void **state)
{
    trace_setup_t s = setup1(TRACE_T_U32, TRACE_TRIG_EMCY, 10u);
    uint32_t cap = HAAC_TRACE_WORDS;
    uint32_t pre = cap / 10u;
    (void)state;
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    steps_counting(0u, 2u * pre);
    trace_event(&t, TRACE_TRIG_EMCY);
    steps_counting(2u * pre, cap);
    assert_int_equal(trace_state(&t), TRACE_DONE);
    assert_int_equal(trace_trigger_index(&t), pre);
    assert_int_equal(trace_record(&t, pre)[0], 2u * pre - 1u); /* the last step before the frame */
    assert_int_equal(trace_record(&t, 0u)[0], pre - 1u);
    assert_int_equal(trace_record(&t, cap - 1u)[0], 2u * pre - 1u + cap - pre - 1u);
}

static void test_sync_trigger_on_the_tag(void **state)
{
    trace_setup_t s = setup1(TRACE_T_U32, TRACE_TRIG_SYNC, 0u);
    (void)state;
    s.level = 200u;
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    steps_counting(0u, 200u); /* tags 0 .. 199 */
    assert_int_equal(trace_state(&t), TRACE_ARMED);
    steps_counting(200u, 1u);
    assert_int_equal(trace_state(&t), TRACE_TRIGGERED);
    assert_int_equal(trace_record(&t, trace_trigger_index(&t))[0], 200u);
}

/* A trigger before the pre-trigger part is full is taken: fewer records
 * lie before it. */
static void test_early_trigger(void **state)
{
    trace_setup_t s = setup1(TRACE_T_U32, TRACE_TRIG_LEVEL, 50u);
    uint32_t cap = HAAC_TRACE_WORDS;
    (void)state;
    s.level = 3u;
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    steps_counting(0u, cap);
    assert_int_equal(trace_state(&t), TRACE_DONE);
    assert_int_equal(trace_trigger_index(&t), 3u);
    assert_int_equal(trace_records(&t), 3u + (cap - cap / 2u));
}

static void test_bad_setups_are_refused(void **state)
{
    trace_setup_t s = setup1(TRACE_T_U32, TRACE_TRIG_LEVEL, 0u);
    trace_setup_t b;
    (void)state;
    trace_init(&t);
    b = s; b.channels = 0u;
    assert_int_equal(trace_arm(&t, &b), HAAC_EINVAL);
    b = s; b.channels = TRACE_MAX_CHANNELS + 1u;
    assert_int_equal(trace_arm(&t, &b), HAAC_EINVAL);
    b = s; b.trigger_channel = 1u; /* a trigger on a channel that is not captured */
    assert_int_equal(trace_arm(&t, &b), HAAC_EINVAL);
    b = s; b.direction = TRACE_EITHER;
    assert_int_equal(trace_arm(&t, &b), HAAC_EINVAL);
    b = s; b.type[0] = 3u;
    assert_int_equal(trace_arm(&t, &b), HAAC_EINVAL);
    b = s; b.decimation = 0u;
    assert_int_equal(trace_arm(&t, &b), HAAC_ERANGE);
    b = s; b.pre_pct = 101u;
    assert_int_equal(trace_arm(&t, &b), HAAC_ERANGE);
    assert_int_equal(trace_state(&t), TRACE_IDLE);
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    assert_int_equal(trace_arm(&t, &s), HAAC_ESTATE);
}

static void test_stop_keeps_what_was_taken(void **state)
{
    trace_setup_t s = setup1(TRACE_T_U32, TRACE_TRIG_LEVEL, 50u);
    (void)state;
    s.level = 1000000u;
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    trace_stop(&t);
    assert_int_equal(trace_state(&t), TRACE_IDLE); /* nothing taken */
    assert_int_equal(trace_arm(&t, &s), HAAC_OK);
    steps_counting(0u, 9u);
    trace_event(&t, TRACE_TRIG_FAULT); /* not its trigger: the capture ends untriggered */
    assert_int_equal(trace_state(&t), TRACE_DONE);
    assert_int_equal(trace_records(&t), 9u);
    assert_int_equal(trace_trigger_index(&t), TRACE_NONE);
    assert_int_equal(t.ended_early, 1u);
}

/* ---- the post-mortem record ---- */

static trace_pm_t pm;
static trace_pm_view_t view;

static void pm_steps(uint32_t n)
{
    uint32_t k;
    uint32_t v[TRACE_PM_CHANNELS];
    uint32_t c;
    for (k = 0u; k < n; k++) {
        for (c = 0u; c < TRACE_PM_CHANNELS; c++) {
            v[c] = 1000u * k + c;
        }
        trace_pm_write(&pm, &view, v);
    }
}

static void test_pm_frozen_record_in_order(void **state)
{
    trace_pm_view_t v2;
    uint32_t n = HAAC_TRACE_PM_SLOTS + 7u;
    uint32_t i;
    (void)state;
    memset(&pm, 0xA5, sizeof pm); /* RAM noise at power-on */
    trace_pm_scan(&pm, &v2);
    assert_int_equal(v2.state, TRACE_PM_NONE);
    trace_pm_start(&pm, &view, 1250u);
    pm_steps(n);
    trace_pm_freeze(&pm, &view, 8u);
    trace_pm_scan(&pm, &v2); /* as the next boot finds it */
    assert_int_equal(v2.state, TRACE_PM_PRESENT);
    assert_int_equal(v2.reason, 8u);
    assert_int_equal(v2.count, HAAC_TRACE_PM_SLOTS);
    for (i = 0u; i < v2.count; i++) {
        assert_int_equal(trace_pm_slot(&pm, &v2, i)->v[0], 1000u * (n - HAAC_TRACE_PM_SLOTS + i));
    }
    pm_steps(3u); /* a frozen record takes no more */
    trace_pm_scan(&pm, &v2);
    assert_int_equal(trace_pm_slot(&pm, &v2, v2.count - 1u)->v[0], 1000u * (n - 1u));
}

/* A reset in the middle of a slot's write (the watchdog's): that slot is
 * lost, the others stay; without a freeze the record is unclaimed. */
static void test_pm_torn_slot_and_unclaimed(void **state)
{
    trace_pm_view_t v2;
    (void)state;
    trace_pm_start(&pm, &view, 1250u);
    pm_steps(10u);
    pm.slot[9].v[2] ^= 0x10u; /* the last write, half done */
    trace_pm_scan(&pm, &v2);
    assert_int_equal(v2.state, TRACE_PM_UNCLAIMED);
    assert_int_equal(v2.count, 9u);
    assert_int_equal(trace_pm_slot(&pm, &v2, 8u)->v[0], 8000u);
    pm.slot[3].check ^= 1u;
    trace_pm_scan(&pm, &v2);
    assert_int_equal(v2.count, 8u);
    assert_int_equal(trace_pm_slot(&pm, &v2, 3u)->v[0], 4000u);
    pm.period_us ^= 1u; /* the header */
    trace_pm_scan(&pm, &v2);
    assert_int_equal(v2.state, TRACE_PM_NONE);
}

static void test_crc32_is_zlibs(void **state)
{
    /* zlib.crc32(b"123456789") == 0xCBF43926; the words' little-endian bytes */
    static const uint32_t w[2] = {0x34333231u, 0x38373635u};
    (void)state;
    assert_int_equal(trace_crc32_words(0u, w, 2u), 0x9AE0DAAFu); /* b"12345678" */
}

static int fresh(void **state)
{
    (void)state;
    trace_init(&t);
    return 0;
}

#define T(f) cmocka_unit_test_setup(f, fresh)

int main(void)
{
    const struct CMUnitTest tests[] = {
        T(test_immediate_fills_the_pre_part_first),
        T(test_level_trigger_keeps_pre_records),
        T(test_level_falling_fires_at_once_when_below),
        T(test_edge_needs_a_crossing),
        T(test_decimation_takes_every_nth_step),
        T(test_minmax_bins),
        T(test_fault_ends_the_capture_with_the_last_periods),
        T(test_emcy_trigger_with_post_part),
        T(test_sync_trigger_on_the_tag),
        T(test_early_trigger),
        T(test_bad_setups_are_refused),
        T(test_stop_keeps_what_was_taken),
        T(test_pm_frozen_record_in_order),
        T(test_pm_torn_slot_and_unclaimed),
        T(test_crc32_is_zlibs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
