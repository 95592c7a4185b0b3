/*
 * usart.c - USART1 text console (pins: board.h) (115200 8N1, transmit only), for the boot
 * report and the once-a-second status line. Main context only: the
 * interrupt handlers never print. Polled with a bounded wait per character,
 * so a dead UART can slow the main loop by at most a few ms, never hang it.
 * No stdio: printf would pull newlib's heap into an image that has none.
 */
#include <stddef.h>
#include "stm32f4_regs.h"
#include "board.h"
#include "usart.h"
#include "gpio.h"

#define CONSOLE_PINS (GPIO_PIN(BOARD_CONSOLE_TX_PIN) | GPIO_PIN(BOARD_CONSOLE_RX_PIN))

static uint32_t console_spins;
static uint8_t console_ok;

void console_init(const port_clocks_t *clk, uint32_t baud)
{
    reg_set(RCC_AHB1ENR, RCC_AHB1ENR_GPIOEN(BOARD_CONSOLE_PORT));
    reg_set(RCC_APB2ENR, RCC_APB2ENR_USART1EN);
    (void)reg_read(RCC_APB2ENR);
    /* TX, RX: the board's alternate function; RX pulled up */
    gpio_set_mode(BOARD_CONSOLE_PORT, CONSOLE_PINS, GPIO_MODE_AF);
    gpio_set_af(BOARD_CONSOLE_PORT, CONSOLE_PINS, BOARD_CONSOLE_AF);
    reg_modify(GPIO_PUPDR(BOARD_CONSOLE_PORT), GPIO_F2(GPIO_PIN(BOARD_CONSOLE_RX_PIN), 3u),
               GPIO_F2(GPIO_PIN(BOARD_CONSOLE_RX_PIN), 1u));

    reg_write(USART_CR1(USART1_BASE), 0u);
    /* oversampling by 16: BRR = round(f_pclk2 / baud) in 12.4 fixed point */
    reg_write(USART_BRR(USART1_BASE), (clk->pclk2_hz + baud / 2u) / baud);
    reg_write(USART_CR2(USART1_BASE), 0u);
    reg_write(USART_CR3(USART1_BASE), 0u);
    reg_write(USART_CR1(USART1_BASE), USART_CR1_UE | USART_CR1_TE | USART_CR1_RE);
    /* one character at 115200 is 87 us; allow 4 */
    console_spins = port_spins_us(clk, 4u * (10000000u / baud + 1u));
    console_ok = 1u;
}

static void console_putc(char c)
{
    if (!console_ok) {
        return;
    }
    if (port_wait_bits(USART_SR(USART1_BASE), USART_SR_TXE, USART_SR_TXE, console_spins) != HAAC_OK) {
        console_ok = 0u; /* stop trying: the rest of the run is silent */
        return;
    }
    reg_write(USART_DR(USART1_BASE), (uint32_t)(unsigned char)c);
}

void console_puts(const char *s)
{
    while (s != NULL && *s != '\0') {
        if (*s == '\n') {
            console_putc('\r');
        }
        console_putc(*s++);
    }
}

void console_put_u32(uint32_t v)
{
    char buf[11];
    unsigned i = sizeof buf - 1u;

    buf[i] = '\0';
    do {
        buf[--i] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u && i > 0u);
    console_puts(&buf[i]);
}

void console_put_i32(int32_t v)
{
    if (v < 0) {
        console_putc('-');
        console_put_u32(0u - (uint32_t)v);
    } else {
        console_put_u32((uint32_t)v);
    }
}

void console_put_hex32(uint32_t v)
{
    static const char hex[] = "0123456789abcdef";
    char buf[11];
    unsigned i;

    buf[0] = '0';
    buf[1] = 'x';
    for (i = 0; i < 8u; i++) {
        buf[2u + i] = hex[(v >> (28u - 4u * i)) & 0xFu];
    }
    buf[10] = '\0';
    console_puts(buf);
}

void console_put_err(haac_err_t err)
{
    console_puts(haac_err_name(err));
}
