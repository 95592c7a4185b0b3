/*
 * startup.c - reset handler and vector table of the drive image.
 *
 * Reset: copy .data from flash, zero .bss, enable the FPU (float build),
 * enable the separate fault exceptions and divide-by-zero trapping, then
 * main(). No C library start-up: the image has no heap and no stdio, and
 * newlib's crt0 would bring both.
 * Vectors: every fault goes to the fault handler (fault.c); every interrupt
 * this port does not use goes there too, because an interrupt nobody
 * enabled is a fault of its own.
 */
#include <stdint.h>
#include "stm32f4_regs.h"
#include "port_fault.h"
#include "port_irq.h"
#include "haac_config.h"

extern uint32_t __data_load;
extern uint32_t __data_start;
extern uint32_t __data_end;
extern uint32_t __bss_start;
extern uint32_t __bss_end;
extern uint32_t __stack_top;

int main(void);
void Reset_Handler(void);
void port_fault_entry(void);
void CAN1_TX_IRQHandler(void);
void CAN1_RX0_IRQHandler(void);
void CAN1_SCE_IRQHandler(void);
void TIM2_IRQHandler(void);
void TIM5_IRQHandler(void);
void EXTI4_IRQHandler(void);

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

#define V_FAULT port_fault_entry

HAAC_STATIC_ASSERT(PORT_VECTORS == 16u + IRQ_COUNT, vector_count);

/* 16 system exceptions, then IRQ 0..81 in order (RM0090 table 61). */
__attribute__((section(".vectors"), used)) const port_vector_t port_vectors[PORT_VECTORS] = {
    (port_vector_t)(uintptr_t)&__stack_top,
    Reset_Handler,
    V_FAULT, /* NMI */
    V_FAULT, /* HardFault */
    V_FAULT, /* MemManage */
    V_FAULT, /* BusFault */
    V_FAULT, /* UsageFault */
    0,
    0,
    0,
    0,
    V_FAULT, /* SVCall */
    V_FAULT, /* DebugMon */
    0,
    V_FAULT, /* PendSV */
    V_FAULT, /* SysTick: a counter, its interrupt stays off */
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, /* .. IRQ 7 */
    V_FAULT, V_FAULT,
    EXTI4_IRQHandler, /* IRQ 10 */
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, /* .. IRQ 18 */
    CAN1_TX_IRQHandler, /* IRQ 19 */
    CAN1_RX0_IRQHandler, /* IRQ 20 */
    V_FAULT,
    CAN1_SCE_IRQHandler, /* IRQ 22 */
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT,
    TIM2_IRQHandler, /* IRQ 28 */
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, /* .. IRQ 36 */
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, /* .. IRQ 44 */
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT,
    TIM5_IRQHandler, /* IRQ 50 */
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, /* .. IRQ 58 */
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, /* .. IRQ 66 */
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, /* .. IRQ 74 */
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, /* .. IRQ 81 */
};
