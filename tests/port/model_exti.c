/*
 * model_exti.c - SYSCFG's EXTI line selection and the EXTI controller
 * (RM0090 sections 9 and 12), lines 0..15 from GPIO: an edge selected in
 * RTSR/FTSR on the line's pin (port chosen by SYSCFG_EXTICRx) sets the
 * pending bit, as does a 1 written to SWIER; PR is cleared by writing 1;
 * the interrupt line of EXTIn is PR & IMR (EXTI0..4 have their own
 * vectors, 5..9 and 10..15 share one each). Event mode is not modelled.
 */
#include <string.h>
#include "bench.h"
#include "models.h"

#define SYSCFG_BASE 0x40013800u
#define EXTI_BASE 0x40013C00u
#define SYSCFGEN (1u << 14)

typedef struct {
    uint32_t exticr[4];
    uint32_t imr, emr, rtsr, ftsr, pr;
} exti_t;

static exti_t ex;

static void update_irqs(void)
{
    uint32_t act = ex.pr & ex.imr;
    bench_irq_line(6u, act & (1u << 0));
    bench_irq_line(7u, act & (1u << 1));
    bench_irq_line(8u, act & (1u << 2));
    bench_irq_line(9u, act & (1u << 3));
    bench_irq_line(10u, act & (1u << 4));
    bench_irq_line(23u, act & 0x03E0u);
    bench_irq_line(40u, act & 0xFC00u);
}

void exti_gpio_changed(gpio_port_t port, unsigned pin, int level)
{
    uint32_t sel;

    if (pin > 15u) {
        return;
    }
    sel = (ex.exticr[pin / 4u] >> (4u * (pin % 4u))) & 0xFu;
    if (sel != (uint32_t)port) {
        return;
    }
    if ((level && (ex.rtsr & (1u << pin))) || (!level && (ex.ftsr & (1u << pin)))) {
        ex.pr |= 1u << pin;
        update_irqs();
    }
}

static uint32_t syscfg_read(void *m, uint32_t off)
{
    (void)m;
    if (!rcc_apb2_enabled(SYSCFGEN)) return 0u;
    if (off >= 0x08u && off < 0x18u) return ex.exticr[(off - 0x08u) / 4u];
    return 0u;
}

static void syscfg_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    (void)m;
    (void)bytes;
    if (!rcc_apb2_enabled(SYSCFGEN)) return;
    if (off >= 0x08u && off < 0x18u) ex.exticr[(off - 0x08u) / 4u] = v & 0xFFFFu;
}

static uint32_t exti_read(void *m, uint32_t off)
{
    (void)m;
    switch (off) {
    case 0x00u: return ex.imr;
    case 0x04u: return ex.emr;
    case 0x08u: return ex.rtsr;
    case 0x0Cu: return ex.ftsr;
    case 0x10u: return 0u;
    case 0x14u: return ex.pr;
    default: return 0u;
    }
}

static void exti_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    (void)m;
    (void)bytes;
    v &= 0x7FFFFFu;
    switch (off) {
    case 0x00u: ex.imr = v; break;
    case 0x04u: ex.emr = v; break;
    case 0x08u: ex.rtsr = v; break;
    case 0x0Cu: ex.ftsr = v; break;
    case 0x10u: ex.pr |= v & ex.imr; break; /* SWIER */
    case 0x14u: ex.pr &= ~v; break;        /* rc_w1 */
    default: break;
    }
    update_irqs();
}

void exti_model_reset(void);
void exti_model_reset(void)
{
    memset(&ex, 0, sizeof ex);
    update_irqs();
}

void exti_model_map(void);
void exti_model_map(void)
{
    static const bench_region_t s = {"SYSCFG", SYSCFG_BASE, 0x400u, NULL, syscfg_read, syscfg_write};
    static const bench_region_t e = {"EXTI", EXTI_BASE, 0x400u, NULL, exti_read, exti_write};
    bench_map(&s);
    bench_map(&e);
}
