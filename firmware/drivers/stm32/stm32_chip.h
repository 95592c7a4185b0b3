/*
 * stm32_chip.h - the chip facts the STM32F4/F2 drivers check the board's
 * clock choice against, selected with -DSTM32_CHIP=405 or 205 (the target
 * file's CHIP_DEFS, mk/targets/<name>.mk).
 *
 * The F205 has the same peripherals at the same addresses as the F405 for
 * everything these drivers use (RCC, flash interface, GPIO, USART, TIM2/5,
 * SPI, EXTI, bxCAN, IWDG); the differences are the clock limits below.
 */
#ifndef HAAC_STM32_CHIP_H
#define HAAC_STM32_CHIP_H

#ifndef STM32_CHIP
#error "define STM32_CHIP (405 or 205)"
#endif

#if STM32_CHIP == 405
#define CHIP_NAME "STM32F405"
/* RM0090 (rev 19): 50 <= PLLN <= 432, VCO 100..432 MHz; APB1 <= 42 MHz,
 * APB2 <= 84 MHz; voltage scaling (VOS). */
#define CHIP_PLLN_MIN 50u
#define CHIP_VCO_MIN_HZ 100000000u
#define CHIP_HAS_VOS 1
#elif STM32_CHIP == 205
#define CHIP_NAME "STM32F205"
/* RM0033: 192 <= PLLN <= 432, VCO 192..432 MHz; APB1 <= 30 MHz, APB2 <= 60
 * MHz; no voltage scaling. */
#define CHIP_PLLN_MIN 192u
#define CHIP_VCO_MIN_HZ 192000000u
#define CHIP_HAS_VOS 0
#else
#error "STM32_CHIP must be 405 or 205"
#endif

/* Flash wait states at 2.7..3.6 V: one per 30 MHz of HCLK on both families
 * (RM0090 table 10, RM0033 table 3). */
#define CHIP_FLASH_WS(hclk_hz) (((hclk_hz) - 1u) / 30000000u)

#endif /* HAAC_STM32_CHIP_H */
