/*
 * hal_accel.h - contract of the accelerometer (section IV vibration sensor).
 *
 * The sensor produces samples at its output data rate (800 Hz) and signals
 * each with a data-ready event; the port then calls drive_on_accel_ready()
 * (app/drive.h), in interrupt context on an MCU, which reads the sample with
 * hal_accel_read() and pushes it into the sampler's SPSC ring.
 *   drivers/stm32/spi_adxl345.c: an SPI part with a data-ready line (docs/mcu.md)
 *   port/linux, port/sil: samples arrive from the plant over CAN
 */
#ifndef HAAC_HAL_ACCEL_H
#define HAAC_HAL_ACCEL_H

#include <stdint.h>
#include "haac_err.h"

typedef struct {
    int32_t circ_ug; /* circumferential (torsional) axis, micro-g        */
    uint16_t seq;    /* the source's sample counter (0 if it has none)  */
} hal_accel_sample_t;

typedef struct hal_accel hal_accel_t;

/* Start sampling at odr_hz. HAAC_OK, HAAC_EINVAL, HAAC_EUNSUPPORTED (rate
 * not offered by the part), HAAC_EIO (sensor not answering), HAAC_ETIMEOUT. */
haac_err_t hal_accel_start(hal_accel_t *a, uint32_t odr_hz);

/* Stop sampling (no more data-ready events). */
void hal_accel_stop(hal_accel_t *a);

/* Read the sample that raised data-ready. HAAC_OK, HAAC_EAGAIN (no new
 * sample), HAAC_EIO. Callable from interrupt context. */
haac_err_t hal_accel_read(hal_accel_t *a, hal_accel_sample_t *s);

#endif /* HAAC_HAL_ACCEL_H */
