/*
 * fault_entry.c - the entry stub of every fault and unused vector (Cortex-M
 * only: not part of the bench build). Naked, so that it finds the exception
 * frame on whichever stack was active (EXC_RETURN bit 2) before any C code
 * moves SP; then port_fault_c (fault.c).
 */
#include <stdint.h>

void port_fault_entry(void);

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
