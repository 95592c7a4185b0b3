/*
 * drive_dbc.h - the DBC protocol's own state (drive_dbc.c): the sensor set
 * being assembled, the streaming and accelerometer switches, the heartbeat's
 * tick count. The drive holds it (drive_t.dbc); only drive_dbc.c uses it.
 */
#ifndef HAAC_DRIVE_DBC_H
#define HAAC_DRIVE_DBC_H

#include <stdint.h>
#include "haac_config.h"

typedef struct {
    int32_t incoming_q[HAAC_MAX_JOINTS];    /* the set being assembled     */
    int32_t incoming_qdot[HAAC_MAX_JOINTS];
    uint8_t incoming_seq;
    uint8_t incoming_mask;                  /* joints of it received       */
    uint8_t joint_mask;                     /* the model's joints          */
    uint8_t streaming;                      /* StartStream: telemetry on   */
    uint8_t accel_on;                       /* StartAccel: batches on      */
    uint32_t hb_ticks;                      /* ticks since the heartbeat   */
    uint32_t telem_decimation;              /* a step's telemetry in this many */
    uint32_t telem_count;
} drive_dbc_t;

#endif /* HAAC_DRIVE_DBC_H */
