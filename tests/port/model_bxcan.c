/*
 * model_bxcan.c - bxCAN (CAN1) of the STM32F405/F205 (RM0090 chapter 32,
 * RM0033 chapter 24), as a node on the modelled bus (canbus.h).
 *
 * Modelled: sleep/initialisation/normal modes with their acknowledge bits
 * (leaving initialisation waits for 11 recessive bits on the bus), the bit
 * timing register (the node's bit time from PCLK1 as the RCC model runs it,
 * its resynchronisation tolerance from TS1/TS2/SJW, silent mode), three
 * transmit mailboxes sent by identifier (TXFP = 0) or request order
 * (TXFP = 1), abort requests, automatic retransmission (NART), two receive
 * FIFOs of three with FULL/FOVR and the locked/overwrite modes (RFLM), the
 * filter banks of CAN1 (banks 0..CAN2SB-1; 16/32-bit scale, mask/list mode,
 * FIFO assignment, the manual's filter priority rules), TEC/REC and the
 * error flags in ESR, automatic (ABOM) or software bus-off recovery, and the
 * four interrupt lines (TX, RX0, RX1, SCE) with their enable bits.
 * Not modelled: time-triggered mode, loopback, wake-up, CAN2, the TIME
 * stamps (read 0), the FMI numbering of list-mode filters across banks is
 * approximate.
 */
#include <string.h>
#include "bench.h"
#include "canbus.h"
#include "models.h"

#define BASE 0x40006400u
#define IRQ_TX 19u
#define IRQ_RX0 20u
#define IRQ_RX1 21u
#define IRQ_SCE 22u
#define CAN1EN (1u << 25)

/* register offsets and bits (RM0090 32.9) */
#define MCR 0x000u
#define MSR 0x004u
#define TSR 0x008u
#define RF0R 0x00Cu
#define RF1R 0x010u
#define IER 0x014u
#define ESR 0x018u
#define BTR 0x01Cu
#define FMR 0x200u
#define FM1R 0x204u
#define FS1R 0x20Cu
#define FFA1R 0x214u
#define FA1R 0x21Cu

#define MCR_INRQ (1u << 0)
#define MCR_SLEEP (1u << 1)
#define MCR_TXFP (1u << 2)
#define MCR_RFLM (1u << 3)
#define MCR_NART (1u << 4)
#define MCR_ABOM (1u << 6)
#define MCR_TTCM (1u << 7)
#define MCR_RESET (1u << 15)
#define MSR_INAK (1u << 0)
#define MSR_SLAK (1u << 1)
#define MSR_ERRI (1u << 2)
#define IER_TMEIE (1u << 0)
#define IER_FMPIE0 (1u << 1)
#define IER_FFIE0 (1u << 2)
#define IER_FOVIE0 (1u << 3)
#define IER_FMPIE1 (1u << 4)
#define IER_FFIE1 (1u << 5)
#define IER_FOVIE1 (1u << 6)
#define IER_EWGIE (1u << 8)
#define IER_EPVIE (1u << 9)
#define IER_BOFIE (1u << 10)
#define IER_LECIE (1u << 11)
#define IER_ERRIE (1u << 15)
#define RFR_FULL (1u << 3)
#define RFR_FOVR (1u << 4)
#define RFR_RFOM (1u << 5)
#define BTR_LBKM (1u << 30)
#define BTR_SILM (1u << 31)
#define FMR_FINIT (1u << 0)

typedef enum { MB_EMPTY = 0, MB_PENDING = 1, MB_ON_BUS = 2 } mb_state_t;

typedef struct {
    uint32_t tir, tdtr, tdlr, tdhr;
    mb_state_t state;
    uint64_t order; /* request order, for TXFP = 1 */
    int abort;      /* abort requested while on the bus */
} mailbox_t;

typedef struct {
    uint32_t rir, rdtr, rdlr, rdhr;
} rx_entry_t;

typedef struct {
    rx_entry_t e[3];
    uint32_t n;
    uint32_t full, fovr;
} fifo_t;

typedef struct {
    can_node_t node;
    uint32_t mcr, msr, tsr_flags, ier, btr, lec;
    mailbox_t mb[3];
    uint64_t req_order;
    int on_bus_mb;
    int cand_mb;
    fifo_t fifo[2];
    uint32_t fmr, fm1r, fs1r, ffa1r, fa1r;
    uint32_t fr[28][2];
    bench_ns_t sync_after;
    bench_ns_t joined_ns;
    int was_bus_off;
    can_err_state_t last_state;
    uint32_t last_ewg;
} bxcan_t;

static bxcan_t can;

static int clocked(void) { return rcc_apb1_enabled(CAN1EN); }

/* ---- interrupt lines ---- */

static void update_irqs(void)
{
    uint32_t rq = can.tsr_flags & ((1u << 0) | (1u << 8) | (1u << 16));
    bench_irq_line(IRQ_TX, (can.ier & IER_TMEIE) && rq);
    bench_irq_line(IRQ_RX0, ((can.ier & IER_FMPIE0) && can.fifo[0].n) || ((can.ier & IER_FFIE0) && can.fifo[0].full) ||
                                ((can.ier & IER_FOVIE0) && can.fifo[0].fovr));
    bench_irq_line(IRQ_RX1, ((can.ier & IER_FMPIE1) && can.fifo[1].n) || ((can.ier & IER_FFIE1) && can.fifo[1].full) ||
                                ((can.ier & IER_FOVIE1) && can.fifo[1].fovr));
    bench_irq_line(IRQ_SCE, (can.ier & IER_ERRIE) && (can.msr & MSR_ERRI));
}

static void error_interrupt(uint32_t enable_bit)
{
    if (can.ier & enable_bit) {
        can.msr |= MSR_ERRI;
    }
}

/* ---- bit timing from BTR and the running PCLK1 ---- */

static void apply_bit_timing(void)
{
    rcc_clocks_t c;
    uint32_t brp = (can.btr & 0x3FFu) + 1u;
    uint32_t ts1 = ((can.btr >> 16) & 0xFu) + 1u;
    uint32_t ts2 = ((can.btr >> 20) & 0x7u) + 1u;
    uint32_t sjw = ((can.btr >> 24) & 0x3u) + 1u;
    double bit_s;

    rcc_clocks(&c);
    bit_s = (double)brp * (double)(1u + ts1 + ts2) / c.pclk1_hz;
    can.node.bit_error = bit_s / ((double)CAN_BIT_NS * 1e-9) - 1.0;
    can.node.tolerance = can_tolerance(ts1, ts2, sjw);
    can.node.silent = (can.btr & BTR_SILM) != 0u;
    if (can.btr & BTR_LBKM) {
        bench_violation("bxCAN: loopback mode is not modelled");
    }
}

/* ---- modes ---- */

static void leave_bus(void)
{
    can.node.on_bus = 0;
    can.node.waiting_sync = 0;
}

static void write_mcr(uint32_t v)
{
    uint32_t old = can.mcr;

    if (v & MCR_RESET) {
        /* master reset: every register to its reset value, sleep mode */
        bench_violation("bxCAN: MCR.RESET used (not expected from this driver)");
        v = 0x00010002u;
    }
    if (v & MCR_TTCM) {
        bench_violation("bxCAN: time-triggered mode is not modelled");
    }
    can.mcr = v & 0x000100FFu;
    can.node.auto_recover = (can.mcr & MCR_ABOM) != 0u || can.was_bus_off;
    if (v & MCR_INRQ) {
        can.msr |= MSR_INAK;
        can.msr &= ~MSR_SLAK;
        leave_bus();
    } else if (v & MCR_SLEEP) {
        can.msr |= MSR_SLAK;
        can.msr &= ~MSR_INAK;
        leave_bus();
    } else if ((old & (MCR_INRQ | MCR_SLEEP)) != 0u || (can.msr & (MSR_INAK | MSR_SLAK))) {
        /* to normal mode: after 11 consecutive recessive bits */
        can.msr &= ~MSR_SLAK;
        apply_bit_timing();
        if (can.node.state == CAN_BUS_OFF) {
            can.was_bus_off = 1; /* the software recovery sequence */
            can.node.auto_recover = 1;
        }
        can.node.waiting_sync = 1;
        can.sync_after = bench_now() + 11u * CAN_BIT_NS;
        canbus_kick();
    }
}

static void recessive_11(can_node_t *n)
{
    (void)n;
    if (can.node.waiting_sync && bench_now() >= can.sync_after) {
        can.node.waiting_sync = 0;
        can.node.on_bus = 1;
        can.msr &= ~MSR_INAK;
        can.joined_ns = bench_now();
        canbus_kick();
    }
}

/* ---- transmit ---- */

static uint32_t mb_id(const mailbox_t *m) { return m->tir >> 21; }

static int best_mailbox(void)
{
    int best = -1;
    int i;

    for (i = 0; i < 3; i++) {
        const mailbox_t *m = &can.mb[i];
        if (m->state != MB_PENDING) {
            continue;
        }
        if (best < 0) {
            best = i;
        } else if (can.mcr & MCR_TXFP) {
            if (m->order < can.mb[best].order) best = i;
        } else if (mb_id(m) < mb_id(&can.mb[best])) {
            best = i;
        }
    }
    return best;
}

static int tx_candidate(can_node_t *n, can_frame_t *f)
{
    int i;
    const mailbox_t *m;

    (void)n;
    can.cand_mb = -1;
    if (can.on_bus_mb >= 0) {
        return 0;
    }
    i = best_mailbox();
    if (i < 0) {
        return 0;
    }
    m = &can.mb[i];
    if (m->tir & ((1u << 1) | (1u << 2))) {
        bench_violation("bxCAN: remote or extended frame requested (not modelled)");
    }
    f->id = mb_id(m);
    f->dlc = (uint8_t)(m->tdtr & 0xFu);
    if (f->dlc > 8u) f->dlc = 8u;
    memcpy(f->data, &m->tdlr, 4);
    memcpy(f->data + 4, &m->tdhr, 4);
    can.cand_mb = i;
    return 1;
}

static void tx_begin(can_node_t *n)
{
    (void)n;
    can.on_bus_mb = can.cand_mb;
    if (can.on_bus_mb >= 0) {
        can.mb[can.on_bus_mb].state = MB_ON_BUS;
    }
}

static void tx_done_flags(int i, int ok)
{
    uint32_t sh = 8u * (uint32_t)i;
    can.tsr_flags &= ~(0xFu << sh);
    can.tsr_flags |= (1u << sh) | ((ok ? 1u : 0u) << (sh + 1u)); /* RQCP, TXOK */
    if (!ok) can.tsr_flags |= 1u << (sh + 3u); /* TERR */
    can.mb[i].state = MB_EMPTY;
    can.mb[i].tir &= ~1u; /* TXRQ */
    can.mb[i].abort = 0;
}

static void tx_result(can_node_t *n, int ok)
{
    int i = can.on_bus_mb;

    (void)n;
    can.on_bus_mb = -1;
    if (i < 0) {
        return;
    }
    if (!ok) {
        can.lec = 5u; /* bit dominant error / ACK error: some error was seen */
        error_interrupt(IER_LECIE);
    }
    if (ok || can.mb[i].abort || (can.mcr & MCR_NART)) {
        tx_done_flags(i, ok);
    } else {
        can.mb[i].state = MB_PENDING; /* retransmitted automatically */
    }
    update_irqs();
}

/* ---- receive ---- */

static int filter_match16(uint32_t word, uint32_t mask, uint32_t rir)
{
    uint32_t f = ((rir >> 21) << 5) | (((rir >> 1) & 1u) << 4) | (((rir >> 2) & 1u) << 3) | ((rir >> 15) & 7u);
    return ((f ^ word) & mask & 0xFFFFu) == 0u;
}

static int filter_match32(uint32_t word, uint32_t mask, uint32_t rir)
{
    return ((rir ^ word) & mask & ~1u) == 0u;
}

/* The filter that accepts rir under the priority rules (32-bit before
 * 16-bit, list before mask, then the lower filter number): 1 with its FIFO
 * and match index, or 0. */
static int filter(uint32_t rir, unsigned *fifo, unsigned *fmi)
{
    unsigned nbanks = (can.fmr >> 8) & 0x3Fu;
    unsigned pass;
    unsigned b;

    if (nbanks > 28u) nbanks = 28u;
    for (pass = 0; pass < 4u; pass++) {
        int want32 = pass < 2u;
        int want_list = (pass % 2u) == 0u;
        unsigned num[2] = {0u, 0u};
        for (b = 0; b < nbanks; b++) {
            int s32 = (can.fs1r >> b) & 1u;
            int list = (can.fm1r >> b) & 1u;
            unsigned ff = (can.ffa1r >> b) & 1u;
            unsigned count = s32 ? (list ? 2u : 1u) : (list ? 4u : 2u);
            unsigned base = num[ff];
            num[ff] += count;
            if (!((can.fa1r >> b) & 1u) || s32 != want32 || list != want_list) {
                continue;
            }
            if (s32 && !list && filter_match32(can.fr[b][0], can.fr[b][1], rir)) {
                *fifo = ff; *fmi = base; return 1;
            }
            if (s32 && list) {
                if (filter_match32(can.fr[b][0], 0xFFFFFFFFu, rir)) { *fifo = ff; *fmi = base; return 1; }
                if (filter_match32(can.fr[b][1], 0xFFFFFFFFu, rir)) { *fifo = ff; *fmi = base + 1u; return 1; }
            }
            if (!s32 && !list) {
                if (filter_match16(can.fr[b][0] & 0xFFFFu, can.fr[b][0] >> 16, rir)) { *fifo = ff; *fmi = base; return 1; }
                if (filter_match16(can.fr[b][1] & 0xFFFFu, can.fr[b][1] >> 16, rir)) { *fifo = ff; *fmi = base + 1u; return 1; }
            }
            if (!s32 && list) {
                uint32_t w[4] = {can.fr[b][0] & 0xFFFFu, can.fr[b][0] >> 16, can.fr[b][1] & 0xFFFFu, can.fr[b][1] >> 16};
                unsigned k;
                for (k = 0; k < 4u; k++) {
                    if (filter_match16(w[k], 0xFFFFu, rir)) { *fifo = ff; *fmi = base + k; return 1; }
                }
            }
        }
    }
    return 0;
}

static void rx(can_node_t *n, const can_frame_t *f)
{
    uint32_t rir = f->id << 21;
    unsigned ff = 0;
    unsigned fmi = 0;
    fifo_t *q;
    rx_entry_t e;

    (void)n;
    if (can.fmr & FMR_FINIT) {
        return; /* filters in initialisation: reception is deactivated */
    }
    if (!filter(rir, &ff, &fmi)) {
        return;
    }
    e.rir = rir;
    e.rdtr = (uint32_t)f->dlc | (fmi << 8);
    memcpy(&e.rdlr, f->data, 4);
    memcpy(&e.rdhr, f->data + 4, 4);
    q = &can.fifo[ff];
    if (q->n == 3u) {
        q->fovr = 1;
        if (!(can.mcr & MCR_RFLM)) {
            q->e[2] = e; /* the last message is overwritten */
        }
    } else {
        q->e[q->n++] = e;
        if (q->n == 3u) q->full = 1;
    }
    update_irqs();
}

static void errors_changed(can_node_t *n)
{
    uint32_t ewg = n->tec >= 96u || n->rec >= 96u;

    if (ewg && !can.last_ewg) error_interrupt(IER_EWGIE);
    if (n->state == CAN_ERROR_PASSIVE && can.last_state == CAN_ERROR_ACTIVE) error_interrupt(IER_EPVIE);
    if (n->state == CAN_BUS_OFF && can.last_state != CAN_BUS_OFF) {
        error_interrupt(IER_BOFIE);
        can.was_bus_off = 0;
        n->auto_recover = (can.mcr & MCR_ABOM) != 0u;
    }
    if (n->state != CAN_BUS_OFF && can.last_state == CAN_BUS_OFF) {
        can.was_bus_off = 0;
        n->auto_recover = (can.mcr & MCR_ABOM) != 0u;
        canbus_kick();
    }
    can.last_ewg = ewg;
    can.last_state = n->state;
    update_irqs();
}

static const can_node_ops_t ops = {tx_candidate, tx_begin, tx_result, rx, errors_changed, recessive_11};

/* ---- registers ---- */

static uint32_t esr_value(void)
{
    uint32_t tec = can.node.tec > 255u ? 255u : can.node.tec;
    uint32_t v = (tec << 16) | (can.node.rec << 24) | (can.lec << 4);
    if (can.node.tec >= 96u || can.node.rec >= 96u) v |= 1u;
    if (can.node.state != CAN_ERROR_ACTIVE) v |= 2u;
    if (can.node.state == CAN_BUS_OFF) v |= 4u;
    return v;
}

static uint32_t tsr_value(void)
{
    uint32_t v = can.tsr_flags;
    int free_mb = -1;
    int i;

    for (i = 0; i < 3; i++) {
        if (can.mb[i].state == MB_EMPTY) {
            v |= 1u << (26 + i);
            if (free_mb < 0) free_mb = i;
        }
        if (can.mb[i].abort) v |= 1u << (7u + 8u * (uint32_t)i);
    }
    if (free_mb >= 0) {
        v |= (uint32_t)free_mb << 24;
    } else {
        /* all pending: the lowest-priority one, and its LOW flag */
        int low = 0;
        for (i = 1; i < 3; i++) {
            if (mb_id(&can.mb[i]) >= mb_id(&can.mb[low])) low = i;
        }
        v |= ((uint32_t)low << 24) | (1u << (29 + low));
    }
    return v;
}

static uint32_t rfr_value(const fifo_t *q) { return q->n | (q->full ? RFR_FULL : 0u) | (q->fovr ? RFR_FOVR : 0u); }

static uint32_t can_read(void *m, uint32_t off)
{
    (void)m;
    if (!clocked()) {
        return 0u;
    }
    if (off >= 0x180u && off < 0x1B0u) {
        const mailbox_t *b = &can.mb[(off - 0x180u) / 0x10u];
        switch (off & 0xFu) {
        case 0x0u: return b->tir | (b->state != MB_EMPTY ? 1u : 0u);
        case 0x4u: return b->tdtr;
        case 0x8u: return b->tdlr;
        default: return b->tdhr;
        }
    }
    if (off >= 0x1B0u && off < 0x1D0u) {
        const fifo_t *q = &can.fifo[(off - 0x1B0u) / 0x10u];
        if (q->n == 0u) return 0u;
        switch (off & 0xFu) {
        case 0x0u: return q->e[0].rir;
        case 0x4u: return q->e[0].rdtr;
        case 0x8u: return q->e[0].rdlr;
        default: return q->e[0].rdhr;
        }
    }
    if (off >= 0x240u && off < 0x240u + 28u * 8u) {
        return can.fr[(off - 0x240u) / 8u][((off - 0x240u) / 4u) & 1u];
    }
    switch (off) {
    case MCR: return can.mcr;
    case MSR: return can.msr;
    case TSR: return tsr_value();
    case RF0R: return rfr_value(&can.fifo[0]);
    case RF1R: return rfr_value(&can.fifo[1]);
    case IER: return can.ier;
    case ESR: return esr_value();
    case BTR: return can.btr;
    case FMR: return can.fmr;
    case FM1R: return can.fm1r;
    case FS1R: return can.fs1r;
    case FFA1R: return can.ffa1r;
    case FA1R: return can.fa1r;
    default:
        bench_violation("bxCAN: read of unmodelled offset 0x%03x", off);
        return 0u;
    }
}

static void fifo_release(fifo_t *q)
{
    if (q->n == 0u) {
        return;
    }
    memmove(&q->e[0], &q->e[1], 2u * sizeof q->e[0]);
    q->n--;
    q->full = 0;
}

static void write_rfr(fifo_t *q, uint32_t v)
{
    if (v & RFR_FULL) q->full = 0;
    if (v & RFR_FOVR) q->fovr = 0;
    if (v & RFR_RFOM) fifo_release(q);
}

static void request_tx(int i)
{
    mailbox_t *b = &can.mb[i];
    b->state = MB_PENDING;
    b->order = can.req_order++;
    can.tsr_flags &= ~(0xFu << (8u * (uint32_t)i));
    canbus_kick();
}

static void can_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    int init = (can.msr & MSR_INAK) != 0u;

    (void)m;
    (void)bytes;
    if (!clocked()) {
        return;
    }
    if (off >= 0x180u && off < 0x1B0u) {
        int i = (int)((off - 0x180u) / 0x10u);
        mailbox_t *b = &can.mb[i];
        if ((can.ier & IER_TMEIE) && !bench_primask() && bench_active_exception() != 16u + IRQ_TX) {
            /* the mailbox-empty interrupt also loads mailboxes: a load that it
             * can preempt may interleave with its own (a lock checker's rule,
             * independent of whether the race happens in this run) */
            bench_violation("bxCAN: mailbox %d written outside the TX interrupt with interrupts enabled", i);
        }
        if (b->state != MB_EMPTY) {
            bench_violation("bxCAN: write to mailbox %d while it is pending", i);
            return;
        }
        switch (off & 0xFu) {
        case 0x0u:
            b->tir = v & ~1u;
            if (v & 1u) request_tx(i);
            break;
        case 0x4u: b->tdtr = v & 0xFFFF010Fu; break;
        case 0x8u: b->tdlr = v; break;
        default: b->tdhr = v; break;
        }
        update_irqs();
        return;
    }
    if (off >= 0x1B0u && off < 0x1D0u) {
        return; /* receive mailboxes are read-only */
    }
    if (off >= 0x240u && off < 0x240u + 28u * 8u) {
        unsigned b = (off - 0x240u) / 8u;
        if (!(can.fmr & FMR_FINIT) && ((can.fa1r >> b) & 1u)) {
            bench_violation("bxCAN: filter bank %u written while active outside FINIT", b);
            return;
        }
        can.fr[b][((off - 0x240u) / 4u) & 1u] = v;
        return;
    }
    switch (off) {
    case MCR: write_mcr(v); break;
    case MSR:
        if (v & MSR_ERRI) can.msr &= ~MSR_ERRI;
        break;
    case TSR: {
        int i;
        for (i = 0; i < 3; i++) {
            uint32_t sh = 8u * (uint32_t)i;
            if (v & (1u << sh)) can.tsr_flags &= ~(0xFu << sh); /* RQCP clears RQCP/TXOK/ALST/TERR */
            if ((v & (1u << (sh + 7u))) && can.mb[i].state != MB_EMPTY) {
                if (can.mb[i].state == MB_ON_BUS) {
                    can.mb[i].abort = 1; /* after this transmission, not retried */
                } else {
                    tx_done_flags(i, 0);
                    can.tsr_flags &= ~(1u << (sh + 3u));
                }
            }
        }
        break;
    }
    case RF0R: write_rfr(&can.fifo[0], v); break;
    case RF1R: write_rfr(&can.fifo[1], v); break;
    case IER: can.ier = v & 0x38F7Fu; break;
    case ESR: can.lec = (v >> 4) & 7u; break;
    case BTR:
        if (!init) {
            bench_violation("bxCAN: BTR written outside initialisation mode (ignored by the hardware)");
            return;
        }
        can.btr = v & 0xC37F03FFu;
        break;
    case FMR: can.fmr = (can.fmr & ~0x3F01u) | (v & 0x3F01u); break;
    case FM1R: can.fm1r = v & 0x0FFFFFFFu; break;
    case FS1R: can.fs1r = v & 0x0FFFFFFFu; break;
    case FFA1R: can.ffa1r = v & 0x0FFFFFFFu; break;
    case FA1R: can.fa1r = v & 0x0FFFFFFFu; break;
    default: bench_violation("bxCAN: write of unmodelled offset 0x%03x", off);
    }
    update_irqs();
}

void bxcan_model_reset(void);
void bxcan_model_reset(void)
{
    can_node_t keep = can.node;

    memset(&can, 0, sizeof can);
    can.node = keep;
    can.node.name = "drive";
    can.node.ops = &ops;
    can.node.on_bus = 0;
    can.node.silent = 0;
    can.node.waiting_sync = 0;
    can.node.auto_recover = 0;
    can.node.tec = 0;
    can.node.rec = 0;
    can.node.state = CAN_ERROR_ACTIVE;
    can.node.bit_error = 0.0;
    can.node.tolerance = 0.0;
    can.mcr = 0x00010002u;
    can.msr = 0x00000C02u;
    can.btr = 0x01230000u;
    can.fmr = 0x2A1C0E01u;
    can.on_bus_mb = -1;
    can.last_state = CAN_ERROR_ACTIVE;
    update_irqs();
}

void bxcan_model_map(void);
void bxcan_model_map(void)
{
    static const bench_region_t r = {"bxCAN1", BASE, 0x400u, NULL, can_read, can_write};
    bench_map(&r);
}

struct can_node *bxcan_node(void) { return &can.node; }
uint32_t bxcan_acks(void) { return can.node.acks_given; }
uint32_t bxcan_frames_sent(void) { return can.node.frames_sent; }
bench_ns_t bxcan_joined_ns(void) { return can.joined_ns; }
