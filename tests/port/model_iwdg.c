/*
 * model_iwdg.c - the independent watchdog (RM0090 section 19): 0xCCCC
 * starts it (and the LSI), 0xAAAA reloads the 12-bit down-counter with RLR,
 * 0x5555 opens PR and RLR for writing (any other key closes them); a new
 * PR or RLR is taken over after a few LSI periods (PVU/RVU set meanwhile)
 * and used from the next reload. The counter runs at LSI / (4 << PR), the
 * LSI frequency being the board world's (17..47 kHz on the F405); at zero
 * the MCU resets with IWDGRSTF. It cannot be stopped. The debug freeze
 * (DBGMCU) is accepted and ignored.
 */
#include <string.h>
#include "bench.h"
#include "models.h"

#define BASE 0x40003000u

typedef struct {
    int running;
    int access;
    uint32_t pr, rlr;           /* the registers */
    uint32_t pr_used, rlr_used; /* what the counter uses */
    uint32_t sr;
    bench_ns_t reload_t;
    uint32_t reloads;
    bench_event_t ev_expire, ev_update;
} iwdg_t;

static iwdg_t w;

void rcc_lsi_on(void);

static bench_ns_t period_ns(uint32_t pr)
{
    return (bench_ns_t)(1e9 * (double)(4u << (pr > 6u ? 6u : pr)) / rcc_world()->lsi_hz);
}

static void expire(void *ctx)
{
    (void)ctx;
    bench_reset(BENCH_RESET_WATCHDOG);
}

static void reload(void)
{
    w.reload_t = bench_now();
    w.reloads++;
    bench_schedule(&w.ev_expire, bench_now() + (bench_ns_t)(w.rlr_used + 1u) * period_ns(w.pr_used));
}

static void update_done(void *ctx)
{
    (void)ctx;
    w.pr_used = w.pr;
    w.rlr_used = w.rlr;
    w.sr = 0;
}

static uint32_t iwdg_read(void *m, uint32_t off)
{
    (void)m;
    switch (off) {
    case 0x04u: return w.pr;
    case 0x08u: return w.rlr;
    case 0x0Cu: return w.sr;
    default: return 0u;
    }
}

static void iwdg_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    (void)m;
    (void)bytes;
    switch (off) {
    case 0x00u:
        v &= 0xFFFFu;
        if (v == 0xCCCCu) {
            if (!w.running) {
                w.running = 1;
                rcc_lsi_on();
                reload();
            }
        } else if (v == 0xAAAAu) {
            if (w.running) reload();
            w.access = 0;
        } else if (v == 0x5555u) {
            w.access = 1;
        } else {
            w.access = 0;
        }
        break;
    case 0x04u:
    case 0x08u:
        if (!w.access) {
            bench_violation("IWDG: %s written without the 0x5555 key (ignored)", off == 4u ? "PR" : "RLR");
            break;
        }
        if (off == 4u) {
            w.pr = v & 7u;
            w.sr |= 1u;
        } else {
            w.rlr = v & 0xFFFu;
            w.sr |= 2u;
        }
        /* the LSI domain takes it over after up to 5 of its (divided) cycles */
        bench_schedule(&w.ev_update, bench_now() + 5u * period_ns(0u));
        break;
    default: break;
    }
}

int iwdg_running(void) { return w.running; }
uint32_t iwdg_reloads(void) { return w.reloads; }

void iwdg_model_reset(void);
void iwdg_model_reset(void)
{
    bench_cancel(&w.ev_expire);
    bench_cancel(&w.ev_update);
    memset(&w, 0, sizeof w);
    w.rlr = w.rlr_used = 0xFFFu;
    bench_event_init(&w.ev_expire, expire, NULL);
    bench_event_init(&w.ev_update, update_done, NULL);
}

static uint32_t dbg_read(void *m, uint32_t off)
{
    (void)m;
    (void)off;
    return 0u;
}

static void dbg_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    (void)m;
    (void)off;
    (void)v;
    (void)bytes;
}

void iwdg_model_map(void);
void iwdg_model_map(void)
{
    static const bench_region_t r = {"IWDG", BASE, 0x400u, NULL, iwdg_read, iwdg_write};
    static const bench_region_t d = {"DBGMCU", 0xE0042000u, 0x400u, NULL, dbg_read, dbg_write};
    bench_map(&r);
    bench_map(&d);
}
