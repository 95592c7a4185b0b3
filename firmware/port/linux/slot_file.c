/*
 * slot_file.c - hal_slot.h on two files (slot_file.h). A program is a read,
 * an AND and a write of the word; the status words (slot + 0x100..0x1FF:
 * install, trial, confirm, reject) are synced as they are written, so a
 * killed process leaves them as a power cut leaves the MCU's.
 */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "slot_file.h"
#include "image.h"

/* the MCU's (flash_layout.h) */
#define SLOT_A_BYTES 0x70000u
#define SLOT_B_BYTES 0x80000u
const uint32_t linux_slot_vectors[HAL_SLOTS] = {0x08010200u, 0x08080200u};

static haac_err_t fill_ff(int fd, off_t from, off_t to)
{
    uint8_t ff[4096];

    memset(ff, 0xFF, sizeof ff);
    while (from < to) {
        size_t n = (size_t)(to - from < (off_t)sizeof ff ? to - from : (off_t)sizeof ff);
        if (pwrite(fd, ff, n, from) != (ssize_t)n) {
            return HAAC_EIO;
        }
        from += (off_t)n;
    }
    return HAAC_OK;
}

haac_err_t linux_slots_open(hal_slots_t *s, const char *dir)
{
    static const char *const names[HAL_SLOTS] = {"slot-a.bin", "slot-b.bin"};
    uint8_t i;

    memset(s, 0, sizeof *s);
    s->fd[0] = s->fd[1] = -1;
    s->size[0] = SLOT_A_BYTES;
    s->size[1] = SLOT_B_BYTES;
    if (mkdir(dir, 0755) != 0 && errno != EEXIST) {
        fprintf(stderr, "haac-drive: --slots %s: %s\n", dir, strerror(errno));
        return HAAC_EIO;
    }
    for (i = 0u; i < HAL_SLOTS; i++) {
        char path[PATH_MAX];
        struct stat st;
        if (snprintf(path, sizeof path, "%s/%s", dir, names[i]) >= (int)sizeof path) {
            fprintf(stderr, "haac-drive: --slots %s: path too long\n", dir);
            return HAAC_EINVAL;
        }
        s->fd[i] = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (s->fd[i] < 0 || fstat(s->fd[i], &st) != 0) {
            fprintf(stderr, "haac-drive: --slots: %s: %s\n", path, strerror(errno));
            return HAAC_EIO;
        }
        if (st.st_size < (off_t)s->size[i] && fill_ff(s->fd[i], st.st_size, (off_t)s->size[i]) != HAAC_OK) {
            fprintf(stderr, "haac-drive: --slots: %s: %s\n", path, strerror(errno));
            return HAAC_EIO;
        }
    }
    return HAAC_OK;
}

void linux_slots_close(hal_slots_t *s)
{
    uint8_t i;
    for (i = 0u; i < HAL_SLOTS; i++) {
        if (s->fd[i] >= 0) {
            close(s->fd[i]);
            s->fd[i] = -1;
        }
    }
}

uint32_t hal_slot_size(hal_slots_t *s, uint8_t slot) { return s != NULL && slot < HAL_SLOTS ? s->size[slot] : 0u; }

haac_err_t hal_slot_read(hal_slots_t *s, uint8_t slot, uint32_t off, void *buf, uint32_t n)
{
    if (s == NULL || slot >= HAL_SLOTS || off > s->size[slot] || n > s->size[slot] - off) {
        return HAAC_EINVAL;
    }
    return pread(s->fd[slot], buf, n, (off_t)off) == (ssize_t)n ? HAAC_OK : HAAC_EIO;
}

haac_err_t hal_slot_program(hal_slots_t *s, uint8_t slot, uint32_t off, uint32_t value)
{
    uint8_t b[4];
    uint32_t w;

    if (s == NULL || slot >= HAL_SLOTS || off > s->size[slot] - 4u || (off & 3u) != 0u) {
        return HAAC_EINVAL;
    }
    if (pread(s->fd[slot], b, 4u, (off_t)off) != 4) {
        return HAAC_EIO;
    }
    w = ((uint32_t)b[0] | ((uint32_t)b[1] << 8) | ((uint32_t)b[2] << 16) | ((uint32_t)b[3] << 24)) & value;
    b[0] = (uint8_t)w;
    b[1] = (uint8_t)(w >> 8);
    b[2] = (uint8_t)(w >> 16);
    b[3] = (uint8_t)(w >> 24);
    if (pwrite(s->fd[slot], b, 4u, (off_t)off) != 4) {
        return HAAC_EIO;
    }
    s->programs++;
    if (off >= IMAGE_STATUS_OFFSET && off < IMAGE_CODE_OFFSET && fdatasync(s->fd[slot]) != 0) {
        return HAAC_EIO;
    }
    return HAAC_OK;
}

haac_err_t hal_slot_erase(hal_slots_t *s, uint8_t slot, uint32_t off, uint32_t *end)
{
    /* the MCU's sectors: slot A starts with sector 4 (64 KiB), then 128 KiB ones */
    uint32_t first = slot == 0u ? 0x10000u : 0x20000u;
    uint32_t start;
    uint32_t size;

    if (s == NULL || slot >= HAL_SLOTS || off >= s->size[slot] || end == NULL) {
        return HAAC_EINVAL;
    }
    if (off < first) {
        start = 0u;
        size = first;
    } else {
        start = first + (off - first) / 0x20000u * 0x20000u;
        size = 0x20000u;
    }
    if (fill_ff(s->fd[slot], (off_t)start, (off_t)(start + size)) != HAAC_OK || fdatasync(s->fd[slot]) != 0) {
        return HAAC_EIO;
    }
    s->erases++;
    *end = start + size;
    return HAAC_OK;
}
