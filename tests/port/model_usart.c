/*
 * model_usart.c - USART1 (RM0090 section 30), transmit side: a character
 * written to DR goes out in 10 bit times at the rate BRR and PCLK2 give
 * (oversampling by 16), TXE while the transmit register is free, TC when
 * the line is idle. What it sends goes to the bench console.
 */
#include <string.h>
#include "bench.h"
#include "models.h"

#define BASE 0x40011000u
#define USART1EN (1u << 4)
#define SR_TC (1u << 6)
#define SR_TXE (1u << 7)
#define CR1_UE (1u << 13)
#define CR1_TE (1u << 3)

typedef struct {
    uint32_t brr, cr1, cr2, cr3;
    int shifting;  /* a character on the line */
    int tdr_full;  /* one waiting behind it   */
    char tdr;
    bench_event_t ev;
} usart_t;

static usart_t u;
static bench_ns_t char_ns_fixed; /* usart_model_char_ns, 0: the baud rate's */

void usart_model_char_ns(bench_ns_t ns) { char_ns_fixed = ns; }

static bench_ns_t char_ns(void)
{
    rcc_clocks_t c;
    double baud;

    if (char_ns_fixed != 0u) {
        return char_ns_fixed;
    }
    rcc_clocks(&c);
    baud = u.brr != 0u ? c.pclk2_hz / (double)u.brr : 1.0;
    return (bench_ns_t)(10.0 / baud * 1e9);
}

static void char_done(void *ctx)
{
    (void)ctx;
    if (u.tdr_full) {
        bench_console_putc(u.tdr);
        u.tdr_full = 0;
        bench_schedule(&u.ev, bench_now() + char_ns());
    } else {
        u.shifting = 0;
    }
}

static uint32_t usart_read(void *m, uint32_t off)
{
    (void)m;
    if (!rcc_apb2_enabled(USART1EN)) {
        return 0u;
    }
    switch (off) {
    case 0x00u: return (u.tdr_full ? 0u : SR_TXE) | (u.shifting ? 0u : SR_TC);
    case 0x04u: return 0u;
    case 0x08u: return u.brr;
    case 0x0Cu: return u.cr1;
    case 0x10u: return u.cr2;
    case 0x14u: return u.cr3;
    default: return 0u;
    }
}

static void usart_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    (void)m;
    (void)bytes;
    if (!rcc_apb2_enabled(USART1EN)) {
        return;
    }
    switch (off) {
    case 0x04u:
        if ((u.cr1 & (CR1_UE | CR1_TE)) != (CR1_UE | CR1_TE)) {
            bench_violation("USART1: DR written with the transmitter disabled");
            return;
        }
        if (!u.shifting) {
            bench_console_putc((char)v);
            u.shifting = 1;
            bench_schedule(&u.ev, bench_now() + char_ns());
        } else if (!u.tdr_full) {
            u.tdr = (char)v;
            u.tdr_full = 1;
        } else {
            bench_violation("USART1: DR written while TXE = 0 (character lost)");
        }
        break;
    case 0x08u: u.brr = v & 0xFFFFu; break;
    case 0x0Cu: u.cr1 = v; break;
    case 0x10u: u.cr2 = v; break;
    case 0x14u: u.cr3 = v; break;
    default: break;
    }
}

void usart_model_reset(void);
void usart_model_reset(void)
{
    bench_cancel(&u.ev);
    memset(&u, 0, sizeof u);
    bench_event_init(&u.ev, char_done, NULL);
}

void usart_model_map(void);
void usart_model_map(void)
{
    static const bench_region_t r = {"USART1", BASE, 0x400u, NULL, usart_read, usart_write};
    bench_map(&r);
}
