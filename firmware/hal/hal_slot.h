/*
 * hal_slot.h - contract of the two firmware slots (firmware/boot/boot.h):
 * byte reads, 32-bit word programs that only clear bits (NOR flash), and
 * sector erases. Implemented by drivers/stm32/flash_slot.c (the MCU's
 * sectors 4-7 and 8-11, flash_layout.h), port/linux/slot_file.c (a file per
 * slot, --slots DIR) and the tests' memory.
 */
#ifndef HAAC_HAL_SLOT_H
#define HAAC_HAL_SLOT_H

#include <stdint.h>
#include "haac_err.h"

#define HAL_SLOTS 2u

typedef struct hal_slots hal_slots_t;

/* Bytes of slot (0 = A, 1 = B). */
uint32_t hal_slot_size(hal_slots_t *s, uint8_t slot);

/* Read n bytes at off. HAAC_OK, HAAC_EIO, HAAC_EINVAL (outside the slot). */
haac_err_t hal_slot_read(hal_slots_t *s, uint8_t slot, uint32_t off, void *buf, uint32_t n);

/* Program the word at off (4-aligned): the stored bits AND value.
 * HAAC_OK, HAAC_EIO, HAAC_EINVAL. */
haac_err_t hal_slot_program(hal_slots_t *s, uint8_t slot, uint32_t off, uint32_t value);

/* Erase the sector that holds off; *end: the first byte after it.
 * HAAC_OK, HAAC_EIO, HAAC_EINVAL. */
haac_err_t hal_slot_erase(hal_slots_t *s, uint8_t slot, uint32_t off, uint32_t *end);

#endif /* HAAC_HAL_SLOT_H */
