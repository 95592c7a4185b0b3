/*
 * rcc.h - the clock tree as reached at boot (clock.c), and the
 * bounded register wait every driver uses.
 */
#ifndef HAAC_PORT_CLOCK_H
#define HAAC_PORT_CLOCK_H

#include <stdint.h>
#include "haac_err.h"

typedef enum {
    PORT_CLK_PLL_HSE = 0, /* the design point: crystal + PLL                    */
    PORT_CLK_PLL_HSI = 1, /* crystal did not start: PLL from the 16 MHz HSI     */
    PORT_CLK_HSI = 2      /* PLL did not lock either: 16 MHz HSI, no PLL        */
} port_clk_source_t;

typedef struct {
    port_clk_source_t source;
    uint32_t sysclk_hz;
    uint32_t hclk_hz;
    uint32_t pclk1_hz;
    uint32_t pclk2_hz;
    uint32_t tim_apb1_hz; /* TIM2..5 kernel clock: pclk1, x2 if APB1 is divided */
    uint32_t accuracy_ppm; /* worst-case frequency error of the source (board.h) */
    uint32_t timeouts;    /* CLK_TO_* bits: which hardware waits expired      */
} port_clocks_t;

#define CLK_TO_HSE (1u << 0)
#define CLK_TO_PLL (1u << 1)
#define CLK_TO_SWITCH (1u << 2)
#define CLK_TO_FLASH (1u << 3)
#define CLK_TO_HSI (1u << 4)

/* Bring up the clock tree; never fails: every wait has a timeout and a
 * fallback, and *out says what was reached. Call first, with interrupts off. */
void port_clock_init(port_clocks_t *out);

/* The causes of the last reset from RCC_CSR, as PORT_RESET_* bits
 * (port/cortex-m/fault.h), and the chip's flags cleared (RMVF): once at boot. */
uint32_t port_reset_cause(void);

/* Spin until (register & mask) == want or `spins` reads pass. HAAC_OK or
 * HAAC_ETIMEOUT. */
haac_err_t port_wait_bits(uint32_t reg, uint32_t mask, uint32_t want, uint32_t spins);

/* A spin count of about `us` microseconds at hclk_hz (an upper bound of the
 * loop's speed: 1 iteration >= 4 cycles). */
uint32_t port_spins_us(const port_clocks_t *clk, uint32_t us);

#endif /* HAAC_PORT_CLOCK_H */
