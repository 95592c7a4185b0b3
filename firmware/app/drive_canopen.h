/*
 * drive_canopen.h - the drive on CANopen: the CiA 402 state machine mapped
 * onto the drive's states, the control step on SYNC, the application's
 * objects of the dictionary (controller and trajectory parameters, store,
 * identity), the drive's faults as EMCY. docs/canopen.md.
 *
 * The node and its dictionary exist in both protocols (the dictionary holds
 * what the store keeps); in the DBC protocol the node is never started and
 * sends nothing.
 */
#ifndef HAAC_DRIVE_CANOPEN_H
#define HAAC_DRIVE_CANOPEN_H

#include <stdint.h>
#include "co_node.h"
#include "co402.h"
#include "ctrl_backend.h"

struct drive;

typedef struct {
    co_node_t node;
    co402_t sm;
    uint8_t started;        /* the CANopen protocol is on                     */
    uint8_t fresh_q;        /* joints whose position came since the last SYNC */
    uint8_t fresh_qdot;     /* ... and velocity                               */
    uint8_t sat;            /* the last step saturated a torque               */
    uint8_t first;          /* the next SYNC is the first in OPERATION ENABLED */
    uint32_t cycles_without_set;
    uint8_t ip_set;         /* the master wrote 0x60C2: ip_value x 10^ip_index s */
    uint8_t ip_value;
    int8_t ip_index;
} drive_canopen_t;

/* The node for d's node-ID with d's callbacks; the dictionary's defaults,
 * then the drive's present configuration written into it. */
haac_err_t drive_canopen_init(struct drive *d, uint8_t node_id);

/* Start the protocol: boot-up, pre-operational, 402 SWITCH ON DISABLED. */
void drive_canopen_start(struct drive *d);

/* One received frame (1 if it was the node's). */
int drive_canopen_on_frame(struct drive *d, const hal_can_frame_t *f);

/* One control period of the drive's timer. */
void drive_canopen_on_tick(struct drive *d, uint32_t elapsed_us);

/* The drive entered FAULT (drive_fault): fault reaction, EMCY, 0x603F. */
void drive_canopen_on_fault(struct drive *d);

/* The fault was cleared: EMCY "no error", 0x603F = 0. */
void drive_canopen_on_fault_cleared(struct drive *d);

/* The identifiers the node receives now (co_node_rx_ids): the port's
 * acceptance filters in the CANopen protocol. */
uint32_t drive_canopen_rx_ids(const struct drive *d, uint16_t *id, uint32_t max);

/* The node's heartbeat frame now (drive_heartbeat_frame); 0x1017 in ms. */
uint32_t drive_canopen_heartbeat_frame(const struct drive *d, hal_can_frame_t *f);

/* 1 if kbit is one of the bit rates the drive takes (the EDS's BaudRate_*). */
int drive_canopen_bit_rate_ok(uint16_t kbit);

/* The torques the drive puts out (NULL: zero), the step's result (NULL
 * without a step), into the dictionary's output objects. */
void drive_canopen_output(struct drive *d, const int32_t *torque_q16, const ctrl_result_t *result, uint32_t flags);

/* ---- the node as the trace reads it (drive_trace.c) ---- */

/* The dictionary's entry index.sub, or NULL. */
const co_od_entry_t *drive_canopen_entry(const struct drive *d, uint16_t index, uint8_t sub);

/* Entry e's value as bus bytes into buf (CO_OD_MAX_SIZE); its length. */
uint8_t drive_canopen_get(const struct drive *d, const co_od_entry_t *e, uint8_t *buf);

/* The counter of the last SYNC (0: none yet). */
uint8_t drive_canopen_sync_counter(const struct drive *d);

/* 1 if the SYNC carries a counter (0x1019 >= 2). */
int drive_canopen_sync_counts(const struct drive *d);

/* The identifier of the node's EMCY (0x1014's 11 bits). */
uint32_t drive_canopen_emcy_id(const struct drive *d);

/* ops (with user) provides DOMAIN index.sub (co_node_domain). */
haac_err_t drive_canopen_domain(struct drive *d, uint16_t index, uint8_t sub, const co_domain_ops_t *ops, void *user);

#endif /* HAAC_DRIVE_CANOPEN_H */
