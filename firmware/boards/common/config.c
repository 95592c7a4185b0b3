/*
 * config.c - the drive's boot configuration: the defaults of drive.h
 * (HAAC, paper preset, 2-link arm, 800 Hz, tick sync) with this board's
 * accelerometer rate and watchdog timeout.
 */
#include "config.h"

#define PORT_WDG_TIMEOUT_MS 100u
#define PORT_ACCEL_ODR_HZ 800u

void port_config_load(drive_config_t *cfg)
{
    drive_config_default(cfg, &PORT_BACKEND);
    cfg->accel_odr_hz = PORT_ACCEL_ODR_HZ;
    cfg->wdg_timeout_ms = PORT_WDG_TIMEOUT_MS;
}
