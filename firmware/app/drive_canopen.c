/*
 * drive_canopen.c - the drive on CANopen (see drive_canopen.h and
 * docs/canopen.md): the application side of the node (co_app_t), the CiA
 * 402 map, the step on SYNC.
 */
#include <stddef.h>
#include <string.h>
#include "drive_int.h"
#include "proto.h"
#include "store.h"
#include "boot.h"
#include "gen/haac_od_telem.h"

#define EMCY_BOOT_REVERTED 0x6200u /* user software: the image that runs is not the one installed last */

#define MODE_CSP 8
#define MODE_CST 10
#define SIG_SAVE 0x65766173u /* "save" */
#define SIG_LOAD 0x64616F6Cu /* "load" */

/* 0x6007's options (CiA 402) */
#define ABORT_CONN_FAULT 1u
#define ABORT_CONN_DISABLE_VOLTAGE 2u
#define ABORT_CONN_QUICK_STOP 3u

/* The CiA 305 store configuration's error codes (lss_store) */
#define LSS_STORE_OK 0u
#define LSS_STORE_UNSUPPORTED 1u
#define LSS_STORE_FAILED 2u

/* ParamSet's parameter ids and TrajSet's fields are objects base + id
 * (haac_od.toml): 0x2101.., 0x2201.. */
#define OD_PARAM_BASE ((uint32_t)HAAC_OD_PARAM_PERIOD_US - (uint32_t)PARAM_PERIOD_US)
#define OD_TRAJ_BASE ((uint32_t)HAAC_OD_TRAJ_AMP_RAD - (uint32_t)PROTO_TRAJ_AMP_RAD)
HAAC_STATIC_ASSERT(HAAC_OD_PARAM_FEATURES == OD_PARAM_BASE + PARAM_FEATURES &&
                       HAAC_OD_PARAM_LAMBDA == OD_PARAM_BASE + PARAM_LAMBDA,
                   param_objects_follow_param_ids);
HAAC_STATIC_ASSERT(HAAC_OD_TRAJ_FREQ_HZ == OD_TRAJ_BASE + PROTO_TRAJ_FREQ_HZ &&
                       HAAC_OD_TRAJ_EXC_LINE_HI == OD_TRAJ_BASE + PROTO_TRAJ_FIELD_MAX,
                   traj_objects_follow_traj_fields);

static drive_canopen_t *co_of(drive_t *d) { return &d->co; }
static const drive_canopen_t *co_of_const(const drive_t *d) { return &d->co; }

/* ---- the drive's errors as SDO abort codes ---- */

static uint32_t abort_of(haac_err_t err)
{
    switch (err) {
    case HAAC_OK: return CO_ABORT_NONE;
    case HAAC_ESTATE: return CO_ABORT_STATE;
    case HAAC_EINVAL: return CO_ABORT_VALUE;
    case HAAC_ERANGE: return CO_ABORT_VALUE;
    case HAAC_ENONFINITE: return CO_ABORT_VALUE;
    case HAAC_EUNSUPPORTED: return CO_ABORT_HARDWARE;
    case HAAC_EIO: return CO_ABORT_HARDWARE;
    case HAAC_EOVERFLOW: return CO_ABORT_STORE;
    default: return CO_ABORT_GENERAL;
    }
}

/* EMCY code and error register bits of a drive fault (docs/canopen.md). */
static uint16_t emcy_code(drive_fault_t f, uint8_t *reg)
{
    switch (f) {
    case DRIVE_FAULT_COMM_TIMEOUT:
    case DRIVE_FAULT_SENSOR_JUMP:
    case DRIVE_FAULT_SENSOR_FROZEN: *reg = CO_ERR_REG_PROFILE; return 0x7300u;
    case DRIVE_FAULT_CONTROL: *reg = CO_ERR_REG_PROFILE | CO_ERR_REG_MANUFACTURER; return 0x6100u;
    case DRIVE_FAULT_CAN_TX: *reg = CO_ERR_REG_COMM; return 0x8140u;
    case DRIVE_FAULT_CONFIG: *reg = CO_ERR_REG_PROFILE; return 0x6320u;
    case DRIVE_FAULT_HARD: *reg = CO_ERR_REG_MANUFACTURER; return 0x6000u;
    case DRIVE_FAULT_WATCHDOG: *reg = CO_ERR_REG_MANUFACTURER; return 0x6010u;
    case DRIVE_FAULT_MASTER_LOST: *reg = CO_ERR_REG_COMM; return CO_EMCY_HEARTBEAT;
    default: *reg = CO_ERR_REG_MANUFACTURER; return 0xFF00u;
    }
}

/* ---- the statusword ---- */

static void update_status(drive_t *d)
{
    drive_canopen_t *c = co_of(d);
    haac_od_ram_t *ram = &c->node.ram;
    uint16_t sw = (uint16_t)(co402_statusword(&c->sm) | CO402_SW_REMOTE);

    if (co_node_rpdo_errors(&c->node) != 0u && c->sm.state != CO402_FAULT) {
        sw = (uint16_t)(sw | CO402_SW_WARNING);
    }
    if (c->sat && co402_enabled(&c->sm)) {
        sw = (uint16_t)(sw | CO402_SW_INTERNAL_LIMIT);
    }
    if (co402_enabled(&c->sm) && ram->mode_display == MODE_CST) {
        sw = (uint16_t)(sw | CO402_SW_OMS_12); /* CST follows 0x6071; CSP does not use 0x607A */
    }
    ram->statusword = sw;
    ram->drive_status.state = (uint8_t)drive_state(d);
    ram->drive_status.fault = (uint8_t)drive_fault_code(d);
    ram->drive_status.fault_detail = drive_fault_detail(d);
    ram->drive_status.steps = drive_steps(d);
}

/* ---- outputs ---- */

static int16_t permille(int32_t torque_q16, uint32_t rated_mnm)
{
    int64_t v;

    if (rated_mnm == 0u) {
        return 0;
    }
    /* torque (N m) / rated (N m) * 1000 = q16 * 10^6 / (2^16 * mN m), rounded */
    v = (int64_t)torque_q16 * 1000000;
    v = (v >= 0 ? v + (int64_t)rated_mnm * 32768 : v - (int64_t)rated_mnm * 32768) / ((int64_t)rated_mnm * 65536);
    return (int16_t)(v > 32767 ? 32767 : (v < -32767 ? -32767 : v));
}

void drive_canopen_output(drive_t *d, const int32_t *torque_q16, const ctrl_result_t *r, uint32_t flags)
{
    drive_canopen_t *c = co_of(d);
    haac_od_ram_t *ram = &c->node.ram;
    uint8_t i;

    for (i = 0u; i < HAAC_MAX_JOINTS; i++) {
        int32_t t = torque_q16 != NULL ? torque_q16[i] : 0;
        ram->torque_demand.value[i] = proto_torque_raw(t);
        ram->torque_actual[i] = permille(t, ram->rated_torque[i]);
        if (r != NULL) {
            ram->position_actual[i] = drive_sample(d)->q_q16[i]; /* the step's set (both protocols) */
            ram->velocity_actual[i] = drive_sample(d)->qdot_q16[i];
        }
    }
    if (r != NULL) {
        haac_od_telem_write(ram, r); /* the objects with a source in haac_od.toml */
    }
    c->sat = (uint8_t)((flags & (CTRL_OUT_SAT(0) | CTRL_OUT_SAT(1))) != 0u ? 1u : 0u);
    update_status(d);
    if (torque_q16 == NULL && c->started) {
        co_node_tpdo_send(&c->node, HAAC_OD_TORQUE_DEMAND); /* an exit's zero torque: now, not at the SYNC */
    }
}

/* ---- the 402 map ---- */

/* 0x60C2's pair as microseconds; 0 if it is none a period can be. */
static uint32_t ip_period_us(uint8_t value, int8_t index)
{
    uint64_t us = value;
    int8_t i;

    if (index < -6 || index > 0) {
        return 0u;
    }
    for (i = -6; i < index; i++) {
        us *= 10u;
    }
    return us <= 1000000u ? (uint32_t)us : 0u;
}

/* The master's 0x60C2 into the controller's period (0x2101) if it differs. */
static haac_err_t ip_apply(drive_t *d)
{
    drive_canopen_t *c = co_of(d);
    uint32_t us = ip_period_us(c->ip_value, c->ip_index);

    if (!c->ip_set || us == drive_cfg(d)->params.period_us) {
        return HAAC_OK;
    }
    return us == 0u ? HAAC_ERANGE : drive_set_param(d, PARAM_PERIOD_US, 0u, (float)us);
}

static void controlword(drive_t *d, uint16_t cw)
{
    drive_canopen_t *c = co_of(d);

    switch (co402_controlword(&c->sm, cw)) {
    case CO402_DO_ENABLE:
        if (ip_apply(d) != HAAC_OK || drive_enable(d) != HAAC_OK) { /* a 0x60C2 not in force: no enable */
            co402_enable_failed(&c->sm);
        } else {
            c->fresh_q = 0u;
            c->fresh_qdot = 0u;
            c->cycles_without_set = 0u;
            c->first = 1u; /* k = 0 at the next SYNC, whatever the counter did before */
            co_node_hb_rearm(&c->node); /* a master still lost faults it again */
            c->node.ram.mode_display = c->node.ram.mode;
        }
        break;
    case CO402_DO_DISABLE:
        drive_disable(d);
        break;
    case CO402_DO_FAULT_RESET:
        if (drive_clear_fault(d) != HAAC_OK) {
            co402_reset_failed(&c->sm);
        }
        break;
    default:
        break;
    }
    update_status(d);
}

/* The abort connection option (0x6007): the master's heartbeat lost, or NMT
 * left operational, while the power stage is on. why: the new NMT state,
 * -node-ID of a lost heartbeat, -0x82 reset communication. */
static void connection_lost(drive_t *d, int32_t why)
{
    drive_canopen_t *c = co_of(d);

    if (!co402_enabled(&c->sm) && c->sm.state != CO402_QUICK_STOP_ACTIVE) {
        return;
    }
    switch (c->node.ram.abort_connection) {
    case ABORT_CONN_FAULT: drive_fault(d, DRIVE_FAULT_MASTER_LOST, why); break;
    case ABORT_CONN_DISABLE_VOLTAGE: co402_disable_voltage(&c->sm); drive_disable(d); break;
    case ABORT_CONN_QUICK_STOP: co402_quick_stop(&c->sm); drive_disable(d); break;
    default: break;
    }
    update_status(d);
}

/* ---- the step on SYNC ---- */

static void on_sync(void *user, uint32_t cycles, uint8_t counter)
{
    drive_t *d = user;
    drive_canopen_t *c = co_of(d);
    haac_od_ram_t *ram = &c->node.ram;
    uint8_t all = (uint8_t)((1u << drive_joints(d)) - 1u);
    ctrl_sample_t s;
    uint8_t i;

    (void)counter;
    ram->drive_status.sync_lost += cycles - 1u;
    if (c->first) {
        c->first = 0u;
        cycles = 1u;
    }
    if (drive_state(d) != DRIVE_RUN) {
        /* the actual values follow the sensors in every state: the encoder's latest */
        memcpy(ram->position_actual, ram->joint_q.value, sizeof ram->position_actual);
        memcpy(ram->velocity_actual, ram->joint_qdot.value, sizeof ram->velocity_actual);
        c->fresh_q = 0u;
        c->fresh_qdot = 0u;
        return;
    }
    if (ram->mode_display != ram->mode) {
        ram->mode_display = ram->mode; /* a mode change while enabled (CSP to CST) at the SYNC */
        update_status(d);
    }
    if ((c->fresh_q & all) != all || (c->fresh_qdot & all) != all) {
        /* no complete set this cycle: no step, the time goes on */
        drive_count_sensor_late(d);
        ram->drive_status.sensor_late++;
        drive_advance(d, cycles);
        c->cycles_without_set += cycles;
        if (c->cycles_without_set >= drive_cfg(d)->comm_timeout_periods) {
            drive_fault(d, DRIVE_FAULT_COMM_TIMEOUT, (int32_t)c->cycles_without_set);
        }
        return;
    }
    memset(&s, 0, sizeof s);
    for (i = 0u; i < HAAC_MAX_JOINTS; i++) {
        s.q_q16[i] = ram->joint_q.value[i];
        s.qdot_q16[i] = ram->joint_qdot.value[i];
    }
    c->fresh_q = 0u;
    c->fresh_qdot = 0u;
    if (!drive_take_set(d, &s, c->cycles_without_set + cycles)) {
        drive_advance(d, cycles);
        return;
    }
    c->cycles_without_set = 0u;
    drive_advance(d, cycles - 1u); /* lost SYNCs: the trajectory keeps the master's time */
    for (i = 0u; i < HAAC_MAX_JOINTS; i++) {
        ram->position_actual[i] = s.q_q16[i];
        ram->velocity_actual[i] = s.qdot_q16[i];
    }
    if (ram->mode_display == MODE_CST) {
        int32_t tau[HAAC_MAX_JOINTS];
        for (i = 0u; i < HAAC_MAX_JOINTS; i++) {
            /* per mille of the rated torque (mN m) -> 2^-16 N m, within TorqueMaxNm */
            int64_t t = (int64_t)ram->target_torque[i] * (int64_t)ram->rated_torque[i] * 65536 / 1000000;
            float lim = drive_cfg(d)->params.torque_max_nm[i] * 65536.0f;
            int64_t l = lim >= 2147483520.0f ? INT32_MAX : (int64_t)lim;
            tau[i] = (int32_t)(t > l ? l : (t < -l ? -l : t));
        }
        drive_output(d, tau, 0u);
        drive_count_step(d);
    } else {
        (void)drive_step(d);
    }
    drive_advance(d, 1u);
    update_status(d);
}

/* ---- the application's objects ---- */

static uint32_t app_read(void *user, const co_od_entry_t *e, uint8_t *buf, uint8_t *len)
{
    drive_t *d = user;
    uint32_t v = 0u;

    *len = e->size;
    switch (e->index) {
    case HAAC_OD_HARDWARE_VERSION: {
        const char *hw = drive_cfg(d)->hardware != NULL ? drive_cfg(d)->hardware : "";
        uint8_t n = 0u;
        while (n < e->size && hw[n] != '\0') {
            buf[n] = (uint8_t)hw[n];
            n++;
        }
        *len = n;
        return CO_ABORT_NONE;
    }
    case HAAC_OD_PROGRAM_CONTROL:
    case HAAC_OD_PROGRAM_IDENT:
    case HAAC_OD_FLASH_STATUS:
    case HAAC_OD_FIRMWARE: {
        drive_update_info_t info;
        if (drive_update_ops(d) == NULL) {
            memset(&info, 0, sizeof info); /* no update over the bus here: idle, no image, slot none */
            info.slot = 0xFFu;
        } else {
            drive_update_ops(d)->info(drive_update_ops(d)->ctx, &info);
        }
        switch (e->index) {
        case HAAC_OD_PROGRAM_CONTROL: v = 1u; break; /* the application runs */
        case HAAC_OD_PROGRAM_IDENT: v = info.ident; break;
        case HAAC_OD_FLASH_STATUS: v = info.flash_status; break;
        default:
            v = e->sub == 1u ? info.version : e->sub == 2u ? info.slot : e->sub == 3u ? info.trial : info.reason;
            break;
        }
        break;
    }
    case HAAC_OD_STORE_PARAMETERS: v = drive_has_nvm(d) ? 1u : 0u; break; /* saves on command */
    case HAAC_OD_RESTORE_DEFAULTS: v = drive_has_nvm(d) ? 1u : 0u; break;
    case HAAC_OD_IDENTITY: v = drive_cfg(d)->serial; break;
    case HAAC_OD_TRACE_SETUP:
        if (drive_trace_setup_get(d, e->sub, &v) != HAAC_OK) {
            return CO_ABORT_NO_DATA; /* an image without the trace */
        }
        break;
    case HAAC_OD_CONTROLLER:
        v = e->sub == 1u   ? (uint32_t)drive_cfg(d)->params.kind
            : e->sub == 2u ? (uint32_t)drive_cfg(d)->params.model
                           : (uint32_t)drive_numeric(d);
        break;
    case HAAC_OD_INTERPOLATION_PERIOD: {
        /* the control period as value x 10^index s, or the master's pair */
        uint32_t p = drive_cfg(d)->params.period_us;
        if (co_of(d)->ip_set) {
            v = e->sub == 1u ? co_of(d)->ip_value : (uint32_t)(uint8_t)co_of(d)->ip_index;
            break;
        }
        int8_t idx = -6;
        while (p > 255u && p % 10u == 0u && idx < 0) {
            p /= 10u;
            idx++;
        }
        v = e->sub == 1u ? (p > 255u ? 255u : p) : (uint32_t)(uint8_t)idx;
        break;
    }
    default:
        if (e->index > OD_PARAM_BASE && e->index <= OD_PARAM_BASE + PARAM_ID_MAX) {
            float f = 0.0f;
            if (ctrl_params_get(&drive_cfg(d)->params, e->index - OD_PARAM_BASE, e->sub == 0u ? 0u : e->sub - 1u, &f) !=
                HAAC_OK) {
                return CO_ABORT_NO_SUB;
            }
            memcpy(&v, &f, sizeof v);
        } else if (e->index > OD_TRAJ_BASE && e->index <= OD_TRAJ_BASE + PROTO_TRAJ_FIELD_MAX) {
            float f = drive_get_traj(d, e->sub - 1u, e->index - OD_TRAJ_BASE);
            memcpy(&v, &f, sizeof v);
        } else {
            return CO_ABORT_NO_OBJECT;
        }
        break;
    }
    co_put_u32(buf, v);
    return CO_ABORT_NONE;
}

static uint32_t app_write(void *user, const co_od_entry_t *e, const uint8_t *buf, uint8_t len)
{
    drive_t *d = user;
    drive_canopen_t *c = co_of(d);
    uint32_t v = len >= 4u ? co_get_u32(buf) : (len == 2u ? co_get_u16(buf) : buf[0]);
    float f;

    memcpy(&f, &v, sizeof f);
    switch (e->index) {
    case HAAC_OD_STORE_PARAMETERS:
    case HAAC_OD_RESTORE_DEFAULTS:
        if (v != (e->index == HAAC_OD_STORE_PARAMETERS ? SIG_SAVE : SIG_LOAD)) {
            return CO_ABORT_STORE; /* the signature is part of the command */
        }
        return abort_of(drive_store(d, e->sub == 1u ? STORE_SET_ALL : (e->sub == 2u ? STORE_SET_COMM : STORE_SET_APP),
                                    e->index == HAAC_OD_RESTORE_DEFAULTS));
    case HAAC_OD_CONTROLLER:
        return abort_of(e->sub == 1u ? drive_set_kind(d, v) : drive_select(d, drive_cfg(d)->params.kind, v));
    case HAAC_OD_PROGRAM_CONTROL:
        if (drive_update_ops(d) == NULL) {
            return CO_ABORT_ACCESS;
        }
        if (c->node.nmt != CO_NMT_PRE_OPERATIONAL && v != DRIVE_PROGRAM_CONFIRM) {
            return CO_ABORT_STATE; /* CiA 302-3: in pre-operational, the power stage off */
        }
        return abort_of(drive_update_ops(d)->control(drive_update_ops(d)->ctx, d, (uint8_t)v));
    case HAAC_OD_SUPERVISION:
        return abort_of(drive_set_supervision(d, e->sub, v));
    case HAAC_OD_TRACE_SETUP:
        return abort_of(drive_trace_setup_set(d, e->sub, v));
    case HAAC_OD_INTERPOLATION_PERIOD: {
        uint8_t len1 = 0u;
        uint8_t cur[4];
        uint8_t value;
        int8_t index;
        const co_od_entry_t *other = co_od_find(&haac_od, e->index, e->sub == 1u ? 2u : 1u, NULL);
        if (other == NULL || app_read(d, other, cur, &len1) != CO_ABORT_NONE) {
            return CO_ABORT_GENERAL;
        }
        value = e->sub == 1u ? buf[0] : cur[0];
        index = (int8_t)(e->sub == 2u ? buf[0] : cur[0]);
        if (drive_state(d) == DRIVE_RUN) {
            return ip_period_us(value, index) == drive_cfg(d)->params.period_us ? CO_ABORT_NONE : CO_ABORT_STATE;
        }
        c->ip_set = 1u;
        c->ip_value = value;
        c->ip_index = index;
        (void)ip_apply(d); /* a pair half written (not a period yet) waits for the other sub or the enable */
        return CO_ABORT_NONE;
    }
    case HAAC_OD_REFERENCE_SOURCE:
        return drive_state(d) == DRIVE_RUN ? CO_ABORT_STATE : CO_ABORT_NONE;
    case HAAC_OD_NODE_ID:
        return v <= 127u || v == CO_NODE_ID_UNCONFIGURED ? CO_ABORT_NONE : CO_ABORT_VALUE;
    case HAAC_OD_BIT_RATE_KBIT:
        return drive_canopen_bit_rate_ok((uint16_t)v) ? CO_ABORT_NONE : CO_ABORT_VALUE;
    case HAAC_OD_JOINT_Q:
        c->fresh_q = (uint8_t)(c->fresh_q | (1u << (e->sub - 1u)));
        return CO_ABORT_NONE;
    case HAAC_OD_JOINT_QDOT:
        c->fresh_qdot = (uint8_t)(c->fresh_qdot | (1u << (e->sub - 1u)));
        return CO_ABORT_NONE;
    case HAAC_OD_CONTROLWORD:
        controlword(d, (uint16_t)v);
        return CO_ABORT_NONE;
    case HAAC_OD_MODE:
        if ((int8_t)buf[0] != MODE_CSP && (int8_t)buf[0] != MODE_CST) {
            return CO_ABORT_VALUE;
        }
        if (co402_enabled(&c->sm)) {
            /* the same mode, or CSP to CST (in force at the next SYNC); CST to CSP would start the
             * trajectory where the joint is not: refused */
            return (int8_t)buf[0] == c->node.ram.mode_display || (int8_t)buf[0] == MODE_CST ? CO_ABORT_NONE
                                                                                           : CO_ABORT_STATE;
        }
        c->node.ram.mode_display = (int8_t)buf[0];
        update_status(d);
        return CO_ABORT_NONE;
    default:
        if (e->index > OD_PARAM_BASE && e->index <= OD_PARAM_BASE + PARAM_ID_MAX) {
            uint32_t abort = abort_of(drive_set_param(d, e->index - OD_PARAM_BASE, e->sub == 0u ? 0u : e->sub - 1u, f));
            if (abort == CO_ABORT_NONE && e->index == HAAC_OD_PARAM_PERIOD_US) {
                c->ip_set = 0u; /* 0x60C2 shows the new period */
            }
            return abort;
        }
        if (e->index > OD_TRAJ_BASE && e->index <= OD_TRAJ_BASE + PROTO_TRAJ_FIELD_MAX) {
            return abort_of(drive_set_traj(d, e->sub - 1u, e->index - OD_TRAJ_BASE, f, NULL));
        }
        return CO_ABORT_NONE; /* a RAM object without further rules */
    }
}

static void app_send(void *user, const hal_can_frame_t *f)
{
    (void)drive_send(user, f);
}

static void app_event(void *user, co_event_t ev, uint32_t arg)
{
    drive_t *d = user;
    drive_canopen_t *c = co_of(d);

    switch (ev) {
    case CO_EV_NMT:
        if (arg != (uint32_t)CO_NMT_OPERATIONAL) {
            connection_lost(d, (int32_t)arg);
        }
        break;
    case CO_EV_HB_LOST:
        connection_lost(d, -(int32_t)arg);
        break;
    case CO_EV_RESET_COMM:
        connection_lost(d, -0x82);
        haac_od_defaults(&c->node.ram, c->node.node_id, HAAC_OD_AREA_COMM);
        drive_store_reload(d, STORE_SET_COMM);
        break;
    case CO_EV_RESET_NODE:
        if (co402_enabled(&c->sm) || c->sm.state == CO402_QUICK_STOP_ACTIVE) {
            co402_disable_voltage(&c->sm);
            drive_disable(d); /* the zero torque goes out now, still operational */
            update_status(d);
        }
        drive_reset(d); /* the drive and the node as after power-on, at the next tick */
        break;
    case CO_EV_RPDO_BAD:
        update_status(d);
        break;
    default:
        break;
    }
}

/* ---- LSS (CiA 305): the pending node-ID and bit rate are 0x2000 and 0x2005 ---- */

uint32_t drive_canopen_heartbeat_frame(const drive_t *d, hal_can_frame_t *f)
{
    const co_node_t *n = &co_of_const(d)->node;

    memset(f, 0, sizeof *f);
    f->id = 0x700u + n->node_id;
    f->dlc = 1u;
    f->data[0] = (uint8_t)n->nmt;
    return n->ram.hb_producer_ms;
}

/* The producer's phase (co_hb_tick): from the heartbeat sent ago_us ago. */
static void drive_canopen_heartbeat_sent(drive_t *d, uint32_t ago_us)
{
    co_node_t *n = &co_of(d)->node;
    uint32_t period_us = (uint32_t)n->ram.hb_producer_ms * 1000u;

    n->hb_elapsed_us = ago_us < period_us ? ago_us : period_us;
}

/* The producer's phase: the time since its last heartbeat. */
static uint32_t drive_canopen_heartbeat_age_us(const drive_t *d) { return co_of_const(d)->node.hb_elapsed_us; }

int drive_canopen_bit_rate_ok(uint16_t kbit)
{
    static const uint16_t rates[HAAC_OD_BIT_RATE_COUNT] = HAAC_OD_BIT_RATES_KBIT;
    uint32_t i;

    for (i = 0u; i < HAAC_OD_BIT_RATE_COUNT; i++) {
        if (rates[i] == kbit) {
            return 1;
        }
    }
    return 0;
}

static int lss_rate_ok(void *user, uint16_t kbit)
{
    (void)user;
    return drive_canopen_bit_rate_ok(kbit);
}

static void lss_pending(void *user, uint8_t node_id, uint16_t kbit)
{
    drive_t *d = user;

    co_of(d)->node.ram.node_id = node_id;
    if (kbit != 0u) {
        co_of(d)->node.ram.bit_rate_kbit = kbit;
    }
}

static uint8_t lss_store(void *user, uint8_t node_id, uint16_t kbit)
{
    drive_t *d = user;
    haac_err_t err;

    if (!drive_has_nvm(d)) {
        return LSS_STORE_UNSUPPORTED;
    }
    lss_pending(d, node_id, kbit);
    co_of(d)->node.ram.protocol = (uint8_t)DRIVE_PROTOCOL_CANOPEN; /* LSS is heard in CANopen only */
    err = drive_store(d, STORE_SET_LSS, 0);
    return err == HAAC_OK ? LSS_STORE_OK : (err == HAAC_EUNSUPPORTED ? LSS_STORE_UNSUPPORTED : LSS_STORE_FAILED);
}

static const co_lss_ops_t lss_ops = {lss_rate_ok, lss_pending, lss_store};

/* ---- 0x2006: the stored record as a whole (a backup out, a record in) ---- */

static uint32_t record_size(void *user, uint32_t *size)
{
    drive_t *d = user;

    *size = drive_record_size(d);
    return !drive_has_nvm(d) || *size == 0u ? CO_ABORT_NO_DATA : CO_ABORT_NONE;
}

static uint32_t record_read(void *user, uint32_t offset, uint8_t *buf, uint32_t len)
{
    drive_t *d = user;

    return drive_record_read(d, offset, buf, len) == HAAC_OK ? CO_ABORT_NONE : CO_ABORT_HARDWARE;
}

static uint32_t record_abort(haac_err_t err)
{
    switch (err) {
    case HAAC_OK: return CO_ABORT_NONE;
    case HAAC_EINVAL: return CO_ABORT_VALUE;      /* not a record of this drive's format */
    case HAAC_EOVERFLOW: return CO_ABORT_LEN_HIGH;
    case HAAC_EPROTO: return CO_ABORT_STORE;      /* its CRC or its length is wrong */
    case HAAC_ESTATE: return CO_ABORT_STATE;
    default: return CO_ABORT_HARDWARE;
    }
}

static uint32_t record_begin(void *user, uint32_t size)
{
    drive_t *d = user;

    if (!drive_has_nvm(d)) {
        return CO_ABORT_NO_DATA;
    }
    return record_abort(drive_record_begin(d, size)); /* HAAC_ESTATE in RUN */
}

static uint32_t record_write(void *user, uint32_t offset, const uint8_t *buf, uint32_t len)
{
    drive_t *d = user;

    return record_abort(drive_record_write(d, offset, buf, len));
}

static uint32_t record_end(void *user, uint32_t size, int complete)
{
    drive_t *d = user;

    (void)size;
    return record_abort(drive_record_end(d, complete));
}

static const co_domain_ops_t record_ops = {record_size, record_read, record_begin, record_write, record_end};

/* ---- 0x1F50:1: the program download of CiA 302-3 (update.h) ---- */

static uint32_t program_abort(haac_err_t err)
{
    switch (err) {
    case HAAC_OK: return CO_ABORT_NONE;
    case HAAC_ERANGE:
    case HAAC_EOVERFLOW: return CO_ABORT_LEN_HIGH; /* larger than the slot */
    case HAAC_EPROTO: return CO_ABORT_VALUE;       /* not an image's length */
    case HAAC_ESTATE: return CO_ABORT_STATE;       /* not cleared, running, or not pre-operational */
    default: return CO_ABORT_HARDWARE;             /* the flash */
    }
}

static uint32_t program_data_begin(void *user, uint32_t size)
{
    drive_t *d = user;

    if (co_of(d)->node.nmt != CO_NMT_PRE_OPERATIONAL) {
        return CO_ABORT_STATE;
    }
    return program_abort(drive_update_ops(d)->program_begin(drive_update_ops(d)->ctx, d, size));
}

static uint32_t program_data_write(void *user, uint32_t offset, const uint8_t *buf, uint32_t len)
{
    drive_t *d = user;

    return program_abort(drive_update_ops(d)->program_write(drive_update_ops(d)->ctx, offset, buf, len));
}

static uint32_t program_data_end(void *user, uint32_t size, int complete)
{
    drive_t *d = user;

    (void)size;
    return program_abort(drive_update_ops(d)->program_end(drive_update_ops(d)->ctx, complete));
}

static const co_domain_ops_t program_ops = {NULL, NULL, program_data_begin, program_data_write, program_data_end};

/* ---- life cycle ---- */

haac_err_t drive_canopen_init(drive_t *d, uint8_t node_id)
{
    drive_canopen_t *c = co_of(d);
    co_app_t app;
    const drive_config_t *cfg = drive_cfg(d);
    const model_info_t *info = model_info(cfg->params.model);
    haac_err_t err;
    uint8_t i;

    app.user = d;
    app.send = app_send;
    app.read = app_read;
    app.write = app_write;
    app.sync = on_sync;
    app.event = app_event;
    memset(c, 0, sizeof *c);
    err = co_node_init(&c->node, node_id, &app);
    if (err != HAAC_OK) {
        return err;
    }
    co_node_lss(&c->node, &lss_ops, d);
    if (cfg->sdo_timeout_ms != 0u) {
        c->node.sdo_timeout_us = cfg->sdo_timeout_ms * 1000u;
    }
    /* a provider that does not fit (CO_DOMAINS_MAX) is an error at init, not a silent abort later */
    err = co_node_domain(&c->node, HAAC_OD_PARAM_RECORD, 0u, &record_ops, d);
    if (err == HAAC_OK) {
        err = drive_trace_canopen(d); /* 0x2009: the trace's readout */
    }
    if (err == HAAC_OK && drive_update_ops(d) != NULL) {
        err = co_node_domain(&c->node, HAAC_OD_PROGRAM_DATA, 1u, &program_ops, d);
    }
    if (err != HAAC_OK) {
        return err;
    }
    co402_init(&c->sm);
    /* the drive's configuration is the dictionary's default (the store may
     * then replace it) */
    c->node.ram.supervision.comm_timeout_periods = cfg->comm_timeout_periods;
    c->node.ram.supervision.comm_timeout_wall_periods = cfg->comm_timeout_wall_periods;
    c->node.ram.supervision.sensor_jump_q16 = cfg->sensor_jump_rad_q16;
    c->node.ram.supervision.sensor_frozen_sets = cfg->sensor_frozen_sets;
    for (i = 0u; i < HAAC_MAX_JOINTS && info != NULL; i++) {
        if (info->torque_rated_nm[i] > 0.0f) {
            c->node.ram.rated_torque[i] = (uint32_t)(info->torque_rated_nm[i] * 1000.0f + 0.5f);
        }
    }
    return HAAC_OK;
}

/* A boot that went back to the other image, or refused one, says so once:
 * EMCY 0x6200 with the boot reason, the running slot and its version
 * (major, minor, patch's low byte), then "no error". */
static void report_revert(drive_t *d)
{
    drive_update_info_t info;
    uint8_t mfr[5] = {0};

    if (drive_update_ops(d) == NULL) {
        return;
    }
    drive_update_ops(d)->info(drive_update_ops(d)->ctx, &info);
    if (info.reason < BOOT_REASON_UNCONFIRMED || info.reason > BOOT_REASON_DOWNGRADE) {
        return;
    }
    mfr[0] = info.reason;
    mfr[1] = info.slot;
    mfr[2] = (uint8_t)(info.version >> 24);
    mfr[3] = (uint8_t)(info.version >> 16);
    mfr[4] = (uint8_t)info.version;
    co_node_emcy(&co_of(d)->node, EMCY_BOOT_REVERTED, 0u, mfr);
    co_node_emcy_clear(&co_of(d)->node, 0u);
}

void drive_canopen_start(drive_t *d)
{
    drive_canopen_t *c = co_of(d);

    c->started = 1u;
    co_node_start(&c->node);
    report_revert(d);
    if (drive_state(d) == DRIVE_FAULT) {
        (void)co402_fault(&c->sm);
        co402_period(&c->sm);
        drive_canopen_on_fault(d);
    } else {
        co402_ready(&c->sm);
    }
    update_status(d);
    co_node_tpdo_check(&c->node);
}

int drive_canopen_on_frame(drive_t *d, const hal_can_frame_t *f)
{
    drive_canopen_t *c = co_of(d);

    if (!c->started) {
        return 0;
    }
    return co_node_on_frame(&c->node, f);
}

void drive_canopen_on_tick(drive_t *d, uint32_t elapsed_us)
{
    drive_canopen_t *c = co_of(d);

    if (!c->started) {
        return;
    }
    if (c->sm.state == CO402_QUICK_STOP_ACTIVE || c->sm.state == CO402_FAULT_REACTION_ACTIVE) {
        co402_period(&c->sm); /* 12, 14: the zero torque went out */
    }
    update_status(d);
    co_node_tick(&c->node, elapsed_us);
}

void drive_canopen_on_fault(drive_t *d)
{
    drive_canopen_t *c = co_of(d);
    uint8_t reg = 0u;
    drive_fault_t fault = drive_fault_code(d);
    int32_t detail = drive_fault_detail(d);
    uint16_t code = emcy_code(fault, &reg);
    uint8_t mfr[5];

    (void)co402_fault(&c->sm);
    c->node.ram.error_code = code;
    drive_canopen_output(d, NULL, NULL, 0u);
    if (!c->started) {
        return;
    }
    if (fault == DRIVE_FAULT_MASTER_LOST && detail <= -1 && detail >= -127) {
        return; /* the heartbeat consumer raised this EMCY (0x8130, that node) already */
    }
    mfr[0] = (uint8_t)fault;
    co_put_u32(&mfr[1], (uint32_t)detail);
    co_node_emcy(&c->node, code, reg, mfr);
}

void drive_canopen_on_fault_cleared(drive_t *d)
{
    drive_canopen_t *c = co_of(d);

    c->node.ram.error_code = 0u;
    if (c->started) {
        co_node_emcy_clear(&c->node, CO_ERR_REG_PROFILE | CO_ERR_REG_MANUFACTURER | CO_ERR_REG_COMM);
    }
    update_status(d);
}

uint32_t drive_canopen_rx_ids(const drive_t *d, uint16_t *id, uint32_t max)
{
    return co_node_rx_ids(&co_of_const(d)->node, id, max);
}

/* ---- the protocol's operations (drive_int.h) ---- */

static void co_on_frame(drive_t *d, const hal_can_frame_t *f)
{
    if (!drive_canopen_on_frame(d, f)) {
        drive_count_rx_ignored(d); /* another node's, or not CANopen */
    }
}

/* The step runs on SYNC; the timer watches the sensor PDOs. */
static void co_on_tick(drive_t *d)
{
    drive_comm_watch(d);
    drive_canopen_on_tick(d, drive_tick_period_us(d));
}

/* LSS may have given the node another node-ID. */
static uint8_t co_node_id(const drive_t *d) { return co_of_const(d)->node.node_id; }

const drive_protocol_ops_t drive_canopen_ops = {
    NULL, drive_canopen_start, co_on_frame, co_on_tick, NULL, drive_canopen_on_fault, drive_canopen_on_fault_cleared,
    co_node_id, drive_canopen_heartbeat_frame, NULL, drive_canopen_heartbeat_sent, drive_canopen_heartbeat_age_us,
};

/* ---- the node as the trace reads it ---- */

const co_od_entry_t *drive_canopen_entry(const drive_t *d, uint16_t index, uint8_t sub)
{
    return co_od_find(co_of_const(d)->node.od.def, index, sub, NULL);
}

uint8_t drive_canopen_get(const drive_t *d, const co_od_entry_t *e, uint8_t *buf)
{
    return co_od_get(&co_of_const(d)->node.od, e, buf);
}

uint8_t drive_canopen_sync_counter(const drive_t *d) { return co_of_const(d)->node.sync_last; }

int drive_canopen_sync_counts(const drive_t *d) { return co_of_const(d)->node.ram.sync_overflow >= 2u; }

uint32_t drive_canopen_emcy_id(const drive_t *d) { return co_of_const(d)->node.ram.emcy_cob_id & 0x7FFu; }

haac_err_t drive_canopen_domain(drive_t *d, uint16_t index, uint8_t sub, const co_domain_ops_t *ops, void *user)
{
    return co_node_domain(&co_of(d)->node, index, sub, ops, user);
}
