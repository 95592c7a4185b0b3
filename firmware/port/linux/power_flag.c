/* power_flag.c - hal_power.h for a process: no power stage, the switch is
 * kept as a flag and logged with -v (the host's plant applies the torque). */
#include <stdio.h>
#include "linux_port.h"

haac_err_t hal_power_set(hal_power_t *p, int on)
{
    if (p->verbose && (on != 0) != (p->on != 0)) {
        fprintf(stderr, "haac-drive: power stage %s\n", on ? "on" : "off");
    }
    p->on = on != 0;
    return HAAC_OK;
}
