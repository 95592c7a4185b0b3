/*
 * fault.h - the fault record and the reset (fault.c): what survives a
 * reset, and how the drive resets itself.
 */
#ifndef HAAC_PORT_FAULT_H
#define HAAC_PORT_FAULT_H

#include <stdint.h>

#define PORT_FAULT_MAGIC 0x46415554u /* "FAUT" */

typedef struct {
    uint32_t magic;      /* PORT_FAULT_MAGIC when the record is valid */
    uint32_t count;      /* faults since the record was cleared       */
    uint32_t exception;  /* IPSR number: 2 NMI, 3 HardFault, 4 MemManage, 5 BusFault, 6 UsageFault */
    uint32_t cfsr;
    uint32_t hfsr;
    uint32_t mmfar;
    uint32_t bfar;
    uint32_t pc;         /* stacked return address            */
    uint32_t lr;
    uint32_t xpsr;
    uint32_t exc_return;
    uint32_t flags;      /* PORT_FAULT_* */
    uint32_t check;      /* ~(sum of the words above)         */
} port_fault_record_t;

#define PORT_FAULT_STACK_OVERFLOW (1u << 0) /* the frame lay outside the main stack: not read */

/* The fault record left by the previous run, or NULL if there is none
 * valid; port_fault_clear() forgets it. Survives a reset, not a power cycle. */
const port_fault_record_t *port_fault_previous(void);
void port_fault_clear(void);

/* Software reset (the drive restarts in BOOT, outputs off). */
void port_reset(void) __attribute__((noreturn));

/* Causes of the last reset, as the chip's driver reports them (rcc.h,
 * port_reset_cause); 0: the chip recorded none. */
#define PORT_RESET_WATCHDOG (1u << 0)        /* independent watchdog */
#define PORT_RESET_WINDOW_WATCHDOG (1u << 1)
#define PORT_RESET_SOFTWARE (1u << 2)
#define PORT_RESET_POWER_ON (1u << 3)
#define PORT_RESET_PIN (1u << 4)
#define PORT_RESET_BROWN_OUT (1u << 5)
#define PORT_RESET_LOW_POWER (1u << 6)

/* Latch a watchdog reset among cause (PORT_RESET_*) in no-init RAM (a
 * power-on starts the latch anew), once at boot; returns cause. */
uint32_t port_reset_latch(uint32_t cause);

/* What the previous runs left to report, until port_boot_cause_clear():
 * PORT_BOOT_HARD_FAULT (a fault record), PORT_BOOT_WATCHDOG (a watchdog
 * reset since the last clear; *watchdog_resets of them, may be NULL). */
#define PORT_BOOT_HARD_FAULT (1u << 0)
#define PORT_BOOT_WATCHDOG (1u << 1)
uint32_t port_boot_cause(uint32_t *watchdog_resets);
/* The host has seen it: forget the fault record and the latched flags. */
void port_boot_cause_clear(void);

#endif /* HAAC_PORT_FAULT_H */
