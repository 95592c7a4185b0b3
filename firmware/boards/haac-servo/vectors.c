/*
 * vectors.c - the haac-servo board's vector table: the stack top, the
 * Cortex-M reset handler (port/cortex-m/startup.c), then every system
 * exception and IRQ. Every fault goes to the fault entry (fault_entry.c);
 * every interrupt this board does not use goes there too, because an
 * interrupt nobody enabled is a fault of its own.
 */
#include <stdint.h>
#include "stm32f4_regs.h"
#include "irq.h"
#include "haac_config.h"

extern uint32_t __stack_top;

void Reset_Handler(void);
void port_fault_entry(void);
void CAN1_TX_IRQHandler(void);
void CAN1_RX0_IRQHandler(void);
void CAN1_SCE_IRQHandler(void);
void TIM2_IRQHandler(void);
void TIM5_IRQHandler(void);
void EXTI4_IRQHandler(void);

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
