/*
 * nvm_file.h - the Linux port's non-volatile memory: the NVM contract
 * (hal_nvm.h) on a file (--store FILE), the same record format as the MCU's
 * flash copies.
 */
#ifndef HAAC_NVM_FILE_H
#define HAAC_NVM_FILE_H

#include <stdint.h>
#include "hal_nvm.h"

/* Words of one copy: 16 KiB, as the smallest flash sector of the MCU. */
#define NVM_FILE_WORDS 4096u

struct hal_nvm {
    int fd;
    uint32_t erases;
    uint32_t programs;
};

/* Open (create: erased) the file. HAAC_OK, HAAC_EIO (message on stderr). */
haac_err_t linux_nvm_open(hal_nvm_t *nvm, const char *path);
void linux_nvm_close(hal_nvm_t *nvm);

#endif /* HAAC_NVM_FILE_H */
