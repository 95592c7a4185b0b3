/*
 * hal_can.h - contract of the CAN controller (classic CAN 2.0, 11-bit ids).
 *
 * Implemented by each port (port/linux: raw AF_CAN socket; port/stm32f4:
 * bxCAN; port/sil: in-memory queues for the host simulator). The instance
 * type hal_can_t is defined by the port; the application only holds a
 * pointer to it. Neither function blocks.
 */
#ifndef HAAC_HAL_CAN_H
#define HAAC_HAL_CAN_H

#include <stdint.h>
#include "haac_err.h"

#define HAL_CAN_MAX_DLC 8u
#define HAL_CAN_STD_ID_MAX 0x7FFu

typedef struct {
    uint32_t id;  /* 11-bit standard identifier */
    uint8_t dlc;  /* 0..8 */
    uint8_t data[HAL_CAN_MAX_DLC];
} hal_can_frame_t;

typedef struct hal_can hal_can_t;

/*
 * Queue f for transmission.
 *   HAAC_OK        queued (or sent)
 *   HAAC_EINVAL    NULL, id > 0x7FF or dlc > 8
 *   HAAC_EOVERFLOW transmit queue full, frame dropped (counted by the port)
 *   HAAC_EIO       controller error (bus-off, socket error)
 */
haac_err_t hal_can_send(hal_can_t *can, const hal_can_frame_t *f);

/*
 * Take the oldest received frame.
 *   HAAC_OK      *f holds a frame
 *   HAAC_EAGAIN  nothing received
 *   HAAC_EIO     controller error
 *   HAAC_EINVAL  NULL argument
 * Ports that receive in an interrupt fill an SPSC queue there and hand the
 * frames out here, in the context that runs the application.
 */
haac_err_t hal_can_recv(hal_can_t *can, hal_can_frame_t *f);

#endif /* HAAC_HAL_CAN_H */
