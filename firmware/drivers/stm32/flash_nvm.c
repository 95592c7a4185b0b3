/*
 * flash_nvm.c - the stored parameters' two copies in the flash of the
 * STM32F405 (RM0090 section 3.6) and of the STM32F205 (RM0033 section 2.3:
 * the same interface and, on the 1 MiB parts, the same sectors): sectors 2
 * and 3, 16 KiB each (flash_layout.h, the one place of the layout), between
 * the bootloader and the slots and never erased by an update; each is
 * erased on its own, so a store rewrites one copy while the other stays
 * whole (store.h). The sector erase and word program are also the slots'
 * (flash_slot.c): port_flash_erase, port_flash_program.
 * Every operation unlocks FLASH_CR (KEY1, KEY2), runs with PSIZE x32, waits
 * for BSY to clear, checks the error flags and locks it again.
 * A sector erase takes about 1 s (2 s at most): the core stalls on every
 * fetch from flash meanwhile, interrupts included, so the wait runs from RAM
 * (.ramfunc) with interrupts masked and reloads the independent watchdog, whose
 * period is 100 ms. A word program (16 us) is waited for from flash.
 * A keep frame (port_flash_keep: the heartbeat) goes out from that RAM loop
 * every period, written into a free bxCAN mailbox (APB1 is not stalled).
 * After an erase the data cache is reset (RM0090 3.5.4: it may hold words of
 * the erased sector): DCEN off, DCRST set and cleared, DCEN back.
 */
#include <stddef.h>
#include "cortex_m.h"
#include "flash_nvm.h"
#include "stm32f4_regs.h"
#include "flash_layout.h"

#define FLASH_KEYR (FLASH_R_BASE + 0x04u)
#define FLASH_SR (FLASH_R_BASE + 0x0Cu)
#define FLASH_CR (FLASH_R_BASE + 0x10u)
#define FLASH_KEY1 0x45670123u
#define FLASH_KEY2 0xCDEF89ABu
#define FLASH_CR_PG (1u << 0)
#define FLASH_CR_SER (1u << 1)
#define FLASH_CR_SNB_SHIFT 3u
#define FLASH_CR_PSIZE_X32 (2u << 8)
#define FLASH_CR_STRT (1u << 16)
#define FLASH_CR_LOCK (1u << 31)
#define FLASH_ACR_DCRST (1u << 12)
#define FLASH_SR_EOP (1u << 0)
#define FLASH_SR_ERRORS 0xF2u /* OPERR, WRPERR, PGAERR, PGPERR, PGSERR */
#define FLASH_SR_BSY (1u << 16)
/* polls of SR: beyond the data sheet's worst case at 168 MHz (2 s erase, 100 us program) */
#define FLASH_ERASE_POLLS 200000000u
#define FLASH_PROGRAM_POLLS 100000u

#if defined(HAAC_PORT_BENCH) && HAAC_PORT_BENCH
/* the bench runs the code from the PC's memory, which an erase does not stall */
#define FLASH_RAMFUNC __attribute__((noinline))
#define FLASH_RD(a) reg_read(a)
#define FLASH_WR(a, v) reg_write((a), (v))
#else
/* .ramfunc: in the RAM image of .data (stm32f4.ld), copied by Reset_Handler; called through a
 * register (SRAM is out of BL's range) */
#define FLASH_RAMFUNC __attribute__((section(".ramfunc.flash_nvm"), noinline, long_call))
#define FLASH_RD(a) (*(volatile const uint32_t *)(uintptr_t)(a))
#define FLASH_WR(a, v) (*(volatile uint32_t *)(uintptr_t)(a) = (v))
#endif

hal_nvm_t port_nvm = {{(uint32_t)FLASH_LAYOUT_PARAM_A_BASE, (uint32_t)FLASH_LAYOUT_PARAM_B_BASE},
                      {(uint8_t)FLASH_LAYOUT_PARAM_A_SECTOR, (uint8_t)FLASH_LAYOUT_PARAM_B_SECTOR},
                      0u};

static port_flash_keep_t *flash_keep;

void port_flash_keep(port_flash_keep_t *keep) { flash_keep = keep; }

/* Start the erase set up in FLASH_CR and wait for it, reloading the
 * watchdog and sending the keep frame when due; no flash access inside.
 * SR at the end, or 0 on a timeout. */
FLASH_RAMFUNC static uint32_t flash_erase_wait(uint32_t cr, port_flash_keep_t *k)
{
    uint32_t n;

    FLASH_WR(FLASH_CR, cr | FLASH_CR_STRT);
    for (n = 0u; n < FLASH_ERASE_POLLS; n++) {
        uint32_t sr = FLASH_RD(FLASH_SR);
        if ((sr & FLASH_SR_BSY) == 0u) {
            return sr | FLASH_SR_EOP; /* EOP is set only with EOPIE; a cleared BSY is the end */
        }
        FLASH_WR(IWDG_KR, IWDG_KEY_RELOAD);
        if (k != NULL && k->period_us > 0u) {
            uint32_t now = FLASH_RD(TIM_CNT(TIM5_BASE));
            if (now - k->last_us >= k->period_us) {
                uint32_t tsr = FLASH_RD(CAN_TSR);
                uint32_t free_mb = 3u;
                uint32_t mb;
                for (mb = 0u; mb < 3u; mb++) {
                    if ((tsr & CAN_TSR_TME(mb)) != 0u) {
                        free_mb = free_mb == 3u ? mb : free_mb;
                    } else if ((FLASH_RD(CAN_TIR(mb)) & ~0x1FFFFFu) == (k->tir & ~0x1FFFFFu)) {
                        free_mb = 4u; /* its identifier is pending: the order stays */
                        break;
                    }
                }
                if (free_mb < 3u) {
                    uint32_t hi = k->tdhr_uptime ? k->uptime_base_ms + (now - k->base_us) / 1000u : k->tdhr;
                    FLASH_WR(CAN_TDTR(free_mb), k->tdtr);
                    FLASH_WR(CAN_TDLR(free_mb), k->tdlr);
                    FLASH_WR(CAN_TDHR(free_mb), hi);
                    FLASH_WR(CAN_TIR(free_mb), k->tir | CAN_TIR_TXRQ);
                    k->sent++;
                }
                k->last_us = now; /* all mailboxes busy: the next period */
            }
        }
    }
    return 0u;
}

static void flash_unlock(void)
{
    if ((reg_read(FLASH_CR) & FLASH_CR_LOCK) != 0u) {
        reg_write(FLASH_KEYR, FLASH_KEY1);
        reg_write(FLASH_KEYR, FLASH_KEY2);
    }
}

/* The end of an operation: HAAC_OK, or HAAC_EIO on an error flag (cleared) or a timeout. */
static haac_err_t flash_finish(uint32_t *errors, uint32_t sr)
{
    reg_write(FLASH_CR, FLASH_CR_LOCK);
    if (sr == 0u || (sr & FLASH_SR_ERRORS) != 0u) {
        reg_write(FLASH_SR, FLASH_SR_ERRORS | FLASH_SR_EOP);
        (*errors)++;
        return HAAC_EIO;
    }
    return HAAC_OK;
}

uint32_t hal_nvm_words(hal_nvm_t *nvm) { return nvm != NULL ? FLASH_NVM_WORDS : 0u; }

/* The data cache may hold words of an erased sector: reset it (DCRST is
 * written with the cache off, RM0090 3.5.4). */
static void dcache_reset(void)
{
    uint32_t acr = reg_read(FLASH_ACR);

    if ((acr & FLASH_ACR_DCEN) != 0u) {
        reg_write(FLASH_ACR, acr & ~FLASH_ACR_DCEN);
        reg_write(FLASH_ACR, (acr & ~FLASH_ACR_DCEN) | FLASH_ACR_DCRST);
        reg_write(FLASH_ACR, acr & ~(FLASH_ACR_DCEN | FLASH_ACR_DCRST));
        reg_write(FLASH_ACR, acr & ~FLASH_ACR_DCRST);
    }
}

haac_err_t port_flash_erase(uint32_t sector, uint32_t *errors)
{
    uint32_t cr;
    uint32_t sr;
    uint32_t primask;
    haac_err_t err;

    if (sector > 11u) {
        return HAAC_EINVAL;
    }
    flash_unlock();
    reg_write(FLASH_SR, FLASH_SR_ERRORS | FLASH_SR_EOP);
    cr = FLASH_CR_PSIZE_X32 | FLASH_CR_SER | (sector << FLASH_CR_SNB_SHIFT);
    reg_write(FLASH_CR, cr);
    primask = irq_save(); /* no vector fetch from flash while it is erased */
    sr = flash_erase_wait(cr, flash_keep);
    irq_restore(primask);
    err = flash_finish(errors, sr);
    dcache_reset();
    return err;
}

haac_err_t port_flash_program(uint32_t addr, uint32_t value, uint32_t *errors)
{
    uint32_t n;
    uint32_t sr = 0u;

    if ((addr & 3u) != 0u) {
        return HAAC_EINVAL;
    }
    flash_unlock();
    reg_write(FLASH_SR, FLASH_SR_ERRORS | FLASH_SR_EOP);
    reg_write(FLASH_CR, FLASH_CR_PSIZE_X32 | FLASH_CR_PG);
    reg_write(addr, value);
    for (n = 0u; n < FLASH_PROGRAM_POLLS; n++) {
        sr = reg_read(FLASH_SR);
        if ((sr & FLASH_SR_BSY) == 0u) {
            sr |= FLASH_SR_EOP;
            break;
        }
    }
    if (n == FLASH_PROGRAM_POLLS) {
        sr = 0u;
    }
    return flash_finish(errors, sr);
}

haac_err_t hal_nvm_erase(hal_nvm_t *nvm, uint8_t copy)
{
    if (nvm == NULL || copy > 1u) {
        return HAAC_EINVAL;
    }
    return port_flash_erase(nvm->sector[copy], &nvm->errors);
}

haac_err_t hal_nvm_program(hal_nvm_t *nvm, uint8_t copy, uint32_t word, uint32_t value)
{
    if (nvm == NULL || copy > 1u || word >= FLASH_NVM_WORDS) {
        return HAAC_EINVAL;
    }
    return port_flash_program(nvm->base[copy] + 4u * word, value, &nvm->errors);
}

haac_err_t hal_nvm_read(hal_nvm_t *nvm, uint8_t copy, uint32_t word, uint32_t *value)
{
    if (nvm == NULL || copy > 1u || word >= FLASH_NVM_WORDS || value == NULL) {
        return HAAC_EINVAL;
    }
    *value = reg_read(nvm->base[copy] + 4u * word);
    return HAAC_OK;
}

haac_err_t hal_nvm_flush(hal_nvm_t *nvm, uint8_t copy)
{
    (void)copy;
    return nvm != NULL ? HAAC_OK : HAAC_EINVAL; /* a programmed word is in the flash when BSY clears */
}
