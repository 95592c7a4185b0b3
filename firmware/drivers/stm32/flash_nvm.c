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
 * every period, written into a free bxCAN mailbox (APB1 is not stalled);
 * with a hold, the loop also takes the update's data from FIFO 0 into RAM
 * and acknowledges it (flash_nvm.h).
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

/* Put a frame into a free mailbox, unless one already holds its identifier
 * (the order of an identifier's frames stays); 1 when queued. */
FLASH_RAMFUNC static int mailbox_put(uint32_t tir, uint32_t tdtr, uint32_t tdlr, uint32_t tdhr)
{
    uint32_t tsr = FLASH_RD(CAN_TSR);
    uint32_t free_mb = 3u;
    uint32_t mb;

    for (mb = 0u; mb < 3u; mb++) {
        if ((tsr & CAN_TSR_TME(mb)) != 0u) {
            free_mb = free_mb == 3u ? mb : free_mb;
        } else if ((FLASH_RD(CAN_TIR(mb)) & ~0x1FFFFFu) == (tir & ~0x1FFFFFu)) {
            return 0;
        }
    }
    if (free_mb == 3u) {
        return 0;
    }
    FLASH_WR(CAN_TDTR(free_mb), tdtr);
    FLASH_WR(CAN_TDLR(free_mb), tdlr);
    FLASH_WR(CAN_TDHR(free_mb), tdhr);
    FLASH_WR(CAN_TIR(free_mb), tir | CAN_TIR_TXRQ);
    return 1;
}

/* The keep frame, when its period is due (and a mailbox takes it). */
FLASH_RAMFUNC static void keep_beat(port_flash_keep_t *k)
{
    uint32_t now = FLASH_RD(TIM_CNT(TIM5_BASE));

    if (now - k->last_us >= k->period_us) {
        uint32_t hi = k->tdhr_uptime ? k->uptime_base_ms + (now - k->base_us) / 1000u : k->tdhr;
        if (mailbox_put(k->tir, k->tdtr, k->tdlr, hi)) {
            k->sent++;
            k->last_us = now; /* else again at the next turn: the mailboxes are busy */
        }
    }
}

/* One received frame into the hold (port_flash_hold_t). */
FLASH_RAMFUNC static void hold_frame(port_flash_hold_t *h, uint32_t rir, uint32_t rdtr, uint32_t lo, uint32_t hi)
{
    uint32_t stid = rir >> CAN_RIR_STID_SHIFT;
    uint32_t dlc = rdtr & 0xFu;
    uint8_t behind = (uint8_t)(h->seq - (uint8_t)lo);
    uint32_t left;
    uint32_t n;
    uint32_t i;

    if ((rir & (CAN_RIR_IDE | CAN_RIR_RTR)) != 0u || dlc < 2u ||
        (stid != h->data_stid && (h->group_stid == 0u || stid != h->group_stid))) {
        h->frames_dropped++;
        return;
    }
    if (behind != 0u) {
        if (h->group_stid != 0u && behind <= FLASH_HOLD_BEHIND_FRAMES) {
            return; /* a frame it has: the host rewound the shared stream */
        }
        if (!h->nak_sent) { /* once per gap: the host resends from the offset */
            h->nak_sent = 1u;
            h->nak_due = 1u;
        }
        return;
    }
    left = h->total - (h->base + h->len);
    n = left < FLASH_HOLD_FRAME_BYTES ? left : FLASH_HOLD_FRAME_BYTES;
    if (n + 1u > dlc || n > h->cap - h->len) {
        h->frames_dropped++; /* short before the end, or no room: never acknowledged */
        return;
    }
    for (i = 0u; i < n; i++) {
        h->buf[h->len + i] = (uint8_t)(i < 3u ? lo >> (8u * (i + 1u)) : hi >> (8u * (i - 3u)));
    }
    h->len += n;
    h->seq++;
    h->nak_sent = 0u;
    h->frames_taken++;
    if (((h->base + h->len) % (FLASH_HOLD_ACK_EVERY * FLASH_HOLD_FRAME_BYTES) == 0u &&
         h->len + FLASH_HOLD_WINDOW_FRAMES * FLASH_HOLD_FRAME_BYTES <= h->cap) || h->base + h->len == h->total) {
        h->ack_to = h->base + h->len; /* the host's next window still fits */
    }
}

/* The hold: FIFO 0 emptied into it, then its answers (the begin ack, a NAK,
 * the latest ack), one identifier's frames in order. */
FLASH_RAMFUNC static void hold_service(port_flash_hold_t *h)
{
    uint32_t guard;

    if ((FLASH_RD(CAN_RF0R) & CAN_RF0R_FOVR0) != 0u) {
        h->fifo_overruns++;
        FLASH_WR(CAN_RF0R, CAN_RF0R_FOVR0);
    }
    for (guard = 0u; guard < 3u && !h->closed && (FLASH_RD(CAN_RF0R) & CAN_RF0R_FMP0_MASK) != 0u; guard++) {
        uint32_t rir = FLASH_RD(CAN_RI0R);
        uint32_t stid = rir >> CAN_RIR_STID_SHIFT;
        if ((rir & (CAN_RIR_IDE | CAN_RIR_RTR)) == 0u && (stid == h->stop_stid[0] || stid == h->stop_stid[1])) {
            h->closed = 1u; /* the host's next step: the drive's, after the hold */
            break;
        }
        hold_frame(h, rir, FLASH_RD(CAN_RDT0R), FLASH_RD(CAN_RDL0R), FLASH_RD(CAN_RDH0R));
        FLASH_WR(CAN_RF0R, CAN_RF0R_RFOM0);
    }
    if (h->begin_due) {
        h->begin_due = (uint8_t)!mailbox_put(h->ack_tir, h->ack_tdtr, h->begin_tdlr, h->base);
        return;
    }
    if (h->nak_due) {
        h->nak_due = (uint8_t)!mailbox_put(h->ack_tir, h->ack_tdtr, h->nak_tdlr, h->base + h->len);
        return;
    }
    if (h->ack_to != h->acked_to && mailbox_put(h->ack_tir, h->ack_tdtr, h->ack_tdlr, h->ack_to)) {
        h->acked_to = h->ack_to;
    }
}

/* The watchdog, the keep frame and the hold: no flash access inside. */
FLASH_RAMFUNC static void flash_service(port_flash_keep_t *k)
{
    FLASH_WR(IWDG_KR, IWDG_KEY_RELOAD);
    if (k != NULL && k->period_us > 0u) {
        keep_beat(k);
    }
    if (k != NULL && k->hold != NULL) {
        hold_service(k->hold);
    }
}

void port_flash_service(void) { flash_service(flash_keep); }

/* Start the erase set up in FLASH_CR and wait for it, serving the watchdog,
 * the keep frame and the hold; no flash access inside. SR at the end, or 0
 * on a timeout. */
FLASH_RAMFUNC static uint32_t flash_erase_wait(uint32_t cr, port_flash_keep_t *k)
{
    uint32_t n;

    FLASH_WR(FLASH_CR, cr | FLASH_CR_STRT);
    for (n = 0u; n < FLASH_ERASE_POLLS; n++) {
        uint32_t sr = FLASH_RD(FLASH_SR);
        if ((sr & FLASH_SR_BSY) == 0u) {
            return sr | FLASH_SR_EOP; /* EOP is set only with EOPIE; a cleared BSY is the end */
        }
        flash_service(k);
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
