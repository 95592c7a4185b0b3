/*
 * qemu_overflow.c - the boot configuration of the stack-overflow image
 * (make port-test, on QEMU's STM32F405 board): on the first boot it recurses
 * until the main stack runs off the bottom of SRAM; on the boot after the
 * fault (a fault record exists) it loads the board's configuration.
 * Linked instead of config.c; the rest of the image is the drive's.
 */
#include "config.h"
#include "fault.h"

static int deep(volatile int n)
{
    volatile char frame[64];

    frame[0] = (char)n;
    return deep(n + 1) + frame[0] + frame[63];
}

void port_config_load(drive_config_t *cfg)
{
    drive_config_default(cfg, &PORT_BACKEND);
    cfg->accel_odr_hz = 800u;
    cfg->wdg_timeout_ms = 100u;
    if (port_fault_previous() == NULL) {
        (void)deep(0);
    }
}
