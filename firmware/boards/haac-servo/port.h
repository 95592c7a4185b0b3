/*
 * port.h - the STM32F4/F2 servo-drive port as main.c sees it, one header
 * per concern:
 *   port_clock.h   clock tree, bounded register waits
 *   port_console.h USART1 text console
 *   port_can.h     bxCAN configuration and counters
 *   port_tick.h    control tick and time base
 *   port_accel.h   the ADXL345 accelerometer
 *   port_wdg.h     independent watchdog
 *   port_power.h   EN_GATE, the safe output
 *   port_fault.h   fault record, reset cause, reset
 *   port_cycles.h  SysTick cycle counter
 *   port_irq.h     interrupt priorities, the application hooks
 * The application sees only the HAL contracts (firmware/hal).
 */
#ifndef HAAC_PORT_H
#define HAAC_PORT_H

#include "port_clock.h"
#include "port_console.h"
#include "port_can.h"
#include "port_tick.h"
#include "port_accel.h"
#include "port_wdg.h"
#include "port_power.h"
#include "port_fault.h"
#include "port_cycles.h"
#include "port_irq.h"

#endif /* HAAC_PORT_H */
