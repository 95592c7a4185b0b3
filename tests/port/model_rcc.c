/*
 * model_rcc.c - reset and clock control (RM0090 chapter 7, RM0033 chapter
 * 5) and the power controller's voltage scaling bit.
 *
 * Modelled: the oscillators (HSI always starts; the HSE crystal starts
 * after 1.5 ms if the board world says it is present, else never; LSI on
 * LSION or when the watchdog starts), the main PLL (locks 200 us after
 * PLLON if its source is ready; its configuration is ignored while it
 * runs), the system clock switch (SWS follows SW when the chosen source is
 * ready), the AHB/APB prescalers and hence every bus clock (the frequencies
 * include the oscillators' errors), the peripheral clock enables (a model
 * whose clock is off reads 0 and ignores writes), and the reset flags of
 * RCC_CSR (set by the cause of each reset, kept over system resets, cleared
 * by RMVF). Each clock set-up is checked against the chip's limits (PLL
 * input and VCO ranges, PLLN/PLLP/PLLQ ranges, the 48 MHz clock, bus maxima,
 * flash wait states for HCLK, voltage scale 1 above 144 MHz on the F405):
 * rcc_limit_violations() lists what was out of spec.
 */
#include <stdio.h>
#include <string.h>
#include "bench.h"
#include "models.h"

#ifndef STM32_CHIP
#error "the bench is built per chip: define STM32_CHIP (405 or 205)"
#endif

#define RCC_BASE 0x40023800u
#define PWR_BASE 0x40007000u

#define CR_HSION (1u << 0)
#define CR_HSIRDY (1u << 1)
#define CR_HSEON (1u << 16)
#define CR_HSERDY (1u << 17)
#define CR_HSEBYP (1u << 18)
#define CR_PLLON (1u << 24)
#define CR_PLLRDY (1u << 25)

#define HSI_HZ 16000000.0
#define HSE_HZ 8000000.0
#define HSE_STARTUP_NS BENCH_US(1500)
#define PLL_LOCK_NS BENCH_US(200)
#define LSI_STARTUP_NS BENCH_US(40)

/* the chip's limits (RM0090 rev 19 / DS8626 for the F405, RM0033 / DS6329 for the F205) */
#if STM32_CHIP == 405
#define LIM_SYSCLK 168e6
#define LIM_APB1 42e6
#define LIM_APB2 84e6
#define LIM_VCO_OUT_MIN 100e6
#define LIM_PLLN_MIN 50u
#define LIM_VOS_HZ 144e6
#elif STM32_CHIP == 205
#define LIM_SYSCLK 120e6
#define LIM_APB1 30e6
#define LIM_APB2 60e6
#define LIM_VCO_OUT_MIN 192e6
#define LIM_PLLN_MIN 192u
#define LIM_VOS_HZ 0.0
#else
#error "STM32_CHIP must be 405 or 205"
#endif
#define LIM_VCO_IN_MIN 0.95e6
#define LIM_VCO_IN_MAX 2.1e6
#define LIM_VCO_OUT_MAX 432e6
#define LIM_PLLN_MAX 432u

typedef struct {
    uint32_t cr, pllcfgr, cfgr, cir, ahb1enr, apb1enr, apb2enr, csr;
    uint32_t pwr_cr, pwr_csr;
    uint32_t sws;
    bench_event_t ev_hse, ev_pll, ev_lsi;
} rcc_t;

static rcc_t rcc;
static rcc_world_t world = {1, 20e-6, 0.0, 32000.0};
static char violations[2048];

uint32_t flash_latency(void);

void rcc_set_world(const rcc_world_t *w) { world = *w; }
const rcc_world_t *rcc_world(void) { return &world; }

static void violation(const char *what)
{
    if (strstr(violations, what) == NULL && strlen(violations) + strlen(what) + 3u < sizeof violations) {
        if (violations[0] != '\0') strcat(violations, "; ");
        strcat(violations, what);
    }
}

const char *rcc_limit_violations(void) { return violations; }
void rcc_clear_limit_violations(void) { violations[0] = '\0'; }

static double hsi_hz(void) { return HSI_HZ * (1.0 + world.hsi_error); }
static double hse_hz(void) { return HSE_HZ * (1.0 + world.hse_error); }

static uint32_t ahb_div(uint32_t hpre) { return hpre < 8u ? 1u : (hpre < 12u ? 2u << (hpre - 8u) : 64u << (hpre - 12u)); }
static uint32_t apb_div(uint32_t ppre) { return ppre < 4u ? 1u : 2u << (ppre - 4u); }

void rcc_clocks(rcc_clocks_t *c)
{
    double src;

    memset(c, 0, sizeof *c);
    c->pllm = rcc.pllcfgr & 0x3Fu;
    c->plln = (rcc.pllcfgr >> 6) & 0x1FFu;
    c->pllp = 2u * (((rcc.pllcfgr >> 16) & 3u) + 1u);
    c->pllq = (rcc.pllcfgr >> 24) & 0xFu;
    c->pll_src_hse = (rcc.pllcfgr >> 22) & 1u;
    src = c->pll_src_hse ? hse_hz() : hsi_hz();
    c->vco_in_hz = c->pllm != 0u ? src / c->pllm : 0.0;
    c->vco_out_hz = c->vco_in_hz * c->plln;
    c->pll_q_hz = c->pllq != 0u ? c->vco_out_hz / c->pllq : 0.0;
    c->pll_on = (rcc.cr & CR_PLLRDY) != 0u;
    c->sws = rcc.sws;
    switch (rcc.sws) {
    case 1u: c->sysclk_hz = hse_hz(); break;
    case 2u: c->sysclk_hz = c->vco_out_hz / c->pllp; break;
    default: c->sysclk_hz = hsi_hz(); break;
    }
    c->hclk_hz = c->sysclk_hz / ahb_div((rcc.cfgr >> 4) & 0xFu);
    c->pclk1_hz = c->hclk_hz / apb_div((rcc.cfgr >> 10) & 7u);
    c->pclk2_hz = c->hclk_hz / apb_div((rcc.cfgr >> 13) & 7u);
    c->tim_apb1_hz = apb_div((rcc.cfgr >> 10) & 7u) == 1u ? c->pclk1_hz : 2.0 * c->pclk1_hz;
    c->flash_ws = flash_latency();
}

static void check_limits(void)
{
    rcc_clocks_t c;
    char buf[160];
    uint32_t ws_needed;

    rcc_clocks(&c);
    if (rcc.sws == 2u || (rcc.cr & CR_PLLON)) {
        if (c.pllm < 2u || c.pllm > 63u) { snprintf(buf, sizeof buf, "PLLM %u outside 2..63", c.pllm); violation(buf); }
        if (c.vco_in_hz < LIM_VCO_IN_MIN || c.vco_in_hz > LIM_VCO_IN_MAX) {
            snprintf(buf, sizeof buf, "VCO input %.3f MHz outside 0.95..2.1 MHz", c.vco_in_hz * 1e-6);
            violation(buf);
        }
        if (c.plln < LIM_PLLN_MIN || c.plln > LIM_PLLN_MAX) {
            snprintf(buf, sizeof buf, "PLLN %u outside %u..%u", c.plln, LIM_PLLN_MIN, LIM_PLLN_MAX);
            violation(buf);
        }
        if (c.vco_out_hz < LIM_VCO_OUT_MIN * 0.999 || c.vco_out_hz > LIM_VCO_OUT_MAX * 1.001) {
            snprintf(buf, sizeof buf, "VCO output %.1f MHz outside %.0f..%.0f MHz", c.vco_out_hz * 1e-6,
                     LIM_VCO_OUT_MIN * 1e-6, LIM_VCO_OUT_MAX * 1e-6);
            violation(buf);
        }
        if (c.pllq < 2u || c.pllq > 15u) { snprintf(buf, sizeof buf, "PLLQ %u outside 2..15", c.pllq); violation(buf); }
        if (c.pll_q_hz > 48e6 * 1.001) {
            snprintf(buf, sizeof buf, "48 MHz clock at %.2f MHz", c.pll_q_hz * 1e-6);
            violation(buf);
        }
    }
    if (c.sysclk_hz > LIM_SYSCLK * 1.001) { snprintf(buf, sizeof buf, "SYSCLK %.1f MHz", c.sysclk_hz * 1e-6); violation(buf); }
    if (c.pclk1_hz > LIM_APB1 * 1.001) { snprintf(buf, sizeof buf, "APB1 %.1f MHz above %.0f", c.pclk1_hz * 1e-6, LIM_APB1 * 1e-6); violation(buf); }
    if (c.pclk2_hz > LIM_APB2 * 1.001) { snprintf(buf, sizeof buf, "APB2 %.1f MHz above %.0f", c.pclk2_hz * 1e-6, LIM_APB2 * 1e-6); violation(buf); }
    ws_needed = (uint32_t)((c.hclk_hz * (1.0 - 1e-3) - 1.0) / 30e6); /* 2.7..3.6 V: one per 30 MHz */
    if (c.flash_ws < ws_needed) {
        snprintf(buf, sizeof buf, "flash latency %u WS for HCLK %.1f MHz (needs %u)", c.flash_ws, c.hclk_hz * 1e-6, ws_needed);
        violation(buf);
    }
    if (LIM_VOS_HZ > 0.0 && c.hclk_hz > LIM_VOS_HZ && !(rcc.pwr_cr & (1u << 14))) {
        violation("HCLK above 144 MHz in voltage scale 2");
    }
}

static void clocks_changed(void)
{
    rcc_clocks_t c;

    rcc_clocks(&c);
    bench_set_hclk((uint32_t)(c.hclk_hz + 0.5));
    check_limits();
}

static void hse_ready(void *ctx)
{
    (void)ctx;
    if ((rcc.cr & CR_HSEON) && world.hse_present) {
        rcc.cr |= CR_HSERDY;
    }
}

static void pll_locked(void *ctx)
{
    int src_ready;

    (void)ctx;
    src_ready = ((rcc.pllcfgr >> 22) & 1u) ? (rcc.cr & CR_HSERDY) != 0u : (rcc.cr & CR_HSIRDY) != 0u;
    if ((rcc.cr & CR_PLLON) && src_ready) {
        rcc.cr |= CR_PLLRDY;
    }
}

static void lsi_ready(void *ctx)
{
    (void)ctx;
    rcc.csr |= 2u;
}

void rcc_lsi_on(void);
void rcc_lsi_on(void)
{
    if (!(rcc.csr & 2u) && !rcc.ev_lsi.queued) {
        bench_schedule(&rcc.ev_lsi, bench_now() + LSI_STARTUP_NS);
    }
}

static int source_ready(uint32_t sw)
{
    switch (sw) {
    case 0u: return (rcc.cr & CR_HSIRDY) != 0u;
    case 1u: return (rcc.cr & CR_HSERDY) != 0u;
    case 2u: return (rcc.cr & CR_PLLRDY) != 0u;
    default: return 0;
    }
}

static void write_cr(uint32_t v)
{
    uint32_t old = rcc.cr;
    uint32_t rw = CR_HSION | (0x1Fu << 3) | CR_HSEON | CR_HSEBYP | (1u << 19) | CR_PLLON | (1u << 26);

    rcc.cr = (rcc.cr & ~rw) | (v & rw);
    if (!(rcc.cr & CR_HSION) && rcc.sws == 0u) {
        rcc.cr |= CR_HSION; /* cannot stop the clock that runs the system */
    }
    if (rcc.cr & CR_HSEBYP) {
        bench_violation("RCC: HSE bypass is not modelled (the board has a crystal)");
    }
    if ((rcc.cr & CR_HSEON) && !(old & CR_HSEON)) {
        bench_schedule(&rcc.ev_hse, bench_now() + HSE_STARTUP_NS);
    }
    if (!(rcc.cr & CR_HSEON)) {
        bench_cancel(&rcc.ev_hse);
        rcc.cr &= ~CR_HSERDY;
    }
    if ((rcc.cr & CR_PLLON) && !(old & CR_PLLON)) {
        check_limits();
        bench_schedule(&rcc.ev_pll, bench_now() + PLL_LOCK_NS);
    }
    if (!(rcc.cr & CR_PLLON)) {
        bench_cancel(&rcc.ev_pll);
        rcc.cr &= ~CR_PLLRDY;
        if (rcc.sws == 2u) {
            bench_violation("RCC: PLL switched off while it clocks the system");
        }
    }
}

static uint32_t rcc_read(void *m, uint32_t off)
{
    (void)m;
    switch (off) {
    case 0x00u: return rcc.cr;
    case 0x04u: return rcc.pllcfgr;
    case 0x08u: return rcc.cfgr | (rcc.sws << 2);
    case 0x0Cu: return rcc.cir;
    case 0x30u: return rcc.ahb1enr;
    case 0x40u: return rcc.apb1enr;
    case 0x44u: return rcc.apb2enr;
    case 0x74u: return rcc.csr;
    default:
        bench_violation("RCC: read of unmodelled offset 0x%02x", off);
        return 0u;
    }
}

static void rcc_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    (void)m;
    (void)bytes;
    switch (off) {
    case 0x00u: write_cr(v); break;
    case 0x04u:
        if (rcc.cr & CR_PLLON) {
            bench_violation("RCC: PLLCFGR written while the PLL is on (ignored)");
        } else {
            rcc.pllcfgr = v & 0x0F437FFFu;
        }
        break;
    case 0x08u:
        rcc.cfgr = v & ~0xCu;
        if (source_ready(v & 3u)) {
            rcc.sws = v & 3u;
        }
        clocks_changed();
        break;
    case 0x0Cu: rcc.cir = v; break;
    case 0x30u: rcc.ahb1enr = v; break;
    case 0x40u: rcc.apb1enr = v; break;
    case 0x44u: rcc.apb2enr = v; break;
    case 0x74u:
        if (v & (1u << 24)) {
            rcc.csr &= 0x00FFFFFFu;
        }
        rcc.csr = (rcc.csr & ~1u) | (v & 1u);
        if (v & 1u) {
            rcc_lsi_on();
        }
        break;
    default: bench_violation("RCC: write of unmodelled offset 0x%02x", off);
    }
}

static uint32_t pwr_read(void *m, uint32_t off)
{
    (void)m;
    if (!rcc_apb1_enabled(1u << 28)) {
        return 0u;
    }
    return off == 0u ? rcc.pwr_cr : (off == 4u ? rcc.pwr_csr : 0u);
}

static void pwr_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    (void)m;
    (void)bytes;
    if (!rcc_apb1_enabled(1u << 28)) {
        return;
    }
    if (off == 0u) {
        rcc.pwr_cr = v;
    }
}

int rcc_ahb1_enabled(uint32_t bit) { return (rcc.ahb1enr & bit) != 0u; }
int rcc_apb1_enabled(uint32_t bit) { return (rcc.apb1enr & bit) != 0u; }
int rcc_apb2_enabled(uint32_t bit) { return (rcc.apb2enr & bit) != 0u; }

void rcc_model_reset(bench_reset_t cause);
void rcc_model_reset(bench_reset_t cause)
{
    uint32_t flags = cause == BENCH_RESET_POWER_ON ? 0u : (rcc.csr & 0xFF000000u);

    bench_cancel(&rcc.ev_hse);
    bench_cancel(&rcc.ev_pll);
    bench_cancel(&rcc.ev_lsi);
    memset(&rcc, 0, sizeof rcc);
    bench_event_init(&rcc.ev_hse, hse_ready, NULL);
    bench_event_init(&rcc.ev_pll, pll_locked, NULL);
    bench_event_init(&rcc.ev_lsi, lsi_ready, NULL);
    rcc.cr = 0x00000083u; /* HSI on and ready, HSITRIM 16 */
    rcc.pllcfgr = 0x24003010u;
    rcc.ahb1enr = 0x00100000u;
    switch (cause) {
    case BENCH_RESET_POWER_ON: flags = (1u << 27) | (1u << 26) | (1u << 25); break; /* POR, PIN, BOR */
    case BENCH_RESET_WATCHDOG: flags |= (1u << 29) | (1u << 26); break;              /* IWDG, PIN */
    case BENCH_RESET_SOFTWARE: flags |= (1u << 28) | (1u << 26); break;              /* SFT, PIN */
    case BENCH_RESET_PIN: flags |= 1u << 26; break;
    }
    rcc.csr = flags;
#if STM32_CHIP == 405
    rcc.pwr_cr = 1u << 14; /* VOS: scale 1 after reset */
#endif
    bench_set_hclk((uint32_t)(hsi_hz() + 0.5));
}

void rcc_model_map(void);
void rcc_model_map(void)
{
    static const bench_region_t r = {"RCC", RCC_BASE, 0x400u, NULL, rcc_read, rcc_write};
    static const bench_region_t p = {"PWR", PWR_BASE, 0x400u, NULL, pwr_read, pwr_write};
    bench_map(&r);
    bench_map(&p);
}
