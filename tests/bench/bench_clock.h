/*
 * bench_clock.h - how the benchmark counts the instructions of one region.
 *
 * Emulated Cortex-M (QEMU mps2-an385/an386 run with -icount shift=S): the
 * virtual clock advances exactly 2^S ns per executed guest instruction, and
 * SysTick, clocked from the board's 25 MHz system clock, counts that virtual
 * time. A region of D instructions therefore spans D * 2^S / 40 SysTick
 * counts, +-1 for the phase of the first count. With S = 7 that is 3.2 counts
 * per instruction, so D = round(counts / 3.2) is exact (the +-1 count error
 * is 0.31 instruction). (With S = 0 one count would be 40 instructions.)
 * The count includes the call and return of the measured function and
 * nothing else: the cost of the two counter reads is measured on an empty
 * region and subtracted.
 *
 * Host (BENCH_HOST): valgrind's callgrind counts instructions; the region is
 * bracketed by client requests (zero the counters, dump them) and
 * mk/bench_callgrind.py reads the per-step dumps. Outside valgrind the
 * requests are a few no-op instructions.
 */
#ifndef HAAC_BENCH_CLOCK_H
#define HAAC_BENCH_CLOCK_H

#include <stdint.h>

#if defined(BENCH_HOST)
#include <valgrind/callgrind.h>

typedef uint32_t bench_mark_t;

static inline uint32_t bench_host_end(bench_mark_t m, const char *label)
{
    CALLGRIND_DUMP_STATS_AT(label);
    return m;
}
#define BENCH_BEGIN(m) do { (m) = 0u; CALLGRIND_ZERO_STATS; } while (0)
#define BENCH_END(m, label) bench_host_end((m), (label))

/* the counts are callgrind's dumps here (mk/bench_callgrind.py) */
static inline void bench_clock_init(void) {}
static inline uint32_t bench_counts_to_insn(uint32_t counts) { return counts; }

#else /* emulated Cortex-M */

#ifndef BENCH_ICOUNT_SHIFT
#define BENCH_ICOUNT_SHIFT 7
#endif
#ifndef BENCH_SYSTICK_HZ
#define BENCH_SYSTICK_HZ 25000000u /* MPS2 AN385/AN386 system clock */
#endif

#define BENCH_SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define BENCH_SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define BENCH_SYST_CVR (*(volatile uint32_t *)0xE000E018u)

typedef uint32_t bench_mark_t;

static inline void bench_clock_init(void)
{
    BENCH_SYST_CSR = 0u;
    BENCH_SYST_RVR = 0x00FFFFFFu;
    BENCH_SYST_CVR = 0u;
    BENCH_SYST_CSR = 5u; /* processor clock, enabled, no interrupt */
}

/* SysTick counts down, 24 bits */
static inline uint32_t bench_counts(uint32_t start, uint32_t end)
{
    return (start - end) & 0x00FFFFFFu;
}

/* counts -> instructions: counts * 10^9 / (HZ * 2^S), rounded */
static inline uint32_t bench_counts_to_insn(uint32_t counts)
{
    uint64_t num = (uint64_t)counts * 1000000000u;
    uint64_t den = (uint64_t)BENCH_SYSTICK_HZ << BENCH_ICOUNT_SHIFT;
    return (uint32_t)((num + den / 2u) / den);
}

#define BENCH_BEGIN(m) do { (m) = BENCH_SYST_CVR; } while (0)
#define BENCH_END(m, label) bench_counts((m), BENCH_SYST_CVR)
#endif

#endif /* HAAC_BENCH_CLOCK_H */
