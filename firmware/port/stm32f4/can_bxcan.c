/*
 * can_bxcan.c - hal_can.h on the STM32 bxCAN (CAN1, RM0090 chapter 32).
 *
 * Receive: acceptance filters in 16-bit mask mode route the accepted standard
 * data frames to FIFO 0; the FIFO 0 interrupt (priority PORT_PRIO_CAN) moves
 * each frame into a 32-entry single-producer/single-consumer ring, and
 * hal_can_recv() hands them out in the application context (the tick ISR).
 * The ring indices are free-running 32-bit counters: the producer only
 * writes head, the consumer only writes tail, so no lock is needed on a
 * single core; a full ring drops the new frame and counts it.
 * Transmit: straight into one of the three hardware mailboxes, in request
 * order (TXFP); none free = HAAC_EOVERFLOW, counted. hal_can_send is called
 * from one context only (the tick ISR).
 * Errors: automatic bus-off recovery (ABOM); the status-change interrupt
 * counts bus-off events; while bus-off, recv/send return HAAC_EIO.
 *
 * Bit timing: computed from the running pclk1 for the requested rate, the
 * prescaler chosen for a sample point nearest 87.5 % (CiA 301), SJW 1 tq.
 * 42 MHz, 1 Mbit/s: BRP 3, 14 tq = 1 + 11 + 2, sample point 85.7 %.
 * 30 MHz (F205), 1 Mbit/s: BRP 2, 15 tq = 1 + 12 + 2, sample point 86.7 %.
 */
#include <stddef.h>
#include <string.h>
#include "stm32f4_regs.h"
#include "board.h"
#include "port_can.h"
#include "port_irq.h"

#define CAN_RING_LEN 32u /* power of two */

struct hal_can {
    hal_can_frame_t ring[CAN_RING_LEN];
    volatile uint32_t head; /* written by the RX ISR only     */
    volatile uint32_t tail; /* written by hal_can_recv only   */
    volatile uint32_t rx_frames;
    volatile uint32_t rx_ring_overflow;
    volatile uint32_t rx_fifo_overrun;
    volatile uint32_t bus_off_events;
    volatile uint32_t esr;
    uint32_t tx_frames;
    uint32_t tx_dropped;
    uint8_t ready;
};

hal_can_t port_can;

typedef struct {
    uint32_t brp; /* prescaler, 1..1024 */
    uint32_t bs1; /* 1..16 tq */
    uint32_t bs2; /* 1..8 tq  */
} can_timing_t;

/* Best bit timing for pclk1_hz / bitrate, or HAAC_EUNSUPPORTED if no exact
 * one exists with 8..25 time quanta. */
static haac_err_t can_timing(uint32_t pclk1_hz, uint32_t bitrate, can_timing_t *t)
{
    uint32_t brp;
    uint32_t best_err = 0xFFFFFFFFu;

    for (brp = 1u; brp <= 1024u; brp++) {
        uint32_t ntq;
        uint32_t bs1;
        uint32_t bs2;
        uint32_t sp_permille;
        uint32_t err;

        if (pclk1_hz % (brp * bitrate) != 0u) {
            continue;
        }
        ntq = pclk1_hz / (brp * bitrate);
        if (ntq < 8u || ntq > 25u) {
            continue;
        }
        /* sample point after sync + bs1: aim at 87.5 % */
        bs1 = (ntq * 875u + 500u) / 1000u - 1u;
        if (bs1 > 16u) {
            bs1 = 16u;
        }
        bs2 = ntq - 1u - bs1;
        if (bs2 < 1u || bs2 > 8u) {
            continue;
        }
        sp_permille = (1u + bs1) * 1000u / ntq;
        err = sp_permille > 875u ? sp_permille - 875u : 875u - sp_permille;
        if (err < best_err) {
            best_err = err;
            t->brp = brp;
            t->bs1 = bs1;
            t->bs2 = bs2;
        }
    }
    return best_err == 0xFFFFFFFFu ? HAAC_EUNSUPPORTED : HAAC_OK;
}

/* 16-bit filter word: STID[10:0] in bits 15..5, RTR bit 4, IDE bit 3. */
static uint32_t filt16(uint32_t id, uint32_t rtr, uint32_t ide)
{
    return (id << 5) | (rtr << 4) | (ide << 3);
}

haac_err_t port_can_init(hal_can_t *can, const port_clocks_t *clk, const port_can_config_t *cfg)
{
    can_timing_t t;
    uint32_t spins;
    uint32_t bank;
    uint32_t banks;
    haac_err_t err;
    uint32_t i;

    if (can == NULL || clk == NULL || cfg == NULL || cfg->n_filters == 0u ||
        cfg->n_filters > PORT_CAN_MAX_FILTERS || cfg->bitrate_bps < 125000u ||
        cfg->bitrate_bps > 1000000u) {
        return HAAC_EINVAL;
    }
    for (i = 0; i < cfg->n_filters; i++) {
        if (cfg->filter[i].id > HAL_CAN_STD_ID_MAX || cfg->filter[i].mask > HAL_CAN_STD_ID_MAX) {
            return HAAC_EINVAL;
        }
    }
    memset(can, 0, sizeof *can);
    err = can_timing(clk->pclk1_hz, cfg->bitrate_bps, &t);
    if (err != HAAC_OK) {
        return err;
    }

    reg_set(RCC_AHB1ENR, RCC_AHB1ENR_GPIOBEN);
    reg_set(RCC_APB1ENR, RCC_APB1ENR_CAN1EN);
    (void)reg_read(RCC_APB1ENR);
    /* PB8 (RX), PB9 (TX): alternate function 9 */
    reg_modify(GPIO_MODER(GPIOB_BASE), (3u << 16) | (3u << 18), (GPIO_MODE_AF << 16) | (GPIO_MODE_AF << 18));
    reg_modify(GPIO_AFRH(GPIOB_BASE), 0xFFu, (9u << 0) | (9u << 4));
    reg_set(GPIO_OSPEEDR(GPIOB_BASE), 2u << 18);

    /* initialisation mode: leave sleep, request init, wait for INAK.
     * Entering it takes one bit time once the bus is idle (11 recessive
     * bits); allow 10 ms. */
    spins = port_spins_us(clk, 10000u);
    reg_modify(CAN_MCR, CAN_MCR_SLEEP, CAN_MCR_INRQ);
    if (port_wait_bits(CAN_MSR, CAN_MSR_INAK | CAN_MSR_SLAK, CAN_MSR_INAK, spins) != HAAC_OK) {
        return HAAC_ETIMEOUT;
    }
    reg_write(CAN_MCR, CAN_MCR_INRQ | CAN_MCR_ABOM | CAN_MCR_TXFP | CAN_MCR_DBF);
    reg_write(CAN_BTR, ((t.brp - 1u) << CAN_BTR_BRP_SHIFT) | ((t.bs1 - 1u) << CAN_BTR_TS1_SHIFT) |
                           ((t.bs2 - 1u) << CAN_BTR_TS2_SHIFT) | (0u << CAN_BTR_SJW_SHIFT));

    /* filters: two id/mask pairs per bank, 16-bit scale, mask mode, FIFO 0.
     * The mask also requires RTR = 0 and IDE = 0: only standard data frames.
     * An odd count repeats the last pair. */
    banks = (cfg->n_filters + 1u) / 2u;
    reg_set(CAN_FMR, CAN_FMR_FINIT);
    for (bank = 0; bank < banks; bank++) {
        const port_can_filter_t *a = &cfg->filter[2u * bank];
        const port_can_filter_t *b = (2u * bank + 1u < cfg->n_filters) ? a + 1 : a;
        uint32_t bit = 1u << bank;
        reg_clear(CAN_FA1R, bit);
        reg_clear(CAN_FM1R, bit);
        reg_clear(CAN_FS1R, bit);
        reg_clear(CAN_FFA1R, bit);
        reg_write(CAN_FR1(bank), filt16(a->id, 0u, 0u) | (filt16(a->mask, 1u, 1u) << 16));
        reg_write(CAN_FR2(bank), filt16(b->id, 0u, 0u) | (filt16(b->mask, 1u, 1u) << 16));
        reg_set(CAN_FA1R, bit);
    }
    reg_clear(CAN_FMR, CAN_FMR_FINIT);

    reg_write(CAN_IER, CAN_IER_FMPIE0 | CAN_IER_FOVIE0 | CAN_IER_BOFIE | CAN_IER_ERRIE);
    /* normal mode: the controller joins the bus after 11 recessive bits */
    reg_clear(CAN_MCR, CAN_MCR_INRQ);
    if (port_wait_bits(CAN_MSR, CAN_MSR_INAK, 0u, spins) != HAAC_OK) {
        reg_write(CAN_IER, 0u);
        return HAAC_ETIMEOUT;
    }
    can->ready = 1u;
    nvic_enable(IRQ_CAN1_RX0, PORT_PRIO_CAN);
    nvic_enable(IRQ_CAN1_SCE, PORT_PRIO_CAN);
    return HAAC_OK;
}

static int can_bus_off(const hal_can_t *can)
{
    return !can->ready || (reg_read(CAN_ESR) & CAN_ESR_BOFF) != 0u;
}

haac_err_t hal_can_send(hal_can_t *can, const hal_can_frame_t *f)
{
    uint32_t tsr;
    uint32_t mb;
    uint32_t lo = 0u;
    uint32_t hi = 0u;
    uint32_t i;

    if (can == NULL || f == NULL || f->id > HAL_CAN_STD_ID_MAX || f->dlc > HAL_CAN_MAX_DLC) {
        return HAAC_EINVAL;
    }
    if (can_bus_off(can)) {
        return HAAC_EIO;
    }
    tsr = reg_read(CAN_TSR);
    if ((tsr & CAN_TSR_TME_MASK) == 0u) {
        can->tx_dropped++;
        return HAAC_EOVERFLOW;
    }
    mb = (tsr >> CAN_TSR_CODE_SHIFT) & 3u; /* the next empty mailbox */
    for (i = 0; i < 4u && i < f->dlc; i++) {
        lo |= (uint32_t)f->data[i] << (8u * i);
    }
    for (i = 4u; i < f->dlc; i++) {
        hi |= (uint32_t)f->data[i] << (8u * (i - 4u));
    }
    reg_write(CAN_TDTR(mb), f->dlc);
    reg_write(CAN_TDLR(mb), lo);
    reg_write(CAN_TDHR(mb), hi);
    reg_write(CAN_TIR(mb), (f->id << CAN_TIR_STID_SHIFT) | CAN_TIR_TXRQ);
    can->tx_frames++;
    return HAAC_OK;
}

haac_err_t hal_can_recv(hal_can_t *can, hal_can_frame_t *f)
{
    uint32_t tail;

    if (can == NULL || f == NULL) {
        return HAAC_EINVAL;
    }
    tail = can->tail;
    if (tail == can->head) {
        return can_bus_off(can) ? HAAC_EIO : HAAC_EAGAIN;
    }
    *f = can->ring[tail & (CAN_RING_LEN - 1u)];
    /* the copy completes before the slot is given back */
    cpu_dmb();
    can->tail = tail + 1u;
    return HAAC_OK;
}

void port_can_stats(const hal_can_t *can, port_can_stats_t *out)
{
    out->rx_frames = can->rx_frames;
    out->rx_ring_overflow = can->rx_ring_overflow;
    out->rx_fifo_overrun = can->rx_fifo_overrun;
    out->tx_frames = can->tx_frames;
    out->tx_dropped = can->tx_dropped;
    out->bus_off_events = can->bus_off_events;
    out->esr = can->ready ? reg_read(CAN_ESR) : 0u;
}

void CAN1_RX0_IRQHandler(void);
void CAN1_SCE_IRQHandler(void);

/* FIFO 0 message pending or overrun. */
void CAN1_RX0_IRQHandler(void)
{
    hal_can_t *can = &port_can;
    uint32_t guard;

    if ((reg_read(CAN_RF0R) & CAN_RF0R_FOVR0) != 0u) {
        can->rx_fifo_overrun++;
        reg_write(CAN_RF0R, CAN_RF0R_FOVR0); /* rc_w1 */
    }
    /* at most the 3 FIFO entries per call, so a stuck FMP cannot hang here */
    for (guard = 0; guard < 3u && (reg_read(CAN_RF0R) & CAN_RF0R_FMP0_MASK) != 0u; guard++) {
        uint32_t rir = reg_read(CAN_RI0R);
        uint32_t rdtr = reg_read(CAN_RDT0R);
        uint32_t lo = reg_read(CAN_RDL0R);
        uint32_t hi = reg_read(CAN_RDH0R);
        uint32_t head = can->head;

        reg_write(CAN_RF0R, CAN_RF0R_RFOM0); /* release the output mailbox */
        if ((rir & (CAN_RIR_IDE | CAN_RIR_RTR)) != 0u) {
            continue; /* the filters admit neither; defensive */
        }
        if (head - can->tail >= CAN_RING_LEN) {
            can->rx_ring_overflow++;
            continue;
        } else {
            hal_can_frame_t *f = &can->ring[head & (CAN_RING_LEN - 1u)];
            uint32_t dlc = rdtr & 0xFu;
            uint32_t i;
            f->id = rir >> CAN_RIR_STID_SHIFT;
            f->dlc = (uint8_t)(dlc > 8u ? 8u : dlc);
            for (i = 0; i < 4u; i++) {
                f->data[i] = (uint8_t)(lo >> (8u * i));
                f->data[4u + i] = (uint8_t)(hi >> (8u * i));
            }
        }
        cpu_dmb(); /* the frame is stored before it is published */
        can->head = head + 1u;
        can->rx_frames++;
    }
}

/* Status change / error: count bus-off, keep the last error status. */
void CAN1_SCE_IRQHandler(void)
{
    uint32_t esr = reg_read(CAN_ESR);

    port_can.esr = esr;
    if ((esr & CAN_ESR_BOFF) != 0u) {
        port_can.bus_off_events++;
    }
    reg_write(CAN_MSR, CAN_MSR_ERRI); /* rc_w1 */
}
