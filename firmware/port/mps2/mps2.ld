/*
 * mps2.ld - memory map of QEMU's mps2-an385 (Cortex-M3) and mps2-an386
 * (Cortex-M4F) machines, for the semihosted test runner (not a drive image).
 *
 *   0x00000000  SSRAM1   4 MiB  vectors, code, read-only data, data, bss
 *   0x20000000  SSRAM2/3 4 MiB  heap (newlib malloc: the cmocka framework and
 *                               test_fixed_vs_float's traces) and the stack
 * Both are RAM in the model, so the ELF loader places .data directly at its
 * run address; the start-up code still zeroes .bss itself.
 */
ENTRY(Reset_Handler)

MEMORY
{
    CODE (rwx) : ORIGIN = 0x00000000, LENGTH = 4M
    RAM  (rw)  : ORIGIN = 0x20000000, LENGTH = 4M
}

STACK_BYTES = 256K;

SECTIONS
{
    .text : {
        KEEP(*(.vectors))
        *(.text .text.*)
        KEEP(*(.init))
        KEEP(*(.fini))
        *(.rodata .rodata.*)
        . = ALIGN(4);
        __preinit_array_start = .;
        KEEP(*(.preinit_array))
        __preinit_array_end = .;
        __init_array_start = .;
        KEEP(*(SORT(.init_array.*)))
        KEEP(*(.init_array))
        __init_array_end = .;
        __fini_array_start = .;
        KEEP(*(SORT(.fini_array.*)))
        KEEP(*(.fini_array))
        __fini_array_end = .;
    } > CODE
    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > CODE
    .data : ALIGN(8) { *(.data .data.*) . = ALIGN(8); } > CODE
    .bss (NOLOAD) : ALIGN(8) {
        __bss_start__ = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(8);
        __bss_end__ = .;
    } > CODE

    /* newlib's _sbrk grows the heap from `end` up to the stack pointer (the
     * heap limit is librdimon's own variable, left at its default) */
    .heap (NOLOAD) : ALIGN(8) {
        end = .;
        __end__ = .;
        . = ORIGIN(RAM) + LENGTH(RAM) - STACK_BYTES;
    } > RAM
    .stack (NOLOAD) : ALIGN(8) {
        __stack_bottom = .;
        . += STACK_BYTES;
        __stack_top = .;
    } > RAM
}
