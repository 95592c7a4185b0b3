/*
 * gpio.h - the drivers' pin set-up from the board's pin facts (board.h): a
 * pin set is a mask of pins of one port (GPIO_PIN(n) | ...), and each
 * register is written once for the whole set (RM0090 section 8.4).
 */
#ifndef HAAC_STM32_GPIO_H
#define HAAC_STM32_GPIO_H

#include <stdint.h>
#include "stm32f4_regs.h"

#define GPIO_PIN(n) (1u << (n))

/* The 2-bit fields (MODER, OSPEEDR, PUPDR) of the pins in set, each v. */
#define GPIO_F2_(set, v, p) ((((set) >> (p)) & 1u) * ((uint32_t)(v) << (2u * (p))))
#define GPIO_F2(set, v)                                                                                        \
    (GPIO_F2_(set, v, 0) | GPIO_F2_(set, v, 1) | GPIO_F2_(set, v, 2) | GPIO_F2_(set, v, 3) |                  \
     GPIO_F2_(set, v, 4) | GPIO_F2_(set, v, 5) | GPIO_F2_(set, v, 6) | GPIO_F2_(set, v, 7) |                  \
     GPIO_F2_(set, v, 8) | GPIO_F2_(set, v, 9) | GPIO_F2_(set, v, 10) | GPIO_F2_(set, v, 11) |                \
     GPIO_F2_(set, v, 12) | GPIO_F2_(set, v, 13) | GPIO_F2_(set, v, 14) | GPIO_F2_(set, v, 15))
/* The 4-bit fields of AFRL (pins 0..7) and AFRH (pins 8..15). */
#define GPIO_F4_(set, v, p) ((((set) >> (p)) & 1u) * ((uint32_t)(v) << (4u * ((p) & 7u))))
#define GPIO_AFRL_F(set, v)                                                                                    \
    (GPIO_F4_(set, v, 0) | GPIO_F4_(set, v, 1) | GPIO_F4_(set, v, 2) | GPIO_F4_(set, v, 3) |                  \
     GPIO_F4_(set, v, 4) | GPIO_F4_(set, v, 5) | GPIO_F4_(set, v, 6) | GPIO_F4_(set, v, 7))
#define GPIO_AFRH_F(set, v)                                                                                    \
    (GPIO_F4_(set, v, 8) | GPIO_F4_(set, v, 9) | GPIO_F4_(set, v, 10) | GPIO_F4_(set, v, 11) |                \
     GPIO_F4_(set, v, 12) | GPIO_F4_(set, v, 13) | GPIO_F4_(set, v, 14) | GPIO_F4_(set, v, 15))

/* The port's index (A = 0), as RCC's clock enables and SYSCFG_EXTICR count. */
#define GPIO_INDEX(port) (((port) - GPIOA_BASE) / 0x400u)

/* Alternate function af on the pins of set: AFRL and AFRH, each written
 * only if the set has pins there. */
static inline void gpio_set_af(uint32_t port, uint32_t set, uint32_t af)
{
    if ((set & 0x00FFu) != 0u) {
        reg_modify(GPIO_AFRL(port), GPIO_AFRL_F(set, 0xFu), GPIO_AFRL_F(set, af));
    }
    if ((set & 0xFF00u) != 0u) {
        reg_modify(GPIO_AFRH(port), GPIO_AFRH_F(set, 0xFu), GPIO_AFRH_F(set, af));
    }
}

/* The pins of set in mode (GPIO_MODE_*), one MODER write. */
static inline void gpio_set_mode(uint32_t port, uint32_t set, uint32_t mode)
{
    reg_modify(GPIO_MODER(port), GPIO_F2(set, 3u), GPIO_F2(set, mode));
}

#endif /* HAAC_STM32_GPIO_H */
