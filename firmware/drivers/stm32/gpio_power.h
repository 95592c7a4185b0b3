/*
 * gpio_power.h - the power stage of the board (power.c): EN_GATE, the gate
 * driver's enable (low = power stage off), as hal_power.h and as the safe
 * output of the fault handler.
 */
#ifndef HAAC_PORT_POWER_H
#define HAAC_PORT_POWER_H

#include "hal_power.h"

extern hal_power_t port_power; /* the application's hal_power.h instance */

/* Drive the enable pin as an output, low (called first in main). */
void port_outputs_init(void);

/* Outputs to the safe state: gate driver off. Callable from any context,
 * including a fault handler (touches one GPIO register). */
void port_outputs_safe(void);

#endif /* HAAC_PORT_POWER_H */
