/*
 * clock.c - clock tree of the drive (RM0090 section 7.2, RM0033 section 5.2).
 *
 * Design point (STM32F405): HSE 8 MHz -> /M=4 -> 2 MHz -> xN=168 -> VCO 336 MHz
 * -> /P=2 -> SYSCLK = HCLK 168 MHz; APB1 /4 = 42 MHz (CAN, TIM2/5 x2 = 84 MHz),
 * APB2 /2 = 84 MHz (USART1, SPI1). STM32F205: /M=8 -> 1 MHz -> xN=240 -> VCO
 * 240 MHz -> 120 MHz, APB1 30 MHz, APB2 60 MHz (board.h).
 *
 * Every hardware wait is bounded and has a fallback, in this order:
 *   HSE does not become ready  -> PLL from HSI (same SYSCLK)
 *   PLL does not lock          -> run from HSI 16 MHz, APB dividers 1
 *   the switch is not confirmed (SWS) -> report it and assume HSI
 * The result, including which waits expired, is handed back so that every
 * driver computes its dividers from the clocks actually running and the boot
 * report says what happened. Flash wait states are raised before the clock
 * and read back; with the read-back failing the core stays on HSI.
 */
#include <stddef.h>
#include "stm32f4_regs.h"
#include "board.h"
#include "rcc.h"
#include "fault.h"
#include "haac_config.h"

/* Spin budget of the oscillator waits. HSE start-up is 2 ms max for a
 * crystal (datasheet), PLL lock 100..300 us; at 16 MHz HSI a loop pass is at
 * least 4 cycles, so 40000 passes >= 10 ms. */
#define CLK_SPINS_OSC 40000u

/* The PLL within the manual's ranges for both sources (8 MHz HSE, 16 MHz
 * HSI; tests/port checks the running tree against the same limits). */
HAAC_STATIC_ASSERT(BOARD_HSE_HZ % BOARD_PLL_IN_HZ == 0u && BOARD_HSI_HZ % BOARD_PLL_IN_HZ == 0u, pll_m_exact);
HAAC_STATIC_ASSERT(BOARD_PLL_IN_HZ >= 1000000u && BOARD_PLL_IN_HZ <= 2000000u, pll_input_range);
HAAC_STATIC_ASSERT(BOARD_PLLN >= CHIP_PLLN_MIN && BOARD_PLLN <= 432u, pll_n_range);
HAAC_STATIC_ASSERT((uint64_t)BOARD_PLL_IN_HZ * BOARD_PLLN >= CHIP_VCO_MIN_HZ &&
                       (uint64_t)BOARD_PLL_IN_HZ * BOARD_PLLN <= 432000000u, pll_vco_range);
HAAC_STATIC_ASSERT((uint64_t)BOARD_PLL_IN_HZ * BOARD_PLLN / 2u == BOARD_SYSCLK_HZ, pll_sysclk);
HAAC_STATIC_ASSERT((uint64_t)BOARD_PLL_IN_HZ * BOARD_PLLN / BOARD_PLLQ == 48000000u, pll_48mhz);

haac_err_t port_wait_bits(uint32_t reg, uint32_t mask, uint32_t want, uint32_t spins)
{
    uint32_t i;

    for (i = 0; i < spins; i++) {
        if ((reg_read(reg) & mask) == want) {
            return HAAC_OK;
        }
    }
    return (reg_read(reg) & mask) == want ? HAAC_OK : HAAC_ETIMEOUT;
}

uint32_t port_spins_us(const port_clocks_t *clk, uint32_t us)
{
    uint32_t per_us = clk->hclk_hz / 4000000u; /* >= 4 cycles per pass */
    return (per_us == 0u ? 1u : per_us) * us + 16u;
}

static uint32_t ppre_bits(uint32_t div)
{
    switch (div) {
    case 2u: return 4u;
    case 4u: return 5u;
    case 8u: return 6u;
    case 16u: return 7u;
    default: return 0u;
    }
}

static void fill(port_clocks_t *out, port_clk_source_t src, uint32_t sysclk, uint32_t apb1_div,
                 uint32_t apb2_div)
{
    out->source = src;
    out->sysclk_hz = sysclk;
    out->hclk_hz = sysclk;
    out->pclk1_hz = sysclk / apb1_div;
    out->pclk2_hz = sysclk / apb2_div;
    out->tim_apb1_hz = apb1_div == 1u ? out->pclk1_hz : 2u * out->pclk1_hz;
    out->accuracy_ppm = src == PORT_CLK_PLL_HSE ? BOARD_HSE_PPM : BOARD_HSI_PPM;
}

static haac_err_t set_flash_ws(uint32_t hclk_hz)
{
    uint32_t ws = CHIP_FLASH_WS(hclk_hz);
    reg_write(FLASH_ACR, FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN | ws);
    /* RM0090 3.5.1: check the new latency is taken into account */
    return port_wait_bits(FLASH_ACR, FLASH_ACR_LATENCY_MASK, ws, 16u);
}

/* Stay on (or return to) the HSI with undivided buses. */
static void use_hsi(port_clocks_t *out)
{
    reg_set(RCC_CR, RCC_CR_HSION);
    if (port_wait_bits(RCC_CR, RCC_CR_HSIRDY, RCC_CR_HSIRDY, CLK_SPINS_OSC) != HAAC_OK) {
        out->timeouts |= CLK_TO_HSI;
    }
    reg_modify(RCC_CFGR, RCC_CFGR_SW_MASK, RCC_CFGR_SW_HSI);
    reg_clear(RCC_CFGR, (7u << RCC_CFGR_PPRE1_SHIFT) | (7u << RCC_CFGR_PPRE2_SHIFT) |
                            (0xFu << RCC_CFGR_HPRE_SHIFT));
    fill(out, PORT_CLK_HSI, BOARD_HSI_HZ, 1u, 1u);
}

void port_clock_init(port_clocks_t *out)
{
    uint32_t src_hz = BOARD_HSE_HZ;
    uint32_t pllsrc = RCC_PLLCFGR_PLLSRC_HSE;
    port_clk_source_t src = PORT_CLK_PLL_HSE;
    uint32_t pllm;

    out->timeouts = 0u;
    fill(out, PORT_CLK_HSI, BOARD_HSI_HZ, 1u, 1u); /* the reset state */

    /* 1. the crystal, else the HSI as PLL source */
    reg_set(RCC_CR, RCC_CR_HSEON);
    if (port_wait_bits(RCC_CR, RCC_CR_HSERDY, RCC_CR_HSERDY, CLK_SPINS_OSC) != HAAC_OK) {
        out->timeouts |= CLK_TO_HSE;
        reg_clear(RCC_CR, RCC_CR_HSEON);
        src_hz = BOARD_HSI_HZ;
        pllsrc = 0u;
        src = PORT_CLK_PLL_HSI;
        if (port_wait_bits(RCC_CR, RCC_CR_HSIRDY, RCC_CR_HSIRDY, CLK_SPINS_OSC) != HAAC_OK) {
            out->timeouts |= CLK_TO_HSI;
            use_hsi(out);
            return;
        }
    }

#if CHIP_HAS_VOS
    /* regulator scale 1: needed above 144 MHz on the F405 */
    reg_set(RCC_APB1ENR, RCC_APB1ENR_PWREN);
    (void)reg_read(RCC_APB1ENR); /* read back: the enable takes effect before the access */
    reg_set(PWR_CR, PWR_CR_VOS);
#endif

    /* 2. the PLL (must be off while configured) */
    reg_clear(RCC_CR, RCC_CR_PLLON);
    pllm = src_hz / BOARD_PLL_IN_HZ;
    reg_write(RCC_PLLCFGR, (pllm << RCC_PLLCFGR_PLLM_SHIFT) | (BOARD_PLLN << RCC_PLLCFGR_PLLN_SHIFT) |
                               (0u << RCC_PLLCFGR_PLLP_SHIFT) /* /2 */ | pllsrc |
                               (BOARD_PLLQ << RCC_PLLCFGR_PLLQ_SHIFT));
    reg_set(RCC_CR, RCC_CR_PLLON);
    if (port_wait_bits(RCC_CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY, CLK_SPINS_OSC) != HAAC_OK) {
        out->timeouts |= CLK_TO_PLL;
        reg_clear(RCC_CR, RCC_CR_PLLON);
        use_hsi(out);
        return;
    }

    /* 3. bus dividers first, then flash latency, then the switch */
    reg_modify(RCC_CFGR,
               (7u << RCC_CFGR_PPRE1_SHIFT) | (7u << RCC_CFGR_PPRE2_SHIFT) | (0xFu << RCC_CFGR_HPRE_SHIFT),
               (ppre_bits(BOARD_APB1_DIV) << RCC_CFGR_PPRE1_SHIFT) |
                   (ppre_bits(BOARD_APB2_DIV) << RCC_CFGR_PPRE2_SHIFT));
    if (set_flash_ws(BOARD_SYSCLK_HZ) != HAAC_OK) {
        out->timeouts |= CLK_TO_FLASH;
        (void)set_flash_ws(BOARD_HSI_HZ);
        reg_clear(RCC_CR, RCC_CR_PLLON);
        use_hsi(out);
        return;
    }
    reg_modify(RCC_CFGR, RCC_CFGR_SW_MASK, RCC_CFGR_SW_PLL);
    if (port_wait_bits(RCC_CFGR, 3u << RCC_CFGR_SWS_SHIFT, RCC_CFGR_SW_PLL << RCC_CFGR_SWS_SHIFT,
                       CLK_SPINS_OSC) != HAAC_OK) {
        out->timeouts |= CLK_TO_SWITCH;
        use_hsi(out);
        return;
    }
    fill(out, src, BOARD_SYSCLK_HZ, BOARD_APB1_DIV, BOARD_APB2_DIV);
}

uint32_t port_reset_cause(void)
{
    static const uint32_t flag[] = {RCC_CSR_IWDGRSTF, RCC_CSR_WWDGRSTF, RCC_CSR_SFTRSTF, RCC_CSR_PORRSTF,
                                    RCC_CSR_PINRSTF,  RCC_CSR_BORRSTF,  RCC_CSR_LPWRRSTF};
    static const uint32_t cause[] = {PORT_RESET_WATCHDOG, PORT_RESET_WINDOW_WATCHDOG, PORT_RESET_SOFTWARE,
                                     PORT_RESET_POWER_ON, PORT_RESET_PIN,             PORT_RESET_BROWN_OUT,
                                     PORT_RESET_LOW_POWER};
    uint32_t csr = reg_read(RCC_CSR);
    uint32_t res = 0u;
    uint32_t i;

    reg_set(RCC_CSR, RCC_CSR_RMVF);
    for (i = 0u; i < sizeof flag / sizeof flag[0]; i++) {
        if ((csr & flag[i]) != 0u) {
            res |= cause[i];
        }
    }
    return res;
}
