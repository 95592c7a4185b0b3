/*
 * power.c - EN_GATE (PB12), the gate driver's enable: low = power stage off.
 * Driven low first thing at boot; the pull-down keeps it low while the pin
 * is still an input.
 */
#include "stm32f4_regs.h"
#include "board.h"
#include "port_power.h"

void port_outputs_init(void)
{
    reg_set(RCC_AHB1ENR, RCC_AHB1ENR_GPIOBEN);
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
