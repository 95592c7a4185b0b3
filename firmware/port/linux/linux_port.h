/*
 * linux_port.h - the HAL instances of the Linux port (one process = one drive).
 * Only this port includes OS headers (<linux/can.h>, timerfd, signals).
 */
#ifndef HAAC_LINUX_PORT_H
#define HAAC_LINUX_PORT_H

#include <stdint.h>
#include "hal_can.h"
#include "hal_tick.h"
#include "hal_accel.h"
#include "hal_wdg.h"
#include "hal_power.h"

struct hal_can {
    int fd;              /* raw AF_CAN socket bound to one interface */
    uint32_t tx_full;    /* sends refused with ENOBUFS/EAGAIN        */
    uint32_t tx_errors;  /* other send errors                        */
    uint32_t rx_errors;
    uint32_t rx_overflows; /* dropped by the kernel from the full receive queue (SO_RXQ_OVFL) */
};

struct hal_tick {
    int fd;              /* timerfd, CLOCK_MONOTONIC */
    uint32_t period_us;
    uint32_t overruns;   /* expirations beyond the first per read */
    uint32_t longest;    /* most expirations in one read: the loop's longest stall, in periods */
};

/* The virtual accelerometer: samples arrive from the plant in AccelIn frames;
 * each one is a data-ready event. */
struct hal_accel {
    hal_accel_sample_t pending;
    int have;
    int running;
};

struct hal_wdg {
    uint32_t timeout_ms;
    int started;
};

/* No power stage behind a process: the state is kept (and logged with -v). */
struct hal_power {
    int on;
    int verbose;
};

/* Open a raw CAN socket bound to ifname. HAAC_OK or HAAC_EIO (message on
 * stderr names the interface and the reason). */
haac_err_t linux_can_open(hal_can_t *can, const char *ifname);
void linux_can_close(hal_can_t *can);
/* Have the kernel drop the standard data frames of these n identifiers
 * (other drives' on a shared bus, as an MCU's acceptance filters do);
 * every other frame still arrives. HAAC_OK, HAAC_EINVAL (n > LINUX_CAN_DROP_MAX),
 * HAAC_EIO (the socket refused the filters). */
#define LINUX_CAN_DROP_MAX 256u
haac_err_t linux_can_drop_ids(hal_can_t *can, const uint32_t *ids, uint32_t n);
/* Have the kernel pass only the standard data frames of these n identifiers
 * (a CANopen node's, as an MCU's acceptance filters do). HAAC_OK, HAAC_EINVAL
 * (n > LINUX_CAN_ACCEPT_MAX), HAAC_EIO (the socket refused the filters). */
#define LINUX_CAN_ACCEPT_MAX 32u
haac_err_t linux_can_accept_ids(hal_can_t *can, const uint32_t *ids, uint32_t n);

haac_err_t linux_tick_open(hal_tick_t *t);
/* Expirations since the last call (0 if none), for the event loop. */
uint64_t linux_tick_expirations(hal_tick_t *t);
void linux_tick_close(hal_tick_t *t);

#endif /* HAAC_LINUX_PORT_H */
