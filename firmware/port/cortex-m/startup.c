/*
 * startup.c - the reset handler of a Cortex-M3/M4 image (the vector table
 * is the boards', boards/common/vectors.c, or a board's own).
 *
 * Reset: copy .data from flash, zero .bss, enable the FPU (float build),
 * enable the separate fault exceptions and divide-by-zero trapping, then
 * main(). No C library start-up: the image has no heap and no stdio, and
 * newlib's crt0 would bring both.
 */
#include <stdint.h>
#include "cortex_m.h"
#include "fault.h"

extern uint32_t __data_load;
extern uint32_t __data_start;
extern uint32_t __data_end;
extern uint32_t __bss_start;
extern uint32_t __bss_end;

int main(void);
void Reset_Handler(void);

void Reset_Handler(void)
{
    const uint32_t *src = &__data_load;
    uint32_t *dst;

    for (dst = &__data_start; dst < &__data_end;) {
        *dst++ = *src++;
    }
    for (dst = &__bss_start; dst < &__bss_end;) {
        *dst++ = 0u;
    }
#if defined(__ARM_FP)
    /* CP10/CP11 full access; lazy stacking of the FP context stays on
     * (reset default), so ISRs that use no FP register pay nothing */
    reg_set(SCB_CPACR, 0xFu << 20);
    cpu_dsb();
    cpu_isb();
#endif
    reg_set(SCB_SHCSR, SCB_SHCSR_FAULTS_EN);
    reg_set(SCB_CCR, SCB_CCR_DIV_0_TRP);
    (void)main();
    port_reset(); /* main never returns; if it did, start again safely */
}
