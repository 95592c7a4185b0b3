/*
 * assert_fail.c - newlib's assert() target on the MCU: a failed assertion in
 * packaged code (the SHA-256 of firmware/boot/sha256_pkg.c keeps its
 * asserts) resets the core instead of pulling in stdio.
 */
#include "fault.h"

void __assert_func(const char *file, int line, const char *func, const char *expr);

void __assert_func(const char *file, int line, const char *func, const char *expr)
{
    (void)file;
    (void)line;
    (void)func;
    (void)expr;
    port_reset();
}
