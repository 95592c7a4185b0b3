/*
 * drive.h - the joint-drive application: state machine, control scheduling,
 * communication watchdog, frame validation, telemetry, accelerometer batches.
 *
 * Platform-free: it talks to hardware only through the HAL contracts
 * (hal/*.h) and is driven by its port through three entry points:
 *
 *   drive_on_frame(d, f)    every received CAN frame (in the application context)
 *   drive_on_tick(d)        once per control period (timer)
 *   drive_on_accel_ready(d) accelerometer data-ready (may be an interrupt)
 *
 * drive_on_frame and drive_on_tick must run in one context (they are not
 * re-entrant with each other); drive_on_accel_ready may preempt them: it only
 * touches the sampler's single-producer ring.
 *
 * State machine (docs/design.md):
 *   BOOT --init ok--> IDLE --enable--> RUN --disable--> IDLE
 *   any --fault--> FAULT (zero torque, latched) --clear fault--> IDLE
 * Only an explicit enable command leaves IDLE; nothing restarts by itself.
 */
#ifndef HAAC_DRIVE_H
#define HAAC_DRIVE_H

#include <stdint.h>
#include "haac_err.h"
#include "hal_can.h"
#include "hal_tick.h"
#include "hal_accel.h"
#include "hal_wdg.h"
#include "ctrl_backend.h"

typedef enum { DRIVE_BOOT = 0, DRIVE_IDLE = 1, DRIVE_RUN = 2, DRIVE_FAULT = 3 } drive_state_t;

/* When a control step runs. */
typedef enum {
    DRIVE_SYNC_TICK = 0,  /* realtime: every tick, on the latest sensor set   */
    DRIVE_SYNC_SENSOR = 1 /* lockstep: when the sensor set of the next
                             sequence number is complete                     */
} drive_sync_t;

typedef struct {
    hal_can_t *can;
    hal_tick_t *tick;
    hal_accel_t *accel; /* may be NULL: no vibration sampling */
    hal_wdg_t *wdg;     /* may be NULL: no hardware watchdog   */
} drive_hal_t;

typedef struct {
    const ctrl_backend_t *backend; /* numeric backend of the control core */
    ctrl_params_t params;          /* controller, model, gains, period    */
    traj_params_t traj;            /* desired trajectory                  */
    drive_sync_t sync;
    uint32_t comm_timeout_periods; /* watchdog: periods without a valid sensor set */
    uint32_t telem_decimation;     /* telemetry every N steps while streaming */
    uint32_t heartbeat_period_ms;
    uint32_t accel_odr_hz;
    uint32_t wdg_timeout_ms;
} drive_config_t;

/* A drive_config_t with the defaults of docs/protocol.md. */
void drive_config_default(drive_config_t *cfg, const ctrl_backend_t *backend);

#endif /* HAAC_DRIVE_H */
