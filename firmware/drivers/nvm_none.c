/*
 * nvm_none.c - hal_nvm.h without a memory: the port has no parameter flash
 * yet (flash sectors 10 and 11, docs/canopen.md); the drive is given no NVM
 * (drive_hal_t.nvm = NULL), these only complete the contract.
 */
#include <stddef.h>
#include "hal_nvm.h"

uint32_t hal_nvm_words(hal_nvm_t *nvm)
{
    (void)nvm;
    return 0u;
}

haac_err_t hal_nvm_erase(hal_nvm_t *nvm, uint8_t copy)
{
    (void)nvm;
    (void)copy;
    return HAAC_EUNSUPPORTED;
}

haac_err_t hal_nvm_program(hal_nvm_t *nvm, uint8_t copy, uint32_t word, uint32_t value)
{
    (void)nvm;
    (void)copy;
    (void)word;
    (void)value;
    return HAAC_EUNSUPPORTED;
}

haac_err_t hal_nvm_read(hal_nvm_t *nvm, uint8_t copy, uint32_t word, uint32_t *value)
{
    (void)nvm;
    (void)copy;
    (void)word;
    *value = 0xFFFFFFFFu;
    return HAAC_EUNSUPPORTED;
}

haac_err_t hal_nvm_flush(hal_nvm_t *nvm, uint8_t copy)
{
    (void)nvm;
    (void)copy;
    return HAAC_EUNSUPPORTED;
}
