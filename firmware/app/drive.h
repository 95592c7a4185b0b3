/*
 * drive.h - the joint-drive application: state machine, control scheduling,
 * communication watchdog, frame validation, telemetry, accelerometer batches.
 *
 * Platform-free: it talks to hardware only through the HAL contracts
 * (hal_can.h, hal_tick.h, hal_accel.h, hal_wdg.h) and is driven by its port
 * through three entry points:
 *
 *   drive_on_frame(d, f)    every received CAN frame
 *   drive_on_tick(d)        once per control period (timer)
 *   drive_on_accel_ready(d) accelerometer data-ready (may be an interrupt)
 *
 * drive_on_frame and drive_on_tick run in one context (they are not
 * re-entrant with each other); drive_on_accel_ready may preempt them: it
 * only touches the sampler's producer side.
 *
 * State machine (docs/design.md):
 *   BOOT --configuration ok--> IDLE --Enable--> RUN --Disable--> IDLE
 *   BOOT --configuration bad--> FAULT(Config)
 *   RUN --comm timeout / control error / CAN error or bus-off--> FAULT (zero torque, latched)
 *   FAULT --ClearFault--> IDLE
 * Only an explicit Enable leaves IDLE; nothing restarts by itself. The power
 * stage (hal_power.h) is on exactly while the state is RUN.
 */
#ifndef HAAC_DRIVE_H
#define HAAC_DRIVE_H

#include <stdint.h>
#include "haac_err.h"
#include "hal_can.h"
#include "hal_tick.h"
#include "hal_accel.h"
#include "hal_wdg.h"
#include "hal_power.h"
#include "ctrl_backend.h"
#include "sampler.h"
#include "drive_trace.h"
#include "drive_dbc.h"
#include "haac_config.h"
#if HAAC_CANOPEN
#include "hal_nvm.h"
#include "drive_canopen.h"
#include "store.h"
#endif

typedef enum { DRIVE_BOOT = 0, DRIVE_IDLE = 1, DRIVE_RUN = 2, DRIVE_FAULT = 3 } drive_state_t;

/* Fault codes (value table of DriveFault.FaultCode). */
typedef enum {
    DRIVE_FAULT_NONE = 0,
    DRIVE_FAULT_COMM_TIMEOUT = 1,  /* no valid sensor set for comm_timeout_periods */
    DRIVE_FAULT_CONTROL = 2,       /* the control step failed                     */
    DRIVE_FAULT_SENSOR_JUMP = 3,   /* position step beyond the plausible motion   */
    DRIVE_FAULT_SENSOR_FROZEN = 4, /* sensor values repeated while moving         */
    DRIVE_FAULT_CAN_TX = 5,        /* transmit path reported an I/O error, or bus-off */
    DRIVE_FAULT_CONFIG = 6,        /* the configuration was rejected at boot      */
    DRIVE_FAULT_HARD = 7,          /* CPU fault (recorded by the MCU port)        */
    DRIVE_FAULT_WATCHDOG = 8,      /* reset by the hardware watchdog              */
    DRIVE_FAULT_MASTER_LOST = 9    /* CANopen: the master's heartbeat lost, or NMT
                                      left operational, while enabled (0x6007)  */
} drive_fault_t;

/* The protocol on the bus (object 0x2001; STORED: what the store holds,
 * else the DBC protocol). */
typedef enum {
    DRIVE_PROTOCOL_DBC = 0,     /* firmware/proto/haac.dbc                   */
    DRIVE_PROTOCOL_CANOPEN = 1, /* CiA 301 + CiA 402 (docs/canopen.md)       */
    DRIVE_PROTOCOL_STORED = 2
} drive_protocol_t;

/* When a control step runs. */
typedef enum {
    DRIVE_SYNC_TICK = 0,  /* realtime: every tick, on the newest sensor set    */
    DRIVE_SYNC_SENSOR = 1 /* lockstep: when the sensor set of a new sequence
                             number is complete                               */
} drive_sync_t;

struct drive;

/* 0x1F51 commands (CiA 302-3; confirm as Zephyr numbers it) */
#define DRIVE_PROGRAM_STOP 0u
#define DRIVE_PROGRAM_START 1u
#define DRIVE_PROGRAM_CLEAR 3u
#define DRIVE_PROGRAM_CONFIRM 0x80u

/* What the update module reports over CANopen. */
typedef struct drive_update_info {
    uint32_t version;      /* the running image's (0: no header)                 */
    uint32_t ident;        /* 0x1F56: SHA-256 prefix, little-endian               */
    uint32_t flash_status; /* 0x1F57                                              */
    uint8_t slot;          /* running slot (BOOT_NONE: none)                      */
    uint8_t trial;
    uint8_t reason;        /* boot_reason_t                                       */
} drive_update_info_t;

/* A port's firmware update (firmware/app/update.h), reached through these
 * so that a build without it links nothing of it. */
typedef struct drive_update_ops {
    /* 1 if f is an update frame (handled), else 0 */
    int (*on_frame)(void *ctx, struct drive *d, const hal_can_frame_t *f);
    /* 1 while an image is being received or checked: no Enable */
    int (*busy)(void *ctx);
    /* CiA 302-3 (drive_canopen.c): 0x1F51 written (DRIVE_PROGRAM_*) */
    haac_err_t (*control)(void *ctx, struct drive *d, uint8_t command);
    /* 0x1F50 downloaded: begin (size or UINT32_MAX unknown), the bytes in
     * order, end (complete 0: the transfer was aborted) */
    haac_err_t (*program_begin)(void *ctx, struct drive *d, uint32_t size);
    haac_err_t (*program_write)(void *ctx, uint32_t offset, const uint8_t *buf, uint32_t len);
    haac_err_t (*program_end)(void *ctx, int complete);
    /* 0x1F56, 0x1F57, 0x2008 */
    void (*info)(void *ctx, struct drive_update_info *out);
    void *ctx;
} drive_update_ops_t;

typedef struct {
    hal_can_t *can;
    hal_tick_t *tick;
    hal_accel_t *accel; /* may be NULL: no vibration sampling */
    hal_wdg_t *wdg;     /* may be NULL: no hardware watchdog   */
    hal_power_t *power; /* may be NULL: no power stage         */
    trace_pm_t *pm;     /* may be NULL: no post-mortem record (memory
                           that survives a reset, docs/trace.md) */
#if HAAC_CANOPEN
    hal_nvm_t *nvm;     /* may be NULL: no stored parameters   */
#endif
    const drive_update_ops_t *update; /* may be NULL: no update over the bus */
} drive_hal_t;

typedef struct {
    const ctrl_backend_t *backend; /* numeric backend of the control core     */
    ctrl_params_t params;          /* controller, model, gains, period        */
    traj_params_t traj;            /* desired trajectory                      */
    drive_sync_t sync;
    uint32_t comm_timeout_periods; /* periods without a valid sensor set -> fault:
                                      ticks of the timer, and in sensor sync also
                                      gaps in the sequence numbers              */
    uint32_t comm_timeout_wall_periods; /* sensor sync: tick limit if larger
                                           (slow lockstep hosts); 0 = the same */
    uint32_t heartbeat_period_ms;
    uint32_t accel_odr_hz;
    uint32_t wdg_timeout_ms;
    uint32_t sdo_timeout_ms;       /* CANopen: the SDO server's limit between
                                      frames; 0 = CO_SDO_TIMEOUT_US (1 s)       */
    uint32_t sensor_jump_rad_q16;  /* position off its own velocity's prediction
                                      by more than this (Q16.16 rad) -> fault; 0 off */
    uint32_t sensor_frozen_sets;   /* this many identical sets in a row with a
                                      non-zero velocity -> fault; 0 off           */
    drive_protocol_t protocol;     /* DRIVE_PROTOCOL_STORED unless the port says */
    uint8_t node_id;               /* 1..127; 0: the stored one, else 1          */
    const char *hardware;          /* the port's name (0x1009); may be NULL      */
    uint32_t serial;               /* serial number (0x1018 sub 4)               */
} drive_config_t;

/* Counters (all wrap at 2^32). */
typedef struct {
    uint32_t rx_frames;
    uint32_t rx_unknown_id;
    uint32_t rx_bad_dlc;
    uint32_t rx_bad_range;
    uint32_t rx_stale_seq;
    uint32_t rx_duplicate;
    uint32_t rx_rejected;   /* well-formed command refused (state, value) */
    uint32_t rx_ignored;    /* informational frames                        */
    uint32_t tx_frames;
    uint32_t tx_dropped;
    uint32_t tx_torque_dropped; /* Torque frames among them: steps the host did not hear */
    uint32_t steps;
    uint32_t sensor_late;   /* ticks in RUN without a new sensor set       */
    uint32_t faults;
} drive_stats_t;

/* Field names of drive_stats_t, in order (for logs and host tools). */
#define DRIVE_STAT_COUNT (sizeof(drive_stats_t) / sizeof(uint32_t))
extern const char *const drive_stat_names[DRIVE_STAT_COUNT];

/* Counter i of st (0 <= i < DRIVE_STAT_COUNT), 0 otherwise. */
uint32_t drive_stat(const drive_stats_t *st, uint32_t i);

typedef struct drive {
    drive_config_t cfg;
    drive_hal_t hal;
    drive_state_t state;
    drive_fault_t fault;
    int32_t fault_detail;
    ctrl_ctx_t ctx;
    sampler_t sampler;
    drive_stats_t stats;
    /* sensor sets */
    uint8_t last_seq;        /* the newest set's sequence number (DBC's) */
    uint8_t have_last;
    uint8_t fresh;           /* a complete set not yet used by a step */
    uint8_t tx_io_error;     /* the HAL reported EIO on a send          */
    uint32_t can_bus_offs;   /* bus-off entries already seen (hal_can_health) */
    uint32_t tx_backlog;     /* frames not sent yet when this tick began (hal_can_health) */
    ctrl_sample_t sample;    /* newest complete set                    */
    uint32_t frozen_sets;
    /* timing */
    uint32_t k;              /* trajectory step of the next control step */
    uint32_t ticks;
    uint32_t ticks_without_sensor;
    uint32_t hb_every;       /* ticks per heartbeat period             */
    uint32_t tick_period_us; /* period the tick runs at                */
    int32_t q_limit_q16;
    int32_t qdot_limit_q16;
    int32_t qddot_limit_q16;
    drive_protocol_t protocol; /* in force (DBC or CANOPEN)              */
    uint8_t node_id;           /* in force, 1..127                        */
    uint32_t id_offset;        /* DBC ids: node 1's + this (drive_can_id) */
    drive_trace_t trace;       /* the oscilloscope and the post-mortem record */
    const struct drive_protocol_ops *ops; /* the protocol in force (drive_int.h) */
    drive_dbc_t dbc;           /* the DBC protocol's state (drive_dbc.c)   */
#if HAAC_CANOPEN
    uint8_t reset_pending;     /* NMT reset node: drive_init at the next tick */
    drive_config_t boot_cfg;   /* the port's configuration (drive_init keeps it) */
    drive_canopen_t co;        /* the node (both protocols: the dictionary) */
    store_t store;
    store_import_t import;     /* a record coming in over 0x2006 */
#endif
} drive_t;

/* A configuration with the defaults of docs/protocol.md: HAAC, paper preset,
 * 2-link arm, 800 Hz, realtime sync, comm timeout 10 periods, heartbeat
 * 100 ms, accelerometer 800 Hz, watchdog 100 ms, sensor jump 0.1 rad,
 * frozen sensor 20 sets. */
void drive_config_default(drive_config_t *cfg, const ctrl_backend_t *backend);

/*
 * Initialise d (caller-owned): check the configuration, start the tick,
 * then the watchdog (so that a rejected configuration cannot stop the
 * kicks), power stage off.
 *   HAAC_OK        state IDLE
 *   HAAC_EINVAL    NULL d/cfg/hal/backend/can/tick; d is not usable
 *   other          the configuration was rejected: state FAULT(Config); the
 *                  tick runs at DRIVE_SAFE_PERIOD_US, so the drive still
 *                  answers on the bus (heartbeat, DriveFault, commands) and
 *                  kicks the watchdog
 */
#define DRIVE_SAFE_PERIOD_US 10000u
haac_err_t drive_init(drive_t *d, const drive_config_t *cfg, const drive_hal_t *hal);

/* Handle one received frame. Invalid frames are counted and dropped. */
void drive_on_frame(drive_t *d, const hal_can_frame_t *f);

/* One control period. */
void drive_on_tick(drive_t *d);

/* The accelerometer signalled data-ready. */
void drive_on_accel_ready(drive_t *d);

/* What a port reports about its drive (status line, host tools), without
 * reading drive_t's fields. */
typedef struct {
    drive_state_t state;
    drive_fault_t fault;
    int32_t fault_detail;
    uint32_t ticks;
    drive_stats_t stats;
} drive_status_t;

/* The port is leaving: RUN -> IDLE with a zero torque put out (both
 * protocols; the DBC protocol's Ack is not sent). */
void drive_shutdown(drive_t *d);

/* The identifier of a DBC message (its node-1 HAAC_CAN_*_FRAME_ID) on
 * d's node: base + node * NodeIdStride (docs/protocol.md). */
uint32_t drive_can_id(const drive_t *d, uint32_t node1_id);

/* The heartbeat as d would send it now, in either protocol (an erase sends
 * it from RAM, docs/update.md); its producer period in ms, 0 for none. */
uint32_t drive_heartbeat_frame(const drive_t *d, hal_can_frame_t *f);

/* How long ago the drive's last heartbeat went out (an erase's keeper
 * sends the next one a period after it). */
uint32_t drive_heartbeat_age_us(const drive_t *d);

/* A heartbeat as drive_heartbeat_frame gave it went out ago_us ago (from
 * an erase's loop, which the tick did not run during): the next one comes
 * a producer period after it. With the tick's context excluded. */
void drive_heartbeat_sent(drive_t *d, uint32_t ago_us);

/* The protocol and the node-ID in force (drive_init chose them: the
 * configuration's, else the stored ones), for the port's receive filters. */
drive_protocol_t drive_protocol(const drive_t *d);
uint8_t drive_node_id(const drive_t *d);

/* Fill *out from d (both non-NULL). */
void drive_status(const drive_t *d, drive_status_t *out);

/* The state alone (drive_status's state). */
drive_state_t drive_state(const drive_t *d);

/* The stored bit rate in force (object 0x2005, kbit/s); 0 in a build
 * without CANopen. */
uint16_t drive_bit_rate_kbit(const drive_t *d);

/* Accelerometer samples lost because the sampler was full. */
uint32_t drive_accel_overruns(const drive_t *d);

/* A port's decoder refused a frame's value (counted as rx_bad_range). */
void drive_count_rx_bad_range(drive_t *d);

/* What a port reports about the parameter store. */
typedef struct {
    uint8_t has_nvm; /* the HAL has non-volatile memory                    */
    uint8_t valid;   /* a valid record was found                           */
    uint8_t copy;    /* its copy                                           */
    uint8_t source;  /* where the parameters came from (store_source_t)    */
    uint32_t seq;    /* its sequence number, 0 without a valid record      */
    uint8_t format;  /* the store's format version (HAAC_OD_STORE_FORMAT)  */
} drive_store_info_t;

/* Fill *out (all zero in a build without CANopen). */
void drive_store_info(const drive_t *d, drive_store_info_t *out);

/* 1 if the copy the next store writes may be erased now: a valid record,
 * not in RUN, no record coming in over 0x2006. */
int drive_store_preparable(const drive_t *d);

/* Erase that copy (store_prepare); HAAC_ESTATE unless drive_store_preparable,
 * HAAC_EUNSUPPORTED without non-volatile memory. */
haac_err_t drive_store_prepare(drive_t *d);

/* Put the outputs in the safe state: zero torque sent, FAULT latched with
 * code and detail (used by the application and by port fault handlers). */
void drive_fault(drive_t *d, drive_fault_t code, int32_t detail);

#endif /* HAAC_DRIVE_H */
