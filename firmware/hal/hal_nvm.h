/*
 * hal_nvm.h - contract of the non-volatile memory that holds the stored
 * parameters (firmware/app/store.h): two copies of equal size, in 32-bit
 * words, with NOR flash's rules: an erase sets every bit of a copy,
 * programming only clears bits. Implemented by drivers/stm32/flash_nvm.c
 * (two flash sectors), port/linux/nvm_file.c (a file) and the port bench's
 * flash model; drivers/nvm_none.c is the target without storage.
 */
#ifndef HAAC_HAL_NVM_H
#define HAAC_HAL_NVM_H

#include <stdint.h>
#include "haac_err.h"

typedef struct hal_nvm hal_nvm_t;

/* Words of one copy (the same for both). */
uint32_t hal_nvm_words(hal_nvm_t *nvm);

/* Every word of copy (0 or 1) to 0xFFFFFFFF. HAAC_OK, HAAC_EIO, HAAC_EINVAL. */
haac_err_t hal_nvm_erase(hal_nvm_t *nvm, uint8_t copy);

/* Program one word (bits can only go from 1 to 0). HAAC_OK, HAAC_EIO,
 * HAAC_EINVAL (copy or word out of range). */
haac_err_t hal_nvm_program(hal_nvm_t *nvm, uint8_t copy, uint32_t word, uint32_t value);

/* Read one word. HAAC_OK, HAAC_EIO, HAAC_EINVAL. */
haac_err_t hal_nvm_read(hal_nvm_t *nvm, uint8_t copy, uint32_t word, uint32_t *value);

/* Make the words programmed so far durable before anything programmed
 * after (a file: fsync; flash: nothing to do). HAAC_OK, HAAC_EIO. */
haac_err_t hal_nvm_flush(hal_nvm_t *nvm, uint8_t copy);

#endif /* HAAC_HAL_NVM_H */
