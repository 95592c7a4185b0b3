/*
 * bench_config.c - the bench's source of the drive's boot configuration:
 * the board's (config.c, built as board_config_load) with what the test
 * changes in it.
 */
#include <stddef.h>
#include "config.h"
#include "bench_config.h"

void board_config_load(drive_config_t *cfg);

static void (*edit)(drive_config_t *cfg);

void bench_config_edit(void (*fn)(drive_config_t *cfg)) { edit = fn; }

void port_config_load(drive_config_t *cfg)
{
    board_config_load(cfg);
    if (edit != NULL) {
        edit(cfg);
    }
}
