/* bench_config.h - let a test change the configuration the image boots with. */
#ifndef HAAC_BENCH_CONFIG_H
#define HAAC_BENCH_CONFIG_H

#include "drive.h"

/* fn (or NULL) edits the board's configuration at every boot. */
void bench_config_edit(void (*fn)(drive_config_t *cfg));

#endif /* HAAC_BENCH_CONFIG_H */
