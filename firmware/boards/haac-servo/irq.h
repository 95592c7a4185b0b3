/*
 * port_irq.h - interrupt priorities of the port and the application hooks
 * the interrupt handlers call (defined by main.c).
 *
 * Priorities (lower number preempts higher; docs/mcu.md):
 *   0  TIM5   time-base wrap (a few instructions)
 *   1  CAN1   RX FIFO 0 and status change (bxCAN holds only 3 frames)
 *   2  EXTI4  accelerometer data ready (one 7-byte SPI read, ~25 us)
 *   3  TIM2   control tick: CAN drain + control step + telemetry
 *   -  main   console output, WFI
 */
#ifndef HAAC_PORT_IRQ_H
#define HAAC_PORT_IRQ_H

#define PORT_PRIO_TIMEBASE 0u
#define PORT_PRIO_CAN 1u
#define PORT_PRIO_ACCEL 2u
#define PORT_PRIO_TICK 3u

/* The vector table (startup.c): 16 system exceptions, then the IRQs. */
typedef void (*port_vector_t)(void);
#define PORT_VECTORS (16u + 82u)
extern const port_vector_t port_vectors[PORT_VECTORS];

void port_app_tick(void);        /* TIM2, priority PORT_PRIO_TICK   */
void port_app_accel_ready(void); /* EXTI4, priority PORT_PRIO_ACCEL */

#endif /* HAAC_PORT_IRQ_H */
