/*
 * config.h - where the drive's configuration comes from at boot
 * (config.c): the defaults of drive.h with this board's settings. The bench
 * (tests/port) links its own, to boot the image with other configurations.
 */
#ifndef HAAC_PORT_CONFIG_H
#define HAAC_PORT_CONFIG_H

#include "drive.h"

/* The numeric backend of this image's control core. */
#if HAAC_NUM_FIXED
#define PORT_BACKEND ctrl_backend_q16
#else
#define PORT_BACKEND ctrl_backend_f32
#endif

/* Fill *cfg with the configuration to boot with. */
void port_config_load(drive_config_t *cfg);

#endif /* HAAC_PORT_CONFIG_H */
