/*
 * bench.h - the port bench: the STM32F4/F2 port's own sources, compiled for
 * the PC with HAAC_PORT_BENCH=1, running against register-level models of
 * the peripherals they touch (docs/port-bench.md).
 *
 * The bench core (bench.c) keeps simulated time, the event queue of the
 * models, the address map (every reg_read/reg_write of the firmware lands in
 * a model here), a model of the Cortex-M core's interrupt handling (NVIC
 * priorities and preemption, PRIMASK, interrupt latency, SysTick, AIRCR
 * reset) and runs the firmware image itself, from Reset_Handler, as a
 * coroutine: time advances only while the firmware runs (each register
 * access costs CPU cycles, WFI sleeps until the next event), and the test
 * regains control when the firmware reaches a given time in WFI.
 *
 * The models (models.h) are written from the reference manuals, not from the
 * driver headers: a driver that uses a wrong address or bit does not agree
 * with its model.
 */
#ifndef HAAC_BENCH_H
#define HAAC_BENCH_H

#include <stdint.h>
#include <stddef.h>

typedef uint64_t bench_ns_t;

#define BENCH_US(x) ((bench_ns_t)(x) * 1000u)
#define BENCH_MS(x) ((bench_ns_t)(x) * 1000000u)
#define BENCH_S(x) ((bench_ns_t)(x) * 1000000000u)

/* ---- simulated time and events ---- */
bench_ns_t bench_now(void);

typedef void (*bench_event_fn)(void *ctx);
typedef struct {
    bench_ns_t when;
    bench_event_fn fn;
    void *ctx;
    uint64_t order; /* ties run in scheduling order */
    int queued;
} bench_event_t;

void bench_event_init(bench_event_t *ev, bench_event_fn fn, void *ctx);
/* Drop every queued event (a test builds a new world after it; the
 * models re-arm theirs at power-on). */
void bench_new_world(void);
/* Schedule (or move) ev to run at `when` (>= now). */
void bench_schedule(bench_event_t *ev, bench_ns_t when);
void bench_cancel(bench_event_t *ev);

/* ---- address map ---- */
typedef struct {
    const char *name;
    uint32_t base;
    uint32_t size;
    void *model;
    uint32_t (*read)(void *model, uint32_t offset);
    void (*write)(void *model, uint32_t offset, uint32_t value, uint32_t bytes);
} bench_region_t;

/* Regions are looked up by address; a region stays mapped until
 * bench_unmap_all(). */
void bench_map(const bench_region_t *r);
void bench_unmap_all(void);

/* A register access by the test itself (as a debugger would: no CPU time,
 * no interrupts taken). */
uint32_t bench_mmio_peek(uint32_t addr);
void bench_mmio_poke(uint32_t addr, uint32_t value);
void bench_mmio_poke8(uint32_t addr, uint8_t value);

/* ---- interrupts (NVIC model) ---- */
/* A peripheral's interrupt output. The NVIC samples it as a level: an
 * asserted line pends the interrupt (again after its handler returns if it
 * is still asserted). */
void bench_irq_line(unsigned irq, int asserted);
int bench_irq_enabled(unsigned irq);
/* The exception number currently being handled (0: thread mode). */
uint32_t bench_active_exception(void);
/* PRIMASK: 1 while the firmware masks the interrupts (irq_save). */
int bench_primask(void);

/* Fault injection: the next `times` entries of irq's handler start
 * `stall_ns` late (as after a long higher-priority burst), so that it can
 * overrun its period. */
void bench_stall_irq(unsigned irq, bench_ns_t stall_ns, uint32_t times);

/* ---- CPU cost model ---- */
/* HCLK as the RCC model computes it (set by the RCC model). */
void bench_set_hclk(uint32_t hz);
uint32_t bench_hclk(void);
/* Advance time as the CPU would by executing `cycles` cycles (interrupts
 * are taken on the way). */
void bench_cpu_cycles(uint32_t cycles);

/* ---- the firmware as a coroutine ---- */
/* Reset causes, as RCC_CSR records them (the RCC model sets the flags). */
typedef enum {
    BENCH_RESET_POWER_ON = 0,
    BENCH_RESET_WATCHDOG = 1,
    BENCH_RESET_SOFTWARE = 2,
    BENCH_RESET_PIN = 3
} bench_reset_t;

/* Power the MCU on: models to their reset state (the CAN bus and the other
 * nodes are outside the MCU and keep running), no-init RAM filled with
 * noise as after a real power-up, firmware data restored, execution from
 * Reset_Handler at the next bench_run_until(). */
void bench_power_on(void);
/* Request a reset of the MCU from a model (watchdog, SYSRESETREQ): taken at
 * once; it does not return when called from the firmware's context. */
void bench_reset(bench_reset_t cause);
/* Run the firmware until simulated time t, i.e. until it is in WFI at or
 * after t (or, if the firmware never sleeps, at the first register access
 * at or after t). */
void bench_run_until(bench_ns_t t);
/* Resets of the MCU since bench_power_on, by cause. */
uint32_t bench_reset_count(bench_reset_t cause);
bench_ns_t bench_last_reset_ns(void);

/* A bootloader played by the test: run in the firmware's context after
 * every reset, before Reset_Handler (it decides the slot and writes VTOR,
 * as firmware/boards/common/bootloader does); NULL to remove. */
void bench_set_boot_hook(void (*hook)(void *ctx), void *ctx);

/* A hook run in the firmware's main context (thread mode) at each WFI, for
 * tests that call the port's functions as main would; NULL to remove. */
void bench_set_idle_hook(void (*hook)(void *ctx), void *ctx);

/* ---- console (USART1 model) ---- */
/* Everything the firmware printed since power-on (NUL-terminated). */
const char *bench_console(void);
void bench_console_clear(void);
void bench_console_putc(char c);

/* ---- failure of the bench itself ---- */
/* A model saw something the hardware would not allow (an unmodelled
 * address, an access with its clock off, ...): recorded, and the test that
 * checks bench_violations() fails. */
void bench_violation(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
uint32_t bench_violations(void);
const char *bench_violation_text(void);

/* Set up the bench once per process (maps the models, snapshots the
 * firmware's initial data). */
void bench_init(void);

/* ---- scenario results (build/port/scenarios.json) ---- */
void bench_result(const char *name, const char *expected, const char *observed, int pass);
int bench_write_results(const char *path);

#endif /* HAAC_BENCH_H */
