/*
 * main.c - the drive image: bring-up, boot report, main loop.
 *
 * Contexts (port.h for the priorities):
 *   TIM2 tick ISR   port_app_tick(): drain the CAN RX ring into the
 *                   application, then one control period
 *   EXTI4 ISR       port_app_accel_ready(): hand the data-ready event on
 *   main            boot, then WFI; on each wake-up print a status line once
 *                   a second. The drive kicks the watchdog from its tick;
 *                   the stand-in kicks it from the main loop when the tick
 *                   has advanced (a stuck ISR or main loop both reset)
 *
 * With the drive application linked (the build defines HAAC_PORT_DRIVE=1
 * when mk/sources.mk lists APP_SRC), the hooks call drive_on_frame /
 * drive_on_tick / drive_on_accel_ready. Until then a stand-in runs the
 * control core itself on every tick (HAAC, the paper's case 3 gains and
 * trajectory), fed back the position it asked for one period earlier: no
 * plant is attached to this port, but every tick runs the full control law,
 * and the status line reports its cycle count (SysTick). With the drive, the
 * status line reports the cycles of the tick ISR's work (last, max per
 * second): on hardware, the measured cycles per control period.
 */
#include <stddef.h>
#include <string.h>
#include "stm32f4_regs.h"
#include "board.h"
#include "port.h"
#include "ctrl_backend.h"
#include "ctrl_params.h"
#include "traj_params.h"

#ifndef HAAC_PORT_DRIVE
#define HAAC_PORT_DRIVE 0
#endif

#if HAAC_NUM_FIXED
#define PORT_BACKEND ctrl_backend_q16
#else
#define PORT_BACKEND ctrl_backend_f32
#endif

#define PORT_WDG_TIMEOUT_MS 100u
#define PORT_ACCEL_ODR_HZ 800u
#define PORT_CAN_DRAIN_MAX 16u /* frames per tick: bounds the tick ISR */

#if HAAC_PORT_DRIVE
#include "drive.h"
#include "gen/haac_can.h"

/* Acceptance filters: exactly the host-to-drive frames of haac.dbc that
 * this port handles (AccelIn is for ports without a local sensor). */
static const port_can_config_t port_can_cfg = {
    1000000u,
    3u,
    {
        {HAAC_CAN_SENSOR_J1_FRAME_ID, 0x7FEu},     /* 0x100, 0x101 SensorJ1/J2           */
        {HAAC_CAN_COMMAND_FRAME_ID, 0x7FCu},       /* 0x200..0x203 Command/ParamSet/TrajSet/ParamGet */
        {HAAC_CAN_SEGMENT_INFO_FRAME_ID, 0x7FFu},  /* 0x300 SegmentInfo                  */
    },
};
HAAC_STATIC_ASSERT(HAAC_CAN_SENSOR_J2_FRAME_ID == (HAAC_CAN_SENSOR_J1_FRAME_ID | 1u), sensor_pair);
HAAC_STATIC_ASSERT((HAAC_CAN_PARAM_SET_FRAME_ID & 0x7FCu) == HAAC_CAN_COMMAND_FRAME_ID &&
                       (HAAC_CAN_TRAJ_SET_FRAME_ID & 0x7FCu) == HAAC_CAN_COMMAND_FRAME_ID &&
                       (HAAC_CAN_PARAM_GET_FRAME_ID & 0x7FCu) == HAAC_CAN_COMMAND_FRAME_ID,
                   command_block);

static drive_t port_drive;
/* cycles of the tick ISR's work (CAN drain + drive_on_tick), SysTick */
static volatile uint32_t tick_cyc_max;
static volatile uint32_t tick_cyc_last;
static volatile uint8_t tick_cyc_reset;
static const drive_hal_t port_drive_hal = {&port_can, &port_tick, &port_accel, &port_wdg};

void port_app_tick(void)
{
    /* static: this ISR never nests with itself, and the frame buffer stays
     * off the stack of the control path */
    static hal_can_frame_t f;
    uint32_t c0 = port_cycles_now();
    uint32_t cyc;
    uint32_t n;

    for (n = 0; n < PORT_CAN_DRAIN_MAX && hal_can_recv(&port_can, &f) == HAAC_OK; n++) {
        drive_on_frame(&port_drive, &f);
    }
    drive_on_tick(&port_drive);
    cyc = port_cycles_between(c0, port_cycles_now());
    if (tick_cyc_reset || cyc > tick_cyc_max) {
        tick_cyc_reset = 0u;
        tick_cyc_max = cyc;
    }
    tick_cyc_last = cyc;
}

void port_app_accel_ready(void) { drive_on_accel_ready(&port_drive); }

static haac_err_t app_start(void)
{
    drive_config_t cfg;

    drive_config_default(&cfg, &PORT_BACKEND);
    cfg.accel_odr_hz = PORT_ACCEL_ODR_HZ;
    cfg.wdg_timeout_ms = PORT_WDG_TIMEOUT_MS;
    console_puts("app: drive application on the ");
    console_puts(PORT_BACKEND.name);
    console_puts(" core (starts the tick and the watchdog)\n");
    /* the drive kicks the watchdog from its tick */
    return drive_init(&port_drive, &cfg, &port_drive_hal);
}

static void app_status(void)
{
    static const char *const state_name[] = {"BOOT", "IDLE", "RUN", "FAULT"};
    port_can_stats_t cs;

    port_can_stats(&port_can, &cs);
    console_puts("status: state ");
    console_puts((unsigned)port_drive.state < 4u ? state_name[port_drive.state] : "?");
    console_puts(" ticks ");
    console_put_u32(port_drive.ticks);
    console_puts(" steps ");
    console_put_u32(port_drive.stats.steps);
    console_puts(" rx ");
    console_put_u32(cs.rx_frames);
    console_puts(" tx ");
    console_put_u32(cs.tx_frames);
    console_puts(" tx dropped ");
    console_put_u32(cs.tx_dropped);
    console_puts(" faults ");
    console_put_u32(port_drive.stats.faults);
    console_puts(" tick cycles last ");
    console_put_u32(tick_cyc_last);
    console_puts(" max ");
    console_put_u32(tick_cyc_max);
    console_puts("\n");
    tick_cyc_reset = 1u;
}

#else /* stand-in control loop over the core */

/* Acceptance filters until the protocol is linked: host-to-drive blocks. */
static const port_can_config_t port_can_cfg = {
    1000000u,
    2u,
    {{0x100u, 0x700u}, {0x200u, 0x700u}},
};

typedef struct {
    ctrl_ctx_t ctx;
    ctrl_sample_t in;
    ctrl_result_t out;
    uint32_t k;
    float qd_prev[HAAC_MAX_JOINTS];
    float rate_hz;
    volatile uint32_t steps;
    volatile uint32_t errors;
    volatile uint32_t cyc_min;
    volatile uint32_t cyc_max;
    volatile uint32_t cyc_last;
    volatile uint8_t stats_reset;
    volatile uint32_t accel_samples;
    volatile int32_t accel_last_ug;
} standin_t;

static standin_t standin;

static int32_t to_q16(float x)
{
    float v = x * 65536.0f;
    if (v > 2.0e9f) {
        return 2000000000;
    }
    if (v < -2.0e9f) {
        return -2000000000;
    }
    return (int32_t)(v >= 0.0f ? v + 0.5f : v - 0.5f);
}

void port_app_tick(void)
{
    standin_t *s = &standin;
    hal_can_frame_t f;
    uint32_t n;
    uint32_t c0;
    uint32_t cyc;
    haac_err_t err;
    uint32_t i;

    for (n = 0; n < PORT_CAN_DRAIN_MAX && hal_can_recv(&port_can, &f) == HAAC_OK; n++) {
        /* no application yet: frames are counted by the driver and dropped */
    }
    c0 = port_cycles_now();
    err = PORT_BACKEND.step(&s->ctx, s->k, &s->in, &s->out);
    cyc = port_cycles_between(c0, port_cycles_now());
    if (s->stats_reset) {
        s->stats_reset = 0u;
        s->cyc_min = cyc;
        s->cyc_max = cyc;
    }
    if (cyc < s->cyc_min) {
        s->cyc_min = cyc;
    }
    if (cyc > s->cyc_max) {
        s->cyc_max = cyc;
    }
    s->cyc_last = cyc;
    s->steps++;
    if (err != HAAC_OK) {
        s->errors++;
    }
    /* a perfect plant: next measurement = this step's desired position */
    for (i = 0; i < HAAC_MAX_JOINTS; i++) {
        float qd = s->out.qd_rad[i];
        s->in.q_q16[i] = to_q16(qd);
        s->in.qdot_q16[i] = to_q16((qd - s->qd_prev[i]) * s->rate_hz);
        s->qd_prev[i] = qd;
    }
    s->k++;
}

void port_app_accel_ready(void)
{
    hal_accel_sample_t smp;

    if (hal_accel_read(&port_accel, &smp) == HAAC_OK) {
        standin.accel_samples++;
        standin.accel_last_ug = smp.circ_ug;
    }
}

static haac_err_t app_start(void)
{
    ctrl_params_t p;
    traj_params_t t;
    haac_err_t err;

    memset(&standin, 0, sizeof standin);
    standin.stats_reset = 1u;
    err = ctrl_params_preset(&p, CTRL_HAAC, MODEL_ARM2, CTRL_PRESET_PAPER);
    if (err != HAAC_OK) {
        return err;
    }
    traj_params_paper(&t);
    err = PORT_BACKEND.configure(&standin.ctx, &p, &t);
    if (err != HAAC_OK) {
        return err;
    }
    standin.rate_hz = 1.0e6f / (float)p.period_us;
    console_puts("app: stand-in loop, HAAC case 3 on the ");
    console_puts(PORT_BACKEND.name);
    console_puts(" core, period ");
    console_put_u32(p.period_us);
    console_puts(" us\n");
    return hal_tick_start(&port_tick, p.period_us);
}

static void app_status(void)
{
    console_puts("status: steps ");
    console_put_u32(standin.steps);
    console_puts(" errors ");
    console_put_u32(standin.errors);
    console_puts(" cycles/step min ");
    console_put_u32(standin.cyc_min);
    console_puts(" max ");
    console_put_u32(standin.cyc_max);
    console_puts(" accel samples ");
    console_put_u32(standin.accel_samples);
    console_puts("\n");
    standin.stats_reset = 1u;
}
#endif /* HAAC_PORT_DRIVE */

static void report(const char *what, haac_err_t err, const char *if_failed)
{
    console_puts(what);
    console_puts(": ");
    console_put_err(err);
    if (err != HAAC_OK && if_failed != NULL) {
        console_puts(" - ");
        console_puts(if_failed);
    }
    console_puts("\n");
}

static void report_boot(const port_clocks_t *clk, uint32_t rst)
{
    static const char *const src_name[] = {"PLL from HSE", "PLL from HSI (HSE fallback)",
                                           "HSI 16 MHz (PLL fallback)"};
    const port_fault_record_t *fr = port_fault_previous();

    console_puts("\nhaac-drive " CHIP_NAME " ");
    console_puts(PORT_BACKEND.name);
    console_puts(" build " __DATE__ " " __TIME__ "\n");
    console_puts("clock: ");
    console_puts(src_name[clk->source]);
    console_puts(", sysclk ");
    console_put_u32(clk->sysclk_hz);
    console_puts(" Hz, pclk1 ");
    console_put_u32(clk->pclk1_hz);
    console_puts(", pclk2 ");
    console_put_u32(clk->pclk2_hz);
    if (clk->timeouts != 0u) {
        console_puts(", timeouts");
        if (clk->timeouts & CLK_TO_HSE) console_puts(" HSE");
        if (clk->timeouts & CLK_TO_HSI) console_puts(" HSI");
        if (clk->timeouts & CLK_TO_PLL) console_puts(" PLL");
        if (clk->timeouts & CLK_TO_FLASH) console_puts(" flash-latency");
        if (clk->timeouts & CLK_TO_SWITCH) console_puts(" switch");
    }
    console_puts("\nreset:");
    if (rst == 0u) console_puts(" (no flag)");
    if (rst & RCC_CSR_IWDGRSTF) console_puts(" watchdog");
    if (rst & RCC_CSR_WWDGRSTF) console_puts(" window-watchdog");
    if (rst & RCC_CSR_SFTRSTF) console_puts(" software");
    if (rst & RCC_CSR_PORRSTF) console_puts(" power-on");
    if (rst & RCC_CSR_PINRSTF) console_puts(" pin");
    if (rst & RCC_CSR_BORRSTF) console_puts(" brown-out");
    if (rst & RCC_CSR_LPWRRSTF) console_puts(" low-power");
    console_puts("\n");
    if (fr != NULL) {
        console_puts("previous fault: exception ");
        console_put_u32(fr->exception);
        console_puts(" pc ");
        console_put_hex32(fr->pc);
        console_puts(" cfsr ");
        console_put_hex32(fr->cfsr);
        console_puts(" hfsr ");
        console_put_hex32(fr->hfsr);
        console_puts(" count ");
        console_put_u32(fr->count);
        console_puts("\n");
        port_fault_clear();
    }
}

uint32_t port_reset_flags(void)
{
    uint32_t f = RCC_CSR & 0xFE000000u;
    RCC_CSR |= RCC_CSR_RMVF;
    return f;
}

void port_cycles_init(void)
{
    SYSTICK_CSR = 0u;
    SYSTICK_RVR = 0x00FFFFFFu;
    SYSTICK_CVR = 0u;
    SYSTICK_CSR = SYSTICK_CSR_CLKSOURCE | SYSTICK_CSR_ENABLE;
}

int main(void)
{
    port_clocks_t clk;
    uint32_t rst;
#if !HAAC_PORT_DRIVE
    uint32_t kicked_at;
#endif
    uint64_t last_status_us;
    haac_err_t err;

    port_outputs_init(); /* gate driver off before anything else */
    rst = port_reset_flags();
    port_clock_init(&clk);
    port_cycles_init();
    console_init(&clk, BOARD_CONSOLE_BAUD);
    report_boot(&clk, rst);

    (void)port_wdg_init(&port_wdg, &clk);
#if !HAAC_PORT_DRIVE
    err = hal_wdg_start(&port_wdg, PORT_WDG_TIMEOUT_MS);
    report("watchdog", err, "the LSI domain did not confirm the timeout");
#endif
    err = port_can_init(&port_can, &clk, &port_can_cfg);
    report("can", err, "no CAN controller answering; the drive stays off the bus");
    (void)port_accel_init(&port_accel, &clk);
    err = port_accel_probe(&port_accel);
    report("accel", err, "ADXL345 not answering; vibration sampling unavailable");
#if !HAAC_PORT_DRIVE
    if (err == HAAC_OK) {
        err = hal_accel_start(&port_accel, PORT_ACCEL_ODR_HZ);
        report("accel start", err, NULL);
    }
#endif
    (void)port_tick_init(&port_tick, &clk);
    err = app_start();
    report("app", err, "control not running (outputs stay off)");

    console_puts("main loop\n");
#if !HAAC_PORT_DRIVE
    kicked_at = port_tick_count(&port_tick);
#endif
    last_status_us = hal_tick_now_us(&port_tick);
    for (;;) {
        uint64_t now_us = hal_tick_now_us(&port_tick);
#if !HAAC_PORT_DRIVE
        uint32_t ticks = port_tick_count(&port_tick);

        if (ticks != kicked_at) {
            hal_wdg_kick(&port_wdg);
        }
        kicked_at = ticks;
#endif
        if (now_us - last_status_us >= 1000000u) {
            last_status_us = now_us;
            app_status();
        }
        __asm volatile("wfi");
    }
}
