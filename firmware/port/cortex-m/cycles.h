/*
 * cycles.h - the cycle counter for step timing: SysTick free-running at
 * HCLK, 24 bits, interrupt off (cycles.c).
 */
#ifndef HAAC_PORT_CYCLES_H
#define HAAC_PORT_CYCLES_H

#include <stdint.h>
#include "cortex_m.h"

void port_cycles_init(void);

static inline uint32_t port_cycles_now(void)
{
    return reg_read(SYSTICK_CVR); /* counts down */
}

static inline uint32_t port_cycles_between(uint32_t start, uint32_t end)
{
    return (start - end) & 0x00FFFFFFu;
}

#endif /* HAAC_PORT_CYCLES_H */
