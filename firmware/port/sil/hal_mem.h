/*
 * hal_mem.h - the HAL in memory: the instances of the contracts in
 * firmware/hal/ for a drive whose bus, time and sensor are a program's
 * (the SIL library, sil.c; the drive's unit tests and the SYNC bench).
 * The bus is a queue of sent frames in an array the caller owns, time
 * advances one period per hal_mem_tick(), accelerometer samples are pushed
 * in. No errors, no overruns; no watchdog and no NVM (the drive gets NULL).
 */
#ifndef HAAC_HAL_MEM_H
#define HAAC_HAL_MEM_H

#include <stdint.h>
#include "hal_accel.h"
#include "hal_can.h"
#include "hal_power.h"
#include "hal_tick.h"
#include "hal_wdg.h"

/* Sent frames, oldest first: q[tail % len] .. q[(head - 1) % len]. A full
 * queue refuses the frame (HAAC_EOVERFLOW). */
struct hal_can {
    hal_can_frame_t *q;
    uint32_t len;
    uint32_t head; /* frames queued since init */
    uint32_t tail; /* frames taken since init */
};

struct hal_tick {
    uint64_t now_us;
    uint32_t period_us; /* 0: stopped */
};

struct hal_accel {
    hal_accel_sample_t pending;
    uint8_t have;
    uint8_t running;
};

struct hal_power {
    int on;
};

/* An empty transmit queue on the caller's array q of len frames. */
void hal_mem_can_init(hal_can_t *can, hal_can_frame_t *q, uint32_t len);

/* Take the oldest sent frame: 1 and *f, or 0 when none is left. */
int hal_mem_can_pop(hal_can_t *can, hal_can_frame_t *f);

/* One period of simulated time. */
void hal_mem_tick(hal_tick_t *t);

/* A sample of the sensor: 1 when it is sampling (the sample is taken, the
 * caller raises data-ready), else 0. */
int hal_mem_accel_push(hal_accel_t *a, const hal_accel_sample_t *s);

#endif /* HAAC_HAL_MEM_H */
