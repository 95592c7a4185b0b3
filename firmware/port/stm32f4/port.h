/*
 * port.h - the STM32F4/F2 servo-drive port: what main.c sees of it.
 *
 * The HAL contracts (hal/hal_*.h) are what the application sees; this header
 * adds the port-only parts: initialisation with the measured clock tree, the
 * HAL instances, the console, the fault record and the two application hooks
 * the interrupt handlers call.
 *
 * Interrupt priorities (lower number preempts higher; docs/mcu.md):
 *   0  TIM5   time-base wrap (a few instructions)
 *   1  CAN1   RX FIFO 0 and status change (bxCAN holds only 3 frames)
 *   2  EXTI4  accelerometer data ready (one 7-byte SPI read, ~25 us)
 *   3  TIM2   control tick: CAN drain + control step + telemetry
 *   -  main   console output, watchdog kick, WFI
 */
#ifndef HAAC_PORT_H
#define HAAC_PORT_H

#include <stdint.h>
#include "haac_err.h"
#include "hal_can.h"
#include "hal_tick.h"
#include "hal_accel.h"
#include "hal_wdg.h"

#define PORT_PRIO_TIMEBASE 0u
#define PORT_PRIO_CAN 1u
#define PORT_PRIO_ACCEL 2u
#define PORT_PRIO_TICK 3u

/* ---- clocks (clock.c) ---- */
typedef enum {
    PORT_CLK_PLL_HSE = 0, /* the design point: crystal + PLL                    */
    PORT_CLK_PLL_HSI = 1, /* crystal did not start: PLL from the 16 MHz HSI     */
    PORT_CLK_HSI = 2      /* PLL did not lock either: 16 MHz HSI, no PLL        */
} port_clk_source_t;

typedef struct {
    port_clk_source_t source;
    uint32_t sysclk_hz;
    uint32_t hclk_hz;
    uint32_t pclk1_hz;
    uint32_t pclk2_hz;
    uint32_t tim_apb1_hz; /* TIM2..5 kernel clock: pclk1, x2 if APB1 is divided */
    uint32_t timeouts;    /* CLK_TO_* bits: which hardware waits expired      */
} port_clocks_t;

#define CLK_TO_HSE (1u << 0)
#define CLK_TO_PLL (1u << 1)
#define CLK_TO_SWITCH (1u << 2)
#define CLK_TO_FLASH (1u << 3)
#define CLK_TO_HSI (1u << 4)

/* Bring up the clock tree; never fails: every wait has a timeout and a
 * fallback, and *out says what was reached. Call first, with interrupts off. */
void port_clock_init(port_clocks_t *out);

/* Busy-wait helper used by every driver: spins until (REG & mask) == want
 * or `spins` iterations pass. HAAC_OK or HAAC_ETIMEOUT. */
haac_err_t port_wait_bits(const volatile uint32_t *reg, uint32_t mask, uint32_t want, uint32_t spins);

/* A spin count of about `us` microseconds at hclk_hz (an upper bound of the
 * loop's speed: 1 iteration >= 4 cycles). */
uint32_t port_spins_us(const port_clocks_t *clk, uint32_t us);

/* ---- console on USART1 (console.c), main context only ---- */
void console_init(const port_clocks_t *clk, uint32_t baud);
void console_puts(const char *s);
void console_put_u32(uint32_t v);
void console_put_i32(int32_t v);
void console_put_hex32(uint32_t v);
void console_put_err(haac_err_t err);

/* ---- HAL instances (one of each on this board) ---- */
extern hal_can_t port_can;
extern hal_tick_t port_tick;
extern hal_accel_t port_accel;
extern hal_wdg_t port_wdg;

typedef struct {
    uint16_t id;   /* 11-bit identifier to accept ...            */
    uint16_t mask; /* ... on the bits set here (0x7FF: exact id) */
} port_can_filter_t;

#define PORT_CAN_MAX_FILTERS 8u

typedef struct {
    uint32_t bitrate_bps; /* 1000000 for the drive; 125 k..1 M */
    uint8_t n_filters;    /* 1..PORT_CAN_MAX_FILTERS           */
    port_can_filter_t filter[PORT_CAN_MAX_FILTERS];
} port_can_config_t;

/* Controller set-up, filters, interrupts. HAAC_OK; HAAC_EINVAL (bad
 * configuration); HAAC_EUNSUPPORTED (bit rate not reachable from pclk1);
 * HAAC_ETIMEOUT (the controller did not enter or leave initialisation: no
 * clock, or the bus is not idle). After an error the HAL functions return
 * HAAC_EIO. */
haac_err_t port_can_init(hal_can_t *can, const port_clocks_t *clk, const port_can_config_t *cfg);

/* Counters of the CAN driver, for the status report. */
typedef struct {
    uint32_t rx_frames;
    uint32_t rx_ring_overflow; /* dropped: software ring full    */
    uint32_t rx_fifo_overrun;  /* dropped: hardware FIFO overran */
    uint32_t tx_frames;
    uint32_t tx_dropped;       /* no free mailbox                */
    uint32_t bus_off_events;
    uint32_t esr;              /* last error status register     */
} port_can_stats_t;
void port_can_stats(const hal_can_t *can, port_can_stats_t *out);

/* Timer set-up (TIM2 tick, TIM5 time base). HAAC_OK. */
haac_err_t port_tick_init(hal_tick_t *t, const port_clocks_t *clk);
/* Ticks delivered since hal_tick_start (wraps at 2^32). */
uint32_t port_tick_count(const hal_tick_t *t);

/* SPI1 + EXTI4 set-up for the ADXL345. HAAC_OK. */
haac_err_t port_accel_init(hal_accel_t *a, const port_clocks_t *clk);
/* Is an ADXL345 answering (DEVID)? HAAC_OK, HAAC_EIO, HAAC_EINVAL. */
haac_err_t port_accel_probe(hal_accel_t *a);
/* Data-ready events seen / samples lost because the last one was unread. */
uint32_t port_accel_events(const hal_accel_t *a);

/* Watchdog: LSI frequency assumed for the timeout (typ. 32 kHz). */
haac_err_t port_wdg_init(hal_wdg_t *w, const port_clocks_t *clk);

/* ---- application hooks, defined by main.c, called from the ISRs ---- */
void port_app_tick(void);        /* TIM2, priority PORT_PRIO_TICK   */
void port_app_accel_ready(void); /* EXTI4, priority PORT_PRIO_ACCEL */

/* ---- faults (fault.c) ---- */
#define PORT_FAULT_MAGIC 0x46415554u /* "FAUT" */

typedef struct {
    uint32_t magic;      /* PORT_FAULT_MAGIC when the record is valid */
    uint32_t count;      /* faults since the record was cleared       */
    uint32_t exception;  /* IPSR number: 2 NMI, 3 HardFault, 4 MemManage, 5 BusFault, 6 UsageFault */
    uint32_t cfsr;
    uint32_t hfsr;
    uint32_t mmfar;
    uint32_t bfar;
    uint32_t pc;         /* stacked return address            */
    uint32_t lr;
    uint32_t xpsr;
    uint32_t exc_return;
    uint32_t check;      /* ~(sum of the words above)         */
} port_fault_record_t;

/* Outputs to the safe state: gate driver off. Callable from any context,
 * including a fault handler (touches one GPIO register). */
void port_outputs_safe(void);
/* Drive the gate-driver enable pin as an output, low (called first in main). */
void port_outputs_init(void);
/* The fault record left by the previous run, or NULL if there is none
 * valid; port_fault_clear() forgets it. Survives a reset, not a power cycle. */
const port_fault_record_t *port_fault_previous(void);
void port_fault_clear(void);
/* Software reset (the drive restarts in BOOT, outputs off). */
void port_reset(void) __attribute__((noreturn));

/* Reset cause from RCC_CSR, read once at boot and cleared. */
uint32_t port_reset_flags(void);

/* Cycle counter for step timing: SysTick free-running at HCLK, 24 bits. */
void port_cycles_init(void);
static inline uint32_t port_cycles_now(void)
{
    return *(volatile uint32_t *)0xE000E018u; /* SYST_CVR, counts down */
}
static inline uint32_t port_cycles_between(uint32_t start, uint32_t end)
{
    return (start - end) & 0x00FFFFFFu;
}

#endif /* HAAC_PORT_H */
