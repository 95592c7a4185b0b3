/*
 * test_drive_trace.c - the trace in the drive over the DBC protocol's
 * frames, on the HAL in memory (firmware/port/sil/hal_mem.h): a capture of
 * telemetry signals and dictionary objects equals the telemetry and Torque
 * frames of the same steps to the bit; the readout window paced by the
 * period loses no torque frame; the refusals; the post-mortem record across
 * a reset (a fault freezes it, a watchdog's boot fault claims it, another
 * reset discards it).
 */
#include <string.h>
#include "test_support.h"
#include "drive.h"
#include "hal_mem.h"
#include "gen/haac_can.h"
#include "gen/haac_trace.h"

#define MAX_TX 64
#define MAX_LOG 20000
#define SRC_S1 1u
#define SRC_TORQUE1 0x231001u
#define SRC_POS1 0x606400u

static drive_t drv;
static hal_can_frame_t txq[MAX_TX];
static hal_can_frame_t sent[MAX_LOG]; /* every frame the drive sent since boot */
static int n_log;
static struct hal_can can;
static struct hal_tick tick;
static struct hal_accel accel;
static struct hal_power power;
static trace_pm_t pm_mem; /* survives the "resets" below */
static uint8_t seq;
static uint8_t buf[40000];

static void drain(void)
{
    hal_can_frame_t f;
    while (hal_mem_can_pop(&can, &f)) {
        assert_true(n_log < MAX_LOG);
        sent[n_log++] = f;
    }
}

static int n_sent(void) { return n_log; }

static void rx(uint32_t id, uint8_t dlc, const uint8_t *data)
{
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    memcpy(f.data, data, dlc);
    drive_on_frame(&drv, &f);
    drain();
}

static void ticks(int n)
{
    int i;
    for (i = 0; i < n; i++) {
        hal_mem_tick(&tick);
        drive_on_tick(&drv);
        drain();
    }
}

/* The last TraceAck since from: 1 and it. */
static int last_ack(int from, struct haac_can_trace_ack_t *a)
{
    int i;
    for (i = n_sent() - 1; i >= from; i--) {
        if (sent[i].id == HAAC_CAN_TRACE_ACK_FRAME_ID) {
            return haac_can_trace_ack_unpack(a, sent[i].data, sent[i].dlc) == 0;
        }
    }
    return 0;
}

static int8_t channel(uint8_t slot, uint32_t source)
{
    struct haac_can_trace_channel_t m = {slot, source};
    struct haac_can_trace_ack_t a;
    uint8_t d[8];
    int from = n_sent();
    (void)haac_can_trace_channel_pack(d, &m, sizeof d);
    rx(HAAC_CAN_TRACE_CHANNEL_FRAME_ID, HAAC_CAN_TRACE_CHANNEL_LENGTH, d);
    assert_true(last_ack(from, &a));
    assert_int_equal(a.request, 1);
    return a.result;
}

static int8_t trigger(uint8_t kind, uint8_t ch, uint8_t dir, uint32_t level)
{
    struct haac_can_trace_trigger_t m = {kind, ch, dir, level};
    struct haac_can_trace_ack_t a;
    uint8_t d[8];
    int from = n_sent();
    (void)haac_can_trace_trigger_pack(d, &m, sizeof d);
    rx(HAAC_CAN_TRACE_TRIGGER_FRAME_ID, HAAC_CAN_TRACE_TRIGGER_LENGTH, d);
    assert_true(last_ack(from, &a));
    return a.result;
}

static int8_t arm_cmd(uint8_t cmd, uint8_t channels, uint8_t mode, uint8_t pre, uint16_t dec, struct haac_can_trace_ack_t *a)
{
    struct haac_can_trace_arm_t m = {cmd, channels, mode, pre, dec};
    uint8_t d[8];
    int from = n_sent();
    (void)haac_can_trace_arm_pack(d, &m, sizeof d);
    rx(HAAC_CAN_TRACE_ARM_FRAME_ID, HAAC_CAN_TRACE_ARM_LENGTH, d);
    assert_true(last_ack(from, a));
    assert_int_equal(a->request, cmd + 2u);
    return a->result;
}

static void command(uint8_t cmd, uint32_t value)
{
    uint8_t d[6] = {cmd, 0u, (uint8_t)value, (uint8_t)(value >> 8), (uint8_t)(value >> 16), (uint8_t)(value >> 24)};
    rx(HAAC_CAN_COMMAND_FRAME_ID, 6u, d);
}

/* One lockstep step off the trajectory (the law has work to do). */
static void step(void)
{
    struct haac_can_sensor_j1_t m;
    uint8_t d[8];
    uint32_t j;
    for (j = 0u; j < 2u; j++) {
        m.q = (int32_t)(0.01 * 65536.0 * (j + 1u)) + (int32_t)seq * 3;
        m.qdot = 0;
        m.seq = seq;
        (void)haac_can_sensor_j1_pack(d, &m, sizeof d);
        rx(j == 0u ? HAAC_CAN_SENSOR_J1_FRAME_ID : HAAC_CAN_SENSOR_J2_FRAME_ID, 8u, d);
    }
    seq++;
    ticks(1);
}

static void boot(trace_pm_t *pm)
{
    drive_config_t cfg;
    drive_hal_t hal;

    hal_mem_can_init(&can, txq, MAX_TX);
    n_log = 0;
    memset(&tick, 0, sizeof tick);
    memset(&accel, 0, sizeof accel);
    memset(&power, 0, sizeof power);
    drive_config_default(&cfg, ctrl_backend_find("f32"));
    cfg.protocol = DRIVE_PROTOCOL_DBC;
    cfg.sync = DRIVE_SYNC_SENSOR;
    cfg.comm_timeout_wall_periods = 4000u;
    memset(&hal, 0, sizeof hal);
    hal.can = &can;
    hal.tick = &tick;
    hal.accel = &accel;
    hal.power = &power;
    hal.pm = pm;
    assert_int_equal(drive_init(&drv, &cfg, &hal), HAAC_OK);
    drain();
    seq = 0u;
}

static int setup(void **state)
{
    (void)state;
    memset(&pm_mem, 0x5A, sizeof pm_mem); /* power-on noise */
    boot(&pm_mem);
    return 0;
}

/* Read buffer whole by TraceRead windows, ticking; returns its size. */
static uint32_t read_all(uint8_t buffer, uint8_t frames, int *max_per_tick)
{
    uint32_t size = 0u;
    uint32_t off = 0u;
    *max_per_tick = 0;
    do {
        struct haac_can_trace_read_t m = {buffer, frames, off};
        struct haac_can_trace_ack_t a;
        uint8_t d[8];
        int from = n_sent();
        int got = 0;
        int guard = 0;
        (void)haac_can_trace_read_pack(d, &m, sizeof d);
        rx(HAAC_CAN_TRACE_READ_FRAME_ID, HAAC_CAN_TRACE_READ_LENGTH, d);
        assert_true(last_ack(from, &a));
        assert_int_equal(a.result, 0);
        size = a.value;
        while (got < frames && off + 7u * (uint32_t)got < size && guard++ < 1000) {
            int before = n_sent();
            int here = 0;
            int i;
            if (drv.state == DRIVE_RUN) {
                step();
            } else {
                ticks(1);
            }
            for (i = before; i < n_sent(); i++) {
                if (sent[i].id == HAAC_CAN_TRACE_DATA_FRAME_ID) {
                    assert_int_equal(sent[i].data[0], got);
                    memcpy(&buf[off + 7u * (uint32_t)got], &sent[i].data[1], 7u);
                    got++;
                    here++;
                }
            }
            if (here > *max_per_tick) {
                *max_per_tick = here;
            }
        }
        off += 7u * (uint32_t)got;
    } while (off < size);
    return size;
}

static uint32_t word(uint32_t i)
{
    return (uint32_t)buf[4 * i] | (uint32_t)buf[4 * i + 1] << 8 | (uint32_t)buf[4 * i + 2] << 16 |
           (uint32_t)buf[4 * i + 3] << 24;
}

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static int32_t tau1_raw(const uint8_t *p)
{
    uint32_t v = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16;
    return (int32_t)(v ^ 0x800000u) - 0x800000;
}

/* The capture equals the telemetry and torques of the same steps, to the bit. */
static void test_capture_equals_telemetry(void **state)
{
    struct haac_can_trace_ack_t a;
    uint32_t s1[64];
    int32_t tau[64];
    int n_s1 = 0, n_tau = 0;
    int from, i, per_tick;
    uint32_t size, hw, r, records;
    (void)state;
    assert_int_equal(channel(0u, SRC_S1), 0);
    assert_int_equal(channel(1u, SRC_TORQUE1), 0);
    assert_int_equal(channel(2u, HAAC_TRACE_SOURCE_K), 0);
    assert_int_equal(channel(3u, SRC_POS1), 0);
    assert_int_equal(trigger(TRACE_TRIG_IMMEDIATE, 0u, 0u, 0u), 0);
    command(5u, 1u); /* StartStream, every step */
    command(1u, 0u); /* Enable */
    assert_int_equal(drv.state, DRIVE_RUN);
    assert_int_equal(arm_cmd(1u, 4u, 0u, 0u, 1u, &a), 0);
    assert_int_equal(a.state, TRACE_ARMED);
    from = n_sent();
    for (i = 0; i < 40; i++) {
        step();
    }
    for (i = from; i < n_sent(); i++) {
        if (sent[i].id == HAAC_CAN_TELEM_S_FRAME_ID && n_s1 < 64) {
            s1[n_s1++] = le32(sent[i].data);
        } else if (sent[i].id == HAAC_CAN_TORQUE_FRAME_ID && n_tau < 64) {
            tau[n_tau++] = tau1_raw(sent[i].data);
        }
    }
    assert_int_equal(n_s1, 40);
    /* a readout while capturing is refused */
    {
        struct haac_can_trace_read_t m = {0u, 8u, 0u};
        uint8_t d[8];
        from = n_sent();
        (void)haac_can_trace_read_pack(d, &m, sizeof d);
        rx(HAAC_CAN_TRACE_READ_FRAME_ID, HAAC_CAN_TRACE_READ_LENGTH, d);
        assert_true(last_ack(from, &a));
        assert_int_equal(a.result, HAAC_ESTATE);
    }
    assert_int_equal(arm_cmd(2u, 0u, 0u, 0u, 0u, &a), 0); /* Stop: ended early, 40 records */
    assert_int_equal(a.state, TRACE_DONE);
    assert_int_equal(a.value, 40u);
    size = read_all(0u, 16u, &per_tick);
    hw = DRIVE_TRACE_HEADER_WORDS + 3u * 4u;
    records = word(3);
    assert_int_equal(word(0), DRIVE_TRACE_MAGIC);
    assert_int_equal((word(1) >> 8) & 0xFFu, 4u);
    assert_int_equal(records, 40u);
    assert_int_equal(size, 4u * (hw + 4u * records));
    assert_int_equal(word(4), 0u);    /* immediate, no pre part: the first record */
    assert_int_equal(word(6), 1250u); /* the period */
    assert_int_equal(word(DRIVE_TRACE_HEADER_WORDS), SRC_S1);
    assert_int_equal(word(DRIVE_TRACE_HEADER_WORDS + 3u), SRC_TORQUE1);
    assert_true(word(DRIVE_TRACE_HEADER_WORDS + 5u) == 0x3B800000u); /* 2^-8 as float32 */
    for (r = 0u; r < records; r++) {
        assert_int_equal(word(hw + 4u * r), s1[r]);
        assert_int_equal((int32_t)word(hw + 4u * r + 1u), tau[r]);
        assert_int_equal(word(hw + 4u * r + 2u), r);
    }
    assert_true(word(hw + 3u) != 0u); /* the position actual is live in the DBC protocol */
    assert_true(per_tick <= (int)DRIVE_TRACE_FRAMES_RUN);
    assert_int_equal(drv.stats.tx_torque_dropped, 0u);
}

/* The readout in IDLE goes faster, and in RUN each step's torque still comes. */
static void test_readout_during_run_loses_no_torque(void **state)
{
    struct haac_can_trace_ack_t a;
    int per_tick, i, torques = 0, from;
    uint32_t steps0;
    (void)state;
    assert_int_equal(channel(0u, SRC_S1), 0);
    command(1u, 0u);
    assert_int_equal(arm_cmd(1u, 1u, 0u, 0u, 1u, &a), 0);
    for (i = 0; i < 30; i++) {
        step();
    }
    assert_int_equal(arm_cmd(2u, 0u, 0u, 0u, 0u, &a), 0);
    steps0 = drv.stats.steps;
    from = n_sent();
    (void)read_all(0u, 255u, &per_tick); /* steps while it reads */
    for (i = from; i < n_sent(); i++) {
        torques += sent[i].id == HAAC_CAN_TORQUE_FRAME_ID;
    }
    assert_true(drv.stats.steps - steps0 > 10u);
    assert_int_equal(torques, (int)(drv.stats.steps - steps0));
    assert_int_equal(drv.stats.tx_torque_dropped, 0u);
    assert_int_equal(per_tick, (int)DRIVE_TRACE_FRAMES_RUN);
    command(2u, 0u); /* Disable */
    (void)read_all(0u, 255u, &per_tick);
    assert_int_equal(per_tick, (int)DRIVE_TRACE_FRAMES_IDLE);
}

static void test_refusals(void **state)
{
    struct haac_can_trace_ack_t a;
    (void)state;
    assert_int_equal(channel(0u, 0x7777u), HAAC_EINVAL);        /* no such source */
    assert_int_equal(channel(0u, 0x100800u), HAAC_EUNSUPPORTED); /* 0x1008: a string */
    assert_int_equal(channel(8u, SRC_S1), HAAC_EINVAL);          /* slot 8 */
    assert_int_equal(channel(0u, SRC_S1), 0);
    assert_int_equal(arm_cmd(1u, 9u, 0u, 0u, 1u, &a), HAAC_EINVAL); /* too many channels */
    assert_int_equal(arm_cmd(1u, 2u, 0u, 0u, 1u, &a), HAAC_EINVAL); /* slot 1 has no source */
    assert_int_equal(trigger(TRACE_TRIG_EDGE, 3u, 0u, 0u), 0);
    assert_int_equal(arm_cmd(1u, 1u, 0u, 0u, 1u, &a), HAAC_EINVAL); /* a trigger on a missing channel */
    assert_int_equal(trigger(TRACE_TRIG_IMMEDIATE, 0u, 0u, 0u), 0);
    assert_int_equal(arm_cmd(1u, 1u, 0u, 0u, 0u, &a), HAAC_ERANGE); /* decimation 0 */
    assert_int_equal(arm_cmd(1u, 1u, 0u, 0u, 1u, &a), 0);
    assert_int_equal(channel(0u, SRC_TORQUE1), HAAC_ESTATE); /* not while capturing */
    assert_int_equal(arm_cmd(1u, 1u, 0u, 0u, 1u, &a), HAAC_ESTATE);
    assert_true(drv.stats.rx_rejected >= 8u);
}

/* A fault freezes the record; after a reset the drive announces it and
 * gives the last periods, which are the torques it sent. */
static void test_post_mortem_after_a_fault(void **state)
{
    struct haac_can_trace_ack_t a;
    int32_t tau[HAAC_TRACE_PM_SLOTS + 100];
    int n_tau = 0, from, i, per_tick;
    uint32_t n, r, hw, k_last;
    (void)state;
    command(1u, 0u);
    from = n_sent();
    for (i = 0; i < (int)HAAC_TRACE_PM_SLOTS + 50; i++) {
        step();
    }
    for (i = from; i < n_sent(); i++) {
        if (sent[i].id == HAAC_CAN_TORQUE_FRAME_ID) {
            tau[n_tau++] = tau1_raw(sent[i].data);
        }
    }
    k_last = drv.k - 1u;
    ticks(4001); /* no sensor set: the watchdog's fault */
    assert_int_equal(drv.state, DRIVE_FAULT);
    boot(&pm_mem); /* a reset: the record survives */
    from = 0;
    assert_int_equal(sent[0].id, HAAC_CAN_BOOT_INFO_FRAME_ID);
    assert_int_equal(sent[1].id, HAAC_CAN_TRACE_ACK_FRAME_ID); /* announced right after BootInfo */
    assert_true(last_ack(from, &a));
    assert_int_equal(a.request, 8u);
    assert_int_equal(a.post_mortem, DRIVE_FAULT_COMM_TIMEOUT);
    assert_int_equal(a.value, HAAC_TRACE_PM_SLOTS);
    (void)read_all(1u, 64u, &per_tick);
    n = word(3);
    hw = DRIVE_TRACE_HEADER_WORDS + 3u * TRACE_PM_CHANNELS;
    assert_int_equal(n, HAAC_TRACE_PM_SLOTS);
    assert_int_equal(word(4), n - 1u); /* the last period is the trigger's */
    assert_int_equal(word(5) >> 24, DRIVE_FAULT_COMM_TIMEOUT);
    for (r = 0u; r < n; r++) {
        assert_int_equal(word(hw + TRACE_PM_CHANNELS * r), k_last - (n - 1u) + r);           /* k */
        assert_int_equal((int32_t)word(hw + TRACE_PM_CHANNELS * r + 1u + 2u * HAAC_MAX_JOINTS),
                         tau[n_tau - (int)n + (int)r]);                                       /* torque 1 */
    }
    /* held until cleared: a new run does not overwrite it */
    command(3u, 0u); /* ClearFault: nothing latched after a reset; ok anyway */
    command(1u, 0u);
    for (i = 0; i < 5; i++) {
        step();
    }
    assert_int_equal(drive_trace_pm_reason(&drv, NULL), DRIVE_FAULT_COMM_TIMEOUT);
    assert_int_equal(arm_cmd(4u, 0u, 0u, 0u, 0u, &a), 0); /* ClearPostMortem */
    assert_int_equal(a.post_mortem, 0u);
}

/* A run that ends in a reset without a fault (the watchdog's): the port's
 * boot fault claims the record; any other reset discards it at the first step. */
static void test_post_mortem_claimed_by_the_watchdog_boot_fault(void **state)
{
    struct haac_can_trace_ack_t a;
    uint32_t periods = 0u;
    int i;
    (void)state;
    command(1u, 0u);
    for (i = 0; i < (int)HAAC_TRACE_PM_SLOTS + 50; i++) {
        step();
    }
    boot(&pm_mem); /* the watchdog reset: no fault was raised */
    assert_int_equal(drive_trace_pm_reason(&drv, NULL), 0u);
    drive_fault(&drv, DRIVE_FAULT_WATCHDOG, 1); /* as the MCU's main.c latches it */
    drain();
    assert_int_equal(drive_trace_pm_reason(&drv, &periods), DRIVE_FAULT_WATCHDOG);
    assert_int_equal(periods, HAAC_TRACE_PM_SLOTS);
    assert_true(last_ack(0, &a));
    assert_int_equal(a.request, 8u);
    assert_int_equal(a.post_mortem, DRIVE_FAULT_WATCHDOG);
    /* a plain reset after a run: nothing held, and the first step starts anew */
    assert_int_equal(arm_cmd(4u, 0u, 0u, 0u, 0u, &a), 0);
    command(3u, 0u);
    command(1u, 0u);
    for (i = 0; i < 50; i++) {
        step();
    }
    boot(&pm_mem);
    command(1u, 0u);
    step();
    drive_fault(&drv, DRIVE_FAULT_WATCHDOG, 1); /* too late: the record was restarted */
    assert_int_equal(drive_trace_pm_reason(&drv, &periods), DRIVE_FAULT_WATCHDOG);
    assert_int_equal(periods, 1u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_capture_equals_telemetry, setup),
        cmocka_unit_test_setup(test_readout_during_run_loses_no_torque, setup),
        cmocka_unit_test_setup(test_refusals, setup),
        cmocka_unit_test_setup(test_post_mortem_after_a_fault, setup),
        cmocka_unit_test_setup(test_post_mortem_claimed_by_the_watchdog_boot_fault, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
