/*
 * hal_tick.h - contract of the time base and the control-period tick.
 *
 * The port calls drive_on_tick() (app/drive.h) once per period after
 * hal_tick_start(); on an MCU from the timer interrupt, on Linux from the
 * event loop (timerfd). The application never waits on time itself.
 */
#ifndef HAAC_HAL_TICK_H
#define HAAC_HAL_TICK_H

#include <stdint.h>
#include "haac_err.h"

typedef struct hal_tick hal_tick_t;

/*
 * Start (or restart) the periodic tick.
 *   HAAC_OK, HAAC_EINVAL (period outside 100..1000000 us),
 *   HAAC_EUNSUPPORTED (the timer cannot produce this period exactly)
 */
haac_err_t hal_tick_start(hal_tick_t *t, uint32_t period_us);

/* Stop the tick. Always succeeds. */
void hal_tick_stop(hal_tick_t *t);

/* Monotonic time since an arbitrary origin (microseconds, never wraps in
 * practice: 2^64 us). */
uint64_t hal_tick_now_us(hal_tick_t *t);

/* Control-period overruns since hal_tick_start: periods that ended while
 * the previous one was still being handled (the tick came late or was
 * lost). Wraps at 2^32. */
uint32_t hal_tick_overruns(hal_tick_t *t);

#endif /* HAAC_HAL_TICK_H */
