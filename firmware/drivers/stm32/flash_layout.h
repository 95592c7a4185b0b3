/*
 * flash_layout.h - the one place of the 1 MiB flash's layout (STM32F405RG,
 * STM32F205RG: sectors 0-3 of 16 KiB, 4 of 64 KiB, 5-11 of 128 KiB, RM0090
 * section 3.3, RM0033 section 2.3), docs/mcu.md "Flash layout":
 *
 *   sectors 0-1   0x08000000   32 KiB   the bootloader (never updated over the bus)
 *   sector 2      0x08008000   16 KiB   parameters, copy A (store.c)
 *   sector 3      0x0800C000   16 KiB   parameters, copy B
 *   sectors 4-7   0x08010000  448 KiB   slot A
 *   sectors 8-11  0x08080000  512 KiB   slot B
 *
 * A slot starts with the image header (256 bytes, signed) and the slot's
 * status words (256 bytes, not signed: trial, confirm, reject), then the
 * image's vector table (512-byte aligned, as VTOR needs), the image and its
 * trailer (SHA-256, Ed25519 signature). The image budget is the smaller
 * slot less header, status and trailer. C, the linker scripts (through the
 * preprocessor) and mk/target_size.py read these numbers.
 */
#ifndef HAAC_FLASH_LAYOUT_H
#define HAAC_FLASH_LAYOUT_H

#define FLASH_LAYOUT_BASE 0x08000000
#define FLASH_LAYOUT_SIZE 0x00100000

#define FLASH_LAYOUT_BOOT_BASE 0x08000000
#define FLASH_LAYOUT_BOOT_SIZE 0x00008000 /* sectors 0-1 */

/* the stored parameters' two copies (flash_nvm.c) */
#define FLASH_LAYOUT_PARAM_A_BASE 0x08008000
#define FLASH_LAYOUT_PARAM_A_SECTOR 2
#define FLASH_LAYOUT_PARAM_B_BASE 0x0800C000
#define FLASH_LAYOUT_PARAM_B_SECTOR 3
#define FLASH_LAYOUT_PARAM_SIZE 0x00004000

#define FLASH_LAYOUT_SLOT_A_BASE 0x08010000
#define FLASH_LAYOUT_SLOT_A_SIZE 0x00070000 /* sectors 4-7 */
#define FLASH_LAYOUT_SLOT_A_FIRST_SECTOR 4
#define FLASH_LAYOUT_SLOT_B_BASE 0x08080000
#define FLASH_LAYOUT_SLOT_B_SIZE 0x00080000 /* sectors 8-11 */
#define FLASH_LAYOUT_SLOT_B_FIRST_SECTOR 8

/* inside a slot */
#define FLASH_LAYOUT_HEADER_SIZE 0x100  /* image header (image.h) */
#define FLASH_LAYOUT_STATUS_SIZE 0x100  /* status words (boot.h) */
#define FLASH_LAYOUT_VECTORS_OFFSET 0x200
#define FLASH_LAYOUT_TRAILER_SIZE 96    /* SHA-256 + Ed25519 signature */

/* the code and data of one image (vectors to the end of .data's load image) */
#define FLASH_LAYOUT_IMAGE_BUDGET (FLASH_LAYOUT_SLOT_A_SIZE - FLASH_LAYOUT_VECTORS_OFFSET - FLASH_LAYOUT_TRAILER_SIZE)

#endif /* HAAC_FLASH_LAYOUT_H */
