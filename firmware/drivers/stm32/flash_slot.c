/*
 * flash_slot.c - hal_slot.h on the STM32F4/F2's flash: slot A in sectors
 * 4-7, slot B in sectors 8-11 (flash_layout.h). Reads are loads from the
 * memory-mapped flash (through mmio.h: the port bench's flash model); the
 * erase and the word program are flash_nvm.c's.
 */
#include <stddef.h>
#include "mmio.h"
#include "flash_nvm.h"
#include "flash_slot.h"
#include "flash_layout.h"

struct hal_slots {
    uint32_t base[HAL_SLOTS];
    uint32_t size[HAL_SLOTS];
    uint32_t errors;
};

static struct hal_slots slots = {
    {(uint32_t)FLASH_LAYOUT_SLOT_A_BASE, (uint32_t)FLASH_LAYOUT_SLOT_B_BASE},
    {(uint32_t)FLASH_LAYOUT_SLOT_A_SIZE, (uint32_t)FLASH_LAYOUT_SLOT_B_SIZE},
    0u,
};
hal_slots_t *const port_slots = &slots;

const uint32_t port_slot_vectors[HAL_SLOTS] = {
    (uint32_t)FLASH_LAYOUT_SLOT_A_BASE + (uint32_t)FLASH_LAYOUT_VECTORS_OFFSET,
    (uint32_t)FLASH_LAYOUT_SLOT_B_BASE + (uint32_t)FLASH_LAYOUT_VECTORS_OFFSET,
};

/* The sector of addr, its first byte and size (RM0090 table 5). */
static uint32_t sector_of(uint32_t addr, uint32_t *start, uint32_t *size)
{
    uint32_t off = addr - (uint32_t)FLASH_LAYOUT_BASE;

    if (off < 0x10000u) {
        *start = (uint32_t)FLASH_LAYOUT_BASE + off / 0x4000u * 0x4000u;
        *size = 0x4000u;
        return off / 0x4000u;
    }
    if (off < 0x20000u) {
        *start = (uint32_t)FLASH_LAYOUT_BASE + 0x10000u;
        *size = 0x10000u;
        return 4u;
    }
    *start = (uint32_t)FLASH_LAYOUT_BASE + 0x20000u + (off - 0x20000u) / 0x20000u * 0x20000u;
    *size = 0x20000u;
    return 5u + (off - 0x20000u) / 0x20000u;
}

uint32_t hal_slot_size(hal_slots_t *s, uint8_t slot) { return s != NULL && slot < HAL_SLOTS ? s->size[slot] : 0u; }

haac_err_t hal_slot_read(hal_slots_t *s, uint8_t slot, uint32_t off, void *buf, uint32_t n)
{
    uint8_t *out = buf;
    uint32_t a;
    uint32_t i = 0u;

    if (s == NULL || slot >= HAL_SLOTS || off > s->size[slot] || n > s->size[slot] - off) {
        return HAAC_EINVAL;
    }
    a = s->base[slot] + off;
    while (i < n) {
        uint32_t w = reg_read((a + i) & ~3u);
        uint32_t k = (a + i) & 3u;
        for (; k < 4u && i < n; k++, i++) {
            out[i] = (uint8_t)(w >> (8u * k));
        }
    }
    return HAAC_OK;
}

haac_err_t hal_slot_program(hal_slots_t *s, uint8_t slot, uint32_t off, uint32_t value)
{
    if (s == NULL || slot >= HAL_SLOTS || off > s->size[slot] - 4u || (off & 3u) != 0u) {
        return HAAC_EINVAL;
    }
    return port_flash_program(s->base[slot] + off, value, &s->errors);
}

haac_err_t hal_slot_erase(hal_slots_t *s, uint8_t slot, uint32_t off, uint32_t *end)
{
    uint32_t start;
    uint32_t size;
    uint32_t sector;

    if (s == NULL || slot >= HAL_SLOTS || off >= s->size[slot] || end == NULL) {
        return HAAC_EINVAL;
    }
    sector = sector_of(s->base[slot] + off, &start, &size);
    *end = start + size - s->base[slot];
    return port_flash_erase(sector, &s->errors);
}

uint8_t port_slot_running(uint32_t vtor)
{
    return vtor == port_slot_vectors[1] ? 1u : 0u;
}
