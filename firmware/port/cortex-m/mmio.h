/*
 * mmio.h - memory-mapped register access of the port: every read and write
 * of a peripheral register goes through these functions, with the register
 * given by its byte address (stm32f4_regs.h, cortex_m.h).
 *
 * On the MCU each is one volatile load or store. In the bench build
 * (HAAC_PORT_BENCH, tests/port, docs/port-bench.md) the same driver sources
 * are compiled for the PC and the accesses go to register-level models of
 * the peripherals, which is why reads and writes are explicit calls and a
 * read-modify-write is visible as one.
 */
#ifndef HAAC_MMIO_H
#define HAAC_MMIO_H

#include <stdint.h>

#if defined(HAAC_PORT_BENCH) && HAAC_PORT_BENCH
uint32_t bench_mmio_read(uint32_t addr);
void bench_mmio_write(uint32_t addr, uint32_t value);
void bench_mmio_write8(uint32_t addr, uint8_t value);

static inline uint32_t reg_read(uint32_t addr) { return bench_mmio_read(addr); }
static inline void reg_write(uint32_t addr, uint32_t value) { bench_mmio_write(addr, value); }
static inline void reg_write8(uint32_t addr, uint8_t value) { bench_mmio_write8(addr, value); }
#else
static inline uint32_t reg_read(uint32_t addr) { return *(volatile const uint32_t *)(uintptr_t)addr; }
static inline void reg_write(uint32_t addr, uint32_t value) { *(volatile uint32_t *)(uintptr_t)addr = value; }
static inline void reg_write8(uint32_t addr, uint8_t value) { *(volatile uint8_t *)(uintptr_t)addr = value; }
#endif

/* Read-modify-write: the bits in clear cleared, then those in set set. */
static inline void reg_modify(uint32_t addr, uint32_t clear, uint32_t set)
{
    reg_write(addr, (reg_read(addr) & ~clear) | set);
}
static inline void reg_set(uint32_t addr, uint32_t bits) { reg_modify(addr, 0u, bits); }
static inline void reg_clear(uint32_t addr, uint32_t bits) { reg_modify(addr, bits, 0u); }

#endif /* HAAC_MMIO_H */
