/*
 * iwdg.c - hal_wdg.h on the independent watchdog (RM0090 chapter 19).
 *
 * The IWDG runs from the LSI RC oscillator (32 kHz typical, 17..47 kHz over
 * process and temperature on the F405, datasheet table 37), independent of
 * the main clock, and cannot be stopped once started. The prescaler is the
 * smallest of /4../256 that fits the reload in 12 bits at the nominal 32 kHz,
 * so a requested timeout of T ms gives 0.68 T .. 1.9 T in the worst case:
 * choose T with that spread in mind (docs/mcu.md). Under a debugger halt the
 * counter is frozen (DBGMCU), so stepping does not reset the drive.
 * Writes to PR/RLR take effect after the LSI domain acknowledges them (SR
 * PVU/RVU); that wait is bounded and its timeout reported.
 */
#include <stddef.h>
#include "stm32f4_regs.h"
#include "board.h"
#include "iwdg.h"

#define LSI_NOMINAL_HZ 32000u

struct hal_wdg {
    uint32_t spins;
    uint8_t ready;
    uint8_t started;
};

hal_wdg_t port_wdg;

haac_err_t port_wdg_init(hal_wdg_t *w, const port_clocks_t *clk)
{
    if (w == NULL || clk == NULL) {
        return HAAC_EINVAL;
    }
    /* the PVU/RVU update takes up to 5 LSI periods at /256: ~40 ms at 32 kHz
     * (longer at the slowest LSI); allow 100 ms */
    w->spins = port_spins_us(clk, 100000u);
    w->started = 0u;
    w->ready = 1u;
    return HAAC_OK;
}

haac_err_t hal_wdg_start(hal_wdg_t *w, uint32_t timeout_ms)
{
    uint32_t pr = 0u;
    uint32_t reload;

    if (w == NULL || !w->ready || timeout_ms < 1u || timeout_ms > 10000u) {
        return HAAC_EINVAL;
    }
    /* ticks = T * 32000 / 1000 / (4 << pr) <= 4096 */
    while (pr < 6u && (timeout_ms * (LSI_NOMINAL_HZ / 1000u)) / (4u << pr) > 4096u) {
        pr++;
    }
    reload = (timeout_ms * (LSI_NOMINAL_HZ / 1000u)) / (4u << pr);
    reload = reload == 0u ? 0u : reload - 1u;
    if (reload > 0xFFFu) {
        reload = 0xFFFu;
    }
    reg_set(DBGMCU_APB1_FZ, DBGMCU_APB1_FZ_IWDG_STOP);
    reg_write(IWDG_KR, IWDG_KEY_START); /* also starts the LSI */
    reg_write(IWDG_KR, IWDG_KEY_ACCESS);
    reg_write(IWDG_PR, pr);
    reg_write(IWDG_RLR, reload);
    w->started = 1u;
    if (port_wait_bits(IWDG_SR, IWDG_SR_PVU | IWDG_SR_RVU, 0u, w->spins) != HAAC_OK) {
        /* running, but perhaps with the reset-default timeout (~512 ms at
         * /4, 0xFFF): the caller reports it */
        reg_write(IWDG_KR, IWDG_KEY_RELOAD);
        return HAAC_ETIMEOUT;
    }
    reg_write(IWDG_KR, IWDG_KEY_RELOAD);
    return HAAC_OK;
}

void hal_wdg_kick(hal_wdg_t *w)
{
    if (w != NULL && w->started) {
        reg_write(IWDG_KR, IWDG_KEY_RELOAD);
    }
}
