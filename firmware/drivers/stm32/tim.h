/*
 * tim.h - TIM2 (control tick) and TIM5 (time base) set-up (tick.c);
 * the application sees hal_tick.h.
 */
#ifndef HAAC_PORT_TICK_H
#define HAAC_PORT_TICK_H

#include <stdint.h>
#include "haac_err.h"
#include "hal_tick.h"
#include "rcc.h"

extern hal_tick_t port_tick;

/* Timer set-up (TIM2 tick, TIM5 time base). HAAC_OK, HAAC_EINVAL. */
haac_err_t port_tick_init(hal_tick_t *t, const port_clocks_t *clk);
/* Ticks delivered since hal_tick_start (wraps at 2^32). */
uint32_t port_tick_count(const hal_tick_t *t);

#endif /* HAAC_PORT_TICK_H */
