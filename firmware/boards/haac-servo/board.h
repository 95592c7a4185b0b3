/*
 * board.h - the haac-servo board: its crystal, its clock choice and its
 * wiring. The board takes an STM32F405RG (target stm32f405-f32) or the
 * pin-compatible STM32F205RG (target stm32f205-q16); the chip's own limits
 * are in drivers/stm32/stm32_chip.h.
 *
 * Pins follow the common open servo-drive layout (docs/mcu.md); the drivers
 * take them from the BOARD_* pin facts below:
 *   USART1 console  PA9 TX, PA10 RX (AF7), 115200 8N1
 *   CAN1            PB8 RX, PB9 TX (AF9), 1 Mbit/s
 *   SPI1 accel      PA5 SCK, PA6 MISO, PA7 MOSI (AF5), PA4 chip select
 *   accel INT1      PC4 -> EXTI4 (data ready, active high)
 *   EN_GATE         PB12: gate-driver enable, high = power stage on
 */
#ifndef HAAC_BOARD_H
#define HAAC_BOARD_H

#include <stdint.h>
#include "stm32_chip.h"

/* External crystal. The clock code falls back to the internal 16 MHz HSI
 * oscillator when it does not start (docs/mcu.md, clock tree). */
#define BOARD_HSE_HZ 8000000u
#define BOARD_HSI_HZ 16000000u
/* Worst-case frequency error: the crystal's tolerance, temperature drift
 * and ageing (+-30, +-30, +-5 ppm/year over the drive's life: 100 ppm);
 * the HSI's over -40..105 C (datasheet: -8 % .. +4.5 %). */
#define BOARD_HSE_PPM 100u
#define BOARD_HSI_PPM 80000u

/* The clock choice per chip (rcc.c checks it against stm32_chip.h). */
#if STM32_CHIP == 405
#define BOARD_SYSCLK_HZ 168000000u
/* VCO input 2 MHz (M = source / 2 MHz, the manual's choice for the least
 * jitter), VCO 336 MHz, SYSCLK = VCO / 2, USB/SDIO = VCO / 7 = 48 MHz. */
#define BOARD_PLL_IN_HZ 2000000u
#define BOARD_PLLN 168u
#define BOARD_PLLQ 7u
#define BOARD_APB1_DIV 4u /* 42 MHz (max 42) */
#define BOARD_APB2_DIV 2u /* 84 MHz (max 84) */
#elif STM32_CHIP == 205
#define BOARD_SYSCLK_HZ 120000000u
/* VCO input 1 MHz (M = source / 1 MHz), VCO 240 MHz (120 MHz needs the
 * 1 MHz input on the F205), SYSCLK = VCO / 2, USB = VCO / 5 = 48 MHz. */
#define BOARD_PLL_IN_HZ 1000000u
#define BOARD_PLLN 240u
#define BOARD_PLLQ 5u
#define BOARD_APB1_DIV 4u /* 30 MHz (max 30) */
#define BOARD_APB2_DIV 2u /* 60 MHz (max 60) */
#endif

/* USART1 console (usart.c): TX and RX on one port, their alternate function */
#define BOARD_CONSOLE_PORT GPIOA_BASE
#define BOARD_CONSOLE_TX_PIN 9u
#define BOARD_CONSOLE_RX_PIN 10u
#define BOARD_CONSOLE_AF 7u

/* CAN1 (bxcan.c): RX and TX on one port */
#define BOARD_CAN_PORT GPIOB_BASE
#define BOARD_CAN_RX_PIN 8u
#define BOARD_CAN_TX_PIN 9u
#define BOARD_CAN_AF 9u

/* SPI1 to the ADXL345 (spi_adxl345.c): SCK, MISO, MOSI on one port; the chip
 * select, a GPIO output; INT1 (data ready) on EXTI line BOARD_ACCEL_INT_PIN,
 * 0..4 (the lines with an interrupt of their own), a plain number: it names
 * the line's handler (EXTI4_IRQHandler) */
#define BOARD_ACCEL_SPI_PORT GPIOA_BASE
#define BOARD_ACCEL_SCK_PIN 5u
#define BOARD_ACCEL_MISO_PIN 6u
#define BOARD_ACCEL_MOSI_PIN 7u
#define BOARD_ACCEL_SPI_AF 5u
#define BOARD_ACCEL_CS_PORT GPIOA_BASE
#define BOARD_ACCEL_CS_PIN 4u
#define BOARD_ACCEL_INT_PORT GPIOC_BASE
#define BOARD_ACCEL_INT_PIN 4

/* EN_GATE (gpio_power.c, fault_entry.c) */
#define BOARD_EN_GATE_PORT GPIOB_BASE
#define BOARD_EN_GATE_PIN 12u
/* the same as literals for the fault entry stub's assembly (fault_entry.c
 * checks them): GPIOB_BSRR, the reset bit of pin 12 */
#define BOARD_EN_GATE_BSRR_LIT 0x40020418
#define BOARD_EN_GATE_OFF_LIT 0x10000000

#define BOARD_CONSOLE_BAUD 115200u

#endif /* HAAC_BOARD_H */
