/*
 * iwdg.h - the independent watchdog (iwdg.c); the application sees
 * hal_wdg.h and starts it.
 */
#ifndef HAAC_PORT_WDG_H
#define HAAC_PORT_WDG_H

#include "haac_err.h"
#include "hal_wdg.h"
#include "rcc.h"

extern hal_wdg_t port_wdg;

/* Bind the watchdog to the running clocks (the bound of its update wait).
 * HAAC_OK, HAAC_EINVAL. */
haac_err_t port_wdg_init(hal_wdg_t *w, const port_clocks_t *clk);

#endif /* HAAC_PORT_WDG_H */
