/*
 * board.h - the chip variant and the board wiring of the servo-drive port.
 *
 * The build selects the chip with -DSTM32_CHIP=405 (TARGET=stm32f4: STM32F405,
 * Cortex-M4F, float backend) or -DSTM32_CHIP=205 (TARGET=cortex-m3-fixed:
 * STM32F205, Cortex-M3 without FPU, Q16.16 backend). The F205 has the same
 * peripherals at the same addresses as the F405 for everything used here
 * (RCC, flash interface, GPIO, USART, TIM2/5, SPI, EXTI, bxCAN, IWDG), so one
 * port serves both; the differences are the clock limits below.
 *
 * Pins follow the common open servo-drive layout (docs/mcu.md):
 *   USART1 console  PA9 TX, PA10 RX (AF7), 115200 8N1
 *   CAN1            PB8 RX, PB9 TX (AF9), 1 Mbit/s
 *   SPI1 accel      PA5 SCK, PA6 MISO, PA7 MOSI (AF5), PA4 chip select
 *   accel INT1      PC4 -> EXTI4 (data ready, active high)
 *   EN_GATE         PB12: gate-driver enable, high = power stage on
 */
#ifndef HAAC_BOARD_H
#define HAAC_BOARD_H

#include <stdint.h>

#ifndef STM32_CHIP
#error "define STM32_CHIP (405 or 205)"
#endif

/* External crystal. The clock code falls back to the internal 16 MHz HSI
 * oscillator when it does not start (docs/mcu.md, clock tree). */
#define BOARD_HSE_HZ 8000000u
#define BOARD_HSI_HZ 16000000u
/* Worst-case frequency error: the crystal's tolerance, temperature drift
 * and ageing (+-30, +-30, +-5 ppm/year over the drive's life: 100 ppm);
 * the HSI's over -40..105 C (datasheet: -8 % .. +4.5 %). */
#define BOARD_HSE_PPM 100u
#define BOARD_HSI_PPM 80000u

#if STM32_CHIP == 405
#define CHIP_NAME "STM32F405"
#define CHIP_SYSCLK_HZ 168000000u
/* VCO input 2 MHz (M = source / 2 MHz, the manual's choice for the least
 * jitter), VCO 336 MHz (RM0090: 100..432 MHz, 50 <= N <= 432), SYSCLK =
 * VCO / 2, USB/SDIO = VCO / 7 = 48 MHz. */
#define CHIP_PLL_IN_HZ 2000000u
#define CHIP_PLLN 168u
#define CHIP_PLLN_MIN 50u
#define CHIP_VCO_MIN_HZ 100000000u
#define CHIP_PLLQ 7u
#define CHIP_APB1_DIV 4u /* 42 MHz (max 42) */
#define CHIP_APB2_DIV 2u /* 84 MHz (max 84) */
#define CHIP_HAS_VOS 1
#elif STM32_CHIP == 205
#define CHIP_NAME "STM32F205"
#define CHIP_SYSCLK_HZ 120000000u
/* VCO input 1 MHz (M = source / 1 MHz), VCO 240 MHz (RM0033: 192..432 MHz,
 * 192 <= N <= 432: 120 MHz needs the 1 MHz input), SYSCLK = VCO / 2,
 * USB = VCO / 5 = 48 MHz. */
#define CHIP_PLL_IN_HZ 1000000u
#define CHIP_PLLN 240u
#define CHIP_PLLN_MIN 192u
#define CHIP_VCO_MIN_HZ 192000000u
#define CHIP_PLLQ 5u
#define CHIP_APB1_DIV 4u /* 30 MHz (max 30) */
#define CHIP_APB2_DIV 2u /* 60 MHz (max 60) */
#define CHIP_HAS_VOS 0
#else
#error "STM32_CHIP must be 405 or 205"
#endif

/* Flash wait states at 2.7..3.6 V: one per 30 MHz of HCLK on both families
 * (RM0090 table 10, RM0033 table 3). */
#define CHIP_FLASH_WS(hclk_hz) (((hclk_hz) - 1u) / 30000000u)

#define BOARD_EN_GATE_PORT GPIOB_BASE
#define BOARD_EN_GATE_PIN 12u

#define BOARD_CONSOLE_BAUD 115200u

#endif /* HAAC_BOARD_H */
