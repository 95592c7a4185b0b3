/*
 * usart.h - the text console on USART1 (console.c): boot report and
 * status line, main context only; the interrupt handlers never print.
 */
#ifndef HAAC_PORT_CONSOLE_H
#define HAAC_PORT_CONSOLE_H

#include <stdint.h>
#include "haac_err.h"
#include "rcc.h"

void console_init(const port_clocks_t *clk, uint32_t baud);
void console_puts(const char *s);
void console_put_u32(uint32_t v);
void console_put_i32(int32_t v);
void console_put_hex32(uint32_t v);
void console_put_err(haac_err_t err);

#endif /* HAAC_PORT_CONSOLE_H */
