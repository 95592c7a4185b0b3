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
 * The entry stub is naked so that it finds the exception frame on whichever
 * stack was active (EXC_RETURN bit 2) before any C code moves SP.
 */
#include <stddef.h>
#include "stm32f4_regs.h"
#include "board.h"
#include "port.h"

extern port_fault_record_t port_fault_record; /* placed by the linker script */

void port_fault_entry(void);
void port_fault_c(const uint32_t *frame, uint32_t exc_return);

void port_outputs_init(void)
{
    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOBEN;
    (void)RCC_AHB1ENR;
    port_outputs_safe();
    GPIO_MODER(BOARD_EN_GATE_PORT) =
        (GPIO_MODER(BOARD_EN_GATE_PORT) & ~(3u << (2u * BOARD_EN_GATE_PIN))) |
        (GPIO_MODE_OUT << (2u * BOARD_EN_GATE_PIN));
    /* pull-down too, so the pin stays low if the output driver is ever off */
    GPIO_PUPDR(BOARD_EN_GATE_PORT) =
        (GPIO_PUPDR(BOARD_EN_GATE_PORT) & ~(3u << (2u * BOARD_EN_GATE_PIN))) |
        (2u << (2u * BOARD_EN_GATE_PIN));
}

void port_outputs_safe(void)
{
    GPIO_BSRR(BOARD_EN_GATE_PORT) = 1u << (BOARD_EN_GATE_PIN + 16u);
}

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
    __asm volatile("dsb" ::: "memory");
    SCB_AIRCR = SCB_AIRCR_SYSRESETREQ | (SCB_AIRCR & (7u << SCB_AIRCR_PRIGROUP_SHIFT));
    __asm volatile("dsb" ::: "memory");
    for (;;) {
        /* the reset takes a few cycles */
    }
}

__attribute__((naked)) void port_fault_entry(void)
{
    __asm volatile(
        "tst lr, #4\n\t"
        "ite eq\n\t"
        "mrseq r0, msp\n\t"
        "mrsne r0, psp\n\t"
        "mov r1, lr\n\t"
        "b port_fault_c\n\t");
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
    __asm volatile("mrs %0, ipsr" : "=r"(ipsr));
    count = port_fault_previous() != NULL ? r->count + 1u : 1u;
    r->magic = PORT_FAULT_MAGIC;
    r->count = count;
    r->exception = ipsr & 0x1FFu;
    r->cfsr = SCB_CFSR;
    r->hfsr = SCB_HFSR;
    r->mmfar = SCB_MMFAR;
    r->bfar = SCB_BFAR;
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
