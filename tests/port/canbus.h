/*
 * canbus.h - a classic CAN bus at 1 Mbit/s between modelled nodes (the
 * drive's bxCAN, the host, other nodes), for the bench.
 *
 * Frames take their real bit time: the bit stream of each standard data
 * frame is built (SOF to CRC, CRC-15, stuff bits) and its length plus CRC
 * delimiter, ACK slot and delimiter, EOF and intermission is the time the
 * bus is busy. Arbitration: when the bus is idle every node with a frame
 * pending starts, the lowest identifier wins, the others wait. Fault
 * confinement follows ISO 11898-1 (TEC/REC, +8/-1 for the transmitter, +1/-1
 * for receivers, error passive at 128, bus-off above 255, recovery after 128
 * sequences of 11 recessive bits, the error-passive transmitter's suspend
 * transmission and its ACK-error exception). Errors come from three causes:
 *   - no node acknowledges (ACK error at the transmitter),
 *   - a receiver whose bit time differs from the transmitter's by more than
 *     the receiver's resynchronisation tolerance (its clock, its bit timing:
 *     |e_tx - e_rx| > 2 df, df of the Bosch/CiA formula, docs/mcu.md) fails
 *     to sample the frame; an error-active one sends an error flag that
 *     destroys it for every node,
 *   - injection by the test (a corrupted transmission, the bus stuck
 *     dominant).
 * Simplifications (docs/port-bench.md): an error is taken as detected in
 * the middle of the frame; overload frames and remote frames are not
 * modelled; no two nodes send the same identifier.
 */
#ifndef HAAC_BENCH_CANBUS_H
#define HAAC_BENCH_CANBUS_H

#include <stdint.h>
#include "bench.h"

#define CAN_BIT_NS 1000u /* 1 Mbit/s */

typedef struct {
    uint32_t id; /* 11-bit */
    uint8_t dlc;
    uint8_t data[8];
} can_frame_t;

typedef enum { CAN_ERROR_ACTIVE = 0, CAN_ERROR_PASSIVE = 1, CAN_BUS_OFF = 2 } can_err_state_t;

typedef struct can_node can_node_t;

typedef struct {
    /* The frame the node would start now (its highest-priority pending
     * one): 1 and *f, or 0. */
    int (*tx_candidate)(can_node_t *n, can_frame_t *f);
    /* It won the arbitration with the frame of its last tx_candidate. */
    void (*tx_begin)(can_node_t *n);
    /* Its frame went out (ok = 1) or was destroyed by an error (ok = 0);
     * a lost arbitration is not reported (the node simply tries again). */
    void (*tx_result)(can_node_t *n, int ok);
    /* A valid frame sent by another node (before any acceptance filter). */
    void (*rx)(can_node_t *n, const can_frame_t *f);
    /* Fault confinement state or counters changed. */
    void (*errors_changed)(can_node_t *n);
    /* The node saw 11 consecutive recessive bits (the end of a frame, or
     * idle bus): what bxCAN waits for to leave initialisation. */
    void (*recessive_11)(can_node_t *n);
} can_node_ops_t;

struct can_node {
    const char *name;
    const can_node_ops_t *ops;
    void *ctx;
    /* set by the node's model */
    int on_bus;           /* in normal operation and synchronised: ACKs, sends, receives */
    int silent;           /* receives, never acknowledges or sends */
    int auto_recover;     /* bus-off recovery may proceed (bxCAN: ABOM or the software sequence) */
    int waiting_sync;     /* wants recessive_11 calls (bxCAN leaving initialisation) */
    double bit_error;     /* relative error of its bit time from the nominal 1 us */
    double tolerance;     /* the largest |e_tx - e_rx| it samples correctly (2 df) */
    /* kept by the bus */
    uint32_t tec;
    uint32_t rec;
    can_err_state_t state;
    uint32_t recovery_seqs;
    bench_ns_t suspend_until; /* error-passive transmitter: 8 more bits before it may start */
    /* counters */
    uint32_t frames_sent;
    uint32_t frames_received;
    uint32_t acks_given;
    uint32_t errors_detected;
    uint32_t error_flags_sent;
    uint32_t error_passive_events;
    uint32_t bus_off_events;
};

/* What the bus did, frame by frame (for the tests' observers). */
typedef struct {
    bench_ns_t t_start;
    bench_ns_t t_end;       /* end of EOF (or of the error frame)          */
    const can_node_t *tx;
    can_frame_t f;
    int ok;                 /* received by the others without error       */
    uint32_t bits;          /* bits on the bus, stuff bits included       */
} canbus_entry_t;

/* Remove every node and forget the log (a new world). */
void canbus_reset(void);
void canbus_attach(can_node_t *n);
/* A node has (or may have) a new frame to send: arbitrate when idle. */
void canbus_kick(void);
void canbus_set_observer(void (*fn)(const canbus_entry_t *e, void *ctx), void *ctx);

/* Injection: corrupt(tx, f, ctx) != 0 makes the transmitter see a bit error
 * in this transmission. */
void canbus_set_corrupt(int (*corrupt)(const can_node_t *tx, const can_frame_t *f, void *ctx), void *ctx);
/* The bus is held dominant from t for dur ns (a shorted bus, a babbling
 * node): nothing can be sent or received, no recessive sequence occurs. */
void canbus_stuck_dominant(bench_ns_t t, bench_ns_t dur);

/* Bits of a standard data frame on the bus: the stuffed SOF..CRC, then CRC
 * delimiter, ACK slot and delimiter, EOF (7) and intermission (3). */
uint32_t canbus_frame_bits(const can_frame_t *f);
/* Fraction of [from, to) the bus was busy with frames (errors included). */
double canbus_load(bench_ns_t from, bench_ns_t to);
uint32_t canbus_error_frames(void);
uint32_t canbus_frames_ok(void);

/* Resynchronisation tolerance 2 df of a bit timing (in time quanta: sync 1,
 * BS1 bs1 (propagation + phase 1), BS2 bs2, jump width sjw), from the two
 * conditions df <= min(PS1, PS2) / (2 (13 NBT - PS2)) and
 * df <= SJW / (20 NBT). */
double can_tolerance(uint32_t bs1, uint32_t bs2, uint32_t sjw);

#endif /* HAAC_BENCH_CANBUS_H */
