/*
 * model_tim.c - general-purpose timers TIM2 and TIM5 (RM0090 section 18),
 * up-counting: the counter runs at the APB1 timer clock (from the RCC
 * model, oscillator error included) divided by PSC + 1, wraps at ARR with
 * an update event (UIF, unless UDIS; the preloaded PSC, and ARR with ARPE,
 * take effect there), UG re-initialises it (UIF only without URS), and the
 * update interrupt line is UIF & UIE. Time is kept exactly (fractional
 * nanoseconds), so a period that is a whole number of timer clocks has no
 * drift. Capture/compare, one-pulse, down/centre counting and slave modes
 * are not modelled.
 */
#include <math.h>
#include <string.h>
#include "bench.h"
#include "models.h"

#define CR1_CEN (1u << 0)
#define CR1_UDIS (1u << 1)
#define CR1_URS (1u << 2)
#define CR1_OPM (1u << 3)
#define CR1_DIR (1u << 4)
#define CR1_ARPE (1u << 7)

typedef struct {
    const char *name;
    uint32_t base;
    unsigned irq;
    uint32_t enr_bit;
    uint32_t cr1, dier, sr;
    uint32_t psc, psc_pre, arr, arr_pre;
    uint32_t cnt0;   /* counter value at t0 */
    double t0;       /* ns */
    double f;        /* kernel clock at t0, Hz */
    int frozen;
    uint32_t updates;
    bench_event_t ev;
} tim_t;

static tim_t tims[2];

static int running(const tim_t *t) { return (t->cr1 & CR1_CEN) && !t->frozen && rcc_apb1_enabled(t->enr_bit); }

static double kernel_hz(void)
{
    rcc_clocks_t c;
    rcc_clocks(&c);
    return c.tim_apb1_hz;
}

static uint32_t counter(const tim_t *t)
{
    double ticks;
    uint64_t c;

    if (!running(t)) {
        return t->cnt0;
    }
    ticks = ((double)bench_now() - t->t0) * t->f * 1e-9 / ((double)t->psc + 1.0);
    c = (uint64_t)t->cnt0 + (uint64_t)(ticks < 0 ? 0 : floor(ticks + 1e-9));
    return c > t->arr ? t->arr : (uint32_t)c;
}

static void update_irq(const tim_t *t) { bench_irq_line(t->irq, (t->sr & 1u) && (t->dier & 1u)); }

static void schedule(tim_t *t)
{
    double n;
    double t_ovf;

    bench_cancel(&t->ev);
    if (!running(t)) {
        return;
    }
    n = (double)t->arr + 1.0 - (double)t->cnt0;
    t_ovf = t->t0 + n * ((double)t->psc + 1.0) * 1e9 / t->f;
    bench_schedule(&t->ev, (bench_ns_t)ceil(t_ovf - 1e-6));
}

/* Re-anchor the counter at now (before a change of its configuration). */
static void anchor(tim_t *t)
{
    t->cnt0 = counter(t);
    t->t0 = (double)bench_now();
    t->f = kernel_hz();
}

static void overflow(void *ctx)
{
    tim_t *t = ctx;
    double n = (double)t->arr + 1.0 - (double)t->cnt0;

    t->t0 += n * ((double)t->psc + 1.0) * 1e9 / t->f; /* exact: no rounding carried */
    t->cnt0 = 0;
    t->psc = t->psc_pre;
    if (t->cr1 & CR1_ARPE) {
        t->arr = t->arr_pre;
    }
    if (!(t->cr1 & CR1_UDIS)) {
        t->sr |= 1u;
        t->updates++;
    }
    update_irq(t);
    schedule(t);
}

static uint32_t tim_read(void *m, uint32_t off)
{
    tim_t *t = m;

    if (!rcc_apb1_enabled(t->enr_bit)) {
        return 0u;
    }
    switch (off) {
    case 0x00u: return t->cr1;
    case 0x0Cu: return t->dier;
    case 0x10u: return t->sr;
    case 0x24u: return counter(t);
    case 0x28u: return t->psc_pre;
    case 0x2Cu: return t->arr_pre;
    default: return 0u;
    }
}

static void tim_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    tim_t *t = m;

    (void)bytes;
    if (!rcc_apb1_enabled(t->enr_bit)) {
        return;
    }
    anchor(t);
    switch (off) {
    case 0x00u:
        if (v & (CR1_OPM | CR1_DIR | (3u << 5))) {
            bench_violation("%s: one-pulse, down or centre-aligned counting is not modelled", t->name);
        }
        t->cr1 = v & 0x3FFu;
        break;
    case 0x0Cu: t->dier = v & 0x5F5Fu; break;
    case 0x10u: t->sr &= v; break; /* rc_w0 */
    case 0x14u:
        if (v & 1u) { /* UG */
            t->cnt0 = 0;
            t->psc = t->psc_pre;
            t->arr = t->arr_pre;
            if (!(t->cr1 & CR1_URS) && !(t->cr1 & CR1_UDIS)) {
                t->sr |= 1u;
            }
        }
        break;
    case 0x24u: t->cnt0 = v; break;
    case 0x28u: t->psc_pre = v & 0xFFFFu; break;
    case 0x2Cu:
        t->arr_pre = v;
        if (!(t->cr1 & CR1_ARPE)) {
            t->arr = v;
        }
        break;
    default: break;
    }
    if (t->cnt0 > t->arr) {
        t->cnt0 = t->arr; /* the model's simplification: no count-up past ARR to 2^32 */
    }
    update_irq(t);
    schedule(t);
}

void tim_freeze(tim_id_t id, int frozen)
{
    tim_t *t = &tims[id];
    anchor(t);
    t->frozen = frozen;
    t->t0 = (double)bench_now();
    schedule(t);
}

void tim_set_counter(tim_id_t id, uint32_t cnt)
{
    tim_t *t = &tims[id];
    anchor(t);
    t->cnt0 = cnt > t->arr ? t->arr : cnt;
    schedule(t);
}

uint32_t tim_updates(tim_id_t id) { return tims[id].updates; }

void tim_model_reset(void);
void tim_model_reset(void)
{
    static const struct { const char *n; uint32_t base; unsigned irq; uint32_t bit; } def[2] = {
        {"TIM2", 0x40000000u, 28u, 1u << 0}, {"TIM5", 0x40000C00u, 50u, 1u << 3}};
    unsigned i;

    for (i = 0; i < 2u; i++) {
        tim_t *t = &tims[i];
        bench_cancel(&t->ev);
        memset(t, 0, sizeof *t);
        t->name = def[i].n;
        t->base = def[i].base;
        t->irq = def[i].irq;
        t->enr_bit = def[i].bit;
        t->arr = t->arr_pre = 0xFFFFFFFFu;
        t->f = 16e6;
        bench_event_init(&t->ev, overflow, t);
    }
}

void tim_model_map(void);
void tim_model_map(void)
{
    static bench_region_t r[2] = {
        {"TIM2", 0x40000000u, 0x400u, &tims[0], tim_read, tim_write},
        {"TIM5", 0x40000C00u, 0x400u, &tims[1], tim_read, tim_write},
    };
    bench_map(&r[0]);
    bench_map(&r[1]);
}
