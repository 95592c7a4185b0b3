/*
 * fault.c - what happens when the core faults (HardFault, MemManage,
 * BusFault, UsageFault, NMI), and the record of why.
 *
 * Order matters: first the outputs go to the safe state (gate driver
 * disabled: one GPIO write, no stack beyond the exception frame needed),
 * then the fault registers and the stacked PC/LR/xPSR are written to a
 * record at a fixed RAM address outside every loaded or zeroed section
 * (linker symbol port_fault_record), then a best-effort report goes out of
 * the console, then the core resets. The next boot reports the record
 * (main.c) and starts in BOOT -> IDLE with the outputs off: a fault never
 * resumes control by itself. The record survives a reset, not a power loss;
 * a checksum tells a record from RAM noise.
 *
 * The entry stub (fault_entry.c) is naked so that it finds the exception
 * frame on whichever stack was active before any C code moves SP.
 */
#include <stddef.h>
#include "stm32f4_regs.h"
#include "board.h"
#include "port_fault.h"
#include "port_power.h"
#include "port_console.h"

extern port_fault_record_t port_fault_record; /* placed by the linker script */

void port_fault_c(const uint32_t *frame, uint32_t exc_return);

static uint32_t record_check(const port_fault_record_t *r)
{
    return ~(r->magic + r->count + r->exception + r->cfsr + r->hfsr + r->mmfar + r->bfar + r->pc +
             r->lr + r->xpsr + r->exc_return);
}

const port_fault_record_t *port_fault_previous(void)
{
    const port_fault_record_t *r = &port_fault_record;
    if (r->magic != PORT_FAULT_MAGIC || r->check != record_check(r)) {
        return NULL;
    }
    return r;
}

void port_fault_clear(void)
{
    port_fault_record.magic = 0u;
    port_fault_record.count = 0u;
    port_fault_record.check = 0u;
}

void port_reset(void)
{
    cpu_dsb();
    reg_write(SCB_AIRCR, SCB_AIRCR_VECTKEY | SCB_AIRCR_SYSRESETREQ |
                             (reg_read(SCB_AIRCR) & (7u << SCB_AIRCR_PRIGROUP_SHIFT)));
    cpu_dsb();
    for (;;) {
        /* the reset takes a few cycles */
    }
}

static const char *fault_name(uint32_t exc)
{
    switch (exc) {
    case 2u: return "NMI";
    case 3u: return "HardFault";
    case 4u: return "MemManage";
    case 5u: return "BusFault";
    case 6u: return "UsageFault";
    default: return "unexpected interrupt";
    }
}

void port_fault_c(const uint32_t *frame, uint32_t exc_return)
{
    port_fault_record_t *r = &port_fault_record;
    uint32_t ipsr;
    uint32_t count;

    port_outputs_safe();
    ipsr = cpu_ipsr();
    count = port_fault_previous() != NULL ? r->count + 1u : 1u;
    r->magic = PORT_FAULT_MAGIC;
    r->count = count;
    r->exception = ipsr & 0x1FFu;
    r->cfsr = reg_read(SCB_CFSR);
    r->hfsr = reg_read(SCB_HFSR);
    r->mmfar = reg_read(SCB_MMFAR);
    r->bfar = reg_read(SCB_BFAR);
    /* a corrupt SP would fault again on these reads: only use it if it
     * points into SRAM */
    if ((uintptr_t)frame >= 0x20000000u && (uintptr_t)frame < 0x20020000u - 32u) {
        r->lr = frame[5];
        r->pc = frame[6];
        r->xpsr = frame[7];
    } else {
        r->lr = r->pc = r->xpsr = 0u;
    }
    r->exc_return = exc_return;
    r->check = record_check(r);

    console_puts("\nFAULT: ");
    console_puts(fault_name(r->exception));
    console_puts(" pc ");
    console_put_hex32(r->pc);
    console_puts(" cfsr ");
    console_put_hex32(r->cfsr);
    console_puts(" hfsr ");
    console_put_hex32(r->hfsr);
    console_puts("; outputs safe, resetting\n");
    port_reset();
}

uint32_t port_reset_flags(void)
{
    uint32_t f = reg_read(RCC_CSR) & 0xFE000000u;
    reg_set(RCC_CSR, RCC_CSR_RMVF);
    return f;
}
