/*
 * fault_entry.c - the entry stub of every fault and unused vector (Cortex-M
 * only: not part of the bench build).
 *
 * Naked, and no C before the power stage is off and the stack is valid: a
 * stack overflow runs the main stack off the bottom of SRAM, the fault's own
 * exception frame could not be pushed there, and any push by C code would
 * fault again inside the HardFault handler, which locks the core up (only
 * the IWDG would recover it, ~190 ms later). So the stub
 *   1. switches the gate driver off (one store to the board's EN_GATE BSRR),
 *   2. finds the exception frame (MSP or PSP by EXC_RETURN bit 2) and keeps
 *      its address in r0 and EXC_RETURN in r1, without reading it,
 *   3. loads MSP with the top of the fault stack (.fault_stack),
 * then branches to port_fault_c (fault.c), which checks the frame's address
 * before it reads it.
 */
#include <stdint.h>
#include "board.h"

void port_fault_entry(void);

/* the board's literal forms for the assembly (board.h; the power driver,
 * gpio_power.c, checks them against the register map) */
#define EN_GATE_BSRR BOARD_EN_GATE_BSRR_LIT
#define EN_GATE_OFF BOARD_EN_GATE_OFF_LIT
#define STR_(x) #x
#define STR(x) STR_(x)

__attribute__((naked)) void port_fault_entry(void)
{
    __asm volatile(
        "ldr r0, =" STR(EN_GATE_BSRR) "\n\t"
        "ldr r1, =" STR(EN_GATE_OFF) "\n\t"
        "str r1, [r0]\n\t"
        "tst lr, #4\n\t"
        "ite eq\n\t"
        "mrseq r0, msp\n\t"
        "mrsne r0, psp\n\t"
        "mov r1, lr\n\t"
        "ldr r2, =__fault_stack_top\n\t"
        "msr msp, r2\n\t"
        "isb\n\t"
        "b port_fault_c\n\t"
        ".ltorg\n\t");
}
