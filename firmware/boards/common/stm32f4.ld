/*
 * stm32f4.ld - memory map of the drive image and of the bootloader
 * (RM0090 section 2.3), run through the C preprocessor with the flash
 * layout (flash_layout.h, docs/mcu.md "Flash layout"): by default the image
 * linked for slot A (its vector table at slot + 0x200), IMAGE_SLOT_B for
 * slot B, IMAGE_BOOTLOADER the bootloader (sectors 0-1), IMAGE_BARE an
 * image at 0x08000000 without a bootloader (the port bench's QEMU row).
 *
 *   flash   the image's part of the 1 MiB (STM32F405RG / STM32F205RG): the
 *           slot less header, status and trailer (the budget `make size` checks)
 *   0x20000000  SRAM    128 KiB (SRAM1 112 KiB + SRAM2 16 KiB, contiguous);
 *                       budget 16 KiB including the stacks
 *   0x2001F800  the last 2 KiB: .noinit, the fault and reset records
 *                       (fault.c) and the post-mortem record (main.c,
 *                       docs/trace.md), at a fixed address outside every loaded
 *                       or zeroed section, so that neither start-up code nor a
 *                       loader clears them and a new image finds them
 * .update_hold (NOLOAD, HAAC_UPDATE_HOLD_BYTES of the target file's
 * UPDATE_HOLD_KIB): the update's data during an erase (docs/update.md), in
 * the F405's 64 KiB CCM RAM at 0x10000000 (data only, as the hold is), in
 * SRAM on the F205, which has no CCM.
 * .data is stored in flash after the code and copied by Reset_Handler.
 * The main stack is a NOLOAD section at the bottom of SRAM; its size is
 * checked against the worst case of the stack report (`make stack`). The
 * fault handler runs on a stack of its own (.fault_stack), whatever became
 * of the main one.
 */
#include "flash_layout.h"
#if defined(IMAGE_SLOT_B)
#define IMAGE_ORIGIN (FLASH_LAYOUT_SLOT_B_BASE + FLASH_LAYOUT_VECTORS_OFFSET)
#define IMAGE_LENGTH FLASH_LAYOUT_IMAGE_BUDGET
#elif defined(IMAGE_BOOTLOADER)
#define IMAGE_ORIGIN FLASH_LAYOUT_BOOT_BASE
#define IMAGE_LENGTH FLASH_LAYOUT_BOOT_SIZE
#elif defined(IMAGE_BARE)
#define IMAGE_ORIGIN FLASH_LAYOUT_BASE
#define IMAGE_LENGTH FLASH_LAYOUT_IMAGE_BUDGET
#else
#define IMAGE_ORIGIN (FLASH_LAYOUT_SLOT_A_BASE + FLASH_LAYOUT_VECTORS_OFFSET)
#define IMAGE_LENGTH FLASH_LAYOUT_IMAGE_BUDGET
#endif
ENTRY(Reset_Handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = IMAGE_ORIGIN, LENGTH = IMAGE_LENGTH
    RAM   (rw)  : ORIGIN = 0x20000000, LENGTH = 128K - 2K
    NOINIT (rw) : ORIGIN = 0x2001F800, LENGTH = 2K
#if defined(STM32_CHIP) && STM32_CHIP == 405
    CCM   (rw)  : ORIGIN = 0x10000000, LENGTH = 64K
#endif
}

STACK_BYTES = DEFINED(STACK_BYTES) ? STACK_BYTES : 3K;
FAULT_STACK_BYTES = 512;

SECTIONS
{
    .vectors : ALIGN(512) {
        KEEP(*(.vectors))
    } > FLASH
    .text : {
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH
    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

    /* the stack first: an overflow runs off the bottom of SRAM into a bus
     * fault instead of silently into .data */
    .stack (NOLOAD) : ALIGN(8) {
        __stack_bottom = .;
        . += STACK_BYTES;
        __stack_top = .;
    } > RAM

    .data : ALIGN(4) {
        __data_start = .;
        *(.data .data.*)
        *(.ramfunc .ramfunc.*) /* code that runs while the flash is erased (flash_nvm.c) */
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH
    __data_load = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(4) {
        __bss_start = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM

    .fault_stack (NOLOAD) : ALIGN(8) {
        __fault_stack_bottom = .;
        . += FAULT_STACK_BYTES;
        __fault_stack_top = .;
    } > RAM

    .update_hold (NOLOAD) : ALIGN(4) {
        *(.update_hold .update_hold.*)
#if defined(STM32_CHIP) && STM32_CHIP == 405
    } > CCM
#else
    } > RAM
#endif

    .noinit (NOLOAD) : {
        *(.noinit .noinit.*)
    } > NOINIT

    /* no heap: nothing may pull in malloc or _sbrk (the link fails if it does) */
    /DISCARD/ : { *(.init) *(.fini) *(.init_array*) *(.fini_array*) *(.preinit_array*) }
}
