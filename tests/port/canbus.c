/*
 * canbus.c - the modelled CAN bus (canbus.h).
 */
#include <string.h>
#include "canbus.h"

#define MAX_NODES 8u
#define ERROR_FRAME_BITS 20u /* error flag 6 (+ up to 6 overlapping), delimiter 8 */
#define INTERMISSION_BITS 3u

static can_node_t *nodes[MAX_NODES];
static uint32_t n_nodes;

static bench_event_t ev_arbitrate;
static bench_event_t ev_end;
static int busy;
static bench_ns_t idle_since;      /* end of the last intermission               */
static bench_ns_t stuck_from, stuck_to;
static can_node_t *cur_tx;
static can_frame_t cur_frame;
static int cur_ok;
static int cur_destroyed;
static uint8_t cur_detected[MAX_NODES];
static uint32_t cur_bits;
static bench_ns_t cur_start;
static int (*corrupt_fn)(const can_node_t *, const can_frame_t *, void *);
static void *corrupt_ctx;
static void (*observer)(const canbus_entry_t *, void *);
static void *observer_ctx;
static uint32_t n_error_frames;
static uint32_t n_ok;
static bench_ns_t idle_counted_to; /* idle time already turned into recessive sequences */

/* busy intervals, for the load figure */
#define MAX_BUSY 200000u
static bench_ns_t busy_from_log[MAX_BUSY];
static bench_ns_t busy_to_log[MAX_BUSY];
static uint32_t n_busy;

/* ---------------------------------------------------------- bit stream */

static uint16_t crc15(const uint8_t *bits, uint32_t n)
{
    uint16_t crc = 0;
    uint32_t i;

    for (i = 0; i < n; i++) {
        uint16_t nxt = (uint16_t)(bits[i] ^ ((crc >> 14) & 1u));
        crc = (uint16_t)((crc << 1) & 0x7FFFu);
        if (nxt) {
            crc ^= 0x4599u;
        }
    }
    return crc;
}

uint32_t canbus_frame_bits(const can_frame_t *f)
{
    uint8_t bits[128];
    uint32_t n = 0;
    uint32_t i;
    uint32_t stuffed;
    uint32_t run;
    uint8_t last;
    uint16_t crc;
    uint32_t dlc = f->dlc > 8u ? 8u : f->dlc;

    bits[n++] = 0; /* SOF */
    for (i = 0; i < 11u; i++) bits[n++] = (uint8_t)((f->id >> (10u - i)) & 1u);
    bits[n++] = 0; /* RTR: data frame */
    bits[n++] = 0; /* IDE: standard */
    bits[n++] = 0; /* r0 */
    for (i = 0; i < 4u; i++) bits[n++] = (uint8_t)((f->dlc >> (3u - i)) & 1u);
    for (i = 0; i < 8u * dlc; i++) bits[n++] = (uint8_t)((f->data[i / 8u] >> (7u - i % 8u)) & 1u);
    crc = crc15(bits, n);
    for (i = 0; i < 15u; i++) bits[n++] = (uint8_t)((crc >> (14u - i)) & 1u);
    /* stuff: after five equal bits, one of the opposite value (which
     * counts towards the next run) */
    stuffed = 0;
    run = 0;
    last = 2;
    for (i = 0; i < n; i++) {
        if (bits[i] == last) {
            run++;
        } else {
            last = bits[i];
            run = 1;
        }
        stuffed++;
        if (run == 5u) {
            stuffed++;
            last = (uint8_t)!last;
            run = 1;
        }
    }
    return stuffed + 3u /* CRC delimiter, ACK slot, ACK delimiter */ + 7u /* EOF */ + INTERMISSION_BITS;
}

double can_tolerance(uint32_t bs1, uint32_t bs2, uint32_t sjw)
{
    double nbt = 1.0 + (double)bs1 + (double)bs2;
    double ps = (double)(bs1 < bs2 ? bs1 : bs2);
    double c1 = ps / (2.0 * (13.0 * nbt - (double)bs2));
    double c2 = (double)sjw / (20.0 * nbt);
    return 2.0 * (c1 < c2 ? c1 : c2);
}

/* -------------------------------------------------- fault confinement */

static void update_state(can_node_t *n)
{
    can_err_state_t old = n->state;

    if (n->state == CAN_BUS_OFF) {
        return;
    }
    if (n->tec > 255u) {
        n->state = CAN_BUS_OFF;
        n->recovery_seqs = 0;
        n->bus_off_events++;
    } else if (n->tec >= 128u || n->rec >= 128u) {
        n->state = CAN_ERROR_PASSIVE;
    } else {
        n->state = CAN_ERROR_ACTIVE;
    }
    if (n->state == CAN_ERROR_PASSIVE && old == CAN_ERROR_ACTIVE) {
        n->error_passive_events++;
    }
    if (n->ops->errors_changed != NULL) {
        n->ops->errors_changed(n);
    }
}

static int participates(const can_node_t *n) { return n->on_bus && n->state != CAN_BUS_OFF; }

static int is_stuck(bench_ns_t t) { return t >= stuck_from && t < stuck_to; }

/* 11-recessive-bit sequences: one at the end of every frame, one per 11
 * bits of idle bus; they let bus-off nodes recover and initialising
 * controllers synchronise. */
static void recessive_sequences(uint32_t count)
{
    uint32_t i;

    if (count == 0u) {
        return;
    }
    for (i = 0; i < n_nodes; i++) {
        can_node_t *n = nodes[i];
        if (n->state == CAN_BUS_OFF && n->auto_recover) {
            n->recovery_seqs += count;
            if (n->recovery_seqs >= 128u) {
                n->state = CAN_ERROR_ACTIVE;
                n->tec = 0;
                n->rec = 0;
                n->recovery_seqs = 0;
                if (n->ops->errors_changed != NULL) {
                    n->ops->errors_changed(n);
                }
            }
        }
        if (n->ops->recessive_11 != NULL) {
            n->ops->recessive_11(n);
        }
    }
}


/* Turn the idle bus time up to t into recessive sequences. */
static void count_idle(bench_ns_t t)
{
    bench_ns_t from = idle_counted_to > idle_since ? idle_counted_to : idle_since;
    uint64_t seqs;

    if (busy || t <= from) {
        return;
    }
    if (stuck_to > from && stuck_from < t) { /* a stuck bus breaks the sequence */
        if (stuck_to >= t) {
            idle_counted_to = t;
            return;
        }
        from = stuck_to;
    }
    seqs = (t - from) / (11u * CAN_BIT_NS);
    if (seqs > 0u) {
        idle_counted_to = from + seqs * 11u * CAN_BIT_NS;
        recessive_sequences(seqs > 1000u ? 1000u : (uint32_t)seqs);
    }
}

/* While a node recovers from bus-off or waits to synchronise, idle bus
 * time is counted every 11 bits. */
static bench_event_t ev_idle;

static int needs_idle_count(void)
{
    uint32_t i;

    for (i = 0; i < n_nodes; i++) {
        if ((nodes[i]->state == CAN_BUS_OFF && nodes[i]->auto_recover) || nodes[i]->waiting_sync) {
            return 1;
        }
    }
    return 0;
}

static void schedule_idle_count(void)
{
    bench_ns_t t = bench_now();

    if (busy || !needs_idle_count()) {
        return;
    }
    if (t < idle_since) {
        t = idle_since;
    }
    if (is_stuck(t)) {
        t = stuck_to;
    }
    if (!ev_idle.queued) {
        bench_schedule(&ev_idle, t + 11u * CAN_BIT_NS);
    }
}

static void idle_count(void *ctx)
{
    (void)ctx;
    if (!busy && !is_stuck(bench_now())) {
        count_idle(bench_now());
    }
    schedule_idle_count();
}

/* ---------------------------------------------------------- arbitration */

static void schedule_arbitration(void)
{
    bench_ns_t t = bench_now();

    if (busy) {
        return;
    }
    if (t < idle_since) {
        t = idle_since;
    }
    if (is_stuck(t)) {
        t = stuck_to;
    }
    bench_schedule(&ev_arbitrate, t);
}

void canbus_kick(void)
{
    schedule_arbitration();
    schedule_idle_count();
}

static void arbitrate(void *ctx)
{
    can_node_t *best = NULL;
    can_frame_t best_f;
    bench_ns_t now = bench_now();
    bench_ns_t next_suspend = 0;
    uint32_t i;

    (void)ctx;
    if (busy) {
        return;
    }
    if (is_stuck(now)) {
        bench_schedule(&ev_arbitrate, stuck_to);
        return;
    }
    count_idle(now);
    memset(&best_f, 0, sizeof best_f);
    for (i = 0; i < n_nodes; i++) {
        can_node_t *n = nodes[i];
        can_frame_t f;
        if (!participates(n) || n->silent || n->ops->tx_candidate == NULL || !n->ops->tx_candidate(n, &f)) {
            continue;
        }
        if (n->suspend_until > now) {
            if (next_suspend == 0 || n->suspend_until < next_suspend) {
                next_suspend = n->suspend_until;
            }
            continue;
        }
        if (best == NULL || f.id < best_f.id) {
            best = n;
            best_f = f;
        }
    }
    if (best == NULL) {
        if (next_suspend != 0) {
            bench_schedule(&ev_arbitrate, next_suspend);
        }
        return;
    }
    /* the frame starts: decide how it ends (counters change at its end) */
    {
        int acked = 0;
        bench_ns_t end;

        cur_tx = best;
        cur_frame = best_f;
        cur_start = now;
        cur_bits = canbus_frame_bits(&best_f);
        cur_destroyed = 0;
        memset(cur_detected, 0, sizeof cur_detected);
        if (corrupt_fn != NULL && corrupt_fn(best, &best_f, corrupt_ctx)) {
            cur_destroyed = 1; /* the transmitter's bit error and error flag */
        }
        for (i = 0; i < n_nodes && !cur_destroyed; i++) {
            can_node_t *r = nodes[i];
            double d;
            if (r == best || !participates(r)) {
                continue;
            }
            d = r->bit_error - best->bit_error;
            if (d < 0) {
                d = -d;
            }
            if (d > r->tolerance) {
                cur_detected[i] = 1;
                if (r->state == CAN_ERROR_ACTIVE && !r->silent) {
                    r->error_flags_sent++;
                    cur_destroyed = 1; /* its active error flag */
                }
            }
        }
        for (i = 0; i < n_nodes; i++) {
            can_node_t *r = nodes[i];
            if (r != best && participates(r) && !r->silent && !cur_detected[i] && !cur_destroyed) {
                acked = 1;
            }
        }
        cur_ok = !cur_destroyed && acked;
        if (cur_ok) {
            end = now + (bench_ns_t)(cur_bits - INTERMISSION_BITS) * CAN_BIT_NS;
        } else if (!cur_destroyed) {
            /* ACK error: detected at the ACK slot */
            end = now + (bench_ns_t)(cur_bits - INTERMISSION_BITS - 9u + ERROR_FRAME_BITS) * CAN_BIT_NS;
        } else {
            end = now + (bench_ns_t)(cur_bits / 2u + ERROR_FRAME_BITS) * CAN_BIT_NS;
        }
        busy = 1;
        bench_schedule(&ev_end, end);
        if (best->ops->tx_begin != NULL) {
            best->ops->tx_begin(best);
        }
    }
}

static void frame_end(void *ctx)
{
    canbus_entry_t e;
    can_node_t *tx = cur_tx;
    uint32_t i;

    (void)ctx;
    e.t_start = cur_start;
    e.t_end = bench_now();
    e.tx = tx;
    e.f = cur_frame;
    e.ok = cur_ok;
    e.bits = cur_bits;
    if (n_busy < MAX_BUSY) {
        busy_from_log[n_busy] = cur_start;
        busy_to_log[n_busy] = bench_now() + INTERMISSION_BITS * CAN_BIT_NS;
        n_busy++;
    }
    busy = 0;
    idle_since = bench_now() + INTERMISSION_BITS * CAN_BIT_NS;
    idle_counted_to = idle_since;
    if (cur_ok) {
        n_ok++;
        tx->frames_sent++;
        if (tx->tec > 0u) tx->tec--;
        update_state(tx);
        if (tx->state == CAN_ERROR_PASSIVE) {
            tx->suspend_until = idle_since + 8u * CAN_BIT_NS;
        }
        for (i = 0; i < n_nodes; i++) {
            can_node_t *r = nodes[i];
            if (r == tx || !participates(r)) {
                continue;
            }
            if (!r->silent) r->acks_given++;
            r->frames_received++;
            if (r->rec > 127u) {
                r->rec = 120u;
            } else if (r->rec > 0u) {
                r->rec--;
            }
            update_state(r);
            if (r->ops->rx != NULL) {
                r->ops->rx(r, &cur_frame);
            }
        }
    } else {
        n_error_frames++;
        /* an error-passive transmitter that saw no acknowledgement and no
         * other node's error flag keeps its count (ISO 11898-1, fault
         * confinement rule 3, exception 1) */
        if (cur_destroyed || tx->state != CAN_ERROR_PASSIVE) {
            tx->tec += 8u;
        }
        tx->errors_detected++;
        tx->error_flags_sent++;
        for (i = 0; i < n_nodes; i++) {
            can_node_t *r = nodes[i];
            if (r == tx || !participates(r) || !(cur_detected[i] || cur_destroyed)) {
                continue;
            }
            r->errors_detected++;
            if (r->rec < 255u) {
                r->rec++;
            }
            update_state(r);
        }
        update_state(tx);
        if (tx->state == CAN_ERROR_PASSIVE) {
            tx->suspend_until = idle_since + 8u * CAN_BIT_NS;
        }
    }
    if (observer != NULL) {
        observer(&e, observer_ctx);
    }
    if (tx->ops->tx_result != NULL) {
        tx->ops->tx_result(tx, cur_ok);
    }
    recessive_sequences(1u); /* ACK delimiter + EOF + intermission, or the error delimiter */
    schedule_arbitration();
    schedule_idle_count();
}

/* ------------------------------------------------------------ set-up */

void canbus_reset(void)
{
    n_nodes = 0;
    busy = 0;
    idle_since = 0;
    idle_counted_to = 0;
    stuck_from = stuck_to = 0;
    corrupt_fn = NULL;
    observer = NULL;
    n_error_frames = 0;
    n_ok = 0;
    n_busy = 0;
    bench_event_init(&ev_arbitrate, arbitrate, NULL);
    bench_event_init(&ev_end, frame_end, NULL);
    bench_event_init(&ev_idle, idle_count, NULL);
}

void canbus_attach(can_node_t *n)
{
    if (n_nodes < MAX_NODES) {
        n->tec = 0;
        n->rec = 0;
        n->state = CAN_ERROR_ACTIVE;
        n->recovery_seqs = 0;
        n->suspend_until = 0;
        n->frames_sent = 0;
        n->frames_received = 0;
        n->acks_given = 0;
        n->errors_detected = 0;
        n->error_flags_sent = 0;
        n->error_passive_events = 0;
        n->bus_off_events = 0;
        nodes[n_nodes++] = n;
    }
}

void canbus_set_observer(void (*fn)(const canbus_entry_t *e, void *ctx), void *ctx)
{
    observer = fn;
    observer_ctx = ctx;
}

void canbus_set_corrupt(int (*corrupt)(const can_node_t *tx, const can_frame_t *f, void *ctx), void *ctx)
{
    corrupt_fn = corrupt;
    corrupt_ctx = ctx;
}

static bench_event_t ev_unstick;

static void unstick(void *ctx)
{
    (void)ctx;
    idle_counted_to = bench_now();
    schedule_arbitration();
    schedule_idle_count();
}

void canbus_stuck_dominant(bench_ns_t t, bench_ns_t dur)
{
    stuck_from = t;
    stuck_to = t + dur;
    bench_event_init(&ev_unstick, unstick, NULL);
    bench_schedule(&ev_unstick, stuck_to);
}

double canbus_load(bench_ns_t from, bench_ns_t to)
{
    bench_ns_t sum = 0;
    uint32_t i;

    if (to <= from) {
        return 0.0;
    }
    for (i = 0; i < n_busy; i++) {
        bench_ns_t a = busy_from_log[i] < from ? from : busy_from_log[i];
        bench_ns_t b = busy_to_log[i] > to ? to : busy_to_log[i];
        if (b > a) sum += b - a;
    }
    return (double)sum / (double)(to - from);
}

uint32_t canbus_error_frames(void) { return n_error_frames; }
uint32_t canbus_frames_ok(void) { return n_ok; }
