/*
 * tick.c - hal_tick.h on TIM2 (control tick) and TIM5 (time base).
 *
 * TIM2 (32-bit, kernel clock tim_apb1_hz = 84 MHz on the F405) runs with no
 * prescaler and auto-reload = period x 84 - 1, so every period of 100 us ..
 * 1 s is exact; its update interrupt (priority PORT_PRIO_TICK) calls
 * port_app_tick(). Overruns (hal_tick_overruns): a period that ends while its
 * predecessor's tick still runs (the flag is set again at the end), and
 * periods whose update merged into a later tick, counted from the time base
 * (the flag holds one period only). A period that is not a whole number of timer clocks is
 * HAAC_EUNSUPPORTED rather than silently rounded.
 * TIM5 (32-bit) counts microseconds (prescaler tim_apb1_hz / 1 MHz) and its
 * wrap interrupt (priority PORT_PRIO_TIMEBASE, above everything that reads
 * the time) extends it to 64 bits.
 */
#include <stddef.h>
#include "stm32f4_regs.h"
#include "board.h"
#include "tim.h"
#include "irq.h"

struct hal_tick {
    uint32_t tim_hz;
    uint32_t period_us;
    volatile uint32_t ticks;
    volatile uint32_t wraps; /* TIM5 overflows: the upper 32 bits of now_us */
    uint64_t first_us;       /* time of the first tick since hal_tick_start */
    volatile uint32_t lost;  /* periods whose update merged into a later tick */
    volatile uint32_t late;  /* ticks that were still running when the next period ended */
    uint8_t ready;
};

hal_tick_t port_tick;

void TIM2_IRQHandler(void);
void TIM5_IRQHandler(void);

haac_err_t port_tick_init(hal_tick_t *t, const port_clocks_t *clk)
{
    if (t == NULL || clk == NULL || clk->tim_apb1_hz % 1000000u != 0u) {
        return HAAC_EINVAL;
    }
    t->tim_hz = clk->tim_apb1_hz;
    t->period_us = 0u;
    t->ticks = 0u;
    t->wraps = 0u;
    reg_set(RCC_APB1ENR, RCC_APB1ENR_TIM2EN | RCC_APB1ENR_TIM5EN);
    (void)reg_read(RCC_APB1ENR);

    /* time base: 1 MHz, full 32-bit range, update on overflow only */
    reg_write(TIM_CR1(TIM5_BASE), 0u);
    reg_write(TIM_PSC(TIM5_BASE), t->tim_hz / 1000000u - 1u);
    reg_write(TIM_ARR(TIM5_BASE), 0xFFFFFFFFu);
    reg_write(TIM_EGR(TIM5_BASE), TIM_EGR_UG); /* load the prescaler now */
    reg_write(TIM_SR(TIM5_BASE), 0u);
    reg_write(TIM_DIER(TIM5_BASE), TIM_DIER_UIE);
    reg_write(TIM_CR1(TIM5_BASE), TIM_CR1_URS | TIM_CR1_CEN);
    nvic_enable(IRQ_TIM5, PORT_PRIO_TIMEBASE);
    t->ready = 1u;
    return HAAC_OK;
}

haac_err_t hal_tick_start(hal_tick_t *t, uint32_t period_us)
{
    uint64_t clocks;

    if (t == NULL || !t->ready || period_us < 100u || period_us > 1000000u) {
        return HAAC_EINVAL;
    }
    clocks = (uint64_t)t->tim_hz * period_us;
    if (clocks % 1000000u != 0u) {
        return HAAC_EUNSUPPORTED;
    }
    nvic_disable(IRQ_TIM2);
    reg_write(TIM_CR1(TIM2_BASE), 0u);
    reg_write(TIM_PSC(TIM2_BASE), 0u);
    reg_write(TIM_ARR(TIM2_BASE), (uint32_t)(clocks / 1000000u) - 1u);
    reg_write(TIM_CNT(TIM2_BASE), 0u);
    reg_write(TIM_EGR(TIM2_BASE), TIM_EGR_UG);
    reg_write(TIM_SR(TIM2_BASE), 0u);
    reg_write(TIM_DIER(TIM2_BASE), TIM_DIER_UIE);
    t->period_us = period_us;
    t->ticks = 0u;
    t->lost = 0u;
    t->late = 0u;
    reg_write(TIM_CR1(TIM2_BASE), TIM_CR1_ARPE | TIM_CR1_URS | TIM_CR1_CEN);
    nvic_enable(IRQ_TIM2, PORT_PRIO_TICK);
    return HAAC_OK;
}

void hal_tick_stop(hal_tick_t *t)
{
    (void)t;
    reg_write(TIM_CR1(TIM2_BASE), 0u);
    reg_write(TIM_DIER(TIM2_BASE), 0u);
    nvic_disable(IRQ_TIM2);
}

uint64_t hal_tick_now_us(hal_tick_t *t)
{
    uint32_t hi;
    uint32_t lo;
    uint32_t sr;
    uint32_t hi2;

    if (t == NULL || !t->ready) {
        return 0u;
    }
    /* A consistent triple: the wrap count, the counter and the wrap flag,
     * read again if the wrap interrupt ran in between (the flag is read
     * before the second count: read after the loop, the interrupt could
     * clear it after a wrapped counter was read, and the time would jump
     * back by 2^32 us). A wrap that is flagged but not yet counted (pending,
     * or the caller masks the interrupt) is counted here if the counter was
     * read after it. */
    do {
        hi = t->wraps;
        lo = reg_read(TIM_CNT(TIM5_BASE));
        sr = reg_read(TIM_SR(TIM5_BASE));
        hi2 = t->wraps;
    } while (hi != hi2);
    if ((sr & TIM_SR_UIF) != 0u && lo < 0x80000000u) {
        hi++;
    }
    return ((uint64_t)hi << 32) | lo;
}

uint32_t port_tick_count(const hal_tick_t *t) { return t->ticks; }

uint32_t hal_tick_overruns(hal_tick_t *t) { return t != NULL ? t->lost + t->late : 0u; }

void TIM5_IRQHandler(void)
{
    if ((reg_read(TIM_SR(TIM5_BASE)) & TIM_SR_UIF) != 0u) {
        reg_write(TIM_SR(TIM5_BASE), ~TIM_SR_UIF); /* rc_w0 */
        port_tick.wraps++;
    }
}

void TIM2_IRQHandler(void)
{
    hal_tick_t *t = &port_tick;
    uint64_t now_us;
    uint32_t happened;

    if ((reg_read(TIM_SR(TIM2_BASE)) & TIM_SR_UIF) == 0u) {
        return;
    }
    reg_write(TIM_SR(TIM2_BASE), ~TIM_SR_UIF);
    /* the update flag holds one period: periods that ended before this
     * entry merged into it; the time base says how many */
    now_us = hal_tick_now_us(t);
    if (t->ticks == 0u) {
        t->first_us = now_us;
    }
    t->ticks++;
    happened = (uint32_t)((now_us - t->first_us) / t->period_us) + 1u;
    if (happened > t->ticks + t->lost) {
        t->lost = happened - t->ticks;
    }
    port_app_tick();
    if ((reg_read(TIM_SR(TIM2_BASE)) & TIM_SR_UIF) != 0u) {
        t->late++; /* the next period ended while this one ran */
    }
}
