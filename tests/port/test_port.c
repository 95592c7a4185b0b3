/*
 * test_port.c - the drive image on the modelled MCU (cmocka): one test per
 * scenario of docs/port-bench.md, each also a row of scenarios.json
 * (name, expected, observed, pass), plus the model and table tests.
 *
 * Every scenario boots the real image (startup, main, the drivers, the
 * drive application, the control core) from Reset_Handler on a fresh world:
 * the CAN bus with the host node (the plant, the protocol's commands) and,
 * where a scenario says so, a node that loads the bus.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <sys/resource.h>
#include <cmocka.h>
#include "bench.h"
#include "bench_config.h"
#include "models.h"
#include "canbus.h"
#include "nodes.h"
#include "gen/haac_can.h"
#include "gen/haac_layout.h"
#include "drive.h"
#include "hal_tick.h"
#include "tim.h"
#include "flash_nvm.h"
#include "flash_layout.h"
#include "store.h"
#include "update.h"
#include "image.h"
#include "boot.h"
#include "flash_slot.h"
#include "cortex_m.h"
#include "trace.h"
#include "drive_trace.h"
#include "gen/haac_trace.h"
#include "arm2_plant.h"

#ifndef STM32_CHIP
#error "define STM32_CHIP"
#endif

#define PERIOD_NS BENCH_US(1250)
/* update-power-cut-every-operation: every n-th data word cut, as mk/port.mk's default (PORT_CUT_STRIDE overrides; 1: all) */
#define PORT_CUT_STRIDE_DEFAULT 1u
#define CMD_ENABLE 1u
#define CMD_DISABLE 2u
#define CMD_CLEAR_FAULT 3u
#define CMD_START_STREAM 5u
#define CMD_START_ACCEL 7u
#define STATE_IDLE 1
#define STATE_RUN 2
#define STATE_FAULT 3

static host_node_t host;
static load_node_t load;
static rx_log_t host_log[400000];
static char observed[1024];

/* ------------------------------------------------------------ helpers */

static void run_for(bench_ns_t dt) { bench_run_until(bench_now() + dt); }

/* A fresh world: the bus with the drive, the host and (share > 0) a load
 * node, the board's oscillators, then power on. */
static void world(double load_share, const rcc_world_t *rw)
{
    static const rcc_world_t nominal = {1, 20e-6, 0.0, 32000.0};

    bench_new_world();
    canbus_reset();
    rcc_set_world(rw != NULL ? rw : &nominal);
    canbus_attach(bxcan_node());
    host_init(&host, host_log, sizeof host_log / sizeof host_log[0]);
    if (load_share > 0.0) {
        /* another joint's traffic: one id above the drive's Torque, one
         * between its telemetry and its accelerometer frames */
        load_init(&load, load_share, 0x105u, 0x12Au);
    }
    bench_power_on();
}

static int frame_state(const can_frame_t *f)
{
    switch (f->id) {
    case HAAC_CAN_HEARTBEAT_FRAME_ID: return f->data[0];
    case HAAC_CAN_TORQUE_FRAME_ID: return f->data[7] & 3u;
    case HAAC_CAN_DRIVE_FAULT_FRAME_ID: return f->data[1];
    default: return -1;
    }
}

static int last_heartbeat_state(void)
{
    const rx_log_t *r = host_last(&host, HAAC_CAN_HEARTBEAT_FRAME_ID);
    return r != NULL ? r->f.data[0] : -1;
}

static int last_heartbeat_fault(void)
{
    const rx_log_t *r = host_last(&host, HAAC_CAN_HEARTBEAT_FRAME_ID);
    return r != NULL ? r->f.data[1] : -1;
}

/* Run until the drive's heartbeat says `state` (or the timeout passes). */
static int wait_state(int state, bench_ns_t timeout)
{
    bench_ns_t end = bench_now() + timeout;

    while (bench_now() < end) {
        run_for(BENCH_MS(5));
        if (last_heartbeat_state() == state) {
            return 1;
        }
    }
    return 0;
}

/* The last value of `key` in the status lines the image printed. */
static long status_value(const char *key)
{
    const char *c = bench_console();
    const char *line = NULL;
    const char *p;
    char pat[64];

    for (p = strstr(c, "status:"); p != NULL; p = strstr(p + 1, "status:")) {
        line = p;
    }
    if (line == NULL) {
        return -1;
    }
    snprintf(pat, sizeof pat, " %s ", key);
    p = strstr(line, pat);
    return p != NULL ? strtol(p + strlen(pat), NULL, 10) : -1;
}

/* When the host starts its sensor stream: the drive's heartbeat goes out at
 * its tick, so half a period after a heartbeat's arrival the sets arrive
 * well between two ticks (the host's own clock then drifts against the
 * drive's crystal, as a real host's would). */
static bench_ns_t stream_phase(void)
{
    const rx_log_t *hb = host_last(&host, HAAC_CAN_HEARTBEAT_FRAME_ID);
    bench_ns_t t = hb != NULL ? hb->t + PERIOD_NS / 2u : bench_now();

    while (t < bench_now() + BENCH_US(200)) {
        t += PERIOD_NS;
    }
    return t;
}

/* Enable the drive with sensors streaming (telemetry every `decimation`
 * steps, 0: none); returns when the first RUN torque arrived. */
static int start_run(uint32_t decimation)
{
    if (decimation > 0u) {
        host_command(&host, CMD_START_STREAM, 0u, decimation);
    }
    host_command(&host, CMD_ENABLE, 0u, 0u);
    host_stream(&host, stream_phase(), PERIOD_NS);
    run_for(BENCH_MS(20));
    return host.torque_run > 0u;
}

static void finish(const char *name, const char *expected, int pass)
{
    if (bench_violations() != 0u) {
        size_t n = strlen(observed);
        snprintf(observed + n, sizeof observed - n, "; bench violations: %s", bench_violation_text());
        pass = 0;
    }
    bench_result(name, expected, observed, pass);
    bench_config_edit(NULL);
    bench_set_idle_hook(NULL, NULL);
    canbus_set_corrupt(NULL, NULL);
    assert_true(pass);
}

/* -------------------------------------------- telemetry and torque loss */

static void telemetry_run(const char *name, uint32_t decimation)
{
    uint32_t torque0;
    long steps;
    long dropped;
    double busload;
    bench_ns_t t0;
    int ok;

    world(0.30, NULL);
    ok = wait_state(STATE_IDLE, BENCH_MS(500)) && start_run(decimation);
    torque0 = host.torque_run;
    t0 = bench_now();
    run_for(BENCH_S(10));
    busload = canbus_load(t0, bench_now());
    host_stop(&host);
    host_command(&host, CMD_DISABLE, 0u, 0u);
    run_for(BENCH_MS(1200)); /* one status line after the run */
    steps = status_value("steps");
    dropped = status_value("dropped");
    snprintf(observed, sizeof observed,
             "%ld torque frames lost of %ld steps (%u torque frames in RUN received); frames dropped by the "
             "drive %ld; bus load %.0f %% (load node offered 30 %%, sent %u of %u); faults %u",
             steps - (long)host.torque_run, steps, host.torque_run, dropped, busload * 100.0, load.sent,
             load.offered, host_count(&host, HAAC_CAN_DRIVE_FAULT_FRAME_ID, 0, bench_now()));
    (void)torque0;
    finish(name, "0 torque frames lost in 10 s of case 3 at 800 Hz (telemetry at the stated rate, 30 % of the "
                 "bus taken by another node); the drive stays in RUN",
           ok && steps >= 7900 && steps == (long)host.torque_run &&
               host_count(&host, HAAC_CAN_DRIVE_FAULT_FRAME_ID, 0, bench_now()) == 0u);
}

static void test_telemetry_800hz(void **state)
{
    (void)state;
    telemetry_run("telemetry-800hz-no-torque-loss", 1u);
}

static void test_telemetry_100hz(void **state)
{
    (void)state;
    telemetry_run("telemetry-100hz-no-torque-loss", 8u);
}

/* ------------------------------------------------------------ bus-off */

static bench_ns_t corrupt_from, corrupt_to;

static int corrupt_drive(const can_node_t *tx, const can_frame_t *f, void *ctx)
{
    (void)f;
    (void)ctx;
    return tx == bxcan_node() && bench_now() >= corrupt_from && bench_now() < corrupt_to;
}

static void test_bus_off(void **state)
{
    uint32_t i;
    uint32_t stale = 0;
    uint32_t zero_fault = 0;
    uint32_t hb_after = 0;
    uint32_t health = 0;
    uint32_t health_busoff = 0;
    uint32_t tx_drops = 0;
    uint32_t torque_drops = 0;
    int gate_high = 0;
    int ok;
    bench_ns_t t_off;
    const pin_change_t *h;
    uint32_t nh;
    uint32_t run_again;
    int hb_state;
    int hb_fault;

    (void)state;
    world(0.20, NULL);
    ok = wait_state(STATE_IDLE, BENCH_MS(500)) && start_run(8u);
    run_for(BENCH_MS(500));
    /* the drive's transmitter is disturbed for 10 ms: every frame it sends
     * ends in an error (TEC +8 each): bus-off after 32 */
    corrupt_from = bench_now();
    corrupt_to = corrupt_from + BENCH_MS(10);
    canbus_set_corrupt(corrupt_drive, NULL);
    t_off = corrupt_from;
    run_for(BENCH_MS(500));
    for (i = 0; i < host.log_n; i++) {
        const rx_log_t *r = &host.log[i];
        if (r->t < t_off) {
            continue;
        }
        if (r->f.id == HAAC_CAN_TORQUE_FRAME_ID && frame_state(&r->f) == STATE_RUN) {
            stale++; /* sent after the disturbance began: computed before, or from stale sensors */
        }
        if (r->f.id == HAAC_CAN_TORQUE_FRAME_ID && frame_state(&r->f) == STATE_FAULT &&
            (r->f.data[0] | r->f.data[1] | r->f.data[2] | r->f.data[3] | r->f.data[4] | r->f.data[5]) == 0u) {
            zero_fault++;
        }
        if (r->f.id == HAAC_CAN_HEARTBEAT_FRAME_ID) {
            hb_after++;
        }
#ifdef HAAC_CAN_DRIVE_HEALTH_FRAME_ID
        if (r->f.id == HAAC_CAN_DRIVE_HEALTH_FRAME_ID) {
            struct haac_can_drive_health_t m;
            health++;
            if (haac_can_drive_health_unpack(&m, r->f.data, 8u) == 0 && m.bus_off_count > 0u) {
                health_busoff++;
                tx_drops = m.tx_drops;
                torque_drops = m.torque_drops;
            }
        }
#endif
    }
    nh = gpio_en_gate_history(&h);
    for (i = 0; i < nh; i++) {
        if (h[i].t > t_off && h[i].level) gate_high = 1;
    }
    if (gpio_pin_level(GPIO_B, 12u)) gate_high = 1;
    hb_state = last_heartbeat_state();
    hb_fault = last_heartbeat_fault();
    /* recovery by the rule: ClearFault, then Enable runs again */
    host_stop(&host);
    host_command(&host, CMD_CLEAR_FAULT, 0u, 0u);
    run_for(BENCH_MS(50));
    host_reset_plant(&host); /* the arm brought back to its start */
    run_again = host.torque_run;
    ok = ok && start_run(0u);
    run_for(BENCH_MS(100));
    run_again = host.torque_run - run_again;
    snprintf(observed, sizeof observed,
             "bus-off events %u; after the disturbance: %u RUN torque frames, %u zero torque frames in FAULT, "
             "%u heartbeats, %u health frames (%u reporting bus-off; TxDrops %u, TorqueDrops %u), heartbeat state "
             "%d fault %d, EN_GATE high after bus-off: %s; after ClearFault + Enable: %u RUN torques",
             bxcan_node()->bus_off_events, stale, zero_fault, hb_after, health, health_busoff, tx_drops,
             torque_drops, hb_state, hb_fault,
             gate_high ? "yes" : "no", run_again);
    finish("bus-off-recovery",
           "bus-off reported (health frame BusOffCount, FAULT CanTx); automatic recovery after 128 x 11 "
           "recessive bits; no RUN torque after the bus-off began, the frames lost in it reported (TxDrops, "
           "TorqueDrops), zero torque repeated in FAULT, EN_GATE low; ClearFault + Enable runs again",
           ok && bxcan_node()->bus_off_events >= 1u && stale == 0u && zero_fault >= 3u && health_busoff >= 1u &&
               torque_drops >= 1u && tx_drops >= torque_drops &&
               hb_state == STATE_FAULT && hb_fault == 5 && !gate_high && run_again > 50u);
}

/* ------------------------------------------------------------ HSE absent */

static void test_hse_absent(void **state)
{
    static const rcc_world_t no_crystal = {0, 0.0, 0.02, 32000.0}; /* HSI 2 % fast (warm cabinet) */
    uint32_t err0;
    const char *can_line;
    char line[160] = "";

    (void)state;
    world(0.20, &no_crystal);
    err0 = canbus_error_frames();
    run_for(BENCH_S(1));
    can_line = strstr(bench_console(), "can: ");
    if (can_line != NULL) {
        size_t n = strcspn(can_line, "\r\n");
        snprintf(line, sizeof line, "%.*s", (int)(n < 150u ? n : 150u), can_line);
    }
    snprintf(observed, sizeof observed,
             "drive sent %u frames, acknowledged %u, sent %u error flags; error frames on the bus %u; other "
             "nodes' TEC %u/%u; console: \"%s\"",
             bxcan_frames_sent(), bxcan_acks(), bxcan_node()->error_flags_sent, canbus_error_frames() - err0,
             host.node.tec, load.node.tec, line);
    finish("hse-absent-stays-off-bus",
           "without the crystal the drive stays off the bus (no frame, no ACK, no error frame) and its console "
           "says why",
           bxcan_frames_sent() == 0u && bxcan_acks() == 0u && bxcan_node()->error_flags_sent == 0u &&
               canbus_error_frames() == err0 && strstr(line, "HSI") != NULL);
}

/* --------------------------------------------------- rejected configuration */

static void bad_period(drive_config_t *cfg) { cfg->params.period_us = 99u; }

static void test_config_fault(void **state)
{
    uint32_t hb;
    uint32_t faults;
    int fault_code;
    const rx_log_t *df;

    (void)state;
    bench_config_edit(bad_period);
    world(0.0, NULL);
    run_for(BENCH_S(2));
    hb = host_count(&host, HAAC_CAN_HEARTBEAT_FRAME_ID, 0, bench_now());
    faults = host_count(&host, HAAC_CAN_DRIVE_FAULT_FRAME_ID, 0, bench_now());
    df = host_last(&host, HAAC_CAN_DRIVE_FAULT_FRAME_ID);
    fault_code = df != NULL ? df->f.data[0] : -1;
    snprintf(observed, sizeof observed,
             "in 2 s: %u watchdog resets, %u heartbeats (last state %d), %u DriveFault frames (code %d)",
             bench_reset_count(BENCH_RESET_WATCHDOG), hb, last_heartbeat_state(), faults, fault_code);
    finish("config-fault-no-reset-loop",
           "a rejected configuration: FAULT(Config), no watchdog reset, heartbeat every 100 ms with DriveFault "
           "repeated",
           bench_reset_count(BENCH_RESET_WATCHDOG) == 0u && hb >= 15u && last_heartbeat_state() == STATE_FAULT &&
               fault_code == 6 && faults >= 15u);
}

/* ---------------------------------------------------- SPI read failure */

static uint32_t batches_between(bench_ns_t a, bench_ns_t b)
{
    return host_count(&host, HAAC_CAN_ACCEL_BATCH_FRAME_ID, a, b);
}

/* AccelBatch raw value (62.5 ug) of a sensor sample (3.9 mg LSB), as the
 * drive converts it (x 15625 / 4 ug, then round(ug / 62.5)). */
static int16_t batch_raw(int16_t x)
{
    int32_t ug = (int32_t)x * 15625 / 4;
    return (int16_t)((ug * 2 + (ug >= 0 ? 62 : -62)) / 125);
}

/* AccelBatch samples since `from` that the sensor never produced. */
static uint32_t wrong_samples(bench_ns_t from)
{
    static uint8_t valid[65536];
    uint32_t i;
    uint32_t k;
    uint32_t wrong = 0;

    memset(valid, 0, sizeof valid);
    for (k = 0; k < adxl_samples_produced(); k++) {
        valid[(uint16_t)batch_raw(adxl_sample_x(k))] = 1;
    }
    for (i = 0; i < host.log_n; i++) {
        const rx_log_t *r = &host.log[i];
        struct haac_can_accel_batch_t m;
        uint32_t j;
        if (r->t < from || r->f.id != HAAC_CAN_ACCEL_BATCH_FRAME_ID ||
            haac_can_accel_batch_unpack(&m, r->f.data, 8u) != 0) {
            continue;
        }
        for (j = 0; j < 3u; j++) {
            int16_t raw = j == 0u ? m.s0 : (j == 1u ? m.s1 : m.s2);
            if (raw != INT16_MIN && !valid[(uint16_t)raw]) {
                wrong++;
            }
        }
    }
    return wrong;
}

static void test_spi_failure(void **state)
{
    bench_ns_t t1;
    bench_ns_t t2;
    uint32_t before;
    uint32_t after1;
    uint32_t after2;
    uint32_t wrong;

    (void)state;
    world(0.0, NULL);
    (void)wait_state(STATE_IDLE, BENCH_MS(500));
    host_command(&host, CMD_START_ACCEL, 0u, 0u);
    run_for(BENCH_MS(500));
    before = batches_between(bench_now() - BENCH_MS(250), bench_now());
    /* failure 1: the serial clock stalls for 200 us from a data ready on,
     * so the read fails at its address byte, before any data was read */
    t1 = bench_now() + BENCH_MS(1);
    adxl_set_next_sample(t1);
    spi_stall(t1, BENCH_US(200));
    run_for(BENCH_MS(500));
    after1 = batches_between(bench_now() - BENCH_MS(250), bench_now());
    /* failure 2: the stall hits the middle of a read */
    t2 = bench_now() + BENCH_MS(1);
    adxl_set_next_sample(t2);
    spi_stall(t2 + BENCH_US(8), BENCH_US(200));
    run_for(BENCH_MS(500));
    after2 = batches_between(bench_now() - BENCH_MS(250), bench_now());
    wrong = wrong_samples(t2 + BENCH_MS(10));
    snprintf(observed, sizeof observed,
             "AccelBatch frames per 250 ms: %u before; %u after a read failed at its address byte; %u after one "
             "failed in the middle; samples that differ from the sensor's after both: %u; sensor produced %u",
             before, after1, after2, wrong, adxl_samples_produced());
    finish("spi-read-failure-recovers",
           "after a failed SPI read (at its first byte, or in the middle) the stream goes on, about 67 batches per "
           "250 ms, with the sensor's values",
           before >= 60u && after1 >= 60u && after2 >= 60u && wrong == 0u);
}

/* ------------------------------------------------- START_ACCEL while sampling */

static void test_spi_start_while_sampling(void **state)
{
    uint32_t attempt;
    uint32_t acks_ok = 0;
    uint32_t acks_err = 0;
    uint32_t misconfigured = 0;
    uint32_t corrupted0;
    uint32_t after;
    uint32_t wrong;
    bench_ns_t t0;

    (void)state;
    world(0.0, NULL);
    (void)wait_state(STATE_IDLE, BENCH_MS(500));
    host_command(&host, CMD_START_ACCEL, 0u, 0u);
    run_for(BENCH_MS(100));
    corrupted0 = adxl_corrupted_transfers();
    t0 = bench_now();
    for (attempt = 0; attempt < 250u; attempt++) {
        uint32_t acks0 = host_count(&host, HAAC_CAN_ACK_FRAME_ID, 0, bench_now());
        const rx_log_t *ack;
        /* move the sensor's data ready against the drive's tick: 5 us steps
         * over one 1250 us period */
        adxl_set_next_sample(bench_now() + BENCH_US(5) * attempt);
        host_command(&host, CMD_START_ACCEL, 0u, 0u);
        run_for(BENCH_MS(10));
        ack = host_last(&host, HAAC_CAN_ACK_FRAME_ID);
        if (host_count(&host, HAAC_CAN_ACK_FRAME_ID, 0, bench_now()) > acks0 && ack != NULL &&
            ack->f.data[0] == CMD_START_ACCEL) {
            if (ack->f.data[1] == 0u) {
                acks_ok++;
                if (!(adxl_reg(0x2Cu) == 0x0Du && adxl_reg(0x31u) == 0x0Bu && adxl_reg(0x2Eu) == 0x80u &&
                      adxl_reg(0x2Fu) == 0x00u && adxl_reg(0x38u) == 0x00u && adxl_reg(0x2Du) == 0x08u)) {
                    misconfigured++;
                }
            } else {
                acks_err++;
            }
        }
    }
    run_for(BENCH_MS(300));
    after = batches_between(bench_now() - BENCH_MS(250), bench_now());
    wrong = wrong_samples(t0);
    snprintf(observed, sizeof observed,
             "250 START_ACCEL while sampling, the sensor's data ready at 250 phases of the tick: %u acked OK (%u "
             "of them with the sensor misconfigured), %u refused; transfers the sensor saw corrupted: %u; samples "
             "sent that the sensor did not produce: %u; stream afterwards %u batches per 250 ms",
             acks_ok, misconfigured, acks_err, adxl_corrupted_transfers() - corrupted0, wrong, after);
    finish("spi-start-while-sampling",
           "every START_ACCEL while sampling acked OK with the sensor configured; no transfer corrupted by the "
           "data-ready interrupt, no invented sample; the stream goes on",
           acks_ok == 250u && misconfigured == 0u && adxl_corrupted_transfers() == corrupted0 && wrong == 0u &&
               after >= 60u);
}

/* ------------------------------------------------ watchdog reset reported */

static void test_watchdog_reset(void **state)
{
    bench_ns_t t_stop;
    double wdg_ms;
    uint32_t df_wdg = 0;
    uint32_t i;
    int st_after_reset;
    int fault_after_reset;
    int st_after_pin;
    int fault_after_pin;
    int st_cleared;
    int st_after_pin2;

    (void)state;
    world(0.0, NULL);
    (void)wait_state(STATE_IDLE, BENCH_MS(500));
    t_stop = bench_now();
    tim_freeze(TIM_2, 1); /* the control tick stops: nothing kicks the watchdog */
    run_for(BENCH_MS(600));
    /* the last kick came at most one tick before the stop: 100 ms at the nominal LSI */
    wdg_ms = (double)(bench_last_reset_ns() - t_stop) / 1e6;
    for (i = 0; i < host.log_n; i++) {
        if (host.log[i].t > t_stop && host.log[i].f.id == HAAC_CAN_DRIVE_FAULT_FRAME_ID &&
            host.log[i].f.data[0] == 8u) {
            df_wdg++;
        }
    }
    st_after_reset = last_heartbeat_state();
    fault_after_reset = last_heartbeat_fault();
    /* the record survives a further reset until the host clears it */
    bench_reset(BENCH_RESET_PIN);
    run_for(BENCH_MS(400));
    st_after_pin = last_heartbeat_state();
    fault_after_pin = last_heartbeat_fault();
    host_command(&host, CMD_CLEAR_FAULT, 0u, 0u);
    run_for(BENCH_MS(300));
    st_cleared = last_heartbeat_state();
    bench_reset(BENCH_RESET_PIN);
    run_for(BENCH_MS(400));
    st_after_pin2 = last_heartbeat_state();
    snprintf(observed, sizeof observed,
             "watchdog resets %u, %.2f ms after the tick stopped (timeout 100 ms, LSI 32 kHz); after it: heartbeat "
             "state %d fault %d, %u DriveFault(Watchdog); after a further pin reset: state %d fault %d; after "
             "ClearFault: state %d; after another reset: state %d",
             bench_reset_count(BENCH_RESET_WATCHDOG), wdg_ms, st_after_reset, fault_after_reset, df_wdg, st_after_pin,
             fault_after_pin, st_cleared, st_after_pin2);
    finish("reset-cause-reported-after-watchdog",
           "the IWDG resets 100 ms (less one tick) after the tick stops; the drive boots into a latched "
           "FAULT(Watchdog), reported on the bus, kept over further resets until ClearFault",
           bench_reset_count(BENCH_RESET_WATCHDOG) == 1u && wdg_ms > 95.0 && wdg_ms <= 100.5 && st_after_reset == STATE_FAULT && fault_after_reset == 8 &&
               df_wdg >= 1u && st_after_pin == STATE_FAULT && fault_after_pin == 8 && st_cleared == STATE_IDLE &&
               st_after_pin2 == STATE_IDLE);
}

/* ------------------------------------------------------- tick wrap */

static int wrap_done;
static uint32_t wrap_backward;
static int64_t wrap_worst;
static uint32_t wrap_reads;

/* In the main context: around 200 wraps of TIM5, each approached at another
 * phase (2 CPU cycles apart), read the time base as main would. */
static void wrap_hook(void *ctx)
{
    uint32_t phase;

    (void)ctx;
    if (wrap_done) {
        return;
    }
    wrap_done = 1;
    for (phase = 0; phase < 200u; phase++) {
        uint64_t prev;
        uint32_t i;
        tim_set_counter(TIM_5, 0xFFFFFFFFu - 2u);
        bench_cpu_cycles(2u * phase);
        prev = hal_tick_now_us(&port_tick);
        for (i = 0; i < 60u; i++) {
            uint64_t t = hal_tick_now_us(&port_tick);
            wrap_reads++;
            if (t < prev) {
                wrap_backward++;
                if ((int64_t)(t - prev) < wrap_worst) wrap_worst = (int64_t)(t - prev);
            }
            prev = t;
        }
    }
}

static void test_tick_wrap(void **state)
{
    (void)state;
    world(0.0, NULL);
    (void)wait_state(STATE_IDLE, BENCH_MS(500));
    wrap_done = 0;
    wrap_backward = 0;
    wrap_worst = 0;
    wrap_reads = 0;
    bench_set_idle_hook(wrap_hook, NULL);
    run_for(BENCH_MS(50));
    snprintf(observed, sizeof observed,
             "%u reads of hal_tick_now_us across 200 wraps of TIM5 at 200 phases: %u went backwards (worst %lld us)",
             wrap_reads, wrap_backward, (long long)wrap_worst);
    finish("tick-wrap-monotonic", "hal_tick_now_us never goes backwards across the 32-bit wrap",
           wrap_done && wrap_reads == 200u * 60u && wrap_backward == 0u);
}

/* ------------------------------------------------ zero torque in FAULT */

static void test_fault_zero_torque(void **state)
{
    bench_ns_t t_stop;
    uint32_t zero = 0;
    uint32_t i;

    (void)state;
    world(0.0, NULL);
    (void)wait_state(STATE_IDLE, BENCH_MS(500));
    (void)start_run(8u);
    run_for(BENCH_MS(200));
    host_stop(&host); /* the sensors stop: FAULT(CommTimeout) */
    t_stop = bench_now();
    run_for(BENCH_S(1));
    for (i = 0; i < host.log_n; i++) {
        const rx_log_t *r = &host.log[i];
        if (r->t > t_stop && r->f.id == HAAC_CAN_TORQUE_FRAME_ID && frame_state(&r->f) == STATE_FAULT &&
            (r->f.data[0] | r->f.data[1] | r->f.data[2] | r->f.data[3] | r->f.data[4] | r->f.data[5]) == 0u) {
            zero++;
        }
    }
    snprintf(observed, sizeof observed, "zero-torque frames in FAULT in the second after the fault: %u (heartbeat state %d)",
             zero, last_heartbeat_state());
    finish("fault-zero-torque-repeated", "the zero torque is repeated with every heartbeat (10 per second) while in FAULT",
           zero >= 10u && last_heartbeat_state() == STATE_FAULT);
}

/* ------------------------------------------------- CAN init timeout */

static void test_can_init_timeout(void **state)
{
    const char *c;
    char line[160] = "";

    (void)state;
    bench_new_world();
    canbus_reset();
    rcc_set_world(&(rcc_world_t){1, 20e-6, 0.0, 32000.0});
    canbus_attach(bxcan_node());
    host_init(&host, host_log, sizeof host_log / sizeof host_log[0]);
    load_init(&load, 0.20, 0x105u, 0x12Au);
    canbus_stuck_dominant(bench_now(), BENCH_MS(60)); /* the bus held dominant while the drive boots */
    bench_power_on();
    run_for(BENCH_S(1));
    c = strstr(bench_console(), "can: ");
    if (c != NULL) {
        size_t n = strcspn(c, "\r\n");
        snprintf(line, sizeof line, "%.*s", (int)(n < 150u ? n : 150u), c);
    }
    snprintf(observed, sizeof observed,
             "the controller joined the bus: %s; frames it acknowledged after the bus recovered: %u; console: \"%s\"",
             bxcan_joined_ns() != 0u ? "yes" : "no", bxcan_acks(), line);
    finish("can-init-timeout-safe",
           "after the initialisation timeout the controller stays in initialisation: it never joins the bus and "
           "acknowledges nothing",
           bxcan_joined_ns() == 0u && bxcan_acks() == 0u && strstr(line, "ETIMEOUT") != NULL);
}

/* ------------------------------------------------- EN_GATE follows state */

static void test_en_gate(void **state)
{
    uint32_t i;
    uint32_t checked = 0;
    uint32_t wrong = 0;
    const pin_change_t *h;
    uint32_t nh;
    uint32_t hist_i = 0;
    int level = 0;

    (void)state;
    world(0.0, NULL);
    (void)wait_state(STATE_IDLE, BENCH_MS(500));
    (void)start_run(8u);
    run_for(BENCH_MS(300));
    host_stop(&host);
    host_command(&host, CMD_DISABLE, 0u, 0u);
    run_for(BENCH_MS(300));
    host_reset_plant(&host);
    (void)start_run(8u);
    run_for(BENCH_MS(300));
    host_stop(&host); /* FAULT(CommTimeout) */
    run_for(BENCH_MS(300));
    host_command(&host, CMD_CLEAR_FAULT, 0u, 0u);
    run_for(BENCH_MS(300));
    /* EN_GATE when each frame with a State arrived must be high exactly
     * for State = Run */
    nh = gpio_en_gate_history(&h);
    for (i = 0; i < host.log_n; i++) {
        const rx_log_t *r = &host.log[i];
        int st = frame_state(&r->f);
        while (hist_i < nh && h[hist_i].t <= r->t) {
            level = h[hist_i].level;
            hist_i++;
        }
        if (st < 0) {
            continue;
        }
        checked++;
        if (level != (st == STATE_RUN)) {
            wrong++;
        }
    }
    snprintf(observed, sizeof observed,
             "%u frames carrying the drive's state (RUN, IDLE, FAULT; two RUN periods): EN_GATE disagreed with %u; "
             "EN_GATE changes %u; level now %d",
             checked, wrong, nh, gpio_pin_level(GPIO_B, 12u));
    finish("en-gate-follows-state", "EN_GATE high exactly while the drive is in RUN: low at boot, in IDLE and in FAULT",
           checked > 500u && wrong == 0u && nh >= 4u && gpio_pin_level(GPIO_B, 12u) == 0);
}

/* ------------------------------------------------- control overruns */

static void test_control_overrun(void **state)
{
    const rx_log_t *h;
    int counted = -1;
    uint32_t faults;
    int i;

    (void)state;
    world(0.0, NULL);
    (void)wait_state(STATE_IDLE, BENCH_MS(500));
    (void)start_run(8u);
    run_for(BENCH_MS(100));
    /* three control ticks, 50 ms apart, start 1.5 periods late (a long
     * burst of higher-priority work): the next period's update merges into
     * each */
    for (i = 0; i < 3; i++) {
        bench_stall_irq(28u, PERIOD_NS * 3u / 2u, 1u);
        run_for(BENCH_MS(50));
    }
    run_for(BENCH_MS(200));
    h = host_last(&host, 0x702u);
#ifdef HAAC_CAN_DRIVE_HEALTH_FRAME_ID
    if (h != NULL) {
        struct haac_can_drive_health_t m;
        if (haac_can_drive_health_unpack(&m, h->f.data, 8u) == 0) {
            counted = m.ctrl_overruns;
        }
    }
#endif
    faults = host_count(&host, HAAC_CAN_DRIVE_FAULT_FRAME_ID, 0, bench_now());
    snprintf(observed, sizeof observed, "3 control ticks held back by 1.5 periods: DriveHealth.CtrlOverruns %d; "
             "heartbeat state %d; DriveFault frames %u", counted, last_heartbeat_state(), faults);
    finish("control-overrun-counted", "each control period that overran is counted and reported (DriveHealth)",
           counted == 3 && last_heartbeat_state() == STATE_RUN && faults == 0u);
    (void)h;
}

/* ------------------------------------------------- clock tree (table) */

#if STM32_CHIP == 405
#define CHIP_NAME "STM32F405"
#else
#define CHIP_NAME "STM32F205"
#endif

static void test_clock_tree(void **state)
{
    static const rcc_world_t worlds[2] = {{1, 20e-6, 0.0, 32000.0}, {0, 0.0, 0.0, 32000.0}};
    char rows[2][400];
    int pass = 1;
    unsigned w;

    (void)state;
    for (w = 0; w < 2u; w++) {
        rcc_clocks_t c;
        world(0.0, &worlds[w]);
        rcc_clear_limit_violations();
        run_for(BENCH_MS(30));
        rcc_clocks(&c);
        snprintf(rows[w], sizeof rows[w],
                 "%s: M %u N %u P %u Q %u, VCO in %.2f out %.1f MHz, SYSCLK %.1f, APB1 %.1f, APB2 %.1f, 48 MHz clock "
                 "%.2f, flash %u WS: %s",
                 worlds[w].hse_present ? "HSE" : "HSI fallback", c.pllm, c.plln, c.pllp, c.pllq, c.vco_in_hz * 1e-6,
                 c.vco_out_hz * 1e-6, c.sysclk_hz * 1e-6, c.pclk1_hz * 1e-6, c.pclk2_hz * 1e-6, c.pll_q_hz * 1e-6,
                 c.flash_ws, rcc_limit_violations()[0] != '\0' ? rcc_limit_violations() : "within the limits");
        printf("clock %s %s\n", CHIP_NAME, rows[w]);
        if (rcc_limit_violations()[0] != '\0' || c.sws != 2u) {
            pass = 0;
        }
    }
    snprintf(observed, sizeof observed, "%s; %s", rows[0], rows[1]);
    finish("clock-tree-within-limits",
           "with the crystal and on the HSI fallback, every PLL factor and bus clock within the reference manual's "
           "limits (" CHIP_NAME ")",
           pass);
}

/* ------------------------------------------------- bit timing tolerance */

static void test_bit_timing(void **state)
{
    uint32_t btr;
    uint32_t bs1, bs2, sjw, brp;
    double tol;

    (void)state;
    world(0.0, NULL);
    (void)wait_state(STATE_IDLE, BENCH_MS(500));
    btr = bench_mmio_peek(0x4000641Cu);
    brp = (btr & 0x3FFu) + 1u;
    bs1 = ((btr >> 16) & 0xFu) + 1u;
    bs2 = ((btr >> 20) & 7u) + 1u;
    sjw = ((btr >> 24) & 3u) + 1u;
    tol = can_tolerance(bs1, bs2, sjw) / 2.0;
    snprintf(observed, sizeof observed,
             "BTR 0x%08x: prescaler %u, %u tq = 1 + %u + %u, sample point %.1f %%, SJW %u: oscillator tolerance "
             "%.3f %% (conditions %.3f %% and %.3f %%)",
             btr, brp, 1u + bs1 + bs2, bs1, bs2, 100.0 * (1.0 + bs1) / (1.0 + bs1 + bs2), sjw, tol * 100.0,
             100.0 * (double)(bs1 < bs2 ? bs1 : bs2) / (2.0 * (13.0 * (1.0 + bs1 + bs2) - bs2)),
             100.0 * sjw / (20.0 * (1.0 + bs1 + bs2)));
    finish("bit-timing-tolerance",
           "1 Mbit/s with the sample point near 87.5 % and SJW 2: oscillator tolerance >= 0.5 % (each node)",
           tol >= 0.005 && sjw == 2u);
}

/* ------------------------------------------------- flash controller */

static void flash_wr(uint32_t addr, uint32_t v) { bench_mmio_poke(addr, v); }
static uint32_t flash_rd(uint32_t addr) { return bench_mmio_peek(addr); }

static void test_flash_model(void **state)
{
    const uint32_t sector11 = 0x080E0000u;
    uint32_t sr;
    int ok = 1;
    bench_ns_t t0;

    (void)state;
    world(0.0, NULL);
    /* the firmware reads flash while it boots (store, slot status): the test takes the controller after it */
    for (t0 = bench_now(); strstr(bench_console(), "main loop") == NULL && bench_now() - t0 < BENCH_S(2);) {
        run_for(BENCH_MS(5));
    }
    /* locked after reset: a program attempt is a sequence error */
    ok &= (flash_rd(0x40023C10u) & 0x80000000u) != 0u;
    flash_wr(0x40023C04u, 0x45670123u);
    flash_wr(0x40023C04u, 0xCDEF89ABu);
    ok &= (flash_rd(0x40023C10u) & 0x80000000u) == 0u;
    /* erase sector 11: BSY for the erase time, then every byte 0xFF */
    flash_wr(0x40023C10u, (2u << 8) | (11u << 3) | (1u << 1));
    flash_wr(0x40023C10u, (2u << 8) | (11u << 3) | (1u << 1) | (1u << 16));
    t0 = bench_now();
    ok &= (flash_rd(0x40023C0Cu) & (1u << 16)) != 0u;
    while ((bench_mmio_peek(0x40023C0Cu) & (1u << 16)) != 0u && bench_now() - t0 < BENCH_S(3)) {
        run_for(BENCH_MS(10));
    }
    ok &= bench_now() - t0 >= BENCH_MS(900) && flash_erase_count(11) == 1u;
    ok &= flash_rd(sector11) == 0xFFFFFFFFu;
    /* program a word (x32): AND with the old contents, 0 -> 1 impossible */
    flash_wr(0x40023C10u, (2u << 8) | 1u);
    flash_wr(sector11, 0x12345678u);
    run_for(BENCH_US(50));
    ok &= flash_rd(sector11) == 0x12345678u;
    flash_wr(sector11, 0xFFFF00FFu);
    run_for(BENCH_US(50));
    ok &= flash_rd(sector11) == (0x12345678u & 0xFFFF00FFu);
    /* a byte write with PSIZE x32 is a parallelism error; a write without
     * PG a sequence error */
    bench_mmio_poke8(sector11 + 4u, 0x00u);
    sr = flash_rd(0x40023C0Cu);
    ok &= (sr & (1u << 6)) != 0u && flash_rd(sector11 + 4u) == 0xFFFFFFFFu;
    flash_wr(0x40023C0Cu, 0xF3u);
    flash_wr(0x40023C10u, 2u << 8);
    flash_wr(sector11 + 8u, 0u);
    ok &= (flash_rd(0x40023C0Cu) & (1u << 7)) != 0u && flash_rd(sector11 + 8u) == 0xFFFFFFFFu;
    flash_wr(0x40023C10u, 0x80000000u); /* lock */
    snprintf(observed, sizeof observed,
             "unlock sequence, sector 11 erase in %.0f ms, word program as AND, PGPERR on a byte write with x32, "
             "PGSERR without PG: %s",
             (double)(bench_now() - t0) * 1e-6, ok ? "as RM0090 section 3.6" : "NOT as the manual");
    finish("flash-controller-model", "erase/program semantics of RM0090 section 3.6 (for parameter storage)", ok);
}

/* ------------------------------ stored parameters: a power cut at every word */

void flash_model_reset(void);

static float cut_real[0x200][5];
static co_node_t cut_node;

static void cut_send(void *user, const hal_can_frame_t *f) { (void)user; (void)f; }

static uint32_t cut_read(void *user, const co_od_entry_t *e, uint8_t *buf, uint8_t *len)
{
    (void)user;
    memset(buf, 0, 4);
    if (e->type == CO_REAL32 && e->index >= 0x2100 && e->index < 0x2300) {
        memcpy(buf, &cut_real[e->index - 0x2100][e->sub], 4);
        *len = 4;
        return 0;
    }
    *len = e->size;
    return 0;
}

static uint32_t cut_write(void *user, const co_od_entry_t *e, const uint8_t *buf, uint8_t len)
{
    (void)user;
    (void)len;
    if (e->type == CO_REAL32 && e->index >= 0x2100 && e->index < 0x2300) {
        memcpy(&cut_real[e->index - 0x2100][e->sub], buf, 4);
    }
    return 0;
}

static const co_app_t cut_app = {NULL, cut_send, cut_read, cut_write, NULL, NULL};

/* a node with the parameter set of v (v = 0: the defaults) */
static void cut_node_with(uint32_t v)
{
    memset(cut_real, 0, sizeof cut_real);
    assert_int_equal(co_node_init(&cut_node, 3, &cut_app), HAAC_OK);
    if (v != 0u) {
        cut_node.ram.hb_producer_ms = (uint16_t)(100u + v);
        cut_real[0x0C][1] = 200.0f + (float)v; /* Kf[0], 0x210C sub 1 */
        cut_real[0x101][2] = -1.5f * (float)v; /* trajectory amplitude of joint 2 */
    }
}

static int cut_has(uint32_t v)
{
    return cut_node.ram.hb_producer_ms == (uint16_t)(100u + v) && cut_real[0x0C][1] == 200.0f + (float)v &&
           cut_real[0x101][2] == -1.5f * (float)v;
}

/* power on after a cut: a fresh node, the store scanned and loaded through flash_nvm.c */
static store_t cut_boot(void)
{
    store_t st;

    flash_model_reset(); /* a power cycle: the controller locked, the contents kept */
    cut_node_with(0u);
    assert_int_equal(store_scan(&st, &port_nvm), HAAC_OK);
    assert_int_equal(store_load(&st, &port_nvm, &cut_node), HAAC_OK);
    return st;
}

static void test_flash_power_cut(void **state)
{
    static uint8_t copy_a[FLASH_NVM_WORDS * 4u];
    const uint8_t *a = flash_contents() + ((uint32_t)FLASH_LAYOUT_PARAM_A_BASE - FLASH_MODEL_BASE);
    store_t st;
    long k;
    long cuts = 0, previous = 0, other_whole = 0;
    int ok = 1;
    int done = 0;

    (void)state;
    world(0.0, NULL); /* the image is not run: the test calls the driver, as the drive does at a store */
    flash_model_cut(-1, 1000u);
    ok &= hal_nvm_erase(&port_nvm, 0u) == HAAC_OK && hal_nvm_erase(&port_nvm, 1u) == HAAC_OK;
    ok &= flash_erase_count(FLASH_LAYOUT_PARAM_A_SECTOR) >= 1u && flash_erase_count(FLASH_LAYOUT_PARAM_B_SECTOR) >= 1u;
    cut_node_with(1u);
    ok &= store_save(&st, &port_nvm, &cut_node, STORE_SET_ALL, 0) == HAAC_OK && st.copy == 0u;
    memcpy(copy_a, a, sizeof copy_a);
    /* the store of set 2 goes to copy B: cut it at its k-th operation (0: the erase, then each word) */
    for (k = 0; !done && k < 100000; k++) {
        cut_node_with(2u);
        flash_model_cut(k, 1000u);
        (void)store_save(&st, &port_nvm, &cut_node, STORE_SET_ALL, 0);
        done = !flash_model_cut_done();
        flash_model_cut(-1, 1000u);
        st = cut_boot();
        if (!done) {
            cuts++;
            previous += st.valid && st.copy == 0u && cut_has(1u);
            other_whole += memcmp(a, copy_a, sizeof copy_a) == 0;
        } else {
            ok &= st.valid && st.copy == 1u && st.source == STORE_SRC_COPY_B && cut_has(2u);
        }
    }
    ok &= done && cuts > 0 && previous == cuts && other_whole == cuts;
    snprintf(observed, sizeof observed,
             "flash_nvm.c on the flash model, a store cut at each of its %ld operations (the erase of copy B's sector, "
             "then every word, the cut one part done): copy A untouched in %ld, the previous set loaded whole "
             "in %ld; the completed store loads from copy B: %s",
             cuts, other_whole, previous, ok ? "yes" : "NO");
    finish("flash-nvm-power-cut", "a store cut at any word leaves the other copy valid and boot loads it", ok);
}

/* ------------------------- a store after boot's store_prepare: no erase */

/* Three stores (copy A, B, A), a boot that prepares the store (store_prepare
 * erases copy B, the one the next store writes), then a store at full erase
 * time: it must program only, no erase, in a few ms instead of the ~1 s
 * during which the F405 masks every interrupt and the bus's frames are lost. */
static void test_store_prepared(void **state)
{
    store_t st;
    uint32_t erases_b;
    bench_ns_t t0;
    bench_ns_t prep_ns;
    bench_ns_t store_ns;
    int ok = 1;
    uint32_t v;

    (void)state;
    world(0.0, NULL); /* the image is not run: the test calls the store on flash_nvm.c, as main.c does */
    flash_model_cut(-1, 1000u);
    ok &= hal_nvm_erase(&port_nvm, 0u) == HAAC_OK && hal_nvm_erase(&port_nvm, 1u) == HAAC_OK;
    memset(&st, 0, sizeof st);
    for (v = 1u; v <= 3u; v++) {
        cut_node_with(v);
        ok &= store_save(&st, &port_nvm, &cut_node, STORE_SET_ALL, 0) == HAAC_OK;
    }
    flash_model_cut(-1, 1u); /* erases at the data sheet's time from here */
    st = cut_boot();
    ok &= st.valid && st.copy == 0u && cut_has(3u);
    erases_b = flash_erase_count(FLASH_LAYOUT_PARAM_B_SECTOR);
    t0 = bench_now();
    ok &= store_prepare(&st, &port_nvm) == HAAC_OK;
    prep_ns = bench_now() - t0;
    ok &= flash_erase_count(FLASH_LAYOUT_PARAM_B_SECTOR) == erases_b + 1u;
    cut_node_with(4u);
    t0 = bench_now();
    ok &= store_save(&st, &port_nvm, &cut_node, STORE_SET_ALL, 0) == HAAC_OK && st.copy == 1u;
    store_ns = bench_now() - t0;
    ok &= flash_erase_count(FLASH_LAYOUT_PARAM_B_SECTOR) == erases_b + 1u && store_ns < BENCH_MS(50);
    st = cut_boot();
    ok &= st.valid && st.copy == 1u && cut_has(4u);
    snprintf(observed, sizeof observed,
             "boot with the newest record in copy A: store_prepare erased copy B in %.0f ms; the store that followed "
             "took %.1f ms with %u erases of copy B's sector and loads back from copy B: %s",
             (double)prep_ns * 1e-6, (double)store_ns * 1e-6, (unsigned)(flash_erase_count(FLASH_LAYOUT_PARAM_B_SECTOR) - erases_b - 1u),
             ok ? "yes" : "NO");
    finish("store-prepared-no-erase",
           "after boot's store_prepare, a store programs only: no erase (no ~1 s with interrupts masked), < 50 ms",
           ok);
}

/* ------------------------------------------- filters of the node in force */

static void node_3(drive_config_t *cfg) { cfg->node_id = 3u; }

/* A Command (Disable: acknowledged in IDLE) on node `node`'s identifier. */
static void command_on(uint32_t node)
{
    struct haac_can_command_t m;
    uint8_t buf[HAAC_CAN_COMMAND_LENGTH];

    m.cmd = CMD_DISABLE;
    m.arg = 0u;
    m.value = 0u;
    (void)haac_can_command_pack(buf, &m, sizeof buf);
    host_send(&host, HAAC_CAN_COMMAND_FRAME_ID + HAAC_CAN_NODE_OFFSET(node), sizeof buf, buf);
}

static void test_node_filters(void **state)
{
    const uint32_t off3 = HAAC_CAN_NODE_OFFSET(3u);
    uint32_t ack1_at1;
    uint32_t hb3 = 0u;
    uint32_t ack3 = 0u;
    uint32_t ack_other = 0u;
    long rx = -1;
    bench_ns_t t;
    int i;

    (void)state;
    world(0.0, NULL);
    run_for(BENCH_MS(300));
    command_on(1u);
    run_for(BENCH_MS(50));
    ack1_at1 = host_count(&host, HAAC_CAN_ACK_FRAME_ID, 0, bench_now());
    /* reboot with node 3: the configuration's node-ID (this bench's drive
     * has no store: HAAC_CANOPEN=0) */
    bench_config_edit(node_3);
    bench_reset(BENCH_RESET_PIN);
    t = bench_now();
    run_for(BENCH_MS(300));
    hb3 = host_count(&host, HAAC_CAN_HEARTBEAT_FRAME_ID + off3, t, bench_now());
    for (i = 0; i < 3; i++) {
        command_on(3u);
        command_on(1u);
        run_for(BENCH_MS(20));
    }
    run_for(BENCH_MS(1200)); /* a status line after the frames */
    ack3 = host_count(&host, HAAC_CAN_ACK_FRAME_ID + off3, t, bench_now());
    ack_other = host_count(&host, HAAC_CAN_ACK_FRAME_ID, t, bench_now());
    rx = status_value("rx");
    snprintf(observed, sizeof observed,
             "node 1: %u Ack to its Command; rebooted as node 3: %u heartbeats on 0x%03X, 3 Commands on 0x%03X "
             "and 3 on node 1's 0x%03X: %u Acks on 0x%03X, %u on node 1's, %ld frames received by the controller",
             ack1_at1, hb3, (unsigned)(HAAC_CAN_HEARTBEAT_FRAME_ID + off3),
             (unsigned)(HAAC_CAN_COMMAND_FRAME_ID + off3), (unsigned)HAAC_CAN_COMMAND_FRAME_ID, ack3,
             (unsigned)(HAAC_CAN_ACK_FRAME_ID + off3), ack_other, rx);
    finish("filters-follow-node",
           "rebooted as node 3, the drive answers node 3's Commands (Ack on its id) and its acceptance filters "
           "reject node 1's frames",
           ack1_at1 == 1u && hb3 >= 2u && ack3 == 3u && ack_other == 0u && rx == 3);
}

/* ----------------------------------------- BootInfo on the console */

/* The boot report names the node, the protocol and the parameters' source,
 * as BootInfo does on the bus: booted as node 3. */
static void test_boot_info_console(void **state)
{
    const char *line;
    char got[128] = "no boot line";
    size_t n;
    int ok;

    (void)state;
    world(0.0, NULL);
    bench_config_edit(node_3);
    bench_console_clear();
    bench_reset(BENCH_RESET_PIN);
    run_for(BENCH_MS(300));
    line = strstr(bench_console(), "boot: node ");
    if (line != NULL) {
        n = strcspn(line, "\r\n");
        n = n < sizeof got - 1u ? n : sizeof got - 1u;
        memcpy(got, line, n);
        got[n] = '\0';
    }
    ok = strcmp(got, "boot: node 3, DBC, parameters: defaults (this image has no store)") == 0;
    snprintf(observed, sizeof observed, "console: \"%s\"", got);
    finish("boot-info-console",
           "the boot report prints BootInfo's facts: node 3, the DBC protocol, where the parameters came from",
           ok);
}

/* ------------------------------------------- firmware update (DBC protocol) */

#if STM32_CHIP == 205
#define UPD_HIMG_DEFAULT "build/stm32f205-q16/haac-drive.himg"
#else
#define UPD_HIMG_DEFAULT "build/stm32f405-f32/haac-drive.himg"
#endif
#define UPD_HIMG_MAX (1u << 20)
#define UPD_WINDOW_FRAMES 32u
/* the host pauses at least this often until all it sent is acked: the bus goes
 * idle and the drive's heartbeat (0x701, behind UpdateData 0x401) goes out */
#define UPD_PAUSE_EVERY_NS BENCH_MS(50)

static uint8_t upd_file[UPD_HIMG_MAX];
static uint32_t upd_off; /* the drive's node offset of the update's ids (HAAC_CAN_NODE_OFFSET) */
static uint8_t upd_img[UPD_HIMG_MAX];

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* The signed image linked at load_address from the build's .himg (PORT_HIMG
 * overrides the path) into upd_img: its size, 0 without one. */
static uint32_t upd_load(uint32_t load_address)
{
    const char *path = getenv("PORT_HIMG") != NULL ? getenv("PORT_HIMG") : UPD_HIMG_DEFAULT;
    FILE *fp = fopen(path, "rb");
    size_t n;
    size_t p = 0u;

    if (fp == NULL) {
        return 0u;
    }
    n = fread(upd_file, 1u, sizeof upd_file, fp);
    fclose(fp);
    while (p + IMAGE_HEADER_BYTES <= n && le32(&upd_file[p]) == 0x474D4948u) {
        uint32_t size = IMAGE_HEADER_BYTES + le32(&upd_file[p + 8u]) + IMAGE_TRAILER_BYTES;
        if (p + size > n) {
            return 0u;
        }
        if (le32(&upd_file[p + 28u]) == load_address) {
            memcpy(upd_img, &upd_file[p], size);
            return size;
        }
        p += size;
    }
    return 0u;
}

typedef struct {
    uint32_t log_at;  /* the host log's entries read so far */
    int op, result, reason;
    uint32_t offset;
} upd_ack_t;

/* The next UpdateAck within `wait` (1), 0 without one. */
static int upd_next_ack(upd_ack_t *a, bench_ns_t wait)
{
    bench_ns_t end = bench_now() + wait;

    for (;;) {
        if (flash_model_cut_done()) {
            return 0; /* the power is gone (update-power-cut-every-operation) */
        }
        for (; a->log_at < host.log_n; a->log_at++) {
            const rx_log_t *r = &host.log[a->log_at];
            if (r->f.id == HAAC_CAN_UPDATE_ACK_FRAME_ID + upd_off) {
                a->op = r->f.data[0];
                a->result = (int8_t)r->f.data[1];
                a->reason = r->f.data[2];
                a->offset = le32(&r->f.data[4]);
                a->log_at++;
                return 1;
            }
        }
        if (bench_now() >= end) {
            return 0;
        }
        run_for(BENCH_US(200));
    }
}

static void upd_end(uint8_t op, uint8_t flags)
{
    uint8_t d[2] = {op, flags};

    host_send(&host, HAAC_CAN_UPDATE_END_FRAME_ID + upd_off, 2u, d);
}

typedef struct {
    int begin_ok;       /* the erase acknowledged */
    uint32_t sent_to;   /* bytes acknowledged */
    int verify_result, verify_reason;
    bench_ns_t erase_ns, data_ns, verify_ns;
    bench_ns_t first_64k_ns; /* UpdateBegin to the ack of 64 KiB of code with header and trailer */
    uint32_t held_to;   /* the offset acknowledged before the flash programmed a word: taken during the erase */
    uint32_t naks;      /* acks of data with EProto (a gap) */
} upd_run_t;

/* upd_transfer leaves out this frame once, as a lost frame (UINT32_MAX: none) */
static uint32_t upd_lose_frame = UINT32_MAX;
/* upd_transfer as a group stream (UpdateBegin Flags bit 0, the data on UpdateGroupData), rewound
 * by UPD_REWIND_FRAMES once after this frame, as haac flash rewinds for a slower member */
static int upd_group;
static uint32_t upd_rewind_after = UINT32_MAX;
#define UPD_REWIND_FRAMES 20u

#define UPD_64K_BYTES (65536u + IMAGE_HEADER_BYTES + IMAGE_TRAILER_BYTES)

/* Send `size` bytes of upd_img (of `total` announced) over the DBC update
 * protocol, then UpdateEnd(Verify): what the drive answered. */
static upd_run_t upd_transfer(uint32_t total, uint32_t size)
{
    upd_run_t u;
    upd_ack_t a;
    uint8_t d[8];
    uint32_t frames = (size + UPDATE_BYTES_PER_FRAME - 1u) / UPDATE_BYTES_PER_FRAME;
    uint32_t next = 0u;
    uint32_t acked = 0u;
    uint32_t stop = frames; /* the frame the host pauses at, frames: none */
    bench_ns_t t;
    bench_ns_t t0;
    bench_ns_t paused;
    uint32_t ops0;
    uint32_t lose = upd_lose_frame;
    uint32_t rewind = upd_rewind_after;
    uint32_t data_id = upd_group ? HAAC_CAN_UPDATE_GROUP_DATA_FRAME_ID : HAAC_CAN_UPDATE_DATA_FRAME_ID + upd_off;

    memset(&u, 0, sizeof u);
    memset(&a, 0, sizeof a);
    a.log_at = host.log_n;
    u.verify_result = 1;
    t0 = bench_now();
    memcpy(d, &total, 4u);
    d[3] = upd_group ? UPDATE_FLAG_GROUP : 0u;
    memcpy(&d[4], &upd_img[IMAGE_HEADER_BYTES + le32(&upd_img[8]) ], 4u); /* ImageId: the SHA-256's first bytes */
    t = bench_now();
    ops0 = flash_model_programs();
    host_send(&host, HAAC_CAN_UPDATE_BEGIN_FRAME_ID + upd_off, 8u, d);
    while (upd_next_ack(&a, BENCH_S(10))) {
        if (a.op == 0) {
            u.begin_ok = a.result == 0;
            break;
        }
    }
    u.erase_ns = bench_now() - t;
    if (!u.begin_ok) {
        return u;
    }

    t = bench_now();
    paused = bench_now();
    while (acked < frames) {
        if (stop == frames && bench_now() - paused >= UPD_PAUSE_EVERY_NS) {
            stop = (next + UPDATE_ACK_EVERY - 1u) / UPDATE_ACK_EVERY * UPDATE_ACK_EVERY; /* the drive acks there */
            stop = stop < frames ? stop : frames;
            if (stop <= acked) {
                stop = frames; /* all it sent is acked: the bus is idle already */
                paused = bench_now();
            }
        }
        while (next < stop && next < acked + UPD_WINDOW_FRAMES) {
            uint32_t off;
            if (next == lose) {
                lose = UINT32_MAX; /* lost on the way: the drive sees the gap */
                next++;
                continue;
            }
            off = next * UPDATE_BYTES_PER_FRAME;
            uint32_t n = size - off < UPDATE_BYTES_PER_FRAME ? size - off : UPDATE_BYTES_PER_FRAME;
            memset(d, 0, sizeof d);
            d[0] = (uint8_t)next;
            memcpy(&d[1], &upd_img[off], n);
            host_send(&host, data_id, (uint8_t)(1u + n), d);
            next++;
            if (next == rewind + 1u) {
                rewind = UINT32_MAX;
                next -= UPD_REWIND_FRAMES; /* frames the drive has: ignored in group mode */
            }
        }
        if (!upd_next_ack(&a, BENCH_S(2))) {
            break; /* no progress: stop, as haac flash would after its stall limit */
        }
        if (a.op == 1) {
            acked = a.offset / UPDATE_BYTES_PER_FRAME + (a.offset == size && size % UPDATE_BYTES_PER_FRAME ? 1u : 0u);
            if (a.result != 0) {
                next = acked; /* a gap: from the drive's offset again */
                u.naks++;
            } else if (flash_model_programs() == ops0 && a.offset > u.held_to) {
                u.held_to = a.offset;
            }
            if (u.first_64k_ns == 0u && a.offset >= UPD_64K_BYTES) {
                u.first_64k_ns = bench_now() - t0;
            }
            if (stop < frames && acked >= stop) {
                stop = frames; /* paused: go on */
                paused = bench_now();
            }
        }
    }
    u.sent_to = acked * UPDATE_BYTES_PER_FRAME < size ? acked * UPDATE_BYTES_PER_FRAME : size;
    u.data_ns = bench_now() - t;
    if (flash_model_cut_done()) {
        return u;
    }
    t = bench_now();
    upd_end(0u, 0u);
    while (upd_next_ack(&a, BENCH_S(5))) {
        if (a.op == 2) {
            u.verify_result = a.result;
            u.verify_reason = a.reason;
            break;
        }
    }
    u.verify_ns = bench_now() - t;
    return u;
}

/* Heartbeats between t0 and t1: their count and the longest gap. */
static uint32_t upd_heartbeats(bench_ns_t t0, bench_ns_t t1, bench_ns_t *gap)
{
    uint32_t i;
    uint32_t n = 0u;
    bench_ns_t last = t0;

    *gap = 0u;
    for (i = 0u; i < host.log_n; i++) {
        const rx_log_t *r = &host.log[i];
        if (r->t >= t0 && r->t < t1 && r->f.id == HAAC_CAN_HEARTBEAT_FRAME_ID) {
            if (r->t - last > *gap) {
                *gap = r->t - last;
            }
            last = r->t;
            n++;
        }
    }
    if (t1 - last > *gap) {
        *gap = t1 - last;
    }
    return n;
}

/* A fresh world with the drive IDLE and the build's image for slot B in upd_img:
 * its size (0 without one), *code its code bytes. */
static uint32_t upd_world_slot_b(uint32_t *code)
{
    uint32_t size;

    world(0.0, NULL);
    (void)wait_state(STATE_IDLE, BENCH_MS(500));
    size = upd_load((uint32_t)FLASH_LAYOUT_SLOT_B_BASE + (uint32_t)FLASH_LAYOUT_VECTORS_OFFSET);
    *code = size > IMAGE_HEADER_BYTES + IMAGE_TRAILER_BYTES ? size - IMAGE_HEADER_BYTES - IMAGE_TRAILER_BYTES : 0u;
    return size;
}

/* Slot B holds upd_img byte for byte (header, then code and trailer past the status words). */
static int upd_slot_b_same(uint32_t code)
{
    const uint8_t *slot_b = flash_contents() + ((uint32_t)FLASH_LAYOUT_SLOT_B_BASE - FLASH_MODEL_BASE);

    return memcmp(slot_b, upd_img, IMAGE_HEADER_BYTES) == 0 &&
           memcmp(slot_b + IMAGE_CODE_OFFSET, upd_img + IMAGE_HEADER_BYTES, code + IMAGE_TRAILER_BYTES) == 0;
}

/* A whole update of the build's signed image for slot B over the bit-timed
 * bus: erase, windowed data, verify (SHA-256 and Ed25519 on the image),
 * activate (the drive resets); slot B then holds the image byte for byte
 * with its install word, and the parameter sectors were not erased. */
static void test_update_full(void **state)
{
    uint32_t size;
    uint32_t code;
    uint32_t e_params;
    uint32_t hbs;
    uint32_t resets;
    upd_run_t u;
    upd_ack_t a;
    bench_ns_t t0;
    bench_ns_t t1;
    bench_ns_t gap;
    int same = 0;
    int activated = 0;

    (void)state;
    memset(&u, 0, sizeof u);
    size = upd_world_slot_b(&code);
    e_params = flash_erase_count(FLASH_LAYOUT_PARAM_A_SECTOR) + flash_erase_count(FLASH_LAYOUT_PARAM_B_SECTOR);
    t0 = bench_now();
    if (size > 0u) {
        u = upd_transfer(size, size);
    }
    t1 = bench_now();
    hbs = upd_heartbeats(t0, t1, &gap);
    if (u.begin_ok && u.verify_result == 0) {
        same = upd_slot_b_same(code);
        memset(&a, 0, sizeof a);
        a.log_at = host.log_n;
        resets = bench_reset_count(BENCH_RESET_SOFTWARE);
        upd_end(2u, 0u);
        activated = upd_next_ack(&a, BENCH_MS(100)) && a.op == 4 && a.result == 0;
        run_for(BENCH_MS(300));
        activated = activated && bench_reset_count(BENCH_RESET_SOFTWARE) == resets + 1u;
    }
    e_params = flash_erase_count(FLASH_LAYOUT_PARAM_A_SECTOR) + flash_erase_count(FLASH_LAYOUT_PARAM_B_SECTOR) - e_params;
    snprintf(observed, sizeof observed,
             "%s: %lu B (code %lu B) for slot B; erase acknowledged after %.0f ms, data in %.0f ms (%.1f kB/s), "
             "verify %.0f ms (result %d, reason %d), %.2f s in all; slot B byte-equal: %s; activate: %s; "
             "parameter sectors erased %lu times; heartbeats %lu in the transfer, longest gap %.0f ms",
             size > 0u ? "signed image" : "NO .himg (make images)", (unsigned long)size, (unsigned long)code,
             (double)u.erase_ns * 1e-6, (double)u.data_ns * 1e-6,
             u.data_ns > 0u ? (double)size / ((double)u.data_ns * 1e-9) / 1000.0 : 0.0, (double)u.verify_ns * 1e-6,
             u.verify_result, u.verify_reason, (double)(t1 - t0) * 1e-9, same ? "yes" : "NO",
             activated ? "acked, software reset" : "NO", (unsigned long)e_params, (unsigned long)hbs,
             (double)gap * 1e-6);
    finish("update-full",
           "a signed image for slot B over the DBC update protocol on the bit-timed bus: erased, received, verified "
           "(hash and signature), written byte for byte, activated with a reset; the parameters' sectors untouched "
           "(times and the heartbeat's longest gap measured)",
           size > 0u && u.begin_ok && u.sent_to == size && u.verify_result == 0 && same && activated && e_params == 0u);
}

/* The heartbeat during a whole update (UpdateBegin to the verify's ack): its
 * longest gap against the consumer's window, 3 producer periods (the period
 * measured before the update); each one says IDLE, the uptime never goes back. */
static void test_update_heartbeat_kept(void **state)
{
    uint32_t size;
    uint32_t i;
    uint32_t n0 = 0u;
    uint32_t hbs;
    uint32_t bad = 0u;
    uint32_t last_up = 0u;
    upd_run_t u;
    bench_ns_t first = 0u;
    bench_ns_t prev = 0u;
    bench_ns_t period;
    bench_ns_t t0;
    bench_ns_t t1;
    bench_ns_t gap;

    (void)state;
    memset(&u, 0, sizeof u);
    world(0.0, NULL);
    (void)wait_state(STATE_IDLE, BENCH_MS(500));
    t0 = bench_now();
    run_for(BENCH_MS(1000));
    for (i = 0u; i < host.log_n; i++) { /* the producer period, idle */
        const rx_log_t *r = &host.log[i];
        if (r->t >= t0 && r->f.id == HAAC_CAN_HEARTBEAT_FRAME_ID) {
            first = n0 == 0u ? r->t : first;
            prev = r->t;
            n0++;
        }
    }
    period = n0 > 1u ? (prev - first) / (n0 - 1u) : BENCH_MS(100);
    size = upd_load((uint32_t)FLASH_LAYOUT_SLOT_B_BASE + (uint32_t)FLASH_LAYOUT_VECTORS_OFFSET);
    t0 = bench_now();
    if (size > 0u) {
        u = upd_transfer(size, size);
    }
    t1 = bench_now();
    hbs = upd_heartbeats(t0, t1, &gap);
    for (i = 0u; i < host.log_n; i++) { /* from the last one before the update on */
        const rx_log_t *r = &host.log[i];
        if (r->t < t1 && r->f.id == HAAC_CAN_HEARTBEAT_FRAME_ID) {
            uint32_t up = le32(&r->f.data[4]);
            bad += frame_state(&r->f) != STATE_IDLE || up < last_up;
            last_up = up;
        }
    }
    snprintf(observed, sizeof observed,
             "%s: %lu B; producer period %.1f ms, window %.0f ms; %lu heartbeats in %.2f s (erase %.0f ms, data %.0f "
             "ms, verify %.0f ms, result %d; the first 64 KiB acked after %.2f s), longest gap %.1f ms; %lu not "
             "IDLE or uptime back",
             size > 0u ? "signed image" : "NO .himg (make images)", (unsigned long)size, (double)period * 1e-6,
             3.0 * (double)period * 1e-6, (unsigned long)hbs, (double)(t1 - t0) * 1e-9, (double)u.erase_ns * 1e-6,
             (double)u.data_ns * 1e-6, (double)u.verify_ns * 1e-6, u.verify_result, (double)u.first_64k_ns * 1e-9,
             (double)gap * 1e-6, (unsigned long)bad);
    finish("update-heartbeat-kept",
           "during a whole update (erase, data, verify) the drive's heartbeat never pauses longer than a consumer's "
           "window of 3 producer periods, nor longer than 1.5 periods (the drive's own heartbeat follows the erase "
           "loop's, drive_heartbeat_sent), and each says IDLE with its uptime going on (gap measured)",
           size > 0u && n0 > 1u && u.begin_ok && u.verify_result == 0 && gap <= 3u * period &&
               2u * gap <= 3u * period && bad == 0u);
}

/* The refusals: a flipped code byte (BadHash), another board's header
 * (OtherBoard), the image linked for slot A (OtherSlot), a transfer cut
 * short (Truncated). Each answered with its reason, nothing installed. */
static void test_update_refusals(void **state)
{
    static const char *const what[4] = {"a changed code byte", "another board", "linked for slot A", "cut short"};
    static const int want[4] = {IMAGE_BAD_HASH, IMAGE_BAD_BOARD, IMAGE_BAD_SLOT, IMAGE_TRUNCATED};
    char line[160];
    uint32_t size;
    int k;
    int ok = 1;

    (void)state;
    world(0.0, NULL);
    (void)wait_state(STATE_IDLE, BENCH_MS(500));
    observed[0] = '\0';
    for (k = 0; k < 4; k++) {
        upd_run_t u;
        uint32_t load = (uint32_t)(k == 2 ? FLASH_LAYOUT_SLOT_A_BASE : FLASH_LAYOUT_SLOT_B_BASE) +
                        (uint32_t)FLASH_LAYOUT_VECTORS_OFFSET;
        size = upd_load(load);
        if (size == 0u) {
            ok = 0;
            snprintf(observed, sizeof observed, "NO .himg (make images)");
            break;
        }
        if (k == 0) {
            upd_img[IMAGE_HEADER_BYTES + 1000u] ^= 0x01u;
        } else if (k == 1) {
            upd_img[12] ^= 0x01u; /* the board id's low byte */
        }
        u = upd_transfer(size, k == 3 ? size / 2u / 112u * 112u : size); /* cut at an ack */
        ok &= u.begin_ok && u.verify_result != 0 && u.verify_reason == want[k];
        snprintf(line, sizeof line, "%s%s: result %d reason %d", k > 0 ? "; " : "", what[k], u.verify_result,
                 u.verify_reason);
        strncat(observed, line, sizeof observed - strlen(observed) - 1u);
    }
    finish("update-refuses-bad-image",
           "a changed byte, another board's image, the other slot's link and a truncated transfer are refused at "
           "verify, each with its reason (UpdateAck Reason)",
           ok);
}

/* ------------------- CANopen: the stored node, its filters (CANopen bench) */

#define CO_NODE 5u
#define CO_OTHER 6u

static void co_boot_node_1(drive_config_t *cfg)
{
    cfg->protocol = DRIVE_PROTOCOL_CANOPEN;
    cfg->node_id = 1u;
}

/* The first SDO answer of node since t within `wait`: its command byte
 * (0x60 download done, 0x4x upload, 0x80 abort), 0 without one. */
static int co_sdo_answer(uint32_t node, bench_ns_t t, bench_ns_t wait, const rx_log_t **out)
{
    bench_ns_t end = bench_now() + wait;

    while (bench_now() < end) {
        const rx_log_t *r;
        run_for(BENCH_MS(5));
        r = host_last(&host, 0x580u + node);
        if (r != NULL && r->t >= t) {
            *out = r;
            return r->f.data[0];
        }
    }
    return 0;
}

/* An expedited SDO download of `len` bytes to node `node`: the answer's
 * command byte within `wait`. */
static int co_sdo_write(uint32_t node, uint16_t index, uint8_t sub, uint32_t v, uint8_t len, bench_ns_t wait)
{
    uint8_t d[8] = {(uint8_t)(0x23u | ((4u - len) << 2)), (uint8_t)index, (uint8_t)(index >> 8), sub,
                    (uint8_t)v, (uint8_t)(v >> 8), (uint8_t)(v >> 16), (uint8_t)(v >> 24)};
    const rx_log_t *r;

    host_send(&host, 0x600u + node, 8u, d);
    return co_sdo_answer(node, bench_now(), wait, &r);
}

/* Boot-up messages (0x700 + node, data 0x00) since t. */
static uint32_t co_bootups(uint32_t node, bench_ns_t t)
{
    uint32_t n = 0u;
    uint32_t i;

    for (i = 0u; i < host.log_n; i++) {
        const rx_log_t *r = &host.log[i];
        n += r->t >= t && r->f.id == 0x700u + node && r->f.dlc == 1u && r->f.data[0] == 0u;
    }
    return n;
}

/* An expedited SDO upload: 1 and *v if node answered it. */
static int co_sdo_read(uint32_t node, uint16_t index, uint8_t sub, uint32_t *v)
{
    uint8_t d[8] = {0x40u, (uint8_t)index, (uint8_t)(index >> 8), sub, 0u, 0u, 0u, 0u};
    const rx_log_t *r = NULL;

    host_send(&host, 0x600u + node, 8u, d);
    if ((co_sdo_answer(node, bench_now(), BENCH_MS(20), &r) & 0xE0) != 0x40) {
        return 0;
    }
    *v = (uint32_t)r->f.data[4] | ((uint32_t)r->f.data[5] << 8) | ((uint32_t)r->f.data[6] << 16) |
         ((uint32_t)r->f.data[7] << 24);
    return 1;
}

static void co_nmt(uint8_t cs, uint32_t node)
{
    uint8_t d[2] = {cs, (uint8_t)node};

    host_send(&host, 0x000u, 2u, d);
    run_for(BENCH_MS(10));
}

/* A SYNC on id, and whether node's TPDO2 (sent every SYNC) answered it. */
static int co_sync_heard(uint32_t id, uint32_t node)
{
    bench_ns_t t = bench_now();

    host_send(&host, id, 0u, NULL);
    run_for(BENCH_MS(10));
    return host_count(&host, 0x280u + node, t, bench_now()) > 0u;
}

/* Boot node 1 on CANopen, make it node 5 and store (0x2000, 0x1010.1);
 * reset with the board's configuration (the stored node and protocol):
 * 1 when node 5 sent its boot-up. The world is fresh, both parameter
 * sectors erased (the flash model keeps its contents across worlds). */
static int co_store_node_5(char *what, size_t size)
{
    bench_ns_t t;
    int erased;
    int w_node;
    int w_store;
    uint32_t bootups;

    world(0.0, NULL);
    flash_model_cut(-1, 1000u); /* the test's own erase, fast; the image's store erases at the real time */
    erased = hal_nvm_erase(&port_nvm, 0u) == HAAC_OK && hal_nvm_erase(&port_nvm, 1u) == HAAC_OK;
    flash_model_cut(-1, 1u);
    bench_config_edit(co_boot_node_1);
    bench_reset(BENCH_RESET_PIN);
    run_for(BENCH_MS(300));
    w_node = co_sdo_write(1u, 0x2000u, 0u, CO_NODE, 1u, BENCH_MS(20));
    /* the erase of a copy takes about 1 s (the answer comes after the store) */
    w_store = co_sdo_write(1u, 0x1010u, 1u, 0x65766173u /* "save" */, 4u, BENCH_S(3));
    bench_config_edit(NULL);
    t = bench_now();
    bench_reset(BENCH_RESET_PIN);
    run_for(BENCH_MS(300));
    bootups = co_bootups(CO_NODE, t);
    snprintf(what, size, "both parameter sectors erased%s; node 1: 0x2000 := 5 answered 0x%02X, 0x1010.1 \"save\" 0x%02X; "
             "after a pin reset with the board's configuration (node and protocol: the stored ones) %u boot-up on 0x%03X",
             erased ? "" : " (FAILED)", w_node, w_store, bootups, 0x700u + CO_NODE);
    return erased && w_node == 0x60 && w_store == 0x60 && bootups == 1u;
}

/* The stored node-ID and protocol are back after a reset: boot reads them
 * from the flash copies, the filters are the CANopen set of that node. */
static void test_co_stored_node(void **state)
{
    char what[400];
    uint32_t v5 = 0u;
    uint32_t v1 = 0u;
    int ok5;
    int ok1;
    int stored;

    (void)state;
    stored = co_store_node_5(what, sizeof what);
    ok5 = co_sdo_read(CO_NODE, 0x2000u, 0u, &v5);
    ok1 = co_sdo_read(1u, 0x2000u, 0u, &v1);
    snprintf(observed, sizeof observed, "%s; SDO upload of 0x2000 at node 5: %s (%lu), at node 1: %s; console: %s",
             what, ok5 ? "answered" : "no answer", (unsigned long)v5, ok1 ? "answered" : "no answer",
             strstr(bench_console(), "can: filters of node 5, CANopen: OK") != NULL ? "\"filters of node 5, CANopen\""
                                                                                    : "no filters of node 5");
    finish("canopen-stored-node",
           "node-ID 5 and CANopen, stored in the flash copies, are back after a reset: the node answers SDO as 5, "
           "its filters are node 5's and node 1's requests are not received",
           stored && ok5 && v5 == CO_NODE && !ok1 &&
               strstr(bench_console(), "can: filters of node 5, CANopen: OK") != NULL);
}

/* The CANopen set of node 5 accepts NMT, SYNC, its RPDOs and its SDO
 * requests, and no other node's frames. */
static void test_co_filter_set(void **state)
{
    /* others': RPDO1/2 and SDO of nodes 1 and 6, TPDOs, EMCY, a heartbeat, SDO answers */
    static const uint32_t others[] = {0x201u, 0x301u, 0x601u, 0x206u, 0x306u, 0x606u, 0x185u,
                                      0x286u, 0x086u, 0x706u, 0x585u, 0x405u, 0x505u};
    static const uint8_t pdo[8] = {0u};
    char what[400];
    long rx0;
    long rx;
    uint32_t i;
    int stored;
    int op;
    int sync;
    int sdo;
    uint32_t v = 0u;

    (void)state;
    stored = co_store_node_5(what, sizeof what);
    run_for(BENCH_MS(1100));
    rx0 = status_value("rx");
    co_nmt(0x01u, CO_NODE); /* NMT start: operational */
    run_for(BENCH_MS(150));  /* a heartbeat */
    op = host_last(&host, 0x700u + CO_NODE) != NULL && host_last(&host, 0x700u + CO_NODE)->f.data[0] == 0x05u;
    sync = co_sync_heard(0x080u, CO_NODE);
    host_send(&host, 0x200u + CO_NODE, 3u, pdo); /* controlword 0, CSP */
    host_send(&host, 0x300u + CO_NODE, 8u, pdo);
    sdo = co_sdo_read(CO_NODE, 0x1000u, 0u, &v);
    for (i = 0u; i < sizeof others / sizeof others[0]; i++) {
        host_send(&host, others[i], 8u, pdo);
    }
    run_for(BENCH_MS(1200)); /* a status line after the frames */
    rx = status_value("rx") - rx0;
    /* received: NMT, SYNC, RPDO1, RPDO2, the SDO request (no heartbeat: 0x1016 is off) */
    snprintf(observed, sizeof observed,
             "%s; NMT start: heartbeat state 0x%02X; SYNC answered by TPDO2: %s; SDO upload of 0x1000: %s; NMT, "
             "SYNC, RPDO1, RPDO2, SDO request of node 5 and %u frames of other nodes/services sent: %ld received by "
             "the controller",
             what, host_last(&host, 0x700u + CO_NODE) != NULL ? host_last(&host, 0x700u + CO_NODE)->f.data[0] : 0u,
             sync ? "yes" : "no", sdo ? "answered" : "no answer", (unsigned)(sizeof others / sizeof others[0]), rx);
    finish("canopen-filter-set",
           "node 5's CANopen filters accept NMT, SYNC, its RPDO1/RPDO2 and SDO requests, and reject other nodes' "
           "frames (RPDOs, SDO, TPDOs, EMCY, heartbeats)",
           stored && op && sync && sdo && rx == 5);
}

/* The filters follow the SYNC COB-ID (0x1005) and an RPDO's (0x1402)
 * changed over SDO. */
static void test_co_filters_follow_cob(void **state)
{
    static const uint8_t q_in[8] = {0x34u, 0x12u, 0u, 0u, 0u, 0u, 0u, 0u}; /* q1 = 0x1234, qdot1 = 0 */
    char what[400];
    int stored;
    int before;
    int w_sync;
    int after;
    int old_sync;
    int w_rpdo;
    int w_rpdo2;
    int got;
    uint32_t q = 0u;

    (void)state;
    stored = co_store_node_5(what, sizeof what);
    co_nmt(0x01u, CO_NODE);
    before = co_sync_heard(0x0A0u, CO_NODE);
    w_sync = co_sdo_write(CO_NODE, 0x1005u, 0u, 0x0A0u, 4u, BENCH_MS(20));
    after = co_sync_heard(0x0A0u, CO_NODE);
    old_sync = co_sync_heard(0x080u, CO_NODE);
    /* RPDO3 (joint 1 position, velocity) on 0x3A0: invalid, then valid */
    w_rpdo = co_sdo_write(CO_NODE, 0x1402u, 1u, 0x800003A0u, 4u, BENCH_MS(20));
    w_rpdo2 = co_sdo_write(CO_NODE, 0x1402u, 1u, 0x000003A0u, 4u, BENCH_MS(20));
    host_send(&host, 0x3A0u, 8u, q_in);
    run_for(BENCH_MS(5));
    (void)co_sync_heard(0x0A0u, CO_NODE); /* a synchronous RPDO is applied at the SYNC */
    got = co_sdo_read(CO_NODE, 0x2300u, 1u, &q);
    snprintf(observed, sizeof observed,
             "%s; SYNC on 0x0A0 answered before 0x1005 := 0x0A0: %s; the write 0x%02X; then 0x0A0 answered: %s, "
             "0x080: %s; 0x1402.1 := 0x3A0 (0x%02X, 0x%02X), an RPDO on 0x3A0 then SYNC: 0x2300.1 = 0x%lX%s",
             what, before ? "yes" : "no", w_sync, after ? "yes" : "no", old_sync ? "yes" : "no", w_rpdo, w_rpdo2,
             (unsigned long)q, got ? "" : " (no answer)");
    finish("canopen-filters-follow-cob",
           "SYNC COB-ID and RPDO COB-ID changed over SDO: the filters follow (the new SYNC id steps the node, the old "
           "one is not heard, the RPDO on its new id is applied)",
           stored && !before && w_sync == 0x60 && after && !old_sync && w_rpdo == 0x60 && w_rpdo2 == 0x60 && got &&
               q == 0x1234u);
}

/* A CANopen store (0x1010.1 "save") at node: its SDO answer's code and
 * latency (10 s: none in 3 s). */
static int co_store_timed(uint32_t node, bench_ns_t *latency)
{
    const uint8_t d[8] = {0x23u, 0x10u, 0x10u, 1u, 0x73u, 0x61u, 0x76u, 0x65u};
    const rx_log_t *r = NULL;
    bench_ns_t t = bench_now();
    int code;

    host_send(&host, 0x600u + node, 8u, d);
    code = co_sdo_answer(node, t, BENCH_S(3), &r);
    *latency = r != NULL ? r->t - t : BENCH_S(10);
    return code;
}

/* The image prepares the next store at boot: after a reset with a record in
 * each copy, main.c erases the older copy before its receive filters, and a
 * store then programs only, answered in ms, not after the ~1 s erase in
 * which the F405 masks every interrupt. */
static void test_co_store_prepared(void **state)
{
    char what[400];
    bench_ns_t lat2 = 0u;
    bench_ns_t lat3 = 0u;
    bench_ns_t t;
    uint32_t e10;
    uint32_t e10_boot;
    uint32_t e10_store;
    uint32_t bootups;
    int stored;
    int w2;
    int w3;
    const char *boot_line;

    (void)state;
    stored = co_store_node_5(what, sizeof what); /* node 5's record in copy A, copy B erased */
    w2 = co_store_timed(CO_NODE, &lat2);          /* to copy B, which is blank */
    e10 = flash_erase_count(FLASH_LAYOUT_PARAM_A_SECTOR);
    t = bench_now();
    bench_reset(BENCH_RESET_PIN); /* newest in B: boot erases A */
    run_for(BENCH_MS(1500));
    e10_boot = flash_erase_count(FLASH_LAYOUT_PARAM_A_SECTOR) - e10;
    bootups = co_bootups(CO_NODE, t);
    boot_line = strstr(bench_console(), "boot: node 5, CANopen, parameters: copy B");
    e10 = flash_erase_count(FLASH_LAYOUT_PARAM_A_SECTOR);
    w3 = co_store_timed(CO_NODE, &lat3); /* to copy A: prepared at boot */
    e10_store = flash_erase_count(FLASH_LAYOUT_PARAM_A_SECTOR) - e10;
    snprintf(observed, sizeof observed,
             "%s; a store to the blank copy B answered 0x%02X in %.1f ms; reset: %u erase of copy A's sector at boot, "
             "%u boot-up, console %s; the store after it (to copy A) answered 0x%02X in %.1f ms with %u erases",
             what, w2, (double)lat2 * 1e-6, (unsigned)e10_boot, (unsigned)bootups,
             boot_line != NULL ? "\"boot: node 5, CANopen, parameters: copy B\"" : "without the boot line", w3,
             (double)lat3 * 1e-6, (unsigned)e10_store);
    finish("canopen-store-prepared-at-boot",
           "a reset after stores erases the copy the next store writes before the filters; that store (0x1010) then "
           "programs only and answers in < 50 ms (no ~1 s with interrupts masked)",
           stored && w2 == 0x60 && w3 == 0x60 && e10_boot == 1u && bootups == 1u && boot_line != NULL &&
               e10_store == 0u && lat3 < BENCH_MS(50));
}

/* The first frame of id at or after t, NULL without one. */
static const rx_log_t *co_first_after(uint32_t id, bench_ns_t t)
{
    uint32_t i;

    for (i = 0u; i < host.log_n; i++) {
        if (host.log[i].t >= t && host.log[i].f.id == id) {
            return &host.log[i];
        }
    }
    return NULL;
}

/* Word 0 of the parameter copy at base programmed from the test, as a
 * debugger would (the image idle in its main loop): the copy is no longer
 * blank, so the next boot erases it. */
static void co_dirty_copy(uint32_t base)
{
    flash_wr(0x40023C04u, 0x45670123u);
    flash_wr(0x40023C04u, 0xCDEF89ABu);
    flash_wr(0x40023C10u, (2u << 8) | 1u);
    flash_wr(base, 0u);
    run_for(BENCH_US(50));
    flash_wr(0x40023C10u, 0x80000000u);
}

/* Issue 22 item 17: a master that configures on boot-up sends its first SDO
 * right after it; the boot that erases a parameter copy must not leave the
 * node deaf then (no filters, interrupts masked). */
static void test_co_bootup_first_sdo(void **state)
{
    static const uint8_t up_1000[8] = {0x40u, 0x00u, 0x10u, 0u, 0u, 0u, 0u, 0u};
    char what[400];
    const rx_log_t *b = NULL;
    const rx_log_t *r = NULL;
    bench_ns_t t;
    uint32_t e;
    uint32_t e_boot;
    int stored;
    int code = 0;

    (void)state;
    stored = co_store_node_5(what, sizeof what); /* node 5 in copy A, copy B blank */
    co_dirty_copy(FLASH_LAYOUT_PARAM_B_BASE);
    e = flash_erase_count(FLASH_LAYOUT_PARAM_B_SECTOR);
    t = bench_now();
    bench_reset(BENCH_RESET_PIN);
    while (b == NULL && bench_now() - t < BENCH_S(2)) {
        run_for(BENCH_US(100));
        b = co_first_after(0x700u + CO_NODE, t);
    }
    if (b != NULL) {
        host_send(&host, 0x600u + CO_NODE, 8u, up_1000);
        code = co_sdo_answer(CO_NODE, b->t, BENCH_S(1), &r);
    }
    e_boot = flash_erase_count(FLASH_LAYOUT_PARAM_B_SECTOR) - e;
    snprintf(observed, sizeof observed,
             "%s; copy B made non-blank, pin reset: %u erase of copy B's sector at boot, boot-up %.1f ms after the "
             "reset; an SDO upload of 0x1000 sent 0.1 ms after the boot-up: %s %.2f ms after the boot-up",
             what, (unsigned)e_boot, b != NULL ? (double)(b->t - t) * 1e-6 : -1.0,
             (code & 0xE0) == 0x40 ? "answered" : "NOT answered (1 s)",
             r != NULL ? (double)(r->t - b->t) * 1e-6 : -1.0);
    finish("canopen-bootup-to-first-sdo",
           "a boot that erases a parameter copy sends its boot-up only when the node receives: an SDO sent right after "
           "the boot-up is answered (boot-up to answer measured)",
           stored && e_boot == 1u && b != NULL && (code & 0xE0) == 0x40);
}

/* Issue 22 item 18: two stores in one boot, a SYNC every 10 ms (TPDO2
 * answers each in OPERATIONAL): the answers' latency, the SYNCs without a
 * TPDO (frames lost while flash work masks interrupts), the heartbeat gap. */
static void test_co_store_twice(void **state)
{
    static const uint8_t save[8] = {0x23u, 0x10u, 0x10u, 1u, 0x73u, 0x61u, 0x76u, 0x65u};
    char what[400];
    bench_ns_t t0;
    bench_ns_t t_end;
    bench_ns_t ts[2] = {0u, 0u};
    bench_ns_t lat[2] = {BENCH_S(10), BENCH_S(10)};
    bench_ns_t hb_gap = 0u;
    bench_ns_t hb_last = 0u;
    int code[2] = {0, 0};
    uint32_t syncs = 0u;
    uint32_t tpdos;
    uint32_t hbs = 0u;
    uint32_t i;
    int stored;

    (void)state;
    stored = co_store_node_5(what, sizeof what); /* node 5 in copy A; the first store goes to the blank B */
    co_nmt(0x01u, CO_NODE);
    t0 = bench_now();
    for (i = 0u; i < 150u; i++) {
        if (i == 10u || i == 70u) {
            ts[i == 70u] = bench_now();
            host_send(&host, 0x600u + CO_NODE, 8u, save);
        }
        host_send(&host, 0x080u, 0u, NULL);
        syncs++;
        run_for(BENCH_MS(10));
    }
    t_end = bench_now();
    for (i = 0u; i < 2u; i++) {
        const rx_log_t *r = co_first_after(0x580u + CO_NODE, ts[i]);
        if (r != NULL && r->t < t_end) {
            code[i] = r->f.data[0];
            lat[i] = r->t - ts[i];
        }
    }
    tpdos = host_count(&host, 0x280u + CO_NODE, t0, t_end);
    for (i = 0u; i < host.log_n; i++) {
        const rx_log_t *r = &host.log[i];
        if (r->t >= t0 && r->t < t_end && r->f.id == 0x700u + CO_NODE) {
            if (hbs > 0u && r->t - hb_last > hb_gap) {
                hb_gap = r->t - hb_last;
            }
            hb_last = r->t;
            hbs++;
        }
    }
    snprintf(observed, sizeof observed,
             "%s; OPERATIONAL, 150 SYNCs 10 ms apart, 0x1010.1 \"save\" at 100 ms and 700 ms: answered 0x%02X in "
             "%.1f ms and 0x%02X in %.1f ms; TPDO2 %u of %u SYNCs (%u frames lost); %u heartbeats (100 ms), "
             "longest gap %.0f ms",
             what, code[0], (double)lat[0] * 1e-6, code[1], (double)lat[1] * 1e-6, (unsigned)tpdos,
             (unsigned)syncs, (unsigned)(syncs - tpdos), (unsigned)hbs, (double)hb_gap * 1e-6);
    finish("canopen-second-store-in-time",
           "a second store in one boot does not erase in the tick: both answered well within canopen's 0.3 s SDO "
           "timeout (< 100 ms); frames lost and the heartbeat gap measured",
           stored && code[0] == 0x60 && code[1] == 0x60 && lat[0] < BENCH_MS(100) && lat[1] < BENCH_MS(100) &&
               hbs > 0u);
}

/* Issue 22 item 18, issue 24: the heartbeat while the main loop erases the
 * copy the next store writes (prepare_next_store, interrupts masked). Node 5
 * OPERATIONAL, 0x1017 = 100 ms, a SYNC every 10 ms (TPDO2 answers each); the
 * producer period measured for 1 s; then a master's two stores back to back
 * (the second sent as the first is answered, so it waits for that erase):
 * each answer's time, the longest gap of 0x705 from the first store until
 * 3 periods after the second erase, against 3 producer periods, each saying
 * OPERATIONAL, and the SYNCs without a TPDO2 (frames lost). */
static void test_co_store_heartbeat_kept(void **state)
{
    static const uint8_t save[8] = {0x23u, 0x10u, 0x10u, 1u, 0x73u, 0x61u, 0x76u, 0x65u};
    const uint32_t period_ms = 100u;
    char what[400];
    bench_ns_t ts[2] = {0u, 0u};
    bench_ns_t lat[2] = {BENCH_S(10), BENCH_S(10)};
    bench_ns_t t0;
    bench_ns_t t1;
    bench_ns_t first = 0u;
    bench_ns_t last = 0u;
    bench_ns_t period;
    bench_ns_t gap = 0u;
    bench_ns_t next_sync;
    const rx_log_t *r = NULL;
    int code[2] = {0, 0};
    int stored;
    int w_hb;
    uint32_t n0 = 0u;
    uint32_t hbs = 0u;
    uint32_t not_op = 0u;
    uint32_t syncs = 0u;
    uint32_t tpdos;
    uint32_t erases;
    uint32_t k = 0u;
    uint32_t i;

    (void)state;
    stored = co_store_node_5(what, sizeof what); /* node 5 in copy A; the first store goes to the blank B */
    w_hb = co_sdo_write(CO_NODE, 0x1017u, 0u, period_ms, 2u, BENCH_MS(20));
    co_nmt(0x01u, CO_NODE);
    t0 = bench_now();
    run_for(BENCH_MS(1000));
    for (i = 0u; i < host.log_n; i++) { /* the producer period, no flash work */
        const rx_log_t *h = &host.log[i];
        if (h->t >= t0 && h->f.id == 0x700u + CO_NODE) {
            first = n0 == 0u ? h->t : first;
            last = h->t;
            n0++;
        }
    }
    period = n0 > 1u ? (last - first) / (n0 - 1u) : BENCH_MS(period_ms);
    erases = flash_erase_count(FLASH_LAYOUT_PARAM_A_SECTOR) + flash_erase_count(FLASH_LAYOUT_PARAM_B_SECTOR);
    t0 = bench_now();
    next_sync = t0;
    ts[0] = t0;
    host_send(&host, 0x600u + CO_NODE, 8u, save);
    while (bench_now() - t0 < BENCH_MS(1500)) {
        if (bench_now() >= next_sync) {
            host_send(&host, 0x080u, 0u, NULL);
            syncs++;
            next_sync += BENCH_MS(10);
        }
        run_for(BENCH_US(200));
        if (k < 2u) {
            r = co_first_after(0x580u + CO_NODE, ts[k]);
            if (r != NULL) {
                code[k] = r->f.data[0];
                lat[k] = r->t - ts[k];
                k++;
                if (k == 1u) { /* the master's next request as soon as the answer is in */
                    ts[1] = bench_now();
                    host_send(&host, 0x600u + CO_NODE, 8u, save);
                }
            }
        }
    }
    t1 = bench_now();
    erases = flash_erase_count(FLASH_LAYOUT_PARAM_A_SECTOR) + flash_erase_count(FLASH_LAYOUT_PARAM_B_SECTOR) - erases;
    tpdos = host_count(&host, 0x280u + CO_NODE, t0, t1);
    last = t0;
    for (i = 0u; i < host.log_n; i++) {
        const rx_log_t *h = &host.log[i];
        if (h->t >= t0 && h->t < t1 && h->f.id == 0x700u + CO_NODE) {
            gap = h->t - last > gap ? h->t - last : gap;
            last = h->t;
            hbs++;
            not_op += h->f.dlc != 1u || h->f.data[0] != 0x05u;
        }
    }
    gap = t1 - last > gap ? t1 - last : gap;
    snprintf(observed, sizeof observed,
             "%s; 0x1017 := %lu 0x%02X, OPERATIONAL, producer period %.1f ms, window %.0f ms; two stores back to back "
             "(0x1010.1 \"save\", the second sent as the first was answered), a SYNC every 10 ms: answered 0x%02X in "
             "%.1f ms and 0x%02X in %.1f ms (canopen's SDO timeout 300 ms); %lu erases of the parameter sectors; "
             "%lu heartbeats in %.1f s, longest gap %.1f ms, %lu not OPERATIONAL; TPDO2 %lu of %lu SYNCs (%lu frames "
             "lost)",
             what, (unsigned long)period_ms, w_hb, (double)period * 1e-6, 3.0 * (double)period * 1e-6, code[0],
             (double)lat[0] * 1e-6, code[1], (double)lat[1] * 1e-6, (unsigned long)erases, (unsigned long)hbs,
             (double)(t1 - t0) * 1e-9, (double)gap * 1e-6, (unsigned long)not_op, (unsigned long)tpdos,
             (unsigned long)syncs, (unsigned long)(syncs > tpdos ? syncs - tpdos : 0u));
    finish("store-heartbeat-kept",
           "two stores in one boot: each answered within canopen's 0.3 s SDO timeout, each followed by the erase "
           "of the next copy (2 erases), during which the heartbeat never pauses longer than a consumer's window of "
           "3 producer periods, nor longer than 1.5 periods (the erase's keeper follows the drive's phase, "
           "drive_heartbeat_age_us), and says OPERATIONAL (answer times, gap and frames lost measured)",
           stored && w_hb == 0x60 && n0 > 1u && code[0] == 0x60 && code[1] == 0x60 && lat[0] < BENCH_MS(300) &&
               lat[1] < BENCH_MS(300) && erases == 2u && hbs > 0u && gap <= 3u * period && 2u * gap <= 3u * period &&
               not_op == 0u);
}

/* The slots as the bootloader leaves them after a revert: slot A confirmed
 * (its image's header), slot B newer, installed and rejected as never
 * confirmed. Written through flash_slot.c from the test, the image not run. */
static int co_slots_reverted(void)
{
    static const uint32_t vectors[2] = {(uint32_t)FLASH_LAYOUT_SLOT_A_BASE + (uint32_t)FLASH_LAYOUT_VECTORS_OFFSET,
                                        (uint32_t)FLASH_LAYOUT_SLOT_B_BASE + (uint32_t)FLASH_LAYOUT_VECTORS_OFFSET};
    uint8_t slot;
    uint32_t i;
    uint32_t end = 0u;
    int ok = 1;

    world(0.0, NULL);
    flash_model_cut(-1, 1000u); /* the test's own erases, fast */
    for (slot = 0u; slot < 2u; slot++) {
        ok &= upd_load(vectors[slot]) > 0u && hal_slot_erase(port_slots, slot, 0u, &end) == HAAC_OK;
        for (i = 0u; i < IMAGE_HEADER_BYTES; i += 4u) {
            ok &= hal_slot_program(port_slots, slot, i, le32(&upd_img[i])) == HAAC_OK;
        }
        ok &= boot_install(port_slots, slot, 0) == HAAC_OK;
    }
    ok &= boot_confirm(port_slots, 0u) == HAAC_OK;
    ok &= hal_slot_program(port_slots, 1u, IMAGE_STATUS_OFFSET + BOOT_ST_REJECTED,
                           BOOT_REJECT_TAG | (uint32_t)BOOT_REASON_UNCONFIRMED) == HAAC_OK;
    flash_model_cut(-1, 1u);
    return ok && boot_report(port_slots, 0u) == BOOT_REASON_UNCONFIRMED;
}

/* A boot after a revert says so on CANopen: EMCY 0x6200 with the reason,
 * then EMCY 0x0000 (an event, no lasting error); no DBC FirmwareInfo, whose
 * id 0x704 is node 4's heartbeat on CANopen. */
static void test_co_revert_emcy(void **state)
{
    const rx_log_t *e = NULL;
    const rx_log_t *e0 = NULL;
    bench_ns_t t;
    uint32_t info;
    uint32_t reg = 0xFFu;
    int slots;
    int read;

    (void)state;
    slots = co_slots_reverted();
    bench_config_edit(co_boot_node_1);
    t = bench_now();
    bench_reset(BENCH_RESET_PIN);
    run_for(BENCH_MS(300));
    e = co_first_after(0x081u, t);
    if (e != NULL) {
        e0 = co_first_after(0x081u, e->t + 1u);
    }
    info = host_count(&host, 0x704u, t, bench_now());
    read = co_sdo_read(1u, 0x1001u, 0u, &reg);
    bench_config_edit(NULL);
    snprintf(observed, sizeof observed,
             "slots written as after a revert (A confirmed, B rejected: never confirmed): %s; after a pin reset on "
             "CANopen node 1: EMCY %s (code 0x%04X, register 0x%02X, reason %u, slot %u), then %s (code 0x%04X); "
             "frames on 0x704: %u; 0x1001 afterwards: %s 0x%02lX",
             slots ? "yes" : "NO", e != NULL ? "sent" : "NOT sent",
             e != NULL ? (unsigned)(e->f.data[0] | (e->f.data[1] << 8)) : 0u, e != NULL ? e->f.data[2] : 0u,
             e != NULL ? e->f.data[3] : 0u, e != NULL ? e->f.data[4] : 0u, e0 != NULL ? "EMCY" : "nothing",
             e0 != NULL ? (unsigned)(e0->f.data[0] | (e0->f.data[1] << 8)) : 0u, (unsigned)info,
             read ? "read" : "NOT read", (unsigned long)reg);
    finish("update-revert-emcy",
           "after a revert (the new image never confirmed) the CANopen node sends EMCY 0x6200 with the reason and "
           "the slot, then EMCY 0x0000; no DBC frame on 0x704",
           slots && e != NULL && e->f.dlc == 8u && (e->f.data[0] | (e->f.data[1] << 8)) == 0x6200 &&
               e->f.data[3] == BOOT_REASON_UNCONFIRMED && e->f.data[4] == 0u && e0 != NULL &&
               (e0->f.data[0] | (e0->f.data[1] << 8)) == 0 && info == 0u && read && reg == 0u);
}

/* Parameters survive an update: node 3 and the DBC protocol stored over
 * CANopen's SDO; the image then runs the DBC protocol as node 3, takes an
 * update on node 3's ids and resets into it; node 3 on DBC again, and no
 * parameter sector erased during the update. */
static void test_co_update_keeps_parameters(void **state)
{
    const uint32_t off3 = HAAC_CAN_NODE_OFFSET(3u);
    upd_run_t u;
    upd_ack_t a;
    bench_ns_t t;
    uint32_t size;
    uint32_t e_params;
    uint32_t hb_before;
    uint32_t hb_after;
    int erased;
    int w_node;
    int w_proto;
    int w_store;
    int activated = 0;
    uint32_t resets;
    uint32_t infos;

    (void)state;
    memset(&u, 0, sizeof u);
    world(0.0, NULL);
    flash_model_cut(-1, 1000u);
    erased = hal_nvm_erase(&port_nvm, 0u) == HAAC_OK && hal_nvm_erase(&port_nvm, 1u) == HAAC_OK;
    flash_model_cut(-1, 1u);
    bench_config_edit(co_boot_node_1);
    bench_reset(BENCH_RESET_PIN);
    run_for(BENCH_MS(300));
    w_node = co_sdo_write(1u, 0x2000u, 0u, 3u, 1u, BENCH_MS(20));
    w_proto = co_sdo_write(1u, 0x2001u, 0u, 0u, 1u, BENCH_MS(20)); /* 0: the DBC protocol */
    w_store = co_sdo_write(1u, 0x1010u, 1u, 0x65766173u, 4u, BENCH_S(3));
    bench_config_edit(NULL);
    run_for(BENCH_MS(500)); /* the main loop's erase after the store */
    t = bench_now();
    bench_reset(BENCH_RESET_PIN);
    run_for(BENCH_MS(500));
    hb_before = host_count(&host, HAAC_CAN_HEARTBEAT_FRAME_ID + off3, t, bench_now());
    size = upd_load((uint32_t)FLASH_LAYOUT_SLOT_B_BASE + (uint32_t)FLASH_LAYOUT_VECTORS_OFFSET);
    e_params = flash_erase_count(FLASH_LAYOUT_PARAM_A_SECTOR) + flash_erase_count(FLASH_LAYOUT_PARAM_B_SECTOR);
    upd_off = off3;
    if (size > 0u) {
        u = upd_transfer(size, size);
    }
    if (u.begin_ok && u.verify_result == 0) {
        memset(&a, 0, sizeof a);
        a.log_at = host.log_n;
        upd_end(2u, 0u);
        activated = upd_next_ack(&a, BENCH_MS(100)) && a.op == 4 && a.result == 0;
    }
    upd_off = 0u;
    e_params = flash_erase_count(FLASH_LAYOUT_PARAM_A_SECTOR) + flash_erase_count(FLASH_LAYOUT_PARAM_B_SECTOR) - e_params;
    t = bench_now();
    resets = bench_reset_count(BENCH_RESET_SOFTWARE);
    run_for(BENCH_MS(500)); /* the reset into the update and a boot */
    resets = bench_reset_count(BENCH_RESET_SOFTWARE) - resets;
    hb_after = host_count(&host, HAAC_CAN_HEARTBEAT_FRAME_ID + off3, t, bench_now());
    infos = host_count(&host, HAAC_CAN_BOOT_INFO_FRAME_ID + off3, t, bench_now());
    snprintf(observed, sizeof observed,
             "parameter sectors erased%s; node 1 on CANopen: 0x2000 := 3 0x%02X, 0x2001 := 0 (DBC) 0x%02X, save 0x%02X; "
             "reset: %u heartbeats of DBC node 3 in 500 ms; update on node 3's ids: %lu B, erase %s, verify %d "
             "(reason %d), activate %s; parameter sectors erased %lu times meanwhile; %u software reset, then %u "
             "BootInfo and %u heartbeats of DBC node 3 in 500 ms",
             erased ? "" : " (FAILED)", w_node, w_proto, w_store, (unsigned)hb_before, (unsigned long)size,
             u.begin_ok ? "acked" : "NOT acked", u.verify_result, u.verify_reason, activated ? "acked" : "NO",
             (unsigned long)e_params, (unsigned)resets, (unsigned)infos, (unsigned)hb_after);
    finish("update-keeps-parameters",
           "node-ID 3 and the DBC protocol, stored over CANopen, are in force before and after an update received on "
           "node 3's ids; the update erases no parameter sector",
           erased && w_node == 0x60 && w_proto == 0x60 && w_store == 0x60 && hb_before > 0u && u.begin_ok &&
               u.verify_result == 0 && activated && e_params == 0u && resets == 1u && infos == 1u && hb_after > 0u);
}

/* The heartbeat during CiA 302-3's clear (0x1F51 = 3: the main loop erases
 * all four sectors of slot B, 1 s each): node 1 on CANopen, 0x1017 = 100 ms;
 * the longest gap of 0x701 against 3 producer periods, each saying
 * PRE-OPERATIONAL; then 0x1F57 says cleared. */
static void test_co_update_heartbeat_kept(void **state)
{
    const uint32_t period_ms = 100u;
    uint32_t i;
    uint32_t hbs = 0u;
    uint32_t not_preop = 0u;
    uint32_t status = 0xFFFFFFFFu;
    uint32_t erases;
    int w_hb;
    int w_clear;
    int read;
    bench_ns_t t0;
    bench_ns_t t1;
    bench_ns_t last;
    bench_ns_t gap = 0u;

    (void)state;
    world(0.0, NULL);
    bench_config_edit(co_boot_node_1);
    bench_reset(BENCH_RESET_PIN);
    run_for(BENCH_MS(300));
    w_hb = co_sdo_write(1u, 0x1017u, 0u, period_ms, 2u, BENCH_MS(20));
    run_for(BENCH_MS(300));
    erases = flash_erase_count(8) + flash_erase_count(9) + flash_erase_count(10) + flash_erase_count(11);
    t0 = bench_now();
    w_clear = co_sdo_write(1u, 0x1F51u, 1u, 3u, 1u, BENCH_MS(20));
    run_for(BENCH_MS(4500));
    t1 = bench_now();
    read = co_sdo_read(1u, 0x1F57u, 1u, &status);
    erases = flash_erase_count(8) + flash_erase_count(9) + flash_erase_count(10) + flash_erase_count(11) - erases;
    bench_config_edit(NULL);
    last = t0;
    for (i = 0u; i < host.log_n; i++) {
        const rx_log_t *r = &host.log[i];
        if (r->t >= t0 && r->t < t1 && r->f.id == 0x701u) {
            gap = r->t - last > gap ? r->t - last : gap;
            last = r->t;
            hbs++;
            not_preop += r->f.dlc != 1u || r->f.data[0] != 0x7Fu;
        }
    }
    gap = t1 - last > gap ? t1 - last : gap;
    snprintf(observed, sizeof observed,
             "node 1: 0x1017 := %lu 0x%02X, 0x1F51 := 3 0x%02X; %lu sector erases of slot B; %lu heartbeats in %.1f s, "
             "longest gap %.1f ms (window %lu ms), %lu not PRE-OPERATIONAL; then 0x1F57 %s 0x%08lX",
             (unsigned long)period_ms, w_hb, w_clear, (unsigned long)erases, (unsigned long)hbs,
             (double)(t1 - t0) * 1e-9, (double)gap * 1e-6, (unsigned long)(3u * period_ms), (unsigned long)not_preop,
             read ? "read" : "NOT read", (unsigned long)status);
    finish("update-heartbeat-kept",
           "during CiA 302-3's clear of slot B (four sector erases, 1 s each) the CANopen heartbeat never pauses "
           "longer than a consumer's window of 3 producer periods and says PRE-OPERATIONAL; 0x1F57 then says cleared",
           w_hb == 0x60 && w_clear == 0x60 && erases == 4u && hbs > 0u && gap <= BENCH_MS(3u * period_ms) &&
               not_preop == 0u && read && (status & 1u) == 0u && ((status >> 16) & 0xFFu) == UPDATE_CLEARED);
}

/* ------------- power cut at each step of an update (CANopen bench, DBC node 3) */

static uint8_t pc_flash[FLASH_MODEL_SIZE]; /* the flash each round starts from */
static const uint32_t pc_vectors[2] = {(uint32_t)FLASH_LAYOUT_SLOT_A_BASE + (uint32_t)FLASH_LAYOUT_VECTORS_OFFSET,
                                       (uint32_t)FLASH_LAYOUT_SLOT_B_BASE + (uint32_t)FLASH_LAYOUT_VECTORS_OFFSET};

typedef struct {
    uint32_t board_id;
    uint32_t boots;
    haac_err_t err;
    boot_result_t r;
} pc_boot_t;

static pc_boot_t pc_boot;

void bench_mmio_write(uint32_t addr, uint32_t value); /* the firmware's reg_write on the bench (mmio.h) */

/* The bootloader after every reset (boot_main.c's decision, with its trial
 * and reject words): VTOR to the chosen slot's vectors. */
static void pc_bootloader(void *ctx)
{
    pc_boot_t *b = ctx;

    memset(&b->r, 0, sizeof b->r);
    b->err = boot_decide(port_slots, b->board_id, pc_vectors, image_public_key, 0u, &b->r);
    b->boots++;
    if (b->err == HAAC_OK && b->r.slot < 2u) {
        bench_mmio_write(SCB_VTOR, pc_vectors[b->r.slot]);
    }
}

/* The whole signed image for slot into it, installed and confirmed. */
static int pc_write_slot(uint8_t slot)
{
    uint32_t size = upd_load(pc_vectors[slot]);
    uint32_t off = 0u;
    uint32_t i;
    int ok = size > 0u;

    while (ok && off < size + IMAGE_CODE_OFFSET) {
        ok = hal_slot_erase(port_slots, slot, off, &off) == HAAC_OK;
    }
    for (i = 0u; ok && i < size; i += 4u) {
        uint32_t to = i < IMAGE_HEADER_BYTES ? i : i + (IMAGE_CODE_OFFSET - IMAGE_HEADER_BYTES);
        ok = hal_slot_program(port_slots, slot, to, le32(&upd_img[i])) == HAAC_OK;
    }
    return ok && boot_install(port_slots, slot, 0) == HAAC_OK && boot_confirm(port_slots, slot) == HAAC_OK;
}

typedef struct {
    uint32_t ops;         /* flash operations from UpdateBegin to the end of the round */
    uint32_t ops_data;    /* ... up to the verify's ack (erase and words) */
    int cut;              /* the power went */
    int booted;           /* the bootloader found a valid image after the power came back */
    uint8_t slot;         /* ... in this slot */
    uint8_t trial;
    uint32_t hbs;         /* heartbeats of DBC node 3 after it */
    int info_slot;        /* its FirmwareInfo's slot, -1: none */
} pc_round_t;

/* The round that cuts at every chosen operation (pc_fork_hook): at each,
 * the process forks; the child takes the power cut there and checks the
 * boot after it, the parent goes on uncut. Kinds: 0 erase, 1 data word,
 * 2 install word, 3 first boot (trial, confirm). */
#define PC_KINDS 4u
#define PC_JOBS_MAX 8u
typedef struct {
    uint32_t ops0;                 /* flash_model_ops() at UpdateBegin */
    uint32_t install;              /* the install word's operation (the reference round's ops_data - 1) */
    uint32_t stride;               /* every stride-th data word, the first and last always (1: all) */
    uint32_t jobs;                 /* children at once */
    uint32_t data_seen;            /* data words so far */
    uint32_t running;
    pid_t pid[PC_JOBS_MAX];
    uint32_t op[PC_JOBS_MAX];
    uint8_t kind[PC_JOBS_MAX];
    uint32_t tried[PC_KINDS], survived[PC_KINDS];
    uint32_t on_a, on_b, on_trial; /* the slot a surviving cut booted */
    uint32_t forks_failed;
    long bad[8];                   /* the first operations whose cut did not survive */
    uint32_t n_bad;
} pc_fork_t;

static pc_fork_t pc_fork;
static int pc_child;               /* this process is a child that took the cut */

/* The child's exit code from its round: bit 0 survived, bit 1 slot B, bit 2 on trial. */
static int pc_child_code(const pc_round_t *p, uint32_t violations0)
{
    int ok = p->cut && p->booted && p->hbs > 0u && p->info_slot == p->slot && bench_violations() == violations0;

    return (ok ? 1 : 0) | (p->slot == 1u ? 2 : 0) | (p->trial ? 4 : 0);
}

static void pc_reap(pc_fork_t *f)
{
    int status = 0;
    pid_t pid = wait(&status);
    uint32_t i;

    for (i = 0u; i < f->running; i++) {
        if (f->pid[i] == pid) {
            int code = WIFEXITED(status) ? WEXITSTATUS(status) : 0;
            f->survived[f->kind[i]] += (uint32_t)(code & 1);
            if ((code & 1) == 0 && f->n_bad < 8u) {
                f->bad[f->n_bad++] = (long)f->op[i];
            }
            f->on_b += (code & 3) == 3;
            f->on_a += (code & 3) == 1;
            f->on_trial += (code & 5) == 5;
            f->running--;
            f->pid[i] = f->pid[f->running];
            f->op[i] = f->op[f->running];
            f->kind[i] = f->kind[f->running];
            return;
        }
    }
}

/* At the end of each flash operation of the round: fork at a chosen one;
 * the child returns 1 (the cut), the parent 0. */
static int pc_fork_hook(void *ctx, int erase)
{
    pc_fork_t *f = ctx;
    uint32_t k = flash_model_ops() - f->ops0 - 1u;
    uint8_t kind = erase ? 0u : k < f->install ? 1u : k == f->install ? 2u : 3u;
    pid_t pid;

    if (kind == 1u) {
        uint32_t d = f->data_seen++;
        if (d % f->stride != 0u && k + 1u != f->install) {
            return 0;
        }
    }
    while (f->running >= f->jobs) {
        pc_reap(f);
    }
    fflush(NULL);
    pid = fork();
    if (pid == 0) {
        pc_child = 1;
        flash_model_cut_hook(NULL, NULL);
        usart_model_char_ns(1u); /* the boot's console lines without their 50 ms of polling */
        return 1;
    }
    f->tried[kind]++;
    if (pid < 0) {
        f->forks_failed++;
        return 0;
    }
    f->pid[f->running] = pid;
    f->op[f->running] = k;
    f->kind[f->running] = kind;
    f->running++;
    return 0;
}

/* One round from the saved flash: boot slot A, update to slot B on DBC
 * node 3's ids, activate, run until the new image confirmed itself; the
 * power cut at operation cut_at (-1: none) of that, or (fork) at every
 * operation pc_fork chooses, each in a child; then power on again, until
 * the drive's FirmwareInfo and a heartbeat of node 3 (700 ms at most). A
 * child ends here with its verdict (pc_child_code). */
static pc_round_t pc_round(long cut_at, uint32_t size, pc_fork_t *fork_at)
{
    const uint32_t off3 = HAAC_CAN_NODE_OFFSET(3u);
    pc_round_t p;
    upd_run_t u;
    upd_ack_t a;
    const rx_log_t *info = NULL;
    uint32_t ops0;
    uint32_t violations0 = bench_violations();
    uint32_t seen = 0u;
    bench_ns_t t;

    memset(&p, 0, sizeof p);
    flash_model_cut(-1, 1u);
    flash_model_load(pc_flash);
    bench_power_on();
    run_for(BENCH_MS(500));
    ops0 = flash_model_ops();
    flash_model_cut(cut_at, 1u);
    if (fork_at != NULL) {
        fork_at->ops0 = ops0;
        fork_at->data_seen = 0u;
        flash_model_cut_hook(pc_fork_hook, fork_at);
    }
    upd_off = off3;
    u = upd_transfer(size, size);
    p.ops_data = flash_model_ops() - ops0;
    if (!flash_model_cut_done() && u.verify_result == 0) {
        memset(&a, 0, sizeof a);
        a.log_at = host.log_n;
        upd_end(2u, 0u);
        (void)upd_next_ack(&a, BENCH_MS(100));
    }
    upd_off = 0u;
    for (t = bench_now(); bench_now() - t < BENCH_MS(1500) && !flash_model_cut_done();) {
        run_for(BENCH_US(500)); /* the reset, the boot, the confirm */
    }
    flash_model_cut_hook(NULL, NULL);
    p.ops = flash_model_ops() - ops0;
    p.cut = flash_model_cut_done();
    flash_model_cut(-1, 1u); /* the power comes back */
    bench_power_on();
    t = bench_now();
    p.info_slot = -1;
    while (bench_now() - t < BENCH_MS(700) && (info == NULL || p.hbs == 0u)) {
        run_for(BENCH_MS(2));
        for (; seen < host.log_n; seen++) {
            if (host.log[seen].t >= t && host.log[seen].f.id == HAAC_CAN_FIRMWARE_INFO_FRAME_ID + off3) {
                info = &host.log[seen];
            }
            p.hbs += host.log[seen].t >= t && host.log[seen].f.id == HAAC_CAN_HEARTBEAT_FRAME_ID + off3;
        }
    }
    p.booted = pc_boot.err == HAAC_OK && pc_boot.r.slot < 2u && pc_boot.r.verdict[pc_boot.r.slot] == IMAGE_OK;
    p.slot = pc_boot.r.slot;
    p.trial = pc_boot.r.trial;
    if (info != NULL) {
        p.info_slot = info->f.data[0];
    }
    if (pc_child) {
        _exit(pc_child_code(&p, violations0));
    }
    return p;
}

/* A power cut at every flash operation of an update and of the new image's
 * first boot: the erase, every data word (PORT_CUT_STRIDE > 1: every
 * stride-th, the first and the last), the install word, the bootloader's
 * trial word and the image's confirm; and a power cycle after it. The round
 * forks at each (PORT_CUT_JOBS children at once, 2 by default): after each
 * cut the bootloader finds a valid image (SHA-256 and signature), the drive
 * runs it as DBC node 3 (the stored node-ID and protocol kept), and its
 * FirmwareInfo names the slot the bootloader chose. */
static void test_co_update_power_cut(void **state)
{
    static const char *const kind_name[PC_KINDS] = {"erase", "data words", "install", "first boot"};
    pc_round_t ref;
    pc_round_t p;
    uint32_t k;
    uint32_t size;
    uint32_t tried = 0u;
    uint32_t survived = 0u;
    int setup;
    int w_store;
    char line[160];
    const char *env;
    struct timespec w0;
    struct timespec w1;
    struct rusage ru;

    (void)state;
    world(0.0, NULL);
    flash_model_cut(-1, 1000u); /* the test's own erases, fast */
    setup = hal_nvm_erase(&port_nvm, 0u) == HAAC_OK && hal_nvm_erase(&port_nvm, 1u) == HAAC_OK && pc_write_slot(0u);
    flash_model_cut(-1, 1u);
    size = upd_load(pc_vectors[1]);
    pc_boot.board_id = le32(&upd_img[12]);
    pc_boot.boots = 0u;
    bench_set_boot_hook(pc_bootloader, &pc_boot);
    bench_config_edit(co_boot_node_1);
    bench_reset(BENCH_RESET_PIN);
    run_for(BENCH_MS(300));
    setup &= co_sdo_write(1u, 0x2000u, 0u, 3u, 1u, BENCH_MS(20)) == 0x60;
    setup &= co_sdo_write(1u, 0x2001u, 0u, 0u, 1u, BENCH_MS(20)) == 0x60; /* 0: the DBC protocol */
    w_store = co_sdo_write(1u, 0x1010u, 1u, 0x65766173u, 4u, BENCH_S(3));
    bench_config_edit(NULL);
    run_for(BENCH_MS(500)); /* the main loop's erase after the store */
    flash_model_save(pc_flash);

    ref = pc_round(-1, size, NULL);
    memset(&pc_fork, 0, sizeof pc_fork);
    env = getenv("PORT_CUT_STRIDE");
    pc_fork.stride = env != NULL && atoi(env) > 0 ? (uint32_t)atoi(env) : PORT_CUT_STRIDE_DEFAULT;
    env = getenv("PORT_CUT_JOBS");
    pc_fork.jobs = env != NULL && atoi(env) > 0 ? (uint32_t)atoi(env) : 2u;
    pc_fork.jobs = pc_fork.jobs < PC_JOBS_MAX ? pc_fork.jobs : PC_JOBS_MAX;
    pc_fork.install = ref.ops_data - 1u;
    clock_gettime(CLOCK_MONOTONIC, &w0);
    p = ref.ops_data > 2u ? pc_round(-1, size, &pc_fork) : ref; /* the parent's round, uncut */
    while (pc_fork.running > 0u) {
        pc_reap(&pc_fork);
    }
    clock_gettime(CLOCK_MONOTONIC, &w1);
    for (k = 0u; k < PC_KINDS; k++) {
        tried += pc_fork.tried[k];
        survived += pc_fork.survived[k];
    }
    getrusage(RUSAGE_CHILDREN, &ru);
    printf("power cuts: %lu of %lu operations cut (stride %lu), %lu survived, in %.1f s wall (%lu jobs), "
           "children's CPU %.1f s\n",
           (unsigned long)tried, (unsigned long)p.ops, (unsigned long)pc_fork.stride, (unsigned long)survived,
           (double)(w1.tv_sec - w0.tv_sec) + 1e-9 * (double)(w1.tv_nsec - w0.tv_nsec), (unsigned long)pc_fork.jobs,
           (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec));
    snprintf(observed, sizeof observed,
             "setup %s, store 0x%02X; uncut: %lu operations (%lu to the verify), boots %c%s as node 3, info slot %d; "
             "the power cut at %lu of them (data words: %s%lu%s), each in a forked run:",
             setup ? "ok" : "FAILED", w_store, (unsigned long)ref.ops, (unsigned long)ref.ops_data,
             "AB?"[ref.slot < 2u ? ref.slot : 2u], ref.trial ? " on trial" : "", ref.info_slot, (unsigned long)tried,
             pc_fork.stride == 1u ? "all " : "every ", (unsigned long)(pc_fork.stride == 1u ? pc_fork.tried[1] : pc_fork.stride),
             pc_fork.stride == 1u ? "" : "th, the first and the last");
    for (k = 0u; k < PC_KINDS; k++) {
        snprintf(line, sizeof line, "%s %s %lu/%lu", k == 0u ? "" : ",", kind_name[k],
                 (unsigned long)pc_fork.survived[k], (unsigned long)pc_fork.tried[k]);
        strncat(observed, line, sizeof observed - strlen(observed) - 1u);
    }
    snprintf(line, sizeof line, "; then booted A %lu, B %lu (%lu on trial); the parent's round boots %c%s; %lu of %lu "
             "cuts survived",
             (unsigned long)pc_fork.on_a, (unsigned long)pc_fork.on_b, (unsigned long)pc_fork.on_trial,
             "AB?"[p.slot < 2u ? p.slot : 2u], p.trial ? " on trial" : "", (unsigned long)survived,
             (unsigned long)tried);
    strncat(observed, line, sizeof observed - strlen(observed) - 1u);
    for (k = 0u; k < pc_fork.n_bad; k++) {
        snprintf(line, sizeof line, "%s%ld", k == 0u ? "; not survived at " : " ", pc_fork.bad[k]);
        strncat(observed, line, sizeof observed - strlen(observed) - 1u);
    }
    bench_set_boot_hook(NULL, NULL);
    finish("update-power-cut-every-operation",
           "the power cut at every flash operation of an update and of the first boot (the erase, the data words, "
           "the install word, the bootloader's trial word, the confirm) and a power cycle after it: each time the "
           "bootloader finds a valid image and the drive runs it as the stored DBC node 3, reporting that slot "
           "(counts per kind: survived/cut)",
           setup && w_store == 0x60 && size > 0u && ref.booted && ref.slot == 1u && !ref.trial && ref.hbs > 0u &&
               ref.info_slot == 1 && p.booted && p.slot == 1u && !p.trial && p.hbs > 0u && p.info_slot == 1 &&
               pc_fork.forks_failed == 0u && pc_fork.tried[0] > 0u && pc_fork.tried[1] > 1u &&
               pc_fork.tried[2] == 1u && pc_fork.tried[3] >= 2u && survived == tried);
}

/* ------------------------------------- the update's time into each slot */

/* Issue 24's 64 KiB time into slot A and into slot B (DBC benches): the
 * image runs from the other slot (the test plays the bootloader, that slot
 * confirmed) and takes the image linked for the target. Slot A's first
 * sector is 64 KiB (550 ms), B's 128 KiB (1 s): the erase before the
 * first word differs. Measured: the erase's ack, the ack of the first 64 KiB
 * of code with header and trailer, the whole image. */
static void test_update_time_per_slot(void **state)
{
    static const uint8_t order[2] = {1u, 0u}; /* B, then A */
    upd_run_t u[2];
    uint32_t size[2] = {0u, 0u};
    uint32_t erases[2] = {0u, 0u};
    uint8_t ran[2] = {0xFFu, 0xFFu};
    int written[2] = {0, 0};
    bench_ns_t total[2] = {0u, 0u};
    uint32_t k;
    uint32_t s;

    (void)state;
    memset(u, 0, sizeof u);
    for (k = 0u; k < 2u; k++) {
        uint8_t target = order[k];
        uint32_t e0 = 0u;
        bench_ns_t t0;
        world(0.0, NULL);
        flash_model_cut(-1, 1000u); /* the test's own erases, fast */
        written[k] = pc_write_slot((uint8_t)(1u - target));
        flash_model_cut(-1, 1u);
        pc_boot.board_id = le32(&upd_img[12]);
        bench_set_boot_hook(pc_bootloader, &pc_boot);
        bench_reset(BENCH_RESET_PIN);
        (void)wait_state(STATE_IDLE, BENCH_MS(500));
        ran[k] = pc_boot.r.slot;
        size[k] = upd_load(pc_vectors[target]);
        for (s = 0u; s < 12u; s++) {
            e0 += flash_erase_count((int)s);
        }
        t0 = bench_now();
        if (size[k] > 0u) {
            u[k] = upd_transfer(size[k], size[k]);
        }
        total[k] = bench_now() - t0;
        for (s = 0u; s < 12u; s++) {
            erases[k] += flash_erase_count((int)s);
        }
        erases[k] -= e0;
        bench_set_boot_hook(NULL, NULL);
    }
    snprintf(observed, sizeof observed,
             "slot B (first sector 128 KiB), running %c: %lu B, %lu sector erases acked after %.0f ms, the first 64 KiB "
             "(%lu B) acked %.2f s after UpdateBegin, verified (result %d) %.2f s after it; slot A (first sector 64 "
             "KiB), running %c: %lu B, %lu sector erases acked after %.0f ms, the first 64 KiB acked after %.2f s, "
             "verified (result %d) after %.2f s",
             "AB?"[ran[0] < 2u ? ran[0] : 2u], (unsigned long)size[0], (unsigned long)erases[0],
             (double)u[0].erase_ns * 1e-6, (unsigned long)UPD_64K_BYTES, (double)u[0].first_64k_ns * 1e-9,
             u[0].verify_result, (double)total[0] * 1e-9, "AB?"[ran[1] < 2u ? ran[1] : 2u], (unsigned long)size[1],
             (unsigned long)erases[1], (double)u[1].erase_ns * 1e-6, (double)u[1].first_64k_ns * 1e-9,
             u[1].verify_result, (double)total[1] * 1e-9);
    finish("update-time-per-slot",
           "a whole update into slot B (running A) and into slot A (running B), each verified; the erase, the first "
           "64 KiB and the whole image timed per slot (reported, not asserted)",
           written[0] && written[1] && ran[0] == 0u && ran[1] == 1u && size[0] > 0u && size[1] > 0u &&
               u[0].verify_result == 0 && u[1].verify_result == 0);
}

/* The update's data during the erase (flash_nvm.h, docs/update.md "Data
 * during the erase"), two whole updates into slot B while the sector is
 * still erased: on the node's UpdateData with a frame lost (the gap answered
 * once with EProto, the frames resent), then as a group stream rewound by 20
 * frames (the frames it has ignored, no EProto). Each time the drive
 * acknowledges data before it has programmed a word (it holds it in RAM)
 * and the slot verifies byte for byte. */
static void test_update_data_during_erase(void **state)
{
    static const char *const what[2] = {"UpdateData, frame 2000 lost", "group stream, rewound after frame 3000"};
    upd_run_t u[2];
    uint32_t size = 0u;
    uint32_t code;
    bench_ns_t total[2] = {0u, 0u};
    int same[2] = {0, 0};
    int ok = 1;
    char line[400];
    uint32_t k;

    (void)state;
    memset(u, 0, sizeof u);
    observed[0] = '\0';
    for (k = 0u; k < 2u; k++) {
        bench_ns_t t0;
        size = upd_world_slot_b(&code);
        if (size == 0u) {
            break;
        }
        upd_lose_frame = k == 0u ? 2000u : UINT32_MAX; /* about 0.25 s into the 1 s erase */
        upd_group = k == 1u;
        upd_rewind_after = k == 1u ? 3000u : UINT32_MAX;
        t0 = bench_now();
        u[k] = upd_transfer(size, size);
        total[k] = bench_now() - t0;
        upd_lose_frame = UINT32_MAX;
        upd_group = 0;
        upd_rewind_after = UINT32_MAX;
        same[k] = u[k].verify_result == 0 && upd_slot_b_same(code);
        snprintf(line, sizeof line,
                 "%s%s: begin acked after %.0f ms; %lu B acknowledged before the first word was programmed; %lu "
                 "EProto answer(s); the first 64 KiB acked %.2f s after UpdateBegin; verified (result %d) %.2f s after "
                 "it; slot B byte-equal: %s",
                 k > 0u ? "; " : "", what[k], (double)u[k].erase_ns * 1e-6, (unsigned long)u[k].held_to,
                 (unsigned long)u[k].naks, (double)u[k].first_64k_ns * 1e-9, u[k].verify_result,
                 (double)total[k] * 1e-9, same[k] ? "yes" : "NO");
        strncat(observed, line, sizeof observed - strlen(observed) - 1u);
        ok &= u[k].begin_ok && u[k].naks == (k == 0u ? 1u : 0u) &&
              u[k].held_to > (k == 0u ? 2000u : 3000u) * UPDATE_BYTES_PER_FRAME && same[k];
    }
    finish("update-data-during-erase",
           "data acknowledged while the slot's sector is erased: beyond a frame lost meanwhile (answered once with "
           "EProto, resent), and as a group stream rewound meanwhile (its repeated frames ignored); each image "
           "verified and written byte for byte",
           size > 0u && ok);
}

/* ------------------------------------------- the trace (issue 25) */

#if HAAC_TRACE
/* TraceAck.Request: TraceChannel, TraceTrigger, TraceArm's Cmd + 2, TraceRead, Boot */
#define TR_REQ_CHANNEL 1u
#define TR_REQ_TRIGGER 2u
#define TR_REQ_ARM (2u + DRIVE_TRACE_CMD_ARM)
#define TR_REQ_STATUS (2u + DRIVE_TRACE_CMD_STATUS)
#define TR_REQ_READ 7u
#define TR_REQ_BOOT 8u
#define TR_SIG_S1 1u
#define TR_SIG_SEQ 9u
#define TR_SIG_STATE 10u

static uint8_t tr_buf[16384];

typedef struct {
    uint32_t size;     /* bytes of the readout */
    uint32_t frames;   /* TraceData frames taken */
    uint32_t windows;
    uint32_t retries;  /* windows asked for again */
    bench_ns_t t0, t1; /* the first request, the last TraceData frame */
} tr_readout_t;

static uint32_t tr_word(uint32_t w)
{
    const uint8_t *p = &tr_buf[4u * w];
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* The first TraceAck for request in the host's log from entry *from on (waiting up to wait). */
static int tr_ack(uint8_t request, uint32_t *from, bench_ns_t wait, struct haac_can_trace_ack_t *a)
{
    bench_ns_t end = bench_now() + wait;

    for (;;) {
        for (; *from < host.log_n; (*from)++) {
            const can_frame_t *f = &host.log[*from].f;
            if (f->id == HAAC_CAN_TRACE_ACK_FRAME_ID && f->data[0] == request &&
                haac_can_trace_ack_unpack(a, f->data, f->dlc) == 0) {
                (*from)++;
                return 1;
            }
        }
        if (bench_now() >= end) {
            return 0;
        }
        run_for(BENCH_US(250));
    }
}

/* A request and its TraceAck's result (-128: no answer), *value its value. */
static int tr_request(uint32_t id, uint8_t dlc, const uint8_t *buf, uint8_t request, uint32_t *value)
{
    struct haac_can_trace_ack_t a;
    uint32_t from = host.log_n;

    host_send(&host, id, dlc, buf);
    if (!tr_ack(request, &from, BENCH_MS(50), &a)) {
        return -128;
    }

    if (value != NULL) {
        *value = a.value;
    }
    return a.result;
}

static int tr_channel(uint8_t slot, uint32_t source)
{
    struct haac_can_trace_channel_t m = {slot, source};
    uint8_t buf[HAAC_CAN_TRACE_CHANNEL_LENGTH];

    (void)haac_can_trace_channel_pack(buf, &m, sizeof buf);
    return tr_request(HAAC_CAN_TRACE_CHANNEL_FRAME_ID, sizeof buf, buf, TR_REQ_CHANNEL, NULL);
}

static int tr_trigger(uint8_t kind, uint8_t channel, uint8_t direction, uint32_t level)
{
    struct haac_can_trace_trigger_t m = {kind, channel, direction, level};
    uint8_t buf[HAAC_CAN_TRACE_TRIGGER_LENGTH];

    (void)haac_can_trace_trigger_pack(buf, &m, sizeof buf);
    return tr_request(HAAC_CAN_TRACE_TRIGGER_FRAME_ID, sizeof buf, buf, TR_REQ_TRIGGER, NULL);
}

/* TraceArm with cmd; *value the records (may be NULL). */
static int tr_arm(uint8_t cmd, uint8_t channels, uint8_t pre_pct, uint16_t decimation, uint32_t *value)
{
    struct haac_can_trace_arm_t m = {cmd, channels, TRACE_SAMPLE, pre_pct, decimation};
    uint8_t buf[HAAC_CAN_TRACE_ARM_LENGTH];

    (void)haac_can_trace_arm_pack(buf, &m, sizeof buf);
    return tr_request(HAAC_CAN_TRACE_ARM_FRAME_ID, sizeof buf, buf, (uint8_t)(2u + cmd), value);
}

/* Channels sources[0..n) in slots 0.., the trigger, the arm: 1 if all acked HAAC_OK. */
static int tr_setup(const uint32_t *sources, uint8_t n, uint8_t kind, uint8_t pre_pct)
{
    uint8_t i;

    for (i = 0; i < n; i++) {
        if (tr_channel(i, sources[i]) != 0) {
            return 0;
        }
    }
    return tr_trigger(kind, 0u, TRACE_RISING, 0u) == 0 && tr_arm(DRIVE_TRACE_CMD_ARM, n, pre_pct, 1u, NULL) == 0;
}

/* The whole readout of buffer into tr_buf, in windows of 255 TraceData frames: 1 if read. */
static int tr_read(uint8_t buffer, tr_readout_t *ro)
{
    uint32_t off = 0;
    uint32_t size = 0;

    memset(ro, 0, sizeof *ro);
    ro->t0 = bench_now();
    do {
        struct haac_can_trace_read_t m;
        struct haac_can_trace_ack_t a;
        uint8_t buf[HAAC_CAN_TRACE_READ_LENGTH];
        uint8_t got[255];
        uint32_t want = 255u;
        uint32_t n_got = 0;
        uint32_t from = host.log_n;
        bench_ns_t end;

        if (size != 0u && (size - off + 6u) / 7u < want) {
            want = (size - off + 6u) / 7u;
        }
        m.buffer = buffer;
        m.frames = (uint8_t)want;
        m.offset = off;
        (void)haac_can_trace_read_pack(buf, &m, sizeof buf);
        host_send(&host, HAAC_CAN_TRACE_READ_FRAME_ID, sizeof buf, buf);
        if (!tr_ack(TR_REQ_READ, &from, BENCH_MS(50), &a) || a.result != 0 || a.value > sizeof tr_buf) {
            return 0;
        }
        size = a.value;
        if ((size - off + 6u) / 7u < want) {
            want = (size - off + 6u) / 7u;
        }
        memset(got, 0, sizeof got);
        end = bench_now() + BENCH_S(2);
        while (n_got < want && bench_now() < end) {
            run_for(BENCH_US(250));
            for (; from < host.log_n && n_got < want; from++) {
                const rx_log_t *r = &host.log[from];
                uint32_t idx = r->f.data[0];
                uint32_t at = off + 7u * idx;
                if (r->f.id != HAAC_CAN_TRACE_DATA_FRAME_ID || idx >= want || got[idx]) {
                    continue;
                }
                memcpy(&tr_buf[at], &r->f.data[1], size - at < 7u ? size - at : 7u);
                got[idx] = 1u;
                n_got++;
                ro->t1 = r->t;
            }
        }
        if (n_got < want) {
            if (++ro->retries > 3u) {
                return 0;
            }
            continue;
        }
        off += 7u * want;
        ro->frames += want;
        ro->windows++;
    } while (off < size);
    ro->size = size;
    return 1;
}

/* CRC-32 (IEEE 802.3, as zlib's) of n words, bit by bit: the bench's own, to check the drive's. */
static uint32_t tr_crc32(const uint32_t *w, uint32_t n)
{
    uint32_t crc = 0xFFFFFFFFu;
    uint32_t i;
    int b;

    for (i = 0; i < 4u * n; i++) {
        crc ^= (w[i / 4u] >> (8u * (i % 4u))) & 0xFFu;
        for (b = 0; b < 8; b++) {
            crc = (crc & 1u) ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
        }
    }
    return ~crc;
}

static int32_t tr_sext24(uint32_t v) { return (int32_t)((v & 0xFFFFFFu) ^ 0x800000u) - 0x800000; }

static void test_trace_fault_trigger(void **state)
{
    static const uint32_t src[4] = {HAAC_TRACE_SOURCE_K, TR_SIG_SEQ, TR_SIG_S1, TR_SIG_STATE};
    const uint32_t capacity = HAAC_TRACE_WORDS / 4u;
    const uint32_t pre = capacity * 25u / 100u;
    const rx_log_t *last_run = NULL;
    tr_readout_t ro;
    uint32_t inject_seq;
    uint32_t hw = DRIVE_TRACE_HEADER_WORDS + 3u * 4u;
    uint32_t recs = 0, trig = 0, flags = 0, k_steps = 1, run_recs = 0;
    uint32_t trig_seq = 0, trig_k = 0;
    uint32_t i;
    int ok;

    (void)state;
    memset(&ro, 0, sizeof ro);
    world(0.0, NULL);
    ok = wait_state(STATE_IDLE, BENCH_MS(500)) && start_run(0u);
    ok = ok && tr_setup(src, 4u, TRACE_TRIG_FAULT, 25u);
    run_for(BENCH_MS(400)); /* more periods than the buffer holds */
    inject_seq = host.k & 0xFFu;
    host.q_rad[0] += 0.5; /* the next set jumps 0.5 rad: FAULT(SensorJump) */
    (void)wait_state(STATE_FAULT, BENCH_MS(300));
    for (i = 0; i < host.log_n; i++) {
        if (host.log[i].f.id == HAAC_CAN_TORQUE_FRAME_ID && frame_state(&host.log[i].f) == STATE_RUN) {
            last_run = &host.log[i];
        }
    }
    ok = ok && tr_read(DRIVE_TRACE_CAPTURE, &ro);
    if (ok) {
        recs = tr_word(3);
        trig = tr_word(4);
        flags = tr_word(1) >> 24;
        for (i = 0; i < recs && hw + 4u * i + 3u < ro.size / 4u; i++) {
            uint32_t w = hw + 4u * i;
            if (i > 0u && tr_word(w) != tr_word(w - 4u) + 1u) {
                k_steps = 0;
            }
            run_recs += tr_word(w + 3u) == (uint32_t)STATE_RUN;
        }
        if (trig < recs) {
            trig_k = tr_word(hw + 4u * trig);
            trig_seq = tr_word(hw + 4u * trig + 1u);
        }
    }
    snprintf(observed, sizeof observed,
             "fault %d after a 0.5 rad jump in set %u; capture of %u records (buffer %u, pre-trigger %u), flags 0x%02x, "
             "trigger record %u (k %u = header's trigger step %u, Seq %u; the last RUN Torque frame's Seq %d), "
             "k steps by 1: %s, %u records in RUN; readout %u B",
             last_heartbeat_fault(), inject_seq, recs, capacity, pre, flags, trig, trig_k, ok ? tr_word(7) : 0u,
             trig_seq, last_run != NULL ? last_run->f.data[6] : -1, k_steps ? "yes" : "no", run_recs, ro.size);
    finish("trace-fault-trigger",
           "a capture armed with the fault trigger and 25 % pre-trigger; a sensor jump faults the drive: the capture "
           "is done with the pre-trigger periods, the trigger record marked at the fault's period (the last step, "
           "the set before the jump; no step follows a fault, so no post-trigger records: ended early)",
           ok && last_heartbeat_fault() == 3 && recs == capacity && trig == recs - 1u && trig >= pre &&
               flags == (DRIVE_TRACE_FLAG_TRIGGERED | DRIVE_TRACE_FLAG_ENDED_EARLY) && k_steps &&
               run_recs == recs && trig_k == tr_word(7) && trig_seq == ((inject_seq + 255u) & 0xFFu) &&
               last_run != NULL && last_run->f.data[6] == trig_seq);
}

/* The post-mortem record in the firmware's no-init RAM (NULL: none with its magic). */
extern uint8_t __noinit_start;
extern uint8_t __noinit_end;

static const trace_pm_t *tr_pm_in_ram(void)
{
    const uint8_t *p;

    for (p = &__noinit_start; p + sizeof(trace_pm_t) <= &__noinit_end; p += 4) {
        const trace_pm_t *pm = (const trace_pm_t *)(const void *)p;
        if (pm->magic == TRACE_PM_MAGIC) {
            return pm;
        }
    }
    return NULL;
}

static void test_trace_post_mortem_after_watchdog(void **state)
{
    const uint32_t nch = TRACE_PM_CHANNELS;
    const uint32_t hw = DRIVE_TRACE_HEADER_WORDS + 3u * TRACE_PM_CHANNELS;
    const rx_log_t *torque[HAAC_TRACE_PM_SLOTS];
    const trace_pm_t *pm;
    struct haac_can_trace_ack_t boot;
    tr_readout_t ro;
    bench_ns_t t_stop;
    uint32_t from;
    uint32_t n_torque = 0;
    uint32_t recs = 0, flags = 0, reason = 0;
    uint32_t crc_ok = 0, header_ok = 0;
    uint32_t torque_same = 0, k_steps = 1;
    uint32_t i;
    int booted;
    int ok;
    char line[80];

    (void)state;
    memset(&boot, 0, sizeof boot);
    memset(&ro, 0, sizeof ro);
    world(0.0, NULL);
    ok = wait_state(STATE_IDLE, BENCH_MS(500)) && start_run(0u);
    run_for(BENCH_MS(300));
    t_stop = bench_now();
    from = host.log_n;
    tim_freeze(TIM_2, 1); /* the control tick stops: nothing kicks the watchdog */
    run_for(BENCH_MS(400));
    booted = tr_ack(TR_REQ_BOOT, &from, BENCH_MS(1), &boot);
    /* the last torque frames in RUN before the reset, newest first */
    for (i = host.log_n; i-- > 0u && n_torque < HAAC_TRACE_PM_SLOTS;) {
        const rx_log_t *r = &host.log[i];
        if (r->t <= bench_last_reset_ns() && r->f.id == HAAC_CAN_TORQUE_FRAME_ID && frame_state(&r->f) == STATE_RUN) {
            torque[n_torque++] = r;
        }
    }
    pm = tr_pm_in_ram();
    if (pm != NULL) {
        header_ok = pm->header_check == tr_crc32(&pm->magic, 3u) && pm->reason == 8u &&
                    pm->reason_check == ~(pm->reason ^ pm->magic);
        for (i = 0; i < HAAC_TRACE_PM_SLOTS; i++) {
            crc_ok += pm->slot[i].check == tr_crc32(&pm->slot[i].seq, 1u + TRACE_PM_CHANNELS);
        }
    }
    ok = ok && tr_read(DRIVE_TRACE_POST_MORTEM, &ro);
    if (ok) {
        flags = tr_word(1) >> 24;
        recs = tr_word(3);
        reason = tr_word(5) >> 24;
        for (i = 0; i < recs && hw + nch * (i + 1u) <= ro.size / 4u; i++) {
            uint32_t w = hw + nch * i;
            uint32_t back = recs - 1u - i; /* torque[back] is this record's frame */
            if (i > 0u && tr_word(w) != tr_word(w - nch) + 1u) {
                k_steps = 0;
            }
            if (back < n_torque) {
                const uint8_t *b = torque[back]->f.data;
                int32_t t1 = tr_sext24((uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16);
                int32_t t2 = tr_sext24((uint32_t)b[3] | (uint32_t)b[4] << 8 | (uint32_t)b[5] << 16);
                torque_same += (int32_t)tr_word(w + 1u + 2u * HAAC_MAX_JOINTS) == t1 &&
                               (int32_t)tr_word(w + 2u + 2u * HAAC_MAX_JOINTS) == t2;
            }
        }
    }
    snprintf(line, sizeof line, "boot: post-mortem record of fault 8, %u periods", (unsigned)HAAC_TRACE_PM_SLOTS);
    snprintf(observed, sizeof observed,
             "watchdog resets %u, %.1f ms after the tick stopped; TraceAck(Boot) %s (post-mortem %u, %u periods); "
             "console \"%s\": %s; in no-init RAM: header CRC and reason %s, %u of %u slot CRCs right; readout %u B: "
             "%u records, flags 0x%02x, fault %u, k steps by 1: %s, torque of %u of them equal to the last %u Torque "
             "frames in RUN",
             bench_reset_count(BENCH_RESET_WATCHDOG), (double)(bench_last_reset_ns() - t_stop) / 1e6,
             booted ? "received" : "missing", boot.post_mortem, boot.value, line,
             strstr(bench_console(), line) != NULL ? "printed" : "not printed", header_ok ? "right" : "wrong", crc_ok,
             (unsigned)HAAC_TRACE_PM_SLOTS, ro.size, recs, flags, reason, k_steps ? "yes" : "no", torque_same,
             n_torque);
    finish("trace-post-mortem-after-watchdog",
           "the drive runs, the IWDG resets it (the tick stopped); at boot it says a post-mortem record of "
           "fault Watchdog is held (TraceAck Boot, console); the record's CRCs in no-init RAM are right and its "
           "readout's last periods carry the torque of the last Torque frames sent",
           ok && bench_reset_count(BENCH_RESET_WATCHDOG) == 1u && booted && boot.post_mortem == 8u &&
               boot.value == HAAC_TRACE_PM_SLOTS && strstr(bench_console(), line) != NULL && header_ok &&
               crc_ok == HAAC_TRACE_PM_SLOTS && recs == HAAC_TRACE_PM_SLOTS && flags & DRIVE_TRACE_FLAG_POST_MORTEM &&
               reason == 8u && k_steps && n_torque == HAAC_TRACE_PM_SLOTS && torque_same == recs);
}

static void test_trace_readout_during_run(void **state)
{
    static const uint32_t src[8] = {HAAC_TRACE_SOURCE_K, 1u, 2u, 3u, 4u, 5u, 6u, TR_SIG_SEQ};
    const uint32_t capacity = HAAC_TRACE_WORDS / 8u;
    const uint32_t hw = DRIVE_TRACE_HEADER_WORDS + 3u * 8u;
    tr_readout_t ro;
    uint32_t done_recs = 0;
    uint32_t torque_in = 0, k_steps = 1, recs = 0, hb_in = 0, health_in = 0;
    uint32_t i;
    long steps, dropped;
    double periods = 0.0, busload = 0.0;
    int st;
    int ok;

    (void)state;
    memset(&ro, 0, sizeof ro);
    world(0.30, NULL);
    ok = wait_state(STATE_IDLE, BENCH_MS(500)) && start_run(1u);
    ok = ok && tr_setup(src, 8u, TRACE_TRIG_IMMEDIATE, 0u);
    run_for(BENCH_MS(300));
    st = tr_arm(DRIVE_TRACE_CMD_STATUS, 0u, 0u, 0u, &done_recs);
    ok = ok && st == 0 && tr_read(DRIVE_TRACE_CAPTURE, &ro);
    if (ok) {
        periods = (double)(ro.t1 - ro.t0) / (double)PERIOD_NS;
        busload = canbus_load(ro.t0, ro.t1);
        torque_in = 0;
        for (i = 0; i < host.log_n; i++) {
            const rx_log_t *r = &host.log[i];
            torque_in += r->t >= ro.t0 && r->t <= ro.t1 && r->f.id == HAAC_CAN_TORQUE_FRAME_ID &&
                         frame_state(&r->f) == STATE_RUN;
        }
        hb_in = host_count(&host, HAAC_CAN_HEARTBEAT_FRAME_ID, ro.t0, ro.t1);
        health_in = host_count(&host, HAAC_CAN_DRIVE_HEALTH_FRAME_ID, ro.t0, ro.t1);
        recs = tr_word(3);
        for (i = 1; i < recs && hw + 8u * (i + 1u) <= ro.size / 4u; i++) {
            if (tr_word(hw + 8u * i) != tr_word(hw + 8u * (i - 1u)) + 1u) {
                k_steps = 0;
            }
        }
    }
    run_for(BENCH_MS(50));
    st = last_heartbeat_state();
    host_stop(&host);
    host_command(&host, CMD_DISABLE, 0u, 0u);
    run_for(BENCH_MS(1200)); /* one status line after the run */
    steps = status_value("steps");
    dropped = status_value("dropped");
    snprintf(observed, sizeof observed,
             "readout of %u B (%u records of 8 channels, k steps by 1: %s) in %u TraceData frames, %u windows, %u "
             "asked again, in %.1f ms on the 1 Mbit/s bus (%.1f periods, %.2f frames per period; bus load %.0f %% "
             "with telemetry at 800 Hz and the 30 %% load node); %u torque frames in RUN in those periods; "
             "%u heartbeats and %u DriveHealth frames in them (one heartbeat per 100 ms); "
             "%ld torque frames lost of %ld steps; frames dropped by the drive %ld; state after it %d",
             ro.size, recs, k_steps ? "yes" : "no", ro.frames, ro.windows, ro.retries, (double)(ro.t1 - ro.t0) / 1e6,
             periods, periods > 0.0 ? ro.frames / periods : 0.0, busload * 100.0, torque_in, hb_in, health_in,
             steps - (long)host.torque_run, steps, dropped, st);
    finish("trace-readout-during-run",
           "a full capture (8 channels) read out over DBC while the drive is in RUN with telemetry at 800 Hz and "
           "30 % of the bus taken by another node: no torque frame lost, no frame dropped, the heartbeat kept; the "
           "readout's time measured",
           ok && recs == capacity && k_steps && ro.retries == 0u && st == STATE_RUN && steps > 0 &&
               steps == (long)host.torque_run && dropped == 0 && periods > 0.0 &&
               (double)torque_in >= periods - 1.0 && (double)hb_in >= (double)(ro.t1 - ro.t0) / 1e8 - 1.0);
}

/* ---- the trace read over CANopen: 0x200A by SDO, 0x2009.1 by SDO block upload, in RUN ---- */

#define CT_NODE 1u
#define CT_SYNC_MAX 16384u
#define CT_PDO_LEAD_NS BENCH_US(800) /* the encoder's PDOs go out this long before the SYNC (docs/trace.md) */
#define CT_SW_ENABLED(sw) (((sw) & 0x6Fu) == 0x27u) /* CiA 402 statusword: operation enabled */

/* The bench as the master and the encoder node: every period the plant
 * advances with the last TPDO2's torque, its state goes out in RPDO3 and
 * RPDO4 (0x2300.n, 0x2301.n, Q16.16), then the SYNC. */
typedef struct {
    bench_event_t ev;
    arm2_plant_t plant;
    int sync_next; /* the next event sends the SYNC */
    bench_ns_t period_at;
    uint32_t syncs;
    bench_ns_t sync_t[CT_SYNC_MAX];
} ct_master_t;

static ct_master_t ct;

static int32_t ct_sext24(const uint8_t *b)
{
    return tr_sext24((uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16);
}

static void ct_period(void *ctx)
{
    ct_master_t *m = ctx;
    uint32_t j;

    if (m->sync_next) {
        host_send(&host, 0x080u, 0u, NULL);
        if (m->syncs < CT_SYNC_MAX) {
            m->sync_t[m->syncs] = bench_now();
        }
        m->syncs++;
        m->sync_next = 0;
        m->period_at += PERIOD_NS;
        bench_schedule(&m->ev, m->period_at - CT_PDO_LEAD_NS);
        return;
    }
    if (m->syncs > 0u) {
        const rx_log_t *t = host_last(&host, 0x280u + CT_NODE);
        double tau[2] = {0.0, 0.0};
        if (t != NULL && t->f.dlc == 8u) { /* torque demand joint 1, joint 2: INTEGER24, 1/256 N m */
            tau[0] = (double)ct_sext24(&t->f.data[0]) / 256.0;
            tau[1] = (double)ct_sext24(&t->f.data[3]) / 256.0;
        }
        arm2_plant_step(&m->plant, tau, (double)PERIOD_NS * 1e-9, 2);
    }
    for (j = 0u; j < 2u; j++) {
        int32_t q = (int32_t)lround(m->plant.q[j] * 65536.0);
        int32_t qd = (int32_t)lround(m->plant.qd[j] * 65536.0);
        uint8_t d[8] = {(uint8_t)q, (uint8_t)(q >> 8), (uint8_t)(q >> 16), (uint8_t)((uint32_t)q >> 24),
                        (uint8_t)qd, (uint8_t)(qd >> 8), (uint8_t)(qd >> 16), (uint8_t)((uint32_t)qd >> 24)};
        host_send(&host, (j == 0u ? 0x400u : 0x500u) + CT_NODE, 8u, d);
    }
    m->sync_next = 1;
    bench_schedule(&m->ev, m->period_at);
}

static void ct_master_start(void)
{
    memset(&ct, 0, sizeof ct);
    arm2_plant_init(&ct.plant);
    bench_event_init(&ct.ev, ct_period, &ct);
    ct.period_at = bench_now() + PERIOD_NS;
    bench_schedule(&ct.ev, ct.period_at - CT_PDO_LEAD_NS);
}

/* RPDO1 (async): controlword, mode 8 (CSP). */
static void ct_controlword(uint16_t cw)
{
    uint8_t d[3] = {(uint8_t)cw, (uint8_t)(cw >> 8), 8u};

    host_send(&host, 0x200u + CT_NODE, 3u, d);
    run_for(BENCH_MS(10));
}

/* CRC-16 of CiA 301's block transfer (x^16 + x^12 + x^5 + 1, initial 0), bit by bit: the bench's own. */
static uint16_t ct_crc16(const uint8_t *p, uint32_t n)
{
    uint16_t crc = 0u;
    uint32_t i;
    int b;

    for (i = 0u; i < n; i++) {
        crc = (uint16_t)(crc ^ ((uint16_t)p[i] << 8));
        for (b = 0; b < 8; b++) {
            crc = (uint16_t)((crc & 0x8000u) != 0u ? ((uint32_t)crc << 1) ^ 0x1021u : (uint32_t)crc << 1);
        }
    }
    return crc;
}

/* The next SDO answer of CT_NODE in the log from *from on, waiting up to wait (NULL: none). */
static const rx_log_t *ct_next_answer(uint32_t *from, bench_ns_t wait)
{
    bench_ns_t end = bench_now() + wait;

    for (;;) {
        for (; *from < host.log_n; (*from)++) {
            if (host.log[*from].f.id == 0x580u + CT_NODE) {
                return &host.log[(*from)++];
            }
        }
        if (bench_now() >= end) {
            return NULL;
        }
        run_for(BENCH_US(50));
    }
}

typedef struct {
    uint32_t size;      /* bytes, as the initiate response says */
    uint32_t segments;  /* taken in sequence */
    uint32_t received;  /* segment frames received, repeats included */
    uint32_t blocks;
    uint32_t acked_short; /* blocks acknowledged short of their last segment */
    uint16_t crc_drive;
    uint16_t crc_bench;
    bench_ns_t t0, t1;  /* the initiate request, the end response */
    const char *why;    /* the first thing that went wrong, NULL */
} ct_upload_t;

static void ct_sdo(uint8_t c0, uint8_t b1, uint8_t b2, uint8_t b3, uint8_t b4)
{
    uint8_t d[8] = {c0, b1, b2, b3, b4, 0u, 0u, 0u};

    host_send(&host, 0x600u + CT_NODE, 8u, d);
}

/* An SDO block upload of index.sub into buf (CiA 301 7.2.4.3.12-16, blocks of 127, with CRC): 1 if done. */
static int ct_block_upload(uint16_t index, uint8_t sub, uint8_t *buf, uint32_t max, ct_upload_t *u)
{
    uint32_t from = host.log_n;
    uint32_t base = 0u; /* the first byte of the block in progress */
    const rx_log_t *r;
    int last = 0;

    memset(u, 0, sizeof *u);
    u->t0 = bench_now();
    ct_sdo(0xA4u, (uint8_t)index, (uint8_t)(index >> 8), sub, 127u); /* ccs 5, CRC supported, initiate */
    r = ct_next_answer(&from, BENCH_MS(50));
    if (r == NULL || (r->f.data[0] & 0xE3u) != 0xC2u || le32(&r->f.data[0]) >> 8 != ((uint32_t)sub << 16 | index)) {
        u->why = r == NULL ? "no initiate response" : "not a block initiate response";
        return 0;
    }
    u->size = le32(&r->f.data[4]);
    if (u->size > max || (r->f.data[0] & 0x04u) == 0u) {
        u->why = u->size > max ? "larger than the bench's buffer" : "the server offers no CRC";
        ct_sdo(0x80u, (uint8_t)index, (uint8_t)(index >> 8), sub, 0u);
        return 0;
    }
    ct_sdo(0xA3u, 0u, 0u, 0u, 0u); /* start */
    while (!last) {
        uint32_t in_seq = 0u; /* the last segment taken in sequence */
        uint32_t seen = 0u;   /* the last one seen */
        int end_of_block = 0;
        while (!end_of_block) {
            uint8_t c0;
            uint32_t seq;
            r = ct_next_answer(&from, BENCH_MS(100));
            if (r == NULL) {
                u->why = "a segment did not come (100 ms)";
                return 0;
            }
            c0 = r->f.data[0];
            seq = c0 & 0x7Fu;
            if (c0 == 0x80u) {
                u->why = "aborted by the drive";
                return 0;
            }
            u->received++;
            if (seq == in_seq + 1u && !last) {
                uint32_t at = base + 7u * (seq - 1u);
                if (at < u->size) {
                    memcpy(&buf[at], &r->f.data[1], u->size - at < 7u ? u->size - at : 7u);
                }
                in_seq = seq;
                last = (c0 & 0x80u) != 0u;
            }
            seen = seq;
            end_of_block = (c0 & 0x80u) != 0u || seq == 127u;
        }
        u->blocks++;
        u->acked_short += in_seq < seen;
        u->segments += in_seq;
        base += 7u * in_seq;
        ct_sdo(0xA2u, (uint8_t)in_seq, 127u, 0u, 0u); /* block ack */
        if (u->blocks > 4u * (u->size / (7u * 127u) + 1u)) {
            u->why = "too many blocks (a segment repeated every time)";
            return 0;
        }
    }
    r = ct_next_answer(&from, BENCH_MS(100));
    if (r == NULL || (r->f.data[0] & 0xE3u) != 0xC1u) {
        u->why = r == NULL ? "no end request" : "not a block end request";
        return 0;
    }
    u->t1 = r->t;
    u->crc_drive = (uint16_t)(r->f.data[1] | r->f.data[2] << 8);
    u->crc_bench = ct_crc16(buf, u->size);
    ct_sdo(0xA1u, 0u, 0u, 0u, 0u); /* end response */
    if (base - ((r->f.data[0] >> 2) & 7u) != u->size) {
        u->why = "the segments' bytes are not the size";
        return 0;
    }
    run_for(BENCH_MS(2));
    return 1;
}

/* Heartbeats of CT_NODE in [t0, t1] and the longest gap between two in a row around it
 * (from the last one before t0 to the first after t1; *closed: both were there). */
static uint32_t ct_heartbeats(bench_ns_t t0, bench_ns_t t1, bench_ns_t *gap, int *closed)
{
    bench_ns_t prev = 0u;
    uint32_t n = 0u;
    uint32_t i;
    int before = 0;

    *gap = 0u;
    *closed = 0;
    for (i = 0u; i < host.log_n; i++) {
        const rx_log_t *r = &host.log[i];
        if (r->f.id != 0x700u + CT_NODE) {
            continue;
        }
        if (prev != 0u && r->t >= t0 && r->t - prev > *gap) {
            *gap = r->t - prev;
        }
        n += r->t >= t0 && r->t <= t1;
        if (r->t > t1) {
            *closed = before;
            break;
        }
        before |= r->t < t0;
        prev = r->t;
    }
    return n;
}

/* One readout in RUN (ct_run): the world with a load node offering share of the bus (0: none). */
typedef struct {
    ct_upload_t u;
    int setup_ok;       /* node, PDOs, NMT, enable, 0x200A writes, the capture done */
    int up;             /* the block upload done */
    int got;            /* the status reads (0x2004) answered */
    uint32_t recs, k_steps, run_recs;
    uint32_t syncs_in, answered, tpdo_run; /* SYNCs of the readout, TPDO2 for them, in operation enabled */
    uint32_t steps, syncs;                 /* 0x2004.4 and SYNCs between its two reads */
    uint32_t late;                         /* 0x2004.5 over the readout */
    uint32_t drv_state;
    uint32_t hbs;
    bench_ns_t gap;
    int gap_closed;     /* a heartbeat before the readout and one after it: the gap is whole */
    long dropped;
    double ms, rate, busload;
} ct_run_t;

static int ct_run(double share, ct_run_t *o, char *what, size_t size)
{
    static const uint32_t src[8] = {HAAC_TRACE_SOURCE_K, 0x606400u, 0x606C00u, 0x686400u, 0x686C00u,
                                    1u /* S1 */, 2u /* S2 */, 0x604100u};
    static const struct {
        uint8_t sub;
        uint8_t len;
        uint32_t v;
    } setup[] = {{9u, 1u, TRACE_TRIG_IMMEDIATE}, {13u, 1u, 8u}, {14u, 1u, TRACE_SAMPLE},
                 {15u, 1u, 0u},                  {16u, 2u, 1u}, {17u, 1u, DRIVE_TRACE_CMD_ARM}};
    const uint32_t capacity = HAAC_TRACE_WORDS / 8u;
    const uint32_t hw = DRIVE_TRACE_HEADER_WORDS + 3u * 8u;
    uint32_t w_ok = 0u, w_n = 0u;
    uint32_t cap_state = 0u, cap_recs = 0u;
    uint32_t steps0 = 0u, steps1 = 0u, late0 = 0u, late1 = 0u;
    uint32_t s0, s1;
    uint32_t i;
    int w_hb, w_r3, w_r4, enabled;

    memset(o, 0, sizeof *o);
    o->k_steps = 1u;
    world(share, NULL);
    bench_config_edit(co_boot_node_1);
    bench_reset(BENCH_RESET_PIN);
    run_for(BENCH_MS(300));
    w_hb = co_sdo_write(CT_NODE, 0x1017u, 0u, 100u, 2u, BENCH_MS(20));
    w_r3 = co_sdo_write(CT_NODE, 0x1402u, 1u, 0x400u + CT_NODE, 4u, BENCH_MS(20));
    w_r4 = co_sdo_write(CT_NODE, 0x1403u, 1u, 0x500u + CT_NODE, 4u, BENCH_MS(20));
    co_nmt(0x01u, CT_NODE);
    ct_master_start();
    run_for(BENCH_MS(50));
    ct_controlword(0x06u);
    ct_controlword(0x07u);
    ct_controlword(0x0Fu);
    run_for(BENCH_MS(100));
    enabled = host_last(&host, 0x280u + CT_NODE) != NULL &&
              CT_SW_ENABLED(host_last(&host, 0x280u + CT_NODE)->f.data[6] |
                            (uint32_t)host_last(&host, 0x280u + CT_NODE)->f.data[7] << 8);
    for (i = 0u; i < 8u; i++) {
        w_ok += co_sdo_write(CT_NODE, 0x200Au, (uint8_t)(1u + i), src[i], 4u, BENCH_MS(20)) == 0x60;
        w_n++;
    }
    for (i = 0u; i < sizeof setup / sizeof setup[0]; i++) {
        w_ok += co_sdo_write(CT_NODE, 0x200Au, setup[i].sub, setup[i].v, setup[i].len, BENCH_MS(20)) == 0x60;
        w_n++;
    }
    for (i = 0u; i < 100u && cap_state != (uint32_t)TRACE_DONE; i++) {
        run_for(BENCH_MS(20));
        if (!co_sdo_read(CT_NODE, 0x200Au, 18u, &cap_state)) {
            break;
        }
    }
    o->got = co_sdo_read(CT_NODE, 0x200Au, 19u, &cap_recs) && co_sdo_read(CT_NODE, 0x2004u, 5u, &late0);
    s0 = ct.syncs; /* the SYNCs before the steps' read (it is answered before the next SYNC) */
    o->got = o->got && co_sdo_read(CT_NODE, 0x2004u, 4u, &steps0);
    o->setup_ok = w_hb == 0x60 && w_r3 == 0x60 && w_r4 == 0x60 && enabled && w_ok == w_n &&
                  cap_state == (uint32_t)TRACE_DONE && cap_recs == capacity;
    if (o->got && cap_state == (uint32_t)TRACE_DONE) {
        o->up = ct_block_upload(0x2009u, 1u, tr_buf, sizeof tr_buf, &o->u);
    }
    s1 = ct.syncs;
    o->got = o->got && co_sdo_read(CT_NODE, 0x2004u, 4u, &steps1) && co_sdo_read(CT_NODE, 0x2004u, 5u, &late1) &&
             co_sdo_read(CT_NODE, 0x2004u, 1u, &o->drv_state);
    o->syncs = s1 - s0;
    o->steps = o->got ? steps1 - steps0 : 0u;
    o->late = o->got ? late1 - late0 : 0u;
    if (o->up) {
        o->ms = (double)(o->u.t1 - o->u.t0) * 1e-6;
        o->rate = o->ms > 0.0 ? (double)o->u.size / o->ms : 0.0;
        o->busload = canbus_load(o->u.t0, o->u.t1);
        o->recs = tr_word(3);
        for (i = 0u; i < o->recs && hw + 8u * (i + 1u) <= o->u.size / 4u; i++) {
            uint32_t w = hw + 8u * i;
            if (i > 0u && tr_word(w) != tr_word(w - 8u) + 1u) {
                o->k_steps = 0u;
            }
            o->run_recs += CT_SW_ENABLED(tr_word(w + 7u));
        }
        /* each SYNC of the readout and its TPDO2 before the next SYNC */
        for (i = s0; i < ct.syncs && i + 1u < CT_SYNC_MAX; i++) {
            const rx_log_t *t;
            bench_ns_t next = i + 1u < ct.syncs ? ct.sync_t[i + 1u] : bench_now();
            if (ct.sync_t[i] < o->u.t0 || ct.sync_t[i] > o->u.t1) {
                continue;
            }
            o->syncs_in++;
            t = co_first_after(0x280u + CT_NODE, ct.sync_t[i]);
            if (t != NULL && t->t < next) {
                o->answered++;
                o->tpdo_run += CT_SW_ENABLED(t->f.data[6] | (uint32_t)t->f.data[7] << 8);
            }
        }
    }
    ct_controlword(0x06u); /* shutdown: out of RUN before the master stops */
    bench_cancel(&ct.ev);
    bench_config_edit(NULL);
    run_for(BENCH_MS(1200)); /* a status line after the readout */
    if (o->up) {
        o->hbs = ct_heartbeats(o->u.t0, o->u.t1, &o->gap, &o->gap_closed); /* the first after it came meanwhile */
    }
    o->dropped = status_value("dropped");
    snprintf(what, size,
             "%s%s%s: %u B, %u segments, %u blocks (%u acked short), CRC 0x%04X (bench 0x%04X), %u records (k by 1: "
             "%s, %u operation enabled), %.1f ms (%.1f B/ms, bus load %.0f %%); %u SYNCs, %u TPDO2 (%u lost, %u "
             "enabled), %u steps for %u SYNCs, %u without a set; %u heartbeats, longest gap %.1f ms; dropped %ld, "
             "state %u",
             o->setup_ok ? "" : "SETUP FAILED ", o->u.why != NULL ? "FAILED: " : "",
             o->u.why != NULL ? o->u.why : "upload", (unsigned)o->u.size, (unsigned)o->u.segments,
             (unsigned)o->u.blocks, (unsigned)o->u.acked_short, o->u.crc_drive, o->u.crc_bench, (unsigned)o->recs,
             o->k_steps ? "yes" : "no", (unsigned)o->run_recs, o->ms, o->rate, o->busload * 100.0,
             (unsigned)o->syncs_in, (unsigned)o->answered, (unsigned)(o->syncs_in - o->answered),
             (unsigned)o->tpdo_run, (unsigned)o->steps, (unsigned)o->syncs, (unsigned)o->late, (unsigned)o->hbs,
             (double)o->gap * 1e-6, o->dropped, (unsigned)o->drv_state);
    return o->setup_ok && o->up && o->got && o->recs == capacity && o->u.size == 4u * (hw + 8u * capacity) &&
           o->u.crc_drive == o->u.crc_bench && o->k_steps && o->run_recs == o->recs && o->syncs_in > 0u &&
           o->answered == o->syncs_in && o->tpdo_run == o->syncs_in && o->steps + 1u >= o->syncs &&
           o->steps <= o->syncs + 1u && o->late == 0u && o->drv_state == 2u && o->gap <= BENCH_MS(300) &&
           o->gap_closed && o->dropped == 0;
}

/* Issue 25, "Measured": the readout time over CANopen at 1 Mbit/s. Node 1
 * on CANopen, 0x1017 := 100 ms, RPDO3/RPDO4 valid on 0x401/0x501, NMT
 * start; the bench plays the master and the encoder (ct_period), the drive
 * enabled by RPDO1 (CSP); a capture of 8 channels set up and armed through
 * 0x200A by expedited SDO, then 0x2009.1 read by SDO block upload while
 * the drive stays in RUN: every SYNC of the readout answered by TPDO2
 * (frames lost), every step taken (0x2004.4, .5), the heartbeat kept. Once
 * on a bus with only the drive and the master, once with the load node
 * offering 30 % (as trace-readout-during-run). */
static void test_trace_readout_canopen(void **state)
{
    const uint32_t full_bytes = 4u * (DRIVE_TRACE_HEADER_WORDS + 3u * 8u + 8u * 1024u); /* 8 x 1,024 samples */
    ct_run_t quiet;
    ct_run_t loaded;
    char what_q[384];
    char what_l[384];
    int ok_q;
    int ok_l;

    (void)state;
    ok_q = ct_run(0.0, &quiet, what_q, sizeof what_q);
    ok_l = ct_run(0.30, &loaded, what_l, sizeof what_l);
    snprintf(observed, sizeof observed,
             "node 1, CSP on SYNC every 1.25 ms (RPDO3/4, TPDO2), 0x200A by SDO, 0x2009.1 by SDO block upload on the "
             "1 Mbit/s bus; quiet bus: %s; with the 30 %% load node: %s; scaled, not measured: 8 x 1,024 samples "
             "(%u B) %.2f s quiet, %.2f s loaded",
             what_q, what_l, (unsigned)full_bytes, quiet.rate > 0.0 ? (double)full_bytes / quiet.rate * 1e-3 : 0.0,
             loaded.rate > 0.0 ? (double)full_bytes / loaded.rate * 1e-3 : 0.0);
    finish("trace-readout-canopen",
           "a full capture of 8 channels set up through 0x200A and read from 0x2009.1 by SDO block upload while the "
           "drive is in RUN on SYNC, on a quiet bus and with 30 % of it taken by another node: the CRC and the size "
           "right, k steps by 1, every SYNC of the readout answered by TPDO2 (0 lost) and stepped, no frame dropped, "
           "the heartbeat within 3 producer periods; the readout's time measured",
           ok_q && ok_l);
}
#endif /* HAAC_TRACE */

/* ------------------------------------------------------- the tests */

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_telemetry_800hz),
        cmocka_unit_test(test_telemetry_100hz),
        cmocka_unit_test(test_bus_off),
        cmocka_unit_test(test_hse_absent),
        cmocka_unit_test(test_config_fault),
        cmocka_unit_test(test_spi_failure),
        cmocka_unit_test(test_spi_start_while_sampling),
        cmocka_unit_test(test_watchdog_reset),
        cmocka_unit_test(test_tick_wrap),
        cmocka_unit_test(test_fault_zero_torque),
        cmocka_unit_test(test_can_init_timeout),
        cmocka_unit_test(test_en_gate),
        cmocka_unit_test(test_control_overrun),
        cmocka_unit_test(test_clock_tree),
        cmocka_unit_test(test_bit_timing),
        cmocka_unit_test(test_flash_model),
        cmocka_unit_test(test_flash_power_cut),
        cmocka_unit_test(test_node_filters),
        cmocka_unit_test(test_boot_info_console),
        cmocka_unit_test(test_store_prepared),
        cmocka_unit_test(test_update_full),
        cmocka_unit_test(test_update_refusals),
        cmocka_unit_test(test_update_heartbeat_kept),
        cmocka_unit_test(test_update_data_during_erase),
        cmocka_unit_test(test_update_time_per_slot),
#if HAAC_TRACE
        cmocka_unit_test(test_trace_fault_trigger),
        cmocka_unit_test(test_trace_post_mortem_after_watchdog),
        cmocka_unit_test(test_trace_readout_during_run),
#endif
    };
    /* the CANopen bench (HAAC_CANOPEN=1: the image with the stack and the store) */
    const struct CMUnitTest co_tests[] = {
        cmocka_unit_test(test_co_stored_node),
        cmocka_unit_test(test_co_filter_set),
        cmocka_unit_test(test_co_filters_follow_cob),
        cmocka_unit_test(test_co_store_prepared),
        cmocka_unit_test(test_co_bootup_first_sdo),
        cmocka_unit_test(test_co_store_twice),
        cmocka_unit_test(test_co_store_heartbeat_kept),
        cmocka_unit_test(test_co_revert_emcy),
        cmocka_unit_test(test_co_update_keeps_parameters),
        cmocka_unit_test(test_co_update_heartbeat_kept),
        cmocka_unit_test(test_co_update_power_cut),
#if HAAC_TRACE
        cmocka_unit_test(test_trace_readout_canopen),
#endif
    };
    const char *out = getenv("PORT_SCENARIOS_JSON");
    const char *only = getenv("PORT_TEST_FILTER");
    int failed;

    if (only != NULL) {
        cmocka_set_test_filter(only);
    }
    bench_init();
    if (HAAC_CANOPEN) {
        failed = cmocka_run_group_tests(co_tests, NULL, NULL);
    } else {
        failed = cmocka_run_group_tests(tests, NULL, NULL);
    }
    if (out != NULL && bench_write_results(out) != 0) {
        return 1;
    }
    return failed;
}
