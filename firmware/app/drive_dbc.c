/*
 * drive_dbc.c - the drive on the DBC protocol (firmware/proto/haac.dbc,
 * docs/protocol.md): its frames in and out, the sensor sets assembled from
 * SensorJ1/J2, the heartbeat, the telemetry and the accelerometer batches.
 * It uses the core through drive_int.h; drive_dbc_ops is its entry.
 */
#include <stddef.h>
#include <string.h>
#include "drive_int.h"
#include "proto.h"
#include "gen/haac_layout.h"
#include "gen/haac_telem.h"

/* The command handlers are kept out of dbc_on_frame so that their large
 * locals are not on the stack of the sensor path, which continues into the
 * control step (worst-case stack of the control interrupt, docs/mcu.md). */
#if defined(__GNUC__)
#define DBC_NOINLINE __attribute__((noinline))
#else
#define DBC_NOINLINE
#endif

/* The drive's enumerations are the DBC's value tables. */
HAAC_STATIC_ASSERT(DRIVE_PROTOCOL_DBC == HAAC_CAN_BOOT_INFO_PROTOCOL_DBC_CHOICE &&
                       DRIVE_PROTOCOL_CANOPEN == HAAC_CAN_BOOT_INFO_PROTOCOL_CA_NOPEN_CHOICE,
                   protocol_is_boot_info_protocol);
HAAC_STATIC_ASSERT(DRIVE_BOOT == HAAC_CAN_TORQUE_STATE_BOOT_CHOICE && DRIVE_IDLE == HAAC_CAN_TORQUE_STATE_IDLE_CHOICE &&
                       DRIVE_RUN == HAAC_CAN_TORQUE_STATE_RUN_CHOICE &&
                       DRIVE_FAULT == HAAC_CAN_TORQUE_STATE_FAULT_CHOICE,
                   state_is_torque_state);
HAAC_STATIC_ASSERT(DRIVE_FAULT_NONE == HAAC_CAN_DRIVE_FAULT_FAULT_CODE_NONE_CHOICE &&
                       DRIVE_FAULT_COMM_TIMEOUT == HAAC_CAN_DRIVE_FAULT_FAULT_CODE_COMM_TIMEOUT_CHOICE &&
                       DRIVE_FAULT_CONTROL == HAAC_CAN_DRIVE_FAULT_FAULT_CODE_CONTROL_ERROR_CHOICE &&
                       DRIVE_FAULT_SENSOR_JUMP == HAAC_CAN_DRIVE_FAULT_FAULT_CODE_SENSOR_JUMP_CHOICE &&
                       DRIVE_FAULT_SENSOR_FROZEN == HAAC_CAN_DRIVE_FAULT_FAULT_CODE_SENSOR_FROZEN_CHOICE &&
                       DRIVE_FAULT_CAN_TX == HAAC_CAN_DRIVE_FAULT_FAULT_CODE_CAN_TX_CHOICE &&
                       DRIVE_FAULT_CONFIG == HAAC_CAN_DRIVE_FAULT_FAULT_CODE_CONFIG_CHOICE &&
                       DRIVE_FAULT_HARD == HAAC_CAN_DRIVE_FAULT_FAULT_CODE_HARD_FAULT_CHOICE &&
                       DRIVE_FAULT_WATCHDOG == HAAC_CAN_DRIVE_FAULT_FAULT_CODE_WATCHDOG_CHOICE &&
                       DRIVE_FAULT_MASTER_LOST == HAAC_CAN_DRIVE_FAULT_FAULT_CODE_MASTER_LOST_CHOICE,
                   fault_is_fault_code);
HAAC_STATIC_ASSERT(DRIVE_SYNC_TICK == HAAC_CAN_HEARTBEAT_SYNC_TICK_CHOICE &&
                       DRIVE_SYNC_SENSOR == HAAC_CAN_HEARTBEAT_SYNC_SENSOR_CHOICE,
                   sync_is_heartbeat_sync);

/* ParamSet's ids are the controller's (ctrl_param_id_t, both from haac_registry.toml) */
HAAC_STATIC_ASSERT(HAAC_CAN_PARAM_SET_PARAM_ID_PERIOD_US_CHOICE == PARAM_PERIOD_US &&
                       HAAC_CAN_PARAM_SET_PARAM_ID_FEATURES_CHOICE == PARAM_FEATURES &&
                       HAAC_CAN_PARAM_SET_PARAM_ID_LAMBDA_CHOICE == PARAM_LAMBDA,
                   param_set_ids_are_param_ids);

static drive_dbc_t *dbc_of(drive_t *d) { return &d->dbc; }

static haac_err_t send(drive_t *d, uint32_t id, uint8_t dlc, const uint8_t *data)
{
    hal_can_frame_t f;

    f.id = id + drive_id_offset(d);
    f.dlc = dlc;
    memset(f.data, 0, sizeof f.data);
    memcpy(f.data, data, dlc);
    return drive_send(d, &f);
}


static void send_torque(drive_t *d, const int32_t *tau_q16, uint32_t flags)
{
    struct haac_can_torque_t m;
    uint8_t buf[HAAC_CAN_TORQUE_LENGTH];

    memset(&m, 0, sizeof m);
    m.tau1 = proto_torque_raw(tau_q16 != NULL ? tau_q16[0] : 0);
#if HAAC_MAX_JOINTS > 1
    m.tau2 = proto_torque_raw(tau_q16 != NULL ? tau_q16[1] : 0);
#endif
    m.seq = drive_last_seq(d);
    m.state = (uint8_t)drive_state(d);
    m.sat1 = (flags & CTRL_OUT_SAT(0)) != 0u ? 1u : 0u;
    m.sat2 = (flags & CTRL_OUT_SAT(1)) != 0u ? 1u : 0u;
    m.ctrl_fault = (flags & CTRL_OUT_FAULT) != 0u ? 1u : 0u;
    (void)haac_can_torque_pack(buf, &m, sizeof buf);
    if (send(d, HAAC_CAN_TORQUE_FRAME_ID, sizeof buf, buf) != HAAC_OK) {
        drive_count_tx_torque_dropped(d); /* reported in DriveHealth.TorqueDrops */
    }
}


static void send_fault_frame(drive_t *d)
{
    struct haac_can_drive_fault_t m;
    uint8_t buf[HAAC_CAN_DRIVE_FAULT_LENGTH];

    m.fault_code = (uint8_t)drive_fault_code(d);
    m.state = (uint8_t)drive_state(d);
    m.fault_count = (uint16_t)drive_counters(d)->faults;
    m.detail = drive_fault_detail(d);
    (void)haac_can_drive_fault_pack(buf, &m, sizeof buf);
    send(d, HAAC_CAN_DRIVE_FAULT_FRAME_ID, sizeof buf, buf);
}

static void send_ack(drive_t *d, uint8_t cmd, haac_err_t result, uint8_t arg, float value)
{
    struct haac_can_ack_t m;
    uint8_t buf[HAAC_CAN_ACK_LENGTH];

    m.cmd = cmd;
    m.result = (int8_t)result;
    m.state = (uint8_t)drive_state(d);
    m.arg = arg;
    m.value = value;
    (void)haac_can_ack_pack(buf, &m, sizeof buf);
    send(d, HAAC_CAN_ACK_FRAME_ID, sizeof buf, buf);
}


/* The telemetry of one step: the frames of the generated send list
 * (firmware/proto/haac_telemetry.toml), in its order, queued before the
 * step's torque. */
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

    hal_can_health(drive_hal(d)->can, &h);
    m.tec = h.tec;
    m.rec = h.rec;
    m.can_state = (uint8_t)h.state;
    m.err_passive_count = (uint8_t)(h.error_passive_events & 0x3Fu);
    m.bus_off_count = (uint8_t)h.bus_off_events;
    m.tx_drops = (uint16_t)(h.tx_dropped + drive_counters(d)->tx_dropped); /* dropped by the port + refused */
    m.torque_drops = (uint8_t)drive_counters(d)->tx_torque_dropped;
    m.ctrl_overruns = (uint8_t)hal_tick_overruns(drive_hal(d)->tick);
    (void)haac_can_drive_health_pack(buf, &m, sizeof buf);
    send(d, HAAC_CAN_DRIVE_HEALTH_FRAME_ID, sizeof buf, buf);
}


/* BootInfo (once at boot): node, protocol, where the parameters came from
 * (BootInfo.ParamSource = store_source_t, or NoStore without NVM). */
static void send_boot_info(drive_t *d)
{
    struct haac_can_boot_info_t m;
    uint8_t buf[HAAC_CAN_BOOT_INFO_LENGTH];
    drive_store_info_t st;

    drive_store_info(d, &st);
    m.node_id = drive_node_id(d);
    m.protocol = (uint8_t)drive_protocol(d);
    m.param_source = st.has_nvm ? st.source : (uint8_t)HAAC_CAN_BOOT_INFO_PARAM_SOURCE_NO_STORE_CHOICE;
    m.store_format = st.format;
    m.store_seq = st.seq;
    (void)haac_can_boot_info_pack(buf, &m, sizeof buf);
    send(d, HAAC_CAN_BOOT_INFO_FRAME_ID, sizeof buf, buf);
}

static uint32_t dbc_heartbeat_frame(const drive_t *d, hal_can_frame_t *f)
{
    struct haac_can_heartbeat_t m;

    m.state = (uint8_t)drive_state(d);
    m.fault_code = (uint8_t)drive_fault_code(d);
    m.controller = (uint8_t)drive_cfg(d)->params.kind;
    m.numeric = drive_numeric(d);
    m.sync = (uint8_t)drive_cfg(d)->sync;
    m.uptime_ms = (uint32_t)(hal_tick_now_us(drive_hal(d)->tick) / 1000u);
    memset(f, 0, sizeof *f);
    f->id = HAAC_CAN_HEARTBEAT_FRAME_ID + drive_id_offset(d);
    f->dlc = HAAC_CAN_HEARTBEAT_LENGTH;
    (void)haac_can_heartbeat_pack(f->data, &m, HAAC_CAN_HEARTBEAT_LENGTH);
    return drive_cfg(d)->heartbeat_period_ms;
}

static void send_heartbeat(drive_t *d)
{
    hal_can_frame_t f;

    (void)dbc_heartbeat_frame(d, &f);
    (void)drive_send(d, &f);
    if (drive_state(d) == DRIVE_FAULT) {
        send_fault_frame(d);
        send_torque(d, NULL, CTRL_OUT_FAULT); /* repeated: a lost one must not leave the last torque */
    }
    if (dbc_of(d)->accel_on) {
        const sampler_t *sp = drive_sampler(d);
        struct haac_can_accel_status_t a;
        uint8_t abuf[HAAC_CAN_ACCEL_STATUS_LENGTH];
        a.produced = sp->seen;
        a.overruns = (uint16_t)sp->overruns;
        a.pending = (uint16_t)sampler_pending(sp);
        (void)haac_can_accel_status_pack(abuf, &a, sizeof abuf);
        send(d, HAAC_CAN_ACCEL_STATUS_FRAME_ID, sizeof abuf, abuf);
    }
    send_health(d);
}

static void send_accel_batches(drive_t *d, int flush)
{
    uint32_t first;
    int16_t raw[SAMPLER_BATCH];

    while (sampler_next_batch(drive_sampler(d), flush, &first, raw)) {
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


static void on_sensor(drive_t *d, uint8_t joint, const hal_can_frame_t *f)
{
    drive_dbc_t *b = dbc_of(d);
    struct haac_can_sensor_j1_t m; /* SensorJ1 and SensorJ2 share the layout */
    int32_t qdot_q16;
    ctrl_sample_t s;
    uint32_t gap;

    if (joint >= drive_joints(d)) {
        drive_count_rx_unknown_id(d);
        return;
    }
    if (f->dlc != HAAC_CAN_SENSOR_J1_LENGTH || haac_can_sensor_j1_unpack(&m, f->data, f->dlc) != 0) {
        drive_count_rx_bad_dlc(d);
        return;
    }
    qdot_q16 = m.qdot * 4;
    if (!drive_sensor_in_range(d, m.q, qdot_q16)) {
        drive_count_rx_bad_range(d);
        return;
    }
    if (drive_state(d) != DRIVE_RUN) {
        drive_count_rx_ignored(d);
        return;
    }
    if (drive_has_last(d) && !proto_seq_newer(m.seq, drive_last_seq(d))) {
        drive_count_rx_stale_seq(d);
        return;
    }
    if (b->incoming_mask != 0u && m.seq != b->incoming_seq) {
        /* another set started (newer), or the set being assembled carries a
         * sequence number from the future (a corrupted frame): either way the
         * incomplete set is dropped and assembly restarts with this frame */
        drive_count_rx_stale_seq(d);
        b->incoming_mask = 0;
    }
    if ((b->incoming_mask & (1u << joint)) != 0u) {
        drive_count_rx_duplicate(d);
    }
    b->incoming_seq = m.seq;
    b->incoming_q[joint] = m.q;
    b->incoming_qdot[joint] = qdot_q16;
    b->incoming_mask = (uint8_t)(b->incoming_mask | (1u << joint));
    if (b->incoming_mask != b->joint_mask) {
        return;
    }
    /* complete set */
    memset(&s, 0, sizeof s);
    memcpy(s.q_q16, b->incoming_q, sizeof s.q_q16);
    memcpy(s.qdot_q16, b->incoming_qdot, sizeof s.qdot_q16);
    b->incoming_mask = 0;
    gap = drive_has_last(d) ? (uint8_t)(m.seq - drive_last_seq(d)) : 1u;
    if (!drive_accept_set(d, &s, gap)) {
        return;
    }
    if (drive_cfg(d)->sync == DRIVE_SYNC_SENSOR) {
        drive_advance(d, gap - 1u); /* lost sets: the trajectory keeps the host's time */
    }
    drive_set_last_seq(d, m.seq);
    if (drive_cfg(d)->sync == DRIVE_SYNC_SENSOR && drive_step(d)) {
        drive_advance(d, 1u); /* the host's time: the next set's step */
    }
}


DBC_NOINLINE static void on_command(drive_t *d, const hal_can_frame_t *f)
{
    struct haac_can_command_t m;
    haac_err_t err = HAAC_OK;
    drive_store_info_t st;

    if (f->dlc != HAAC_CAN_COMMAND_LENGTH || haac_can_command_unpack(&m, f->data, f->dlc) != 0) {
        drive_count_rx_bad_dlc(d);
        return;
    }
    switch (m.cmd) {
    case PROTO_CMD_ENABLE:
        err = drive_enable(d);
        break;
    case PROTO_CMD_DISABLE:
        if (drive_state(d) == DRIVE_RUN) {
            drive_disable(d);
        } else if (drive_state(d) != DRIVE_IDLE) {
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
        dbc_of(d)->streaming = 1;
        dbc_of(d)->telem_decimation = m.value == 0u ? 1u : m.value;
        dbc_of(d)->telem_count = 0;
        break;
    case PROTO_CMD_STOP_STREAM:
        dbc_of(d)->streaming = 0;
        break;
    case PROTO_CMD_START_ACCEL:
        if (drive_hal(d)->accel == NULL) {
            err = HAAC_EUNSUPPORTED;
        } else {
            err = hal_accel_start(drive_hal(d)->accel, drive_cfg(d)->accel_odr_hz);
            dbc_of(d)->accel_on = err == HAAC_OK ? 1u : 0u;
        }
        break;
    case PROTO_CMD_STORE:
    case PROTO_CMD_RESTORE_DEFAULTS:
        err = drive_store(d, DRIVE_STORE_ALL, m.cmd == PROTO_CMD_RESTORE_DEFAULTS);
        drive_store_info(d, &st);
        m.value = st.seq;
        break;
    case PROTO_CMD_STOP_ACCEL:
        if (drive_hal(d)->accel != NULL) {
            hal_accel_stop(drive_hal(d)->accel);
        }
        dbc_of(d)->accel_on = 0;
        send_accel_batches(d, 1);
        break;
    default:
        err = HAAC_EINVAL;
        break;
    }
    if (err != HAAC_OK) {
        drive_count_rx_rejected(d);
    }
    send_ack(d, m.cmd, err, m.arg, (float)m.value);
}

DBC_NOINLINE static void on_param_set(drive_t *d, const hal_can_frame_t *f)
{
    struct haac_can_param_set_t m;
    haac_err_t err;
    float readback = 0.0f;

    if (f->dlc != HAAC_CAN_PARAM_SET_LENGTH || haac_can_param_set_unpack(&m, f->data, f->dlc) != 0) {
        drive_count_rx_bad_dlc(d);
        return;
    }
    err = drive_set_param(d, m.param_id, m.index, m.value);
    (void)ctrl_params_get(&drive_cfg(d)->params, m.param_id, m.index, &readback);
    if (err != HAAC_OK) {
        drive_count_rx_rejected(d);
    }
    send_ack(d, PROTO_ACK_PARAM_SET, err, m.param_id, readback);
}

/* Read-back in any state; an unknown id or index is refused (EINVAL). */
DBC_NOINLINE static void on_param_get(drive_t *d, const hal_can_frame_t *f)
{
    struct haac_can_param_get_t m;
    haac_err_t err;
    float value = 0.0f;

    if (f->dlc != HAAC_CAN_PARAM_GET_LENGTH || haac_can_param_get_unpack(&m, f->data, f->dlc) != 0) {
        drive_count_rx_bad_dlc(d);
        return;
    }
    err = ctrl_params_get(&drive_cfg(d)->params, m.param_id, m.index, &value);
    if (err != HAAC_OK) {
        drive_count_rx_rejected(d);
    }
    send_ack(d, PROTO_ACK_PARAM_GET, err, m.param_id, value);
}


DBC_NOINLINE static void on_traj_set(drive_t *d, const hal_can_frame_t *f)
{
    struct haac_can_traj_set_t m;
    haac_err_t err;
    float shown;

    if (f->dlc != HAAC_CAN_TRAJ_SET_LENGTH || haac_can_traj_set_unpack(&m, f->data, f->dlc) != 0) {
        drive_count_rx_bad_dlc(d);
        return;
    }
    err = drive_set_traj(d, m.joint, m.field, m.value, &shown);
    if (err != HAAC_OK) {
        drive_count_rx_rejected(d);
    }
    send_ack(d, PROTO_ACK_TRAJ_SET, err, m.field, shown);
}

/* ---- the protocol's operations ---- */

/* BootInfo; the node must be one of the layout's (HAAC_CAN_NODE_MAX). */
static haac_err_t dbc_boot(drive_t *d)
{
    dbc_of(d)->telem_decimation = 1u;
    send_boot_info(d);
    return drive_node_id(d) > HAAC_CAN_NODE_MAX ? HAAC_ERANGE : HAAC_OK;
}

/* The first heartbeat in IDLE (in FAULT(Config) DriveFault went out already). */
static void dbc_start(drive_t *d)
{
    if (drive_state(d) == DRIVE_IDLE) {
        send_heartbeat(d);
    }
}

static void dbc_on_frame(drive_t *d, const hal_can_frame_t *f)
{
    switch (f->id - drive_id_offset(d)) { /* node 1's identifier; another node's frames fall to default */
    case HAAC_CAN_SENSOR_J1_FRAME_ID: on_sensor(d, 0u, f); break;
    case HAAC_CAN_SENSOR_J2_FRAME_ID: on_sensor(d, 1u, f); break;
    case HAAC_CAN_COMMAND_FRAME_ID: on_command(d, f); break;
    case HAAC_CAN_PARAM_SET_FRAME_ID: on_param_set(d, f); break;
    case HAAC_CAN_TRAJ_SET_FRAME_ID: on_traj_set(d, f); break;
    case HAAC_CAN_PARAM_GET_FRAME_ID: on_param_get(d, f); break;
    case HAAC_CAN_SEGMENT_INFO_FRAME_ID: drive_count_rx_ignored(d); break;
    default:
        if (drive_trace_on_frame(d, f->id - drive_id_offset(d), f)) {
            break; /* TraceChannel .. TraceRead */
        }
        if (drive_update_ops(d) != NULL && drive_update_ops(d)->on_frame(drive_update_ops(d)->ctx, d, f)) {
            break;
        }
        if ((haac_can_node_of(f->id) != 0u && haac_can_node_of(f->id) != drive_node_id(d)) ||
            f->id == HAAC_CAN_UPDATE_GROUP_DATA_FRAME_ID) {
            drive_count_rx_ignored(d); /* another drive's frame on a shared bus, or the group update's */
        } else {
            drive_count_rx_unknown_id(d);
        }
        break;
    }
}

/* Realtime sync steps here on the newest set; then the watchdog, the
 * accelerometer's batches and the heartbeat. */
static void dbc_on_tick(drive_t *d)
{
    drive_dbc_t *b = dbc_of(d);

    if (drive_state(d) == DRIVE_RUN) {
        if (drive_cfg(d)->sync == DRIVE_SYNC_TICK) {
            if (drive_set_fresh(d)) {
                (void)drive_step(d);
            } else {
                drive_count_sensor_late(d);
            }
            drive_advance(d, 1u);
        }
        drive_comm_watch(d);
    }
    if (b->accel_on) {
        send_accel_batches(d, 0);
    }
    if (++b->hb_ticks >= drive_heartbeat_ticks(d)) {
        b->hb_ticks = 0;
        send_heartbeat(d);
    }
}

/* A step's telemetry (while streaming, decimated), then the Torque frame. */
static void dbc_output(drive_t *d, const int32_t *torque_q16, const ctrl_result_t *r, uint32_t flags)
{
    drive_dbc_t *b = dbc_of(d);

    if (r != NULL && b->streaming && b->telem_count++ % b->telem_decimation == 0u) {
        send_telemetry(d, r);
    }
    send_torque(d, torque_q16, flags);
}

/* A new run: no set being assembled, the telemetry's decimation from the
 * first step, the model's joints to assemble. */
static void dbc_on_enable(drive_t *d)
{
    drive_dbc_t *b = dbc_of(d);

    b->incoming_mask = 0;
    b->telem_count = 0;
    b->joint_mask = (uint8_t)((1u << drive_joints(d)) - 1u);
}

/* DriveFault, then a zero Torque. */
static void dbc_on_fault(drive_t *d)
{
    send_fault_frame(d); /* the emergency first (highest priority id) */
    send_torque(d, NULL, CTRL_OUT_FAULT);
}

/* The tick counts the period: from the heartbeat sent ago_us ago. */
static void dbc_heartbeat_sent(drive_t *d, uint32_t ago_us)
{
    uint32_t ticks = drive_tick_period_us(d) > 0u ? ago_us / drive_tick_period_us(d) : 0u;

    dbc_of(d)->hb_ticks = ticks < drive_heartbeat_ticks(d) ? ticks : drive_heartbeat_ticks(d);
}

/* The ticks since the last heartbeat, in us. */
static uint32_t dbc_heartbeat_age_us(const drive_t *d)
{
    return d->dbc.hb_ticks * drive_tick_period_us(d);
}

const drive_protocol_ops_t drive_dbc_ops = {
    dbc_boot, dbc_start, dbc_on_frame, dbc_on_tick, dbc_output, dbc_on_fault, NULL, NULL, dbc_heartbeat_frame,
    dbc_on_enable, dbc_heartbeat_sent, dbc_heartbeat_age_us,
};
