/*
 * spi_adxl345.c - hal_accel.h on an Analog Devices ADXL345 (SPI1 + an EXTI
 * line; the pins and the line: board.h).
 *
 * Why this part: a 3-axis MEMS accelerometer with a digital SPI interface,
 * an 800 Hz output data rate (the paper's MTE-T8 sampling rate, section IV)
 * and a data-ready interrupt pin; 13-bit full resolution, 3.9 mg/LSB up to
 * +-16 g. Register facts from the ADXL345 data sheet (Analog Devices, Rev. E,
 * "Register Map" table 19 and "Register Definitions"; BW_RATE codes table 7):
 *   0x00 DEVID       reads 0xE5
 *   0x2C BW_RATE     rate code in D3..D0: 0xD = 800 Hz ODR (400 Hz bandwidth)
 *   0x2D POWER_CTL   D3 Measure
 *   0x2E INT_ENABLE  D7 DATA_READY
 *   0x2F INT_MAP     0 = every source on INT1
 *   0x31 DATA_FORMAT D3 FULL_RES, D1..D0 range (3 = +-16 g), D6 = 0 4-wire SPI,
 *                    D5 = 0 interrupts active high, D2 = 0 right-justified
 *   0x32..0x37       DATAX0, DATAX1, DATAY0 .. DATAZ1, little endian,
 *                    two's complement; reading them clears DATA_READY
 *   0x38 FIFO_CTL    0 = bypass
 * SPI: mode 3 (CPOL = 1, CPHA = 1), at most 5 MHz; the data sheet asks for
 * >= 2 MHz at 800 Hz ODR. First byte: D7 = read, D6 = multi-byte, D5..D0
 * address. SPI1 runs at pclk2 / 32 = 2.625 MHz (F405) or / 16 = 3.75 MHz
 * (F205); one sample read (1 + 6 bytes) takes about 25 us.
 *
 * Data ready: INT1 on the board's pin (PC4 on haac-servo), its EXTI line, rising edge, priority
 * PORT_PRIO_ACCEL. INT1 is a level that stays high until the data are read,
 * and EXTI only sees its rising edge: an ISR that did not read (the
 * application declined) reads and drops the sample, counted as lost. A line
 * that stays high (a read that failed, a sample that came as the last one
 * was read, an edge while masked) is found by port_accel_poll from the tick,
 * which pends the line again through EXTI_SWIER: one attempt per tick, so
 * that a line stuck high costs a read per tick, not an interrupt storm.
 * Every transfer first waits for the SPI to be idle and drops a byte left in
 * its receive register: a byte that completed after a timed-out transfer
 * would otherwise shift every later read by one.
 * Reconfiguration (hal_accel_start while sampling) runs with the data-ready
 * interrupt masked: its SPI transfers run in the tick's context, and the
 * interrupt, at a higher priority, would interleave its own transfer and
 * toggle the chip select in the middle of them. The configuration is read
 * back before it is reported OK.
 * The circumferential (torsional) axis is the sensor's X axis as mounted.
 */
#include <stddef.h>
#include "stm32f4_regs.h"
#include "board.h"
#include "spi_adxl345.h"
#include "irq.h"
#include "gpio.h"
#include "haac_config.h"

#define ADXL_DEVID 0x00u
#define ADXL_DEVID_VALUE 0xE5u
#define ADXL_BW_RATE 0x2Cu
#define ADXL_POWER_CTL 0x2Du
#define ADXL_POWER_MEASURE 0x08u
#define ADXL_INT_ENABLE 0x2Eu
#define ADXL_INT_DATA_READY 0x80u
#define ADXL_INT_MAP 0x2Fu
#define ADXL_DATA_FORMAT 0x31u
#define ADXL_FMT_FULLRES_16G 0x0Bu
#define ADXL_DATAX0 0x32u
#define ADXL_FIFO_CTL 0x38u
#define ADXL_READ 0x80u
#define ADXL_MULTI 0x40u
#define ADXL_SPI_MAX_HZ 5000000u

#define ACCEL_CS_PIN BOARD_ACCEL_CS_PIN
#define ACCEL_INT_PIN BOARD_ACCEL_INT_PIN
#define ACCEL_SPI_PINS (GPIO_PIN(BOARD_ACCEL_SCK_PIN) | GPIO_PIN(BOARD_ACCEL_MISO_PIN) | GPIO_PIN(BOARD_ACCEL_MOSI_PIN))
/* EXTI lines 0..4 have an interrupt each (IRQ 6..10), named after the line */
#define ACCEL_IRQ (IRQ_EXTI0 + (uint32_t)ACCEL_INT_PIN)
#define ACCEL_HANDLER_(n) EXTI##n##_IRQHandler
#define ACCEL_HANDLER(n) ACCEL_HANDLER_(n)
#define ACCEL_IRQHandler ACCEL_HANDLER(BOARD_ACCEL_INT_PIN)
HAAC_STATIC_ASSERT(ACCEL_INT_PIN >= 0 && ACCEL_INT_PIN <= 4, accel_line_has_its_own_irq);

struct hal_accel {
    uint32_t spins; /* bound of one SPI byte wait */
    volatile uint32_t events;
    volatile uint32_t lost;
    volatile uint8_t pending; /* data ready seen, not read yet */
    uint8_t ready;
    volatile uint8_t running;
};

hal_accel_t port_accel;

void ACCEL_IRQHandler(void);

static void cs(int active)
{
    reg_write(GPIO_BSRR(BOARD_ACCEL_CS_PORT), active ? (1u << (ACCEL_CS_PIN + 16u)) : (1u << ACCEL_CS_PIN));
}

/* One full-duplex byte. HAAC_EIO if the SPI does not answer in time. */
static haac_err_t spi_xfer(const hal_accel_t *a, uint8_t out, uint8_t *in)
{
    if (port_wait_bits(SPI_SR(SPI1_BASE), SPI_SR_TXE, SPI_SR_TXE, a->spins) != HAAC_OK) {
        return HAAC_EIO;
    }
    reg_write(SPI_DR(SPI1_BASE), out);
    if (port_wait_bits(SPI_SR(SPI1_BASE), SPI_SR_RXNE, SPI_SR_RXNE, a->spins) != HAAC_OK) {
        return HAAC_EIO;
    }
    *in = (uint8_t)reg_read(SPI_DR(SPI1_BASE));
    return HAAC_OK;
}

/* Transfer: address byte, then n bytes read into buf (read) or written
 * from buf (write). */
static haac_err_t adxl_xfer(const hal_accel_t *a, uint8_t addr, uint8_t *buf, uint32_t n, int read)
{
    haac_err_t err;
    uint8_t dummy;
    uint32_t i;

    /* idle line, empty receive register (DR then SR also clears OVR) */
    if (port_wait_bits(SPI_SR(SPI1_BASE), SPI_SR_BSY, 0u, a->spins) != HAAC_OK) {
        return HAAC_EIO;
    }
    if ((reg_read(SPI_SR(SPI1_BASE)) & SPI_SR_RXNE) != 0u) {
        (void)reg_read(SPI_DR(SPI1_BASE));
    }
    (void)reg_read(SPI_SR(SPI1_BASE));
    cs(1);
    err = spi_xfer(a, (uint8_t)(addr | (read ? ADXL_READ : 0u) | (n > 1u ? ADXL_MULTI : 0u)), &dummy);
    for (i = 0; err == HAAC_OK && i < n; i++) {
        err = spi_xfer(a, read ? 0u : buf[i], read ? &buf[i] : &dummy);
    }
    if (port_wait_bits(SPI_SR(SPI1_BASE), SPI_SR_BSY, 0u, a->spins) != HAAC_OK) {
        err = HAAC_EIO;
    }
    cs(0);
    return err;
}

static haac_err_t adxl_write(const hal_accel_t *a, uint8_t reg, uint8_t v)
{
    return adxl_xfer(a, reg, &v, 1u, 0);
}

/* Write reg and read it back. */
static haac_err_t adxl_set(const hal_accel_t *a, uint8_t reg, uint8_t v)
{
    uint8_t back = 0u;
    haac_err_t err = adxl_write(a, reg, v);

    if (err == HAAC_OK) {
        err = adxl_xfer(a, reg, &back, 1u, 1);
    }
    return err == HAAC_OK && back != v ? HAAC_EIO : err;
}

static int int1_high(void) { return (reg_read(GPIO_IDR(BOARD_ACCEL_INT_PORT)) & (1u << ACCEL_INT_PIN)) != 0u; }

static void exti_mask(void)
{
    reg_clear(EXTI_IMR, 1u << ACCEL_INT_PIN);
    nvic_disable(ACCEL_IRQ);
}

haac_err_t port_accel_init(hal_accel_t *a, const port_clocks_t *clk)
{
    uint32_t br = 0u;

    if (a == NULL || clk == NULL) {
        return HAAC_EINVAL;
    }
    /* the slowest divider that keeps SCLK <= 5 MHz: f / 2^(br+1) */
    while (br < 7u && clk->pclk2_hz / (2u << br) > ADXL_SPI_MAX_HZ) {
        br++;
    }
    a->events = 0u;
    a->lost = 0u;
    a->pending = 0u;
    a->running = 0u;
    /* one byte is 8 SCLK periods = 2^(br+1) * 8 pclk2 cycles; allow 4x */
    a->spins = port_spins_us(clk, 4u * ((2u << br) * 8u * 1000000u / clk->pclk2_hz + 1u));

    reg_set(RCC_AHB1ENR, RCC_AHB1ENR_GPIOEN(BOARD_ACCEL_SPI_PORT) | RCC_AHB1ENR_GPIOEN(BOARD_ACCEL_CS_PORT) |
                             RCC_AHB1ENR_GPIOEN(BOARD_ACCEL_INT_PORT));
    reg_set(RCC_APB2ENR, RCC_APB2ENR_SPI1EN | RCC_APB2ENR_SYSCFGEN);
    (void)reg_read(RCC_APB2ENR);
    cs(0);
    /* CS output (idle high), SCK/MISO/MOSI the board's alternate function
     * (one MODER write when CS shares their port); INT1 input, pulled down */
    if (BOARD_ACCEL_CS_PORT == BOARD_ACCEL_SPI_PORT) {
        reg_modify(GPIO_MODER(BOARD_ACCEL_SPI_PORT), GPIO_F2(ACCEL_SPI_PINS | GPIO_PIN(ACCEL_CS_PIN), 3u),
                   GPIO_F2(GPIO_PIN(ACCEL_CS_PIN), GPIO_MODE_OUT) | GPIO_F2(ACCEL_SPI_PINS, GPIO_MODE_AF));
    } else {
        gpio_set_mode(BOARD_ACCEL_CS_PORT, GPIO_PIN(ACCEL_CS_PIN), GPIO_MODE_OUT);
        gpio_set_mode(BOARD_ACCEL_SPI_PORT, ACCEL_SPI_PINS, GPIO_MODE_AF);
    }
    gpio_set_af(BOARD_ACCEL_SPI_PORT, ACCEL_SPI_PINS, BOARD_ACCEL_SPI_AF);
    if (BOARD_ACCEL_CS_PORT == BOARD_ACCEL_SPI_PORT) {
        reg_set(GPIO_OSPEEDR(BOARD_ACCEL_SPI_PORT),
                GPIO_F2(GPIO_PIN(ACCEL_CS_PIN) | GPIO_PIN(BOARD_ACCEL_SCK_PIN) | GPIO_PIN(BOARD_ACCEL_MOSI_PIN), 2u));
    } else {
        reg_set(GPIO_OSPEEDR(BOARD_ACCEL_CS_PORT), GPIO_F2(GPIO_PIN(ACCEL_CS_PIN), 2u));
        reg_set(GPIO_OSPEEDR(BOARD_ACCEL_SPI_PORT),
                GPIO_F2(GPIO_PIN(BOARD_ACCEL_SCK_PIN) | GPIO_PIN(BOARD_ACCEL_MOSI_PIN), 2u));
    }
    reg_clear(GPIO_MODER(BOARD_ACCEL_INT_PORT), 3u << (2u * ACCEL_INT_PIN));
    reg_modify(GPIO_PUPDR(BOARD_ACCEL_INT_PORT), 3u << (2u * ACCEL_INT_PIN), 2u << (2u * ACCEL_INT_PIN));

    reg_write(SPI_CR1(SPI1_BASE), 0u);
    reg_write(SPI_CR1(SPI1_BASE), SPI_CR1_CPHA | SPI_CR1_CPOL | SPI_CR1_MSTR | (br << SPI_CR1_BR_SHIFT) |
                                      SPI_CR1_SSM | SPI_CR1_SSI);
    reg_set(SPI_CR1(SPI1_BASE), SPI_CR1_SPE);

    /* the line <- INT1's port, rising edge; unmasked in hal_accel_start */
    reg_modify(SYSCFG_EXTICR(ACCEL_INT_PIN / 4u), 0xFu << (4u * (ACCEL_INT_PIN % 4u)),
               GPIO_INDEX(BOARD_ACCEL_INT_PORT) << (4u * (ACCEL_INT_PIN % 4u)));
    reg_set(EXTI_RTSR, 1u << ACCEL_INT_PIN);
    reg_clear(EXTI_FTSR, 1u << ACCEL_INT_PIN);
    a->ready = 1u;
    return HAAC_OK;
}

static haac_err_t rate_code(uint32_t odr_hz, uint8_t *code)
{
    /* BW_RATE codes 0x8 (25 Hz) .. 0xF (3200 Hz): rate doubles per step */
    uint32_t hz = 25u;
    uint8_t c = 0x8u;

    while (c <= 0xFu) {
        if (hz == odr_hz) {
            *code = c;
            return HAAC_OK;
        }
        hz *= 2u;
        c++;
    }
    return HAAC_EUNSUPPORTED;
}

haac_err_t port_accel_probe(hal_accel_t *a)
{
    uint8_t id = 0u;
    haac_err_t err;

    if (a == NULL || !a->ready) {
        return HAAC_EINVAL;
    }
    err = adxl_xfer(a, ADXL_DEVID, &id, 1u, 1);
    if (err != HAAC_OK) {
        return err;
    }
    return id == ADXL_DEVID_VALUE ? HAAC_OK : HAAC_EIO;
}

haac_err_t hal_accel_start(hal_accel_t *a, uint32_t odr_hz)
{
    uint8_t code = 0u;
    uint8_t raw[6];
    haac_err_t err;

    if (a == NULL || !a->ready || odr_hz == 0u) {
        return HAAC_EINVAL;
    }
    err = rate_code(odr_hz, &code);
    if (err != HAAC_OK) {
        return err;
    }
    /* no data-ready interrupt may interleave with the transfers below */
    exti_mask();
    a->running = 0u;
    a->pending = 0u;
    err = port_accel_probe(a); /* no sensor, or not this one: EIO */
    if (err != HAAC_OK) {
        return err;
    }
    if (adxl_write(a, ADXL_POWER_CTL, 0u) != HAAC_OK || /* standby while configuring */
        adxl_set(a, ADXL_DATA_FORMAT, ADXL_FMT_FULLRES_16G) != HAAC_OK ||
        adxl_set(a, ADXL_BW_RATE, code) != HAAC_OK || adxl_set(a, ADXL_FIFO_CTL, 0u) != HAAC_OK ||
        adxl_set(a, ADXL_INT_MAP, 0u) != HAAC_OK || adxl_set(a, ADXL_INT_ENABLE, ADXL_INT_DATA_READY) != HAAC_OK ||
        adxl_set(a, ADXL_POWER_CTL, ADXL_POWER_MEASURE) != HAAC_OK) {
        (void)adxl_write(a, ADXL_POWER_CTL, 0u);
        return HAAC_EIO;
    }
    /* a sample that became ready before the edge detector was armed would
     * hold INT1 high: read it away (the tick's poll catches one that comes
     * between this read and the unmasking) */
    if (adxl_xfer(a, ADXL_DATAX0, raw, sizeof raw, 1) != HAAC_OK) {
        (void)adxl_write(a, ADXL_POWER_CTL, 0u);
        return HAAC_EIO;
    }
    a->running = 1u;
    reg_write(EXTI_PR, 1u << ACCEL_INT_PIN);
    reg_set(EXTI_IMR, 1u << ACCEL_INT_PIN);
    nvic_enable(ACCEL_IRQ, PORT_PRIO_ACCEL);
    return HAAC_OK;
}

void hal_accel_stop(hal_accel_t *a)
{
    exti_mask();
    if (a != NULL && a->ready) {
        (void)adxl_write(a, ADXL_POWER_CTL, 0u);
        a->running = 0u;
        a->pending = 0u;
    }
}

void port_accel_poll(hal_accel_t *a)
{
    if (a->running && int1_high() && (reg_read(EXTI_PR) & (1u << ACCEL_INT_PIN)) == 0u) {
        reg_write(EXTI_SWIER, 1u << ACCEL_INT_PIN); /* missed edge: handle the level */
    }
}

haac_err_t hal_accel_read(hal_accel_t *a, hal_accel_sample_t *s)
{
    uint8_t raw[6];
    int16_t x;

    if (a == NULL || s == NULL) {
        return HAAC_EINVAL;
    }
    if (!a->pending) {
        return HAAC_EAGAIN;
    }
    a->pending = 0u;
    if (adxl_xfer(a, ADXL_DATAX0, raw, sizeof raw, 1) != HAAC_OK) {
        return HAAC_EIO; /* the level stays high: port_accel_poll retries */
    }
    x = (int16_t)(uint16_t)((uint32_t)raw[0] | ((uint32_t)raw[1] << 8));
    /* full resolution: 1 LSB = 1/256 g = 3906.25 ug; |x| <= 4096 fits */
    s->circ_ug = (int32_t)x * 15625 / 4;
    s->seq = (uint16_t)a->events; /* the port's data-ready count: gaps = lost samples */
    return HAAC_OK;
}

uint32_t port_accel_events(const hal_accel_t *a) { return a->events; }

void ACCEL_IRQHandler(void)
{
    hal_accel_t *a = &port_accel;

    if ((reg_read(EXTI_PR) & (1u << ACCEL_INT_PIN)) == 0u) {
        return;
    }
    reg_write(EXTI_PR, 1u << ACCEL_INT_PIN);
    a->events++;
    if (a->pending) {
        a->lost++;
    }
    a->pending = 1u;
    port_app_accel_ready();
    if (a->pending) {
        uint8_t raw[6];
        a->pending = 0u;
        a->lost++;
        (void)adxl_xfer(a, ADXL_DATAX0, raw, sizeof raw, 1);
    }
}
