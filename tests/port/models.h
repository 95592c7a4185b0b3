/*
 * models.h - the register-level peripheral models of the bench, and what
 * the tests can set and observe of them. Each model follows the reference
 * manual (RM0090 for the STM32F405, RM0033 for the STM32F205; ADXL345 data
 * sheet Rev. E), with its own register offsets; docs/port-bench.md lists what
 * each models and what it leaves out.
 */
#ifndef HAAC_BENCH_MODELS_H
#define HAAC_BENCH_MODELS_H

#include <stdint.h>
#include "bench.h"

/* Map every model (bench_init) and reset the MCU's models (bench_reset). */
void models_map(void);
void models_mcu_reset(bench_reset_t cause);

/* ---- RCC, PWR, flash interface (model_rcc.c) ---- */
typedef struct {
    int hse_present;       /* the 8 MHz crystal oscillates                 */
    double hse_error;      /* its relative frequency error (e.g. 50e-6)     */
    double hsi_error;      /* the HSI's (datasheet: +-1 % at 25 C, -8..+4.5 % over -40..105 C) */
    double lsi_hz;         /* the watchdog's oscillator (17..47 kHz on the F405) */
} rcc_world_t;
void rcc_set_world(const rcc_world_t *w);
const rcc_world_t *rcc_world(void);

typedef struct {
    double sysclk_hz, hclk_hz, pclk1_hz, pclk2_hz, tim_apb1_hz;
    double vco_in_hz, vco_out_hz, pll_q_hz;
    uint32_t pllm, plln, pllp, pllq, pll_src_hse;
    uint32_t sws;          /* 0 HSI, 1 HSE, 2 PLL */
    uint32_t flash_ws;
    int pll_on;
} rcc_clocks_t;
void rcc_clocks(rcc_clocks_t *out);
/* Peripheral clock enables (RCC_xxxENR bits); a model whose clock is off
 * reads 0 and ignores writes, as the hardware. */
int rcc_ahb1_enabled(uint32_t bit);
int rcc_apb1_enabled(uint32_t bit);
int rcc_apb2_enabled(uint32_t bit);
/* Violations of the chip's clock limits seen so far (PLL ranges, bus
 * maxima, flash wait states too few for HCLK), as text; "" if none. */
const char *rcc_limit_violations(void);
void rcc_clear_limit_violations(void);

/* ---- flash memory and its controller (model_flash.c) ---- */
#define FLASH_MODEL_BASE 0x08000000u
#define FLASH_MODEL_SIZE (1024u * 1024u)
/* Sector of an address, its start and size (4 x 16, 1 x 64, 7 x 128 KiB). */
int flash_sector_of(uint32_t addr, uint32_t *start, uint32_t *size);
const uint8_t *flash_contents(void);
uint32_t flash_erase_count(int sector);
/* The power-cut scenario: the power goes during the operation (erase or
 * word program) after ops more complete ones (-1: never), leaving it part
 * done; then every operation fails (PGSERR) until the next cut(-1). Erases
 * take 1/erase_time_div of their time (a cut is at an operation, not at a
 * time). A power cycle is flash_model_reset's, which keeps the contents. */
void flash_model_cut(long ops, unsigned erase_time_div);
int flash_model_cut_done(void);
/* A hook asked at the end of every operation while no cut is pending and
 * the power is on (erase: the operation is a sector erase): nonzero cuts the
 * power during that operation, as flash_model_cut would, its part done drawn
 * from the operation's number (NULL: none). */
void flash_model_cut_hook(int (*hook)(void *ctx, int erase), void *ctx);
/* Flash operations (erases and programs) started since the bench began. */
uint32_t flash_model_ops(void);
/* Word (or byte, half-word) programs started since the bench started. */
uint32_t flash_model_programs(void);
/* The whole flash's contents into / from buf (FLASH_MODEL_SIZE bytes): a
 * scenario that starts each round from the same flash. */
void flash_model_save(uint8_t *buf);
void flash_model_load(const uint8_t *buf);

/* ---- GPIO (model_gpio.c) ---- */
typedef enum { GPIO_A = 0, GPIO_B = 1, GPIO_C = 2 } gpio_port_t;
/* The level of a pin as the board sees it: the output if the pin is an
 * output, else its external input or pull. */
int gpio_pin_level(gpio_port_t port, unsigned pin);
/* An input driven from outside (a sensor's interrupt line). */
void gpio_drive_input(gpio_port_t port, unsigned pin, int level);
/* Called whenever the level of a pin changes. */
void gpio_watch(gpio_port_t port, unsigned pin, void (*fn)(int level, void *ctx), void *ctx);

/* EN_GATE (PB12) history: level changes with their times. */
typedef struct {
    bench_ns_t t;
    int level;
} pin_change_t;
uint32_t gpio_en_gate_history(const pin_change_t **out);

/* ---- EXTI and SYSCFG (model_exti.c) ---- */
void exti_gpio_changed(gpio_port_t port, unsigned pin, int level);

/* ---- TIM2 and TIM5 (model_tim.c) ---- */
typedef enum { TIM_2 = 0, TIM_5 = 1 } tim_id_t;
/* Fault injection: the timer's counter stops (its kernel clock is lost). */
void tim_freeze(tim_id_t t, int frozen);
/* Set the running counter (e.g. just below the wrap of TIM5). */
void tim_set_counter(tim_id_t t, uint32_t cnt);
uint32_t tim_updates(tim_id_t t);

/* ---- USART1 (model_usart.c): output goes to bench_console() ---- */
/* A character's time on the line: ns (> 0), or 0 for the baud rate's (the
 * default); a run that checks only what the drive does after a boot can
 * skip the console's polled wait. */
void usart_model_char_ns(bench_ns_t ns);

/* ---- SPI1 and the ADXL345 behind it (model_spi_adxl.c) ---- */
/* ADXL345 register file (address 0x00..0x39). */
uint8_t adxl_reg(uint8_t addr);
/* The sample the sensor produces at index k (its X axis, LSB at full
 * resolution, 3.9 mg/LSB): a deterministic waveform. */
int16_t adxl_sample_x(uint32_t k);
uint32_t adxl_samples_produced(void);
/* Fault injection: for dur ns from t, SPI1's serial clock stalls (a byte in
 * flight completes only when the stall ends). */
void spi_stall(bench_ns_t t, bench_ns_t dur);
/* Transfers the sensor did not see as the master meant them: bytes clocked
 * with it deselected, deselected in the middle of a byte, or a
 * single-register write that got other than one data byte (two
 * transactions interleaved). */
uint32_t adxl_corrupted_transfers(void);
/* Change the phase of the sensor's sample clock (its next data ready). */
void adxl_set_next_sample(bench_ns_t t);

/* ---- IWDG (model_iwdg.c) ---- */
int iwdg_running(void);
uint32_t iwdg_reloads(void);

/* ---- bxCAN (model_bxcan.c) ---- */
struct can_node;
struct can_node *bxcan_node(void);
/* Frames this controller acknowledged / received into a FIFO / sent. */
uint32_t bxcan_acks(void);
uint32_t bxcan_frames_sent(void);
/* Time the controller last left initialisation mode (0: never). */
bench_ns_t bxcan_joined_ns(void);

#endif /* HAAC_BENCH_MODELS_H */
