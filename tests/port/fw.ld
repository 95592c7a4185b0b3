/*
 * fw.ld - relocatable link of the firmware objects for the bench (ld -r):
 * their .data and .bss gathered into one section each, with the symbols
 * startup.c's Reset_Handler copies and zeroes, so that a reset of the
 * modelled MCU re-initialises exactly the firmware's RAM and nothing of the
 * bench. .noinit (the fault record) is kept apart: it survives resets.
 */
SECTIONS
{
    .fw_data : {
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(8);
        __data_end = .;
    }
    .fw_bss : {
        __bss_start = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(8);
        __bss_end = .;
    }
    .fw_noinit : {
        __noinit_start = .;
        *(.noinit .noinit.*)
        . = ALIGN(8);
        __noinit_end = .;
    }
}
