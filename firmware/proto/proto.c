#include <stddef.h>
#include "proto.h"

/* Torque.TauX is int24: beyond +-(2^23 - 1) the packer would keep the low
 * 24 bits and flip the sign (INT32_MAX rounds to 2^23, which packs as
 * -2^23): saturate, symmetrically, like the Q16.16 torque itself. */
#define PROTO_TORQUE_RAW_MAX 8388607

int32_t proto_torque_raw(int32_t torque_q16)
{
    /* floor((x + 128) / 256) without overflow near INT32_MAX */
    int64_t v = ((int64_t)torque_q16 + 128) >> 8;
    if (v > PROTO_TORQUE_RAW_MAX) {
        v = PROTO_TORQUE_RAW_MAX;
    } else if (v < -PROTO_TORQUE_RAW_MAX) {
        v = -PROTO_TORQUE_RAW_MAX;
    }
    return (int32_t)v;
}

haac_err_t proto_accel_in_decode(const hal_can_frame_t *f, hal_accel_sample_t *s)
{
    struct haac_can_accel_in_t m;

    if (f == NULL || s == NULL || f->id != HAAC_CAN_ACCEL_IN_FRAME_ID ||
        f->dlc != HAAC_CAN_ACCEL_IN_LENGTH) {
        return HAAC_EPROTO;
    }
    if (haac_can_accel_in_unpack(&m, f->data, f->dlc) != 0) {
        return HAAC_EPROTO;
    }
    if (!haac_can_accel_in_accel_is_in_range(m.accel)) {
        return HAAC_ERANGE;
    }
    s->circ_ug = m.accel;
    s->seq = m.seq;
    return HAAC_OK;
}
