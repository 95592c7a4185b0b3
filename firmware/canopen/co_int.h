/*
 * co_int.h - what the node's services (co_node.c, co_nmt.c, co_sdo.c,
 * co_lss.c, co_pdo.c, co_emcy.c) call of each other. Not for the application.
 */
#ifndef HAAC_CO_INT_H
#define HAAC_CO_INT_H

#include "co_node.h"

#define CO_COB_INVALID 0x80000000u  /* bit 31 of a COB-ID entry: not valid */
#define CO_COB_NO_RTR 0x40000000u   /* bit 30 (PDO): no remote request       */
#define CO_COB_GEN 0x40000000u      /* bit 30 (SYNC): this node produces it  */
#define CO_COB_EXTENDED 0x20000000u /* bit 29: 29-bit identifier             */
#define CO_COB_ID_MASK 0x7FFu

/* Send one frame through the application (counted). */
void co_send(co_node_t *n, uint32_t id, uint8_t dlc, const uint8_t *data);

/* 1 if an 11-bit id is reserved by CiA 301 (not usable by PDO, SYNC, EMCY). */
int co_id_restricted(uint32_t id);

/* Who uses a COB-ID, for co_cob_taken. */
#define CO_USER_EMCY 0u
#define CO_USER_SYNC 1u
#define CO_USER_RPDO 2u  /* + PDO number 0..3 */
#define CO_USER_TPDO 6u  /* + PDO number 0..3 */

/* 1 if another valid object of the node of the same direction (sent: EMCY
 * and TPDOs; received: SYNC and RPDOs) already uses the 11-bit id: two
 * services on one identifier could not be told apart. */
int co_cob_taken(const co_node_t *n, uint32_t id, uint8_t user);

/* NMT and heartbeat (co_nmt.c). */
/* Returns 0 after a reset node (the application re-initialised the node). */
int co_nmt_rx(co_node_t *n, const hal_can_frame_t *f);
void co_nmt_set(co_node_t *n, co_nmt_state_t s);
int co_hb_rx(co_node_t *n, const hal_can_frame_t *f);
void co_hb_configure(co_node_t *n);
void co_hb_tick(co_node_t *n, uint32_t elapsed_us);
uint32_t co_hb_check(const co_node_t *n, const co_od_entry_t *e, const uint8_t *buf);

/* SDO server (co_sdo.c). */
void co_sdo_reset(co_node_t *n);
void co_sdo_rx(co_node_t *n, const hal_can_frame_t *f);
void co_sdo_tick(co_node_t *n, uint32_t elapsed_us);

/* PDO and SYNC (co_pdo.c). */
void co_pdo_configure_all(co_node_t *n);
void co_pdo_after_write(co_node_t *n, const co_od_entry_t *e);
uint32_t co_pdo_check(co_node_t *n, const co_od_entry_t *e, const uint8_t *buf);
int co_pdo_rx(co_node_t *n, const hal_can_frame_t *f);
void co_sync_rx(co_node_t *n, const hal_can_frame_t *f);
void co_pdo_enter_op(co_node_t *n);
void co_pdo_tick(co_node_t *n, uint32_t elapsed_us);
void co_pdo_events(co_node_t *n);
/* Every valid TPDO that maps an object of index, now (operational only). */
void co_pdo_send_now(co_node_t *n, uint16_t index);

/* LSS (co_lss.c). */
#define CO_LSS_REQUEST_ID 0x7E5u  /* master -> slaves */
#define CO_LSS_RESPONSE_ID 0x7E4u /* slave -> master  */
void co_lss_init(co_node_t *n);
void co_lss_rx(co_node_t *n, const hal_can_frame_t *f);
/* A node-ID configured by LSS becomes the node's (NMT reset communication). */
void co_lss_apply_pending(co_node_t *n);

/* EMCY (co_emcy.c). An error of the stack's own (a heartbeat timed out, an
 * RPDO or SYNC of the wrong length) is its state in the node (hb[].state,
 * rpdo[].bad, sync_bad): co_emcy_raise after it became active, with the
 * EMCY; co_emcy_update after it ended (EMCY 0x0000 when nothing is left). */
void co_emcy_raise(co_node_t *n, uint16_t code, const uint8_t *mfr);
void co_emcy_update(co_node_t *n);
void co_emcy_tick(co_node_t *n, uint32_t elapsed_us);
void co_emcy_clear_history(co_node_t *n);
/* Communication (re)starts: 0x1001 from the errors still active. */
void co_emcy_restart(co_node_t *n);

#endif /* HAAC_CO_INT_H */
