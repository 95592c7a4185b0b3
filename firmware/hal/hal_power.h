/*
 * hal_power.h - contract of the power stage: the gate driver's enable.
 *
 * The application switches the power stage on when it enters RUN and off
 * whenever it leaves RUN (Disable, any FAULT); at boot it is off. Only the
 * MCU boards have one (drivers/stm32/gpio_power.c: the board's EN_GATE); the Linux and SIL ports keep a
 * flag, so the same application runs everywhere.
 */
#ifndef HAAC_HAL_POWER_H
#define HAAC_HAL_POWER_H

#include "haac_err.h"

typedef struct hal_power hal_power_t;

/* Power stage on (on != 0) or off. Switching off always succeeds and may
 * be called from any context. HAAC_OK; HAAC_EIO (the port refuses to
 * switch on, e.g. its safe state is latched). */
haac_err_t hal_power_set(hal_power_t *p, int on);

#endif /* HAAC_HAL_POWER_H */
