/*
 * nodes.h - the other nodes on the modelled CAN bus: the host (the PC side
 * of the protocol with the plant, as haac's realtime HIL loop runs it) and a
 * load node that occupies a given share of the bus.
 */
#ifndef HAAC_BENCH_NODES_H
#define HAAC_BENCH_NODES_H

#include <stdint.h>
#include "bench.h"
#include "canbus.h"

/* A received frame with its time. */
typedef struct {
    bench_ns_t t;
    can_frame_t f;
} rx_log_t;

typedef struct {
    can_node_t node;
    /* transmit queue, identifier priority, first in first out per id */
    can_frame_t q[64];
    uint64_t q_order[64];
    uint32_t q_n;
    uint64_t order;
    int on_air; /* index of the frame on the bus, -1 */
    /* the plant: 2-link arm of eq. (1), eq. (24) initial state, eq. (26) disturbance */
    double q_rad[2], qd_rad_s[2], t_s;
    double tau_nm[2];
    uint32_t k;             /* sensor sets sent */
    bench_ns_t period_ns;
    int streaming;
    bench_event_t ev_period;
    /* what the drive sent */
    rx_log_t *log;
    uint32_t log_n;
    uint32_t log_max;
    uint32_t torque_run;    /* Torque frames with State = Run */
} host_node_t;

void host_init(host_node_t *h, rx_log_t *log, uint32_t log_max);
void host_send(host_node_t *h, uint32_t id, uint8_t dlc, const uint8_t *data);
void host_command(host_node_t *h, uint8_t cmd, uint8_t arg, uint32_t value);
/* Send the sensor sets every period_ns from t on (the plant advances one
 * period with the last torque received, then its state is sent). */
void host_stream(host_node_t *h, bench_ns_t t, bench_ns_t period_ns);
void host_stop(host_node_t *h);
/* The arm back at its initial state (eq. 24), at rest, no torque. */
void host_reset_plant(host_node_t *h);
/* Frames of id in the log from t_from on (NULL: none); *count of them. */
uint32_t host_count(const host_node_t *h, uint32_t id, bench_ns_t t_from, bench_ns_t t_to);
const rx_log_t *host_last(const host_node_t *h, uint32_t id);

typedef struct {
    can_node_t node;
    uint32_t ids[2];
    bench_ns_t period_ns;
    uint32_t seq;
    int pending;
    can_frame_t f;
    bench_event_t ev;
    uint32_t sent;
    uint32_t offered;
} load_node_t;

/* A node that offers `share` of the 1 Mbit/s bus in 8-byte frames,
 * alternating between two identifiers. */
void load_init(load_node_t *l, double share, uint32_t id_a, uint32_t id_b);

#endif /* HAAC_BENCH_NODES_H */
