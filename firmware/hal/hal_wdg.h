/*
 * hal_wdg.h - contract of the independent (hardware) watchdog.
 * Once started it cannot be stopped; a missed kick resets the drive (MCU) or
 * ends the process with exit status 3 (Linux), which leaves the outputs off.
 */
#ifndef HAAC_HAL_WDG_H
#define HAAC_HAL_WDG_H

#include <stdint.h>
#include "haac_err.h"

typedef struct hal_wdg hal_wdg_t;

/* HAAC_OK, HAAC_EINVAL (timeout outside 1..10000 ms). */
haac_err_t hal_wdg_start(hal_wdg_t *w, uint32_t timeout_ms);

/* Restart the countdown. */
void hal_wdg_kick(hal_wdg_t *w);

#endif /* HAAC_HAL_WDG_H */
