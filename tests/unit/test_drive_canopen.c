/*
 * test_drive_canopen.c - the drive on CANopen (firmware/app/drive_canopen.c
 * over firmware/canopen), frames in and frames out as a master sees them,
 * on the HAL in memory (firmware/port/sil/hal_mem.h): the exits from
 * OPERATION ENABLED and what goes out at once (before any further SYNC or
 * tick), and the EMCY of a lost master heartbeat.
 */
#define _DEFAULT_SOURCE /* mkstemp */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "test_support.h"
#include "drive.h"
#include "co_int.h"
#include "drive_int.h"
#include "hal_mem.h"
#include "nvm_file.h"
#include "proto.h"
#include "gen/haac_od_telem.h"

#define NODE 5u
#define MASTER 0x7Fu
#define TPDO2 (0x280u + NODE)
#define EMCY (0x080u + NODE)
#define MAX_TX 256

static drive_t drv;
static hal_can_frame_t sent[MAX_TX]; /* never popped: every frame of a test */
static struct hal_can can;
static struct hal_tick tick;
static struct hal_accel accel;
static struct hal_power power;

/* Frames the drive sent since setup: sent[0 .. n_sent()). */
static int n_sent(void) { return (int)can.head; }

/* ---- the master's side ---- */

static void rx(uint32_t id, uint8_t dlc, const uint8_t *data)
{
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    if (dlc > 0u) {
        memcpy(f.data, data, dlc);
    }
    drive_on_frame(&drv, &f);
}

static void nmt(uint8_t cs)
{
    uint8_t m[2] = {cs, (uint8_t)NODE};
    rx(0x000u, 2u, m);
}

/* An expedited SDO download; the answer must be a success. */
static void sdo_write(uint16_t index, uint8_t sub, uint32_t value, uint8_t size)
{
    uint8_t m[8];
    int before = n_sent();
    int i;
    m[0] = (uint8_t)(0x23u | ((4u - size) << 2));
    co_put_u16(&m[1], index);
    m[3] = sub;
    co_put_u32(&m[4], value);
    rx(0x600u + NODE, 8u, m);
    for (i = before; i < n_sent(); i++) {
        if (sent[i].id == 0x580u + NODE) {
            if (sent[i].data[0] != 0x60u) {
                fail_msg("SDO write 0x%04X:%u = 0x%X: abort 0x%08X", index, sub, (unsigned)value,
                         (unsigned)co_get_u32(&sent[i].data[4]));
            }
            return;
        }
    }
    fail_msg("no SDO answer to 0x%04X:%u", index, sub);
}

static void ticks(int n)
{
    int i;
    for (i = 0; i < n; i++) {
        hal_mem_tick(&tick);
        drive_on_tick(&drv);
    }
}

static void heartbeat(void)
{
    uint8_t s = 0x05u;
    rx(0x700u + MASTER, 1u, &s);
}

static int32_t int24(const uint8_t *p)
{
    uint32_t v = (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16);
    return (int32_t)(v ^ 0x800000u) - 0x800000;
}

/* The last TPDO2 among frames [from, n_sent()): 1 and its torques, statusword. */
static int last_tpdo2(int from, int32_t *t1, int32_t *t2, uint16_t *sw)
{
    int i;
    for (i = n_sent() - 1; i >= from; i--) {
        if (sent[i].id == TPDO2) {
            *t1 = int24(&sent[i].data[0]);
            *t2 = int24(&sent[i].data[3]);
            *sw = co_get_u16(&sent[i].data[6]);
            return 1;
        }
    }
    return 0;
}

static int count_id(int from, uint32_t id, uint16_t code)
{
    int i, n = 0;
    for (i = from; i < n_sent(); i++) {
        n += sent[i].id == id && co_get_u16(sent[i].data) == code;
    }
    return n;
}

/* One period as the lockstep master runs it: the joint states (off the
 * trajectory, so that the law has work to do), then SYNC. */
static void step(void)
{
    uint8_t j;
    for (j = 1u; j <= 2u; j++) {
        sdo_write(0x2300u, j, (uint32_t)(int32_t)(0.3 * 65536.0 * j), 4u);
        sdo_write(0x2301u, j, 0u, 4u);
    }
    rx(0x080u, 0u, NULL);
}

/* The drive operational, OPERATION ENABLED in CSP, the master's heartbeat
 * monitored (10 ms), torques flowing. */
static int setup(void **state)
{
    drive_config_t cfg;
    drive_hal_t hal;
    int32_t t1, t2;
    uint16_t sw;
    int i, from;
    (void)state;
    memset(&drv, 0, sizeof drv);
    hal_mem_can_init(&can, sent, MAX_TX);
    memset(&tick, 0, sizeof tick);
    memset(&accel, 0, sizeof accel);
    memset(&power, 0, sizeof power);
    drive_config_default(&cfg, ctrl_backend_find("f32"));
    cfg.protocol = DRIVE_PROTOCOL_CANOPEN;
    cfg.node_id = (uint8_t)NODE;
    cfg.sync = DRIVE_SYNC_SENSOR;
    cfg.comm_timeout_wall_periods = 4000u;
    memset(&hal, 0, sizeof hal);
    hal.can = &can;
    hal.tick = &tick;
    hal.accel = &accel;
    hal.power = &power;
    assert_int_equal(drive_init(&drv, &cfg, &hal), HAAC_OK);
    assert_int_equal(drive_protocol(&drv), DRIVE_PROTOCOL_CANOPEN);
    sdo_write(HAAC_OD_HB_CONSUMER, 1u, (MASTER << 16) | 10u, 4u);
    heartbeat();
    nmt(CO_NMT_CS_START);
    sdo_write(HAAC_OD_MODE, 0u, 8u, 1u);
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x06u, 2u);
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x07u, 2u);
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x0Fu, 2u);
    for (i = 0; i < 5; i++) {
        from = n_sent();
        step();
        heartbeat();
        ticks(1);
        assert_true(last_tpdo2(from, &t1, &t2, &sw));
    }
    assert_int_equal(sw & 0x6Fu, 0x27u); /* OPERATION ENABLED */
    assert_true(t1 != 0 || t2 != 0);
    assert_true(power.on);
    return 0;
}

/* After the exit (no SYNC, no tick since): a TPDO2 with zero torques and a
 * statusword no longer OPERATION ENABLED went out, and the power is off. */
static void assert_zero_now(int from, const char *exit)
{
    int32_t t1, t2;
    uint16_t sw;
    if (!last_tpdo2(from, &t1, &t2, &sw)) {
        fail_msg("%s: no torque frame (TPDO2) at once: the zero torque waits for the next SYNC", exit);
    }
    if (t1 != 0 || t2 != 0 || (sw & 0x6Fu) == 0x27u) {
        fail_msg("%s: TPDO2 torques %d, %d, statusword 0x%04X", exit, (int)t1, (int)t2, sw);
    }
    assert_false(power.on);
}

static void test_controlword_exits_send_zero_torque_at_once(void **state)
{
    static const struct {
        uint16_t cw;
        const char *name;
    } exits[] = {
        {0x06u, "shutdown (transition 8)"},
        {0x07u, "disable operation (5)"},
        {0x02u, "quick stop (11)"},
        {0x00u, "disable voltage (9)"},
    };
    size_t i;
    for (i = 0; i < sizeof exits / sizeof exits[0]; i++) {
        int from;
        if (i > 0u) {
            setup(state);
        }
        from = n_sent();
        sdo_write(HAAC_OD_CONTROLWORD, 0u, exits[i].cw, 2u);
        assert_zero_now(from, exits[i].name);
    }
}

static void test_nmt_exits_send_zero_torque_at_once(void **state)
{
    static const struct {
        uint8_t cs;
        const char *name;
    } exits[] = {
        {CO_NMT_CS_STOP, "NMT stop"},
        {CO_NMT_CS_PRE_OP, "NMT enter pre-operational"},
        {CO_NMT_CS_RESET_COMM, "NMT reset communication"},
    };
    size_t i;
    for (i = 0; i < sizeof exits / sizeof exits[0]; i++) {
        int from;
        if (i > 0u) {
            setup(state);
        }
        from = n_sent();
        nmt(exits[i].cs);
        assert_zero_now(from, exits[i].name);
        assert_int_equal(drv.state, DRIVE_FAULT); /* 0x6007 = 1: fault */
    }
}

/* NMT reset node: the zero torque before the node reboots (at the next
 * tick), then the boot-up. */
static void test_reset_node_sends_zero_torque_at_once(void **state)
{
    int from = n_sent();
    (void)state;
    nmt(CO_NMT_CS_RESET_NODE);
    assert_zero_now(from, "NMT reset node");
    ticks(1);
    assert_int_equal(sent[n_sent() - 1].id, 0x700u + NODE); /* the boot-up, after the zero torque */
}

static void test_fault_sends_zero_torque_at_once(void **state)
{
    int from = n_sent();
    (void)state;
    drive_fault(&drv, DRIVE_FAULT_HARD, 1);
    assert_zero_now(from, "drive fault");
    assert_int_equal(count_id(from, EMCY, 0x6000u), 1);
}

/* The master's heartbeat stops: the zero torque within the tick that saw
 * the timeout, and one EMCY 0x8130 with one entry in 0x1003. */
static void test_lost_heartbeat_zero_torque_at_once_and_one_emcy(void **state)
{
    uint8_t buf[CO_OD_MAX_SIZE], len;
    int from, i;
    uint32_t entries;
    (void)state;
    sdo_write(HAAC_OD_ERROR_FIELD, 0u, 0u, 1u); /* an empty history */
    from = n_sent();
    for (i = 0; i < 20 && drv.state != DRIVE_FAULT; i++) {
        ticks(1);
    }
    assert_int_equal(drv.state, DRIVE_FAULT);
    assert_int_equal(drv.fault, DRIVE_FAULT_MASTER_LOST);
    assert_zero_now(from, "heartbeat lost");
    assert_int_equal(count_id(from, EMCY, CO_EMCY_HEARTBEAT), 1);
    assert_int_equal(co_node_read(&drv.co.node, HAAC_OD_ERROR_FIELD, 0u, buf, &len), 0u);
    entries = buf[0];
    assert_int_equal(entries, 1u);
    assert_int_equal(co_node_read(&drv.co.node, HAAC_OD_ERROR_FIELD, 1u, buf, &len), 0u);
    assert_int_equal(co_get_u32(buf) & 0xFFFFu, CO_EMCY_HEARTBEAT);
    assert_int_equal(drv.co.node.ram.error_code, CO_EMCY_HEARTBEAT); /* 0x603F */
    assert_int_equal(drv.co.node.ram.error_register & CO_ERR_REG_COMM, CO_ERR_REG_COMM);
}

/* Master lost, the fault reset and the drive enabled again without its
 * heartbeat: the consumer times again and faults it, with a new EMCY 0x8130
 * (issue 22 defect 5); a heartbeat in time keeps it enabled. */
static void test_watchdog_rearmed_at_enable_after_master_lost(void **state)
{
    int from, i;
    (void)state;
    for (i = 0; i < 20 && drv.state != DRIVE_FAULT; i++) {
        ticks(1);
    }
    assert_int_equal(drv.fault, DRIVE_FAULT_MASTER_LOST);
    ticks(1); /* FAULT REACTION ACTIVE to FAULT */
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x00u, 2u);
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x80u, 2u);
    assert_int_equal(drv.state, DRIVE_IDLE);
    for (i = 0; i < 40; i++) {
        ticks(1); /* not enabled: no reaction, whatever the time */
    }
    assert_int_equal(drv.state, DRIVE_IDLE);
    from = n_sent();
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x06u, 2u);
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x07u, 2u);
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x0Fu, 2u);
    assert_true(power.on);
    for (i = 0; i < 20 && drv.state != DRIVE_FAULT; i++) {
        ticks(1);
    }
    assert_int_equal(drv.state, DRIVE_FAULT);
    assert_int_equal(drv.fault, DRIVE_FAULT_MASTER_LOST);
    assert_false(power.on);
    assert_int_equal(count_id(from, EMCY, CO_EMCY_HEARTBEAT), 1);
    /* the master back: enabled, it stays so */
    ticks(1);
    heartbeat();
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x00u, 2u);
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x80u, 2u);
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x06u, 2u);
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x07u, 2u);
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x0Fu, 2u);
    for (i = 0; i < 12; i++) { /* beyond the consumer time (10 ms) */
        step();
        heartbeat();
        ticks(1);
    }
    assert_true(power.on);
}

/* An RPDO of the wrong length sets the warning bit 7 of the statusword,
 * the next one of the right length clears it (issue 22 defect 11). */
static void test_warning_bit_follows_the_rpdo_length(void **state)
{
    const uint8_t cw[3] = {0x0Fu, 0x00u, 8u};
    (void)state;
    rx(0x200u + NODE, 2u, cw);
    ticks(1);
    assert_int_equal(drv.co.node.ram.statusword & 0x80u, 0x80u);
    rx(0x200u + NODE, 3u, cw);
    ticks(1);
    assert_int_equal(drv.co.node.ram.statusword & 0x80u, 0u);
    assert_int_equal(drv.co.node.ram.statusword & 0x6Fu, 0x27u);
}

/* 0x6064/0x606C follow the sensor set at each SYNC in any state, not only
 * in OPERATION ENABLED (issue 22 defect 16). */
static void test_actual_values_current_when_disabled(void **state)
{
    (void)state;
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x06u, 2u); /* READY TO SWITCH ON */
    sdo_write(0x2300u, 1u, 0x12345u, 4u);
    sdo_write(0x2300u, 2u, (uint32_t)-0x2345, 4u);
    sdo_write(0x2301u, 1u, 0x777u, 4u);
    sdo_write(0x2301u, 2u, 0x888u, 4u);
    rx(0x080u, 0u, NULL);
    assert_int_equal(drv.co.node.ram.position_actual[0], 0x12345);
    assert_int_equal(drv.co.node.ram.position_actual[1], -0x2345);
    assert_int_equal(drv.co.node.ram.velocity_actual[0], 0x777);
    assert_int_equal(drv.co.node.ram.velocity_actual[1], 0x888);
}

/* Every object with a source in haac_od.toml (the telemetry's dictionary
 * side) takes its element of the step's result: a result of distinct words
 * through the output, then each sub-index's RAM word is its element's. */
static void test_output_writes_every_sourced_object(void **state)
{
    ctrl_result_t r;
    uint32_t words[(sizeof r + 3u) / 4u];
    int32_t torque[HAAC_MAX_JOINTS] = {0};
    const haac_od_telem_t *list = haac_od_telem_list();
    uint32_t i;
    (void)state;
    assert_true(HAAC_OD_TELEM_COUNT > 0u);
    for (i = 0u; i < (uint32_t)(sizeof words / sizeof words[0]); i++) {
        words[i] = 0x40000000u + (i + 1u) * 0x00010001u; /* a distinct normal float per word */
    }
    memcpy(&r, words, sizeof r);
    drive_canopen_output(&drv, torque, &r, 0u);
    for (i = 0u; i < HAAC_OD_TELEM_COUNT; i++) {
        const co_od_entry_t *e = co_od_find(&haac_od, list[i].index, list[i].sub, NULL);
        uint32_t got, want;
        assert_non_null(e);
        assert_int_equal(e->loc, CO_LOC_RAM);
        memcpy(&got, (const uint8_t *)&drv.co.node.ram + e->offset, 4u);
        memcpy(&want, (const uint8_t *)&r + list[i].result_offset, 4u);
        if (got != want) {
            fail_msg("object 0x%04X.%u is 0x%08X, its result element 0x%08X: the output does not write it",
                     list[i].index, list[i].sub, got, want);
        }
    }
}

/* 0x6060 in OPERATION ENABLED: the same mode accepted, CSP to CST (by
 * RPDO1 with the controlword) in force at the next SYNC, CST to CSP refused
 * (issue 22 defect 10). */
static void test_mode_change_while_enabled(void **state)
{
    const uint8_t cst[3] = {0x0Fu, 0x00u, 10u};
    uint8_t m[8] = {0x2Fu, 0x60u, 0x60u, 0u, 8u, 0, 0, 0};
    (void)state;
    sdo_write(HAAC_OD_MODE, 0u, 8u, 1u);
    rx(0x200u + NODE, 3u, cst);
    assert_int_equal(drv.co.node.ram.mode, 10);
    step();
    assert_int_equal(drv.co.node.ram.mode_display, 10);
    assert_int_equal(drv.co.node.ram.statusword & 0x6Fu, 0x27u);
    rx(0x600u + NODE, 8u, m);
    assert_int_equal(sent[n_sent() - 1].data[0], 0x80u);
    assert_int_equal(co_get_u32(&sent[n_sent() - 1].data[4]), CO_ABORT_STATE);
    assert_int_equal(drv.co.node.ram.mode_display, 10);
}

/* 0x60C2 is writable: a master's 1 ms (1 x 10^-3 s, written sub 1 then
 * sub 2) is the control period after the pair is whole; a period the
 * drive cannot run is refused at the enable; unchanged in OPERATION
 * ENABLED only (issue 22 defect 15). */
static void test_interpolation_period_written_by_the_master(void **state)
{
    uint8_t m[8] = {0x2Fu, 0xC2u, 0x60u, 1u, 2u, 0, 0, 0}; /* 2 x 10^-5 s: 20 us */
    (void)state;
    rx(0x600u + NODE, 8u, m);
    assert_int_equal(sent[n_sent() - 1].data[0], 0x80u); /* enabled: a change is refused */
    assert_int_equal(co_get_u32(&sent[n_sent() - 1].data[4]), CO_ABORT_STATE);
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x06u, 2u); /* READY TO SWITCH ON */
    sdo_write(0x60C2u, 1u, 1u, 1u);
    assert_int_equal(drv.cfg.params.period_us, 1250u);
    sdo_write(0x60C2u, 2u, 0xFDu, 1u); /* -3 */
    assert_int_equal(drv.cfg.params.period_us, 1000u);
    sdo_write(0x60C2u, 1u, 5u, 1u); /* 5 ms: not a period of the drive */
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x07u, 2u);
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x0Fu, 2u);
    assert_false(power.on);
    assert_int_equal(drv.co.node.ram.statusword & 0x6Fu, 0x23u); /* SWITCHED ON */
    sdo_write(0x60C2u, 1u, 1u, 1u);
    sdo_write(HAAC_OD_CONTROLWORD, 0u, 0x0Fu, 2u);
    assert_true(power.on);
    assert_int_equal(drv.cfg.params.period_us, 1000u);
    sdo_write(0x60C2u, 2u, 0xFDu, 1u); /* unchanged: accepted while enabled */
}

/* An NMT stop while enabled is a fault by 0x6007 too: its EMCY is the
 * drive's (the heartbeat consumer saw nothing), exactly one. */
static void test_nmt_stop_raises_one_emcy(void **state)
{
    int from = n_sent();
    (void)state;
    nmt(CO_NMT_CS_STOP);
    assert_int_equal(count_id(from, EMCY, CO_EMCY_HEARTBEAT), 1);
}

/* ---- the store: what a reboot puts in force ---- */

static char store_path[64];
static struct hal_nvm nvm;

static void boot(drive_protocol_t protocol, uint8_t node)
{
    drive_config_t cfg;
    drive_hal_t hal;

    memset(&drv, 0, sizeof drv);
    hal_mem_can_init(&can, sent, MAX_TX);
    drive_config_default(&cfg, ctrl_backend_find("f32"));
    cfg.protocol = protocol;
    cfg.node_id = node;
    cfg.sync = DRIVE_SYNC_SENSOR;
    memset(&hal, 0, sizeof hal);
    hal.can = &can;
    hal.tick = &tick;
    hal.accel = &accel;
    hal.power = &power;
    hal.nvm = &nvm;
    assert_int_equal(drive_init(&drv, &cfg, &hal), HAAC_OK);
}

static int store_setup(void **state)
{
    int fd;
    (void)state;
    strcpy(store_path, "/tmp/haac-test-drive-storeXXXXXX");
    fd = mkstemp(store_path);
    assert_true(fd >= 0);
    close(fd);
    unlink(store_path); /* linux_nvm_open creates it erased */
    assert_int_equal(linux_nvm_open(&nvm, store_path), HAAC_OK);
    return 0;
}

static int store_teardown(void **state)
{
    (void)state;
    linux_nvm_close(&nvm);
    unlink(store_path);
    return 0;
}

static void dbc_rx(uint32_t id, const uint8_t *data, uint8_t dlc)
{
    rx(id, dlc, data);
}

static void dbc_sensor_set(uint8_t seq)
{
    struct haac_can_sensor_j1_t m;
    uint8_t d[8];
    memset(&m, 0, sizeof m);
    m.seq = seq;
    assert_true(haac_can_sensor_j1_pack(d, &m, sizeof d) > 0);
    dbc_rx(HAAC_CAN_SENSOR_J1_FRAME_ID, d, HAAC_CAN_SENSOR_J1_LENGTH);
    dbc_rx(HAAC_CAN_SENSOR_J2_FRAME_ID, d, HAAC_CAN_SENSOR_J2_LENGTH);
}

/* 0x2020 sub 1, 3, 4 stored over CANopen are the drive's supervision after
 * a reboot, on CANopen and on the DBC protocol (whose Store keeps the same
 * record): the communication timeout of 3 periods trips on a gap of 4 sets. */
static void test_stored_supervision_in_force_in_both_protocols(void **state)
{
    struct haac_can_command_t cmd;
    uint8_t d[8];
    (void)state;
    boot(DRIVE_PROTOCOL_CANOPEN, (uint8_t)NODE);
    sdo_write(HAAC_OD_SUPERVISION, 1u, 3u, 4u);
    sdo_write(HAAC_OD_SUPERVISION, 3u, 100u, 4u);
    sdo_write(HAAC_OD_SUPERVISION, 4u, 2u, 4u);
    sdo_write(HAAC_OD_STORE_PARAMETERS, 1u, 0x65766173u, 4u);
    boot(DRIVE_PROTOCOL_CANOPEN, (uint8_t)NODE);
    assert_int_equal(drv.co.node.ram.param_source, STORE_SRC_COPY_A);
    assert_int_equal(drv.cfg.comm_timeout_periods, 3u);
    assert_int_equal(drv.cfg.sensor_jump_rad_q16, 100u);
    assert_int_equal(drv.cfg.sensor_frozen_sets, 2u);
    sdo_write(HAAC_OD_PROTOCOL, 0u, 0u, 1u); /* the DBC protocol after the next reset */
    sdo_write(HAAC_OD_STORE_PARAMETERS, 1u, 0x65766173u, 4u);
    boot(DRIVE_PROTOCOL_STORED, 1u);
    assert_int_equal(drive_protocol(&drv), DRIVE_PROTOCOL_DBC);
    assert_int_equal(drv.cfg.comm_timeout_periods, 3u);
    assert_int_equal(drv.cfg.sensor_jump_rad_q16, 100u);
    assert_int_equal(drv.cfg.sensor_frozen_sets, 2u);
    memset(&cmd, 0, sizeof cmd);
    cmd.cmd = PROTO_CMD_ENABLE;
    assert_true(haac_can_command_pack(d, &cmd, sizeof d) > 0);
    dbc_rx(HAAC_CAN_COMMAND_FRAME_ID, d, HAAC_CAN_COMMAND_LENGTH);
    assert_int_equal(drv.state, DRIVE_RUN);
    dbc_sensor_set(1u);
    assert_int_equal(drv.state, DRIVE_RUN);
    dbc_sensor_set(5u); /* 4 periods later: more than 3 */
    assert_int_equal(drv.state, DRIVE_FAULT);
    assert_int_equal(drv.fault, DRIVE_FAULT_COMM_TIMEOUT);
}

/* A record with a value the drive refuses (written here behind the
 * dictionary's checks, as another firmware's ranges would make it): the
 * application's objects are their defaults, the communication set is as
 * stored, and 0x2002 says so. */
static void test_refused_value_keeps_the_stored_communication_set(void **state)
{
    (void)state;
    boot(DRIVE_PROTOCOL_CANOPEN, (uint8_t)NODE);
    sdo_write(HAAC_OD_HB_PRODUCER_MS, 0u, 250u, 2u);
    sdo_write(HAAC_OD_SUPERVISION, 3u, 100u, 4u);
    drv.co.node.ram.supervision.comm_timeout_periods = 0u; /* below its limit of 1 */
    assert_int_equal(drive_store(&drv, STORE_SET_ALL, 0), HAAC_OK);
    boot(DRIVE_PROTOCOL_CANOPEN, (uint8_t)NODE);
    assert_int_equal(drv.co.node.ram.param_source, STORE_SRC_REFUSED);
    assert_int_equal(drv.co.node.ram.hb_producer_ms, 250u);
    assert_int_equal(drv.co.node.ram.supervision.sensor_jump_q16, 6554u);
    assert_int_equal(drv.cfg.comm_timeout_periods, 10u);
}

/* PMin above the preset's PMax, raised PMax first: consistent as a whole,
 * not entry by entry in the record's order; it loads whole. */
static void test_consistent_set_loads_whole(void **state)
{
    float lo, hi;
    uint32_t v;
    (void)state;
    boot(DRIVE_PROTOCOL_CANOPEN, (uint8_t)NODE);
    hi = drv.cfg.params.p_max[0];
    assert_true(hi > 0.0f);
    lo = 2.0f * hi;
    hi = 4.0f * hi;
    memcpy(&v, &hi, sizeof v);
    sdo_write(0x2100u + PARAM_P_MAX, 1u, v, 4u);
    memcpy(&v, &lo, sizeof v);
    sdo_write(0x2100u + PARAM_P_MIN, 1u, v, 4u);
    sdo_write(HAAC_OD_STORE_PARAMETERS, 1u, 0x65766173u, 4u);
    boot(DRIVE_PROTOCOL_CANOPEN, (uint8_t)NODE);
    assert_int_equal(drv.co.node.ram.param_source, STORE_SRC_COPY_A);
    assert_true(drv.cfg.params.p_min[0] == lo && drv.cfg.params.p_max[0] == hi);
}

/* What a port reads through drive.h's accessors (the boards' store erase,
 * the Linux drive's status line): the store, the bit rate in force, and
 * whether the copy the next store writes may be erased now (not in RUN). */
static void test_port_accessors_report_the_store(void **state)
{
    drive_store_info_t si;
    (void)state;
    boot(DRIVE_PROTOCOL_CANOPEN, (uint8_t)NODE);
    drive_store_info(&drv, &si);
    assert_int_equal(si.has_nvm, 1u);
    assert_int_equal(si.valid, 0u);
    assert_int_equal(si.seq, 0u);
    assert_int_equal(si.source, STORE_SRC_DEFAULTS);
    assert_int_equal(drive_bit_rate_kbit(&drv), 1000u);
    assert_int_equal(drive_store_preparable(&drv), 0); /* nothing stored */
    assert_int_equal(drive_store_prepare(&drv), HAAC_ESTATE);
    sdo_write(HAAC_OD_BIT_RATE_KBIT, 0u, 500u, 2u);
    sdo_write(HAAC_OD_STORE_PARAMETERS, 1u, 0x65766173u, 4u);
    boot(DRIVE_PROTOCOL_CANOPEN, (uint8_t)NODE);
    drive_store_info(&drv, &si);
    assert_int_equal(si.valid, 1u);
    assert_int_equal(si.source, STORE_SRC_COPY_A);
    assert_int_equal(si.seq, drv.store.seq);
    assert_int_equal(si.copy, drv.store.copy);
    assert_true(si.seq != 0u);
    assert_int_equal(si.format, HAAC_OD_STORE_FORMAT);
    assert_int_equal(drive_bit_rate_kbit(&drv), 500u);
    assert_int_equal(drive_state(&drv), DRIVE_IDLE);
    assert_int_equal(drive_store_preparable(&drv), 1);
    assert_int_equal(drive_enable(&drv), HAAC_OK);
    assert_int_equal(drive_state(&drv), DRIVE_RUN);
    assert_int_equal(drive_store_preparable(&drv), 0); /* the erase masks interrupts: never in RUN */
    assert_int_equal(drive_store_prepare(&drv), HAAC_ESTATE);
    drive_disable(&drv);
    assert_int_equal(drive_store_prepare(&drv), HAAC_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_controlword_exits_send_zero_torque_at_once, setup),
        cmocka_unit_test_setup(test_nmt_exits_send_zero_torque_at_once, setup),
        cmocka_unit_test_setup(test_reset_node_sends_zero_torque_at_once, setup),
        cmocka_unit_test_setup(test_fault_sends_zero_torque_at_once, setup),
        cmocka_unit_test_setup(test_lost_heartbeat_zero_torque_at_once_and_one_emcy, setup),
        cmocka_unit_test_setup(test_nmt_stop_raises_one_emcy, setup),
        cmocka_unit_test_setup(test_mode_change_while_enabled, setup),
        cmocka_unit_test_setup(test_actual_values_current_when_disabled, setup),
        cmocka_unit_test_setup(test_output_writes_every_sourced_object, setup),
        cmocka_unit_test_setup(test_interpolation_period_written_by_the_master, setup),
        cmocka_unit_test_setup(test_warning_bit_follows_the_rpdo_length, setup),
        cmocka_unit_test_setup(test_watchdog_rearmed_at_enable_after_master_lost, setup),
        cmocka_unit_test_setup_teardown(test_stored_supervision_in_force_in_both_protocols, store_setup,
                                        store_teardown),
        cmocka_unit_test_setup_teardown(test_refused_value_keeps_the_stored_communication_set, store_setup,
                                        store_teardown),
        cmocka_unit_test_setup_teardown(test_consistent_set_loads_whole, store_setup, store_teardown),
        cmocka_unit_test_setup_teardown(test_port_accessors_report_the_store, store_setup, store_teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
