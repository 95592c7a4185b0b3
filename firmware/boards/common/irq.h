/*
 * irq.h - the board's interrupt table (vectors.c), priorities and the
 * application hooks the interrupt handlers call (defined by main.c).
 *
 * The priorities come from the target file (mk/targets/<name>.mk, IRQ_PRIO,
 * as -DPORT_PRIO_<level>), which the stack report reads too; lower number
 * preempts higher (docs/mcu.md):
 *   0  TIM5   time-base wrap (a few instructions)
 *   1  CAN1   RX FIFO 0 and status change (bxCAN holds only 3 frames)
 *   2  EXTI4  accelerometer data ready (one 7-byte SPI read, ~25 us)
 *   3  TIM2   control tick: CAN drain + control step + telemetry
 *   -  main   console output, WFI
 */
#ifndef HAAC_PORT_IRQ_H
#define HAAC_PORT_IRQ_H

#if !defined(PORT_PRIO_TIMEBASE) || !defined(PORT_PRIO_CAN) || !defined(PORT_PRIO_ACCEL) || \
    !defined(PORT_PRIO_TICK)
#error "the target file's IRQ_PRIO sets PORT_PRIO_TIMEBASE, _CAN, _ACCEL and _TICK"
#endif

/* The vector table (vectors.c): 16 system exceptions, then the IRQs. */
typedef void (*port_vector_t)(void);
#define PORT_VECTORS (16u + 82u)
extern const port_vector_t port_vectors[PORT_VECTORS];

void port_app_tick(void);        /* TIM2, priority PORT_PRIO_TICK   */
void port_app_accel_ready(void); /* EXTI4, priority PORT_PRIO_ACCEL */

#endif /* HAAC_PORT_IRQ_H */
