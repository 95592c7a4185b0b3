/*
 * haac_telem.h - the telemetry the drive sends per streamed control step.
 *
 * Generated from firmware/proto/haac_telemetry.toml and firmware/proto/haac.dbc by
 * `make gen` (host/haac/proto/telemetry.py); do not edit.
 *
 * Every TelemDecimation steps the drive sends frame 0 .. HAAC_TELEM_FRAME_COUNT - 1,
 * in this order, before the step's Torque. Each signal comes from the step's
 * result (ctrl_result_t) or from the drive's state (haac_telem_drive_t).
 */
#ifndef HAAC_TELEM_H
#define HAAC_TELEM_H

#include <stdint.h>
#include "ctrl_backend.h"

/* Frames of one telemetry step, and the longest payload. */
#define HAAC_TELEM_FRAME_COUNT 5u
#define HAAC_TELEM_MAX_LENGTH 8u

/* The values taken from the drive's state, not from the step's result. */
typedef struct {
    uint8_t seq;
    uint8_t state;
    uint8_t fault_code;
    uint8_t controller;
    uint8_t numeric;
    uint16_t rx_bad_count;
} haac_telem_drive_t;

typedef struct {
    uint32_t frame_id;
    uint8_t length;
} haac_telem_frame_t;

/* The frames in send order: TelemS, TelemPhatA, TelemPhatB, TelemKappa2, TelemStatus. */
extern const haac_telem_frame_t haac_telem_frames[HAAC_TELEM_FRAME_COUNT];

/* Frame i's payload (haac_telem_frames[i].length bytes) into data from the step's
 * result r and the drive's fields drv. Returns the length, or 0 if i >= HAAC_TELEM_FRAME_COUNT. */
uint8_t haac_telem_pack(uint32_t i, const ctrl_result_t *r, const haac_telem_drive_t *drv, uint8_t *data);

/* Frame i's len-byte payload back into the fields of r and drv that it carries (the
 * others untouched). Returns 0, or -1 for a wrong index or length. */
int haac_telem_unpack(uint32_t i, const uint8_t *data, uint8_t len, ctrl_result_t *r, haac_telem_drive_t *drv);

#endif /* HAAC_TELEM_H */
