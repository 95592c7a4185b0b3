/* accel_can.c - hal_accel.h for the Linux port: a virtual sensor fed by the
 * plant's AccelIn frames (the event loop stores the sample, then raises
 * data-ready by calling drive_on_accel_ready). */
#include <stddef.h>
#include "linux_port.h"

haac_err_t hal_accel_start(hal_accel_t *a, uint32_t odr_hz)
{
    if (odr_hz != 800u) {
        return HAAC_EUNSUPPORTED; /* the plant produces 800 Hz */
    }
    a->have = 0;
    a->running = 1;
    return HAAC_OK;
}

void hal_accel_stop(hal_accel_t *a)
{
    a->running = 0;
    a->have = 0;
}

haac_err_t hal_accel_read(hal_accel_t *a, hal_accel_sample_t *s)
{
    if (!a->have) {
        return HAAC_EAGAIN;
    }
    *s = a->pending;
    a->have = 0;
    return HAAC_OK;
}
