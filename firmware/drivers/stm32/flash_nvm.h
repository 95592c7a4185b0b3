/*
 * flash_nvm.h - hal_nvm.h on the STM32F4's embedded flash (flash_nvm.c):
 * copy 0 in sector 10 (0x080C0000), copy 1 in sector 11 (0x080E0000).
 */
#ifndef HAAC_FLASH_NVM_H
#define HAAC_FLASH_NVM_H

#include <stdint.h>
#include "hal_nvm.h"

/* Words of each copy: the Linux file's (port/linux/nvm_file.c), 16 KiB of
 * the 128 KiB sector; a full record takes 366 (docs/canopen.md). */
#define FLASH_NVM_WORDS 4096u

struct hal_nvm {
    uint32_t base[2];   /* first byte of each copy     */
    uint8_t sector[2];  /* its sector number (SNB)     */
    uint32_t errors;    /* operations that ended with an error flag or timed out */
};

extern hal_nvm_t port_nvm;

#endif /* HAAC_FLASH_NVM_H */
