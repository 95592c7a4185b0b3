/*
 * co402.c - the CiA 402 state machine (see co402.h).
 */
#include <stddef.h>
#include "co402.h"

typedef enum { CMD_SHUTDOWN, CMD_SWITCH_ON, CMD_ENABLE, CMD_DISABLE_VOLTAGE, CMD_QUICK_STOP } cmd_t;

static cmd_t decode(uint16_t cw)
{
    if ((cw & 0x0002u) == 0u) {
        return CMD_DISABLE_VOLTAGE;
    }
    if ((cw & 0x0004u) == 0u) {
        return CMD_QUICK_STOP;
    }
    if ((cw & 0x0001u) == 0u) {
        return CMD_SHUTDOWN;
    }
    return (cw & 0x0008u) == 0u ? CMD_SWITCH_ON : CMD_ENABLE;
}

void co402_init(co402_t *s)
{
    s->state = CO402_NOT_READY;
    s->last_cw = 0u;
}

void co402_ready(co402_t *s)
{
    if (s->state == CO402_NOT_READY) {
        s->state = CO402_SWITCH_ON_DISABLED;
    }
}

co402_do_t co402_controlword(co402_t *s, uint16_t cw)
{
    int reset_edge = (cw & CO402_CW_FAULT_RESET) != 0u && (s->last_cw & CO402_CW_FAULT_RESET) == 0u;
    cmd_t c = decode(cw);
    int was_on = s->state == CO402_OPERATION_ENABLED;

    s->last_cw = cw;
    switch (s->state) {
    case CO402_NOT_READY:
    case CO402_FAULT_REACTION_ACTIVE:
        return CO402_DO_NOTHING;
    case CO402_FAULT:
        if (reset_edge) {
            s->state = CO402_SWITCH_ON_DISABLED; /* 15 */
            return CO402_DO_FAULT_RESET;
        }
        return CO402_DO_NOTHING;
    case CO402_SWITCH_ON_DISABLED:
        if (c == CMD_SHUTDOWN && (cw & CO402_CW_FAULT_RESET) == 0u) {
            s->state = CO402_READY_TO_SWITCH_ON; /* 2 */
        }
        return CO402_DO_NOTHING;
    case CO402_READY_TO_SWITCH_ON:
        if (c == CMD_DISABLE_VOLTAGE || c == CMD_QUICK_STOP) {
            s->state = CO402_SWITCH_ON_DISABLED; /* 7 */
        } else if (c == CMD_SWITCH_ON) {
            s->state = CO402_SWITCHED_ON; /* 3 */
        } else if (c == CMD_ENABLE) {
            s->state = CO402_OPERATION_ENABLED; /* 3 + 4 */
            return CO402_DO_ENABLE;
        }
        return CO402_DO_NOTHING;
    case CO402_SWITCHED_ON:
        if (c == CMD_DISABLE_VOLTAGE || c == CMD_QUICK_STOP) {
            s->state = CO402_SWITCH_ON_DISABLED; /* 10 */
        } else if (c == CMD_SHUTDOWN) {
            s->state = CO402_READY_TO_SWITCH_ON; /* 6 */
        } else if (c == CMD_ENABLE) {
            s->state = CO402_OPERATION_ENABLED; /* 4 */
            return CO402_DO_ENABLE;
        }
        return CO402_DO_NOTHING;
    case CO402_OPERATION_ENABLED:
        if (c == CMD_DISABLE_VOLTAGE) {
            s->state = CO402_SWITCH_ON_DISABLED; /* 9 */
        } else if (c == CMD_QUICK_STOP) {
            s->state = CO402_QUICK_STOP_ACTIVE; /* 11 */
        } else if (c == CMD_SHUTDOWN) {
            s->state = CO402_READY_TO_SWITCH_ON; /* 8 */
        } else if (c == CMD_SWITCH_ON) {
            s->state = CO402_SWITCHED_ON; /* 5 */
        }
        return (was_on && s->state != CO402_OPERATION_ENABLED) ? CO402_DO_DISABLE : CO402_DO_NOTHING;
    case CO402_QUICK_STOP_ACTIVE:
        if (c == CMD_DISABLE_VOLTAGE) {
            s->state = CO402_SWITCH_ON_DISABLED; /* 12 */
        }
        return CO402_DO_NOTHING; /* 16 needs option codes 5..8 */
    default:
        return CO402_DO_NOTHING;
    }
}

void co402_enable_failed(co402_t *s)
{
    if (s->state == CO402_OPERATION_ENABLED) {
        s->state = CO402_SWITCHED_ON;
    }
}

void co402_reset_failed(co402_t *s)
{
    s->state = CO402_FAULT;
}

int co402_fault(co402_t *s)
{
    int was_on = s->state == CO402_OPERATION_ENABLED || s->state == CO402_QUICK_STOP_ACTIVE;

    if (s->state != CO402_FAULT) {
        s->state = CO402_FAULT_REACTION_ACTIVE; /* 13 */
    }
    return was_on;
}

void co402_quick_stop(co402_t *s)
{
    if (s->state == CO402_OPERATION_ENABLED) {
        s->state = CO402_QUICK_STOP_ACTIVE;
    }
}

void co402_disable_voltage(co402_t *s)
{
    if (s->state == CO402_READY_TO_SWITCH_ON || s->state == CO402_SWITCHED_ON ||
        s->state == CO402_OPERATION_ENABLED || s->state == CO402_QUICK_STOP_ACTIVE) {
        s->state = CO402_SWITCH_ON_DISABLED;
    }
}

void co402_period(co402_t *s)
{
    if (s->state == CO402_FAULT_REACTION_ACTIVE) {
        s->state = CO402_FAULT; /* 14 */
    } else if (s->state == CO402_QUICK_STOP_ACTIVE) {
        s->state = CO402_SWITCH_ON_DISABLED; /* 12 */
    }
}

uint16_t co402_statusword(const co402_t *s)
{
    switch (s->state) {
    case CO402_NOT_READY: return 0x0000u;
    case CO402_SWITCH_ON_DISABLED: return 0x0040u;
    case CO402_READY_TO_SWITCH_ON: return 0x0021u;
    case CO402_SWITCHED_ON: return 0x0023u | CO402_SW_VOLTAGE_ENABLED;
    case CO402_OPERATION_ENABLED: return 0x0027u | CO402_SW_VOLTAGE_ENABLED;
    case CO402_QUICK_STOP_ACTIVE: return 0x0007u | CO402_SW_VOLTAGE_ENABLED;
    case CO402_FAULT_REACTION_ACTIVE: return 0x000Fu;
    case CO402_FAULT: return 0x0008u;
    default: return 0x0000u;
    }
}

int co402_enabled(const co402_t *s)
{
    return s->state == CO402_OPERATION_ENABLED;
}

const char *co402_name(co402_state_t s)
{
    static const char *const names[] = {"NOT READY TO SWITCH ON", "SWITCH ON DISABLED", "READY TO SWITCH ON",
                                        "SWITCHED ON", "OPERATION ENABLED", "QUICK STOP ACTIVE",
                                        "FAULT REACTION ACTIVE", "FAULT"};
    return (unsigned)s < sizeof names / sizeof names[0] ? names[s] : "?";
}
