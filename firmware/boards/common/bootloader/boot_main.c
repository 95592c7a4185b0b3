/*
 * boot_main.c - the bootloader of every board on the STM32 drivers
 * (sectors 0-1, flash_layout.h; docs/update.md "Boot"). It owns the reset
 * vector and is never updated over the bus. It keeps the power stage off,
 * runs on the reset clock (HSI 16 MHz), asks firmware/boot/boot.c which slot
 * boots (the slots' status words, each image's header, board, SHA-256 and
 * Ed25519 signature with the key it was built with), says so on the
 * console, and jumps to that slot's image: VTOR, MSP, reset handler.
 * Nothing bootable: it stays, the power stage off, and says why.
 */
#include <stddef.h>
#include <string.h>
#include "stm32f4_regs.h"
#include "cortex_m.h"
#include "rcc.h"
#include "usart.h"
#include "gpio_power.h"
#include "fault.h"
#include "flash_slot.h"
#include "board.h"
#include "boot.h"

extern uint32_t __stack_top;
void Reset_Handler(void);
static void boot_fault(void);

/* the bootloader's own table: a fault in it resets the core */
__attribute__((section(".vectors"), used)) const uint32_t boot_vectors[16] = {
    (uint32_t)(uintptr_t)&__stack_top, (uint32_t)(uintptr_t)Reset_Handler, (uint32_t)(uintptr_t)boot_fault,
    (uint32_t)(uintptr_t)boot_fault,   (uint32_t)(uintptr_t)boot_fault,    (uint32_t)(uintptr_t)boot_fault,
    (uint32_t)(uintptr_t)boot_fault,
};

static void boot_fault(void) { port_reset(); }

static const char *const reason_name[] = {"confirmed",
                                          "on trial",
                                          "reverted: the new image did not confirm",
                                          "reverted: watchdog reset on trial",
                                          "reverted: CPU fault on trial",
                                          "reverted: the new image does not verify",
                                          "refused: older than the confirmed image",
                                          "no bootable image"};
static const char *const verdict_name[] = {"ok",          "bad header", "another board", "linked for the other slot",
                                           "truncated",   "bad hash",   "bad signature", "downgrade"};

static void put_version(uint32_t v)
{
    console_put_u32(v >> 24);
    console_puts(".");
    console_put_u32((v >> 16) & 0xFFu);
    console_puts(".");
    console_put_u32(v & 0xFFFFu);
}

/* Into the image whose vector table is at vectors: never returns. */
__attribute__((noreturn)) static void jump(uint32_t vectors)
{
    uint32_t sp = *(volatile const uint32_t *)(uintptr_t)vectors;
    uint32_t pc = *(volatile const uint32_t *)(uintptr_t)(vectors + 4u);

    (void)irq_save();
    reg_write(SCB_VTOR, vectors);
    cpu_dsb();
    cpu_isb();
    __asm volatile("msr msp, %0\n\tcpsie i\n\tbx %1" : : "r"(sp), "r"(pc) : "memory");
    for (;;) {
    }
}

int main(void)
{
    port_clocks_t clk;
    boot_result_t r;
    uint32_t csr = reg_read(RCC_CSR); /* read, not cleared: the image reports it */
    uint32_t cause = 0u;
    uint32_t i;
    haac_err_t err;

    port_outputs_init();
    memset(&clk, 0, sizeof clk);
    clk.sysclk_hz = 16000000u;
    clk.hclk_hz = 16000000u;
    clk.pclk1_hz = 16000000u;
    clk.pclk2_hz = 16000000u;
    console_init(&clk, BOARD_CONSOLE_BAUD);
    if ((csr & (RCC_CSR_IWDGRSTF | RCC_CSR_WWDGRSTF)) != 0u) {
        cause |= BOOT_CAUSE_WATCHDOG;
    }
    if (port_fault_previous() != NULL) {
        cause |= BOOT_CAUSE_FAULT;
    }
    console_puts("\nhaac-boot " CHIP_NAME ", board id ");
    console_put_hex32(IMAGE_BOARD_ID);
    console_puts("\n");
    err = boot_decide(port_slots, IMAGE_BOARD_ID, port_slot_vectors, image_public_key, cause, &r);
    for (i = 0u; i < HAL_SLOTS; i++) {
        console_puts(i == 0u ? "boot: slot A: " : "boot: slot B: ");
        console_puts(r.tried[i] ? verdict_name[r.verdict[i]] : "not installed");
        console_puts("\n");
    }
    if (err != HAAC_OK || r.slot == BOOT_NONE) {
        console_puts("boot: no bootable image");
        if (err != HAAC_OK) {
            console_puts(", flash: ");
            console_put_err(err);
        }
        console_puts(" - waiting, power stage off\n");
        for (;;) {
            cpu_wfi();
        }
    }
    console_puts("boot: starting slot ");
    console_puts(r.slot == 0u ? "A" : "B");
    console_puts(", version ");
    put_version(r.version);
    console_puts(", ");
    console_puts((unsigned)r.reason < sizeof reason_name / sizeof reason_name[0] ? reason_name[r.reason] : "?");
    console_puts("\n");
    jump(port_slot_vectors[r.slot]);
}
