/*
 * model_gpio.c - GPIO ports A, B and C (RM0090 section 8): mode, output
 * type, speed, pull-up/down, input and output data, bit set/reset, and the
 * alternate-function selection. A pin's level as the board sees it: the
 * output data if it is an output, else what drives it from outside (a
 * sensor's interrupt line), else its pull, else the board's resistor (a
 * pull-up on the sensor's chip select PA4, a pull-down on EN_GATE PB12). Level changes are
 * reported to watchers (the ADXL345's chip select, EXTI) and EN_GATE's
 * (PB12) are recorded with their times.
 */
#include <string.h>
#include "bench.h"
#include "models.h"

#define N_PORTS 3u
#define HISTORY 4096u

typedef struct {
    uint32_t moder, otyper, ospeedr, pupdr, odr, afr[2];
    uint32_t ext_driven, ext_level;
} gpio_t;

typedef struct {
    void (*fn)(int level, void *ctx);
    void *ctx;
    gpio_port_t port;
    unsigned pin;
} watch_t;

static gpio_t ports[N_PORTS];
static watch_t watches[8];
static unsigned n_watches;
static uint32_t last_level[N_PORTS];
static pin_change_t en_gate_hist[HISTORY];
static uint32_t n_hist;

static int clocked(unsigned p) { return rcc_ahb1_enabled(1u << p); }

static int level_of(unsigned p, unsigned pin)
{
    const gpio_t *g = &ports[p];
    uint32_t mode = (g->moder >> (2u * pin)) & 3u;
    uint32_t pull = (g->pupdr >> (2u * pin)) & 3u;

    if (mode == 1u) {
        return (g->odr >> pin) & 1u;
    }
    if ((g->ext_driven >> pin) & 1u) {
        return (g->ext_level >> pin) & 1u;
    }
    if (pull == 1u || pull == 2u) {
        return pull == 1u;
    }
    return p == GPIO_A && pin == 4u; /* the board's pull-up on the sensor's chip select */
}

static void notify(void)
{
    unsigned p;

    for (p = 0; p < N_PORTS; p++) {
        uint32_t now = 0;
        uint32_t changed;
        unsigned pin;
        for (pin = 0; pin < 16u; pin++) {
            now |= (uint32_t)level_of(p, pin) << pin;
        }
        changed = now ^ last_level[p];
        last_level[p] = now;
        if (changed == 0u) {
            continue;
        }
        if (p == GPIO_B && (changed & (1u << 12)) && n_hist < HISTORY) {
            en_gate_hist[n_hist].t = bench_now();
            en_gate_hist[n_hist].level = (now >> 12) & 1u;
            n_hist++;
        }
        for (pin = 0; pin < 16u; pin++) {
            unsigned w;
            if (!(changed & (1u << pin))) {
                continue;
            }
            exti_gpio_changed((gpio_port_t)p, pin, (now >> pin) & 1u);
            for (w = 0; w < n_watches; w++) {
                if (watches[w].port == (gpio_port_t)p && watches[w].pin == pin) {
                    watches[w].fn((now >> pin) & 1u, watches[w].ctx);
                }
            }
        }
    }
}

int gpio_pin_level(gpio_port_t port, unsigned pin) { return level_of((unsigned)port, pin); }

void gpio_drive_input(gpio_port_t port, unsigned pin, int level)
{
    ports[port].ext_driven |= 1u << pin;
    if (level) {
        ports[port].ext_level |= 1u << pin;
    } else {
        ports[port].ext_level &= ~(1u << pin);
    }
    notify();
}

void gpio_watch(gpio_port_t port, unsigned pin, void (*fn)(int level, void *ctx), void *ctx)
{
    if (n_watches < sizeof watches / sizeof watches[0]) {
        watches[n_watches].fn = fn;
        watches[n_watches].ctx = ctx;
        watches[n_watches].port = port;
        watches[n_watches].pin = pin;
        n_watches++;
    }
}

uint32_t gpio_en_gate_history(const pin_change_t **out)
{
    *out = en_gate_hist;
    return n_hist;
}

static uint32_t gpio_read(void *m, uint32_t off)
{
    unsigned p = (unsigned)(uintptr_t)m;
    const gpio_t *g = &ports[p];
    unsigned pin;
    uint32_t idr = 0;

    if (!clocked(p)) {
        return 0u;
    }
    switch (off) {
    case 0x00u: return g->moder;
    case 0x04u: return g->otyper;
    case 0x08u: return g->ospeedr;
    case 0x0Cu: return g->pupdr;
    case 0x10u:
        for (pin = 0; pin < 16u; pin++) idr |= (uint32_t)level_of(p, pin) << pin;
        return idr;
    case 0x14u: return g->odr;
    case 0x18u: return 0u; /* BSRR is write-only */
    case 0x20u: return g->afr[0];
    case 0x24u: return g->afr[1];
    default:
        bench_violation("GPIO%c: read of unmodelled offset 0x%02x", 'A' + p, off);
        return 0u;
    }
}

static void gpio_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    unsigned p = (unsigned)(uintptr_t)m;
    gpio_t *g = &ports[p];

    (void)bytes;
    if (!clocked(p)) {
        return;
    }
    switch (off) {
    case 0x00u: g->moder = v; break;
    case 0x04u: g->otyper = v & 0xFFFFu; break;
    case 0x08u: g->ospeedr = v; break;
    case 0x0Cu: g->pupdr = v; break;
    case 0x14u: g->odr = v & 0xFFFFu; break;
    case 0x18u: g->odr = (g->odr & ~(v >> 16)) | (v & 0xFFFFu); break; /* a set bit wins over its reset */
    case 0x20u: g->afr[0] = v; break;
    case 0x24u: g->afr[1] = v; break;
    default: bench_violation("GPIO%c: write of unmodelled offset 0x%02x", 'A' + p, off);
    }
    notify();
}

void gpio_model_reset(void);
void gpio_model_reset(void)
{
    uint32_t keep_driven[N_PORTS];
    uint32_t keep_level[N_PORTS];
    unsigned p;

    for (p = 0; p < N_PORTS; p++) {
        keep_driven[p] = ports[p].ext_driven;
        keep_level[p] = ports[p].ext_level;
    }
    memset(ports, 0, sizeof ports);
    for (p = 0; p < N_PORTS; p++) {
        ports[p].ext_driven = keep_driven[p]; /* the outside world stays */
        ports[p].ext_level = keep_level[p];
    }
    ports[GPIO_A].moder = 0xA8000000u;
    ports[GPIO_A].pupdr = 0x64000000u;
    ports[GPIO_A].ospeedr = 0x0C000000u;
    ports[GPIO_B].moder = 0x00000280u;
    ports[GPIO_B].pupdr = 0x00000100u;
    ports[GPIO_B].ospeedr = 0x000000C0u;
    notify();
}

/* a new world: no watchers, no history, nothing driven from outside */
void gpio_model_world_reset(void);
void gpio_model_world_reset(void)
{
    memset(ports, 0, sizeof ports);
    n_watches = 0;
    n_hist = 0;
    memset(last_level, 0, sizeof last_level);
}

void gpio_model_map(void);
void gpio_model_map(void)
{
    static const bench_region_t r[N_PORTS] = {
        {"GPIOA", 0x40020000u, 0x400u, (void *)(uintptr_t)0, gpio_read, gpio_write},
        {"GPIOB", 0x40020400u, 0x400u, (void *)(uintptr_t)1, gpio_read, gpio_write},
        {"GPIOC", 0x40020800u, 0x400u, (void *)(uintptr_t)2, gpio_read, gpio_write},
    };
    unsigned p;
    for (p = 0; p < N_PORTS; p++) bench_map(&r[p]);
}
