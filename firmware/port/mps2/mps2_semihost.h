/*
 * mps2_semihost.h - the few ARM semihosting calls the emulated test runner
 * uses directly (newlib's librdimon does stdio itself).
 * Semihosting on M-profile: BKPT 0xAB with the operation in r0 and the
 * argument (a pointer) in r1; the result comes back in r0. Without a host
 * (real hardware, no debugger) BKPT faults: these are for QEMU only.
 */
#ifndef HAAC_MPS2_SEMIHOST_H
#define HAAC_MPS2_SEMIHOST_H

#include <stdint.h>

#define MPS2_SYS_WRITE0 0x04u         /* print a NUL-terminated string    */
#define MPS2_SYS_EXIT_EXTENDED 0x20u  /* end with {reason, exit status}   */

#define MPS2_EXIT_FAULT 3 /* status of a run that faulted */

static inline uint32_t mps2_semihost_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm("r0") = op;
    register const void *r1 __asm("r1") = arg;
    __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

/* End the emulator with this exit status (never returns). */
void mps2_semihost_exit(int status) __attribute__((noreturn));

/* Print s on the host's stdout, bypassing stdio (safe in a fault handler). */
void mps2_semihost_puts(const char *s);

#endif /* HAAC_MPS2_SEMIHOST_H */
