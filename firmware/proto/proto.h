/*
 * proto.h - the drive protocol on top of the code generated from haac.dbc
 * (gen/haac_can.h, regenerated with `make proto`).
 *
 * Conventions shared by the application and the ports:
 *   - a frame is valid only with its exact DLC (the DBC length);
 *   - sensor sequence numbers are 8-bit and compared modulo 256: a frame is
 *     new when (seq - last) mod 256 is in 1..127;
 *   - Q16.16 wire values: SensorJx.Q raw = Q16.16 rad, SensorJx.Qdot raw =
 *     Q16.16 rad/s / 4 (2^-14 rad/s), Torque.TauX raw = Q16.16 N m / 256.
 */
#ifndef HAAC_PROTO_H
#define HAAC_PROTO_H

#include <stdint.h>
#include "haac_err.h"
#include "hal_can.h"
#include "hal_accel.h"
#include "gen/haac_can.h"

/* Ack.Cmd values for parameter replies (value table of Ack.Cmd). */
#define PROTO_ACK_PARAM_SET 241u
#define PROTO_ACK_TRAJ_SET 242u
#define PROTO_ACK_PARAM_GET 243u

/* Command.Cmd values (value table of Command.Cmd). */
typedef enum {
    PROTO_CMD_ENABLE = 1,
    PROTO_CMD_DISABLE = 2,
    PROTO_CMD_CLEAR_FAULT = 3,
    PROTO_CMD_SELECT_CONTROLLER = 4,
    PROTO_CMD_START_STREAM = 5,
    PROTO_CMD_STOP_STREAM = 6,
    PROTO_CMD_START_ACCEL = 7,
    PROTO_CMD_STOP_ACCEL = 8,
    PROTO_CMD_STORE = 9,
    PROTO_CMD_RESTORE_DEFAULTS = 10
} proto_cmd_t;

/* TrajSet.Field values: the sine and ramp (1-5), the Fourier series'
 * fundamental (6) and its coefficients a_l (7..) and b_l (after them),
 * l = 1..TRAJ_HARMONICS (traj_params.h). */
typedef enum {
    PROTO_TRAJ_AMP_RAD = 1,
    PROTO_TRAJ_FREQ_HZ = 2,
    PROTO_TRAJ_PHASE_RAD = 3,
    PROTO_TRAJ_OFFSET_RAD = 4,
    PROTO_TRAJ_RATE_RAD_S = 5,
    PROTO_TRAJ_FOURIER_HZ = 6,
    PROTO_TRAJ_FOURIER_A1 = 7,
    PROTO_TRAJ_FOURIER_A2 = 8,
    PROTO_TRAJ_FOURIER_A3 = 9,
    PROTO_TRAJ_FOURIER_A4 = 10,
    PROTO_TRAJ_FOURIER_A5 = 11,
    PROTO_TRAJ_FOURIER_B1 = 12,
    PROTO_TRAJ_FOURIER_B2 = 13,
    PROTO_TRAJ_FOURIER_B3 = 14,
    PROTO_TRAJ_FOURIER_B4 = 15,
    PROTO_TRAJ_FOURIER_B5 = 16
} proto_traj_field_t;
#define PROTO_TRAJ_FIELD_MAX 16u

/* 1 if seq is newer than last (modulo 256, within half the range). */
static inline int proto_seq_newer(uint8_t seq, uint8_t last)
{
    uint8_t d = (uint8_t)(seq - last);
    return d >= 1u && d <= 127u;
}

/* Torque raw (2^-8 N m, int24) from Q16.16 N m, rounded to nearest and
 * saturated to +-(2^23 - 1): never a sign flip in the 24-bit field. */
int32_t proto_torque_raw(int32_t torque_q16);

/* Decode an AccelIn frame into a sensor sample (ports with a virtual
 * accelerometer). HAAC_OK, HAAC_EPROTO (wrong id or DLC), HAAC_ERANGE. */
haac_err_t proto_accel_in_decode(const hal_can_frame_t *f, hal_accel_sample_t *s);

#endif /* HAAC_PROTO_H */
