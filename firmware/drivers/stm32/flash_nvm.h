/*
 * flash_nvm.h - hal_nvm.h on the STM32F4's embedded flash (flash_nvm.c):
 * copy 0 in sector 2 (0x08008000), copy 1 in sector 3 (0x0800C000), as
 * flash_layout.h places them; the sector erase and word program the slots
 * share (flash_slot.c).
 */
#ifndef HAAC_FLASH_NVM_H
#define HAAC_FLASH_NVM_H

#include <stdint.h>
#include "hal_nvm.h"

/* Words of each copy: the Linux file's (port/linux/nvm_file.c), the whole
 * 16 KiB sector; a full record takes 366 (docs/canopen.md). */
#define FLASH_NVM_WORDS 4096u

struct hal_nvm {
    uint32_t base[2];   /* first byte of each copy     */
    uint8_t sector[2];  /* its sector number (SNB)     */
    uint32_t errors;    /* operations that ended with an error flag or timed out */
};

extern hal_nvm_t port_nvm;

/* Erase flash sector 0..11 (interrupts masked meanwhile, the watchdog
 * reloaded, the data cache reset after it); *errors counts failures.
 * HAAC_OK, HAAC_EIO, HAAC_EINVAL. */
haac_err_t port_flash_erase(uint32_t sector, uint32_t *errors);

/* Program the word at addr (4-aligned). HAAC_OK, HAAC_EIO, HAAC_EINVAL. */
haac_err_t port_flash_program(uint32_t addr, uint32_t value, uint32_t *errors);

#endif /* HAAC_FLASH_NVM_H */
