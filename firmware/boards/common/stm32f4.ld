/*
 * stm32f4.ld - memory map of the drive image (RM0090 section 2.3).
 *
 *   0x08000000  flash   1 MiB (STM32F405RG / STM32F205RG); the image budget
 *                       is 64 KiB (checked by `make size`, not here)
 *   0x20000000  SRAM    128 KiB (SRAM1 112 KiB + SRAM2 16 KiB, contiguous);
 *                       budget 16 KiB including the stacks
 *   0x2001F800  the last 2 KiB: .noinit, the fault and reset records
 *                       (fault.c) and the post-mortem record (main.c,
 *                       docs/trace.md), at a fixed address outside every loaded
 *                       or zeroed section, so that neither start-up code nor a
 *                       loader clears them and a new image finds them
 * The F405's 64 KiB CCM RAM at 0x10000000 is left unused: the F205 has none
 * and the image fits SRAM.
 * .data is stored in flash after the code and copied by Reset_Handler.
 * The main stack is a NOLOAD section at the bottom of SRAM; its size is
 * checked against the worst case of the stack report (`make stack`). The
 * fault handler runs on a stack of its own (.fault_stack), whatever became
 * of the main one.
 */
ENTRY(Reset_Handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
    RAM   (rw)  : ORIGIN = 0x20000000, LENGTH = 128K - 2K
    NOINIT (rw) : ORIGIN = 0x2001F800, LENGTH = 2K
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

    .noinit (NOLOAD) : {
        *(.noinit .noinit.*)
    } > NOINIT

    /* no heap: nothing may pull in malloc or _sbrk (the link fails if it does) */
    /DISCARD/ : { *(.init) *(.fini) *(.init_array*) *(.fini_array*) *(.preinit_array*) }
}
