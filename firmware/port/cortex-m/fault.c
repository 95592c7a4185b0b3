/*
 * fault.c - what happens when the core faults (HardFault, MemManage,
 * BusFault, UsageFault, NMI), and what of it and of the reset cause
 * survives the reset.
 *
 * Order matters: the entry stub (fault_entry.c) has switched the power stage
 * off and moved MSP to the fault stack before any C runs; port_fault_c then
 * writes the fault registers and, if the stacked frame lies inside the main
 * stack, the stacked PC/LR/xPSR to a record in no-init RAM (.noinit, a fixed
 * address outside every loaded or zeroed section), sends a best-effort line
 * to the console and resets the core. A frame outside the main stack (an
 * overflow: the stack ran off the bottom of SRAM) is recorded as such and
 * not read.
 *
 * The reset record latches the watchdog resets among the reset causes the
 * chip's driver read (PORT_RESET_*, rcc.c reads and clears RCC_CSR): the
 * chip's flags are cleared at every boot, the record keeps them until the
 * host has seen the fault. Both records survive resets, not a power loss; a checksum tells
 * a record from RAM noise. main.c turns them into a latched FAULT
 * (HardFault, Watchdog) that ClearFault ends (port_boot_cause_clear).
 */
#include <stddef.h>
#include "cortex_m.h"
#include "fault.h"
#include "gpio_power.h"
#include "usart.h"

#define PORT_RESET_MAGIC 0x52535452u /* "RSTR" */
#define MAIN_STACK_FRAME_BYTES 32u

typedef struct {
    uint32_t magic;
    uint32_t flags; /* PORT_RESET_*WATCHDOG causes latched since the record was cleared */
    uint32_t count; /* watchdog resets among them */
    uint32_t check;
} port_reset_record_t;

__attribute__((section(".noinit"))) port_fault_record_t port_fault_record;
__attribute__((section(".noinit"))) static port_reset_record_t port_reset_record;

extern uint32_t __stack_bottom;
extern uint32_t __stack_top;

void port_fault_c(const uint32_t *frame, uint32_t exc_return);

static uint32_t record_check(const port_fault_record_t *r)
{
    return ~(r->magic + r->count + r->exception + r->cfsr + r->hfsr + r->mmfar + r->bfar + r->pc +
             r->lr + r->xpsr + r->exc_return + r->flags);
}

static uint32_t reset_check(const port_reset_record_t *r) { return ~(r->magic + r->flags + r->count); }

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

/* On the fault stack, with the power stage off (fault_entry.c). */
void port_fault_c(const uint32_t *frame, uint32_t exc_return)
{
    port_fault_record_t *r = &port_fault_record;
    uintptr_t lo = (uintptr_t)&__stack_bottom;
    uintptr_t hi = (uintptr_t)&__stack_top;
    uint32_t count;

    port_outputs_safe(); /* again: cheap, and the stub may be bypassed by a debugger */
    count = port_fault_previous() != NULL ? r->count + 1u : 1u;
    r->magic = PORT_FAULT_MAGIC;
    r->count = count;
    r->exception = cpu_ipsr() & 0x1FFu;
    r->cfsr = reg_read(SCB_CFSR);
    r->hfsr = reg_read(SCB_HFSR);
    r->mmfar = reg_read(SCB_MMFAR);
    r->bfar = reg_read(SCB_BFAR);
    r->flags = 0u;
    /* read the stacked frame only if it lies inside the main stack (or the
     * process stack is in use): an overflowed frame is below SRAM */
    if ((exc_return & 4u) == 0u && ((uintptr_t)frame < lo || (uintptr_t)frame > hi - MAIN_STACK_FRAME_BYTES)) {
        r->flags |= PORT_FAULT_STACK_OVERFLOW;
        r->lr = r->pc = r->xpsr = 0u;
    } else {
        r->lr = frame[5];
        r->pc = frame[6];
        r->xpsr = frame[7];
    }
    r->exc_return = exc_return;
    r->check = record_check(r);

    console_puts("\nFAULT: ");
    console_puts(fault_name(r->exception));
    if ((r->flags & PORT_FAULT_STACK_OVERFLOW) != 0u) {
        console_puts(" (main stack overflow)");
    }
    console_puts(" pc ");
    console_put_hex32(r->pc);
    console_puts(" cfsr ");
    console_put_hex32(r->cfsr);
    console_puts(" hfsr ");
    console_put_hex32(r->hfsr);
    console_puts("; outputs safe, resetting\n");
    port_reset();
}

uint32_t port_reset_latch(uint32_t cause)
{
    port_reset_record_t *rr = &port_reset_record;
    uint32_t wdg = cause & (PORT_RESET_WATCHDOG | PORT_RESET_WINDOW_WATCHDOG);

    if (rr->magic != PORT_RESET_MAGIC || rr->check != reset_check(rr) || (cause & PORT_RESET_POWER_ON) != 0u) {
        rr->magic = PORT_RESET_MAGIC; /* power-on, or noise: a new record */
        rr->flags = 0u;
        rr->count = 0u;
    }
    if (wdg != 0u) {
        rr->flags |= wdg;
        rr->count++;
    }
    rr->check = reset_check(rr);
    return cause;
}

uint32_t port_boot_cause(uint32_t *watchdog_resets)
{
    const port_reset_record_t *rr = &port_reset_record;
    int valid = rr->magic == PORT_RESET_MAGIC && rr->check == reset_check(rr);

    if (watchdog_resets != NULL) {
        *watchdog_resets = valid ? rr->count : 0u;
    }
    return (port_fault_previous() != NULL ? PORT_BOOT_HARD_FAULT : 0u) |
           (valid && rr->flags != 0u ? PORT_BOOT_WATCHDOG : 0u);
}

void port_boot_cause_clear(void)
{
    port_reset_record_t *rr = &port_reset_record;

    port_fault_clear();
    rr->magic = PORT_RESET_MAGIC;
    rr->flags = 0u;
    rr->count = 0u;
    rr->check = reset_check(rr);
}
