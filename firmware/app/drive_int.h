/*
 * drive_int.h - the contract between the drive's core (drive.c) and its
 * protocols (drive_dbc.c, drive_canopen.c): what the core offers them, and
 * the operations each protocol gives the core (drive_protocol_ops_t). Not
 * for the ports: they use drive.h. Every function takes a valid drive and
 * runs in the context of drive_on_frame / drive_on_tick.
 */
#ifndef HAAC_DRIVE_INT_H
#define HAAC_DRIVE_INT_H

#include "drive.h"
#include "gen/haac_telem.h"

/* 1 if the protocol in force is CANopen (0 in a build without the stack). */
static inline int drive_is_canopen(const drive_t *d)
{
#if HAAC_CANOPEN
    return d->protocol == DRIVE_PROTOCOL_CANOPEN;
#else
    (void)d;
    return 0;
#endif
}

/* A protocol as the core calls it; drive_init chooses one by the protocol
 * in force. NULL members are optional ones left out. */
typedef struct drive_protocol_ops {
    /* At boot, before the configuration is checked: announce the node
     * (optional); HAAC_ERANGE if the protocol cannot run on this node. */
    haac_err_t (*boot)(drive_t *d);
    /* drive_init is done: IDLE, or FAULT(Config). */
    void (*start)(drive_t *d);
    /* A received frame (its DLC checked). */
    void (*on_frame)(drive_t *d, const hal_can_frame_t *f);
    /* One tick, after the core's checks (watchdog kick, CAN health), before
     * the trace's. */
    void (*on_tick)(drive_t *d);
    /* Torque out (NULL: zero); r: a control step's result, else NULL
     * (optional: CANopen's goes at the SYNC from the dictionary). */
    void (*output)(drive_t *d, const int32_t *torque_q16, const ctrl_result_t *r, uint32_t flags);
    /* FAULT entered (state, code and detail set): zero torque, the report. */
    void (*on_fault)(drive_t *d);
    /* FAULT -> IDLE by drive_clear_fault (optional). */
    void (*on_fault_cleared)(drive_t *d);
    /* The node-ID in force (optional: else the one drive_init chose). */
    uint8_t (*node_id)(const drive_t *d);
    /* The heartbeat frame now into f; returns its period in ms. */
    uint32_t (*heartbeat_frame)(const drive_t *d, hal_can_frame_t *f);
    /* IDLE -> RUN by drive_enable, the limits and the sensor sets reset,
     * before the state changes (optional). */
    void (*on_enable)(drive_t *d);
    /* The heartbeat went out ago_us ago from elsewhere (an erase's loop):
     * the producer's period counts from it. */
    void (*heartbeat_sent)(drive_t *d, uint32_t ago_us);
    /* How long ago the producer's last heartbeat went out, in us. */
    uint32_t (*heartbeat_age_us)(const drive_t *d);
} drive_protocol_ops_t;

extern const drive_protocol_ops_t drive_dbc_ops;
#if HAAC_CANOPEN
extern const drive_protocol_ops_t drive_canopen_ops;
#endif

/* drive_store's sets: store.h's STORE_SET_* (checked in drive.c). */
#define DRIVE_STORE_ALL 3u

/* Send a frame, counted (tx_frames / tx_dropped; an I/O error faults the
 * drive at the next tick). */
haac_err_t drive_send(drive_t *d, const hal_can_frame_t *f);

/* IDLE -> RUN: configure the controller, k = 0, the power stage on.
 * HAAC_OK (also when already running), HAAC_ESTATE (not IDLE), or the
 * configuration's error (the drive stays IDLE). */
haac_err_t drive_enable(drive_t *d);

/* RUN -> IDLE with a zero torque; nothing in the other states. */
void drive_disable(drive_t *d);

/* FAULT -> IDLE; HAAC_ESTATE for FAULT(Config) and outside FAULT (IDLE: HAAC_OK). */
haac_err_t drive_clear_fault(drive_t *d);

/*
 * A complete sensor set, gap periods after the last one (1 without loss):
 * the DBC's range and the configured limits (rx_bad_range), the gap against
 * the communication timeout and the plausibility rules (faults), then the
 * drive's newest set. Returns 1 if a step may use it.
 */
int drive_take_set(drive_t *d, const ctrl_sample_t *s, uint32_t gap);

/* 1 if a joint's position and velocity are within the DBC's range and the
 * configured limits. */
int drive_sensor_in_range(const drive_t *d, int32_t q_q16, int32_t qdot_q16);

/* drive_take_set without the range check (the caller did it per joint). */
int drive_accept_set(drive_t *d, const ctrl_sample_t *s, uint32_t gap);

/* The tick's communication watchdog in RUN: a tick without a sensor set
 * counted; the limit reached latches FAULT(CommTimeout). */
void drive_comm_watch(drive_t *d);

/* The control step at d->k on the newest set; the torque goes out through
 * the protocol. 1 if it ran, 0 if it failed (the drive is then in FAULT).
 * k is not advanced (the protocol's time does that). */
int drive_step(drive_t *d);

/* Put torque_q16 out through the protocol (not a control step: CST). */
void drive_output(drive_t *d, const int32_t *torque_q16, uint32_t flags);

/* Parameters as the DBC's ParamSet, TrajSet and SelectController do them
 * (the same states and checks). drive_set_traj's *shown (may be NULL): the
 * value TrajSet's Ack reports. */
haac_err_t drive_set_param(drive_t *d, uint32_t id, uint32_t index, float value);
haac_err_t drive_set_traj(drive_t *d, uint32_t joint, uint32_t field, float value, float *shown);
float drive_get_traj(const drive_t *d, uint32_t joint, uint32_t field);
haac_err_t drive_select(drive_t *d, uint32_t kind, uint32_t preset);
haac_err_t drive_set_kind(drive_t *d, uint32_t kind);

/* Store (restore != 0: restore the defaults of) the given sets of stored
 * objects (STORE_SET_*). HAAC_ESTATE in RUN, HAAC_EUNSUPPORTED without
 * non-volatile memory, else store_save's result. */
haac_err_t drive_store(drive_t *d, uint8_t sets, int restore);

/* NMT reset node: the drive as after power-on (drive_init with the port's
 * configuration and HAL: the stored parameters, the node), at the next tick. */
void drive_reset(drive_t *d);

/* The telemetry's values of the drive's state (haac_telemetry.toml's
 * drive.* fields) as the step's telemetry frames carry them. */
void drive_telem_fields(const drive_t *d, haac_telem_drive_t *drv);

/* Joints of the configured model. */
uint8_t drive_joints(const drive_t *d);

/* The numeric backend (Heartbeat.Numeric, 0x2010 sub 3): 1 q16, 0 otherwise. */
uint8_t drive_numeric(const drive_t *d);

/* ---- what a protocol reads of the core, and counts in it ---- */

/* The configuration in force (read only: the setters above change it). */
static inline const drive_config_t *drive_cfg(const drive_t *d) { return &d->cfg; }
static inline drive_fault_t drive_fault_code(const drive_t *d) { return d->fault; }
static inline int32_t drive_fault_detail(const drive_t *d) { return d->fault_detail; }
static inline uint32_t drive_steps(const drive_t *d) { return d->stats.steps; }
/* The newest complete sensor set (the one the last step used). */
static inline const ctrl_sample_t *drive_sample(const drive_t *d) { return &d->sample; }
/* The period the tick runs at. */
static inline uint32_t drive_tick_period_us(const drive_t *d) { return d->tick_period_us; }
/* The trajectory step of the next control step. */
static inline uint32_t drive_k(const drive_t *d) { return d->k; }
/* The trajectory's time: periods passed without a step at d->k. */
static inline void drive_advance(drive_t *d, uint32_t periods) { d->k += periods; }
/* A step without the controller (CST's torque): counted as a step. */
static inline void drive_count_step(drive_t *d) { d->stats.steps++; }
/* A period in RUN without a new complete sensor set. */
static inline void drive_count_sensor_late(drive_t *d) { d->stats.sensor_late++; }
/* A frame that was not the drive's (another node's). */
static inline void drive_count_rx_ignored(drive_t *d) { d->stats.rx_ignored++; }
/* The counters (read only: the counting functions count). */
static inline const drive_stats_t *drive_counters(const drive_t *d) { return &d->stats; }
/* Frames refused: an identifier the drive does not take, a bad length or
 * payload, a stale or duplicate sequence number, a command refused. */
static inline void drive_count_rx_unknown_id(drive_t *d) { d->stats.rx_unknown_id++; }
static inline void drive_count_rx_bad_dlc(drive_t *d) { d->stats.rx_bad_dlc++; }
static inline void drive_count_rx_stale_seq(drive_t *d) { d->stats.rx_stale_seq++; }
static inline void drive_count_rx_duplicate(drive_t *d) { d->stats.rx_duplicate++; }
static inline void drive_count_rx_rejected(drive_t *d) { d->stats.rx_rejected++; }
/* A Torque frame the HAL did not take. */
static inline void drive_count_tx_torque_dropped(drive_t *d) { d->stats.tx_torque_dropped++; }
/* The HAL (read only: the devices' pointers are the port's). */
static inline const drive_hal_t *drive_hal(const drive_t *d) { return &d->hal; }
/* The port's firmware update (NULL: none). */
static inline const drive_update_ops_t *drive_update_ops(const drive_t *d) { return d->hal.update; }
/* The accelerometer's sampler (the consumer side: batches, counters). */
static inline sampler_t *drive_sampler(drive_t *d) { return &d->sampler; }
/* Ticks since drive_init, and per heartbeat period (0: none). */
static inline uint32_t drive_ticks(const drive_t *d) { return d->ticks; }
static inline uint32_t drive_heartbeat_ticks(const drive_t *d) { return d->hb_every; }
/* Frames the CAN port had not sent yet when this tick began. */
static inline uint32_t drive_tx_backlog(const drive_t *d) { return d->tx_backlog; }
/* A complete set came that no step used yet. */
static inline int drive_set_fresh(const drive_t *d) { return d->fresh; }
/* The newest set's sequence number (the telemetry's and the trace's tag),
 * and whether there is one since the drive was enabled. */
static inline uint8_t drive_last_seq(const drive_t *d) { return d->last_seq; }
static inline void drive_set_last_seq(drive_t *d, uint8_t seq) { d->last_seq = seq; }
static inline int drive_has_last(const drive_t *d) { return d->have_last; }
/* DBC identifiers on d's node: node 1's + this (drive_can_id). */
static inline uint32_t drive_id_offset(const drive_t *d) { return d->id_offset; }
/* 1 if the HAL has non-volatile memory (the store). */
static inline int drive_has_nvm(const drive_t *d)
{
#if HAAC_CANOPEN
    return d->hal.nvm != NULL;
#else
    (void)d;
    return 0;
#endif
}

/* The supervision (0x2007): sub 1 comm_timeout_periods, 2
 * comm_timeout_wall_periods, 3 sensor_jump_rad_q16, else sensor_frozen_sets.
 * HAAC_ESTATE in RUN. */
haac_err_t drive_set_supervision(drive_t *d, uint8_t sub, uint32_t value);

#if HAAC_CANOPEN
/* The stored objects of sets from the newest record again (nothing without
 * one): NMT reset communication. */
void drive_store_reload(drive_t *d, uint8_t sets);

/* The stored record as a whole (0x2006): its size (0: none), a read, and a
 * record coming in (begin: HAAC_EUNSUPPORTED without NVM, HAAC_ESTATE in
 * RUN; then store_import_*'s results). */
uint32_t drive_record_size(const drive_t *d);
haac_err_t drive_record_read(drive_t *d, uint32_t offset, uint8_t *buf, uint32_t len);
haac_err_t drive_record_begin(drive_t *d, uint32_t size);
haac_err_t drive_record_write(drive_t *d, uint32_t offset, const uint8_t *buf, uint32_t len);
haac_err_t drive_record_end(drive_t *d, int complete);
#endif

#endif /* HAAC_DRIVE_INT_H */
