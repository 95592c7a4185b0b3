/*
 * port_fault.h - the fault record and the reset (fault.c): what survives a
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
    uint32_t check;      /* ~(sum of the words above)         */
} port_fault_record_t;

/* The fault record left by the previous run, or NULL if there is none
 * valid; port_fault_clear() forgets it. Survives a reset, not a power cycle. */
const port_fault_record_t *port_fault_previous(void);
void port_fault_clear(void);

/* Software reset (the drive restarts in BOOT, outputs off). */
void port_reset(void) __attribute__((noreturn));

/* Reset cause from RCC_CSR (RCC_CSR_*RSTF bits), read once at boot and
 * cleared. */
uint32_t port_reset_flags(void);

#endif /* HAAC_PORT_FAULT_H */
