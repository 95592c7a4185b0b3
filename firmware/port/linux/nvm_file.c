/*
 * nvm_file.c - the NVM contract (hal_nvm.h) on a file: the two copies one
 * after the other, each NVM_FILE_WORDS 32-bit words, little-endian, the
 * record format of the MCU's flash. A word is written with pwrite; the file
 * is synced after an erase and on hal_nvm_flush (around the record's CRC
 * word), so a killed process leaves at most the copy being written
 * unfinished, as a power cut does on the MCU.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "nvm_file.h"
#include "store.h"

static off_t where(uint8_t copy, uint32_t word)
{
    return (off_t)((uint64_t)copy * NVM_FILE_WORDS + word) * 4;
}

haac_err_t linux_nvm_open(hal_nvm_t *nvm, const char *path)
{
    struct stat st;
    int created;

    memset(nvm, 0, sizeof *nvm);
    nvm->fd = -1;
    if (path == NULL) {
        return HAAC_EINVAL;
    }
    created = access(path, F_OK) != 0;
    nvm->fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (nvm->fd < 0) {
        fprintf(stderr, "haac-drive: --store %s: %s\n", path, strerror(errno));
        return HAAC_EIO;
    }
    if (fstat(nvm->fd, &st) != 0) {
        close(nvm->fd);
        nvm->fd = -1;
        return HAAC_EIO;
    }
    if (created || st.st_size < where(STORE_COPIES, 0)) {
        /* a new (or short) file is erased memory */
        uint8_t ff[4096];
        off_t at = st.st_size;
        memset(ff, 0xFF, sizeof ff);
        while (at < where(STORE_COPIES, 0)) {
            size_t n = (size_t)(where(STORE_COPIES, 0) - at < (off_t)sizeof ff ? where(STORE_COPIES, 0) - at
                                                                              : (off_t)sizeof ff);
            if (pwrite(nvm->fd, ff, n, at) != (ssize_t)n) {
                close(nvm->fd);
                nvm->fd = -1;
                return HAAC_EIO;
            }
            at += (off_t)n;
        }
        (void)fsync(nvm->fd);
    }
    return HAAC_OK;
}

void linux_nvm_close(hal_nvm_t *nvm)
{
    if (nvm->fd >= 0) {
        close(nvm->fd);
        nvm->fd = -1;
    }
}

uint32_t hal_nvm_words(hal_nvm_t *nvm)
{
    return nvm != NULL && nvm->fd >= 0 ? NVM_FILE_WORDS : 0u;
}

haac_err_t hal_nvm_erase(hal_nvm_t *nvm, uint8_t copy)
{
    uint8_t ff[4 * 256];
    uint32_t w;

    if (nvm == NULL || nvm->fd < 0 || copy >= STORE_COPIES) {
        return HAAC_EINVAL;
    }
    memset(ff, 0xFF, sizeof ff);
    for (w = 0; w < NVM_FILE_WORDS; w += 256u) {
        if (pwrite(nvm->fd, ff, sizeof ff, where(copy, w)) != (ssize_t)sizeof ff) {
            return HAAC_EIO;
        }
    }
    nvm->erases++;
    return fsync(nvm->fd) == 0 ? HAAC_OK : HAAC_EIO;
}

haac_err_t hal_nvm_program(hal_nvm_t *nvm, uint8_t copy, uint32_t word, uint32_t value)
{
    uint32_t old;
    uint8_t b[4];

    if (nvm == NULL || nvm->fd < 0 || copy >= STORE_COPIES || word >= NVM_FILE_WORDS) {
        return HAAC_EINVAL;
    }
    if (hal_nvm_read(nvm, copy, word, &old) != HAAC_OK) {
        return HAAC_EIO;
    }
    value &= old; /* flash semantics: programming only clears bits */
    b[0] = (uint8_t)value;
    b[1] = (uint8_t)(value >> 8);
    b[2] = (uint8_t)(value >> 16);
    b[3] = (uint8_t)(value >> 24);
    if (pwrite(nvm->fd, b, 4, where(copy, word)) != 4) {
        return HAAC_EIO;
    }
    nvm->programs++;
    return HAAC_OK;
}

haac_err_t hal_nvm_read(hal_nvm_t *nvm, uint8_t copy, uint32_t word, uint32_t *value)
{
    uint8_t b[4];

    if (nvm == NULL || nvm->fd < 0 || copy >= STORE_COPIES || word >= NVM_FILE_WORDS || value == NULL) {
        return HAAC_EINVAL;
    }
    if (pread(nvm->fd, b, 4, where(copy, word)) != 4) {
        return HAAC_EIO;
    }
    *value = (uint32_t)b[0] | ((uint32_t)b[1] << 8) | ((uint32_t)b[2] << 16) | ((uint32_t)b[3] << 24);
    return HAAC_OK;
}

haac_err_t hal_nvm_flush(hal_nvm_t *nvm, uint8_t copy)
{
    (void)copy;
    return nvm != NULL && nvm->fd >= 0 && fsync(nvm->fd) == 0 ? HAAC_OK : HAAC_EIO;
}
