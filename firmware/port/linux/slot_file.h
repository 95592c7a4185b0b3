/*
 * slot_file.h - the Linux drive's firmware slots (--slots DIR): hal_slot.h on
 * two files, DIR/slot-a.bin and DIR/slot-b.bin, of the MCU's slot sizes and
 * sectors (flash_layout.h: A 448 KiB from a 64 KiB sector, B 512 KiB of
 * 128 KiB sectors), with NOR flash's rules. They hold MCU images: the drive
 * verifies and reports them, it does not run them.
 */
#ifndef HAAC_SLOT_FILE_H
#define HAAC_SLOT_FILE_H

#include <stdint.h>
#include "hal_slot.h"

struct hal_slots {
    int fd[HAL_SLOTS];
    uint32_t size[HAL_SLOTS];
    uint32_t erases;
    uint32_t programs;
};

/* Each slot's vector table as the MCU's (the load address its image names). */
extern const uint32_t linux_slot_vectors[HAL_SLOTS];

/* Open (create: erased) the two files in dir. HAAC_OK, HAAC_EIO (message on stderr). */
haac_err_t linux_slots_open(hal_slots_t *s, const char *dir);
void linux_slots_close(hal_slots_t *s);

#endif /* HAAC_SLOT_FILE_H */
