/*
 * proto.h - the drive protocol on top of the code generated from haac.dbc
 * (gen/haac_can.h, regenerated with `make gen`).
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

/* Ack.Cmd values for parameter replies (value table of Ack.Cmd, from the DBC). */
#define PROTO_ACK_PARAM_SET HAAC_CAN_ACK_CMD_PARAM_SET_CHOICE
#define PROTO_ACK_TRAJ_SET HAAC_CAN_ACK_CMD_TRAJ_SET_CHOICE
#define PROTO_ACK_PARAM_GET HAAC_CAN_ACK_CMD_PARAM_GET_CHOICE

/* Command.Cmd values (value table of Command.Cmd, from the DBC). */
typedef enum {
    PROTO_CMD_ENABLE = HAAC_CAN_COMMAND_CMD_ENABLE_CHOICE,
    PROTO_CMD_DISABLE = HAAC_CAN_COMMAND_CMD_DISABLE_CHOICE,
    PROTO_CMD_CLEAR_FAULT = HAAC_CAN_COMMAND_CMD_CLEAR_FAULT_CHOICE,
    PROTO_CMD_SELECT_CONTROLLER = HAAC_CAN_COMMAND_CMD_SELECT_CONTROLLER_CHOICE,
    PROTO_CMD_START_STREAM = HAAC_CAN_COMMAND_CMD_START_STREAM_CHOICE,
    PROTO_CMD_STOP_STREAM = HAAC_CAN_COMMAND_CMD_STOP_STREAM_CHOICE,
    PROTO_CMD_START_ACCEL = HAAC_CAN_COMMAND_CMD_START_ACCEL_CHOICE,
    PROTO_CMD_STOP_ACCEL = HAAC_CAN_COMMAND_CMD_STOP_ACCEL_CHOICE,
    PROTO_CMD_STORE = HAAC_CAN_COMMAND_CMD_STORE_CHOICE,
    PROTO_CMD_RESTORE_DEFAULTS = HAAC_CAN_COMMAND_CMD_RESTORE_DEFAULTS_CHOICE
} proto_cmd_t;

/* TrajSet.Field values (value table of TrajSet.Field, from the DBC): the sine
 * and ramp (1-5), the Fourier series' fundamental (6) and its coefficients
 * a_l (7..) and b_l (after them), l = 1..TRAJ_HARMONICS (traj_params.h), then
 * the torque excitation (17-20, excite.h). */
typedef enum {
    PROTO_TRAJ_AMP_RAD = HAAC_CAN_TRAJ_SET_FIELD_AMP_RAD_CHOICE,
    PROTO_TRAJ_FREQ_HZ = HAAC_CAN_TRAJ_SET_FIELD_FREQ_HZ_CHOICE,
    PROTO_TRAJ_PHASE_RAD = HAAC_CAN_TRAJ_SET_FIELD_PHASE_RAD_CHOICE,
    PROTO_TRAJ_OFFSET_RAD = HAAC_CAN_TRAJ_SET_FIELD_OFFSET_RAD_CHOICE,
    PROTO_TRAJ_RATE_RAD_S = HAAC_CAN_TRAJ_SET_FIELD_RATE_RAD_S_CHOICE,
    PROTO_TRAJ_FOURIER_HZ = HAAC_CAN_TRAJ_SET_FIELD_FOURIER_HZ_CHOICE,
    PROTO_TRAJ_FOURIER_A1 = HAAC_CAN_TRAJ_SET_FIELD_FOURIER_A1_CHOICE,
    PROTO_TRAJ_FOURIER_A2 = HAAC_CAN_TRAJ_SET_FIELD_FOURIER_A2_CHOICE,
    PROTO_TRAJ_FOURIER_A3 = HAAC_CAN_TRAJ_SET_FIELD_FOURIER_A3_CHOICE,
    PROTO_TRAJ_FOURIER_A4 = HAAC_CAN_TRAJ_SET_FIELD_FOURIER_A4_CHOICE,
    PROTO_TRAJ_FOURIER_A5 = HAAC_CAN_TRAJ_SET_FIELD_FOURIER_A5_CHOICE,
    PROTO_TRAJ_FOURIER_B1 = HAAC_CAN_TRAJ_SET_FIELD_FOURIER_B1_CHOICE,
    PROTO_TRAJ_FOURIER_B2 = HAAC_CAN_TRAJ_SET_FIELD_FOURIER_B2_CHOICE,
    PROTO_TRAJ_FOURIER_B3 = HAAC_CAN_TRAJ_SET_FIELD_FOURIER_B3_CHOICE,
    PROTO_TRAJ_FOURIER_B4 = HAAC_CAN_TRAJ_SET_FIELD_FOURIER_B4_CHOICE,
    PROTO_TRAJ_FOURIER_B5 = HAAC_CAN_TRAJ_SET_FIELD_FOURIER_B5_CHOICE,
    PROTO_TRAJ_EXC_AMP_NM = HAAC_CAN_TRAJ_SET_FIELD_EXC_AMP_NM_CHOICE,
    PROTO_TRAJ_EXC_PERIOD_STEPS = HAAC_CAN_TRAJ_SET_FIELD_EXC_PERIOD_STEPS_CHOICE,
    PROTO_TRAJ_EXC_LINE_LO = HAAC_CAN_TRAJ_SET_FIELD_EXC_LINE_LO_CHOICE,
    PROTO_TRAJ_EXC_LINE_HI = HAAC_CAN_TRAJ_SET_FIELD_EXC_LINE_HI_CHOICE
} proto_traj_field_t;
#define PROTO_TRAJ_FIELD_MAX 20u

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
