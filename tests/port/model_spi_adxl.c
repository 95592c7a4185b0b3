/*
 * model_spi_adxl.c - SPI1 in master mode (RM0090 section 28) and the
 * Analog Devices ADXL345 behind it (data sheet Rev. E), chip select on PA4,
 * INT1 on PC4.
 *
 * SPI: a byte written to DR is shifted out in 8 SCLK periods (PCLK2 /
 * 2^(BR+1)), one more can wait in the transmit buffer (TXE), the byte
 * received at the end goes to DR with RXNE, or is lost with OVR if RXNE was
 * still set (OVR cleared by reading DR then SR); BSY while shifting. Mode
 * fault if NSS is managed by software with SSI low. A test can stall the
 * serial clock for a while (spi_stall): the byte in flight completes when
 * the stall ends.
 * ADXL345: selected while CS is low; the first byte is R/W, MB and the
 * address, then data bytes read or written at successive addresses if MB.
 * Bytes clocked with CS high are not seen. Its SPI needs mode 3 (CPOL =
 * CPHA = 1), MSB first, 8-bit frames, SCLK <= 5 MHz: otherwise the transfer
 * is garbage (and a bench violation). Registers: DEVID 0xE5, BW_RATE,
 * POWER_CTL, INT_ENABLE, INT_MAP, INT_SOURCE, DATA_FORMAT, DATAX0..DATAZ1,
 * FIFO_CTL (bypass only). With Measure set it samples at the rate of
 * BW_RATE; a new sample sets DATA_READY (the data registers are not updated
 * during a multi-byte read, as the part guarantees);
 * reading a data register clears DATA_READY at the end of the transaction.
 * INT1 is the level (INT_SOURCE & INT_ENABLE & ~INT_MAP) != 0, active high
 * unless INT_INVERT.
 */
#include <math.h>
#include <string.h>
#include "bench.h"
#include "models.h"

#define SPI_BASE 0x40013000u
#define SPI1EN (1u << 12)

#define CR1_CPHA (1u << 0)
#define CR1_CPOL (1u << 1)
#define CR1_MSTR (1u << 2)
#define CR1_SPE (1u << 6)
#define CR1_LSBFIRST (1u << 7)
#define CR1_SSI (1u << 8)
#define CR1_SSM (1u << 9)
#define CR1_DFF (1u << 11)
#define SR_RXNE (1u << 0)
#define SR_TXE (1u << 1)
#define SR_MODF (1u << 5)
#define SR_OVR (1u << 6)
#define SR_BSY (1u << 7)

#define A_DEVID 0x00u
#define A_BW_RATE 0x2Cu
#define A_POWER_CTL 0x2Du
#define A_INT_ENABLE 0x2Eu
#define A_INT_MAP 0x2Fu
#define A_INT_SOURCE 0x30u
#define A_DATA_FORMAT 0x31u
#define A_DATAX0 0x32u
#define A_FIFO_CTL 0x38u
#define A_FIFO_STATUS 0x39u
#define INT_DATA_READY 0x80u
#define INT_OVERRUN 0x01u

typedef struct {
    uint32_t cr1, cr2;
    int shifting;
    uint8_t shift_out;
    int txbuf_full;
    uint8_t txbuf;
    uint8_t rxbuf;
    int rxne, ovr, modf;
    int ovr_dr_read;
    bench_ns_t stall_from, stall_to;
    bench_event_t ev_byte;
} spi_t;

typedef struct {
    uint8_t reg[0x3Au];
    int cs_low;
    int in_txn;
    int first;
    uint8_t addr;
    int rw, mb;
    int data_read;     /* a data register was read in this transaction */
    int sample_waiting;/* a sample arrived during a transaction */
    uint32_t k;        /* samples produced */
    uint32_t corrupted;
    uint32_t write_bytes;
    int int1;
    bench_event_t ev_sample;
} adxl_t;

static spi_t spi;
static adxl_t ax;

/* ---------------------------------------------------------------- ADXL */

int16_t adxl_sample_x(uint32_t k)
{
    /* 26.7 Hz at 0.78 g (200 LSB of 3.9 mg): the rig's first mode */
    return (int16_t)lrint(200.0 * sin(2.0 * 3.14159265358979323846 * 26.7 * (double)k / 800.0));
}

uint8_t adxl_reg(uint8_t addr) { return addr < sizeof ax.reg ? ax.reg[addr] : 0u; }
uint32_t adxl_samples_produced(void) { return ax.k; }
uint32_t adxl_corrupted_transfers(void) { return ax.corrupted; }

static double odr_hz(void)
{
    unsigned code = ax.reg[A_BW_RATE] & 0xFu;
    return 3200.0 / (double)(1u << (15u - code));
}

static void update_int1(void)
{
    int active = (ax.reg[A_INT_SOURCE] & ax.reg[A_INT_ENABLE] & (uint8_t)~ax.reg[A_INT_MAP]) != 0u;
    int level = (ax.reg[A_DATA_FORMAT] & 0x20u) ? !active : active;

    if (level != ax.int1) {
        ax.int1 = level;
        gpio_drive_input(GPIO_C, 4u, level);
    }
}

static void store_sample(void)
{
    int16_t x = adxl_sample_x(ax.k);
    int16_t z = 256;

    ax.reg[A_DATAX0] = (uint8_t)x;
    ax.reg[A_DATAX0 + 1u] = (uint8_t)((uint16_t)x >> 8);
    ax.reg[A_DATAX0 + 2u] = 0u;
    ax.reg[A_DATAX0 + 3u] = 0u;
    ax.reg[A_DATAX0 + 4u] = (uint8_t)z;
    ax.reg[A_DATAX0 + 5u] = (uint8_t)((uint16_t)z >> 8);
    if (ax.reg[A_INT_SOURCE] & INT_DATA_READY) {
        ax.reg[A_INT_SOURCE] |= INT_OVERRUN;
    }
    ax.reg[A_INT_SOURCE] |= INT_DATA_READY;
    ax.k++;
    update_int1();
}

static void sample_tick(void *ctx)
{
    (void)ctx;
    if (!(ax.reg[A_POWER_CTL] & 0x08u)) {
        return;
    }
    if (ax.in_txn && !ax.first && ax.rw && ax.mb) {
        ax.sample_waiting = 1; /* a multi-byte read sees consistent data */
    } else {
        store_sample();
    }
    bench_schedule(&ax.ev_sample, ax.ev_sample.when + (bench_ns_t)(1e9 / odr_hz()));
}

void adxl_set_next_sample(bench_ns_t t) { bench_schedule(&ax.ev_sample, t); }

static void adxl_write_reg(uint8_t a, uint8_t v)
{
    int was_measuring = (ax.reg[A_POWER_CTL] & 0x08u) != 0u;

    switch (a) {
    case A_BW_RATE: ax.reg[a] = v & 0x1Fu; break;
    case A_POWER_CTL:
        ax.reg[a] = v & 0x3Fu;
        if ((v & 0x08u) && !was_measuring) {
            bench_schedule(&ax.ev_sample, bench_now() + (bench_ns_t)(1e9 / odr_hz()));
        } else if (!(v & 0x08u)) {
            bench_cancel(&ax.ev_sample);
        }
        break;
    case A_INT_ENABLE: case A_INT_MAP: case A_DATA_FORMAT: ax.reg[a] = v; break;
    case A_FIFO_CTL:
        ax.reg[a] = v;
        if (v & 0xC0u) bench_violation("ADXL345: FIFO modes other than bypass are not modelled");
        break;
    default:
        if (a >= 0x1Du && a <= 0x2Au) {
            ax.reg[a] = v; /* thresholds, offsets, tap/activity settings: stored only */
        }
        break;
    }
    update_int1();
}

/* One byte exchanged while selected: MOSI in, MISO out. */
static uint8_t adxl_byte(uint8_t mosi)
{
    uint8_t miso = 0u;

    if (ax.first) {
        ax.first = 0;
        ax.rw = (mosi >> 7) & 1u;
        ax.mb = (mosi >> 6) & 1u;
        ax.addr = mosi & 0x3Fu;
        return 0u;
    }
    if (ax.rw) {
        if (ax.addr < sizeof ax.reg) {
            miso = ax.reg[ax.addr];
            if (ax.addr >= A_DATAX0 && ax.addr < A_DATAX0 + 6u) ax.data_read = 1;
        }
    } else {
        ax.write_bytes++;
        adxl_write_reg(ax.addr, mosi);
    }
    if (ax.mb) ax.addr++;
    return miso;
}

static void cs_changed(int level, void *ctx)
{
    (void)ctx;
    if (!level && !ax.cs_low) {
        ax.cs_low = 1;
        ax.in_txn = 1;
        ax.first = 1;
        ax.data_read = 0;
        ax.write_bytes = 0;
    } else if (level && ax.cs_low) {
        ax.cs_low = 0;
        ax.in_txn = 0;
        if (spi.shifting) {
            ax.corrupted++; /* deselected in the middle of a byte */
        }
        if (!ax.rw && !ax.first && !ax.mb && ax.write_bytes != 1u) {
            ax.corrupted++; /* a single-register write that got other than one data byte */
        }
        if (ax.data_read) {
            ax.reg[A_INT_SOURCE] &= (uint8_t)~(INT_DATA_READY | INT_OVERRUN);
        }
        if (ax.sample_waiting) {
            ax.sample_waiting = 0;
            store_sample();
        }
        update_int1();
    }
}

/* ----------------------------------------------------------------- SPI */

static int spi_mode_ok(void)
{
    rcc_clocks_t c;
    double sclk;

    rcc_clocks(&c);
    sclk = c.pclk2_hz / (double)(2u << ((spi.cr1 >> 3) & 7u));
    if ((spi.cr1 & (CR1_CPOL | CR1_CPHA)) != (CR1_CPOL | CR1_CPHA) || (spi.cr1 & (CR1_LSBFIRST | CR1_DFF)) ||
        sclk > 5.0e6) {
        bench_violation("SPI1: mode, bit order, frame size or SCLK %.2f MHz wrong for the ADXL345", sclk * 1e-6);
        return 0;
    }
    return 1;
}

static bench_ns_t byte_ns(void)
{
    rcc_clocks_t c;
    rcc_clocks(&c);
    return (bench_ns_t)(8.0 * (double)(2u << ((spi.cr1 >> 3) & 7u)) / c.pclk2_hz * 1e9 + 0.5);
}

static void start_byte(uint8_t b)
{
    bench_ns_t end = bench_now() + byte_ns();

    spi.shifting = 1;
    spi.shift_out = b;
    if (end >= spi.stall_from && end < spi.stall_to) {
        end = spi.stall_to; /* the serial clock stalls */
    }
    bench_schedule(&spi.ev_byte, end);
}

static void byte_done(void *ctx)
{
    uint8_t miso = 0u;

    (void)ctx;
    if (ax.cs_low) {
        miso = spi_mode_ok() ? adxl_byte(spi.shift_out) : 0xA5u;
    } else {
        ax.corrupted++; /* clocked with the sensor deselected: the master lost its transaction */
    }
    if (spi.rxne) {
        spi.ovr = 1;
    } else {
        spi.rxbuf = miso;
        spi.rxne = 1;
    }
    spi.shifting = 0;
    if (spi.txbuf_full) {
        spi.txbuf_full = 0;
        start_byte(spi.txbuf);
    }
}

void spi_stall(bench_ns_t t, bench_ns_t dur)
{
    spi.stall_from = t;
    spi.stall_to = t + dur;
}

static uint32_t spi_read(void *m, uint32_t off)
{
    uint32_t v;

    (void)m;
    if (!rcc_apb2_enabled(SPI1EN)) return 0u;
    switch (off) {
    case 0x00u: return spi.cr1;
    case 0x04u: return spi.cr2;
    case 0x08u:
        v = (spi.rxne ? SR_RXNE : 0u) | (spi.txbuf_full ? 0u : SR_TXE) | (spi.modf ? SR_MODF : 0u) |
            (spi.ovr ? SR_OVR : 0u) | ((spi.shifting || spi.txbuf_full) ? SR_BSY : 0u);
        if (spi.ovr && spi.ovr_dr_read) {
            spi.ovr = 0; /* DR then SR clears OVR */
        }
        spi.ovr_dr_read = 0;
        return v;
    case 0x0Cu:
        spi.rxne = 0;
        spi.ovr_dr_read = 1;
        return spi.rxbuf;
    default: return 0u;
    }
}

static void spi_write(void *m, uint32_t off, uint32_t v, uint32_t bytes)
{
    (void)m;
    (void)bytes;
    if (!rcc_apb2_enabled(SPI1EN)) return;
    switch (off) {
    case 0x00u:
        spi.cr1 = v & 0xFFFFu;
        if ((spi.cr1 & CR1_MSTR) && (spi.cr1 & CR1_SSM) && !(spi.cr1 & CR1_SSI)) {
            spi.modf = 1;
            spi.cr1 &= ~(CR1_SPE | CR1_MSTR);
        }
        break;
    case 0x04u: spi.cr2 = v & 0xF7u; break;
    case 0x0Cu:
        if (!(spi.cr1 & CR1_SPE) || !(spi.cr1 & CR1_MSTR)) {
            bench_violation("SPI1: DR written with the SPI disabled or not master");
            return;
        }
        if (!spi.shifting) {
            start_byte((uint8_t)v);
        } else if (!spi.txbuf_full) {
            spi.txbuf = (uint8_t)v;
            spi.txbuf_full = 1;
        } else {
            bench_violation("SPI1: DR written while TXE = 0");
        }
        break;
    default: break;
    }
}

void spi_adxl_model_reset(void);
void spi_adxl_model_reset(void)
{
    bench_cancel(&spi.ev_byte);
    bench_cancel(&ax.ev_sample);
    memset(&spi, 0, sizeof spi);
    bench_event_init(&spi.ev_byte, byte_done, NULL);
    /* the sensor is powered from the board: it keeps its registers over an
     * MCU reset, but a power-on resets it too */
}

void adxl_power_on(void);
void adxl_power_on(void)
{
    bench_cancel(&ax.ev_sample);
    memset(&ax, 0, sizeof ax);
    bench_event_init(&ax.ev_sample, sample_tick, NULL);
    ax.reg[A_DEVID] = 0xE5u;
    ax.reg[A_BW_RATE] = 0x0Au;
    ax.reg[A_INT_SOURCE] = 0x02u; /* watermark: set in bypass mode */
    ax.int1 = -1;
    gpio_watch(GPIO_A, 4u, cs_changed, NULL);
    update_int1();
}

void spi_adxl_model_map(void);
void spi_adxl_model_map(void)
{
    static const bench_region_t r = {"SPI1", SPI_BASE, 0x400u, NULL, spi_read, spi_write};
    bench_map(&r);
}
