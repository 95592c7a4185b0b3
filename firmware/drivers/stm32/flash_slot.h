/*
 * flash_slot.h - the firmware slots in the STM32F4/F2's flash (flash_slot.c,
 * hal_slot.h): the port's face.
 */
#ifndef HAAC_FLASH_SLOT_H
#define HAAC_FLASH_SLOT_H

#include <stdint.h>
#include "hal_slot.h"

extern hal_slots_t *const port_slots;

/* Each slot's vector table: the load address its image must name. */
extern const uint32_t port_slot_vectors[HAL_SLOTS];

/* The slot an image runs from, by its vector table (SCB_VTOR): 0 or 1. */
uint8_t port_slot_running(uint32_t vtor);

#endif /* HAAC_FLASH_SLOT_H */
