/*
 * port_can.h - the bxCAN driver's port-only face (can_bxcan.c): its
 * configuration, initialisation and counters. The application sees only
 * hal_can.h.
 */
#ifndef HAAC_PORT_CAN_H
#define HAAC_PORT_CAN_H

#include <stdint.h>
#include "haac_err.h"
#include "hal_can.h"
#include "port_clock.h"

extern hal_can_t port_can; /* CAN1, the drive's bus */

typedef struct {
    uint16_t id;   /* 11-bit identifier to accept ...            */
    uint16_t mask; /* ... on the bits set here (0x7FF: exact id) */
} port_can_filter_t;

#define PORT_CAN_MAX_FILTERS 8u

typedef struct {
    uint32_t bitrate_bps; /* 1000000 for the drive; 125 k..1 M */
    uint8_t n_filters;    /* 1..PORT_CAN_MAX_FILTERS           */
    port_can_filter_t filter[PORT_CAN_MAX_FILTERS];
} port_can_config_t;

/* Controller set-up, filters, interrupts. HAAC_OK; HAAC_EINVAL (bad
 * configuration); HAAC_EUNSUPPORTED (bit rate not reachable from pclk1);
 * HAAC_ETIMEOUT (the controller did not enter or leave initialisation: no
 * clock, or the bus is not idle). After an error the HAL functions return
 * HAAC_EIO. */
haac_err_t port_can_init(hal_can_t *can, const port_clocks_t *clk, const port_can_config_t *cfg);

/* Counters of the CAN driver, for the status report. */
typedef struct {
    uint32_t rx_frames;
    uint32_t rx_ring_overflow; /* dropped: software ring full    */
    uint32_t rx_fifo_overrun;  /* dropped: hardware FIFO overran */
    uint32_t tx_frames;
    uint32_t tx_dropped;       /* no free mailbox                */
    uint32_t bus_off_events;
    uint32_t esr;              /* last error status register     */
} port_can_stats_t;
void port_can_stats(const hal_can_t *can, port_can_stats_t *out);

#endif /* HAAC_PORT_CAN_H */
