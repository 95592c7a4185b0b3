/*
 * vectors.c - the boards' vector table (STM32F4/F2): the stack top, the
 * Cortex-M reset handler (port/cortex-m/startup.c), then every system
 * exception and IRQ. Every fault goes to the fault entry (fault_entry.c);
 * every interrupt this board does not use goes there too, because an
 * interrupt nobody enabled is a fault of its own.
 */
#include <stdint.h>
#include "stm32f4_regs.h"
#include "board.h"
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

/* the accelerometer's data-ready line (board.h, 0..4: IRQ 6..10), its
 * handler named after it (spi_adxl345.c) */
#define V_ACCEL_(n) EXTI##n##_IRQHandler
#define V_ACCEL(n) V_ACCEL_(n)
void V_ACCEL(BOARD_ACCEL_INT_PIN)(void);

#define V_FAULT port_fault_entry
#define V_EXTI0 V_FAULT
#define V_EXTI1 V_FAULT
#define V_EXTI2 V_FAULT
#define V_EXTI3 V_FAULT
#define V_EXTI4 V_FAULT
#if BOARD_ACCEL_INT_PIN == 0
#undef V_EXTI0
#define V_EXTI0 V_ACCEL(0)
#elif BOARD_ACCEL_INT_PIN == 1
#undef V_EXTI1
#define V_EXTI1 V_ACCEL(1)
#elif BOARD_ACCEL_INT_PIN == 2
#undef V_EXTI2
#define V_EXTI2 V_ACCEL(2)
#elif BOARD_ACCEL_INT_PIN == 3
#undef V_EXTI3
#define V_EXTI3 V_ACCEL(3)
#elif BOARD_ACCEL_INT_PIN == 4
#undef V_EXTI4
#define V_EXTI4 V_ACCEL(4)
#else
#error "BOARD_ACCEL_INT_PIN: EXTI line 0..4"
#endif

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
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, /* .. IRQ 5 */
    V_EXTI0, V_EXTI1, V_EXTI2, V_EXTI3, V_EXTI4, /* IRQ 6..10: EXTI0..4 */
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
