/*
 * can_bxcan.c - hal_can.h on the STM32 bxCAN (CAN1, RM0090 chapter 32).
 *
 * Receive: acceptance filters in 16-bit mask mode route the accepted standard
 * data frames to FIFO 0; the FIFO 0 interrupt (priority PORT_PRIO_CAN) moves
 * each frame into a 32-entry single-producer/single-consumer ring, and
 * hal_can_recv() hands them out in the application context (the tick ISR).
 * The ring indices are free-running 32-bit counters: the producer only
 * writes head, the consumer only writes tail, with a barrier between index
 * and slot on both sides; a full ring drops the new frame and counts it.
 *
 * Transmit: a 16-entry queue in front of the three mailboxes. The mailboxes
 * go out by identifier (TXFP = 0), and the queue feeds them its most
 * important frame first (lowest identifier, oldest first among equal ones),
 * from hal_can_send and from the mailbox-empty interrupt (TMEIE, priority
 * PORT_PRIO_CAN). A frame never shares the mailboxes with another of its
 * identifier, so one identifier's frames keep their order. A full queue
 * drops its least important frame for a more important one (the Torque
 * frame displaces telemetry), else the new frame (HAAC_EOVERFLOW); every
 * drop is counted. The queue is shared between hal_can_send (the tick's
 * context) and the interrupt: it changes only with interrupts masked.
 *
 * Errors: automatic bus-off recovery (ABOM: after 128 occurrences of 11
 * recessive bits). Entering bus-off aborts every pending mailbox and empties
 * the queue, so that no frame computed before the bus-off (a torque) goes
 * out after it; while bus-off, send/recv return HAAC_EIO. Entries into error
 * passive and bus-off are counted (status-change interrupt), and
 * hal_can_health reports them with TEC/REC.
 *
 * Bit timing: computed from the running pclk1 for the requested rate, the
 * prescaler chosen for a sample point nearest 87.5 % (CiA 301), SJW 2 tq.
 * 42 MHz, 1 Mbit/s: BRP 3, 14 tq = 1 + 11 + 2, sample point 85.7 %.
 * 30 MHz (F205), 1 Mbit/s: BRP 2, 15 tq = 1 + 12 + 2, sample point 86.7 %.
 * The oscillator tolerance of the timing (docs/mcu.md) is compared with the
 * accuracy of the clock actually running: a clock less accurate than the
 * bit timing tolerates keeps the controller off the bus.
 */
#include <stddef.h>
#include <string.h>
#include "stm32f4_regs.h"
#include "board.h"
#include "bxcan.h"
#include "irq.h"
#include "gpio.h"

#define CAN_PINS (GPIO_PIN(BOARD_CAN_RX_PIN) | GPIO_PIN(BOARD_CAN_TX_PIN))

#define CAN_RING_LEN 32u /* power of two */
#define CAN_TXQ_LEN 16u
#define CAN_MAILBOXES 3u

struct hal_can {
    hal_can_frame_t ring[CAN_RING_LEN];
    volatile uint32_t head; /* written by the RX ISR only     */
    volatile uint32_t tail; /* written by hal_can_recv only   */
    /* transmit queue and the identifier in each mailbox (interrupts masked) */
    hal_can_frame_t txq[CAN_TXQ_LEN];
    uint32_t txq_order[CAN_TXQ_LEN];
    uint32_t txq_n;
    uint32_t tx_order;
    uint32_t mb_id[CAN_MAILBOXES];
    /* counters */
    volatile uint32_t rx_frames;
    volatile uint32_t rx_ring_overflow;
    volatile uint32_t rx_fifo_overrun;
    volatile uint32_t tx_frames;
    volatile uint32_t tx_dropped;
    volatile uint32_t bus_off_events;
    volatile uint32_t error_passive_events;
    volatile uint8_t in_bus_off;  /* set by the status interrupt, cleared once BOFF is gone */
    volatile uint8_t in_passive;
    port_can_timing_t timing;
    uint8_t ready;
};

hal_can_t port_can;

void CAN1_TX_IRQHandler(void);
void CAN1_RX0_IRQHandler(void);
void CAN1_SCE_IRQHandler(void);

/* Best bit timing for pclk1_hz / bitrate (8..25 time quanta, sample point
 * nearest 87.5 %, SJW 2 where BS2 allows), or HAAC_EUNSUPPORTED. */
static haac_err_t can_timing(uint32_t pclk1_hz, uint32_t bitrate, port_can_timing_t *t)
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
            uint32_t sjw = bs2 < 2u ? bs2 : 2u;
            uint32_t ps = bs1 < bs2 ? bs1 : bs2;
            uint32_t c1 = ps * 1000000u / (2u * (13u * ntq - bs2));
            uint32_t c2 = sjw * 1000000u / (20u * ntq);
            best_err = err;
            t->brp = brp;
            t->bs1 = bs1;
            t->bs2 = bs2;
            t->sjw = sjw;
            t->sample_point_permille = sp_permille;
            t->tolerance_ppm = c1 < c2 ? c1 : c2;
        }
    }
    return best_err == 0xFFFFFFFFu ? HAAC_EUNSUPPORTED : HAAC_OK;
}

/* 16-bit filter word: STID[10:0] in bits 15..5, RTR bit 4, IDE bit 3. */
static uint32_t filt16(uint32_t id, uint32_t rtr, uint32_t ide)
{
    return (id << 5) | (rtr << 4) | (ide << 3);
}

/* At most PORT_CAN_MAX_FILTERS pairs of 11-bit values. */
static int filters_ok(const port_can_filter_t *filter, uint32_t n_filters)
{
    uint32_t i;

    if (n_filters > PORT_CAN_MAX_FILTERS || (n_filters != 0u && filter == NULL)) {
        return 0;
    }
    for (i = 0; i < n_filters; i++) {
        if (filter[i].id > HAL_CAN_STD_ID_MAX || filter[i].mask > HAL_CAN_STD_ID_MAX) {
            return 0;
        }
    }
    return 1;
}

/* In filter initialisation mode (reception off meanwhile): two id/mask
 * pairs per bank, 16-bit scale, mask mode, FIFO 0; the mask also requires
 * RTR = 0 and IDE = 0: only standard data frames. An odd count repeats the
 * last pair; the banks after the list are deactivated. */
static void load_filters(const port_can_filter_t *filter, uint32_t n_filters)
{
    uint32_t banks = (n_filters + 1u) / 2u;
    uint32_t bank;

    reg_set(CAN_FMR, CAN_FMR_FINIT);
    for (bank = 0; bank < PORT_CAN_MAX_FILTERS / 2u; bank++) {
        uint32_t bit = 1u << bank;
        reg_clear(CAN_FA1R, bit);
        if (bank < banks) {
            const port_can_filter_t *a = &filter[2u * bank];
            const port_can_filter_t *b = (2u * bank + 1u < n_filters) ? a + 1 : a;
            reg_clear(CAN_FM1R, bit);
            reg_clear(CAN_FS1R, bit);
            reg_clear(CAN_FFA1R, bit);
            reg_write(CAN_FR1(bank), filt16(a->id, 0u, 0u) | (filt16(a->mask, 1u, 1u) << 16));
            reg_write(CAN_FR2(bank), filt16(b->id, 0u, 0u) | (filt16(b->mask, 1u, 1u) << 16));
            reg_set(CAN_FA1R, bit);
        }
    }
    reg_clear(CAN_FMR, CAN_FMR_FINIT);
}

haac_err_t port_can_set_filters(hal_can_t *can, const port_can_filter_t *filter, uint32_t n_filters)
{
    if (can == NULL || !filters_ok(filter, n_filters)) {
        return HAAC_EINVAL;
    }
    if (!can->ready) {
        return HAAC_EIO;
    }
    load_filters(filter, n_filters);
    return HAAC_OK;
}

/* Back to initialisation mode, interrupts off: the controller neither
 * sends nor acknowledges anything. */
static void can_stay_off(void)
{
    reg_write(CAN_IER, 0u);
    reg_set(CAN_MCR, CAN_MCR_INRQ);
}

haac_err_t port_can_init(hal_can_t *can, const port_clocks_t *clk, const port_can_config_t *cfg)
{
    port_can_timing_t t;
    uint32_t spins;
    haac_err_t err;

    if (can == NULL || clk == NULL || cfg == NULL || !filters_ok(cfg->filter, cfg->n_filters) ||
        cfg->bitrate_bps < 125000u || cfg->bitrate_bps > 1000000u) {
        return HAAC_EINVAL;
    }
    memset(can, 0, sizeof *can);
    memset(&t, 0, sizeof t);
    err = can_timing(clk->pclk1_hz, cfg->bitrate_bps, &t);
    can->timing = t;
    if (err != HAAC_OK) {
        return err;
    }
    if (clk->accuracy_ppm > t.tolerance_ppm) {
        /* the controller stays in sleep mode after reset: off the bus */
        return HAAC_EUNSUPPORTED;
    }

    reg_set(RCC_AHB1ENR, RCC_AHB1ENR_GPIOEN(BOARD_CAN_PORT));
    reg_set(RCC_APB1ENR, RCC_APB1ENR_CAN1EN);
    (void)reg_read(RCC_APB1ENR);
    /* RX, TX (board.h): the board's alternate function; TX fast */
    gpio_set_mode(BOARD_CAN_PORT, CAN_PINS, GPIO_MODE_AF);
    gpio_set_af(BOARD_CAN_PORT, CAN_PINS, BOARD_CAN_AF);
    reg_set(GPIO_OSPEEDR(BOARD_CAN_PORT), GPIO_F2(GPIO_PIN(BOARD_CAN_TX_PIN), 2u));

    /* initialisation mode: leave sleep, request init, wait for INAK.
     * Entering it takes one bit time once the bus is idle (11 recessive
     * bits); allow 10 ms. */
    spins = port_spins_us(clk, 10000u);
    reg_modify(CAN_MCR, CAN_MCR_SLEEP, CAN_MCR_INRQ);
    if (port_wait_bits(CAN_MSR, CAN_MSR_INAK | CAN_MSR_SLAK, CAN_MSR_INAK, spins) != HAAC_OK) {
        can_stay_off();
        return HAAC_ETIMEOUT;
    }
    reg_write(CAN_MCR, CAN_MCR_INRQ | CAN_MCR_ABOM | CAN_MCR_DBF); /* TXFP = 0: by identifier */
    reg_write(CAN_BTR, ((t.brp - 1u) << CAN_BTR_BRP_SHIFT) | ((t.bs1 - 1u) << CAN_BTR_TS1_SHIFT) |
                           ((t.bs2 - 1u) << CAN_BTR_TS2_SHIFT) | ((t.sjw - 1u) << CAN_BTR_SJW_SHIFT));

    load_filters(cfg->filter, cfg->n_filters);

    reg_write(CAN_IER, CAN_IER_TMEIE | CAN_IER_FMPIE0 | CAN_IER_FOVIE0 | CAN_IER_EPVIE | CAN_IER_BOFIE |
                           CAN_IER_ERRIE);
    /* normal mode: the controller joins the bus after 11 recessive bits */
    reg_clear(CAN_MCR, CAN_MCR_INRQ);
    if (port_wait_bits(CAN_MSR, CAN_MSR_INAK, 0u, spins) != HAAC_OK) {
        /* not joined in time (no clock, or a bus held dominant): it would
         * join by itself later and acknowledge frames nobody reads */
        can_stay_off();
        return HAAC_ETIMEOUT;
    }
    can->ready = 1u;
    nvic_enable(IRQ_CAN1_TX, PORT_PRIO_CAN);
    nvic_enable(IRQ_CAN1_RX0, PORT_PRIO_CAN);
    nvic_enable(IRQ_CAN1_SCE, PORT_PRIO_CAN);
    return HAAC_OK;
}

void port_can_timing(const hal_can_t *can, port_can_timing_t *out) { *out = can->timing; }

static int can_bus_off(const hal_can_t *can)
{
    return !can->ready || (reg_read(CAN_ESR) & CAN_ESR_BOFF) != 0u;
}

/* ---- transmit queue (callers mask interrupts) ---- */

static void mailbox_load(hal_can_t *can, uint32_t mb, const hal_can_frame_t *f)
{
    uint32_t lo = 0u;
    uint32_t hi = 0u;
    uint32_t i;

    for (i = 0; i < 4u && i < f->dlc; i++) {
        lo |= (uint32_t)f->data[i] << (8u * i);
    }
    for (i = 4u; i < f->dlc; i++) {
        hi |= (uint32_t)f->data[i] << (8u * (i - 4u));
    }
    can->mb_id[mb] = f->id;
    reg_write(CAN_TDTR(mb), f->dlc);
    reg_write(CAN_TDLR(mb), lo);
    reg_write(CAN_TDHR(mb), hi);
    reg_write(CAN_TIR(mb), (f->id << CAN_TIR_STID_SHIFT) | CAN_TIR_TXRQ);
}

/* Free mailboxes take the queue's most important frames whose identifier
 * is not already in a mailbox. */
static void tx_refill(hal_can_t *can)
{
    uint32_t tsr = reg_read(CAN_TSR);
    uint32_t mb;

    for (mb = 0; mb < CAN_MAILBOXES && can->txq_n > 0u; mb++) {
        int best = -1;
        uint32_t i;

        if ((tsr & CAN_TSR_TME(mb)) == 0u) {
            continue;
        }
        for (i = 0; i < can->txq_n; i++) {
            uint32_t id = can->txq[i].id;
            uint32_t m;
            int busy = 0;
            for (m = 0; m < CAN_MAILBOXES; m++) {
                if ((tsr & CAN_TSR_TME(m)) == 0u && can->mb_id[m] == id) {
                    busy = 1;
                }
            }
            if (busy) {
                continue;
            }
            if (best < 0 || id < can->txq[best].id ||
                (id == can->txq[best].id && can->txq_order[i] - can->txq_order[best] > 0x80000000u)) {
                best = (int)i;
            }
        }
        if (best < 0) {
            return;
        }
        mailbox_load(can, mb, &can->txq[best]);
        tsr &= ~CAN_TSR_TME(mb);
        can->txq_n--;
        can->txq[best] = can->txq[can->txq_n];
        can->txq_order[best] = can->txq_order[can->txq_n];
    }
}

haac_err_t hal_can_send(hal_can_t *can, const hal_can_frame_t *f)
{
    haac_err_t err = HAAC_OK;
    uint32_t primask;
    uint32_t slot;

    if (can == NULL || f == NULL || f->id > HAL_CAN_STD_ID_MAX || f->dlc > HAL_CAN_MAX_DLC) {
        return HAAC_EINVAL;
    }
    if (can_bus_off(can)) {
        return HAAC_EIO;
    }
    primask = irq_save();
    slot = can->txq_n;
    if (slot == CAN_TXQ_LEN) {
        /* full: the least important queued frame (highest id, newest) */
        uint32_t i;
        slot = 0u;
        for (i = 1u; i < CAN_TXQ_LEN; i++) {
            if (can->txq[i].id > can->txq[slot].id ||
                (can->txq[i].id == can->txq[slot].id && can->txq_order[i] - can->txq_order[slot] < 0x80000000u)) {
                slot = i;
            }
        }
        if (can->txq[slot].id <= f->id) {
            err = HAAC_EOVERFLOW; /* f is the least important: refused (the caller counts it) */
        } else {
            can->tx_dropped++; /* the displaced frame */
        }
    } else {
        can->txq_n++;
    }
    if (err == HAAC_OK) {
        can->txq[slot] = *f;
        memset(&can->txq[slot].data[f->dlc], 0, HAL_CAN_MAX_DLC - f->dlc);
        can->txq_order[slot] = can->tx_order++;
        tx_refill(can);
    }
    irq_restore(primask);
    return err;
}

haac_err_t hal_can_recv(hal_can_t *can, hal_can_frame_t *f)
{
    uint32_t tail;
    uint32_t head;

    if (can == NULL || f == NULL) {
        return HAAC_EINVAL;
    }
    tail = can->tail;
    head = can->head;
    if (tail == head) {
        return can_bus_off(can) ? HAAC_EIO : HAAC_EAGAIN;
    }
    cpu_dmb(); /* the slot is read after head says it is published */
    *f = can->ring[tail & (CAN_RING_LEN - 1u)];
    cpu_dmb(); /* the copy completes before the slot is given back */
    can->tail = tail + 1u;
    return HAAC_OK;
}

/* The status interrupt sets in_bus_off/in_passive; they are cleared here
 * once the controller has left the state. */
static void error_states_seen(hal_can_t *can, uint32_t esr)
{
    if (can->in_bus_off && (esr & CAN_ESR_BOFF) == 0u) {
        can->in_bus_off = 0u;
    }
    if (can->in_passive && (esr & CAN_ESR_EPVF) == 0u) {
        can->in_passive = 0u;
    }
}

void hal_can_health(hal_can_t *can, hal_can_health_t *out)
{
    uint32_t esr = can->ready ? reg_read(CAN_ESR) : 0u;
    uint32_t tsr = can->ready ? reg_read(CAN_TSR) : 0xFFFFFFFFu;
    uint32_t mb;

    error_states_seen(can, esr);
    memset(out, 0, sizeof *out);
    out->tx_queued = can->txq_n;
    for (mb = 0; mb < CAN_MAILBOXES; mb++) {
        out->tx_queued += (tsr & CAN_TSR_TME(mb)) == 0u; /* a mailbox not empty: pending */
    }
    if (!can->ready) {
        out->state = HAL_CAN_OFF;
    } else if ((esr & CAN_ESR_BOFF) != 0u) {
        out->state = HAL_CAN_BUS_OFF;
    } else if ((esr & CAN_ESR_EPVF) != 0u) {
        out->state = HAL_CAN_ERROR_PASSIVE;
    } else {
        out->state = HAL_CAN_ERROR_ACTIVE;
    }
    out->tec = (uint8_t)(esr >> CAN_ESR_TEC_SHIFT);
    out->rec = (uint8_t)(esr >> CAN_ESR_REC_SHIFT);
    out->error_passive_events = can->error_passive_events;
    out->bus_off_events = can->bus_off_events;
    out->tx_dropped = can->tx_dropped;
    out->rx_dropped = can->rx_ring_overflow + can->rx_fifo_overrun;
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

/* Mailbox finished (sent, or aborted): count it, feed the next frames. */
void CAN1_TX_IRQHandler(void)
{
    hal_can_t *can = &port_can;
    uint32_t tsr = reg_read(CAN_TSR);
    uint32_t clear = 0u;
    uint32_t mb;

    for (mb = 0; mb < CAN_MAILBOXES; mb++) {
        if ((tsr & CAN_TSR_RQCP(mb)) != 0u) {
            clear |= CAN_TSR_RQCP(mb);
            if ((tsr & CAN_TSR_TXOK(mb)) != 0u) {
                can->tx_frames++;
            } else {
                can->tx_dropped++; /* aborted at bus-off */
            }
        }
    }
    reg_write(CAN_TSR, clear); /* rc_w1: RQCP clears TXOK, ALST, TERR too */
    if ((reg_read(CAN_ESR) & CAN_ESR_BOFF) == 0u) {
        tx_refill(can);
    }
}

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

/* Status change: error passive or bus-off entered. At bus-off every pending
 * mailbox is aborted and the queue emptied (counted as dropped). */
void CAN1_SCE_IRQHandler(void)
{
    hal_can_t *can = &port_can;
    uint32_t esr = reg_read(CAN_ESR);

    error_states_seen(can, esr);
    if ((esr & CAN_ESR_EPVF) != 0u && !can->in_passive) {
        can->in_passive = 1u;
        can->error_passive_events++;
    }
    if ((esr & CAN_ESR_BOFF) != 0u && !can->in_bus_off) {
        can->in_bus_off = 1u;
        can->bus_off_events++;
        reg_write(CAN_TSR, CAN_TSR_ABRQ(0u) | CAN_TSR_ABRQ(1u) | CAN_TSR_ABRQ(2u));
        can->tx_dropped += can->txq_n;
        can->txq_n = 0u;
    }
    reg_write(CAN_MSR, CAN_MSR_ERRI); /* rc_w1 */
}
