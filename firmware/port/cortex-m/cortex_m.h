/*
 * cortex_m.h - the Cortex-M3/M4 core as the port uses it (ARMv7-M
 * Architecture Reference Manual): system control block, SysTick and NVIC
 * registers, barriers, the interrupt mask and sleep.
 *
 * The intrinsics are the only assembly the drivers use. In the bench build
 * (HAAC_PORT_BENCH) they are calls into the bench's model of the core, which
 * delivers the modelled interrupts at them (docs/port-bench.md).
 */
#ifndef HAAC_CORTEX_M_H
#define HAAC_CORTEX_M_H

#include <stdint.h>
#include "mmio.h"

/* ---- system control block (B3.2) ---- */
#define SCB_ICSR 0xE000ED04u
#define SCB_VTOR 0xE000ED08u
#define SCB_AIRCR 0xE000ED0Cu
#define SCB_AIRCR_VECTKEY 0x05FA0000u
#define SCB_AIRCR_SYSRESETREQ (1u << 2)
#define SCB_AIRCR_PRIGROUP_SHIFT 8u
#define SCB_SCR 0xE000ED10u
#define SCB_CCR 0xE000ED14u
#define SCB_CCR_DIV_0_TRP (1u << 4)
#define SCB_SHPR(n) (0xE000ED18u + 4u * (n))
#define SCB_SHCSR 0xE000ED24u
#define SCB_SHCSR_FAULTS_EN (7u << 16) /* Usage, Bus, MemManage faults enabled */
#define SCB_CFSR 0xE000ED28u
#define SCB_HFSR 0xE000ED2Cu
#define SCB_MMFAR 0xE000ED34u
#define SCB_BFAR 0xE000ED38u
#define SCB_CPACR 0xE000ED88u

/* ---- SysTick (B3.3) ---- */
#define SYSTICK_CSR 0xE000E010u
#define SYSTICK_CSR_ENABLE (1u << 0)
#define SYSTICK_CSR_CLKSOURCE (1u << 2) /* 1: processor clock */
#define SYSTICK_RVR 0xE000E014u
#define SYSTICK_CVR 0xE000E018u

/* ---- NVIC (B3.4) ---- */
#define NVIC_ISER(n) (0xE000E100u + 4u * (n))
#define NVIC_ICER(n) (0xE000E180u + 4u * (n))
#define NVIC_ISPR(n) (0xE000E200u + 4u * (n))
#define NVIC_ICPR(n) (0xE000E280u + 4u * (n))
#define NVIC_IPR_BYTE(irq) (0xE000E400u + (uint32_t)(irq))

/* STM32 implements 4 priority bits, in the upper nibble of each byte. */
#define NVIC_PRIO(level) ((uint8_t)((level) << 4))

#if defined(HAAC_PORT_BENCH) && HAAC_PORT_BENCH
void bench_cpu_barrier(void);
uint32_t bench_cpu_irq_save(void);
void bench_cpu_irq_restore(uint32_t primask);
void bench_cpu_wfi(void);
uint32_t bench_cpu_ipsr(void);

static inline void cpu_dmb(void) { bench_cpu_barrier(); }
static inline void cpu_dsb(void) { bench_cpu_barrier(); }
static inline void cpu_isb(void) { bench_cpu_barrier(); }
static inline void cpu_wfi(void) { bench_cpu_wfi(); }
static inline uint32_t cpu_ipsr(void) { return bench_cpu_ipsr(); }
static inline uint32_t irq_save(void) { return bench_cpu_irq_save(); }
static inline void irq_restore(uint32_t primask) { bench_cpu_irq_restore(primask); }
#else
/* the "memory" clobber makes each a compiler barrier too */
static inline void cpu_dmb(void) { __asm volatile("dmb" ::: "memory"); }
static inline void cpu_dsb(void) { __asm volatile("dsb" ::: "memory"); }
static inline void cpu_isb(void) { __asm volatile("isb" ::: "memory"); }
static inline void cpu_wfi(void) { __asm volatile("wfi" ::: "memory"); }
static inline uint32_t cpu_ipsr(void)
{
    uint32_t ipsr;
    __asm volatile("mrs %0, ipsr" : "=r"(ipsr));
    return ipsr;
}
/* Mask every configurable interrupt; returns the previous PRIMASK. */
static inline uint32_t irq_save(void)
{
    uint32_t primask;
    __asm volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
    return primask;
}
static inline void irq_restore(uint32_t primask)
{
    __asm volatile("msr primask, %0" ::"r"(primask) : "memory");
}
#endif

static inline void nvic_enable(uint32_t irq, uint32_t level)
{
    reg_write8(NVIC_IPR_BYTE(irq), NVIC_PRIO(level));
    reg_write(NVIC_ICPR(irq >> 5), 1u << (irq & 31u));
    reg_write(NVIC_ISER(irq >> 5), 1u << (irq & 31u));
}

static inline void nvic_disable(uint32_t irq)
{
    reg_write(NVIC_ICER(irq >> 5), 1u << (irq & 31u));
    cpu_dsb();
    cpu_isb();
}

#endif /* HAAC_CORTEX_M_H */
