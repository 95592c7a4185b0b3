/*
 * drive.c - the joint-drive application's protocol-neutral core (see drive.h
 * for the ports' contract, drive_int.h for the protocols'): the state
 * machine, the sensor sets' checks, the control step, the parameters and the
 * store. The protocol on the bus (drive_dbc.c, drive_canopen.c) is reached
 * through d->ops.
 */
#include <stddef.h>
#include <string.h>
#include "drive_int.h"
#include "proto.h"
#include "gen/haac_layout.h"
#include "gen/haac_telem.h"


/* The command handlers are kept out of drive_on_frame so that their large
 * locals (a ctrl_params_t copy) are not on the stack of the sensor path,
 * which continues into the control step (worst-case stack of the control
 * interrupt, docs/mcu.md). */
#if defined(__GNUC__)
#define DRIVE_NOINLINE __attribute__((noinline))
#else
#define DRIVE_NOINLINE
#endif

uint8_t drive_numeric(const drive_t *d)
{
    return (d->cfg.backend != NULL && strcmp(d->cfg.backend->name, "q16") == 0)
               ? (uint8_t)HAAC_CAN_HEARTBEAT_NUMERIC_Q16_CHOICE
               : (uint8_t)HAAC_CAN_HEARTBEAT_NUMERIC_F32_CHOICE;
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

/* The state, and with it the power stage: on exactly in RUN. */
static void set_state(drive_t *d, drive_state_t st)
{
    if (d->state == DRIVE_RUN && st != DRIVE_RUN) {
        /* leaving RUN (a fault, Disable) disarms the excitation: a new run sets it again */
        memset(d->cfg.traj.exc_amp_nm, 0, sizeof d->cfg.traj.exc_amp_nm);
    }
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

/* The torque out through the protocol (d->ops->output: the DBC's Torque
 * frame now; CANopen's TPDO2 goes at the SYNC). r: the step's result or NULL.
 * The dictionary's process objects follow in both protocols (the trace
 * samples them, docs/trace.md). */
static void put_torque(drive_t *d, const int32_t *tau_q16, const ctrl_result_t *r, uint32_t flags)
{
#if HAAC_CANOPEN
    drive_canopen_output(d, tau_q16, r, flags);
#endif
    if (d->ops->output != NULL) {
        d->ops->output(d, tau_q16, r, flags);
    }
}

void drive_output(drive_t *d, const int32_t *torque_q16, uint32_t flags)
{
    put_torque(d, torque_q16, NULL, flags);
}

void drive_telem_fields(const drive_t *d, haac_telem_drive_t *drv)
{
    drv->seq = d->last_seq;
    drv->state = (uint8_t)d->state;
    drv->fault_code = (uint8_t)d->fault;
    drv->controller = (uint8_t)d->cfg.params.kind;
    drv->numeric = drive_numeric(d);
    drv->rx_bad_count = (uint16_t)(d->stats.rx_unknown_id + d->stats.rx_bad_dlc + d->stats.rx_bad_range +
                                   d->stats.rx_stale_seq + d->stats.rx_rejected);
}

/* The protocol's heartbeat, for the flash erase's keeper (drive.h). */
uint32_t drive_heartbeat_frame(const drive_t *d, hal_can_frame_t *f) { return d->ops->heartbeat_frame(d, f); }

void drive_heartbeat_sent(drive_t *d, uint32_t ago_us) { d->ops->heartbeat_sent(d, ago_us); }

uint32_t drive_heartbeat_age_us(const drive_t *d) { return d->ops->heartbeat_age_us(d); }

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
    if (d->ops != NULL) {
        d->ops->on_fault(d); /* zero torque, the fault reported */
    }
}

static uint32_t heartbeat_ticks(const drive_t *d);

static void reset_sensor_assembly(drive_t *d)
{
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
int drive_accept_set(drive_t *d, const ctrl_sample_t *s, uint32_t gap)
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

int drive_sensor_in_range(const drive_t *d, int32_t q_q16, int32_t qdot_q16)
{
    return haac_can_sensor_j1_q_is_in_range(q_q16) && haac_can_sensor_j1_qdot_is_in_range(qdot_q16 / 4) &&
           q_q16 <= d->q_limit_q16 && q_q16 >= -d->q_limit_q16 && qdot_q16 <= d->qdot_limit_q16 &&
           qdot_q16 >= -d->qdot_limit_q16;
}

int drive_take_set(drive_t *d, const ctrl_sample_t *s, uint32_t gap)
{
    uint8_t i;

    for (i = 0; i < drive_joints(d); i++) {
        if (!drive_sensor_in_range(d, s->q_q16[i], s->qdot_q16[i])) {
            d->stats.rx_bad_range++;
            return 0;
        }
    }
    return drive_accept_set(d, s, gap);
}

/* Input limits and joint set of the configured controller and model. */
static void apply_limits(drive_t *d)
{
    d->q_limit_q16 = q16_of(d->cfg.params.q_limit_rad);
    d->qdot_limit_q16 = q16_of(d->cfg.params.qdot_limit_rad_s);
    d->qddot_limit_q16 = q16_of(d->cfg.params.qddot_limit_rad_s2);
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
    if (d->ops->on_enable != NULL) {
        d->ops->on_enable(d);
    }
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
        if (d->ops->on_fault_cleared != NULL) {
            d->ops->on_fault_cleared(d);
        }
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

/* The field of t that TrajSet.Field field_id of joint (< HAAC_MAX_JOINTS)
 * names, or NULL. */
HAAC_STATIC_ASSERT(PROTO_TRAJ_FOURIER_B1 == PROTO_TRAJ_FOURIER_A1 + TRAJ_HARMONICS &&
                       PROTO_TRAJ_EXC_AMP_NM == PROTO_TRAJ_FOURIER_B1 + TRAJ_HARMONICS &&
                       PROTO_TRAJ_FIELD_MAX == PROTO_TRAJ_EXC_LINE_HI,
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
    case PROTO_TRAJ_EXC_AMP_NM: return &t->exc_amp_nm[joint];
    case PROTO_TRAJ_EXC_PERIOD_STEPS: return &t->exc_period_steps[joint];
    case PROTO_TRAJ_EXC_LINE_LO: return &t->exc_line_lo[joint];
    case PROTO_TRAJ_EXC_LINE_HI: return &t->exc_line_hi[joint];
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

/* TrajSet's field of joint to value (the DBC's field numbers, 0x2201-0x2214
 * less 0x2200); *shown: the value the Ack reports. */
DRIVE_NOINLINE haac_err_t drive_set_traj(drive_t *d, uint32_t joint, uint32_t field_id, float value, float *shown)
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
    if (shown != NULL) {
        *shown = field != NULL ? *field : 0.0f;
    }
    return err;
}

float drive_get_traj(const drive_t *d, uint32_t joint, uint32_t field)
{
    const float *f = joint < HAAC_MAX_JOINTS ? traj_field(&d->cfg.traj, joint, field) : NULL;

    return f != NULL ? *f : 0.0f;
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

void drive_comm_watch(drive_t *d)
{
    if (d->state == DRIVE_RUN && ++d->ticks_without_sensor >= wall_timeout(d)) {
        drive_fault(d, DRIVE_FAULT_COMM_TIMEOUT, (int32_t)d->ticks_without_sensor);
    }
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
 * on its bus as configured. An error: the node could not be set up. */
static haac_err_t boot_node(drive_t *d)
{
    uint8_t node_id = d->cfg.node_id;
    haac_err_t err;

    if (d->hal.nvm != NULL) {
        (void)store_scan(&d->store, d->hal.nvm);
    }
    if (node_id == 0u) {
        int v = stored_u8(d, HAAC_OD_NODE_ID);
        node_id = (v >= 1 && v <= 127) || v == CO_NODE_ID_UNCONFIGURED ? (uint8_t)v : 1u;
    }
    if (d->cfg.protocol == DRIVE_PROTOCOL_STORED) {
        d->protocol = stored_u8(d, HAAC_OD_PROTOCOL) == (int)DRIVE_PROTOCOL_CANOPEN ? DRIVE_PROTOCOL_CANOPEN : DRIVE_PROTOCOL_DBC;
    } else {
        d->protocol = d->cfg.protocol;
    }
    err = drive_canopen_init(d, node_id);
    if (err == HAAC_OK && d->hal.nvm != NULL && d->store.valid && !load_stored(d, STORE_SET_ALL)) {
        d->cfg = d->boot_cfg;
        err = drive_canopen_init(d, node_id);
        if (err == HAAC_OK && !load_stored(d, STORE_SET_COMM)) {
            d->cfg = d->boot_cfg;
            err = drive_canopen_init(d, node_id);
        }
        d->store.source = STORE_SRC_REFUSED;
    }
    d->co.node.ram.node_id = node_id;
    d->co.node.ram.protocol = (uint8_t)d->protocol;
    d->co.node.ram.param_source = (uint8_t)d->store.source;
    return err;
}
#endif

haac_err_t drive_set_supervision(drive_t *d, uint8_t sub, uint32_t value)
{
    if (d->state == DRIVE_RUN) {
        return HAAC_ESTATE;
    }
    switch (sub) {
    case 1u: d->cfg.comm_timeout_periods = value; break;
    case 2u: d->cfg.comm_timeout_wall_periods = value; break;
    case 3u: d->cfg.sensor_jump_rad_q16 = value; break;
    default: d->cfg.sensor_frozen_sets = value; break;
    }
    return HAAC_OK;
}

#if HAAC_CANOPEN
void drive_store_reload(drive_t *d, uint8_t sets)
{
    if (d->hal.nvm != NULL && d->store.valid) {
        (void)store_load_sets(&d->store, d->hal.nvm, &d->co.node, sets);
    }
}

uint32_t drive_record_size(const drive_t *d) { return store_record_size(&d->store); }

haac_err_t drive_record_read(drive_t *d, uint32_t offset, uint8_t *buf, uint32_t len)
{
    return store_record_read(&d->store, d->hal.nvm, offset, buf, len);
}

haac_err_t drive_record_begin(drive_t *d, uint32_t size)
{
    if (d->hal.nvm == NULL) {
        return HAAC_EUNSUPPORTED;
    }
    if (d->state == DRIVE_RUN) {
        return HAAC_ESTATE; /* as a store: flash work, not while the power stage is on */
    }
    return store_import_begin(&d->import, &d->store, d->hal.nvm, size);
}

haac_err_t drive_record_write(drive_t *d, uint32_t offset, const uint8_t *buf, uint32_t len)
{
    return store_import_write(&d->import, d->hal.nvm, offset, buf, len);
}

haac_err_t drive_record_end(drive_t *d, int complete)
{
    return store_import_end(&d->import, &d->store, d->hal.nvm, complete);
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

/* The protocol in force. */
static const drive_protocol_ops_t *protocol_ops(drive_protocol_t protocol)
{
#if HAAC_CANOPEN
    if (protocol == DRIVE_PROTOCOL_CANOPEN) {
        return &drive_canopen_ops;
    }
#else
    (void)protocol;
#endif
    return &drive_dbc_ops;
}

haac_err_t drive_init(drive_t *d, const drive_config_t *cfg, const drive_hal_t *hal)
{
    haac_err_t err;
    haac_err_t node_err = HAAC_OK;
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
    sampler_init(&d->sampler);
    d->protocol = DRIVE_PROTOCOL_DBC;
#if HAAC_CANOPEN
    err = boot_node(d);
    if (err != HAAC_OK) {
        return err;
    }
    d->node_id = d->co.node.ram.node_id;
#else
    d->node_id = d->cfg.node_id != 0u ? d->cfg.node_id : 1u;
#endif
    d->ops = protocol_ops(d->protocol);
    /* the DBC protocol's node: one of the layout's, else node 1's ids and FAULT(Config) */
    d->id_offset = d->node_id <= HAAC_CAN_NODE_MAX ? HAAC_CAN_NODE_OFFSET(d->node_id) : 0u;
    if (d->ops->boot != NULL) {
        node_err = d->ops->boot(d);
    }
    drive_trace_init(d); /* after BootInfo: a post-mortem record is announced next */
    /* the configuration first, then the tick, then the watchdog: whatever
     * is rejected, the tick runs and kicks it */
    err = d->cfg.backend->configure(&d->ctx, &d->cfg.params, &d->cfg.traj);
    if (err == HAAC_OK) {
        err = node_err;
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
        d->ops->start(d); /* the protocol answers in FAULT(Config) */
        return err;
    }
    apply_limits(d);
    set_state(d, DRIVE_IDLE);
    d->ops->start(d);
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
    if (d->ops != NULL) {
        d->ops->on_frame(d, f);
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
        d->tx_backlog = h.tx_queued;
        if (h.bus_off_events != d->can_bus_offs) {
            d->can_bus_offs = h.bus_off_events;
            if (d->state == DRIVE_RUN) {
                drive_fault(d, DRIVE_FAULT_CAN_TX, (int32_t)HAAC_EIO);
            }
        }
    }
    if (d->ops != NULL) {
        d->ops->on_tick(d);
    }
    drive_trace_tick(d); /* after the step's torque: the readout's frames queue behind it */
}

uint32_t drive_can_id(const drive_t *d, uint32_t node1_id) { return node1_id + d->id_offset; }

drive_protocol_t drive_protocol(const drive_t *d) { return d->protocol; }

uint8_t drive_node_id(const drive_t *d)
{
    return d->ops != NULL && d->ops->node_id != NULL ? d->ops->node_id(d) : d->node_id;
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

#if HAAC_CANOPEN
HAAC_STATIC_ASSERT(DRIVE_STORE_ALL == STORE_SET_ALL, drive_store_all_is_store_set_all);
/* BootInfo.ParamSource carries store_source_t as it is */
HAAC_STATIC_ASSERT(STORE_SRC_DEFAULTS == HAAC_CAN_BOOT_INFO_PARAM_SOURCE_NOTHING_STORED_CHOICE &&
                       STORE_SRC_COPY_A == HAAC_CAN_BOOT_INFO_PARAM_SOURCE_COPY_A_CHOICE &&
                       STORE_SRC_COPY_B == HAAC_CAN_BOOT_INFO_PARAM_SOURCE_COPY_B_CHOICE &&
                       STORE_SRC_BAD_CRC == HAAC_CAN_BOOT_INFO_PARAM_SOURCE_BAD_CRC_CHOICE &&
                       STORE_SRC_BAD_VERSION == HAAC_CAN_BOOT_INFO_PARAM_SOURCE_UNKNOWN_VERSION_CHOICE &&
                       STORE_SRC_RESTORED == HAAC_CAN_BOOT_INFO_PARAM_SOURCE_RESTORED_CHOICE &&
                       STORE_SRC_REFUSED == HAAC_CAN_BOOT_INFO_PARAM_SOURCE_REFUSED_CHOICE,
                   store_source_is_param_source);
#endif

void drive_store_info(const drive_t *d, drive_store_info_t *out)
{
    memset(out, 0, sizeof *out);
#if HAAC_CANOPEN
    out->has_nvm = d->hal.nvm != NULL ? 1u : 0u;
    out->valid = d->store.valid;
    out->copy = d->store.copy;
    out->source = (uint8_t)d->store.source;
    out->seq = d->store.valid ? d->store.seq : 0u; /* the newest stored record's, 0 without one */
    out->format = (uint8_t)HAAC_OD_STORE_FORMAT;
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
