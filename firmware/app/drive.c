/*
 * drive.c - the joint-drive application (see drive.h for the contract).
 */
#include <stddef.h>
#include <string.h>
#include "drive_int.h"
#include "proto.h"
#include "gen/haac_layout.h"
#include "gen/haac_telem.h"

#define ALL_JOINTS(n) ((uint8_t)((1u << (n)) - 1u))

#define IS_CANOPEN(d) DRIVE_IS_CANOPEN(d)

/* The command handlers are kept out of drive_on_frame so that their large
 * locals (a ctrl_params_t copy) are not on the stack of the sensor path,
 * which continues into the control step (worst-case stack of the control
 * interrupt, docs/mcu.md). */
#if defined(__GNUC__)
#define DRIVE_NOINLINE __attribute__((noinline))
#else
#define DRIVE_NOINLINE
#endif

static uint8_t numeric_id(const drive_t *d)
{
    return (d->cfg.backend != NULL && strcmp(d->cfg.backend->name, "q16") == 0) ? 1u : 0u;
}

uint8_t drive_joints(const drive_t *d)
{
    const model_info_t *info = model_info(d->cfg.params.model);
    return info != NULL ? info->n : 0u;
}

haac_err_t drive_send(drive_t *d, const hal_can_frame_t *f)
{
    haac_err_t err = hal_can_send(d->hal.can, f);

    if (err == HAAC_OK) {
        d->stats.tx_frames++;
        drive_trace_sent(d, f);
        return HAAC_OK;
    }
    d->stats.tx_dropped++;
    if (err == HAAC_EIO) {
        d->tx_io_error = 1; /* faulted on the next tick (no recursion from here) */
    }
    return err;
}

static haac_err_t send(drive_t *d, uint32_t id, uint8_t dlc, const uint8_t *data)
{
    hal_can_frame_t f;

    f.id = id + d->id_offset;
    f.dlc = dlc;
    memset(f.data, 0, sizeof f.data);
    memcpy(f.data, data, dlc);
    return drive_send(d, &f);
}

/* The state, and with it the power stage: on exactly in RUN. */
static void set_state(drive_t *d, drive_state_t st)
{
    d->state = st;
    if (d->hal.power != NULL) {
        (void)hal_power_set(d->hal.power, st == DRIVE_RUN);
    }
}

static int32_t q16_of(float x)
{
    float v = x * 65536.0f;
    if (v >= 2147483520.0f) {
        return INT32_MAX;
    }
    return (int32_t)v;
}

/* ---- outgoing frames ---- */

static void send_torque(drive_t *d, const int32_t *tau_q16, uint32_t flags)
{
    struct haac_can_torque_t m;
    uint8_t buf[HAAC_CAN_TORQUE_LENGTH];

    memset(&m, 0, sizeof m);
    m.tau1 = proto_torque_raw(tau_q16 != NULL ? tau_q16[0] : 0);
#if HAAC_MAX_JOINTS > 1
    m.tau2 = proto_torque_raw(tau_q16 != NULL ? tau_q16[1] : 0);
#endif
    m.seq = d->last_seq;
    m.state = (uint8_t)d->state;
    m.sat1 = (flags & CTRL_OUT_SAT(0)) != 0u ? 1u : 0u;
    m.sat2 = (flags & CTRL_OUT_SAT(1)) != 0u ? 1u : 0u;
    m.ctrl_fault = (flags & CTRL_OUT_FAULT) != 0u ? 1u : 0u;
    (void)haac_can_torque_pack(buf, &m, sizeof buf);
    if (send(d, HAAC_CAN_TORQUE_FRAME_ID, sizeof buf, buf) != HAAC_OK) {
        d->stats.tx_torque_dropped++; /* reported in DriveHealth.TorqueDrops */
    }
}

/* The torque out through the protocol: the DBC's Torque frame now, or
 * CANopen's torque demand (TPDO2 at the SYNC). r: the step's result or NULL.
 * The dictionary's process objects follow in both protocols (the trace
 * samples them, docs/trace.md). */
static void put_torque(drive_t *d, const int32_t *tau_q16, const ctrl_result_t *r, uint32_t flags)
{
#if HAAC_CANOPEN
    drive_canopen_output(d, tau_q16, r, flags);
    if (IS_CANOPEN(d)) {
        return;
    }
#endif
    (void)r;
    send_torque(d, tau_q16, flags);
}

void drive_output(drive_t *d, const int32_t *torque_q16, uint32_t flags)
{
    put_torque(d, torque_q16, NULL, flags);
}

static void send_fault_frame(drive_t *d)
{
    struct haac_can_drive_fault_t m;
    uint8_t buf[HAAC_CAN_DRIVE_FAULT_LENGTH];

    m.fault_code = (uint8_t)d->fault;
    m.state = (uint8_t)d->state;
    m.fault_count = (uint16_t)d->stats.faults;
    m.detail = d->fault_detail;
    (void)haac_can_drive_fault_pack(buf, &m, sizeof buf);
    send(d, HAAC_CAN_DRIVE_FAULT_FRAME_ID, sizeof buf, buf);
}

static void send_ack(drive_t *d, uint8_t cmd, haac_err_t result, uint8_t arg, float value)
{
    struct haac_can_ack_t m;
    uint8_t buf[HAAC_CAN_ACK_LENGTH];

    m.cmd = cmd;
    m.result = (int8_t)result;
    m.state = (uint8_t)d->state;
    m.arg = arg;
    m.value = value;
    (void)haac_can_ack_pack(buf, &m, sizeof buf);
    send(d, HAAC_CAN_ACK_FRAME_ID, sizeof buf, buf);
}

/* The telemetry of one step: the frames of the generated send list
 * (firmware/proto/haac_telemetry.toml), in its order, queued before the
 * step's torque. */
void drive_telem_fields(const drive_t *d, haac_telem_drive_t *drv)
{
    drv->seq = d->last_seq;
    drv->state = (uint8_t)d->state;
    drv->fault_code = (uint8_t)d->fault;
    drv->controller = (uint8_t)d->cfg.params.kind;
    drv->numeric = numeric_id(d);
    drv->rx_bad_count = (uint16_t)(d->stats.rx_unknown_id + d->stats.rx_bad_dlc + d->stats.rx_bad_range +
                                   d->stats.rx_stale_seq + d->stats.rx_rejected);
}

static void send_telemetry(drive_t *d, const ctrl_result_t *r)
{
    haac_telem_drive_t drv;
    uint8_t buf[HAAC_TELEM_MAX_LENGTH];
    uint32_t i;

    drive_telem_fields(d, &drv);
    for (i = 0; i < HAAC_TELEM_FRAME_COUNT; i++) {
        (void)send(d, haac_telem_frames[i].frame_id, haac_telem_pack(i, r, &drv, buf), buf);
    }
}

static void send_health(drive_t *d)
{
    struct haac_can_drive_health_t m;
    uint8_t buf[HAAC_CAN_DRIVE_HEALTH_LENGTH];
    hal_can_health_t h;

    hal_can_health(d->hal.can, &h);
    m.tec = h.tec;
    m.rec = h.rec;
    m.can_state = (uint8_t)h.state;
    m.err_passive_count = (uint8_t)(h.error_passive_events & 0x3Fu);
    m.bus_off_count = (uint8_t)h.bus_off_events;
    m.tx_drops = (uint16_t)(h.tx_dropped + d->stats.tx_dropped); /* dropped by the port + refused */
    m.torque_drops = (uint8_t)d->stats.tx_torque_dropped;
    m.ctrl_overruns = (uint8_t)hal_tick_overruns(d->hal.tick);
    (void)haac_can_drive_health_pack(buf, &m, sizeof buf);
    send(d, HAAC_CAN_DRIVE_HEALTH_FRAME_ID, sizeof buf, buf);
}

/* The sequence number of the newest stored record, 0 without one. */
static uint32_t store_seq(const drive_t *d)
{
#if HAAC_CANOPEN
    return d->store.valid ? d->store.seq : 0u;
#else
    (void)d;
    return 0u;
#endif
}

/* BootInfo (DBC protocol, once at boot): node, protocol, where the
 * parameters came from (BootInfo.ParamSource = store_source_t, 7: no NVM). */
static void send_boot_info(drive_t *d)
{
    struct haac_can_boot_info_t m;
    uint8_t buf[HAAC_CAN_BOOT_INFO_LENGTH];

    m.node_id = d->node_id;
    m.protocol = (uint8_t)d->protocol;
#if HAAC_CANOPEN
    m.param_source = d->hal.nvm != NULL ? (uint8_t)d->store.source : 7u;
    m.store_format = (uint8_t)HAAC_OD_STORE_FORMAT;
#else
    m.param_source = 7u;
    m.store_format = 0u;
#endif
    m.store_seq = store_seq(d);
    (void)haac_can_boot_info_pack(buf, &m, sizeof buf);
    send(d, HAAC_CAN_BOOT_INFO_FRAME_ID, sizeof buf, buf);
}

static void send_heartbeat(drive_t *d)
{
    struct haac_can_heartbeat_t m;
    uint8_t buf[HAAC_CAN_HEARTBEAT_LENGTH];

    m.state = (uint8_t)d->state;
    m.fault_code = (uint8_t)d->fault;
    m.controller = (uint8_t)d->cfg.params.kind;
    m.numeric = numeric_id(d);
    m.sync = (uint8_t)d->cfg.sync;
    m.uptime_ms = (uint32_t)(hal_tick_now_us(d->hal.tick) / 1000u);
    (void)haac_can_heartbeat_pack(buf, &m, sizeof buf);
    send(d, HAAC_CAN_HEARTBEAT_FRAME_ID, sizeof buf, buf);
    if (d->state == DRIVE_FAULT) {
        send_fault_frame(d);
        send_torque(d, NULL, CTRL_OUT_FAULT); /* repeated: a lost one must not leave the last torque */
    }
    if (d->accel_on) {
        struct haac_can_accel_status_t a;
        uint8_t abuf[HAAC_CAN_ACCEL_STATUS_LENGTH];
        a.produced = d->sampler.seen;
        a.overruns = (uint16_t)d->sampler.overruns;
        a.pending = (uint16_t)sampler_pending(&d->sampler);
        (void)haac_can_accel_status_pack(abuf, &a, sizeof abuf);
        send(d, HAAC_CAN_ACCEL_STATUS_FRAME_ID, sizeof abuf, abuf);
    }
    send_health(d);
}

static void send_accel_batches(drive_t *d, int flush)
{
    uint32_t first;
    int16_t raw[SAMPLER_BATCH];

    while (sampler_next_batch(&d->sampler, flush, &first, raw)) {
        struct haac_can_accel_batch_t m;
        uint8_t buf[HAAC_CAN_ACCEL_BATCH_LENGTH];
        m.seq = (uint16_t)first;
        m.s0 = raw[0];
        m.s1 = raw[1];
        m.s2 = raw[2];
        (void)haac_can_accel_batch_pack(buf, &m, sizeof buf);
        send(d, HAAC_CAN_ACCEL_BATCH_FRAME_ID, sizeof buf, buf);
    }
}

/* ---- state machine ---- */

void drive_fault(drive_t *d, drive_fault_t code, int32_t detail)
{
    if (d == NULL || d->state == DRIVE_FAULT) {
        return;
    }
    set_state(d, DRIVE_FAULT); /* power stage off first */
    d->fault = code;
    d->fault_detail = detail;
    d->stats.faults++;
    d->fresh = 0;
    drive_trace_fault(d);
#if HAAC_CANOPEN
    if (IS_CANOPEN(d)) {
        drive_canopen_on_fault(d); /* fault reaction, zero torque, EMCY */
        return;
    }
#endif
    send_fault_frame(d); /* the emergency first (highest priority id) */
    send_torque(d, NULL, CTRL_OUT_FAULT);
}

static uint32_t heartbeat_ticks(const drive_t *d);

static void reset_sensor_assembly(drive_t *d)
{
    d->incoming_mask = 0;
    d->have_last = 0;
    d->fresh = 0;
    d->frozen_sets = 0;
    d->ticks_without_sensor = 0;
}

/* The backend's indirect call stays in this function (its stack hint). */
DRIVE_NOINLINE int drive_step(drive_t *d)
{
    ctrl_result_t r;
    haac_err_t err;

    err = d->cfg.backend->step(&d->ctx, d->k, &d->sample, &r);
    d->fresh = 0;
    if (err != HAAC_OK) {
        drive_fault(d, DRIVE_FAULT_CONTROL, (int32_t)err);
        return 0;
    }
    d->stats.steps++;
    if (d->streaming && d->telem_count++ % d->telem_decimation == 0u) {
        send_telemetry(d, &r);
    }
    put_torque(d, r.torque_q16, &r, r.flags);
    drive_trace_step(d, &r);
    return 1;
}

/*
 * Plausibility of a new set against the previous one, gap periods later
 * (gap = 1 without loss). Rules (docs/design.md, "Sensor plausibility"):
 *   jump:   |q - q_prev - qdot_prev gap h| > sensor_jump_rad: the position
 *           moved other than its own velocity says (a step, a corrupted value),
 *           or |qdot - qdot_prev| > qddot_limit gap h: an impossible
 *           acceleration;
 *   frozen: sensor_frozen_sets identical sets in a row while the reported
 *           velocity is not zero (a sensor that stopped updating).
 * Either latches a fault (zero torque). Returns 0 if the set must not be used.
 */
static int sensor_plausible(drive_t *d, const ctrl_sample_t *s, uint32_t gap)
{
    uint8_t i;
    int same = 1;
    int moving = 0;

    if (!d->have_last) {
        return 1;
    }
    for (i = 0; i < drive_joints(d); i++) {
        /* predicted move in Q16.16 rad: qdot (Q16.16 rad/s) x gap x h */
        int64_t pred = (int64_t)d->sample.qdot_q16[i] * (int64_t)gap * (int64_t)d->cfg.params.period_us / 1000000;
        int64_t dev = (int64_t)s->q_q16[i] - (int64_t)d->sample.q_q16[i] - pred;
        if (d->cfg.sensor_jump_rad_q16 != 0u &&
            (dev > (int64_t)d->cfg.sensor_jump_rad_q16 || -dev > (int64_t)d->cfg.sensor_jump_rad_q16)) {
            drive_fault(d, DRIVE_FAULT_SENSOR_JUMP, (int32_t)(dev > INT32_MAX ? INT32_MAX : (dev < -INT32_MAX ? -INT32_MAX : dev)));
            return 0;
        }
        if (d->cfg.sensor_jump_rad_q16 != 0u) {
            int64_t dv = (int64_t)s->qdot_q16[i] - (int64_t)d->sample.qdot_q16[i];
            int64_t dv_max = (int64_t)d->qddot_limit_q16 * (int64_t)gap * (int64_t)d->cfg.params.period_us / 1000000;
            if (dv > dv_max || -dv > dv_max) {
                drive_fault(d, DRIVE_FAULT_SENSOR_JUMP, (int32_t)(dv > INT32_MAX ? INT32_MAX : (dv < -INT32_MAX ? -INT32_MAX : dv)));
                return 0;
            }
        }
        if (s->q_q16[i] != d->sample.q_q16[i] || s->qdot_q16[i] != d->sample.qdot_q16[i]) {
            same = 0;
        }
        if (s->qdot_q16[i] != 0) {
            moving = 1;
        }
    }
    d->frozen_sets = (same && moving) ? d->frozen_sets + 1u : 0u;
    if (d->cfg.sensor_frozen_sets != 0u && d->frozen_sets >= d->cfg.sensor_frozen_sets) {
        drive_fault(d, DRIVE_FAULT_SENSOR_FROZEN, (int32_t)d->frozen_sets);
        return 0;
    }
    return 1;
}

/*
 * A complete set, gap periods after the last one: the gap against the
 * communication timeout, the plausibility rules, then the newest set.
 * Returns 0 if it must not be used (a fault may have latched).
 */
static int accept_set(drive_t *d, const ctrl_sample_t *s, uint32_t gap)
{
    if (d->have_last && gap > d->cfg.comm_timeout_periods) {
        /* the sequence numbers say that more than the allowed number of
         * periods passed without data: the same rule as the tick watchdog,
         * independent of how fast the wall clock runs (lockstep) */
        drive_fault(d, DRIVE_FAULT_COMM_TIMEOUT, (int32_t)gap);
        return 0;
    }
    if (!sensor_plausible(d, s, gap)) {
        return 0;
    }
    d->sample = *s;
    d->have_last = 1;
    d->fresh = 1;
    d->ticks_without_sensor = 0;
    return 1;
}

static void on_sensor(drive_t *d, uint8_t joint, const hal_can_frame_t *f)
{
    struct haac_can_sensor_j1_t m; /* SensorJ1 and SensorJ2 share the layout */
    int32_t qdot_q16;
    ctrl_sample_t s;
    uint32_t gap;

    if (joint >= drive_joints(d)) {
        d->stats.rx_unknown_id++;
        return;
    }
    if (f->dlc != HAAC_CAN_SENSOR_J1_LENGTH || haac_can_sensor_j1_unpack(&m, f->data, f->dlc) != 0) {
        d->stats.rx_bad_dlc++;
        return;
    }
    qdot_q16 = m.qdot * 4;
    if (!haac_can_sensor_j1_q_is_in_range(m.q) || !haac_can_sensor_j1_qdot_is_in_range(m.qdot) ||
        m.q > d->q_limit_q16 || m.q < -d->q_limit_q16 || qdot_q16 > d->qdot_limit_q16 ||
        qdot_q16 < -d->qdot_limit_q16) {
        d->stats.rx_bad_range++;
        return;
    }
    if (d->state != DRIVE_RUN) {
        d->stats.rx_ignored++;
        return;
    }
    if (d->have_last && !proto_seq_newer(m.seq, d->last_seq)) {
        d->stats.rx_stale_seq++;
        return;
    }
    if (d->incoming_mask != 0u && m.seq != d->incoming_seq) {
        /* another set started (newer), or the set being assembled carries a
         * sequence number from the future (a corrupted frame): either way the
         * incomplete set is dropped and assembly restarts with this frame */
        d->stats.rx_stale_seq++;
        d->incoming_mask = 0;
    }
    if ((d->incoming_mask & (1u << joint)) != 0u) {
        d->stats.rx_duplicate++;
    }
    d->incoming_seq = m.seq;
    d->incoming_q[joint] = m.q;
    d->incoming_qdot[joint] = qdot_q16;
    d->incoming_mask = (uint8_t)(d->incoming_mask | (1u << joint));
    if (d->incoming_mask != d->joint_mask) {
        return;
    }
    /* complete set */
    memset(&s, 0, sizeof s);
    memcpy(s.q_q16, d->incoming_q, sizeof s.q_q16);
    memcpy(s.qdot_q16, d->incoming_qdot, sizeof s.qdot_q16);
    d->incoming_mask = 0;
    gap = d->have_last ? (uint8_t)(m.seq - d->last_seq) : 1u;
    if (!accept_set(d, &s, gap)) {
        return;
    }
    if (d->cfg.sync == DRIVE_SYNC_SENSOR) {
        d->k += gap - 1u; /* lost sets: the trajectory keeps the host's time */
    }
    d->last_seq = m.seq;
    if (d->cfg.sync == DRIVE_SYNC_SENSOR && drive_step(d)) {
        d->k++; /* the host's time: the next set's step */
    }
}

int drive_take_set(drive_t *d, const ctrl_sample_t *s, uint32_t gap)
{
    uint8_t i;

    for (i = 0; i < drive_joints(d); i++) {
        int32_t q = s->q_q16[i];
        int32_t qdot = s->qdot_q16[i];
        if (!haac_can_sensor_j1_q_is_in_range(q) || !haac_can_sensor_j1_qdot_is_in_range(qdot / 4) ||
            q > d->q_limit_q16 || q < -d->q_limit_q16 || qdot > d->qdot_limit_q16 || qdot < -d->qdot_limit_q16) {
            d->stats.rx_bad_range++;
            return 0;
        }
    }
    return accept_set(d, s, gap);
}

/* Input limits and joint set of the configured controller and model. */
static void apply_limits(drive_t *d)
{
    d->q_limit_q16 = q16_of(d->cfg.params.q_limit_rad);
    d->qdot_limit_q16 = q16_of(d->cfg.params.qdot_limit_rad_s);
    d->qddot_limit_q16 = q16_of(d->cfg.params.qddot_limit_rad_s2);
    d->joint_mask = ALL_JOINTS(drive_joints(d));
}

/* Parameters change in IDLE only (and while drive_init loads the store). */
static int params_writable(const drive_t *d)
{
    return d->state == DRIVE_IDLE || d->state == DRIVE_BOOT;
}

haac_err_t drive_enable(drive_t *d)
{
    haac_err_t err;

    if (d->state != DRIVE_IDLE) {
        return d->state == DRIVE_RUN ? HAAC_OK : HAAC_ESTATE;
    }
    if (d->hal.update != NULL && d->hal.update->busy(d->hal.update->ctx)) {
        return HAAC_ESTATE; /* an image is being received: control and power stage stay off */
    }
    err = d->cfg.backend->configure(&d->ctx, &d->cfg.params, &d->cfg.traj);
    if (err == HAAC_OK && d->cfg.params.period_us != d->tick_period_us) {
        err = hal_tick_start(d->hal.tick, d->cfg.params.period_us);
        if (err == HAAC_OK) {
            d->tick_period_us = d->cfg.params.period_us;
            d->hb_every = heartbeat_ticks(d);
        }
    }
    if (err != HAAC_OK) {
        return err;
    }
    if (d->hal.power != NULL && hal_power_set(d->hal.power, 1) != HAAC_OK) {
        (void)hal_power_set(d->hal.power, 0);
        return HAAC_EIO;
    }
    apply_limits(d);
    reset_sensor_assembly(d);
    d->k = 0;
    d->telem_count = 0;
    set_state(d, DRIVE_RUN);
    return HAAC_OK;
}

void drive_disable(drive_t *d)
{
    if (d->state == DRIVE_RUN) {
        set_state(d, DRIVE_IDLE);
        put_torque(d, NULL, NULL, 0);
    }
}

void drive_shutdown(drive_t *d)
{
    if (d != NULL) {
        drive_disable(d);
    }
}

haac_err_t drive_clear_fault(drive_t *d)
{
    if (d->state == DRIVE_FAULT && d->fault != DRIVE_FAULT_CONFIG) {
        set_state(d, DRIVE_IDLE);
        d->fault = DRIVE_FAULT_NONE;
        d->fault_detail = 0;
#if HAAC_CANOPEN
        if (IS_CANOPEN(d)) {
            drive_canopen_on_fault_cleared(d);
        }
#endif
        return HAAC_OK;
    }
    return d->state == DRIVE_IDLE ? HAAC_OK : HAAC_ESTATE;
}

DRIVE_NOINLINE haac_err_t drive_select(drive_t *d, uint32_t kind, uint32_t preset)
{
    ctrl_params_t p;
    haac_err_t err;

    if (!params_writable(d)) {
        return HAAC_ESTATE;
    }
    err = ctrl_params_preset(&p, (ctrl_kind_t)kind, d->cfg.params.model, (ctrl_preset_t)preset);
    if (err == HAAC_OK) {
        p.period_us = d->cfg.params.period_us;
        d->cfg.params = p;
    }
    return err;
}

/* The kind with its paper preset (a preset follows by 0x2010 sub 3). */
haac_err_t drive_set_kind(drive_t *d, uint32_t kind)
{
    return drive_select(d, kind, CTRL_PRESET_PAPER);
}

DRIVE_NOINLINE haac_err_t drive_set_param(drive_t *d, uint32_t id, uint32_t index, float value)
{
    ctrl_params_t p;
    haac_err_t err;

    if (!params_writable(d)) {
        /* IDLE only (docs/protocol.md): not while running, and not in FAULT,
         * where the fault must be cleared first */
        return HAAC_ESTATE;
    }
    p = d->cfg.params;
    err = ctrl_params_set(&p, id, index, value);
    if (err == HAAC_OK && d->state != DRIVE_BOOT) {
        err = ctrl_params_check(&p); /* a stored set is checked whole once it is loaded (boot_node) */
    }
    if (err == HAAC_OK) {
        d->cfg.params = p;
    }
    return err;
}

DRIVE_NOINLINE static void on_command(drive_t *d, const hal_can_frame_t *f)
{
    struct haac_can_command_t m;
    haac_err_t err = HAAC_OK;

    if (f->dlc != HAAC_CAN_COMMAND_LENGTH || haac_can_command_unpack(&m, f->data, f->dlc) != 0) {
        d->stats.rx_bad_dlc++;
        return;
    }
    switch (m.cmd) {
    case PROTO_CMD_ENABLE:
        err = drive_enable(d);
        break;
    case PROTO_CMD_DISABLE:
        if (d->state == DRIVE_RUN) {
            drive_disable(d);
        } else if (d->state != DRIVE_IDLE) {
            err = HAAC_ESTATE;
        }
        break;
    case PROTO_CMD_CLEAR_FAULT:
        err = drive_clear_fault(d);
        break;
    case PROTO_CMD_SELECT_CONTROLLER:
        err = drive_select(d, m.arg, m.value);
        break;
    case PROTO_CMD_START_STREAM:
        d->streaming = 1;
        d->telem_decimation = m.value == 0u ? 1u : m.value;
        d->telem_count = 0;
        break;
    case PROTO_CMD_STOP_STREAM:
        d->streaming = 0;
        break;
    case PROTO_CMD_START_ACCEL:
        if (d->hal.accel == NULL) {
            err = HAAC_EUNSUPPORTED;
        } else {
            err = hal_accel_start(d->hal.accel, d->cfg.accel_odr_hz);
            d->accel_on = err == HAAC_OK ? 1u : 0u;
        }
        break;
    case PROTO_CMD_STORE:
    case PROTO_CMD_RESTORE_DEFAULTS:
        err = drive_store(d, 3u /* STORE_SET_ALL */, m.cmd == PROTO_CMD_RESTORE_DEFAULTS);
        m.value = store_seq(d);
        break;
    case PROTO_CMD_STOP_ACCEL:
        if (d->hal.accel != NULL) {
            hal_accel_stop(d->hal.accel);
        }
        d->accel_on = 0;
        send_accel_batches(d, 1);
        break;
    default:
        err = HAAC_EINVAL;
        break;
    }
    if (err != HAAC_OK) {
        d->stats.rx_rejected++;
    }
    send_ack(d, m.cmd, err, m.arg, (float)m.value);
}

DRIVE_NOINLINE static void on_param_set(drive_t *d, const hal_can_frame_t *f)
{
    struct haac_can_param_set_t m;
    haac_err_t err;
    float readback = 0.0f;

    if (f->dlc != HAAC_CAN_PARAM_SET_LENGTH || haac_can_param_set_unpack(&m, f->data, f->dlc) != 0) {
        d->stats.rx_bad_dlc++;
        return;
    }
    err = drive_set_param(d, m.param_id, m.index, m.value);
    (void)ctrl_params_get(&d->cfg.params, m.param_id, m.index, &readback);
    if (err != HAAC_OK) {
        d->stats.rx_rejected++;
    }
    send_ack(d, PROTO_ACK_PARAM_SET, err, m.param_id, readback);
}

/* Read-back in any state; an unknown id or index is refused (EINVAL). */
DRIVE_NOINLINE static void on_param_get(drive_t *d, const hal_can_frame_t *f)
{
    struct haac_can_param_get_t m;
    haac_err_t err;
    float value = 0.0f;

    if (f->dlc != HAAC_CAN_PARAM_GET_LENGTH || haac_can_param_get_unpack(&m, f->data, f->dlc) != 0) {
        d->stats.rx_bad_dlc++;
        return;
    }
    err = ctrl_params_get(&d->cfg.params, m.param_id, m.index, &value);
    if (err != HAAC_OK) {
        d->stats.rx_rejected++;
    }
    send_ack(d, PROTO_ACK_PARAM_GET, err, m.param_id, value);
}

/* The field of t that TrajSet.Field field_id of joint (< HAAC_MAX_JOINTS)
 * names, or NULL. */
HAAC_STATIC_ASSERT(PROTO_TRAJ_FOURIER_B1 == PROTO_TRAJ_FOURIER_A1 + TRAJ_HARMONICS &&
                       PROTO_TRAJ_FIELD_MAX == PROTO_TRAJ_FOURIER_B1 + TRAJ_HARMONICS - 1,
                   traj_fields_match_harmonics);

static const float *traj_field(const traj_params_t *t, uint32_t joint, uint32_t field_id)
{
    switch (field_id) {
    case PROTO_TRAJ_AMP_RAD: return &t->amp_rad[joint];
    case PROTO_TRAJ_FREQ_HZ: return &t->freq_hz[joint];
    case PROTO_TRAJ_PHASE_RAD: return &t->phase_rad[joint];
    case PROTO_TRAJ_OFFSET_RAD: return &t->offset_rad[joint];
    case PROTO_TRAJ_RATE_RAD_S: return &t->rate_rad_s[joint];
    case PROTO_TRAJ_FOURIER_HZ: return &t->fourier_hz[joint];
    default: break;
    }
    if (field_id >= PROTO_TRAJ_FOURIER_A1 && field_id < PROTO_TRAJ_FOURIER_A1 + TRAJ_HARMONICS) {
        return &t->fourier_a[joint][field_id - PROTO_TRAJ_FOURIER_A1];
    }
    if (field_id >= PROTO_TRAJ_FOURIER_B1 && field_id < PROTO_TRAJ_FOURIER_B1 + TRAJ_HARMONICS) {
        return &t->fourier_b[joint][field_id - PROTO_TRAJ_FOURIER_B1];
    }
    return NULL;
}

/* TrajSet's field of joint to value (the DBC's field numbers, 0x2201-0x2210
 * less 0x2200); *shown: the value the Ack reports. */
DRIVE_NOINLINE static haac_err_t set_traj(drive_t *d, uint32_t joint, uint32_t field_id, float value, float *shown)
{
    traj_params_t t;
    haac_err_t err = HAAC_OK;
    float *field = NULL;

    t = d->cfg.traj;
    if (joint >= HAAC_MAX_JOINTS) {
        err = HAAC_EINVAL;
    } else {
        field = (float *)traj_field(&t, joint, field_id); /* a field of the local copy t */
        if (field == NULL) {
            err = HAAC_EINVAL;
        }
    }
    if (err == HAAC_OK && !params_writable(d) &&
        !(d->state == DRIVE_RUN && field_id == PROTO_TRAJ_RATE_RAD_S)) {
        err = HAAC_ESTATE; /* IDLE only; while running only the speed of a ramp */
    }
    if (err == HAAC_OK) {
        if (!(value == value)) {
            err = HAAC_ENONFINITE;
        }
    }
    if (err == HAAC_OK) {
        if (d->state == DRIVE_RUN) {
            /* keep q_d continuous: offset' = offset + (rate - rate') k h */
            float t_s = (float)d->k * (float)d->cfg.params.period_us * 1.0e-6f;
            t.offset_rad[joint] += (t.rate_rad_s[joint] - value) * t_s;
        }
        *field = value;
        err = traj_params_check(&t);
    }
    if (err == HAAC_OK && d->state == DRIVE_RUN) {
        err = d->cfg.backend->set_traj(&d->ctx, &t);
    }
    if (err == HAAC_OK) {
        d->cfg.traj = t;
    }
    *shown = field != NULL ? *field : 0.0f;
    return err;
}

haac_err_t drive_set_traj(drive_t *d, uint32_t joint, uint32_t field, float value)
{
    float shown;
    return set_traj(d, joint, field, value, &shown);
}

float drive_get_traj(const drive_t *d, uint32_t joint, uint32_t field)
{
    const float *f = joint < HAAC_MAX_JOINTS ? traj_field(&d->cfg.traj, joint, field) : NULL;

    return f != NULL ? *f : 0.0f;
}

DRIVE_NOINLINE static void on_traj_set(drive_t *d, const hal_can_frame_t *f)
{
    struct haac_can_traj_set_t m;
    haac_err_t err;
    float shown;

    if (f->dlc != HAAC_CAN_TRAJ_SET_LENGTH || haac_can_traj_set_unpack(&m, f->data, f->dlc) != 0) {
        d->stats.rx_bad_dlc++;
        return;
    }
    err = set_traj(d, m.joint, m.field, m.value, &shown);
    if (err != HAAC_OK) {
        d->stats.rx_rejected++;
    }
    send_ack(d, PROTO_ACK_TRAJ_SET, err, m.field, shown);
}

/* ---- entry points ---- */

/* Ticks without a sensor set before the watchdog trips. In sensor sync the
 * sequence numbers already count periods (see on_sensor); the wall-clock
 * limit may then be longer (comm_timeout_wall_periods), for hosts that run
 * the plant slower than real time (lockstep). */
static uint32_t wall_timeout(const drive_t *d)
{
    uint32_t n = d->cfg.comm_timeout_periods;
    if (d->cfg.sync == DRIVE_SYNC_SENSOR && d->cfg.comm_timeout_wall_periods > n) {
        n = d->cfg.comm_timeout_wall_periods;
    }
    return n;
}

const char *const drive_stat_names[DRIVE_STAT_COUNT] = {
    "rx_frames", "rx_unknown_id", "rx_bad_dlc", "rx_bad_range", "rx_stale_seq", "rx_duplicate",
    "rx_rejected", "rx_ignored", "tx_frames", "tx_dropped", "tx_torque_dropped", "steps", "sensor_late", "faults",
};

uint32_t drive_stat(const drive_stats_t *st, uint32_t i)
{
    uint32_t v[DRIVE_STAT_COUNT];

    if (st == NULL || i >= DRIVE_STAT_COUNT) {
        return 0;
    }
    memcpy(v, st, sizeof v);
    return v[i];
}

static uint32_t heartbeat_ticks(const drive_t *d)
{
    uint32_t period = d->tick_period_us != 0u ? d->tick_period_us : 1u;
    uint32_t n = d->cfg.heartbeat_period_ms * 1000u / period;
    return n == 0u ? 1u : n;
}

void drive_config_default(drive_config_t *cfg, const ctrl_backend_t *backend)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->backend = backend;
    (void)ctrl_params_preset(&cfg->params, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER);
    traj_params_paper(&cfg->traj);
    cfg->sync = DRIVE_SYNC_TICK;
    cfg->comm_timeout_periods = 10u;
    cfg->comm_timeout_wall_periods = 0u;
    cfg->sensor_jump_rad_q16 = 6554u; /* 0.1 rad */
    cfg->sensor_frozen_sets = 20u;
    cfg->heartbeat_period_ms = 100u;
    cfg->accel_odr_hz = 800u;
    cfg->wdg_timeout_ms = 100u;
    cfg->protocol = DRIVE_PROTOCOL_STORED;
}

#if HAAC_CANOPEN
/* A stored byte of (index, 0), or -1. */
static int stored_u8(drive_t *d, uint16_t index)
{
    uint8_t buf[CO_OD_MAX_SIZE];
    uint8_t len = 0u;

    if (d->hal.nvm == NULL || !d->store.valid || !store_find(&d->store, d->hal.nvm, index, 0u, buf, &len) ||
        len != 1u) {
        return -1;
    }
    return buf[0];
}

/* The stored objects of sets into the node and the drive, value by value,
 * then the controller parameters as a whole (their cross-checks): 1 if
 * every value was taken. */
static int load_stored(drive_t *d, uint8_t sets)
{
    return store_load_sets(&d->store, d->hal.nvm, &d->co.node, sets) == HAAC_OK && d->store.refused == 0u &&
           ctrl_params_check(&d->cfg.params) == HAAC_OK;
}

/* The store, the node-ID and the protocol, the node, the stored parameters:
 * a refused value means the defaults of the application's objects, with the
 * communication set as stored (else every default), so that the drive stays
 * on its bus as configured. */
static void boot_node(drive_t *d)
{
    uint8_t node_id = d->cfg.node_id;

    if (d->hal.nvm != NULL) {
        (void)store_scan(&d->store, d->hal.nvm);
    }
    if (node_id == 0u) {
        int v = stored_u8(d, HAAC_OD_NODE_ID);
        node_id = (v >= 1 && v <= 127) || v == CO_NODE_ID_UNCONFIGURED ? (uint8_t)v : 1u;
    }
    if (d->cfg.protocol == DRIVE_PROTOCOL_STORED) {
        d->protocol = stored_u8(d, HAAC_OD_PROTOCOL) == 1 ? DRIVE_PROTOCOL_CANOPEN : DRIVE_PROTOCOL_DBC;
    } else {
        d->protocol = d->cfg.protocol;
    }
    (void)drive_canopen_init(d, node_id);
    if (d->hal.nvm != NULL && d->store.valid && !load_stored(d, STORE_SET_ALL)) {
        d->cfg = d->boot_cfg;
        (void)drive_canopen_init(d, node_id);
        if (!load_stored(d, STORE_SET_COMM)) {
            d->cfg = d->boot_cfg;
            (void)drive_canopen_init(d, node_id);
        }
        d->store.source = STORE_SRC_REFUSED;
    }
    d->co.node.ram.node_id = node_id;
    d->co.node.ram.protocol = (uint8_t)d->protocol;
    d->co.node.ram.param_source = (uint8_t)d->store.source;
}
#endif

haac_err_t drive_store(drive_t *d, uint8_t sets, int restore)
{
#if HAAC_CANOPEN
    if (d->state == DRIVE_RUN) {
        return HAAC_ESTATE;
    }
    if (d->hal.nvm == NULL) {
        return HAAC_EUNSUPPORTED;
    }
    if (d->import.active) {
        return HAAC_ESTATE; /* a record is coming in over 0x2006 into the same copy */
    }
    return store_save(&d->store, d->hal.nvm, &d->co.node, sets, restore);
#else
    (void)d;
    (void)sets;
    (void)restore;
    return HAAC_EUNSUPPORTED;
#endif
}

void drive_reset(drive_t *d)
{
#if HAAC_CANOPEN
    d->reset_pending = 1u; /* at the next tick, outside the node's frame handling */
#else
    (void)d;
#endif
}

/* The protocol's start: CANopen's boot-up, or the DBC's first heartbeat. */
static void start_protocol(drive_t *d)
{
#if HAAC_CANOPEN
    if (IS_CANOPEN(d)) {
        drive_canopen_start(d);
        return;
    }
#endif
    send_heartbeat(d);
}

haac_err_t drive_init(drive_t *d, const drive_config_t *cfg, const drive_hal_t *hal)
{
    haac_err_t err;
    drive_hal_t hal_copy;

    if (d == NULL || cfg == NULL || hal == NULL || cfg->backend == NULL || hal->can == NULL ||
        hal->tick == NULL) {
        return HAAC_EINVAL;
    }
    hal_copy = *hal; /* hal may be &d->hal (drive_reset) */
#if HAAC_CANOPEN
    /* everything but the port's configuration, which cfg may be (drive_reset) */
    if (cfg != &d->boot_cfg) {
        d->boot_cfg = *cfg;
    }
    memset(d, 0, offsetof(drive_t, boot_cfg));
    memset((uint8_t *)d + offsetof(drive_t, boot_cfg) + sizeof d->boot_cfg, 0,
           sizeof *d - offsetof(drive_t, boot_cfg) - sizeof d->boot_cfg);
    d->cfg = d->boot_cfg;
#else
    memset(d, 0, sizeof *d);
    d->cfg = *cfg;
#endif
    d->hal = hal_copy;
    set_state(d, DRIVE_BOOT);
    d->telem_decimation = 1u;
    sampler_init(&d->sampler);
    d->protocol = DRIVE_PROTOCOL_DBC;
#if HAAC_CANOPEN
    boot_node(d);
    d->node_id = d->co.node.ram.node_id;
#else
    d->node_id = d->cfg.node_id != 0u ? d->cfg.node_id : 1u;
#endif
    /* the DBC protocol's node: one of the layout's, else node 1's ids and FAULT(Config) */
    d->id_offset = d->node_id <= HAAC_CAN_NODE_MAX ? HAAC_CAN_NODE_OFFSET(d->node_id) : 0u;
    if (!IS_CANOPEN(d)) {
        send_boot_info(d);
    }
    drive_trace_init(d); /* after BootInfo: a post-mortem record is announced next */
    /* the configuration first, then the tick, then the watchdog: whatever
     * is rejected, the tick runs and kicks it */
    err = d->cfg.backend->configure(&d->ctx, &d->cfg.params, &d->cfg.traj);
    if (err == HAAC_OK && !IS_CANOPEN(d) && d->node_id > HAAC_CAN_NODE_MAX) {
        err = HAAC_ERANGE;
    }
    if (err == HAAC_OK) {
        err = hal_tick_start(d->hal.tick, d->cfg.params.period_us);
        d->tick_period_us = d->cfg.params.period_us;
    }
    if (err != HAAC_OK) {
        d->tick_period_us = hal_tick_start(d->hal.tick, DRIVE_SAFE_PERIOD_US) == HAAC_OK ? DRIVE_SAFE_PERIOD_US : 0u;
    }
    d->hb_every = heartbeat_ticks(d);
    if (d->hal.wdg != NULL) {
        (void)hal_wdg_start(d->hal.wdg, d->cfg.wdg_timeout_ms);
    }
    {
        hal_can_health_t h;
        hal_can_health(d->hal.can, &h);
        d->can_bus_offs = h.bus_off_events;
    }
    if (err != HAAC_OK) {
        drive_fault(d, DRIVE_FAULT_CONFIG, (int32_t)err);
#if HAAC_CANOPEN
        if (IS_CANOPEN(d)) {
            drive_canopen_start(d); /* the node answers in FAULT(Config) */
        }
#endif
        return err;
    }
    apply_limits(d);
    set_state(d, DRIVE_IDLE);
    start_protocol(d);
    return HAAC_OK;
}

void drive_on_frame(drive_t *d, const hal_can_frame_t *f)
{
    if (d == NULL || f == NULL) {
        return;
    }
    d->stats.rx_frames++;
    if (f->dlc > HAL_CAN_MAX_DLC) {
        d->stats.rx_bad_dlc++;
        return;
    }
#if HAAC_CANOPEN
    if (IS_CANOPEN(d)) {
        if (!drive_canopen_on_frame(d, f)) {
            d->stats.rx_ignored++; /* another node's, or not CANopen */
        }
        return;
    }
#endif
    switch (f->id - d->id_offset) { /* node 1's identifier; another node's frames fall to default */
    case HAAC_CAN_SENSOR_J1_FRAME_ID: on_sensor(d, 0u, f); break;
    case HAAC_CAN_SENSOR_J2_FRAME_ID: on_sensor(d, 1u, f); break;
    case HAAC_CAN_COMMAND_FRAME_ID: on_command(d, f); break;
    case HAAC_CAN_PARAM_SET_FRAME_ID: on_param_set(d, f); break;
    case HAAC_CAN_TRAJ_SET_FRAME_ID: on_traj_set(d, f); break;
    case HAAC_CAN_PARAM_GET_FRAME_ID: on_param_get(d, f); break;
    case HAAC_CAN_SEGMENT_INFO_FRAME_ID: d->stats.rx_ignored++; break;
    default:
        if (drive_trace_on_frame(d, f->id - d->id_offset, f)) {
            break; /* TraceChannel .. TraceRead */
        }
        if (d->hal.update != NULL && d->hal.update->on_frame(d->hal.update->ctx, d, f)) {
            break;
        }
        if (haac_can_node_of(f->id) != 0u && haac_can_node_of(f->id) != d->node_id) {
            d->stats.rx_ignored++; /* another drive's frame on a shared bus */
        } else {
            d->stats.rx_unknown_id++;
        }
        break;
    }
}

void drive_on_tick(drive_t *d)
{
    if (d == NULL) {
        return;
    }
#if HAAC_CANOPEN
    if (d->reset_pending) {
        (void)drive_init(d, &d->boot_cfg, &d->hal); /* NMT reset node */
    }
#endif
    d->ticks++;
    if (d->hal.wdg != NULL) {
        hal_wdg_kick(d->hal.wdg);
    }
    if (d->tx_io_error) {
        d->tx_io_error = 0;
        if (d->state == DRIVE_RUN) {
            drive_fault(d, DRIVE_FAULT_CAN_TX, (int32_t)HAAC_EIO);
        }
    }
    {
        /* a bus-off in RUN is a fault even if no send saw it: the drive
         * could neither hear the sensors nor send its torque */
        hal_can_health_t h;
        hal_can_health(d->hal.can, &h);
        if (h.bus_off_events != d->can_bus_offs) {
            d->can_bus_offs = h.bus_off_events;
            if (d->state == DRIVE_RUN) {
                drive_fault(d, DRIVE_FAULT_CAN_TX, (int32_t)HAAC_EIO);
            }
        }
    }
#if HAAC_CANOPEN
    if (IS_CANOPEN(d)) {
        /* the step runs on SYNC; the timer watches the sensor PDOs */
        if (d->state == DRIVE_RUN && ++d->ticks_without_sensor >= wall_timeout(d)) {
            drive_fault(d, DRIVE_FAULT_COMM_TIMEOUT, (int32_t)d->ticks_without_sensor);
        }
        drive_canopen_on_tick(d, d->tick_period_us);
        drive_trace_tick(d);
        return;
    }
#endif
    if (d->state == DRIVE_RUN) {
        if (d->cfg.sync == DRIVE_SYNC_TICK) {
            if (d->fresh) {
                (void)drive_step(d);
            } else {
                d->stats.sensor_late++;
            }
            d->k++;
        }
        if (d->state == DRIVE_RUN && ++d->ticks_without_sensor >= wall_timeout(d)) {
            drive_fault(d, DRIVE_FAULT_COMM_TIMEOUT, (int32_t)d->ticks_without_sensor);
        }
    }
    if (d->accel_on) {
        send_accel_batches(d, 0);
    }
    if (++d->hb_ticks >= d->hb_every) {
        d->hb_ticks = 0;
        send_heartbeat(d);
    }
    drive_trace_tick(d); /* after the step's torque: the readout's frames queue behind it */
}

uint32_t drive_can_id(const drive_t *d, uint32_t node1_id) { return node1_id + d->id_offset; }

drive_protocol_t drive_protocol(const drive_t *d) { return d->protocol; }

uint8_t drive_node_id(const drive_t *d)
{
#if HAAC_CANOPEN
    if (IS_CANOPEN(d)) {
        return d->co.node.node_id; /* LSS may have given it another */
    }
#endif
    return d->node_id;
}

void drive_status(const drive_t *d, drive_status_t *out)
{
    out->state = d->state;
    out->fault = d->fault;
    out->fault_detail = d->fault_detail;
    out->ticks = d->ticks;
    out->stats = d->stats;
}

drive_state_t drive_state(const drive_t *d) { return d->state; }

uint16_t drive_bit_rate_kbit(const drive_t *d)
{
#if HAAC_CANOPEN
    return d->co.node.ram.bit_rate_kbit;
#else
    (void)d;
    return 0u;
#endif
}

uint32_t drive_accel_overruns(const drive_t *d) { return d->sampler.overruns; }

void drive_count_rx_bad_range(drive_t *d) { d->stats.rx_bad_range++; }

void drive_store_info(const drive_t *d, drive_store_info_t *out)
{
    memset(out, 0, sizeof *out);
#if HAAC_CANOPEN
    out->has_nvm = d->hal.nvm != NULL ? 1u : 0u;
    out->valid = d->store.valid;
    out->copy = d->store.copy;
    out->source = (uint8_t)d->store.source;
    out->seq = store_seq(d);
#else
    (void)d;
#endif
}

int drive_store_preparable(const drive_t *d)
{
#if HAAC_CANOPEN
    return d->hal.nvm != NULL && d->store.valid && d->state != DRIVE_RUN && !d->import.active;
#else
    (void)d;
    return 0;
#endif
}

haac_err_t drive_store_prepare(drive_t *d)
{
#if HAAC_CANOPEN
    if (d->hal.nvm == NULL) {
        return HAAC_EUNSUPPORTED;
    }
    if (!drive_store_preparable(d)) {
        return HAAC_ESTATE;
    }
    return store_prepare(&d->store, d->hal.nvm);
#else
    (void)d;
    return HAAC_EUNSUPPORTED;
#endif
}

void drive_on_accel_ready(drive_t *d)
{
    hal_accel_sample_t s;

    if (d == NULL || d->hal.accel == NULL) {
        return;
    }
    if (hal_accel_read(d->hal.accel, &s) == HAAC_OK) {
        sampler_push(&d->sampler, s.circ_ug);
    } else {
        sampler_read_error(&d->sampler);
    }
}
