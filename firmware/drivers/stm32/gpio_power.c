/*
 * gpio_power.c - hal_power.h on the board's EN_GATE pin (board.h), the gate
 * driver's enable: low = power stage off. Driven low first thing at boot
 * (the pull-down keeps it low while the pin is still an input), by the fault
 * entry before anything else, and set by the application only while it is
 * in RUN.
 */
#include <stddef.h>
#include "stm32f4_regs.h"
#include "board.h"
#include "gpio_power.h"
#include "haac_config.h"

/* the board's literal forms for the fault entry's assembly (fault_entry.c)
 * against the register map */
HAAC_STATIC_ASSERT(GPIO_BSRR(BOARD_EN_GATE_PORT) == (uint32_t)BOARD_EN_GATE_BSRR_LIT, en_gate_bsrr);
HAAC_STATIC_ASSERT((1u << (BOARD_EN_GATE_PIN + 16u)) == (uint32_t)BOARD_EN_GATE_OFF_LIT, en_gate_off);

struct hal_power {
    uint8_t on;
};

hal_power_t port_power;

void port_outputs_init(void)
{
    reg_set(RCC_AHB1ENR, RCC_AHB1ENR_GPIOEN(BOARD_EN_GATE_PORT));
    (void)reg_read(RCC_AHB1ENR);
    port_outputs_safe();
    reg_modify(GPIO_MODER(BOARD_EN_GATE_PORT), 3u << (2u * BOARD_EN_GATE_PIN),
               GPIO_MODE_OUT << (2u * BOARD_EN_GATE_PIN));
    /* pull-down too, so the pin stays low if the output driver is ever off */
    reg_modify(GPIO_PUPDR(BOARD_EN_GATE_PORT), 3u << (2u * BOARD_EN_GATE_PIN), 2u << (2u * BOARD_EN_GATE_PIN));
}

void port_outputs_safe(void)
{
    reg_write(GPIO_BSRR(BOARD_EN_GATE_PORT), 1u << (BOARD_EN_GATE_PIN + 16u));
}

haac_err_t hal_power_set(hal_power_t *p, int on)
{
    if (on) {
        reg_write(GPIO_BSRR(BOARD_EN_GATE_PORT), 1u << BOARD_EN_GATE_PIN);
    } else {
        port_outputs_safe();
    }
    if (p != NULL) {
        p->on = on != 0;
    }
    return HAAC_OK;
}
