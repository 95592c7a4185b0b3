/*
 * co402.h - the CiA 402 drive state machine (CiA 402-2 section 7.3 /
 * IEC 61800-7-201): controlword 0x6040 in, statusword 0x6041 out.
 *
 * Pure: it decides the state and tells the caller what the power stage must
 * do (co402_do_t); the caller does it and reports back where that needs an
 * answer (enabling can fail, a fault may not be resettable). The drive's
 * own states map onto it (docs/canopen.md):
 *
 *   NOT READY TO SWITCH ON  drive BOOT
 *   SWITCH ON DISABLED, READY TO SWITCH ON, SWITCHED ON   drive IDLE
 *   OPERATION ENABLED       drive RUN
 *   QUICK STOP ACTIVE       zero torque for one period, then SWITCH ON
 *                           DISABLED (quick stop option code 0 only)
 *   FAULT REACTION ACTIVE   zero torque sent (the drive's fault reaction),
 *                           FAULT at the next period
 *   FAULT                   drive FAULT; fault reset (bit 7 rising) ->
 *                           SWITCH ON DISABLED if the drive clears it
 *
 * Commands (controlword bits 7, 3..0; disable voltage wins over quick stop,
 * quick stop over the rest):
 *   shutdown 0xxx x110, switch on 0xxx 0111, enable operation 0xxx 1111,
 *   disable operation 0xxx 0111 (in OPERATION ENABLED), disable voltage
 *   0xxx xx0x, quick stop 0xxx x01x, fault reset 0->1 of bit 7.
 */
#ifndef HAAC_CO402_H
#define HAAC_CO402_H

#include <stdint.h>

typedef enum {
    CO402_NOT_READY = 0,
    CO402_SWITCH_ON_DISABLED = 1,
    CO402_READY_TO_SWITCH_ON = 2,
    CO402_SWITCHED_ON = 3,
    CO402_OPERATION_ENABLED = 4,
    CO402_QUICK_STOP_ACTIVE = 5,
    CO402_FAULT_REACTION_ACTIVE = 6,
    CO402_FAULT = 7
} co402_state_t;

/* What the caller must do after co402_controlword. */
typedef enum {
    CO402_DO_NOTHING = 0,
    CO402_DO_ENABLE = 1,      /* start the control (co402_enable_failed if it cannot) */
    CO402_DO_DISABLE = 2,     /* zero torque, stop the control                        */
    CO402_DO_FAULT_RESET = 3  /* clear the drive's fault (co402_reset_failed if not)  */
} co402_do_t;

/* Statusword bits beyond the state. */
#define CO402_SW_VOLTAGE_ENABLED 0x0010u
#define CO402_SW_WARNING 0x0080u
#define CO402_SW_REMOTE 0x0200u
#define CO402_SW_TARGET_REACHED 0x0400u
#define CO402_SW_INTERNAL_LIMIT 0x0800u
#define CO402_SW_OMS_12 0x1000u   /* CSP/CST: the target value is followed */
#define CO402_SW_OMS_13 0x2000u   /* CSP: following error                  */

#define CO402_CW_FAULT_RESET 0x0080u

typedef struct {
    co402_state_t state;
    uint16_t last_cw;
} co402_t;

/* NOT READY TO SWITCH ON, no controlword seen. */
void co402_init(co402_t *s);

/* Initialisation done: NOT READY -> SWITCH ON DISABLED (transition 1). */
void co402_ready(co402_t *s);

/* A new controlword; returns what the power stage must do now. */
co402_do_t co402_controlword(co402_t *s, uint16_t cw);

/* Enabling failed: back to SWITCHED ON. */
void co402_enable_failed(co402_t *s);

/* The fault could not be reset: stay in FAULT. */
void co402_reset_failed(co402_t *s);

/* A fault (any state but FAULT): FAULT REACTION ACTIVE. Returns 1 if the
 * caller must take the outputs to the safe state (they were on). */
int co402_fault(co402_t *s);

/* A quick stop or disable voltage by the drive itself (e.g. the abort
 * connection option): from OPERATION ENABLED. */
void co402_quick_stop(co402_t *s);
void co402_disable_voltage(co402_t *s);

/* One period passed: FAULT REACTION ACTIVE -> FAULT (14), QUICK STOP
 * ACTIVE -> SWITCH ON DISABLED (12, option code 0). */
void co402_period(co402_t *s);

/* The state bits of the statusword (bits 0-3, 5, 6). */
uint16_t co402_statusword(const co402_t *s);

/* 1 in OPERATION ENABLED. */
int co402_enabled(const co402_t *s);

/* A readable name ("OPERATION ENABLED"). */
const char *co402_name(co402_state_t s);

#endif /* HAAC_CO402_H */
