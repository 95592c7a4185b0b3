/*
 * bench.c - the bench core (bench.h): time, events, address map, the
 * Cortex-M core's interrupt handling, and the firmware run as a coroutine.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <ucontext.h>
#include "bench.h"
#include "models.h"
#include "irq.h"

/* ---------------------------------------------------------------- time */

#define MAX_EVENTS 64u

static bench_ns_t now_ns;
static bench_event_t *events[MAX_EVENTS];
static uint32_t n_events;
static uint64_t event_order;

bench_ns_t bench_now(void) { return now_ns; }

void bench_event_init(bench_event_t *ev, bench_event_fn fn, void *ctx)
{
    memset(ev, 0, sizeof *ev);
    ev->fn = fn;
    ev->ctx = ctx;
}

void bench_new_world(void)
{
    uint32_t i;

    for (i = 0; i < n_events; i++) {
        events[i]->queued = 0;
    }
    n_events = 0;
}

void bench_cancel(bench_event_t *ev)
{
    uint32_t i;

    if (!ev->queued) {
        return;
    }
    for (i = 0; i < n_events; i++) {
        if (events[i] == ev) {
            events[i] = events[--n_events];
            break;
        }
    }
    ev->queued = 0;
}

void bench_schedule(bench_event_t *ev, bench_ns_t when)
{
    bench_cancel(ev);
    if (n_events >= MAX_EVENTS) {
        bench_violation("bench: event queue full");
        return;
    }
    ev->when = when < now_ns ? now_ns : when;
    ev->order = event_order++;
    ev->queued = 1;
    events[n_events++] = ev;
}

static bench_event_t *next_event(void)
{
    bench_event_t *best = NULL;
    uint32_t i;

    for (i = 0; i < n_events; i++) {
        bench_event_t *e = events[i];
        if (best == NULL || e->when < best->when || (e->when == best->when && e->order < best->order)) {
            best = e;
        }
    }
    return best;
}

/* Run every event due by t, then set the time to t. */
static void advance_to(bench_ns_t t);
static void advance_to(bench_ns_t t)
{
    for (;;) {
        bench_event_t *e = next_event();
        if (e == NULL || e->when > t) {
            break;
        }
        bench_cancel(e);
        if (e->when > now_ns) {
            now_ns = e->when;
        }
        e->fn(e->ctx);
    }
    if (t > now_ns) {
        now_ns = t;
    }
}

/* ---------------------------------------------------------- violations */

static uint32_t n_violations;
static char violation_text[4096];

void bench_violation(const char *fmt, ...)
{
    char line[256];
    va_list ap;
    size_t used = strlen(violation_text);

    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    n_violations++;
    fprintf(stderr, "bench violation at %.6f s: %s\n", (double)now_ns * 1e-9, line);
    if (used + strlen(line) + 2 < sizeof violation_text) {
        strcat(violation_text, line);
        strcat(violation_text, "\n");
    }
}

uint32_t bench_violations(void) { return n_violations; }
const char *bench_violation_text(void) { return violation_text; }

/* ---------------------------------------------------------- address map */

#define MAX_REGIONS 48u
static bench_region_t regions[MAX_REGIONS];
static uint32_t n_regions;

void bench_map(const bench_region_t *r)
{
    if (n_regions < MAX_REGIONS) {
        regions[n_regions++] = *r;
    }
}

void bench_unmap_all(void) { n_regions = 0; }

static const bench_region_t *region_of(uint32_t addr)
{
    uint32_t i;

    for (i = 0; i < n_regions; i++) {
        if (addr >= regions[i].base && addr - regions[i].base < regions[i].size) {
            return &regions[i];
        }
    }
    return NULL;
}

/* ------------------------------------------------------ the core: NVIC */

#define N_IRQ 82u
#define LATENCY_CYCLES 12u /* Cortex-M3/M4 interrupt entry, zero-wait-state memory */
#define ACCESS_CYCLES 8u   /* one register access and the loop code around it */

typedef struct {
    uint8_t active;
    uint8_t line;
    uint8_t prio;
    bench_ns_t pend_ns;
} irq_state_t;

static irq_state_t irqs[N_IRQ];
/* pending and enabled as bit sets, the NVIC's own registers: the core checks them at every access */
#define IRQ_WORDS ((N_IRQ + 31u) / 32u)
static uint32_t pending_bits[IRQ_WORDS];
static uint32_t enabled_bits[IRQ_WORDS];
#define IRQ_BIT(irq) (1u << ((irq) % 32u))
#define IS_PENDING(irq) ((pending_bits[(irq) / 32u] & IRQ_BIT(irq)) != 0u)
#define IS_ENABLED(irq) ((enabled_bits[(irq) / 32u] & IRQ_BIT(irq)) != 0u)

/* the bits of word n that are interrupts (N_IRQ is not a multiple of 32) */
static uint32_t valid_bits(unsigned n) { return 32u * (n + 1u) <= N_IRQ ? 0xFFFFFFFFu : (1u << (N_IRQ - 32u * n)) - 1u; }
static unsigned stall_irq_no;
static bench_ns_t stall_irq_ns;
static uint32_t stall_irq_times;

static void advance_to(bench_ns_t t);

void bench_stall_irq(unsigned irq, bench_ns_t stall_ns, uint32_t times)
{
    stall_irq_no = irq;
    stall_irq_ns = stall_ns;
    stall_irq_times = times;
}
static uint32_t primask;
/* stack of active handlers: exception number and priority */
static uint32_t active_exc[N_IRQ + 1u];
static uint32_t active_prio[N_IRQ + 1u];
static uint32_t n_active;
static uint32_t hclk_hz = 16000000u;
static uint64_t access_ps_rem;

void bench_set_hclk(uint32_t hz) { hclk_hz = hz != 0u ? hz : 1u; }
uint32_t bench_hclk(void) { return hclk_hz; }

static bench_ns_t cycles_ns(uint32_t cycles)
{
    /* picoseconds with the remainder carried, so no drift accumulates */
    uint64_t ps = (uint64_t)cycles * 1000000000000ull / hclk_hz + access_ps_rem;
    access_ps_rem = ps % 1000u;
    return ps / 1000u;
}

static void set_pending(unsigned irq)
{
    if (!IS_PENDING(irq)) {
        irqs[irq].pend_ns = now_ns;
        pending_bits[irq / 32u] |= IRQ_BIT(irq);
    }
}

static void clear_pending(unsigned irq) { pending_bits[irq / 32u] &= ~IRQ_BIT(irq); }

static int any_pending_enabled(void)
{
    uint32_t any = 0u;
    unsigned w;

    for (w = 0; w < IRQ_WORDS; w++) {
        any |= pending_bits[w] & enabled_bits[w];
    }
    return any != 0u;
}

void bench_irq_line(unsigned irq, int asserted)
{
    if (irq >= N_IRQ) {
        return;
    }
    irqs[irq].line = asserted ? 1u : 0u;
    if (asserted) {
        set_pending(irq);
    }
}

int bench_irq_enabled(unsigned irq) { return irq < N_IRQ && IS_ENABLED(irq); }

uint32_t bench_active_exception(void) { return n_active > 0u ? active_exc[n_active - 1u] : 0u; }

int bench_primask(void) { return (int)primask; }

static uint32_t exec_prio(void) { return n_active > 0u ? active_prio[n_active - 1u] : 0x100u; }

extern const port_vector_t port_vectors[PORT_VECTORS];

/* Take every interrupt that may preempt now, highest priority first, each
 * running to completion (it may itself be preempted inside). */
static void take_interrupts(void)
{
    bench_ns_t latency = (bench_ns_t)((uint64_t)LATENCY_CYCLES * 1000000000u / hclk_hz);

    for (;;) {
        uint32_t cur = exec_prio();
        int best = -1;
        unsigned i;

        if (primask || !any_pending_enabled()) {
            return;
        }
        for (i = 0; i < N_IRQ; i++) {
            const irq_state_t *s = &irqs[i];
            uint32_t p = s->prio & 0xF0u;
            if (!IS_PENDING(i) || !IS_ENABLED(i) || s->active || p >= cur || now_ns < s->pend_ns + latency) {
                continue;
            }
            if (best < 0 || p < (irqs[best].prio & 0xF0u)) {
                best = (int)i;
            }
        }
        if (best < 0) {
            return;
        }
        clear_pending((unsigned)best);
        irqs[best].active = 1;
        active_exc[n_active] = 16u + (uint32_t)best;
        active_prio[n_active] = irqs[best].prio & 0xF0u;
        n_active++;
        if (stall_irq_times > 0u && (unsigned)best == stall_irq_no) {
            stall_irq_times--;
            advance_to(now_ns + stall_irq_ns);
        }
        port_vectors[16u + (unsigned)best]();
        n_active--;
        irqs[best].active = 0;
        if (irqs[best].line) {
            set_pending((unsigned)best);
        }
    }
}

/* Would an interrupt wake the core from WFI (pending, enabled, above the
 * current priority, PRIMASK aside)? Returns its earliest time, or 0. */
static bench_ns_t wake_time(void)
{
    bench_ns_t latency = (bench_ns_t)((uint64_t)LATENCY_CYCLES * 1000000000u / hclk_hz);
    bench_ns_t best = 0;
    uint32_t cur = exec_prio();
    unsigned i;

    if (!any_pending_enabled()) {
        return 0;
    }
    for (i = 0; i < N_IRQ; i++) {
        const irq_state_t *s = &irqs[i];
        if (IS_PENDING(i) && IS_ENABLED(i) && !s->active && (s->prio & 0xF0u) < cur) {
            bench_ns_t t = s->pend_ns + latency;
            if (best == 0 || t < best) {
                best = t;
            }
        }
    }
    return best;
}

/* ---- SCB, NVIC and SysTick registers ---- */

static uint32_t scb_vtor, scb_aircr_prigroup, scb_scr, scb_ccr, scb_shcsr, scb_cpacr;
static uint32_t scb_shpr[3];
static uint32_t systick_csr, systick_rvr;
static bench_ns_t systick_t0; /* when the counter was last (re)loaded */
static uint32_t systick_cvr0;

static uint32_t systick_cvr(void)
{
    uint64_t cyc;
    uint64_t period;

    if (!(systick_csr & 1u)) {
        return systick_cvr0;
    }
    cyc = (now_ns - systick_t0) * (uint64_t)hclk_hz / 1000000000u;
    period = (uint64_t)systick_rvr + 1u;
    if (cyc <= systick_cvr0) {
        return (uint32_t)(systick_cvr0 - cyc);
    }
    cyc -= systick_cvr0 + 1u; /* reached 0, reloaded */
    return (uint32_t)(systick_rvr - cyc % period);
}

static uint32_t scs_read(void *m, uint32_t off)
{
    uint32_t addr = 0xE000E000u + off;
    uint32_t v = 0;
    unsigned i;

    (void)m;
    if (addr >= 0xE000E100u && addr < 0xE000E100u + 12u) { /* ISER */
        return enabled_bits[(addr - 0xE000E100u) / 4u];
    }
    if (addr >= 0xE000E180u && addr < 0xE000E180u + 12u) { /* ICER */
        return enabled_bits[(addr - 0xE000E180u) / 4u];
    }
    if (addr >= 0xE000E200u && addr < 0xE000E300u) { /* ISPR, ICPR */
        unsigned n = ((addr - 0xE000E200u) & 0x7Fu) / 4u;
        return n < IRQ_WORDS ? pending_bits[n] : 0u;
    }
    if (addr >= 0xE000E300u && addr < 0xE000E30Cu) { /* IABR */
        unsigned n = (addr - 0xE000E300u) / 4u;
        for (i = 0; i < 32u && 32u * n + i < N_IRQ; i++) v |= (uint32_t)irqs[32u * n + i].active << i;
        return v;
    }
    if (addr >= 0xE000E400u && addr < 0xE000E400u + N_IRQ) {
        unsigned b = addr - 0xE000E400u;
        for (i = 0; i < 4u && b + i < N_IRQ; i++) v |= (uint32_t)irqs[b + i].prio << (8u * i);
        return v;
    }
    switch (addr) {
    case 0xE000E010u: return systick_csr;
    case 0xE000E014u: return systick_rvr;
    case 0xE000E018u: return systick_cvr();
    case 0xE000E01Cu: return 0u;
    case 0xE000ED00u: return 0x410FC241u; /* CPUID: Cortex-M4 r0p1 */
    case 0xE000ED04u: return bench_active_exception() & 0x1FFu;
    case 0xE000ED08u: return scb_vtor;
    case 0xE000ED0Cu: return 0xFA050000u | (scb_aircr_prigroup << 8);
    case 0xE000ED10u: return scb_scr;
    case 0xE000ED14u: return scb_ccr;
    case 0xE000ED18u: return scb_shpr[0];
    case 0xE000ED1Cu: return scb_shpr[1];
    case 0xE000ED20u: return scb_shpr[2];
    case 0xE000ED24u: return scb_shcsr;
    case 0xE000ED28u: case 0xE000ED2Cu: case 0xE000ED34u: case 0xE000ED38u: return 0u;
    case 0xE000ED88u: return scb_cpacr;
    default:
        bench_violation("SCS: read of unmodelled register 0x%08x", addr);
        return 0u;
    }
}

static void scs_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    uint32_t addr = 0xE000E000u + off;
    unsigned i;

    (void)m;
    if (addr >= 0xE000E400u && addr < 0xE000E400u + N_IRQ) {
        unsigned b = addr - 0xE000E400u;
        for (i = 0; i < bytes && b + i < N_IRQ; i++) irqs[b + i].prio = (uint8_t)((v >> (8u * i)) & 0xF0u);
        return;
    }
    if (bytes != 4u) {
        bench_violation("SCS: %u-byte write to 0x%08x", bytes, addr);
        return;
    }
    if (addr >= 0xE000E100u && addr < 0xE000E10Cu) {
        unsigned n = (addr - 0xE000E100u) / 4u;
        enabled_bits[n] |= v & valid_bits(n);
        return;
    }
    if (addr >= 0xE000E180u && addr < 0xE000E18Cu) {
        unsigned n = (addr - 0xE000E180u) / 4u;
        enabled_bits[n] &= ~v;
        return;
    }
    if (addr >= 0xE000E200u && addr < 0xE000E20Cu) {
        unsigned n = (addr - 0xE000E200u) / 4u;
        for (i = 0; i < 32u && 32u * n + i < N_IRQ; i++) {
            if (v & (1u << i)) set_pending(32u * n + i);
        }
        return;
    }
    if (addr >= 0xE000E280u && addr < 0xE000E28Cu) {
        unsigned n = (addr - 0xE000E280u) / 4u;
        for (i = 0; i < 32u && 32u * n + i < N_IRQ; i++) {
            if (v & (1u << i)) {
                clear_pending(32u * n + i);
                if (irqs[32u * n + i].line) set_pending(32u * n + i); /* a level still asserted */
            }
        }
        return;
    }
    switch (addr) {
    case 0xE000E010u:
        if ((v & 1u) && !(systick_csr & 1u)) {
            systick_t0 = now_ns;
        } else if (!(v & 1u) && (systick_csr & 1u)) {
            systick_cvr0 = systick_cvr();
        }
        if (v & 2u) bench_violation("SysTick: TICKINT enabled (its vector is the fault handler)");
        if (!(v & 4u) && (v & 1u)) bench_violation("SysTick: external reference clock not modelled");
        systick_csr = v & 7u;
        return;
    case 0xE000E014u: systick_rvr = v & 0x00FFFFFFu; return;
    case 0xE000E018u: systick_cvr0 = 0u; systick_t0 = now_ns; return; /* any write clears */
    case 0xE000ED04u: return;
    case 0xE000ED08u: scb_vtor = v; return;
    case 0xE000ED0Cu:
        if ((v >> 16) != 0x05FAu) {
            bench_violation("AIRCR written without VECTKEY: 0x%08x", v);
            return;
        }
        scb_aircr_prigroup = (v >> 8) & 7u;
        if (v & (1u << 2)) {
            bench_reset(BENCH_RESET_SOFTWARE);
        }
        return;
    case 0xE000ED10u: scb_scr = v; return;
    case 0xE000ED14u: scb_ccr = v; return;
    case 0xE000ED18u: scb_shpr[0] = v; return;
    case 0xE000ED1Cu: scb_shpr[1] = v; return;
    case 0xE000ED20u: scb_shpr[2] = v; return;
    case 0xE000ED24u: scb_shcsr = v; return;
    case 0xE000ED88u: scb_cpacr = v; return;
    default: bench_violation("SCS: write of unmodelled register 0x%08x", addr);
    }
}

static void core_reset(void)
{
    memset(irqs, 0, sizeof irqs);
    memset(pending_bits, 0, sizeof pending_bits);
    memset(enabled_bits, 0, sizeof enabled_bits);
    primask = 0;
    n_active = 0;
    scb_vtor = 0;
    scb_aircr_prigroup = 0;
    scb_scr = 0;
    scb_ccr = 0x200u; /* STKALIGN */
    scb_shcsr = 0;
    scb_cpacr = 0;
    memset(scb_shpr, 0, sizeof scb_shpr);
    systick_csr = 0;
    systick_rvr = 0;
    systick_cvr0 = 0;
    systick_t0 = now_ns;
    hclk_hz = 16000000u;
}

/* ------------------------------------------------ firmware as coroutine */

#define FW_STACK_BYTES (1u << 20)

extern void Reset_Handler(void);
extern uint32_t fw_data_start; /* startup.c's __data_start, renamed (mk/port.mk) */
extern uint32_t fw_data_end;
extern uint8_t __noinit_start;
extern uint8_t __noinit_end;
/* the initial values of the firmware's .data, copied by Reset_Handler
 * (bound to its __data_load at link time, mk/port.mk) */
uint32_t bench_data_load[16384];
uint32_t __stack_bottom; /* the image's main stack bounds (the vector table's first word, */
uint32_t __stack_top;    /* the fault handler's frame check): never used as a stack here */

/* Every fault and unused vector of the image: on the bench, the firmware
 * took an exception nobody enabled. */
void port_fault_entry(void);
void port_fault_entry(void)
{
    bench_violation("exception %u taken through the fault vector", bench_active_exception());
}

static ucontext_t test_ctx;
static ucontext_t fw_ctx[2];
static char *fw_stack[2];
static unsigned fw_cur;
static int fw_started;
static int in_fw;
static bench_ns_t run_target;
static uint32_t reset_counts[4];
static bench_ns_t last_reset_ns;
static void (*idle_hook)(void *);
static void *idle_ctx;
static void (*boot_hook)(void *);
static void *boot_ctx;
static uint32_t noise_state = 0x9E3779B9u;

static void fw_entry(void)
{
    if (boot_hook != NULL) {
        boot_hook(boot_ctx);
    }
    Reset_Handler();
    bench_violation("Reset_Handler returned");
    for (;;) {
        in_fw = 0;
        swapcontext(&fw_ctx[fw_cur], &test_ctx);
    }
}

static void fw_prepare(void)
{
    fw_cur ^= 1u;
    getcontext(&fw_ctx[fw_cur]);
    fw_ctx[fw_cur].uc_stack.ss_sp = fw_stack[fw_cur];
    fw_ctx[fw_cur].uc_stack.ss_size = FW_STACK_BYTES;
    fw_ctx[fw_cur].uc_link = NULL;
    makecontext(&fw_ctx[fw_cur], fw_entry, 0);
    fw_started = 0;
}

static void yield_to_test(void)
{
    in_fw = 0;
    swapcontext(&fw_ctx[fw_cur], &test_ctx);
    in_fw = 1;
}

void bench_run_until(bench_ns_t t)
{
    if (in_fw) {
        bench_violation("bench_run_until called from the firmware");
        return;
    }
    run_target = t;
    if (now_ns >= t) {
        return;
    }
    fw_started = 1;
    in_fw = 1;
    swapcontext(&test_ctx, &fw_ctx[fw_cur]);
    in_fw = 0;
}

void bench_set_boot_hook(void (*hook)(void *ctx), void *ctx)
{
    boot_hook = hook;
    boot_ctx = ctx;
}

void bench_set_idle_hook(void (*hook)(void *ctx), void *ctx)
{
    idle_hook = hook;
    idle_ctx = ctx;
}

static void mcu_reset(bench_reset_t cause)
{
    core_reset();
    models_mcu_reset(cause);
    access_ps_rem = 0;
}

void bench_power_on(void)
{
    uint8_t *p;

    if (in_fw) {
        bench_violation("bench_power_on called from the firmware");
        return;
    }
    for (p = &__noinit_start; p < &__noinit_end; p++) { /* SRAM content at power-up */
        noise_state ^= noise_state << 13;
        noise_state ^= noise_state >> 17;
        noise_state ^= noise_state << 5;
        *p = (uint8_t)noise_state;
    }
    memset(reset_counts, 0, sizeof reset_counts);
    mcu_reset(BENCH_RESET_POWER_ON);
    bench_console_clear();
    last_reset_ns = now_ns;
    fw_prepare();
}

void bench_reset(bench_reset_t cause)
{
    reset_counts[cause]++;
    last_reset_ns = now_ns;
    mcu_reset(cause);
    fw_prepare();
    if (in_fw) {
        fw_started = 1;
        setcontext(&fw_ctx[fw_cur]); /* the abandoned stack is the other one */
    }
}

uint32_t bench_reset_count(bench_reset_t cause) { return reset_counts[cause]; }
bench_ns_t bench_last_reset_ns(void) { return last_reset_ns; }

/* ------------------------------------------------------ CPU entry points */

/* Time passes for one access; interrupts due are taken; the test gets
 * control back when its time has come. */
static void cpu_step(uint32_t cycles)
{
    advance_to(now_ns + cycles_ns(cycles));
    take_interrupts();
    if (in_fw && now_ns >= run_target) {
        yield_to_test();
    }
}

void bench_cpu_cycles(uint32_t cycles) { cpu_step(cycles); }

uint32_t bench_mmio_read(uint32_t addr)
{
    const bench_region_t *r;

    cpu_step(ACCESS_CYCLES);
    if ((addr & 3u) != 0u) {
        bench_violation("unaligned 32-bit read at 0x%08x", addr);
    }
    r = region_of(addr);
    if (r == NULL) {
        bench_violation("read of unmodelled address 0x%08x", addr);
        return 0u;
    }
    return r->read(r->model, addr - r->base);
}

/* HAAC_BENCH_MMIO_TRACE=FILE: every firmware register write, one line each
 * (to compare two builds' register traces) */
static FILE *mmio_trace_file(void)
{
    static FILE *f;
    static int opened;
    const char *path;

    if (!opened) {
        opened = 1;
        path = getenv("HAAC_BENCH_MMIO_TRACE");
        f = path != NULL && path[0] != '\0' ? fopen(path, "w") : NULL;
    }
    return f;
}

static void mmio_write(uint32_t addr, uint32_t value, uint32_t bytes)
{
    const bench_region_t *r;
    FILE *trace = mmio_trace_file();

    if (trace != NULL) {
        fprintf(trace, "%08x %08x %u\n", addr, value, bytes);
    }
    cpu_step(ACCESS_CYCLES);
    r = region_of(addr);
    if (r == NULL) {
        bench_violation("write of unmodelled address 0x%08x", addr);
        return;
    }
    r->write(r->model, addr - r->base, value, bytes);
    take_interrupts();
}

void bench_mmio_write(uint32_t addr, uint32_t value)
{
    if ((addr & 3u) != 0u) {
        bench_violation("unaligned 32-bit write at 0x%08x", addr);
    }
    mmio_write(addr, value, 4u);
}

void bench_mmio_write8(uint32_t addr, uint8_t value)
{
    mmio_write(addr, (uint32_t)value << (8u * (addr & 3u)), 1u);
}

uint32_t bench_mmio_peek(uint32_t addr)
{
    const bench_region_t *r = region_of(addr);
    return r != NULL ? r->read(r->model, addr - r->base) : 0u;
}

void bench_mmio_poke(uint32_t addr, uint32_t value)
{
    const bench_region_t *r = region_of(addr);
    if (r != NULL) r->write(r->model, addr - r->base, value, 4u);
}

void bench_mmio_poke8(uint32_t addr, uint8_t value)
{
    const bench_region_t *r = region_of(addr);
    if (r != NULL) r->write(r->model, addr - r->base, (uint32_t)value << (8u * (addr & 3u)), 1u);
}

void bench_cpu_barrier(void) { take_interrupts(); }

uint32_t bench_cpu_irq_save(void)
{
    uint32_t old = primask;
    primask = 1;
    return old;
}

void bench_cpu_irq_restore(uint32_t pm)
{
    primask = pm & 1u;
    take_interrupts();
}

uint32_t bench_cpu_ipsr(void) { return bench_active_exception(); }

void bench_cpu_wfi(void)
{
    if (idle_hook != NULL && n_active == 0u) {
        idle_hook(idle_ctx);
    }
    for (;;) {
        bench_ns_t wake;
        bench_event_t *e;
        bench_ns_t next;

        if (now_ns >= run_target) {
            yield_to_test();
        }
        wake = wake_time();
        if (wake != 0 && wake <= now_ns) {
            take_interrupts(); /* with PRIMASK set, WFI still returns */
            return;
        }
        e = next_event();
        next = run_target;
        if (e != NULL && e->when < next) next = e->when;
        if (wake != 0 && wake < next) next = wake;
        advance_to(next);
    }
}

/* ------------------------------------------------------------ console */

static char console_buf[1u << 20];
static size_t console_len;

void bench_console_putc(char c)
{
    if (console_len + 1u < sizeof console_buf) {
        console_buf[console_len++] = c;
        console_buf[console_len] = '\0';
    }
}

const char *bench_console(void) { return console_buf; }

void bench_console_clear(void)
{
    console_len = 0;
    console_buf[0] = '\0';
}

/* ---------------------------------------------------------------- init */

void bench_init(void)
{
    static const bench_region_t scs = {"SCS", 0xE000E000u, 0x1000u, NULL, scs_read, scs_write};
    size_t data_bytes = (size_t)((char *)&fw_data_end - (char *)&fw_data_start);

    if (data_bytes > sizeof bench_data_load) {
        fprintf(stderr, "bench: firmware .data (%zu bytes) larger than the bench's copy\n", data_bytes);
        abort();
    }
    memcpy(bench_data_load, &fw_data_start, data_bytes);
    fw_stack[0] = malloc(FW_STACK_BYTES);
    fw_stack[1] = malloc(FW_STACK_BYTES);
    if (fw_stack[0] == NULL || fw_stack[1] == NULL) {
        abort();
    }
    bench_unmap_all();
    bench_map(&scs);
    models_map();
    core_reset();
}

/* ------------------------------------------------------------ results */

typedef struct {
    char name[64];
    char expected[256];
    char observed[1024];
    int pass;
} result_t;

static result_t results[64];
static uint32_t n_results;

void bench_result(const char *name, const char *expected, const char *observed, int pass)
{
    result_t *r;

    if (n_results >= sizeof results / sizeof results[0]) {
        return;
    }
    r = &results[n_results++];
    snprintf(r->name, sizeof r->name, "%s", name);
    snprintf(r->expected, sizeof r->expected, "%s", expected);
    snprintf(r->observed, sizeof r->observed, "%s", observed);
    r->pass = pass;
    printf("scenario %-36s %s\n  expected: %s\n  observed: %s\n", name, pass ? "PASS" : "FAIL", expected,
           observed);
}

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s != '\0'; s++) {
        if (*s == '"' || *s == '\\') {
            fputc('\\', f);
            fputc(*s, f);
        } else if ((unsigned char)*s < 0x20u) {
            fprintf(f, "\\u%04x", (unsigned)(unsigned char)*s);
        } else {
            fputc(*s, f);
        }
    }
    fputc('"', f);
}

int bench_write_results(const char *path)
{
    char tmp[4096];
    FILE *f;
    uint32_t i;

    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    f = fopen(tmp, "w");
    if (f == NULL) {
        perror(tmp);
        return -1;
    }
    fprintf(f, "{\"scenarios\": [");
    for (i = 0; i < n_results; i++) {
        fprintf(f, "%s\n  {\"name\": ", i ? "," : "");
        json_str(f, results[i].name);
        fprintf(f, ", \"expected\": ");
        json_str(f, results[i].expected);
        fprintf(f, ", \"observed\": ");
        json_str(f, results[i].observed);
        fprintf(f, ", \"pass\": %s}", results[i].pass ? "true" : "false");
    }
    fprintf(f, "\n]}\n");
    if (fclose(f) != 0 || rename(tmp, path) != 0) {
        perror(path);
        return -1;
    }
    return 0;
}
