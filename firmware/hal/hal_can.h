/*
 * hal_can.h - contract of the CAN controller (classic CAN 2.0, 11-bit ids).
 *
 * Implemented by each port or driver (port/linux: raw AF_CAN socket;
 * drivers/stm32/bxcan.c; port/sil: in-memory queues for the host simulator). The instance
 * type hal_can_t is defined by the port; the application only holds a
 * pointer to it. No function blocks.
 *
 * Transmit order: frames of one identifier go out in the order they were
 * queued. Between identifiers, a port whose controller arbitrates its own
 * queue (bxCAN) sends the lowest identifier first, so a frame queued later
 * can overtake one of lower priority (the Torque frame overtakes the
 * telemetry queued before it); a host port (SocketCAN, SIL) may keep the
 * order queued. A port with a bounded queue that is full drops its
 * lowest-priority frame to take a more important one; frames it accepted
 * and dropped it counts (hal_can_health).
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
 *   HAAC_EOVERFLOW f itself was dropped: the transmit queue is full of
 *                  frames at least as important (counted by the port)
 *   HAAC_EIO       controller error (bus-off, not on the bus, socket error)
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

/* Fault confinement state of the controller (ISO 11898-1). */
typedef enum {
    HAL_CAN_ERROR_ACTIVE = 0,
    HAL_CAN_ERROR_PASSIVE = 1,
    HAL_CAN_BUS_OFF = 2,
    HAL_CAN_OFF = 3 /* not on the bus: not initialised, or kept off */
} hal_can_state_t;

/* The controller's health. Counters count since initialisation and wrap
 * at 2^32; a port without the information reports 0 (SocketCAN on vcan:
 * no error counters). */
typedef struct {
    hal_can_state_t state;
    uint8_t tec;                   /* transmit error counter (255 in bus-off) */
    uint8_t rec;                   /* receive error counter                   */
    uint32_t error_passive_events; /* entries into error passive              */
    uint32_t bus_off_events;       /* entries into bus-off                    */
    uint32_t tx_dropped;           /* frames accepted (HAAC_OK) that never went out: displaced from a
                                      full queue, aborted at bus-off (refused sends are the
                                      caller's to count) */
    uint32_t rx_dropped;           /* frames received, lost before recv       */
    uint32_t tx_queued;            /* frames accepted (HAAC_OK) not on the bus yet: queued or in a
                                      mailbox (0 where the port cannot tell: SocketCAN, SIL) */
} hal_can_health_t;

/* Fill *out (can, out non-NULL). Callable from the application's context. */
void hal_can_health(hal_can_t *can, hal_can_health_t *out);

#endif /* HAAC_HAL_CAN_H */
