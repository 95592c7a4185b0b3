/*
 * mps2_start.c - start-up of the semihosted programs that run on QEMU's
 * mps2-an385 (Cortex-M3) and mps2-an386 (Cortex-M4F): the cross-built unit
 * tests and the cycle benchmark. Not part of any drive image.
 *
 * Contract:
 *   - Reset_Handler zeroes .bss, enables the FPU when the build uses it, sets
 *     up newlib's semihosted stdio, runs the C++-style constructors (none
 *     today), calls main() and ends the emulator with main's return value as
 *     the exit status (SYS_EXIT_EXTENDED), so a failing test fails `make`.
 *   - Any fault prints its name and the fault status registers through
 *     semihosting and ends the emulator with status MPS2_EXIT_FAULT: a crash
 *     can never look like a pass.
 * Linked with --specs=rdimon.specs -nostartfiles (newlib's semihosting
 * system calls, our vector table and start-up instead of its crt0).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include "mps2_semihost.h"

int main(void);
void initialise_monitor_handles(void);
void __libc_init_array(void);
void Reset_Handler(void);
void mps2_fault_handler(void);
void mps2_default_handler(void);
void _init(void);
void _fini(void);

extern uint32_t __bss_start__;
extern uint32_t __bss_end__;
extern uint32_t __stack_top;

#define SCB_VTOR (*(volatile uint32_t *)0xE000ED08u)
#define SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)
#define SCB_CFSR (*(volatile uint32_t *)0xE000ED28u)
#define SCB_HFSR (*(volatile uint32_t *)0xE000ED2Cu)
#define SCB_ICSR (*(volatile uint32_t *)0xE000ED04u)
#define SCB_SHCSR (*(volatile uint32_t *)0xE000ED24u)

/* newlib's __libc_init_array calls these around the init arrays; with
 * -nostartfiles there is no crti/crtn to provide them. */
void _init(void) {}
void _fini(void) {}

void mps2_semihost_exit(int status)
{
    /* SYS_EXIT_EXTENDED takes {reason, subcode}; QEMU turns the subcode
     * into its exit status. ADP_Stopped_ApplicationExit = 0x20026. */
    volatile uint32_t block[2];
    block[0] = 0x20026u;
    block[1] = (uint32_t)status;
    (void)mps2_semihost_call(MPS2_SYS_EXIT_EXTENDED, (const void *)block);
    for (;;) {
        /* not reached under QEMU; a debugger would stop here */
    }
}

void mps2_semihost_puts(const char *s)
{
    (void)mps2_semihost_call(MPS2_SYS_WRITE0, s);
}

static void put_hex(const char *label, uint32_t v)
{
    char buf[24];
    unsigned i;
    const char *hex = "0123456789abcdef";

    mps2_semihost_puts(label);
    buf[0] = '0';
    buf[1] = 'x';
    for (i = 0; i < 8u; i++) {
        buf[2u + i] = hex[(v >> (28u - 4u * i)) & 0xFu];
    }
    buf[10] = '\n';
    buf[11] = '\0';
    mps2_semihost_puts(buf);
}

/* Every fault and unexpected interrupt: report, then fail the run. */
void mps2_fault_handler(void)
{
    uint32_t vect = SCB_ICSR & 0x1FFu;

    mps2_semihost_puts("\n*** mps2: fault or unexpected exception, test run aborted\n");
    put_hex("    exception number ", vect);
    put_hex("    CFSR ", SCB_CFSR);
    put_hex("    HFSR ", SCB_HFSR);
    mps2_semihost_exit(MPS2_EXIT_FAULT);
}

void mps2_default_handler(void) { mps2_fault_handler(); }

void Reset_Handler(void)
{
    uint32_t *p;
    int rc;

    SCB_VTOR = 0u;
#if defined(__ARM_FP)
    /* CP10 and CP11 full access: float code traps (NOCP UsageFault) until
     * this is set. Barriers so the next instruction sees the new state. */
    SCB_CPACR |= (0xFu << 20);
    __asm volatile("dsb\n\tisb" ::: "memory");
#endif
    /* separate Usage/Bus/MemManage faults so the report names them */
    SCB_SHCSR |= (7u << 16);
    for (p = &__bss_start__; p < &__bss_end__; p++) {
        *p = 0u;
    }
    initialise_monitor_handles();
    __libc_init_array();
    rc = main();
    fflush(stdout);
    fflush(stderr);
    mps2_semihost_exit(rc);
}

typedef void (*vector_t)(void);

/* 16 system exceptions and the first 32 interrupts; every one of them that
 * is not the reset is unexpected in a test program. */
__attribute__((section(".vectors"), used)) static const vector_t mps2_vectors[48] = {
    (vector_t)(uintptr_t)&__stack_top,
    Reset_Handler,
    mps2_fault_handler, /* NMI        */
    mps2_fault_handler, /* HardFault  */
    mps2_fault_handler, /* MemManage  */
    mps2_fault_handler, /* BusFault   */
    mps2_fault_handler, /* UsageFault */
    0, 0, 0, 0,
    mps2_default_handler, /* SVCall   */
    mps2_default_handler, /* DebugMon */
    0,
    mps2_default_handler, /* PendSV   */
    mps2_default_handler, /* SysTick: the benchmark polls it, never enables its interrupt */
    mps2_default_handler, mps2_default_handler, mps2_default_handler, mps2_default_handler,
    mps2_default_handler, mps2_default_handler, mps2_default_handler, mps2_default_handler,
    mps2_default_handler, mps2_default_handler, mps2_default_handler, mps2_default_handler,
    mps2_default_handler, mps2_default_handler, mps2_default_handler, mps2_default_handler,
    mps2_default_handler, mps2_default_handler, mps2_default_handler, mps2_default_handler,
    mps2_default_handler, mps2_default_handler, mps2_default_handler, mps2_default_handler,
    mps2_default_handler, mps2_default_handler, mps2_default_handler, mps2_default_handler,
    mps2_default_handler, mps2_default_handler, mps2_default_handler, mps2_default_handler,
};
