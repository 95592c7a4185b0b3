/*
 * bxcan.h - the bxCAN driver's port-only face (can_bxcan.c): its
 * configuration, initialisation and counters. The application sees only
 * hal_can.h.
 */
#ifndef HAAC_PORT_CAN_H
#define HAAC_PORT_CAN_H

#include <stdint.h>
#include "haac_err.h"
#include "hal_can.h"
#include "rcc.h"

extern hal_can_t port_can; /* CAN1, the drive's bus */

typedef struct {
    uint16_t id;   /* 11-bit identifier to accept ...            */
    uint16_t mask; /* ... on the bits set here (0x7FF: exact id) */
} port_can_filter_t;

#define PORT_CAN_MAX_FILTERS 12u /* 6 of CAN1's 14 banks */

typedef struct {
    uint32_t bitrate_bps; /* 1000000 for the drive; 125 k..1 M */
    uint8_t n_filters;    /* 0..PORT_CAN_MAX_FILTERS; 0: nothing is
                             received until port_can_set_filters */
    port_can_filter_t filter[PORT_CAN_MAX_FILTERS];
} port_can_config_t;

/* The bit timing chosen from pclk1, and the oscillator tolerance it gives:
 * min(min(PS1, PS2) / (2 (13 NBT - PS2)), SJW / (20 NBT)) with NBT = 1 +
 * BS1 + BS2 time quanta (docs/mcu.md). */
typedef struct {
    uint32_t brp;                   /* prescaler, 1..1024 */
    uint32_t bs1;                   /* 1..16 tq */
    uint32_t bs2;                   /* 1..8 tq  */
    uint32_t sjw;                   /* 1..4 tq  */
    uint32_t sample_point_permille;
    uint32_t tolerance_ppm;         /* each node's clock may be off by this much */
} port_can_timing_t;

/* Controller set-up, filters, interrupts; the controller joins the bus.
 *   HAAC_OK
 *   HAAC_EINVAL       bad configuration
 *   HAAC_EUNSUPPORTED the bit rate is not reachable from pclk1, or the
 *                     running clock's accuracy (clk->accuracy_ppm) exceeds
 *                     the bit timing's tolerance: the controller stays off
 *                     the bus (in sleep mode), port_can_timing() says why
 *   HAAC_ETIMEOUT     the controller did not enter or leave initialisation
 *                     (no clock, or the bus held dominant): it is put back
 *                     into initialisation, off the bus
 * After an error the HAL functions return HAAC_EIO. */
haac_err_t port_can_init(hal_can_t *can, const port_clocks_t *clk, const port_can_config_t *cfg);

/* Replace the acceptance filters (n_filters 0..PORT_CAN_MAX_FILTERS) in
 * filter initialisation mode, the controller staying on the bus; frames
 * already received stay in the ring.
 *   HAAC_OK
 *   HAAC_EINVAL  bad list
 *   HAAC_EIO     the controller is not on the bus (port_can_init failed) */
haac_err_t port_can_set_filters(hal_can_t *can, const port_can_filter_t *filter, uint32_t n_filters);

/* The timing port_can_init computed (also when it refused the clock). */
void port_can_timing(const hal_can_t *can, port_can_timing_t *out);

/* Counters of the CAN driver, for the status report. */
typedef struct {
    uint32_t rx_frames;
    uint32_t rx_ring_overflow; /* dropped: software ring full    */
    uint32_t rx_fifo_overrun;  /* dropped: hardware FIFO overran */
    uint32_t tx_frames;        /* sent (mailbox completed)      */
    uint32_t tx_dropped;       /* accepted, never sent: displaced, aborted at bus-off */
    uint32_t bus_off_events;
    uint32_t esr;              /* last error status register     */
} port_can_stats_t;
void port_can_stats(const hal_can_t *can, port_can_stats_t *out);

#endif /* HAAC_PORT_CAN_H */
