/*
 * spi_adxl345.h - the ADXL345 on SPI1 + an EXTI line (spi_adxl345.c; pins: board.h); the
 * application sees hal_accel.h.
 */
#ifndef HAAC_PORT_ACCEL_H
#define HAAC_PORT_ACCEL_H

#include <stdint.h>
#include "haac_err.h"
#include "hal_accel.h"
#include "rcc.h"

extern hal_accel_t port_accel;

/* SPI1 + EXTI set-up for the ADXL345. HAAC_OK, HAAC_EINVAL. */
haac_err_t port_accel_init(hal_accel_t *a, const port_clocks_t *clk);
/* Is an ADXL345 answering (DEVID)? HAAC_OK, HAAC_EIO, HAAC_EINVAL. */
haac_err_t port_accel_probe(hal_accel_t *a);
/* Data-ready events seen. */
uint32_t port_accel_events(const hal_accel_t *a);
/* From the tick: if INT1 is high while no data-ready is pending (an edge
 * missed while masked, or a failed read), pend the line again. */
void port_accel_poll(hal_accel_t *a);

#endif /* HAAC_PORT_ACCEL_H */
